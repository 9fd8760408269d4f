"""Reading glTF 2.0 (``.glb`` and ``.gltf``) that may come from someone else: the container,
and the whole document's structure checked before any array is allocated.

:func:`open_gltf` reads the file within the ``mesh_bytes`` budget, splits a GLB into its JSON
and BIN chunks, decodes the JSON (:func:`passes.validate.scan`: depth, non-finite numbers) and
then checks, with Python integers only, everything a later step would allocate from:

- every buffer's ``byteLength`` within ``mesh_bytes``; a ``data:`` URI's decoded size and an
  external file's size known before they are decoded or read; external URIs (percent-decoded)
  confined to the folder given (symlinks followed, :func:`editor.inputs.mesh_path`);
- every bufferView inside its buffer, every accessor (``count`` x stride) inside its
  bufferView, component types and types known;
- the node graph a forest: child indices valid, no node its own child, no node with two
  parents, no cycle, walked without recursion (any depth);
- the triangles of every mesh primitive within ``mesh_triangles`` and, node instances
  counted, the scene's within ``scene_triangles``.

Errors are :class:`GltfError`: ``FILE: $.json.path: reason``. :mod:`editor.gltf_scene` reads
the checked document's arrays (:meth:`Document.accessor`).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from planefx.passes.limits import DEFAULT_LIMITS, Limits
from planefx.passes.validate import At, InputError, kind, read_json, scan, show

from .gltf_container import GltfError, split_glb, uri_bytes, utf8
from .inputs import InputFileError, read_bounded

__all__ = ["GltfError", "Document", "open_gltf", "COMPONENTS", "TYPES", "TRIANGLES"]

#: componentType -> numpy dtype (little-endian)
COMPONENTS = {5120: "<i1", 5121: "<u1", 5122: "<i2", 5123: "<u2", 5125: "<u4", 5126: "<f4"}
#: accessor type -> components per element
TYPES = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
#: primitive mode of triangle lists (the only one read)
TRIANGLES = 4


@dataclass
class Document:
    """A checked glTF document: its JSON, its buffers (bytes, each at least ``byteLength``
    long), the folder its URIs resolve against, the node forest (``roots``, ``parent``) and
    the triangles of each mesh (per primitive, None for a primitive that is not a triangle
    list)."""

    file: str
    json: dict
    buffers: list[bytes]
    folder: Path
    confine: Path | None
    limits: Limits
    roots: list[int] = field(default_factory=list)
    parent: list[int] = field(default_factory=list)
    triangles: list[list[int | None]] = field(default_factory=list)

    def at(self, *path) -> At:
        """The :class:`At` of a JSON path inside the document (for errors)."""
        a = At(self.file, "$", self.json)
        for key in path:
            a = a.at(key, None)
        return a

    def accessor(self, index: int) -> np.ndarray:
        """Accessor ``index`` as a ``(count, components)`` array of its own dtype (a copy;
        normalised integers not yet scaled). Its bounds were checked when opened."""
        acc = self.json["accessors"][index]
        dtype = np.dtype(COMPONENTS[acc["componentType"]])
        comps = TYPES[acc["type"]]
        count = acc["count"]
        if "bufferView" not in acc:
            return np.zeros((count, comps), dtype=dtype)
        view = self.json["bufferViews"][acc["bufferView"]]
        stride = view.get("byteStride") or dtype.itemsize * comps
        offset = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
        return np.ndarray((count, comps), dtype=dtype, buffer=self.buffers[view["buffer"]],
                          offset=offset, strides=(stride, dtype.itemsize)).copy()

    def image_bytes(self, index: int) -> bytes:
        """The encoded bytes of image ``index`` (its bufferView, data URI or file, within
        the ``texture_bytes`` budget)."""
        img = self.json["images"][index]
        a = self.at("images", index)
        if "bufferView" in img:
            view = self.json["bufferViews"][img["bufferView"]]
            if view["byteLength"] > self.limits.texture_bytes:
                raise GltfError(self.file, a.path, self.limits.over(
                    "texture_bytes", f"an image of {view['byteLength']} bytes"))
            start = view.get("byteOffset", 0)
            return bytes(self.buffers[view["buffer"]][start:start + view["byteLength"]])
        try:
            return uri_bytes(self, a.at("uri", None), img.get("uri"), "texture_bytes")
        except InputError as e:
            raise GltfError(self.file, e.json_path, e.reason) from None


def open_gltf(path, *, limits: Limits = DEFAULT_LIMITS, confine=None,
              shown: str | None = None) -> Document:
    """Read and check the glTF at ``path`` (errors name ``shown`` or ``str(path)``); external
    URIs must stay inside ``confine`` (default: the file's own folder)."""
    file = shown or str(path)
    path = Path(path)
    try:
        raw = read_bounded(path, "mesh_bytes", limits)
    except InputFileError as e:
        raise GltfError(file, None, e.reason) from None
    text, bin_chunk = split_glb(raw, file) if raw[:4] == b"glTF" else (utf8(raw, file), None)
    data = read_json(text, file, limits)
    root = At(file, "$", data)
    try:
        scan(root, limits)
        if not isinstance(data, dict):
            root.fail(f"must be an object, got {kind(data)}")
        doc = Document(file, data, [], path.parent,
                       Path(confine) if confine is not None else path.parent, limits)
        _check_asset(root)
        doc.buffers = _buffers(doc, root, bin_chunk)
        _check_views(doc, root)
        _check_accessors(doc, root)
        _check_meshes(doc, root)
        _check_nodes(doc, root)
        _check_refs(doc, root)
    except GltfError:
        raise
    except InputError as e:
        raise GltfError(file, e.json_path, e.reason) from None
    return doc


# --- structure ------------------------------------------------------------------------------

def _list(root: At, key: str) -> list[At]:
    v = root.value.get(key)
    if v is None:
        return []
    return root.at(key, v).array()


def _int(a: At, key: str, lo: int, hi: int, default=None) -> int:
    v = a.value.get(key, default) if isinstance(a.value, dict) else None
    if v is None:
        if default is None:
            a.fail(f"needs {key!r}")
        return default
    return a.at(key, v).integer(lo, hi)


def _obj(a: At) -> dict:
    if not isinstance(a.value, dict):
        a.fail(f"must be an object, got {kind(a.value)}")
    return a.value


def _check_asset(root: At) -> None:
    asset = root.value.get("asset")
    if not isinstance(asset, dict):
        root.fail('needs "asset" (an object with "version": "2.0"); not a glTF file?')
    version = str(asset.get("version", ""))
    if not version.startswith("2."):
        root.at("asset", asset).at("version", None).fail(
            f"glTF version {show(version)} (planefx reads 2.x)")
    for name in root.value.get("extensionsRequired", []) or []:
        if name not in ("KHR_lights_punctual", "KHR_materials_unlit"):
            root.at("extensionsRequired", None).fail(
                f"requires the extension {show(name)}, which planefx does not read")


def _buffers(doc: Document, root: At, bin_chunk: bytes | None) -> list[bytes]:
    limit = doc.limits.mesh_bytes
    out = []
    for i, a in enumerate(_list(root, "buffers")):
        b = _obj(a)
        length = _int(a, "byteLength", 1, 2 ** 62)
        if length > limit:
            a.at("byteLength", length).fail(doc.limits.over("mesh_bytes", f"{length} bytes"))
        if "uri" in b:
            data = uri_bytes(doc, a.at("uri", b["uri"]), b["uri"], "mesh_bytes")
        elif i == 0 and bin_chunk is not None:
            data = bin_chunk
        else:
            a.fail("has no uri and is not the GLB's BIN chunk")
        if len(data) < length:
            a.at("byteLength", length).fail(f"is {length}, but the data has {len(data)} bytes")
        out.append(data)
    return out


def _check_views(doc: Document, root: At) -> None:
    for a in _list(root, "bufferViews"):
        v = _obj(a)
        buf = _int(a, "buffer", 0, len(doc.buffers) - 1) if doc.buffers else a.fail(
            "names a buffer, but the file has none")
        size = doc.json["buffers"][buf]["byteLength"]
        offset = _int(a, "byteOffset", 0, 2 ** 62, 0)
        length = _int(a, "byteLength", 1, 2 ** 62)
        if offset + length > size:
            a.fail(f"bytes {offset}..{offset + length} lie outside buffer {buf} "
                   f"({size} bytes)")
        if "byteStride" in v:
            stride = _int(a, "byteStride", 4, 252)
            if stride % 4:
                a.at("byteStride", stride).fail(f"must be a multiple of 4, got {stride}")


def _check_accessors(doc: Document, root: At) -> None:
    views = doc.json.get("bufferViews", [])
    for a in _list(root, "accessors"):
        acc = _obj(a)
        ctype = _int(a, "componentType", 0, 2 ** 31)
        if ctype not in COMPONENTS:
            a.at("componentType", ctype).fail(
                f"unknown component type {ctype} (expected one of {sorted(COMPONENTS)})")
        t = a.at("type", acc.get("type")).choice(TYPES)
        count = _int(a, "count", 1, 2 ** 62)
        elem = np.dtype(COMPONENTS[ctype]).itemsize * TYPES[t]
        if "bufferView" not in acc:
            if count * elem > doc.limits.mesh_bytes:
                a.at("count", count).fail(doc.limits.over(
                    "mesh_bytes", f"{count} elements of {elem} bytes with no bufferView"))
            continue
        vi = _int(a, "bufferView", 0, len(views) - 1) if views else a.fail(
            "names a bufferView, but the file has none")
        view = views[vi]
        stride = view.get("byteStride") or elem
        end = acc.get("byteOffset", 0) + stride * (count - 1) + elem
        _int(a, "byteOffset", 0, 2 ** 62, 0)
        if end > view["byteLength"]:
            a.at("count", count).fail(f"{count} elements of {elem} bytes (stride {stride}) "
                                      f"need {end} bytes, bufferView {vi} has "
                                      f"{view['byteLength']}")


def _check_meshes(doc: Document, root: At) -> None:
    accessors = doc.json.get("accessors", [])
    limits = doc.limits
    for mi, a in enumerate(_list(root, "meshes")):
        per = []
        for pi, p in enumerate(a.at("primitives", _obj(a).get("primitives")).array()):
            prim = _obj(p)
            attrs = p.at("attributes", prim.get("attributes"))
            _obj(attrs)
            for name, index in attrs.value.items():
                if not isinstance(index, int) or not 0 <= index < len(accessors):
                    attrs.at(name, index).fail(f"names accessor {show(index)}, which is not "
                                               f"there ({len(accessors)} accessors)")
            if prim.get("mode", TRIANGLES) != TRIANGLES or "POSITION" not in attrs.value:
                per.append(None)
                continue
            vertices = accessors[attrs.value["POSITION"]]["count"]
            if "indices" in prim:
                ii = _int(p, "indices", 0, len(accessors) - 1)
                corners = accessors[ii]["count"]
            else:
                corners = vertices
            tris = corners // 3
            if tris > limits.mesh_triangles:
                p.fail(limits.over("mesh_triangles", f"{tris} triangles"))
            per.append(tris)
        doc.triangles.append(per)


def _check_nodes(doc: Document, root: At) -> None:
    """The node graph is a forest (no cycle, one parent each); the instanced triangles of
    the default scene within budget. Iterative, so any depth is fast."""
    nodes = _list(root, "nodes")
    n = len(nodes)
    parent = [-1] * n
    meshes = len(doc.triangles)
    for i, a in enumerate(nodes):
        node = _obj(a)
        if "mesh" in node:
            _int(a, "mesh", 0, meshes - 1) if meshes else a.fail("names a mesh; there is none")
        kids = node.get("children", [])
        for c in a.at("children", kids).array() if kids else []:
            k = c.integer(0, n - 1)
            if k == i:
                c.fail(f"node {i} is its own child")
            if parent[k] != -1:
                c.fail(f"node {k} has two parents (nodes {parent[k]} and {i}); glTF nodes "
                       f"form a tree")
            parent[k] = i
    cycle = _cycle_node(parent)
    if cycle is not None:
        root.at("nodes", None).at(cycle, None).fail(
            f"node {cycle} is part of a cycle of children")
    scenes = doc.json.get("scenes") or []
    if scenes:
        s = _int(root, "scene", 0, len(scenes) - 1, 0)
        sa = root.at("scenes", scenes).at(s, scenes[s])
        listed = sa.at("nodes", _obj(sa).get("nodes", [])).array()
        roots = [r.integer(0, n - 1) for r in listed]
        for r, ra in zip(roots, listed):
            if parent[r] != -1:
                ra.fail(f"node {r} is a root of the scene and a child of node {parent[r]}")
    else:
        roots = [i for i in range(n) if parent[i] == -1]
    seen = [False] * n
    stack = list(roots)
    for r in roots:
        seen[r] = True
    while stack:
        i = stack.pop()
        for k in doc.json["nodes"][i].get("children", []):
            seen[k] = True
            stack.append(k)
    total = placed = 0
    for i in range(n):
        if seen[i] and "mesh" in doc.json["nodes"][i]:
            per = doc.triangles[doc.json["nodes"][i]["mesh"]]
            total += sum(t or 0 for t in per)
            placed += len(per)
    walked = sum(seen)  # each node's matrix and each instance's triangles are worked out on
    for count, what in ((walked, "nodes in the scene"),  # their own, as an object's are
                        (placed, "mesh instances (a primitive of a node's mesh each)")):
        if count > doc.limits.objects:
            root.at("nodes", None).fail(doc.limits.over("objects", f"{count} {what}"))
    if total > doc.limits.scene_triangles:
        root.at("nodes", None).fail(doc.limits.over(
            "scene_triangles", f"{total} triangles (every node's mesh counted)"))
    doc.roots, doc.parent = roots, parent


def _cycle_node(parent: list[int]) -> int | None:
    """A node whose parent chain comes back to itself, or None (each node walked once)."""
    state = [0] * len(parent)  # 0 not yet, 1 on the current chain, 2 reaches a parentless node
    for start in range(len(parent)):
        chain, i = [], start
        while i != -1 and state[i] == 0:
            state[i] = 1
            chain.append(i)
            i = parent[i]
        if i != -1 and state[i] == 1:
            return i
        for k in chain:
            state[k] = 2
    return None


def _check_refs(doc: Document, root: At) -> None:
    """Indices between materials, textures, images and samplers point at something."""
    counts = {k: len(doc.json.get(k) or []) for k in
              ("materials", "textures", "images", "samplers", "bufferViews", "cameras")}

    def ref(a: At, key: str, table: str):
        if isinstance(a.value, dict) and key in a.value:
            if not counts[table]:
                a.at(key, a.value[key]).fail(f"names one of the {table}, but there are none")
            _int(a, key, 0, counts[table] - 1)

    for a in _list(root, "meshes"):
        for p in a.at("primitives", a.value["primitives"]).array():
            ref(p, "material", "materials")
    for a in _list(root, "materials"):
        pbr = _obj(a).get("pbrMetallicRoughness")
        if isinstance(pbr, dict) and isinstance(pbr.get("baseColorTexture"), dict):
            ref(a.at("pbrMetallicRoughness", pbr).at("baseColorTexture",
                                                     pbr["baseColorTexture"]),
                "index", "textures")
    for a in _list(root, "textures"):
        ref(a, "source", "images")
        ref(a, "sampler", "samplers")
    for a in _list(root, "images"):
        img = _obj(a)
        if "bufferView" in img:
            ref(a, "bufferView", "bufferViews")
        elif "uri" not in img:
            a.fail("needs a uri or a bufferView")
    for a in _list(root, "nodes"):
        ref(a, "camera", "cameras")

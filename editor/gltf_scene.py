"""The arrays and records of a checked glTF document (:func:`editor.gltf.open_gltf`).

- :func:`instances`: every node of the default scene with its world matrix (parent · local;
  a node's ``matrix``, or T · R · S of its translation, rotation quaternion (x, y, z, w) and
  scale), depth first, without recursion.
- :func:`primitive_soup`: a triangle primitive as corners ``(3T, 3)`` positions and normals
  and ``(3T, 2)`` UVs (``TEXCOORD_0``; None when it has none), float64, in the mesh's
  coordinates. Normals absent: the flat face normals (as glTF says). Normalised integer
  attributes are scaled to [0, 1] / [-1, 1].
- :func:`material_of`, :func:`sampler_of`: what planefx reads of a material and a sampler.
- :func:`mesh_file_soup`: a ``.glb``/``.gltf`` a project names as a mesh file, every
  instance of the default scene in the file's root coordinates, as one soup.

glTF is right-handed, +Y up, metres, counter-clockwise front faces: planefx's conventions, so
nothing is converted. A node whose world matrix has a negative determinant has its
triangles' corners swapped (glTF flips the winding there).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from planefx.passes.limits import DEFAULT_LIMITS, Limits

from .gltf import TRIANGLES, Document, open_gltf

__all__ = ["instances", "node_matrix", "primitive_soup", "Material", "material_of",
           "sampler_of", "mesh_file_soup", "transformed", "quaternion_matrix", "WRAPS", "FILTERS"]

#: glTF sampler wrap codes -> planefx wrap (mirrored repeat is read as repeat)
WRAPS = {10497: "repeat", 33071: "clamp", 33648: "repeat"}
#: glTF magFilter codes -> planefx filter
FILTERS = {9728: "nearest", 9729: "linear"}
_NORMALISED = {"<i1": 127.0, "<u1": 255.0, "<i2": 32767.0, "<u2": 65535.0}


def quaternion_matrix(q) -> np.ndarray:
    """3x3 rotation of the unit quaternion (x, y, z, w) (normalised first)."""
    x, y, z, w = np.asarray(q, dtype=np.float64) / (np.linalg.norm(q) or 1.0)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def node_matrix(node: dict) -> np.ndarray:
    """The node's local matrix (4, 4) float64."""
    if "matrix" in node:
        return np.array(node["matrix"], dtype=np.float64).reshape(4, 4).T  # column-major
    m = np.eye(4)
    m[:3, :3] = quaternion_matrix(node.get("rotation", (0, 0, 0, 1))) * np.asarray(
        node.get("scale", (1, 1, 1)), dtype=np.float64)
    m[:3, 3] = node.get("translation", (0, 0, 0))
    return m


def instances(doc: Document) -> list[tuple[int, np.ndarray]]:
    """``(node index, world matrix)`` of every node of the default scene, depth first."""
    nodes = doc.json.get("nodes", [])
    out = []
    stack = [(r, np.eye(4)) for r in reversed(doc.roots)]
    while stack:
        i, parent = stack.pop()
        world = parent @ node_matrix(nodes[i])
        out.append((i, world))
        stack.extend((k, world) for k in reversed(nodes[i].get("children", [])))
    return out


def _attribute(doc: Document, index: int, comps: int) -> np.ndarray:
    a = doc.accessor(index)
    scale = _NORMALISED.get(a.dtype.str)
    acc = doc.json["accessors"][index]
    out = a.astype(np.float64)
    if scale is not None and acc.get("normalized", a.dtype.kind == "u"):
        out = np.maximum(out / scale, -1.0)
    if out.shape[1] < comps:
        doc.at("accessors", index).fail(f"has {out.shape[1]} components, expected {comps}")
    return out[:, :comps]


def primitive_soup(doc: Document, mesh: int, prim: int):
    """``(positions, normals, uvs or None)`` corners of a triangle primitive (see the
    module); None for a primitive that is not a triangle list, or uses a sparse accessor."""
    p = doc.json["meshes"][mesh]["primitives"][prim]
    if p.get("mode", TRIANGLES) != TRIANGLES:
        return None
    attrs = p["attributes"]
    used = [attrs[k] for k in ("POSITION", "NORMAL", "TEXCOORD_0") if k in attrs]
    used += [p["indices"]] if "indices" in p else []
    if any("sparse" in doc.json["accessors"][i] for i in used):
        return None
    pos = _attribute(doc, attrs["POSITION"], 3)
    corners = np.arange(len(pos) - len(pos) % 3)
    if "indices" in p:
        idx = doc.accessor(p["indices"])[:, 0].astype(np.int64)
        idx = idx[:len(idx) - len(idx) % 3]
        if len(idx) and (idx.min() < 0 or idx.max() >= len(pos)):
            doc.at("meshes", mesh, "primitives", prim, "indices").fail(
                f"an index names vertex {int(idx.max())}, the primitive has {len(pos)}")
        corners = idx
    positions = pos[corners]
    if "NORMAL" in attrs:
        normals = _attribute(doc, attrs["NORMAL"], 3)
        if len(normals) != len(pos):
            normals = None
        else:
            normals = normals[corners]
    else:
        normals = None
    if normals is None:
        tri = positions.reshape(-1, 3, 3)
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        length = np.linalg.norm(n, axis=1, keepdims=True)
        normals = np.repeat(n / np.where(length == 0, 1.0, length), 3, axis=0)
    uvs = None
    if "TEXCOORD_0" in attrs:
        uv = _attribute(doc, attrs["TEXCOORD_0"], 2)
        if len(uv) == len(pos):
            uvs = uv[corners]
    return positions, normals, uvs


@dataclass
class Material:
    """What planefx reads of a glTF material: linear ``color``, ``alpha``, ``mode`` (OPAQUE,
    MASK, BLEND), ``cutoff``, ``texture`` (a texture index or None), ``metallic``,
    ``roughness``, and the names of what it does not use (for the import's summary)."""

    color: tuple = (1.0, 1.0, 1.0)
    alpha: float = 1.0
    mode: str = "OPAQUE"
    cutoff: float = 0.5
    texture: int | None = None
    metallic: float = 1.0
    roughness: float = 1.0
    unused: tuple = ()


_MATERIAL_READ = {"name", "pbrMetallicRoughness", "alphaMode", "alphaCutoff", "doubleSided",
                  "extras"}
_PBR_READ = {"baseColorFactor", "baseColorTexture", "metallicFactor", "roughnessFactor",
             "extras"}


def material_of(doc: Document, index: int | None) -> Material:
    """The :class:`Material` of material ``index`` (None: glTF's default material)."""
    if index is None:
        return Material()
    m = doc.json["materials"][index]
    pbr = m.get("pbrMetallicRoughness", {}) or {}
    a = doc.at("materials", index)
    factor = pbr.get("baseColorFactor", (1, 1, 1, 1))
    rgba = a.at("pbrMetallicRoughness", None).at("baseColorFactor", factor).vector(
        4, lambda e: e.number(ge=0, le=1))
    mode = m.get("alphaMode", "OPAQUE")
    if mode not in ("OPAQUE", "MASK", "BLEND"):
        a.at("alphaMode", mode).fail(f"must be OPAQUE, MASK or BLEND, got {mode!r}")
    tex = pbr.get("baseColorTexture")
    unused = sorted({*m} - _MATERIAL_READ) + sorted(f"pbrMetallicRoughness.{k}"
                                                    for k in {*pbr} - _PBR_READ)
    if isinstance(tex, dict) and tex.get("texCoord", 0) != 0:
        unused.append("baseColorTexture.texCoord > 0 (TEXCOORD_0 used)")
    return Material(color=tuple(rgba[:3]), alpha=float(rgba[3]), mode=mode,
                    cutoff=float(m.get("alphaCutoff", 0.5)),
                    texture=tex["index"] if isinstance(tex, dict) else None,
                    metallic=float(pbr.get("metallicFactor", 1.0)),
                    roughness=float(pbr.get("roughnessFactor", 1.0)), unused=tuple(unused))


def sampler_of(doc: Document, texture: int) -> tuple[str, str]:
    """``(wrap, filter)`` of a texture's sampler (glTF's defaults: repeat, linear). Different
    wraps for S and T are read as S's."""
    t = doc.json["textures"][texture]
    s = doc.json["samplers"][t["sampler"]] if "sampler" in t else {}
    return WRAPS.get(s.get("wrapS", 10497), "repeat"), FILTERS.get(s.get("magFilter", 9729),
                                                                    "linear")


def mesh_file_soup(path, shown: str, limits: Limits = DEFAULT_LIMITS, project_dir=None):
    """``(positions, normals, uvs or None)`` of every triangle instance of a glTF mesh file
    (see the module); UVs only when every primitive has them. The file's URIs must stay in
    ``project_dir`` (or in the file's own folder when the file lies outside it, as the user
    allowed). :class:`editor.gltf.GltfError` for a file refused."""
    confine = None
    if project_dir is not None and Path(path).resolve().is_relative_to(
            Path(project_dir).resolve()):
        confine = Path(project_dir).resolve()
    doc = open_gltf(path, limits=limits, confine=confine, shown=shown)
    parts = []
    cache = {}
    for node, world in instances(doc):
        mi = doc.json["nodes"][node].get("mesh")
        if mi is None:
            continue
        for pi in range(len(doc.json["meshes"][mi]["primitives"])):
            soup = cache.get((mi, pi))
            if soup is None:
                soup = cache[(mi, pi)] = primitive_soup(doc, mi, pi)
            if soup is not None:
                parts.append(transformed(world, *soup))
    if not parts:
        doc.at().fail("has no triangle primitive in its scene")
    positions = np.concatenate([p[0] for p in parts])
    normals = np.concatenate([p[1] for p in parts])
    uvs = (np.concatenate([p[2] for p in parts]) if all(p[2] is not None for p in parts)
           else None)
    return positions, normals, uvs


def transformed(m: np.ndarray, positions, normals, uvs):
    """A soup moved by the matrix ``m`` (normals by its inverse transpose, renormalised);
    corners swapped where ``det(m) < 0`` so front faces stay counter-clockwise."""
    a = m[:3, :3]
    p = positions @ a.T + m[:3, 3]
    with np.errstate(all="ignore"):
        n = normals @ np.linalg.pinv(a)
        n /= np.linalg.norm(n, axis=1, keepdims=True)
    if np.linalg.det(a) < 0:
        order = np.arange(len(p)).reshape(-1, 3)[:, ::-1].ravel()
        p, n = p[order], n[order]
        uvs = None if uvs is None else uvs[order]
    return p, n, uvs

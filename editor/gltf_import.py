"""glTF 2.0 scene → planefx project (``planefx import``, the editor's File > Import Scene…).

The default scene's node tree is flattened: one object per (node, triangle primitive), with
the node's world matrix as its transform when that is T · Rz · Ry · Rx · S with a positive
scale (:func:`decompose`), else baked into a mesh of its own (identity transform). Each
primitive is written once into ``meshes/`` beside the project as a one-mesh GLB
(:func:`editor.gltf_write.mesh_glb`: positions, normals, UVs; the loader reads it back
exactly), each base-colour image into ``textures/`` (PNG; JPEG kept as it is). Lights
(``KHR_lights_punctual``) and the first perspective camera are read; everything planefx does
not use is named once in :attr:`Imported.summary`. docs/gltf.md lists what is kept and what
is dropped.
"""
from __future__ import annotations

import io
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from planefx.passes import math3d
from planefx.passes.frame import MAX_LIGHTS, Mesh
from planefx.passes.limits import DEFAULT_LIMITS, Limits

from . import meshplanes
from .files import atomic_write, write_text
from .gltf import open_gltf
from .gltf_parts import Dropped, camera_of, lights_of
from .project import format_project_json, project_to_json
from .gltf_scene import instances, material_of, primitive_soup, sampler_of, transformed
from .gltf_write import mesh_glb
from .scene import LightSpec, MaterialSpec, MeshSpec, ObjectSpec, Project, TransformSpec
from .textures import decode_image

__all__ = ["Imported", "import_gltf", "decompose", "MIRROR_ALPHA"]

#: the alpha (weight of its own colour over the reflection) of a plane imported as a mirror
MIRROR_ALPHA = 0.25


@dataclass
class Imported:
    """An imported scene: the project (its ``path`` set), the files to write beside it
    (relative path → bytes) and the summary lines."""

    project: Project
    files: dict[str, bytes] = field(default_factory=dict)
    summary: list[str] = field(default_factory=list)
    #: pass settings an export stored (JSON, checked when the project is loaded), or None
    passes: dict | None = None

    def write(self) -> None:
        """Write the mesh and texture files, then the project (each atomically)."""
        base = self.project.base_dir
        for rel, data in self.files.items():
            (base / rel).parent.mkdir(parents=True, exist_ok=True)
            atomic_write(base / rel, lambda tmp, data=data: tmp.write_bytes(data))
        data = project_to_json(self.project)
        if self.passes is not None:
            data["passes"] = self.passes
        write_text(self.project.path, format_project_json(data))


def decompose(m: np.ndarray, tol: float = 1e-9):
    """``(translation, rotation_deg, scale)`` with m = T · Rz · Ry · Rx · S, or None when
    ``m`` is not of that form (shear, a negative determinant, a projective row) within
    ``tol`` relative."""
    a = m[:3, :3]
    if not np.allclose(m[3], (0, 0, 0, 1), atol=0):
        return None
    s = np.linalg.norm(a, axis=0)
    if not (s > 0).all() or np.linalg.det(a) <= 0:
        return None
    r = a / s
    yb = math.atan2(-r[2, 0], math.hypot(r[0, 0], r[1, 0]))
    if math.hypot(r[0, 0], r[1, 0]) > 1e-12:
        xa, zc = math.atan2(r[2, 1], r[2, 2]), math.atan2(r[1, 0], r[0, 0])
    else:  # gimbal lock: put it all into x
        xa, zc = math.atan2(-r[1, 2], r[1, 1]), 0.0
    rot = tuple(math.degrees(v) for v in (xa, yb, zc))
    t = tuple(float(v) for v in m[:3, 3])
    back = math3d.model_matrix(t, [math.radians(v) for v in rot], s)
    scale = max(1.0, float(np.abs(m).max()))
    if not np.allclose(back, m, rtol=0, atol=tol * scale):
        return None
    return t, rot, tuple(float(v) for v in s)


def import_gltf(src, project_path, *, limits: Limits = DEFAULT_LIMITS,
                mirrors_from_planes: bool = False) -> Imported:
    """The :class:`Imported` of the glTF at ``src`` for a project at ``project_path``
    (nothing written). ``mirrors_from_planes``: flat primitives of metallic ≥ 0.9 and
    roughness ≤ 0.1 become mirrors, large horizontal flat ones shadow receivers."""
    doc = open_gltf(src, limits=limits)
    project_path = Path(project_path)
    stem = project_path.stem
    drop = Dropped(doc)
    out = Imported(Project(path=project_path, objects=[]))
    insts = instances(doc)
    names: set[str] = set()
    shared: dict[tuple, str] = {}
    images: dict[tuple, str] = {}
    soups: dict[tuple, tuple | None] = {}
    planes, lo, hi = [], np.full(3, np.inf), np.full(3, -np.inf)
    for node, world in insts:
        n = doc.json["nodes"][node]
        if "mesh" not in n:
            continue
        prims = doc.json["meshes"][n["mesh"]]["primitives"]
        for pi, prim in enumerate(prims):
            if (n["mesh"], pi) not in soups:
                soups[n["mesh"], pi] = primitive_soup(doc, n["mesh"], pi)
            soup = soups[n["mesh"], pi]
            if soup is None:
                drop.add("primitives that are not triangle lists, or use sparse accessors")
                continue
            if not _has_area(soup[0]):
                drop.add("primitives without a triangle of non-zero area")
                continue
            drop.primitive(prim)
            corners = _box_corners(soup[0]) @ world[:3, :3].T + world[:3, 3]
            lo, hi = np.minimum(lo, corners.min(axis=0)), np.maximum(hi, corners.max(axis=0))
            mat = material_of(doc, prim.get("material"))
            drop.material(doc, prim.get("material"), mat)
            trs = _transform_of(n, world)
            if trs is not None:
                key = (n["mesh"], pi)
                if key not in shared:
                    shared[key] = _mesh_file(out, stem, soup)
                file = shared[key]
                transform = TransformSpec(*trs)
            else:
                file = _mesh_file(out, stem, transformed(world, *soup))
                transform = TransformSpec()
            name = _unique(names, str(n.get("name") or f"node{node}"),
                           pi if len(prims) > 1 else None)
            obj = ObjectSpec(name=name, mesh=MeshSpec.from_file(file), transform=transform,
                             material=_material(doc, out, stem, mat, images, drop))
            _own_flags(obj, n)
            out.project.objects.append(obj)
            if mirrors_from_planes:
                planes.append((obj, soup, world, mat))
    if mirrors_from_planes:
        _mark_planes(out, planes)
    lights = lights_of(doc, insts, drop)
    if len(lights) > MAX_LIGHTS:
        drop.add(f"lights beyond the first {MAX_LIGHTS}")
        lights = lights[:MAX_LIGHTS]
    bounds = (lo, hi) if (lo <= hi).all() else None
    if not lights:
        lights = [_key_light(bounds)]
        drop.note("no lights: added a point light above the scene")
    for li in lights:  # names are unique among the objects and the lights
        li.name = _unique(names, li.name, None)
    out.project.lights = lights
    out.project.camera = camera_of(doc, insts, bounds, drop)
    extras = (doc.json.get("extras") or {}).get("planefx")
    if isinstance(extras, dict):
        _scene_extras(out.project, extras)
        if isinstance(extras.get("passes"), dict):
            out.passes = extras["passes"]
    out.summary = [f"{len(out.project.objects)} objects, {len(lights)} lights, "
                   f"{len(out.files)} files written beside the project (meshes/ as GLB, "
                   f"textures/ as PNG or JPEG)", *drop.lines()]
    return out


def _key_light(bounds) -> LightSpec:
    """A point light above and in front of the scene's box (the origin's for an empty one)."""
    lo, hi = bounds if bounds is not None else (np.zeros(3), np.zeros(3))
    size = float(np.linalg.norm(hi - lo)) or 1.0
    at = (lo + hi) / 2 + size * np.array([0.4, 1.0, 0.3])
    return LightSpec(name="key", position=(*(float(v) for v in at), 1.0))


def _transform_of(node: dict, world: np.ndarray):
    """The node's (translation, rotation_deg, scale): planefx's own values when an export
    stored them (``extras.planefx.transform``, used while they give the same matrix), else
    :func:`decompose` of the world matrix."""
    mine = ((node.get("extras") or {}).get("planefx") or {}).get("transform")
    if isinstance(mine, dict):
        try:
            t, r, s = (tuple(float(x) for x in mine[k][:3]) for k in
                       ("translation", "rotation_deg", "scale"))
            back = math3d.model_matrix(t, [math.radians(v) for v in r], s)
            if np.allclose(back, world, rtol=1e-6, atol=1e-9):
                return t, r, s
        except (KeyError, TypeError, ValueError):
            pass
    return decompose(world)


def _own_flags(obj: ObjectSpec, node: dict) -> None:
    """The mirror, receiver and shadow flags an export stored in ``extras.planefx``."""
    mine = (node.get("extras") or {}).get("planefx") or {}
    for key in ("mirror", "shadow_receiver", "casts_shadow"):
        if isinstance(mine.get(key), bool):
            setattr(obj, key, mine[key])


def _unique(names: set[str], base: str, part: int | None) -> str:
    name = base if part is None else f"{base}.{part}"
    k, out = 2, name
    while out in names:
        out, k = f"{name}#{k}", k + 1
    names.add(out)
    return out


def _mesh_file(out: Imported, stem: str, soup) -> str:
    rel = f"meshes/{stem}_{len([f for f in out.files if f.startswith('meshes/')])}.glb"
    out.files[rel] = mesh_glb(*soup)
    return rel


def _material(doc, out: Imported, stem: str, mat, images: dict, drop) -> MaterialSpec:
    """BLEND: alpha as given; OPAQUE: alpha 1 (a texture's alpha set to 1); MASK: alpha
    thresholded at alphaCutoff (0 or 1, per texel for a texture)."""
    spec = MaterialSpec(color=tuple(float(c) for c in mat.color), alpha=mat.alpha)
    if mat.mode == "OPAQUE":
        spec.alpha = 1.0
    elif mat.mode == "MASK":
        spec.alpha = 1.0 if (mat.texture is not None or mat.alpha >= mat.cutoff) else 0.0
    if mat.texture is not None:
        src = doc.json["textures"][mat.texture].get("source")
        if src is None:
            drop.add("textures without a source image")
            return spec
        spec.wrap, spec.filter = sampler_of(doc, mat.texture)
        key = (src, mat.mode, mat.alpha if mat.mode == "MASK" else None, mat.cutoff)
        if key not in images:
            images[key] = _image_file(doc, out, stem, src, mat, len(images))
        spec.texture = images[key]
    return spec


def _image_file(doc, out: Imported, stem: str, src: int, mat, k: int) -> str:
    """The image's file in ``textures/``: its own bytes, or a PNG with the alpha OPAQUE or
    MASK asks for."""
    data = doc.image_bytes(src)
    rgba = decode_image(data, f"{doc.file}: $.images[{src}]", doc.limits)
    jpeg = data[:3] == b"\xff\xd8\xff"
    if mat.mode != "BLEND" and (rgba[..., 3] < 255).any():
        rgba = rgba.copy()
        if mat.mode == "OPAQUE":
            rgba[..., 3] = 255
        else:
            keep = rgba[..., 3] / 255.0 * mat.alpha >= mat.cutoff
            rgba[..., 3] = np.where(keep, 255, 0)
        data, jpeg = _png(rgba), False
    rel = f"textures/{stem}_{k}.{'jpg' if jpeg else 'png'}"
    out.files[rel] = data
    return rel


def _png(rgba: np.ndarray) -> bytes:
    from PIL import Image
    buf = io.BytesIO()
    Image.fromarray(rgba, "RGBA").save(buf, format="PNG")
    return buf.getvalue()


def _mark_planes(out: Imported, planes) -> None:
    """Flat, smooth, metallic primitives become mirrors; flat ones facing up (within 5°)
    covering half the scene's extent in x and z become shadow receivers (a mirror may be
    both)."""
    if not planes:
        return
    lo = np.min([(s[0] @ w[:3, :3].T + w[:3, 3]).min(axis=0) for _, s, w, _ in planes], axis=0)
    hi = np.max([(s[0] @ w[:3, :3].T + w[:3, 3]).max(axis=0) for _, s, w, _ in planes], axis=0)
    for obj, soup, world, mat in planes:
        p, nrm, _ = transformed(world, *soup)
        mesh = Mesh("import:plane", p, nrm)
        if not meshplanes.is_planar(mesh):
            continue
        n, _ = meshplanes.mesh_plane(mesh)
        if mat.metallic >= 0.9 and mat.roughness <= 0.1:
            obj.mirror = True
            obj.material.alpha = min(obj.material.alpha, MIRROR_ALPHA)
        ext = p.max(axis=0) - p.min(axis=0)
        if n[1] > math.cos(math.radians(5)) and (ext[[0, 2]] >= 0.5 * (hi - lo)[[0, 2]]).all():
            obj.shadow_receiver = True


def _has_area(p: np.ndarray) -> bool:
    tri = p.reshape(-1, 3, 3)
    return bool(len(tri)) and bool(
        (np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1) > 0).any())


def _box_corners(p: np.ndarray) -> np.ndarray:
    lo, hi = p.min(axis=0), p.max(axis=0)
    return np.array([[(hi if (i >> k) & 1 else lo)[k] for k in range(3)] for i in range(8)])


def _scene_extras(project: Project, extras: dict) -> None:
    """planefx's own scene values an export stored (background, ambient)."""
    bg = extras.get("background")
    if isinstance(bg, list) and len(bg) == 3 and all(isinstance(x, (int, float)) for x in bg):
        project.background = tuple(float(min(max(x, 0), 1)) for x in bg)
    amb = extras.get("ambient")
    if isinstance(amb, (int, float)) and not isinstance(amb, bool):
        project.ambient = float(min(max(amb, 0.0), 1.0))

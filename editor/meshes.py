"""Build :class:`passes.frame.Mesh` triangle soups from mesh specs (SPEC "Primitives", "Normals").

Every mesh is in local coordinates, one row per triangle corner, corners counter-clockwise seen
from outside, with unit per-corner normals:

- ``plane``: x in [-sx/2, sx/2], z in [-sz/2, sz/2], y = 0; two triangles CCW seen from +Y;
  normal +Y.
- ``box``: ``trimesh.creation.box(extents)``, flat face normals.
- ``sphere``: ``trimesh.creation.icosphere(subdivisions, radius)``, normals normalize(p).
- ``cylinder``: ``trimesh.creation.cylinder`` rotated -90 degrees about X (axis local +Y);
  side normals normalize(x, 0, z), cap normals the face normal.
- ``torus``: ``trimesh.creation.torus`` rotated the same way (ring in local XZ); normals
  normalize(p - c), c the nearest point of the ring's centre circle.
- a file: ``trimesh.load(path, force="mesh")`` relative to the project directory;
  trimesh's ``vertex_normals``.

Built meshes are cached by content (:attr:`Mesh.key`): building the same spec twice returns the
same object, so GPU buffers can be shared.
"""
from __future__ import annotations

import json
import os
from collections import OrderedDict
from pathlib import Path

import numpy as np

from planefx.passes.frame import Mesh
from planefx.passes.math3d import DegenerateError

from .scene import PRIMITIVES, MeshSpec

__all__ = ["MeshLoadError", "build_mesh", "mesh_key", "mesh_plane", "plane_deviation",
           "fit_deviation", "is_planar", "clear_cache", "PLANAR_TOLERANCE"]

#: Planar means every vertex within this fraction of the bounding-box diagonal from the plane.
PLANAR_TOLERANCE = 1e-6

_CACHE_SIZE = 1024
_cache: OrderedDict[str, Mesh] = OrderedDict()
_plane_cache: dict[str, tuple[np.ndarray, float]] = {}


class MeshLoadError(ValueError):
    """A mesh file is missing or trimesh cannot load it; ``reason`` says which, in words."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


def clear_cache() -> None:
    _cache.clear()
    _plane_cache.clear()


def _spec_dict(spec) -> dict:
    return spec.to_dict() if isinstance(spec, MeshSpec) else dict(spec)


def _resolve(file: str, base_dir) -> Path:
    p = Path(file)
    return p if p.is_absolute() else Path(base_dir) / p


def mesh_key(spec, base_dir=".") -> str:
    """Content key of a mesh spec: ``primitive:<name>:<canonical JSON>`` or
    ``file:<absolute path>:<mtime_ns>:<size>``. Raises :class:`MeshLoadError` for a missing file."""
    d = _spec_dict(spec)
    if "file" in d:
        path = _resolve(d["file"], base_dir).resolve()
        try:
            st = path.stat()
        except OSError as e:
            raise MeshLoadError(f"cannot read {d['file']!r} ({e.strerror})") from None
        return f"file:{path}:{st.st_mtime_ns}:{st.st_size}"
    prim = d.get("primitive")
    params = {k: v for k, v in d.items() if k != "primitive"}
    for k, p in PRIMITIVES.get(prim, {}).items():
        params.setdefault(k, p.default)
    canon = {k: ([float(x) for x in v] if isinstance(v, (list, tuple))
                 else (int(v) if PRIMITIVES[prim][k].kind == "count" else float(v)))
             for k, v in sorted(params.items())}
    return f"primitive:{prim}:{json.dumps(canon, sort_keys=True, separators=(',', ':'))}"


def build_mesh(spec, base_dir=".") -> Mesh:
    """The :class:`Mesh` of ``spec`` (a :class:`MeshSpec` or its dict form), cached by content.

    ``base_dir`` is the directory a relative ``file`` resolves against. Raises
    :class:`MeshLoadError` for a missing or unloadable file, ValueError for an unknown primitive.
    """
    key = mesh_key(spec, base_dir)
    mesh = _cache.get(key)
    if mesh is not None:
        _cache.move_to_end(key)
        return mesh
    d = _spec_dict(spec)
    if "file" in d:
        positions, normals = _file_mesh(_resolve(d["file"], base_dir), d["file"])
    else:
        prim = d.get("primitive")
        if prim not in PRIMITIVES:
            raise ValueError(f"unknown primitive {prim!r}; expected one of {', '.join(PRIMITIVES)}")
        params = {k: d.get(k, p.default) for k, p in PRIMITIVES[prim].items()}
        positions, normals = _BUILDERS[prim](**params)
    positions = np.ascontiguousarray(positions, dtype=np.float64)
    normals = np.ascontiguousarray(normals, dtype=np.float64)
    positions.flags.writeable = False
    normals.flags.writeable = False
    mesh = Mesh(key=key, positions=positions, normals=normals)
    _cache[key] = mesh
    if len(_cache) > _CACHE_SIZE:
        old, _ = _cache.popitem(last=False)
        _plane_cache.pop(old, None)
    return mesh


# --- primitives -------------------------------------------------------------------------------

def _corners(vertices, faces):
    return np.asarray(vertices, dtype=np.float64)[np.asarray(faces).reshape(-1)]


def _face_normals(positions):
    tri = positions.reshape(-1, 3, 3)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return n / np.where(length == 0.0, 1.0, length)


def _flat_normals(positions):
    return np.repeat(_face_normals(positions), 3, axis=0)


def _x_minus_90(v):
    """Rotate points (N, 3) by -90 degrees about X, exactly: (x, y, z) -> (x, z, -y); +Z -> +Y."""
    v = np.asarray(v, dtype=np.float64)
    return np.stack([v[:, 0], v[:, 2], -v[:, 1]], axis=1)


def _unit(v):
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _drop_degenerate(positions):
    tri = positions.reshape(-1, 3, 3)
    area2 = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    return tri[area2 > 0].reshape(-1, 3)


def _plane(size):
    hx, hz = size[0] / 2.0, size[1] / 2.0
    a, b, c, d = (-hx, 0, -hz), (-hx, 0, hz), (hx, 0, hz), (hx, 0, -hz)
    # Seen from +Y (looking down -Y, x right, z towards the viewer's bottom) a -> b -> c is CCW:
    # (b - a) x (c - a) = (0, 0, sz) x (sx, 0, sz) = (0, sx*sz, 0), along +Y.
    positions = np.array([a, b, c, a, c, d], dtype=np.float64)
    normals = np.tile([0.0, 1.0, 0.0], (6, 1))
    return positions, normals


def _box(extents):
    import trimesh
    m = trimesh.creation.box(extents=[float(e) for e in extents])
    p = _drop_degenerate(_corners(m.vertices, m.faces))
    return p, _flat_normals(p)


def _sphere(radius, subdivisions):
    import trimesh
    m = trimesh.creation.icosphere(subdivisions=int(subdivisions), radius=float(radius))
    p = _drop_degenerate(_corners(m.vertices, m.faces))
    return p, _unit(p)


def _cylinder(radius, height, sections):
    import trimesh
    m = trimesh.creation.cylinder(radius=float(radius), height=float(height),
                                  sections=int(sections))
    p = _drop_degenerate(_x_minus_90(_corners(m.vertices, m.faces)))
    fn = _face_normals(p)
    cap = np.abs(fn[:, 1]) > 0.5  # cap faces are horizontal, side faces vertical
    n = _flat_normals(p)
    side = np.repeat(~cap, 3)
    radial = p[side] * np.array([1.0, 0.0, 1.0])
    n[side] = _unit(radial)
    return p, n


def _torus(major_radius, minor_radius, major_sections, minor_sections):
    import trimesh
    m = trimesh.creation.torus(major_radius=float(major_radius),
                               minor_radius=float(minor_radius),
                               major_sections=int(major_sections),
                               minor_sections=int(minor_sections))
    p = _drop_degenerate(_x_minus_90(_corners(m.vertices, m.faces)))
    c = _unit(p * np.array([1.0, 0.0, 1.0])) * float(major_radius)
    return p, _unit(p - c)


_BUILDERS = {"plane": _plane, "box": _box, "sphere": _sphere, "cylinder": _cylinder,
             "torus": _torus}


def _file_mesh(path: Path, shown: str):
    import trimesh
    if not path.is_file():
        reason = "Is a directory" if path.is_dir() else os.strerror(2)
        raise MeshLoadError(f"cannot read {shown!r} ({reason})")
    try:
        m = trimesh.load(str(path), force="mesh")
    except Exception as e:  # trimesh raises many kinds for bad files
        msg = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise MeshLoadError(f"trimesh cannot load {shown!r} ({msg})") from None
    faces = np.asarray(getattr(m, "faces", np.zeros((0, 3))))
    if len(faces) == 0:
        raise MeshLoadError(f"trimesh cannot load {shown!r} (no triangles in it)")
    vertices = np.asarray(m.vertices, dtype=np.float64)
    if not np.all(np.isfinite(vertices)):
        raise MeshLoadError(f"{shown!r} has non-finite vertex coordinates")
    vn = np.asarray(m.vertex_normals, dtype=np.float64)
    positions = vertices[faces.reshape(-1)]
    normals = vn[faces.reshape(-1)]
    # trimesh gives zero normals to unreferenced / degenerate vertices: use the face normal.
    length = np.linalg.norm(normals, axis=1)
    bad = ~(length > 0) | ~np.isfinite(length)
    if bad.any():
        normals[bad] = _flat_normals(positions)[bad]
        length = np.linalg.norm(normals, axis=1)
    normals = normals / np.where(length == 0.0, 1.0, length)[:, None]
    keep = np.repeat(np.linalg.norm(normals.reshape(-1, 3, 3), axis=2).min(axis=1) > 0, 3)
    return positions[keep], normals[keep]


# --- planes ---------------------------------------------------------------------------------

def mesh_plane(mesh: Mesh) -> tuple[np.ndarray, float]:
    """Local plane ``(n, d)`` (n·x + d = 0, n unit) of a planar mesh.

    +Y through the origin for a ``plane`` primitive, else the area-weighted face normal through
    the mean corner. Raises :class:`passes.math3d.DegenerateError` when the area-weighted normal
    is zero (no area, or faces cancelling).
    """
    cached = _plane_cache.get(mesh.key)
    if cached is not None:
        return cached[0].copy(), cached[1]
    if mesh.key.startswith("primitive:plane:"):
        n, d = np.array([0.0, 1.0, 0.0]), 0.0
    else:
        tri = mesh.positions.reshape(-1, 3, 3)
        s = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]).sum(axis=0)
        length = float(np.linalg.norm(s))
        scale = float(np.abs(mesh.positions).max()) if len(mesh.positions) else 0.0
        if not length > 1e-12 * max(scale, 1e-300) ** 2:
            raise DegenerateError("the mesh has no plane normal (zero area-weighted normal)")
        n = s / length
        d = -float(n @ mesh.positions.mean(axis=0))
    _plane_cache[mesh.key] = (n, d)
    return n.copy(), d


def plane_deviation(mesh: Mesh) -> tuple[float, float]:
    """``(max distance of a vertex from mesh_plane(mesh), tolerance)``; the tolerance is
    :data:`PLANAR_TOLERANCE` times the local bounding-box diagonal."""
    n, d = mesh_plane(mesh)
    p = mesh.positions
    diag = float(np.linalg.norm(p.max(axis=0) - p.min(axis=0)))
    return float(np.abs(p @ n + d).max()), PLANAR_TOLERANCE * diag


def fit_deviation(mesh: Mesh) -> tuple[float, float]:
    """Like :func:`plane_deviation` but against the least-squares plane of the vertices (needs
    no face normal): tells a closed, non-planar mesh from a flat one whose faces cancel."""
    p = mesh.positions
    c = p - p.mean(axis=0)
    diag = float(np.linalg.norm(p.max(axis=0) - p.min(axis=0)))
    normal = np.linalg.svd(c, full_matrices=False)[2][-1]
    return float(np.abs(c @ normal).max()), PLANAR_TOLERANCE * diag


def is_planar(mesh: Mesh) -> bool:
    """Every vertex within 1e-6 of the bounding-box diagonal from :func:`mesh_plane`."""
    try:
        dev, tol = plane_deviation(mesh)
    except DegenerateError:
        return False
    return dev <= tol

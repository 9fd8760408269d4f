"""Build :class:`passes.frame.Mesh` triangle soups from mesh specs (SPEC "Primitives", "Normals").

Every mesh is in local coordinates, one row per triangle corner, corners counter-clockwise seen
from outside, with unit per-corner normals:

- ``plane``: x in [-sx/2, sx/2], z in [-sz/2, sz/2], y = 0; two triangles CCW seen from +Y;
  normal +Y.
- ``box``: ``trimesh.creation.box(extents)``'s triangles, flat face normals (the
  primitives' triangles are :mod:`editor.primitives`': trimesh's, built without importing it).
- ``sphere``: ``trimesh.creation.icosphere(subdivisions, radius)``'s, normals normalize(p).
- ``cylinder``: ``trimesh.creation.cylinder`` rotated -90 degrees about X (axis local +Y);
  side normals normalize(x, 0, z), cap normals the face normal.
- ``torus``: ``trimesh.creation.torus`` rotated the same way (ring in local XZ); normals
  normalize(p - c), c the nearest point of the ring's centre circle.
- a file: one of :data:`MESH_FORMATS`, read with :func:`editor.inputs.read_bounded` (a
  regular file, at most the ``mesh_bytes`` budget) and given to
  ``trimesh.load(..., force="mesh")`` as bytes, so it cannot pull in other files (an OBJ's
  material library, a glTF's buffers); trimesh's ``vertex_normals``. What the file's header
  promises is checked against its body and the budgets first (:mod:`editor.meshcounts`). NaN or infinite
  coordinates, faces naming vertices that are not there and meshes over the
  ``mesh_triangles`` budget are refused before trimesh processes the mesh; trimesh's own
  messages are not repeated (they can quote the file).

Every mesh is checked once built: triangles of zero area are dropped, and a mesh with none
left is refused (a primitive too small to have area, a file of degenerate faces). Warnings of
numpy and trimesh about such meshes are silenced: the refusal says what is wrong.

Built meshes are cached by content (:attr:`Mesh.key`): building the same spec twice returns the
same object while anything still uses it (a frame, an item), so GPU buffers can be shared. The
cache holds the meshes nothing uses any more only within a small budget of triangles
(:data:`RECENT_TRIANGLES`, the latest first): an editor whose edits make a new mesh each time
keeps a bounded amount of memory.
"""
from __future__ import annotations

import contextlib
import functools
import io
import json
import threading
import warnings
import weakref
from collections import OrderedDict
from pathlib import Path

import numpy as np

from planefx.passes.frame import Mesh
from planefx.passes.limits import DEFAULT_LIMITS, Limits
from planefx.passes.validate import InputError, quote

from .gltf_scene import mesh_file_soup
from .inputs import InputFileError, mesh_path, read_bounded
from . import meshplanes, primitives
from .meshcounts import mesh_file_problem
from .scene import MAX_MAGNITUDE, PRIMITIVES, MeshSpec, primitive_triangles

__all__ = ["MeshLoadError", "build_mesh", "mesh_key", "clear_cache", "held",
           "MESH_FORMATS", "RECENT_TRIANGLES"]

#: Planar means every vertex within this fraction of the bounding-box diagonal from the plane.
#: Mesh file formats read (by the file's suffix); archives are not. glTF is read by
#: :mod:`editor.gltf` (its structure checked before anything is allocated; buffers and images it
#: names must lie beside it in the project's folder), the others by trimesh.
MESH_FORMATS = ("obj", "stl", "ply", "off", "glb", "gltf")
#: Triangles of unused meshes the cache keeps (about 72 MB), the most recently used first.
RECENT_TRIANGLES = 500_000

_cache: "weakref.WeakValueDictionary[str, Mesh]" = weakref.WeakValueDictionary()
_recent: OrderedDict[str, Mesh] = OrderedDict()
_holds: list[list[Mesh]] = []
#: the triangles of the meshes in ``_recent``
_recent_triangles = 0
_recent_lock = threading.Lock()


class MeshLoadError(ValueError):
    """A mesh cannot be built: a file missing, unreadable or refused, a mesh over budget or
    with no area; ``reason`` says which, in words."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


def clear_cache() -> None:
    global _recent_triangles
    with _recent_lock:
        _cache.clear()
        _recent.clear()
        _recent_triangles = 0
    meshplanes.clear_cache()


@contextlib.contextmanager
def held():
    """Keep every mesh built inside the block alive until it ends (so loading a project and
    then building its frame builds each mesh once, however large)."""
    hold: list[Mesh] = []
    _holds.append(hold)
    try:
        yield hold
    finally:
        _holds.remove(hold)


def _remember(mesh: Mesh) -> None:
    global _recent_triangles
    for hold in _holds:
        hold.append(mesh)
    with _recent_lock:
        if _recent and next(reversed(_recent)) == mesh.key:  # the latest already
            return
        _cache[mesh.key] = mesh
        if mesh.key not in _recent:
            _recent_triangles += mesh.triangle_count
        _recent[mesh.key] = mesh
        _recent.move_to_end(mesh.key)
        while _recent_triangles > RECENT_TRIANGLES and len(_recent) > 1:
            _, old = _recent.popitem(last=False)
            _recent_triangles -= old.triangle_count


def _spec_dict(spec) -> dict:
    return spec.to_dict() if isinstance(spec, MeshSpec) else dict(spec)


def _resolve(file: str, base_dir) -> Path:
    try:
        return mesh_path(file, base_dir, allow_outside=True)
    except InputFileError as e:
        raise MeshLoadError(f"cannot read {quote(file)} ({e.reason})") from None


def mesh_key(spec, base_dir=".") -> str:
    """Content key of a mesh spec: ``primitive:<name>:<canonical JSON>`` or
    ``file:<absolute path>:<mtime_ns>:<size>``. Raises :class:`MeshLoadError` for a missing file."""
    d = _spec_dict(spec)
    if "file" in d:
        path = _resolve(d["file"], base_dir)
        try:
            st = path.stat()
        except OSError as e:
            raise MeshLoadError(f"cannot read {quote(d['file'])} ({e.strerror})") from None
        return f"file:{path}:{st.st_mtime_ns}:{st.st_size}"
    prim = d.get("primitive")
    try:
        given = tuple(sorted((k, tuple(v) if isinstance(v, (list, tuple)) else v)
                             for k, v in d.items() if k != "primitive"))
        hash(given)
    except TypeError:  # a value that is not a number, or not hashable (an array)
        return _primitive_key.__wrapped__(prim, d.items())
    return _primitive_key(prim, given)


@functools.lru_cache(maxsize=8192)
def _primitive_key(prim, given) -> str:
    """:func:`mesh_key` of primitive ``prim`` with the parameters ``given`` ((key, value)
    pairs): kept for the specs seen lately (a project's 5000 planes share one)."""
    params = {k: v for k, v in given if k != "primitive"}
    for k, p in PRIMITIVES.get(prim, {}).items():
        params.setdefault(k, p.default)
    canon = {k: ([float(x) for x in v] if isinstance(v, (list, tuple))
                 else (int(v) if PRIMITIVES[prim][k].kind == "count" else float(v)))
             for k, v in sorted(params.items())}
    return f"primitive:{prim}:{json.dumps(canon, sort_keys=True, separators=(',', ':'))}"


def build_mesh(spec, base_dir=".", *, limits: Limits = DEFAULT_LIMITS) -> Mesh:
    """The :class:`Mesh` of ``spec`` (a :class:`MeshSpec` or its dict form), cached by content.

    ``base_dir`` is the directory a relative ``file`` resolves against (this does not confine
    it: the project loader does, :func:`editor.inputs.mesh_path`). Raises
    :class:`MeshLoadError` for a file that is missing, unreadable or refused, a mesh over the
    ``mesh_triangles`` budget of ``limits`` or with no triangle of non-zero area;
    ValueError for an unknown primitive.
    """
    key = mesh_key(spec, base_dir)
    mesh = _cache.get(key)
    if mesh is not None:
        _remember(mesh)
        return mesh
    d = _spec_dict(spec)
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        uvs = None
        if "file" in d:
            positions, normals, uvs = _file_mesh(_resolve(d["file"], base_dir), d["file"],
                                                 limits, base_dir)
        else:
            prim = d.get("primitive")
            if prim not in PRIMITIVES:
                raise ValueError(f"unknown primitive {quote(str(prim))}; expected one of "
                                 f"{', '.join(PRIMITIVES)}")
            params = {k: d.get(k, p.default) for k, p in PRIMITIVES[prim].items()}
            count = primitive_triangles(prim, params)
            if count > limits.mesh_triangles:
                raise MeshLoadError(limits.over("mesh_triangles", f"{count} triangles"))
            positions, normals = _BUILDERS[prim](**params)
        positions, normals, uvs = _checked(positions, normals, uvs)
    for a in (positions, normals, uvs):
        if a is not None:
            a.flags.writeable = False
    mesh = Mesh(key=key, positions=positions, normals=normals, uvs=uvs)
    _remember(mesh)
    return mesh


def _checked(positions, normals, uvs=None):
    """Drop triangles of zero area or without finite unit normals (and their UVs); refuse a
    mesh with none left."""
    positions = np.ascontiguousarray(positions, dtype=np.float64)
    normals = np.ascontiguousarray(normals, dtype=np.float64)
    tri = positions.reshape(-1, 3, 3)
    area2 = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    ok = (area2 > 0) & np.isfinite(area2)
    ok &= np.isfinite(normals.reshape(-1, 9)).all(axis=1)
    if uvs is not None:
        uvs = np.ascontiguousarray(uvs, dtype=np.float64)
        ok &= np.isfinite(uvs.reshape(-1, 6)).all(axis=1)
    if not ok.all():
        keep = np.repeat(ok, 3)
        positions, normals = positions[keep], normals[keep]
        uvs = None if uvs is None else uvs[keep]
    if len(positions) == 0:
        raise MeshLoadError("has no triangle of non-zero area (too small, or every face is "
                            "degenerate)")
    return positions, normals, uvs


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
    p = _drop_degenerate(_corners(*primitives.box([float(e) for e in extents])))
    return p, _flat_normals(p)


def _sphere(radius, subdivisions):
    p = _drop_degenerate(_corners(*primitives.icosphere(int(subdivisions), float(radius))))
    return p, _unit(p)


def _cylinder(radius, height, sections):
    v, f = primitives.cylinder(float(radius), float(height), int(sections))
    p = _drop_degenerate(_x_minus_90(_corners(v, f)))
    fn = _face_normals(p)
    cap = np.abs(fn[:, 1]) > 0.5  # cap faces are horizontal, side faces vertical
    n = _flat_normals(p)
    side = np.repeat(~cap, 3)
    radial = p[side] * np.array([1.0, 0.0, 1.0])
    n[side] = _unit(radial)
    return p, n


def _torus(major_radius, minor_radius, major_sections, minor_sections):
    v, f = primitives.torus(float(major_radius), float(minor_radius), int(major_sections),
                            int(minor_sections))
    p = _drop_degenerate(_x_minus_90(_corners(v, f)))
    c = _unit(p * np.array([1.0, 0.0, 1.0])) * float(major_radius)
    return p, _unit(p - c)


_BUILDERS = {"plane": _plane, "box": _box, "sphere": _sphere, "cylinder": _cylinder,
             "torus": _torus}


def _file_mesh(path: Path, shown: str, limits: Limits, base_dir):
    """``(positions, normals, uvs or None)`` of a mesh file (trimesh, imported only here, reads
    OBJ, PLY, OFF and STL: its import costs about 1 s of CPU; glTF is read by planefx)."""
    fmt = Path(shown).suffix.lower().lstrip(".")  # the format is the name as written
    if fmt not in MESH_FORMATS:
        raise MeshLoadError(f"cannot load {quote(shown)}: {quote(fmt) if fmt else 'no suffix'} "
                            f"is not a mesh format planefx reads ({', '.join(MESH_FORMATS)})")
    if fmt in ("glb", "gltf"):
        try:
            return mesh_file_soup(path, shown, limits, project_dir=base_dir)
        except InputError as e:
            raise MeshLoadError(f"{quote(shown)}: " + (f"{e.json_path}: " if e.json_path
                                                        else "") + e.reason) from None
    try:
        data = read_bounded(path, "mesh_bytes", limits)
    except InputFileError as e:
        raise MeshLoadError(f"{quote(shown)}: {e.reason}") from None
    problem = mesh_file_problem(data, fmt, limits)
    if problem:
        raise MeshLoadError(f"{quote(shown)} {problem}")
    import trimesh
    try:
        m = trimesh.load(io.BytesIO(data), file_type=fmt, force="mesh", process=False)
        faces = np.asarray(getattr(m, "faces", np.zeros((0, 3))))
        vertices = np.asarray(m.vertices, dtype=np.float64)
    except Exception as e:  # trimesh raises many kinds; its words may quote the file
        raise MeshLoadError(f"trimesh cannot load {quote(shown)} as {fmt.upper()} "
                            f"({type(e).__name__})") from None
    if len(faces) == 0:
        raise MeshLoadError(f"trimesh cannot load {quote(shown)} (no triangles in it)")
    if len(faces) > limits.mesh_triangles:
        raise MeshLoadError(f"{quote(shown)}: "
                            + limits.over("mesh_triangles", f"{len(faces)} triangles"))
    if faces.ndim != 2 or faces.shape[1] != 3 or faces.min() < 0 or faces.max() >= len(vertices):
        raise MeshLoadError(f"{quote(shown)} has a face naming a vertex that is not there")
    if not np.all(np.isfinite(vertices)):
        raise MeshLoadError(f"{quote(shown)} has non-finite vertex coordinates (NaN or "
                            f"infinity)")
    if np.abs(vertices).max() > MAX_MAGNITUDE:
        raise MeshLoadError(f"{quote(shown)} has a vertex coordinate of "
                            f"{np.abs(vertices).max():.3g} (at most {MAX_MAGNITUDE:g})")
    try:
        m.process()  # what trimesh.load does by default: merged vertices, smooth normals
        faces = np.asarray(m.faces)
        vertices = np.asarray(m.vertices, dtype=np.float64)
        vn = np.asarray(m.vertex_normals, dtype=np.float64)
        uv = _vertex_uvs(m, len(vertices))
    except Exception as e:
        raise MeshLoadError(f"trimesh cannot process {quote(shown)} ({type(e).__name__})"
                            ) from None
    if len(faces) == 0:
        raise MeshLoadError(f"{quote(shown)} has no triangle of non-zero area")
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
    uvs = None if uv is None else uv[faces.reshape(-1)][keep]
    return positions[keep], normals[keep], uvs


def _vertex_uvs(m, count: int):
    """Per-vertex UVs of a trimesh mesh (OBJ ``vt``; trimesh keeps vertices with different
    UVs apart), v flipped from OBJ's (up from the image's bottom) to planefx's (down from its
    top); None without them."""
    uv = getattr(getattr(m, "visual", None), "uv", None)
    if uv is None:
        return None
    uv = np.asarray(uv, dtype=np.float64)
    if uv.shape != (count, 2) or not np.isfinite(uv).all():
        return None
    return np.stack([uv[:, 0], 1.0 - uv[:, 1]], axis=1)

"""Mirror and receiver planes. A mirror's plane is shown as a point P and a normal V, a
receiver's as n·x + d = 0 (N and d). P is the centre of the mesh's bounding box projected onto
its plane, carried into the world. Editing the plane moves the object (a translation for P or
d; for the normal, a rotation about P taking the old normal to the new one, the smallest one
for turns up to 90°, see :func:`rotation_between`); editing the transform moves the plane,
since the plane is always computed from the transform."""
from __future__ import annotations

import math

import numpy as np

from planefx.passes import math3d

from .. import meshes, meshplanes
from ..build import world_from_local
from ..scene import ObjectSpec
from ..state import AppState
from .edits import num, object_named, record, tidy_vec, vec


def object_plane(obj: ObjectSpec, base_dir=".") -> tuple[np.ndarray, np.ndarray, float]:
    """``(P, N, d)`` of a planar object in world space: P the centre of its mesh's bounding
    box projected onto its plane, N the unit normal (the side it reflects/receives on), and
    N·x + d = 0."""
    mesh = meshes.build_mesh(obj.mesh, base_dir)
    n, d = meshplanes.mesh_plane(mesh)
    lo, hi = mesh.positions.min(axis=0), mesh.positions.max(axis=0)
    c = (lo + hi) / 2.0
    anchor = c - (n @ c + d) * n
    m = world_from_local(obj)
    p = (m @ np.array([*anchor, 1.0]))[:3]
    normal = math3d.normalize(math3d.normal_matrix(m) @ n, what="plane normal")
    return p, normal, -float(normal @ p)


def rotation_between(a, b) -> np.ndarray:
    """A rotation (3, 3) taking unit vector ``a`` to unit vector ``b``: the smallest one when
    ``a·b`` >= 0; otherwise a half turn (about an axis perpendicular to ``a``) followed by the
    smallest rotation from ``-a`` to ``b``, which stays accurate up to opposite vectors."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    if float(a @ b) < 0.0:
        helper = np.eye(3)[int(np.argmin(np.abs(a)))]
        u = math3d.normalize(np.cross(a, helper))
        return rotation_between(-a, b) @ (2.0 * np.outer(u, u) - np.eye(3))
    v = np.cross(a, b)
    k = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return np.eye(3) + k + k @ k / (1.0 + float(a @ b))


def euler_xyz_deg(r) -> tuple[float, float, float]:
    """Angles (degrees, about X then Y then Z) of a rotation matrix R = Rz · Ry · Rx."""
    r = np.asarray(r, dtype=np.float64)
    cy = math.hypot(r[2, 1], r[2, 2])
    b = math.atan2(-r[2, 0], cy)  # atan2, not asin: exact near ±90° too
    if cy > 1e-9:
        a = math.atan2(r[2, 1], r[2, 2])
        c = math.atan2(r[1, 0], r[0, 0])
    else:  # gimbal lock: Y = ±90°, put the whole remaining turn into X
        a = math.atan2(-r[1, 2], r[1, 1])
        c = 0.0
    return tuple(round(math.degrees(x), 9) + 0.0 for x in (a, b, c))


def rotation_of(deg_xyz) -> np.ndarray:
    """(3, 3) rotation Rz · Ry · Rx of angles in degrees about X, then Y, then Z (a
    transform's ``rotation_deg``)."""
    rx, ry, rz = (math.radians(x) for x in deg_xyz)
    return (math3d.rotation_z(rz) @ math3d.rotation_y(ry) @ math3d.rotation_x(rx))[:3, :3]


def _planar(state: AppState, name: str, flag: str) -> ObjectSpec:
    obj = object_named(state, name)
    if not getattr(obj, flag):
        what = "a mirror" if flag == "mirror" else "a shadow receiver"
        raise ValueError(f"{name!r} is not {what}")
    return obj


def _move_plane(state: AppState, obj: ObjectSpec, point, normal, label: str, merge) -> bool:
    """Move ``obj`` so its plane point is ``point`` and its normal ``normal`` (unit)."""
    p_old, n_old, _ = object_plane(obj, state.project.base_dir)
    q = rotation_between(n_old, normal)
    t_old = np.array(obj.transform.translation)
    rot = euler_xyz_deg(q @ rotation_of(obj.transform.rotation_deg))
    t_raw = np.asarray(point) - q @ (p_old - t_old)
    t_new = tidy_vec(t_raw, max(1.0, float(np.max(np.abs(t_raw)))))
    if rot == tuple(obj.transform.rotation_deg) and np.allclose(t_new, t_old, rtol=0, atol=1e-12):
        return False
    record(state, label, merge)
    obj.transform.rotation_deg = rot
    obj.transform.translation = t_new
    state.changed()
    return True


def _unit(v, what: str) -> np.ndarray:
    try:
        return math3d.normalize(vec(v, 3, what), what=what)
    except math3d.DegenerateError:
        raise ValueError(f"{what} must not be zero, got {list(v)!r}") from None


def mirror_plane(state: AppState, name: str) -> tuple[np.ndarray, np.ndarray]:
    """The mirror's plane as (point P, unit normal V), world space."""
    p, n, _ = object_plane(_planar(state, name, "mirror"), state.project.base_dir)
    return p, n


def set_mirror_plane(state: AppState, name: str, point=None, normal=None) -> bool:
    """Move the mirror so that its plane passes through ``point`` P with normal ``normal`` V
    (either may be None: keep it). V need not be unit length but must not be zero."""
    obj = _planar(state, name, "mirror")
    p, n, _ = object_plane(obj, state.project.base_dir)
    p_new = np.array(vec(point, 3, "plane point")) if point is not None else p
    n_new = _unit(normal, "plane normal") if normal is not None else n
    return _move_plane(state, obj, p_new, n_new, f"plane of {name}", ("plane", name))


def receiver_plane(state: AppState, name: str) -> tuple[np.ndarray, float]:
    """The receiver's plane as (unit normal N, d) with N·x + d = 0, world space."""
    _, n, d = object_plane(_planar(state, name, "shadow_receiver"), state.project.base_dir)
    return n, d


def set_receiver_plane(state: AppState, name: str, normal=None, d=None) -> bool:
    """Move the receiver so its plane is N·x + d = 0 (either may be None: keep it). A new N is
    reached by rotating about the object's plane point, then it slides along N to ``d``."""
    obj = _planar(state, name, "shadow_receiver")
    p, n, d_old = object_plane(obj, state.project.base_dir)
    n_new = _unit(normal, "plane normal") if normal is not None else n
    d_new = num(d, "d") if d is not None else d_old
    p_new = p - (n_new @ p + d_new) * n_new
    return _move_plane(state, obj, p_new, n_new, f"plane of {name}", ("plane", name))

"""Every edit the editor can make, as a function over :class:`~editor.state.AppState`.

Each edit validates its input first (TypeError for wrong kinds, ValueError for bad values,
quoting the value), then records an undo snapshot, then changes the project and bumps
``state.version``. An edit that changes nothing records nothing. GUI callbacks are one line
calling one of these; tests call them directly, with no window.

Planes: a mirror's plane is shown as a point P and a normal V, a receiver's as n·x + d = 0
(N and d). P is the centre of the mesh's bounding box projected onto its plane, carried into
the world. Editing the plane moves the object (a translation for P or d; for the normal, a
rotation about P taking the old normal to the new one, the smallest one for turns up to 90°,
see :func:`rotation_between`); editing the transform moves the plane, since the plane is
always computed from the transform.

Camera navigation (orbit, pan, zoom, frame) edits ``project.camera`` (it is saved with the
project) and is undoable too: one undo step per mouse gesture.
"""
from __future__ import annotations

import copy
import functools
import math
import re
from dataclasses import replace
from pathlib import Path

import numpy as np

from planefx.passes import math3d

from . import meshes
from .build import build_frame, world_from_local
from .project import ProjectError, load_project, save_project
from .scene import (BUILTIN_PASSES, PRIMITIVES, SORT_MODES, LightSpec, MeshSpec, ObjectSpec,
                    Project, TransformSpec)
from .state import AppState, ExportRequest, Prompt, Selection, Snapshot

MAX_SIZE_PX = 16384
FLAGS = ("mirror", "shadow_receiver", "casts_shadow")


# --- checking input -------------------------------------------------------------------------

def _vec(value, n: int, what: str) -> tuple[float, ...]:
    try:
        v = tuple(float(x) for x in value)
    except TypeError:
        raise TypeError(f"{what} must be {n} numbers, got {value!r}") from None
    if len(v) != n:
        raise ValueError(f"{what} must have {n} components, got {value!r}")
    if not all(math.isfinite(x) for x in v):
        raise ValueError(f"{what} must be finite, got {value!r}")
    return v


def _num(value, what: str, *, lo: float | None = None, hi: float | None = None,
         gt: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise TypeError(f"{what} must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{what} must be finite, got {value!r}")
    if lo is not None and v < lo or hi is not None and v > hi:
        raise ValueError(f"{what} must be in [{lo:g}, {hi:g}], got {value!r}")
    if gt is not None and not v > gt:
        raise ValueError(f"{what} must be > {gt:g}, got {value!r}")
    return v


def _color(value, what: str = "color") -> tuple[float, float, float]:
    c = _vec(value, 3, what)
    if not all(0.0 <= x <= 1.0 for x in c):
        raise ValueError(f"{what} components must be in [0, 1], got {value!r}")
    return c


def _bool(value, what: str) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{what} must be true or false, got {value!r}")
    return bool(value)


def _name(value) -> str:
    if not isinstance(value, str):
        raise TypeError(f"a name must be a string, got {value!r}")
    if not value.strip():
        raise ValueError("a name must not be empty")
    return value.strip()


# --- the edit protocol ----------------------------------------------------------------------

def _record(state: AppState, label: str, merge=None) -> None:
    """Remember the state before an edit (joins an open gesture of the same ``merge`` key)."""
    state.history.record(label, state.project, state.selection,
                         frozenset(state.disabled_passes), merge)


def _set(state: AppState, target, attr: str, value, label: str, merge=None) -> bool:
    """Set ``target.attr = value`` as an undoable edit; False (and nothing recorded) when it
    already has that value."""
    if getattr(target, attr) == value:
        return False
    _record(state, label, merge)
    setattr(target, attr, value)
    state.changed()
    return True


def _obj(state: AppState, name: str) -> ObjectSpec:
    try:
        return state.project.object(name)
    except KeyError:
        raise ValueError(f"no object named {name!r}") from None


def _light(state: AppState, name: str) -> LightSpec:
    for li in state.project.lights:
        if li.name == name:
            return li
    raise ValueError(f"no light named {name!r}")


def _taken(project: Project) -> set[str]:
    return {o.name for o in project.objects} | {li.name for li in project.lights}


def unique_name(project: Project, base: str) -> str:
    """``base`` if no object or light has that name, else ``base.001``, ``base.002``..."""
    taken = _taken(project)
    base = re.sub(r"\.\d{3}$", "", base) or "object"
    if base not in taken:
        return base
    i = 1
    while f"{base}.{i:03d}" in taken:
        i += 1
    return f"{base}.{i:03d}"


def seal(state: AppState) -> None:
    """End the current gesture (mouse released): the next edit is a new undo step."""
    state.history.seal()


def _restore(state: AppState, snap: Snapshot) -> None:
    path = state.project.path
    state.project = snap.project
    state.project.path = path
    state.selection = snap.selection
    state.disabled_passes = set(snap.disabled)
    state.history.seal()
    state.changed()


def _current(state: AppState, label: str) -> Snapshot:
    return Snapshot(label, state.project, state.selection, frozenset(state.disabled_passes))


def undo(state: AppState) -> bool:
    """Go back one edit (or gesture); False when there is nothing to undo."""
    if not state.history.undo:
        return False
    snap = state.history.undo.pop()
    state.history.redo.append(_current(state, snap.label))
    _restore(state, snap)
    state.status = f"undid {snap.label}"
    return True


def redo(state: AppState) -> bool:
    """Redo the last undone edit; False when there is nothing to redo."""
    if not state.history.redo:
        return False
    snap = state.history.redo.pop()
    state.history.undo.append(_current(state, snap.label))
    _restore(state, snap)
    state.status = f"redid {snap.label}"
    return True


# --- selection ------------------------------------------------------------------------------

def select(state: AppState, kind: str | None, name: str | None = None) -> None:
    """Select an object or light by name, the camera (``kind`` "camera"), or nothing."""
    if kind == "object":
        _obj(state, name)
    elif kind == "light":
        _light(state, name)
    elif kind == "camera":
        name = None
    elif kind is not None:
        raise ValueError(f"cannot select a {kind!r}; expected object, light or camera")
    sel = Selection(kind, name if kind else None)
    if sel != state.selection:
        state.selection = sel
        state.changed()


# --- objects --------------------------------------------------------------------------------

def rename(state: AppState, old: str, new: str) -> bool:
    """Rename the object or light ``old``; names are unique across objects and lights."""
    new = _name(new)
    if new == old:
        return False
    if new in _taken(state.project):
        raise ValueError(f"the name {new!r} is already taken")
    target = next((o for o in state.project.objects if o.name == old), None) or _light(state, old)
    _record(state, f"rename {old} to {new}")
    target.name = new
    if state.selection.name == old:
        state.selection = replace(state.selection, name=new)
    state.changed()
    return True


def set_color(state: AppState, name: str, color) -> bool:
    obj = _obj(state, name)
    c = _color(color)
    return _set(state, obj.material, "color", c, f"color of {name}", ("color", name))


def set_alpha(state: AppState, name: str, alpha) -> bool:
    """Material alpha in [0, 1] (on a mirror: the weight of its own colour)."""
    obj = _obj(state, name)
    a = _num(alpha, "alpha", lo=0.0, hi=1.0)
    return _set(state, obj.material, "alpha", a, f"alpha of {name}", ("alpha", name))


def set_translation(state: AppState, name: str, xyz) -> bool:
    obj = _obj(state, name)
    return _set(state, obj.transform, "translation", _vec(xyz, 3, "translation"),
                f"move {name}", ("translation", name))


def set_rotation(state: AppState, name: str, deg_xyz) -> bool:
    """Rotation in degrees about world X, then Y, then Z."""
    obj = _obj(state, name)
    return _set(state, obj.transform, "rotation_deg", _vec(deg_xyz, 3, "rotation_deg"),
                f"rotate {name}", ("rotation", name))


def set_scale(state: AppState, name: str, xyz) -> bool:
    obj = _obj(state, name)
    s = _vec(xyz, 3, "scale")
    if not all(x > 0 for x in s):
        raise ValueError(f"scale components must be > 0, got {xyz!r}")
    return _set(state, obj.transform, "scale", s, f"scale {name}", ("scale", name))


def set_flag(state: AppState, name: str, flag: str, value) -> bool:
    """``mirror``, ``shadow_receiver`` or ``casts_shadow``; mirrors and receivers must have a
    planar mesh."""
    obj = _obj(state, name)
    if flag not in FLAGS:
        raise ValueError(f"unknown flag {flag!r}; expected one of {', '.join(FLAGS)}")
    value = _bool(value, flag)
    if flag != "casts_shadow" and value and not obj.planar:
        mesh = meshes.build_mesh(obj.mesh, state.project.base_dir)
        if not meshes.is_planar(mesh):
            what = "a mirror" if flag == "mirror" else "a shadow receiver"
            raise ValueError(f"{name!r} cannot be {what}: its mesh is not planar")
    if flag == "casts_shadow" and value == obj.casts_shadow_effective:
        return False
    return _set(state, obj, flag, value, f"{flag.replace('_', ' ')} of {name}")


def set_mesh_param(state: AppState, name: str, key: str, value) -> bool:
    """A primitive's parameter (``radius``, ``size``, ``sections``...), checked as the loader
    checks it."""
    obj = _obj(state, name)
    table = PRIMITIVES.get(obj.mesh.primitive or "")
    if table is None or key not in table:
        raise ValueError(f"{name!r} has no mesh parameter {key!r}")
    p = table[key]
    if p.kind == "length":
        v = _num(value, key, gt=0.0)
    elif p.kind in ("lengths2", "lengths3"):
        v = _vec(value, 2 if p.kind == "lengths2" else 3, key)
        if not all(x > 0 for x in v):
            raise ValueError(f"{key} components must be > 0, got {value!r}")
    else:
        v = int(_num(value, key, lo=p.lo, hi=p.hi))
    params = dict(obj.mesh.params, **{key: v})
    if obj.mesh.primitive == "torus" and not params["minor_radius"] < params["major_radius"]:
        raise ValueError("minor_radius must be < major_radius")
    if params[key] == obj.mesh.params.get(key):
        return False
    _record(state, f"{key} of {name}", ("mesh", name, key))
    obj.mesh = MeshSpec(primitive=obj.mesh.primitive, params=params)
    state.changed()
    return True


def add_primitive(state: AppState, primitive: str) -> str:
    """Add a primitive with default parameters at the camera's target; selects and returns
    its name."""
    if primitive not in PRIMITIVES:
        raise ValueError(f"unknown primitive {primitive!r}; expected one of "
                         f"{', '.join(PRIMITIVES)}")
    name = unique_name(state.project, primitive)
    obj = ObjectSpec(name=name, mesh=MeshSpec.of(primitive),
                     transform=TransformSpec(translation=tuple(state.project.camera.target)))
    return _add_object(state, obj, f"add {name}")


def import_mesh(state: AppState, path) -> str:
    """Add an object whose mesh is the file at ``path`` (any format trimesh loads; stored
    relative to the project's directory when the project has been saved)."""
    path = Path(path).resolve()
    shown = str(path)
    if state.project.path is not None:
        try:
            shown = path.relative_to(state.project.base_dir.resolve()).as_posix()
        except ValueError:
            pass
    spec = MeshSpec.from_file(shown)
    try:
        meshes.build_mesh(spec, state.project.base_dir)
    except meshes.MeshLoadError as e:
        raise ValueError(e.reason) from None
    name = unique_name(state.project, path.stem or "mesh")
    obj = ObjectSpec(name=name, mesh=spec,
                     transform=TransformSpec(translation=tuple(state.project.camera.target)))
    return _add_object(state, obj, f"import {path.name}")


def _add_object(state: AppState, obj: ObjectSpec, label: str) -> str:
    _record(state, label)
    state.project.objects.append(obj)
    state.selection = Selection("object", obj.name)
    state.changed()
    return obj.name


def add_light(state: AppState, directional: bool = False) -> str:
    """Add a white light (a point light above the camera target, or a directional one from
    above); selects and returns its name."""
    name = unique_name(state.project, "light")
    t = state.project.camera.target
    pos = (0.3, 1.0, 0.4, 0.0) if directional else (t[0] + 2.0, t[1] + 4.0, t[2] + 2.0, 1.0)
    _record(state, f"add {name}")
    state.project.lights.append(LightSpec(name=name, position=pos))
    state.selection = Selection("light", name)
    state.changed()
    return name


def delete(state: AppState, kind: str, name: str) -> None:
    """Delete an object or a light."""
    if kind == "object":
        obj = _obj(state, name)
        _record(state, f"delete {name}")
        state.project.objects.remove(obj)
    elif kind == "light":
        li = _light(state, name)
        _record(state, f"delete {name}")
        state.project.lights.remove(li)
    else:
        raise ValueError(f"cannot delete the {kind}; select an object or a light")
    if state.selection == Selection(kind, name):
        state.selection = Selection()
    state.changed()


def duplicate(state: AppState, kind: str, name: str) -> str:
    """Copy an object (moved by half a unit along +X so it shows) or a light; selects the
    copy and returns its name."""
    new = unique_name(state.project, name)
    if kind == "object":
        copy_ = copy.deepcopy(_obj(state, name))
        copy_.name = new
        t = copy_.transform.translation
        copy_.transform.translation = (t[0] + 0.5, t[1], t[2])
        return _add_object(state, copy_, f"duplicate {name}")
    if kind == "light":
        li = copy.deepcopy(_light(state, name))
        li.name = new
        _record(state, f"duplicate {name}")
        state.project.lights.append(li)
        state.selection = Selection("light", new)
        state.changed()
        return new
    raise ValueError(f"cannot duplicate the {kind}; select an object or a light")


def delete_selected(state: AppState) -> None:
    s = state.selection
    if s.kind in ("object", "light"):
        delete(state, s.kind, s.name)


def duplicate_selected(state: AppState) -> str | None:
    s = state.selection
    if s.kind in ("object", "light"):
        return duplicate(state, s.kind, s.name)
    return None


# --- planes ---------------------------------------------------------------------------------

def object_plane(obj: ObjectSpec, base_dir=".") -> tuple[np.ndarray, np.ndarray, float]:
    """``(P, N, d)`` of a planar object in world space: P the centre of its mesh's bounding
    box projected onto its plane, N the unit normal (the side it reflects/receives on), and
    N·x + d = 0."""
    mesh = meshes.build_mesh(obj.mesh, base_dir)
    n, d = meshes.mesh_plane(mesh)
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


def _rotation3(obj: ObjectSpec) -> np.ndarray:
    rx, ry, rz = (math.radians(x) for x in obj.transform.rotation_deg)
    return (math3d.rotation_z(rz) @ math3d.rotation_y(ry) @ math3d.rotation_x(rx))[:3, :3]


def _planar(state: AppState, name: str, flag: str) -> ObjectSpec:
    obj = _obj(state, name)
    if not getattr(obj, flag):
        what = "a mirror" if flag == "mirror" else "a shadow receiver"
        raise ValueError(f"{name!r} is not {what}")
    return obj


def _move_plane(state: AppState, obj: ObjectSpec, point, normal, label: str, merge) -> bool:
    """Move ``obj`` so its plane point is ``point`` and its normal ``normal`` (unit)."""
    p_old, n_old, _ = object_plane(obj, state.project.base_dir)
    q = rotation_between(n_old, normal)
    t_old = np.array(obj.transform.translation)
    rot = euler_xyz_deg(q @ _rotation3(obj))
    t_new = tuple(float(x) + 0.0 for x in np.asarray(point) - q @ (p_old - t_old))
    if rot == tuple(obj.transform.rotation_deg) and np.allclose(t_new, t_old, rtol=0, atol=1e-12):
        return False
    _record(state, label, merge)
    obj.transform.rotation_deg = rot
    obj.transform.translation = t_new
    state.changed()
    return True


def _unit(v, what: str) -> np.ndarray:
    try:
        return math3d.normalize(_vec(v, 3, what), what=what)
    except math3d.DegenerateError:
        raise ValueError(f"{what} must not be zero, got {v!r}") from None


def mirror_plane(state: AppState, name: str) -> tuple[np.ndarray, np.ndarray]:
    """The mirror's plane as (point P, unit normal V), world space."""
    p, n, _ = object_plane(_planar(state, name, "mirror"), state.project.base_dir)
    return p, n


def set_mirror_plane(state: AppState, name: str, point=None, normal=None) -> bool:
    """Move the mirror so that its plane passes through ``point`` P with normal ``normal`` V
    (either may be None: keep it). V need not be unit length but must not be zero."""
    obj = _planar(state, name, "mirror")
    p, n, _ = object_plane(obj, state.project.base_dir)
    p_new = np.array(_vec(point, 3, "plane point")) if point is not None else p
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
    d_new = _num(d, "d") if d is not None else d_old
    p_new = p - (n_new @ p + d_new) * n_new
    return _move_plane(state, obj, p_new, n_new, f"plane of {name}", ("plane", name))


# --- lights ---------------------------------------------------------------------------------

def set_light_position(state: AppState, name: str, xyz) -> bool:
    """A point light's position, or a directional light's direction towards the light."""
    li = _light(state, name)
    v = _vec(xyz, 3, "light position")
    if li.directional and not any(v):
        raise ValueError("a directional light needs a non-zero direction")
    return _set(state, li, "position", (*v, li.position[3]), f"move {name}",
                ("light position", name))


def set_light_directional(state: AppState, name: str, directional) -> bool:
    """Switch between a point light (w = 1) and a directional one (w = 0, xyz the direction
    towards the light; a zero xyz becomes straight up)."""
    li = _light(state, name)
    directional = _bool(directional, "directional")
    xyz = li.position[:3]
    if directional and not any(xyz):
        xyz = (0.0, 1.0, 0.0)
    return _set(state, li, "position", (*xyz, 0.0 if directional else 1.0),
                f"{'directional' if directional else 'point'} {name}")


def set_light_color(state: AppState, name: str, color) -> bool:
    li = _light(state, name)
    return _set(state, li, "color", _color(color, "light color"), f"color of {name}",
                ("light color", name))


def set_light_intensity(state: AppState, name: str, intensity) -> bool:
    li = _light(state, name)
    return _set(state, li, "intensity", _num(intensity, "intensity", lo=0.0, hi=1e6),
                f"intensity of {name}", ("intensity", name))


# --- scene and camera -----------------------------------------------------------------------

def set_background(state: AppState, color) -> bool:
    return _set(state, state.project, "background", _color(color, "background"), "background",
                ("background",))


def set_ambient(state: AppState, ambient) -> bool:
    return _set(state, state.project, "ambient", _num(ambient, "ambient", lo=0.0, hi=1.0),
                "ambient", ("ambient",))


def set_camera(state: AppState, **fields) -> bool:
    """Set camera fields: ``eye``, ``target``, ``up`` (3 numbers), ``fov_y_deg`` (0..180),
    ``near`` (> 0) < ``far``."""
    cam = copy.deepcopy(state.project.camera)
    for key, value in fields.items():
        if key in ("eye", "target", "up"):
            setattr(cam, key, _vec(value, 3, key))
        elif key == "fov_y_deg":
            cam.fov_y_deg = _num(value, "fov_y", gt=0.0)
            if not cam.fov_y_deg < 180.0:
                raise ValueError(f"fov_y must be < 180, got {value!r}")
        elif key in ("near", "far"):
            setattr(cam, key, _num(value, key, gt=0.0))
        else:
            raise ValueError(f"unknown camera field {key!r}")
    if not cam.far > cam.near:
        raise ValueError(f"far ({cam.far:g}) must be > near ({cam.near:g})")
    view = np.subtract(cam.target, cam.eye)
    if not np.linalg.norm(view) > 0:
        raise ValueError("the camera target must differ from its eye")
    if not np.linalg.norm(np.cross(view, cam.up)) > 1e-9 * np.linalg.norm(view):
        raise ValueError("the camera up vector must not be parallel to the view direction")
    return _set(state, state.project, "camera", cam, "camera", ("camera", tuple(sorted(fields))))


def _basis(up) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    u = math3d.normalize(up, what="camera up")
    helper = np.eye(3)[int(np.argmin(np.abs(u)))]
    e1 = math3d.normalize(helper - (helper @ u) * u)
    return e1, u, np.cross(e1, u)


def orbit(state: AppState, dx_px: float, dy_px: float) -> bool:
    """Turn the camera about its target: dragging right turns the scene right, dragging down
    looks from higher up. Elevation stays within ±89° of the horizon."""
    cam = state.project.camera
    k = state.view.orbit_rad_per_px
    e1, u, e2 = _basis(cam.up)
    off = np.subtract(cam.eye, cam.target)
    dist = float(np.linalg.norm(off))
    x, y, z = off @ e1, off @ u, off @ e2
    azimuth = math.atan2(z, x) + float(dx_px) * k
    elevation = math.atan2(y, math.hypot(x, z)) + float(dy_px) * k
    elevation = max(-math.radians(89.0), min(math.radians(89.0), elevation))
    new = dist * (math.cos(elevation) * (math.cos(azimuth) * e1 + math.sin(azimuth) * e2)
                  + math.sin(elevation) * u)
    eye = tuple(float(a) for a in np.add(cam.target, new))
    return _set(state, cam, "eye", eye, "orbit", "camera")


def _screen_axes(cam) -> tuple[np.ndarray, np.ndarray, float]:
    f = math3d.normalize(np.subtract(cam.target, cam.eye))
    r = math3d.normalize(np.cross(f, cam.up))
    return r, np.cross(r, f), float(np.linalg.norm(np.subtract(cam.target, cam.eye)))


def pan(state: AppState, dx_px: float, dy_px: float) -> bool:
    """Slide the camera and its target in the view plane so the scene follows the mouse
    (at the target's depth)."""
    cam = state.project.camera
    r, up, dist = _screen_axes(cam)
    h = max(1, state.view.size_px[1])
    per_px = 2.0 * dist * math.tan(math.radians(cam.fov_y_deg) / 2.0) / h
    delta = (-float(dx_px) * r + float(dy_px) * up) * per_px
    new = copy.deepcopy(cam)
    new.eye = tuple(float(a) for a in np.add(cam.eye, delta))
    new.target = tuple(float(a) for a in np.add(cam.target, delta))
    return _set(state, state.project, "camera", new, "pan", "camera")


def zoom(state: AppState, steps: float) -> bool:
    """Move the camera towards its target (``steps`` > 0, one per wheel notch) or away."""
    cam = state.project.camera
    off = np.subtract(cam.eye, cam.target)
    dist = float(np.linalg.norm(off))
    new_dist = min(max(dist * state.view.zoom_per_step ** float(steps), 1e-3), 1e6)
    eye = tuple(float(a) for a in np.add(cam.target, off * (new_dist / dist)))
    return _set(state, cam, "eye", eye, "zoom", "camera")


def frame_scene(state: AppState) -> bool:
    """Aim the camera at the centre of the scene's bounding box, from the current direction,
    close enough that the bounding sphere fills the view."""
    frame = build_frame(state.project, state.view.size_px)
    if not frame.items:
        state.status = "nothing to frame: the scene is empty"
        return False
    lo = np.min([it.bounds[0] for it in frame.items], axis=0)
    hi = np.max([it.bounds[1] for it in frame.items], axis=0)
    centre, radius = (lo + hi) / 2.0, max(float(np.linalg.norm(hi - lo)) / 2.0, 1e-3)
    cam = state.project.camera
    w, h = state.view.size_px
    half_y = math.radians(cam.fov_y_deg) / 2.0
    half = min(half_y, math.atan(math.tan(half_y) * w / h))
    direction = math3d.normalize(np.subtract(cam.eye, cam.target))
    new = copy.deepcopy(cam)
    new.target = tuple(float(a) for a in centre)
    new.eye = tuple(float(a) for a in centre + direction * (radius / math.sin(half) * 1.05))
    state.history.seal()
    changed = _set(state, state.project, "camera", new, "frame the scene")
    state.history.seal()
    return changed


# --- passes ---------------------------------------------------------------------------------

def set_pass_enabled(state: AppState, name: str, enabled) -> bool:
    """Switch a pass on or off. Built-in effect passes and plugins store this in the project;
    passes the file has no switch for (``opaque``) are switched for this session only."""
    enabled = _bool(enabled, "enabled")
    p = state.project.passes
    if name in BUILTIN_PASSES:
        return _set(state, getattr(p, name), "enabled", enabled,
                    f"{'enable' if enabled else 'disable'} {name}")
    if name == "opaque":
        if (name not in state.disabled_passes) == enabled:
            return False
        _record(state, f"{'enable' if enabled else 'disable'} {name}")
        (state.disabled_passes.discard if enabled else state.disabled_passes.add)(name)
        state.changed()
        return True
    settings = p.plugins.get(name)
    if settings is not None and settings.get("enabled", True) == enabled:
        return False
    _record(state, f"{'enable' if enabled else 'disable'} {name}")
    if settings is None:
        p.plugins[name] = {"enabled": enabled}
    else:
        settings["enabled"] = enabled
    state.changed()
    return True


@functools.lru_cache(maxsize=1)
def plugin_registry():
    """The plugin passes found on this machine (:func:`passes.registry.discover`, once)."""
    from planefx.passes.registry import discover
    return discover()


def pass_enabled(state: AppState, name: str) -> bool:
    """Is pass ``name`` switched on (in the project, or for this session)?"""
    p = state.project.passes
    if name in BUILTIN_PASSES:
        return getattr(p, name).enabled
    if name in p.plugins:
        return bool(p.plugins[name].get("enabled", True))
    if name == "opaque":
        return name not in state.disabled_passes
    return False  # a plugin the project does not name is off (see frame_plugins)


def plugin_settings(state: AppState, name: str) -> dict:
    """Plugin ``name``'s settings as it will render with them (defaults filled in)."""
    from planefx.passes.registry import validate_settings
    return validate_settings(plugin_registry()[name].cls,
                             state.project.passes.plugins.get(name, {}), name=name)


def frame_plugins(project: Project) -> dict[str, dict]:
    """The plugin settings to render ``project`` with: its own, and every other discovered
    plugin switched off (so an installed plugin the project does not name stays out of the
    picture, as in ``planefx render``)."""
    out = {name: {"enabled": False} for name in plugin_registry().names()}
    out.update(copy.deepcopy(project.passes.plugins))
    return out


def render_frame(project: Project, size_px=None):
    """The :class:`passes.frame.Frame` the editor renders ``project`` with (at ``size_px``,
    default the camera's size): :func:`editor.build.build_frame` with :func:`frame_plugins`.
    Used for the viewport and for PNG export alike."""
    frame = build_frame(project, size_px)
    frame.passes.plugins = frame_plugins(project)
    return frame


def set_plugin_setting(state: AppState, name: str, key: str, value) -> bool:
    """One setting of plugin pass ``name``, checked against its ``settings_schema`` (a
    choice given as its text is mapped back to the choice)."""
    if key == "enabled":
        return set_pass_enabled(state, name, value)
    reg = plugin_registry()
    if name not in reg:
        raise ValueError(f"no plugin pass named {name!r} is installed")
    from planefx.passes.registry import validate_settings
    field = next((f for f in reg.settings_for_editor(name) if f["key"] == key), None)
    if field is None:
        raise ValueError(f"plugin pass {name!r} has no setting {key!r}")
    if field["kind"] == "choice":
        value = next((c for c in field["choices"] if str(c) == str(value)), value)
    if isinstance(value, tuple):
        value = list(value)
    current = state.project.passes.plugins.get(name, {"enabled": True})
    new = {**copy.deepcopy(current), key: copy.deepcopy(value)}
    validate_settings(reg[name].cls, new, name=name)  # PluginSettingsError is a ValueError
    if current.get(key) == value:
        return False
    _record(state, f"{name} {key}", ("plugin", name, key))
    state.project.passes.plugins[name] = new
    state.changed()
    return True


def set_plugin_text(state: AppState, name: str, key: str, kind: str, text: str) -> bool:
    """A text or list-of-text setting typed in a text field (lists comma-separated)."""
    if kind == "list":
        return set_plugin_setting(state, name, key, [t.strip() for t in text.split(",")
                                                     if t.strip()])
    return set_plugin_setting(state, name, key, text)


def set_stencil_clip(state: AppState, pass_name: str, on) -> bool:
    """Confine the reflection to its mirror / the shadow to its receiver (``pass_name``
    "reflection" or "shadow")."""
    if pass_name not in ("reflection", "shadow"):
        raise ValueError(f"stencil clipping belongs to reflection or shadow, not {pass_name!r}")
    on = _bool(on, "stencil_clip")
    return _set(state, getattr(state.project.passes, pass_name), "stencil_clip", on,
                f"{pass_name} stencil clip {'on' if on else 'off'}")


def set_stitching(state: AppState, enabled=None, factor=None, units=None) -> bool:
    """The shadow pass's stitching offset: glPolygonOffset(factor, units) on or off."""
    so = copy.deepcopy(state.project.passes.shadow.stitching_offset)
    if enabled is not None:
        so.enabled = _bool(enabled, "stitching_offset.enabled")
    if factor is not None:
        so.factor = _num(factor, "factor")
    if units is not None:
        so.units = _num(units, "units")
    return _set(state, state.project.passes.shadow, "stitching_offset", so, "stitching offset",
                ("stitching", enabled is None))


def set_sort(state: AppState, mode: str) -> bool:
    if mode not in SORT_MODES:
        raise ValueError(f"sort must be one of {', '.join(SORT_MODES)}, got {mode!r}")
    return _set(state, state.project.passes.transparent, "sort", mode, f"sort {mode}")


def set_shadow_color(state: AppState, color) -> bool:
    return _set(state, state.project.passes.shadow, "color", _color(color, "shadow color"),
                "shadow color", ("shadow color",))


def set_shadow_alpha(state: AppState, alpha) -> bool:
    return _set(state, state.project.passes.shadow, "alpha",
                _num(alpha, "shadow alpha", lo=0.0, hi=1.0), "shadow alpha", ("shadow alpha",))


# --- files ----------------------------------------------------------------------------------

def starter_project() -> Project:
    """What File > New gives: the default camera, one white key light, no objects."""
    return Project(lights=[LightSpec(name="key", position=(4.0, 8.0, 3.0, 1.0))])


def _replace_project(state: AppState, project: Project) -> None:
    state.project = project
    state.saved = copy.deepcopy(project)
    state.selection = Selection()
    state.history.undo.clear()
    state.history.redo.clear()
    state.history.seal()
    state.disabled_passes.clear()
    state.changed()


def new_project(state: AppState) -> None:
    """Start an unsaved starter project (no guard: see :func:`guarded`)."""
    _replace_project(state, starter_project())
    state.status = "new project"


def open_project(state: AppState, path) -> bool:
    """Load the project at ``path``. A bad file leaves everything as it was and tells the
    user the loader's one line (file, JSON path, reason); returns False then."""
    try:
        project = load_project(Path(path))
        _check_plugins(project, Path(path))
    except ProjectError as e:
        state.tell(str(e))
        return False
    _replace_project(state, project)
    state.status = f"opened {Path(path).name}"
    problem = state.recent.add(Path(path))
    if problem:
        state.status += f" (recent files: {problem})"
    return True


def _check_plugins(project: Project, path: Path) -> None:
    """Plugin settings are checked against the installed plugins' schemas, as
    ``planefx render`` does; a bad one is a :class:`ProjectError`."""
    from planefx.passes.registry import PluginSettingsError, validate_settings
    reg = plugin_registry()
    for name, raw in project.passes.plugins.items():
        if name in reg:
            try:
                validate_settings(reg[name].cls, raw, name=name)
            except PluginSettingsError as e:
                raise ProjectError(str(path), e.json_path, e.reason) from None


def dismiss_message(state: AppState) -> None:
    """The user has read the oldest message."""
    if state.messages:
        state.messages.pop(0)
        state.changed()


def save(state: AppState) -> bool:
    """Save to the project's file; with none yet, ask for a name (``state.dialog``)."""
    if state.project.path is None:
        state.dialog = "save_as"
        state.changed()
        return False
    return save_as(state, state.project.path)


def save_as(state: AppState, path) -> bool:
    """Save atomically to ``path`` (".json" added when it has no suffix); a failure (e.g. no
    permission) leaves the old file and is told to the user."""
    path = Path(path)
    if not path.suffix:
        path = path.with_suffix(".json")
    try:
        save_project(state.project, path)
    except OSError as e:
        state.tell(f"{path}: cannot save ({e.strerror or e})")
        return False
    state.mark_saved()
    state.status = f"saved {path}"
    problem = state.recent.add(path)
    if problem:
        state.status += f" (recent files: {problem})"
    then, state.after_save = state.after_save, None
    if then is not None:
        _run(state, then)
    return True


def export_png(state: AppState, path, size_px, samples: int = 0) -> ExportRequest:
    """Queue a headless render of the project at ``size_px`` (width, height) with ``samples``
    MSAA (0 like ``planefx render``), written as PNG to ``path`` (".png" added when missing);
    the app hands it to the render thread."""
    w, h = (int(_num(v, "size", lo=1, hi=MAX_SIZE_PX)) for v in _vec(size_px, 2, "size"))
    samples = int(_num(samples, "samples", lo=0, hi=64))
    path = Path(path)
    if path.suffix.lower() != ".png":
        path = path.with_name(path.name + ".png")
    if not path.parent.is_dir():
        raise ValueError(f"{path}: cannot write (no such directory)")
    req = ExportRequest(path=path, size_px=(w, h), samples=samples)
    state.exports.append(req)
    state.changed()
    return req


_OPS = {"new": new_project, "open": open_project,
        "quit": lambda state: setattr(state, "quit_requested", True)}


def _run(state: AppState, then: tuple) -> None:
    op, *args = then
    _OPS[op](state, *args)


def guarded(state: AppState, op: str, *args) -> bool:
    """Run ``op`` ("new", "open" with a path, "quit") now if there is nothing unsaved, else
    ask first (``state.prompt``; answer with :func:`answer_prompt`). True if it ran."""
    if op not in _OPS:
        raise ValueError(f"unknown operation {op!r}")
    if state.dirty:
        what = {"new": "starting a new project", "open": f"opening {args[0] if args else ''}",
                "quit": "quitting"}[op]
        state.prompt = Prompt(f"The project has unsaved changes. Save them before {what}?",
                              (op, *args))
        state.changed()
        return False
    _run(state, (op, *args))
    return True


def answer_prompt(state: AppState, choice: str) -> None:
    """``save`` (then continue; asks for a file name first when there is none), ``discard``
    (continue without saving) or ``cancel``."""
    prompt, state.prompt = state.prompt, None
    state.changed()
    if prompt is None or choice == "cancel":
        return
    if choice == "discard":
        _run(state, prompt.then)
    elif choice == "save":
        if state.project.path is None:
            state.after_save = prompt.then
            state.dialog = "save_as"
        elif save(state):
            _run(state, prompt.then)
    else:
        raise ValueError(f"answer must be save, discard or cancel, got {choice!r}")


def show_light_handles(state: AppState, on) -> None:
    """Draw the lights' handles over the viewport (a view preference, not an edit)."""
    state.view.show_light_handles = _bool(on, "show_light_handles")
    state.changed()


def request_dialog(state: AppState, dialog: str | None) -> None:
    """Ask the GUI to show a file dialog: "open", "save_as", "import" or "export" (None:
    close)."""
    state.dialog = dialog
    state.changed()

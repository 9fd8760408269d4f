"""The scene's background and ambient light, the camera's fields, and navigation: orbit,
pan, zoom, frame the scene or the selection, "Set Camera to View". Navigation moves the
viewport's view camera (``state.view.camera``, :mod:`.view`): it is no edit (never undone,
never saved, the project stays clean); navigating while looking through the project's camera
goes on with the view camera from there. Positions it computes are kept to 12 significant
digits of the camera's distance (:func:`.edits.tidy`)."""
from __future__ import annotations

import copy
import math

import numpy as np

from planefx.passes import math3d

from ..build import build_frame
from ..project import parse_camera
from ..scene import Project
from ..state import AppState
from .edits import checked, declared, set_attr, tidy_vec
from .view import leave_camera_view

_CAMERA_FIELDS = ("eye", "target", "up", "fov_y_deg", "near", "far")


def set_scene(state: AppState, key: str, value) -> bool:
    """The scene's field ``key`` (``background``, ``ambient``: any declared in
    :class:`~editor.scene.Project` but the camera, which :func:`set_camera` sets)."""
    if key == "camera":
        raise ValueError("set the camera with set_camera")
    return set_attr(state, state.project, key, declared(Project, key, value), key, (key,))


def set_background(state: AppState, color) -> bool:
    return set_scene(state, "background", color)


def set_ambient(state: AppState, ambient) -> bool:
    return set_scene(state, "ambient", ambient)


def set_camera(state: AppState, **fields) -> bool:
    """Set camera fields (``eye``, ``target``, ``up``, ``fov_y_deg``, ``near``, ``far``),
    checked together as the project file's ``camera`` is."""
    cam = copy.deepcopy(state.project.camera)
    for key, value in fields.items():
        if key not in _CAMERA_FIELDS:
            raise ValueError(f"unknown camera field {key!r}")
        setattr(cam, key, value)
    new = checked(cam.to_json(), "camera", parse_camera)
    return set_attr(state, state.project, "camera", new, "camera",
                    ("camera", tuple(sorted(fields))))


def _basis(up) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    u = math3d.normalize(up, what="camera up")
    helper = np.eye(3)[int(np.argmin(np.abs(u)))]
    e1 = math3d.normalize(helper - (helper @ u) * u)
    return e1, u, np.cross(e1, u)


def _move_view(state: AppState, new) -> bool:
    """Put the view camera at ``new`` (no undo step, the project unchanged)."""
    if new == state.view.camera:
        return False
    state.view.camera = new
    state.changed()
    return True


def orbit(state: AppState, dx_px: float, dy_px: float) -> bool:
    """Turn the view about its target around world Y: dragging right turns the scene right,
    dragging down looks from higher up. Elevation stays within ±89° of the horizon (from a
    top or bottom view the first drag leaves the pole on the side the screen's up shows)."""
    leave_camera_view(state)
    cam = state.view.camera
    k = state.view.orbit_rad_per_px
    e1, u, e2 = _basis((0.0, 1.0, 0.0))
    off = np.subtract(cam.eye, cam.target)
    dist = float(np.linalg.norm(off))
    x, y, z = off @ e1, off @ u, off @ e2
    if math.hypot(x, z) < 1e-9 * dist:  # straight above or below: the azimuth the up shows
        x, z = -float(np.asarray(cam.up) @ e1) * np.sign(y), -float(np.asarray(cam.up) @ e2) \
            * np.sign(y)
    azimuth = math.atan2(z, x) + float(dx_px) * k
    elevation = math.atan2(y, math.hypot(x, z)) + float(dy_px) * k
    elevation = max(-math.radians(89.0), min(math.radians(89.0), elevation))
    new = dist * (math.cos(elevation) * (math.cos(azimuth) * e1 + math.sin(azimuth) * e2)
                  + math.sin(elevation) * u)
    view = copy.deepcopy(cam)
    view.eye, view.up = tidy_vec(np.add(cam.target, new), dist), (0.0, 1.0, 0.0)
    return _move_view(state, view)


def pan(state: AppState, dx_px: float, dy_px: float) -> bool:
    """Slide the view and its target in the view plane so the scene follows the mouse
    (at the target's depth)."""
    leave_camera_view(state)
    cam = state.view.camera
    r, up, _, dist = math3d.camera_axes(cam.eye, cam.target, cam.up)
    per_px = math3d.world_per_pixel(dist, math.radians(cam.fov_y_deg), state.view.size_px[1])
    delta = (-float(dx_px) * r + float(dy_px) * up) * per_px
    new = copy.deepcopy(cam)
    new.eye = tidy_vec(np.add(cam.eye, delta), dist)
    new.target = tidy_vec(np.add(cam.target, delta), dist)
    return _move_view(state, new)


def zoom(state: AppState, steps: float) -> bool:
    """Move the view towards its target (``steps`` > 0, one per wheel notch) or away."""
    leave_camera_view(state)
    cam = state.view.camera
    off = np.subtract(cam.eye, cam.target)
    dist = float(np.linalg.norm(off))
    new_dist = min(max(dist * state.view.zoom_per_step ** float(steps), 1e-3), 1e6)
    new = copy.deepcopy(cam)
    new.eye = tidy_vec(np.add(cam.target, off * (new_dist / dist)), new_dist)
    return _move_view(state, new)


def _frame_box(state: AppState, lo, hi, label: str) -> bool:
    """Aim at the centre of the box ``lo``..``hi`` from the current direction, close enough
    that its bounding sphere fills the view (the view camera: no edit)."""
    leave_camera_view(state)
    centre, radius = (lo + hi) / 2.0, max(float(np.linalg.norm(hi - lo)) / 2.0, 1e-3)
    cam = state.view.camera
    w, h = state.view.size_px
    half_y = math.radians(cam.fov_y_deg) / 2.0
    half = min(half_y, math.atan(math.tan(half_y) * w / h))
    direction = math3d.normalize(np.subtract(cam.eye, cam.target))
    dist = radius / math.sin(half) * 1.05
    new = copy.deepcopy(cam)
    new.target = tidy_vec(centre, dist)
    new.eye = tidy_vec(centre + direction * dist, dist)
    state.status = label
    return _move_view(state, new)


def frame_scene(state: AppState) -> bool:
    """Aim the camera at the centre of the scene's bounding box, from the current direction,
    close enough that the bounding sphere fills the view."""
    frame = build_frame(state.project, state.view.size_px)
    if not frame.items:
        state.status = "nothing to frame: the scene is empty"
        return False
    lo = np.min([it.bounds[0] for it in frame.items], axis=0)
    hi = np.max([it.bounds[1] for it in frame.items], axis=0)
    return _frame_box(state, lo, hi, "frame the scene")


def frame_selected(state: AppState) -> bool:
    """Frame the selected objects (or a point light, with a margin of a tenth of the scene);
    the whole scene when nothing of the kind is selected."""
    sel = state.selection
    frame = build_frame(state.project, state.view.size_px)
    items = [it for it in frame.items if it.name in sel.objects]
    if items:
        lo = np.min([it.bounds[0] for it in items], axis=0)
        hi = np.max([it.bounds[1] for it in items], axis=0)
        return _frame_box(state, lo, hi, f"frame {', '.join(sel.objects)}")
    li = state.selected_light
    if li is not None and not li.directional:
        r = frame.scene_size / 20.0
        p = np.array(li.position[:3], dtype=np.float64)
        return _frame_box(state, p - r, p + r, f"frame {li.name}")
    return frame_scene(state)


def camera_to_view(state: AppState) -> bool:
    """Ctrl+Alt+0: move the project's camera to the view camera (eye, target, up, field of
    view: one undoable edit), then look through it. False when it is there already."""
    if state.view.through_camera:
        state.status = "looking through the camera already"
        return False
    cam = state.view.camera
    state.history.seal()
    changed = set_camera(state, eye=tuple(cam.eye), target=tuple(cam.target),
                         up=tuple(cam.up), fov_y_deg=float(cam.fov_y_deg))
    state.history.seal()
    state.view.through_camera = True
    state.status = "set camera to view" if changed else "the camera is at the view already"
    state.changed()
    return changed

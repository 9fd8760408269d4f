"""The viewport's own camera, apart from the project's: what the viewport looks through,
the numpad views, orthographic drawing, looking through the project's camera (letterboxed),
"Set Camera to View", and hiding objects in the viewport.

The *view camera* (``state.view.camera``, a :class:`~editor.scene.CameraSpec`) is a session's
view: navigation moves it without recording an undo step or making the project unsaved, and
it is never written to the project file. Numpad 0 looks through the project's camera instead
(``state.view.through_camera``): the viewport then renders at the largest size of the render's
aspect (``camera.size``) that fits, so its pixels are those of ``planefx render --size`` at that
size. Numpad 5 draws the view orthographically: the frame has no orthographic camera, so the
view is seen from :data:`ORTHO_DISTANCE` times as far through a lens as many times as long
(the same framing at the target; parallel to within the scene's depth over that distance, 1 %
for a scene as deep as the camera is far). Conventions: Y up; numpad 1 looks from +Z (front),
3 from +X (right), 7 from +Y (top; screen up is -Z), Ctrl with them from the other side.
"""
from __future__ import annotations

import copy
import dataclasses
import math

import numpy as np

from planefx.passes import frame as fr

from ..build import camera_of
from ..scene import CameraSpec
from ..state import AppState, Selection
from .edits import select, tidy_vec
from .passes import render_frame

__all__ = ["ORTHO_DISTANCE", "VIEWS", "view_spec", "viewport_camera", "viewport_frame",
           "letterbox", "reset_view", "set_view", "toggle_ortho", "look_through_camera",
           "leave_camera_view", "hide_selected", "unhide_all"]

#: how much farther the orthographic view is seen from (its lens as many times longer)
ORTHO_DISTANCE = 100.0
#: the numpad views: (direction from the target to the eye, screen up, name)
VIEWS = {"front": ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0)),
         "back": ((0.0, 0.0, -1.0), (0.0, 1.0, 0.0)),
         "right": ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
         "left": ((-1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
         "top": ((0.0, 1.0, 0.0), (0.0, 0.0, -1.0)),
         "bottom": ((0.0, -1.0, 0.0), (0.0, 0.0, 1.0))}


def view_spec(state: AppState) -> CameraSpec:
    """The camera spec the viewport draws with now: the project's camera through numpad 0,
    else the view camera (orthographic: seen from far through a long lens)."""
    v = state.view
    if v.through_camera:
        return state.project.camera
    cam = v.camera
    if not v.ortho:
        return cam
    k = ORTHO_DISTANCE
    off = np.subtract(cam.eye, cam.target)
    dist = float(np.linalg.norm(off))
    half = math.atan(math.tan(math.radians(cam.fov_y_deg) / 2.0) / k)
    far = dist * k + cam.far
    return CameraSpec(eye=tuple(np.add(cam.target, off * k)), target=cam.target, up=cam.up,
                      fov_y_deg=math.degrees(2.0 * half),
                      near=max(dist * k - cam.far, dist * k / 2.0, cam.near), far=far,
                      size=cam.size)


def letterbox(room_px, aspect_px) -> tuple[tuple[int, int], tuple[int, int]]:
    """``(offset, size)`` in pixels of the largest rectangle of ``aspect_px``'s shape
    (width, height) centred in ``room_px``."""
    rw, rh = (max(1, int(x)) for x in room_px)
    aw, ah = (max(1, int(x)) for x in aspect_px)
    if rw * ah <= rh * aw:  # as wide as the room
        w, h = rw, max(1, round(rw * ah / aw))
    else:
        w, h = max(1, round(rh * aw / ah)), rh
    return ((rw - w) // 2, (rh - h) // 2), (w, h)


def viewport_camera(state: AppState, size_px=None) -> fr.Camera:
    """The frame camera of the viewport at ``size_px`` (default the viewport's size)."""
    return camera_of(view_spec(state), size_px or state.view.size_px)


def viewport_frame(state: AppState, size_px, project_frame: fr.Frame | None = None
                   ) -> fr.Frame:
    """The frame the viewport renders: the project seen through :func:`viewport_camera`,
    the objects hidden in the viewport left out. ``project_frame``: the project's
    :func:`render_frame` already built (at any size: its camera is replaced; an orbit step
    builds nothing: the result shares its items, lights and settings; it is never
    changed)."""
    base = render_frame(state.project, size_px) if project_frame is None else project_frame
    hidden = state.view.hidden
    return dataclasses.replace(
        base, camera=viewport_camera(state, size_px),
        items=[it for it in base.items if it.name not in hidden] if hidden else base.items,
        passes=dataclasses.replace(base.passes, plugins=dict(base.passes.plugins)))


def reset_view(state: AppState) -> None:
    """The view camera where the project's camera is (a project opened or made new)."""
    state.view.camera = copy.deepcopy(state.project.camera)
    state.view.through_camera = state.view.ortho = False
    state.view.hidden = frozenset()
    state.changed()


def leave_camera_view(state: AppState) -> None:
    """Navigating while looking through the project's camera goes on from there with the
    view camera (as in Blender); the project's camera stays where it is."""
    if state.view.through_camera:
        state.view.camera = copy.deepcopy(state.project.camera)
        state.view.through_camera = False
        state.changed()


def set_view(state: AppState, name: str) -> None:
    """Look at the view camera's target from one of :data:`VIEWS` (same distance)."""
    leave_camera_view(state)
    direction, up = VIEWS[name]
    cam = state.view.camera
    dist = float(np.linalg.norm(np.subtract(cam.eye, cam.target)))
    new = copy.deepcopy(cam)
    new.eye = tidy_vec(np.add(cam.target, np.multiply(direction, dist)), dist)
    new.up = up
    state.view.camera = new
    state.status = f"view: {name}{' (orthographic)' if state.view.ortho else ''}"
    state.changed()


def toggle_ortho(state: AppState) -> None:
    """Numpad 5: orthographic / perspective."""
    leave_camera_view(state)
    state.view.ortho = not state.view.ortho
    state.status = f"view: {'orthographic' if state.view.ortho else 'perspective'}"
    state.changed()


def look_through_camera(state: AppState) -> None:
    """Numpad 0: look through the project's camera (again: back to the view camera)."""
    state.view.through_camera = not state.view.through_camera
    w, h = state.project.camera.size
    state.status = (f"view: through the camera ({w}x{h} framing, letterboxed)"
                    if state.view.through_camera else "view: the view camera")
    state.changed()


def hide_selected(state: AppState) -> int:
    """H: hide the selected objects in the viewport (not an edit: not saved, not undone);
    they are deselected. Returns how many."""
    names = state.selection.objects
    if not names:
        state.status = "nothing selected to hide"
        return 0
    state.view.hidden = state.view.hidden | set(names)
    select(state, None)
    state.status = f"hid {', '.join(names)}" if len(names) < 4 else f"hid {len(names)} objects"
    state.changed()
    return len(names)


def unhide_all(state: AppState) -> int:
    """Alt+H: show every hidden object again (and select them, as Blender does)."""
    names = [o.name for o in state.project.objects if o.name in state.view.hidden]
    state.view.hidden = frozenset()
    if names:
        state.selection = Selection("object", names[0], tuple(names[1:]))
    state.status = f"revealed {len(names)} object{'s' if len(names) != 1 else ''}"
    state.changed()
    return len(names)

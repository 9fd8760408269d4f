"""Mouse and keyboard in the viewport, mapped to actions.

Mouse (positions in viewport-render pixels, x right, y down):

- a left click (press and release within :data:`CLICK_PX`) selects the object under the
  cursor (:func:`actions.click_select`; Shift+click adds or removes it), a click on the
  background selects nothing;
- a left drag that starts on the gizmo moves, turns or scales the selection along the grabbed
  handle (:mod:`editor.ui.gizmo`; Ctrl snaps), one on a light's handle moves that light in the
  view plane, any other left drag orbits; right or middle drag, or Shift + left drag, pans; the
  wheel zooms (navigation moves the view camera: no edit). While a drag is in progress
  ``state.view.navigating`` is set (frames at reduced resolution); each edit drag is one undo
  step;
- Ctrl + left drag, or B then a left drag, selects the objects whose bounding box's centre
  lies in the rectangle (Shift: adds them).

Keys, Blender style: G, R, S start moving, turning or scaling the selection with the mouse
(no button held, :mod:`editor.ui.modal`); X, Y, Z then constrain it to that axis (world axes;
the object's own for S), digits type the amount, Ctrl snaps (moves to the world grid), a left
click or Enter confirms, a right click or Escape cancels. They also switch the gizmo to that
mode. The rest is :func:`shortcut`.
"""
from __future__ import annotations

import copy
import math

import numpy as np

from planefx.passes import math3d

from .. import actions
from ..state import AppState
from . import gizmo, modal

HANDLE_RADIUS_PX = 9.0
#: a press and release closer than this (pixels) is a click, not a drag
CLICK_PX = 4.0
_MODAL_KEYS = {"g": "translate", "r": "rotate", "s": "scale"}


def light_handles(state: AppState, size_px) -> list[tuple[str, tuple[float, float], bool,
                                                           tuple[float, float] | None]]:
    """Where each light's handle is drawn: ``(name, (x, y), directional, anchor)`` in drawlist
    pixels (x right, y down). A point light's handle is at its position; a directional
    light's at the camera target plus its direction (a third of the camera distance), with
    ``anchor`` the target's pixel (the arrow's tail). Lights behind the camera are left out."""
    cam = actions.view_spec(state)
    clip_from_world = actions.viewport_camera(state, size_px).clip_from_world
    dist = float(np.linalg.norm(np.subtract(cam.eye, cam.target)))
    out = []
    for li in state.project.lights:
        xyz = np.array(li.position[:3], dtype=np.float64)
        if li.directional:
            n = np.linalg.norm(xyz)
            world = np.array(cam.target) + xyz / (n or 1.0) * dist / 3.0
            pts, front = math3d.project_to_pixels([world, cam.target], clip_from_world, size_px)
            if front.all():
                out.append((li.name, tuple(pts[0]), True, tuple(pts[1])))
        else:
            pts, front = math3d.project_to_pixels([xyz], clip_from_world, size_px)
            if front[0]:
                out.append((li.name, tuple(pts[0]), False, None))
    return out


def gizmo_frame(state: AppState, mode: str | None = None):
    """``(origin, axes (3, 3) one per row, mode)`` of the gizmo on the selection: the centre
    of the selected objects' bounding box (world axes; for scale the active object's own), or
    a selected point light (translate only); None when there is nothing to move."""
    mode = mode or state.view.gizmo_mode
    obj = state.selected_object
    if obj is not None:
        axes = actions.rotation_of(obj.transform.rotation_deg).T if mode == "scale" else \
            np.eye(3)
        return actions.selection_centre(state), axes, mode
    li = state.selected_light
    if li is not None and not li.directional:
        return np.array(li.position[:3], dtype=np.float64), np.eye(3), "translate"
    return None


def gizmo_handles(state: AppState, size_px) -> list[gizmo.Handle]:
    """The gizmo's handles as drawn over a viewport of ``size_px`` (none when it is off or
    nothing it can move is selected)."""
    if not state.view.show_gizmo:
        return []
    frame = gizmo_frame(state)
    if frame is None:
        return []
    return gizmo.handles(actions.viewport_camera(state, size_px), *frame)


class Navigator:
    """Turns viewport mouse events (positions in viewport-render pixels) and the G/R/S keys
    into camera, selection and transform actions (see the module docstring)."""

    def __init__(self, state: AppState):
        self.state = state
        self.mode: str | None = None  # pending orbit pan light gizmo modal box_armed box
        self.last: tuple[float, float] | None = None
        self.pressed: tuple[float, float] | None = None
        self.shift = False
        self.light: str | None = None
        self.drag: gizmo.Drag | None = None
        self.starts = None  # transforms (objects) or position (a light) when the drag began
        self.hover: gizmo.Handle | None = None
        self.modal: modal.Modal | None = None
        self.modal_change: dict | None = None
        self.box: tuple[tuple[float, float], tuple[float, float]] | None = None
        self._last_modal = None  # (what it ended on, the Modal) of the last G confirmed

    # -- mouse

    @property
    def moving_view(self) -> bool:
        """Is an orbit or pan drag under way (only the view camera changes: no panel shows
        anything that moves)?"""
        return self.mode in ("orbit", "pan")

    def _inside(self, pos) -> bool:
        w, h = self.state.view.size_px
        return 0 <= pos[0] < w and 0 <= pos[1] < h

    def press(self, button: str, pos, *, shift: bool = False, ctrl: bool = False) -> bool:
        """``button`` "left", "right" or "middle" pressed at ``pos``; False if ``pos`` is
        outside the viewport. Ctrl + left (or a left press after B) starts a box selection."""
        if self.mode == "modal":
            (self.confirm if button == "left" else self.cancel)()
            return True
        if not self._inside(pos):
            return False
        st = self.state
        actions.seal(st)
        pos = (float(pos[0]), float(pos[1]))
        self.last = self.pressed = pos
        self.shift = shift
        if self.mode == "box_armed":
            if button != "left":
                self.mode = None
                st.status = "box select cancelled"
                return True
            return self._start_box(pos)
        if button != "left":
            self._start("pan")
            return True
        if ctrl and gizmo.hit(gizmo_handles(st, st.view.size_px), pos) is None:
            return self._start_box(pos)  # Ctrl on a gizmo handle is a snapping drag
        if not shift:
            if st.view.show_light_handles:
                for name, xy, _, _ in light_handles(st, st.view.size_px):
                    if math.dist(xy, pos) <= HANDLE_RADIUS_PX:
                        self.light = name
                        actions.select(st, "light", name)
                        self._start("light")
                        return True
            handle = gizmo.hit(gizmo_handles(st, st.view.size_px), pos)
            if handle is not None:
                self._grab(handle, pos)
                self._start("gizmo")
                return True
        self.mode = "pending"  # a click, unless the mouse moves far enough to orbit / pan
        return True

    def _start_box(self, pos) -> bool:
        self.mode, self.box = "box", (pos, pos)
        self.state.changed()
        return True

    def arm_box(self) -> bool:
        """B: the next left drag draws a selection box."""
        if self.mode is not None:
            return False
        self.mode = "box_armed"
        self.state.status = "box select: drag a rectangle (Shift adds to the selection)"
        self.state.changed()
        return True

    def _start(self, mode: str) -> None:
        self.mode = mode
        actions.begin_gesture(self.state)
        self.state.view.navigating = True
        self.state.changed()

    def _grab(self, handle: gizmo.Handle, pos) -> None:
        st = self.state
        origin, axes, _ = gizmo_frame(st, handle.mode)
        self.drag = gizmo.Drag(actions.viewport_camera(st), handle, origin, axes, pos)
        li = st.selected_light
        self.starts = (tuple(li.position[:3]) if li is not None
                       else actions.starting_transforms(st))

    def move(self, pos, *, ctrl: bool = False) -> None:
        """The mouse is at ``pos``; ``ctrl`` snaps gizmo and G/R/S changes."""
        if self.mode == "gizmo":
            self._transform(pos, ctrl)
            return
        if self.mode == "modal":
            self._modal_apply(pos, ctrl)
            return
        if self.mode == "box":
            self.box = (self.box[0], (float(pos[0]), float(pos[1])))
            self.state.changed()
            return
        if self.mode is None or self.last is None:
            return
        if self.mode == "pending":
            if math.dist(self.pressed, pos) < CLICK_PX:
                return
            self._start("pan" if self.shift else "orbit")
        dx, dy = pos[0] - self.last[0], pos[1] - self.last[1]
        self.last = (float(pos[0]), float(pos[1]))
        if dx == 0 and dy == 0:
            return
        if self.mode == "orbit":
            actions.orbit(self.state, dx, dy)
        elif self.mode == "pan":
            actions.pan(self.state, dx, dy)
        elif self.mode == "light":
            self._drag_light(dx, dy)

    def _transform(self, pos, ctrl: bool) -> None:
        st, v = self.state, self.state.view
        change = self.drag.change(pos, snap=(v.snap_length, v.snap_angle_deg, v.snap_factor)
                                  if ctrl else None)
        if change is None:
            return
        if isinstance(self.starts, tuple):  # a point light
            p = np.add(self.starts, change.get("translate", 0.0))
            actions.set_light_position(st, st.selection.name,
                                       actions.to_precision(p, self.drag.precision))
            return
        if ctrl and "translate" in change:  # the active object onto the world grid
            a = np.asarray(self.starts[st.selection.name].translation, dtype=np.float64)
            d, step = np.asarray(change["translate"], dtype=np.float64), v.snap_length
            change["translate"] = np.where(d != 0.0, np.round((a + d) / step) * step - a, 0.0)
        change.setdefault("pivot", self.drag.origin)
        actions.apply_transform(st, self.starts, precision=self.drag.precision, **change)

    def release(self) -> None:
        if self.mode in ("modal", "box_armed"):
            return  # the button that confirmed was pressed, not held
        mode, self.mode = self.mode, None
        if mode == "box":
            box, self.box = self.box, None
            actions.box_select(self.state, box, add=self.shift)
        elif mode == "pending":
            actions.click_select(self.state, self.pressed, add=self.shift)
        self.last = self.pressed = self.light = self.drag = self.starts = None
        actions.seal(self.state)
        if self.state.view.navigating:
            self.state.view.navigating = False
            self.state.changed()

    def wheel(self, steps: float, pos) -> None:
        if self._inside(pos) and steps:
            actions.zoom(self.state, steps)

    def hovering(self, pos) -> bool:
        """Track the gizmo handle under the mouse (drawn highlighted); True when it changed."""
        h = None
        if self.mode is None and self._inside(pos):
            h = gizmo.hit(gizmo_handles(self.state, self.state.view.size_px), pos)
        key = None if h is None else (h.mode, h.axis)
        old = None if self.hover is None else (self.hover.mode, self.hover.axis)
        self.hover = h
        return key != old

    def _drag_light(self, dx: float, dy: float) -> None:
        """Move the dragged light parallel to the view plane so its handle follows the mouse."""
        st = self.state
        li = next((x for x in st.project.lights if x.name == self.light), None)
        if li is None:
            return
        cam = actions.view_spec(st)
        r, up, back, dist = math3d.camera_axes(cam.eye, cam.target, cam.up)
        xyz = np.array(li.position[:3], dtype=np.float64)
        if li.directional:
            handle = np.array(cam.target) + xyz / np.linalg.norm(xyz) * dist / 3.0
        else:
            handle = xyz
        depth = max(float((np.array(cam.eye) - handle) @ back), 1e-3)
        per_px = math3d.world_per_pixel(depth, math.radians(cam.fov_y_deg), st.view.size_px[1])
        moved = handle + (dx * r - dy * up) * per_px
        new = moved - np.array(cam.target) if li.directional else moved
        actions.set_light_position(st, li.name, actions.to_precision(new, per_px / 10.0))

    # -- G / R / S

    def start_modal(self, key: str, pos) -> bool:
        """G, R or S pressed with the mouse at ``pos``: move, turn or scale the selected
        objects with the mouse (:class:`editor.ui.modal.Modal`) until a click or Enter."""
        st = self.state
        kind = _MODAL_KEYS[key]
        st.view.gizmo_mode = kind
        st.changed()
        if self.mode is not None or not st.selection.objects or not self._inside(pos):
            return False
        origin, axes, _ = gizmo_frame(st, kind)
        obj = st.selected_object
        last = self._last_modal
        again = last is not None and last[0] == self._modal_key(origin)
        self.modal = modal.Modal(kind, actions.viewport_camera(st), origin, pos,
                                 own_axes=actions.rotation_of(obj.transform.rotation_deg).T,
                                 anchor=obj.transform.translation,
                                 scale_of=last[1] if again else None)
        self.starts = actions.starting_transforms(st)
        self.mode = "modal"
        actions.begin_gesture(st)
        self._modal_apply(pos, False)
        return True

    def _modal_apply(self, pos, ctrl: bool) -> None:
        st, v = self.state, self.state.view
        self.last = (float(pos[0]), float(pos[1]))
        change = self.modal.change(pos, snap=(v.snap_length, v.snap_angle_deg, v.snap_factor)
                                   if ctrl else None)
        self.modal_change = change
        args = {k: val for k, val in change.items() if k != "angle_deg"}
        try:
            actions.apply_transform(st, self.starts, precision=self.modal.step, **args)
        except ValueError as e:  # a typed scale of 0
            st.status = str(e)
            return
        st.status = f"{self.modal.readout(change)}   ({modal.HINT})"
        st.changed()

    def _modal_key(self, pivot) -> tuple:
        st = self.state
        return (actions.view_spec(st), st.view.size_px, st.selection.objects,
                tuple(float(x) for x in pivot))

    @property
    def header(self) -> str | None:
        """The readout of a running G/R/S (drawn over the viewport), None otherwise."""
        if self.mode != "modal" or self.modal_change is None:
            return None
        return self.modal.readout(self.modal_change)

    def constrain(self, key: str, pos) -> bool:
        """X, Y or Z during G/R/S: constrain to that axis (pressed again: free again)."""
        if self.mode != "modal":
            return False
        self.modal.constrain("xyz".index(key))
        self._modal_apply(self.last or pos, False)
        return True

    def type_key(self, ch: str) -> bool:
        """A digit, '.', '-' or backspace ('\\b') during G/R/S: the typed number."""
        if self.mode != "modal":
            return False
        self.modal.type_key(ch)
        self._modal_apply(self.last, False)
        return True

    def confirm(self) -> None:
        if self.mode == "modal":
            st = self.state
            moved = len(st.history.undo) > st.history.gesture_start
            kind = self.modal.kind
            if kind == "translate":
                self._last_modal = (copy.deepcopy(self._modal_key(gizmo_frame(st, kind)[0])),
                                    self.modal)
            self.mode, self.modal, self.modal_change, self.starts = None, None, None, None
            actions.seal(st)
            st.status = (st.history.undo_label if moved else f"{modal.LABELS[kind].lower()}: "
                         "nothing changed")
            st.changed()

    def cancel(self) -> None:
        if self.mode == "box_armed":
            self.mode = None
            self.state.status = "box select cancelled"
            self.state.changed()
        if self.mode == "modal":
            kind = self.modal.kind
            self.mode, self.modal, self.modal_change, self.starts = None, None, None, None
            if not actions.cancel_gesture(self.state):
                self.state.status = f"{modal.LABELS[kind].lower()} cancelled"
            self.state.changed()


def shortcut(key: str, *, ctrl: bool, shift: bool, alt: bool = False):
    """The action of a key press (``key`` a letter, a digit, "numpadN" or "delete",
    "escape", "home"), or None."""
    if key in ("numpad0", "0") and ctrl and alt:
        return lambda s: actions.camera_to_view(s)
    if alt:
        return (lambda s: actions.unhide_all(s)) if key == "h" and not ctrl else None
    views = {"numpad1": ("front", "back"), "numpad3": ("right", "left"),
             "numpad7": ("top", "bottom")}
    if key in views and not shift:
        return lambda s: actions.set_view(s, views[key][int(ctrl)])
    table = {
        ("numpad0", False, False): lambda s: actions.look_through_camera(s),
        ("numpad5", False, False): lambda s: actions.toggle_ortho(s),
        ("h", False, False): lambda s: actions.hide_selected(s),
        ("z", True, False): lambda s: actions.undo(s),
        ("z", True, True): lambda s: actions.redo(s),
        ("y", True, False): lambda s: actions.redo(s),
        ("s", True, False): lambda s: actions.save(s),
        ("s", True, True): lambda s: actions.request_dialog(s, "save_as"),
        ("o", True, False): lambda s: actions.request_dialog(s, "open"),
        ("n", True, False): lambda s: actions.guarded(s, "new"),
        ("d", True, False): lambda s: actions.duplicate_selected(s),
        ("delete", False, False): lambda s: actions.delete_selected(s),
        ("x", False, False): lambda s: actions.delete_selected(s),
        ("f", False, False): lambda s: actions.frame_selected(s),
        ("home", False, False): lambda s: actions.frame_scene(s),
        ("escape", False, False): lambda s: actions.select(s, None),
    }
    return table.get((key, ctrl, shift))

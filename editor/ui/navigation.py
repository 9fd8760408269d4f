"""Mouse and keyboard in the editor, mapped to actions.

Viewport mouse: left drag orbits, right or middle drag (or Shift + left drag) pans, the wheel
zooms, a left drag that starts on a light's handle moves that light in the view plane (and
selects it). While a drag is in progress ``state.view.navigating`` is set, so frames are
rendered at reduced resolution; releasing the button renders at full size again. Each drag
is one undo step.

Keyboard (ignored while a text field has the focus): Ctrl+Z undo, Ctrl+Shift+Z or Ctrl+Y
redo, Ctrl+S save, Ctrl+Shift+S save as, Ctrl+O open, Ctrl+N new, Ctrl+D duplicate,
Delete delete, F frame the scene, Escape select nothing.
"""
from __future__ import annotations

import math

import numpy as np

from planefx.passes import math3d

from .. import actions
from ..build import camera_of
from ..state import AppState

HANDLE_RADIUS_PX = 9.0


def light_handles(state: AppState, size_px) -> list[tuple[str, tuple[float, float], bool,
                                                           tuple[float, float] | None]]:
    """Where each light's handle is drawn: ``(name, (x, y), directional, anchor)`` in drawlist
    pixels (x right, y down). A point light's handle is at its position; a directional
    light's at the camera target plus its direction (a third of the camera distance), with
    ``anchor`` the target's pixel (the arrow's tail). Lights behind the camera are left out."""
    cam = state.project.camera
    clip_from_world = camera_of(cam, size_px).clip_from_world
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


class Navigator:
    """Turns viewport mouse events (positions in drawlist pixels) into camera and light
    actions."""

    def __init__(self, state: AppState):
        self.state = state
        self.mode: str | None = None
        self.last: tuple[float, float] | None = None
        self.light: str | None = None

    def press(self, button: str, pos, *, shift: bool = False) -> bool:
        """``button`` "left", "right" or "middle" pressed at ``pos``; False if ``pos`` is
        outside the viewport."""
        w, h = self.state.view.size_px
        if not (0 <= pos[0] < w and 0 <= pos[1] < h):
            return False
        actions.seal(self.state)
        self.mode = "pan" if button != "left" or shift else "orbit"
        if button == "left" and not shift and self.state.view.show_light_handles:
            for name, xy, _, _ in light_handles(self.state, (w, h)):
                if math.dist(xy, pos) <= HANDLE_RADIUS_PX:
                    self.mode, self.light = "light", name
                    actions.select(self.state, "light", name)
                    break
        self.last = (float(pos[0]), float(pos[1]))
        self.state.view.navigating = True
        self.state.changed()
        return True

    def move(self, pos) -> None:
        if self.mode is None or self.last is None:
            return
        dx, dy = pos[0] - self.last[0], pos[1] - self.last[1]
        self.last = (float(pos[0]), float(pos[1]))
        if dx == 0 and dy == 0:
            return
        if self.mode == "orbit":
            actions.orbit(self.state, dx, dy)
        elif self.mode == "pan":
            actions.pan(self.state, dx, dy)
        else:
            self._drag_light(dx, dy)

    def release(self) -> None:
        if self.mode is None:
            return
        self.mode, self.last, self.light = None, None, None
        actions.seal(self.state)
        self.state.view.navigating = False
        self.state.changed()

    def wheel(self, steps: float, pos) -> None:
        w, h = self.state.view.size_px
        if 0 <= pos[0] < w and 0 <= pos[1] < h and steps:
            actions.zoom(self.state, steps)

    def _drag_light(self, dx: float, dy: float) -> None:
        """Move the dragged light parallel to the view plane so its handle follows the mouse."""
        st = self.state
        li = next((x for x in st.project.lights if x.name == self.light), None)
        if li is None:
            return
        cam = st.project.camera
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
        actions.set_light_position(st, li.name, new)


def shortcut(key: str, *, ctrl: bool, shift: bool):
    """The action of a key press (``key`` a letter or "delete", "escape"), or None."""
    table = {
        ("z", True, False): lambda s: actions.undo(s),
        ("z", True, True): lambda s: actions.redo(s),
        ("y", True, False): lambda s: actions.redo(s),
        ("s", True, False): lambda s: actions.save(s),
        ("s", True, True): lambda s: actions.request_dialog(s, "save_as"),
        ("o", True, False): lambda s: actions.request_dialog(s, "open"),
        ("n", True, False): lambda s: actions.guarded(s, "new"),
        ("d", True, False): lambda s: actions.duplicate_selected(s),
        ("delete", False, False): lambda s: actions.delete_selected(s),
        ("f", False, False): lambda s: actions.frame_scene(s),
        ("escape", False, False): lambda s: actions.select(s, None),
    }
    return table.get((key, ctrl, shift))

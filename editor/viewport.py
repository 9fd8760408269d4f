"""The viewport's picture: the only code that copies rendered pixels into Dear PyGui, and
everything drawn over them.

A frame from the render thread (uint8 (h, w, 3), top row first) is usually the RGB view of
the chain's RGBA readback (``FrameTarget.read``: contiguous rows, bottom row first). Those
rows go as they are, once per picture, into a GL texture of Dear PyGui's context
(:class:`ui.native.PictureTexture`, drawn with its v coordinates flipped, its alpha read as 1),
before the GUI frame that shows them; any other image is copied into such rows first. Should
that texture's GL name not be found (another Dear PyGui), the frame goes into a float32 RGBA
buffer backing a ``dpg.add_raw_texture`` instead, as it used to (Dear PyGui uploads that on
every GUI frame, and the RGBA rows are scaled whole: 0.2x the time of the strided RGB view at
960x540). The image is drawn into the viewport's drawlist, stretched over its whole area.

Overlays (``state.view``'s switches; none of them is saved with the project or exported):

- drawn by GL inside the frame, depth-tested against the scene: the ground grid
  (:class:`passes.grid.GridPass`) and the selection outline (the bundled outline plugin's
  pass under the name ``selection``): :func:`overlay_passes` makes them for the render thread,
  :func:`overlay_settings` switches them on per viewport frame;
- drawn by Dear PyGui over the image (:func:`draw_overlay`): the light handles, the transform
  gizmo and the orientation axes.

Also here: :func:`available_size`, the pixel size the viewport should render at for the room
its window has.
"""
from __future__ import annotations

import math
from dataclasses import replace

import dearpygui.dearpygui as dpg
import numpy as np

from planefx.passes import math3d
from planefx.passes.base import intersect_rects
from planefx.passes.frame import box_corners
from planefx.passes.grid import GridPass

from . import actions
from .build import camera_of
from .state import AppState
from .ui import gizmo, native, tags

__all__ = ["ViewportImage", "available_size", "draw_overlay", "overlay_passes",
           "overlay_settings", "OVERLAY_PASSES", "SELECTION_COLOR"]

#: the editor's own passes (not listed in the pass panel)
OVERLAY_PASSES = ("grid", "selection")
SELECTION_COLOR = (1.0, 0.55, 0.1)
GRID_LINES = 6

_SCALE = np.float32(1.0 / 255.0)
_OPAQUE = np.uint32(0xFF000000)  # an RGBA pixel as little-endian uint32 with alpha 255 is >= this
NEW_TEXTURE_FRAMES = 4


class ViewportImage:
    """The picture's texture and the ``draw_image`` showing it in drawlist
    :data:`tags.VIEWPORT_DRAWLIST`: a :class:`ui.native.PictureTexture` (uint8 RGBA, uploaded
    once per picture, on screen in the next GUI frame), or, when its GL name cannot be found,
    a Dear PyGui raw texture backed by a float32 RGBA buffer (uploaded by Dear PyGui on every
    GUI frame, a new picture shown one frame late)."""

    def __init__(self) -> None:
        self.size_px: tuple[int, int] = (0, 0)  # texture (width, height)
        self.display_px: tuple[int, int] = (1, 1)
        self.direct = native.PictureTexture(tags.TEXTURE_REGISTRY)
        self.is_direct: bool | None = None  # None: not known until the first picture
        self.raw = None  # the raw texture (not direct)
        self.buffer: np.ndarray | None = None  # its pixels
        self._rows: np.ndarray | None = None  # a picture not read back as RGBA rows, as such
        self.uploads = 0
        dpg.draw_image(self.direct.tag, (0, 0), (1, 1), uv_min=(0, 1), uv_max=(1, 0),
                       parent=tags.VIEWPORT_IMAGE_LAYER, tag=tags.VIEWPORT_IMAGE)

    def choose(self, direct: bool) -> None:
        """Show the next pictures through the direct texture, or through a raw texture (the
        way when the direct one's GL name is not found)."""
        self.is_direct, self.size_px = direct, (0, 0)  # the next picture sizes its texture
        if direct:
            dpg.configure_item(tags.VIEWPORT_IMAGE, texture_tag=self.direct.tag,
                               uv_min=(0, 1), uv_max=(1, 0))
            self._allocate(None)

    def _allocate(self, size_px: tuple[int, int] | None) -> None:
        """A raw texture of ``size_px`` shown in place of the one shown (None: none)."""
        old, self.raw, self.buffer = self.raw, None, None
        if size_px is not None:
            w, h = size_px
            self.buffer = np.zeros((h, w, 4), dtype=np.float32)
            self.buffer[..., 3] = 1.0
            self.raw = dpg.add_raw_texture(w, h, self.buffer, format=dpg.mvFormat_Float_rgba,
                                           parent=tags.TEXTURE_REGISTRY)
            dpg.configure_item(tags.VIEWPORT_IMAGE, texture_tag=self.raw, uv_min=(0, 0),
                               uv_max=(1, 1))
        if old is not None:
            dpg.delete_item(old)

    def show(self, image: np.ndarray) -> int:
        """Copy ``image`` (h, w, 3) uint8, top row first, into the texture. Returns how many
        GUI frames after the next it takes to appear: 0 (direct), else 1, or
        :data:`NEW_TEXTURE_FRAMES` when a raw texture of a new size had to be made (DPG
        creates it on one frame and draws it on a later one)."""
        h, w = image.shape[:2]
        if self.is_direct is None:
            self.choose(self.direct.adopt())
        self.uploads += 1
        rows = _rows_of(image)
        if self.is_direct:
            if rows is None:
                if self._rows is None or self._rows.shape[:2] != (h, w):
                    self._rows = np.empty((h, w, 4), dtype=np.uint8)
                rows = self._rows
                rows[::-1, :, :3] = image
            self.direct.upload(rows, smooth=(w, h) != self.display_px)
            self.size_px = (w, h)
            return 0
        frames = 1
        if (w, h) != self.size_px:
            self._allocate((w, h))
            self.size_px, frames = (w, h), NEW_TEXTURE_FRAMES
        if rows is None:
            np.multiply(image, _SCALE, out=self.buffer[..., :3])  # alpha stays 1
        else:
            np.multiply(rows[::-1], _SCALE, out=self.buffer)
            if rows.view(np.uint32).min() < _OPAQUE:  # some alpha below 255
                self.buffer[..., 3] = 1.0
        return frames

    def fit(self, display_px: tuple[int, int]) -> None:
        """Stretch the image over a drawlist of ``display_px`` (width, height)."""
        if display_px != self.display_px:
            self.display_px = display_px
            dpg.configure_item(tags.VIEWPORT_DRAWLIST, width=display_px[0], height=display_px[1])
            dpg.configure_item(tags.VIEWPORT_IMAGE, pmin=(0, 0), pmax=display_px)

    def pixels(self) -> np.ndarray:
        """The texture's current content as uint8 (h, w, 3), top row first (for tests: read
        back from GL when direct)."""
        if self.is_direct:
            return self.direct.read()[::-1, :, :3]
        return np.floor(self.buffer[..., :3] * 255.0 + 0.5).astype(np.uint8)


def _rows_of(image: np.ndarray) -> np.ndarray | None:
    """The contiguous RGBA rows (h, w, 4) uint8, bottom row first, whose reversed RGB view
    ``image`` is (as ``FrameTarget.read`` returns it), or None when it is not such a view."""
    base = image.base
    h, w = image.shape[:2]
    if not (isinstance(base, np.ndarray) and base.dtype == np.uint8 and base.shape == (h, w, 4)
            and base.flags.c_contiguous and image.strides == (-4 * w, 4, 1)
            and image.__array_interface__["data"][0] == base[h - 1].ctypes.data):
        return None
    return base


def available_size(window_px: tuple[int, int], *, min_px: int = 16) -> tuple[int, int]:
    """The drawlist size for a viewport window whose content region is ``window_px``."""
    w, h = window_px
    return max(min_px, int(w)), max(min_px, int(h))


def _scissored_draw(base):
    """``base``'s draw confined to the selection's screen rectangle (its bounding box's, grown
    by the ring's width): the outline plugin clears its stencil bit with a full-screen fill,
    which on llvmpipe with 4x MSAA costs as much as the rest of the outline."""
    def draw(self, rc, frame, view):
        s = self.settings_in(frame)
        names = set(s["objects"])
        items = [it for it in frame.items if it.name in names]
        rect = view.screen_rect(box_corners(items)[..., :3].reshape(-1, 3)) if items else None
        if rect is not None:
            r = int(s["width_px"]) + 2
            rect = intersect_rects(view.scissor, (rect[0] - r, rect[1] - r, rect[2] + 2 * r,
                                                  rect[3] + 2 * r))
            base.draw(self, rc, frame, replace(view, scissor=rect))
    return draw


def overlay_passes() -> list:
    """The grid and selection-outline passes for the viewport's render thread (the outline
    only when the bundled outline plugin is installed: its pass, under the name
    ``selection``, drawn only around the selection). They are the editor's own: the render
    thread runs them as built-in passes, without a plugin's containment
    (:data:`OVERLAY_PASSES` is its ``trusted``)."""
    out = [GridPass()]
    reg = actions.plugin_registry()
    if "outline" in reg:
        base = reg["outline"].cls
        cls = type("SelectionOutline", (base,), {
            "name": "selection", "__module__": base.__module__, "draw": _scissored_draw(base),
            "__doc__": "The editor's selection outline: the outline plugin under another name."})
        out.append(cls())
    return out


def overlay_settings(state: AppState) -> dict[str, dict]:
    """The overlay passes' settings for the next viewport frame (``frame.passes.plugins``)."""
    v, cam = state.view, actions.view_spec(state)
    dist = float(np.linalg.norm(np.subtract(cam.eye, cam.target)))
    spacing = 10.0 ** math.floor(math.log10(max(dist, 1e-6) / 4.0))
    return {
        "grid": {"enabled": v.show_grid, "spacing": spacing, "lines": GRID_LINES,
                 "centre": [round(cam.target[0] / spacing) * spacing,
                            round(cam.target[2] / spacing) * spacing]},
        "selection": {"enabled": v.show_outline and bool(state.selection.objects),
                      "objects": list(state.selection.objects), "color": list(SELECTION_COLOR),
                      "width_px": 2},
    }


def _axes_widget(view_from_world, display_px) -> None:
    """World X, Y, Z seen from the camera, in the bottom-left corner."""
    c = np.array([44.0, display_px[1] - 44.0])
    ends = []
    for k, name in enumerate("XYZ"):
        v = view_from_world[:3, :3] @ np.eye(3)[k]
        ends.append((float(v[2]), k, name, c + 30.0 * np.array([v[0], -v[1]])))
    dpg.draw_circle(tuple(c), 38, color=(0, 0, 0, 0), fill=(20, 20, 24, 110),
                    parent=tags.VIEWPORT_OVERLAY)
    for _, k, name, end in sorted(ends):  # farthest first
        col = (*gizmo.AXIS_COLORS[k], 255)
        dpg.draw_line(tuple(c), tuple(end), color=col, thickness=2,
                      parent=tags.VIEWPORT_OVERLAY)
        dpg.draw_circle(tuple(end), 7, color=col, fill=col, parent=tags.VIEWPORT_OVERLAY)
        dpg.draw_text((end[0] - 3.5, end[1] - 7), name, color=(20, 20, 20, 255), size=13,
                      parent=tags.VIEWPORT_OVERLAY)


def _gizmo(handles, hover, sx: float, sy: float) -> None:
    key = None if hover is None else (hover.mode, hover.axis)
    for h in handles:
        hot = (h.mode, h.axis) == key
        col = (255, 230, 60, 255) if hot else (*h.color, 235)
        pts = [(float(x) * sx, float(y) * sy) for x, y in h.points]
        if h.closed and h.facing is not None:  # a ring: its far half faint
            n = len(pts)
            for i in range(n):
                near = h.facing[i] and h.facing[(i + 1) % n]
                dpg.draw_line(pts[i], pts[(i + 1) % n], color=col if near or hot else
                              (*col[:3], 70), thickness=4 if hot else 2.5,
                              parent=tags.VIEWPORT_OVERLAY)
        elif len(pts) > 1:
            dpg.draw_polyline(pts, color=col, thickness=4 if hot else 2.5,
                              parent=tags.VIEWPORT_OVERLAY)
            if h.mode == "translate":
                dpg.draw_arrow(pts[-1], pts[-2], color=col, thickness=2.5, size=8,
                               parent=tags.VIEWPORT_OVERLAY)
        if h.box:
            x, y = pts[-1]
            dpg.draw_rectangle((x - h.box, y - h.box), (x + h.box, y + h.box), color=col,
                               fill=(*col[:3], 120 if len(pts) == 1 else 255), thickness=2,
                               parent=tags.VIEWPORT_OVERLAY)


def _camera_frame(state: AppState, sx: float, sy: float) -> None:
    """The project's camera as Blender draws one: a pyramid from its eye to a frame of the
    render's aspect, with a triangle on the side that is up (not while looking through it)."""
    if state.view.through_camera:
        return
    spec = state.project.camera
    cam = camera_of(spec, spec.size)
    view = actions.viewport_camera(state)
    d = 0.05 * float(np.linalg.norm(np.subtract(view.eye, view.target)))
    rot = cam.view_from_world[:3, :3]
    r, up, back = rot[0], rot[1], rot[2]
    hh = d * math.tan(cam.fov_y_rad / 2.0)
    hw = hh * spec.size[0] / spec.size[1]
    c = cam.eye - d * back
    corners = [c + a * hw * r + b * hh * up for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    tip = c + (hh * 1.6) * up
    world = [cam.eye, *corners, c + 0.5 * hw * r + hh * up, c - 0.5 * hw * r + hh * up, tip]
    pts, front = math3d.project_to_pixels(world, view.clip_from_world, view.size_px)
    if not front.all():
        return
    p = [(float(x) * sx, float(y) * sy) for x, y in pts]
    col, thick = (235, 235, 235, 230), 1.5
    for k in range(4):
        dpg.draw_line(p[0], p[1 + k], color=col, thickness=thick, parent=tags.VIEWPORT_OVERLAY)
        dpg.draw_line(p[1 + k], p[1 + (k + 1) % 4], color=col, thickness=thick,
                      parent=tags.VIEWPORT_OVERLAY)
    dpg.draw_triangle(p[5], p[6], p[7], color=col, fill=(235, 235, 235, 120), thickness=thick,
                      parent=tags.VIEWPORT_OVERLAY)


def _modal_overlay(state: AppState, nav, sx: float, sy: float, display_px) -> None:
    """A running G/R/S's axis line and its readout across the top; a box selection's
    rectangle."""
    if nav.box is not None:
        (x0, y0), (x1, y1) = nav.box
        dpg.draw_rectangle((x0 * sx, y0 * sy), (x1 * sx, y1 * sy), color=(255, 255, 255, 220),
                           fill=(255, 255, 255, 30), thickness=1,
                           parent=tags.VIEWPORT_OVERLAY)
    header = nav.header
    if header is None:
        return
    guide = nav.modal.guide()
    if guide is not None:
        a, b, axis = guide
        cam = actions.viewport_camera(state)
        seg = _clipped_segment(a, b, cam)
        if seg is not None:
            pts, _ = math3d.project_to_pixels(seg, cam.clip_from_world, cam.size_px)
            dpg.draw_line((pts[0][0] * sx, pts[0][1] * sy), (pts[1][0] * sx, pts[1][1] * sy),
                          color=(*gizmo.AXIS_COLORS[axis], 230), thickness=1.5,
                          parent=tags.VIEWPORT_OVERLAY)
    dpg.draw_rectangle((0, 0), (display_px[0], 24), color=(0, 0, 0, 0), fill=(20, 20, 24, 190),
                       parent=tags.VIEWPORT_OVERLAY)
    dpg.draw_text((8, 4), header, color=(255, 255, 255, 255), size=15,
                  parent=tags.VIEWPORT_OVERLAY)


def _clipped_segment(a, b, cam):
    """The part of the world segment ``a``..``b`` in front of ``cam``'s near plane (None:
    none of it)."""
    vfw = cam.view_from_world
    za = -float((vfw @ np.array([*a, 1.0]))[2]) - cam.near * 1.01
    zb = -float((vfw @ np.array([*b, 1.0]))[2]) - cam.near * 1.01
    if za <= 0 and zb <= 0:
        return None
    if za < 0:
        a = a + (b - a) * (za / (za - zb))
    elif zb < 0:
        b = b + (a - b) * (zb / (zb - za))
    return [a, b]


def draw_overlay(state: AppState, lights, gizmo_handles, nav, display_px, render_px) -> None:
    """Redraw what goes over the image shown at ``display_px`` (positions computed at
    ``render_px``): the project camera's frame, the light handles ``lights`` (from
    :func:`editor.ui.navigation.light_handles`: a ring for a point light, an arrow from the
    camera target for a directional light; the selected light in yellow), the gizmo's
    ``gizmo_handles`` (``nav.hover`` highlighted), the orientation axes, and from the
    navigator ``nav`` a running G/R/S's readout and axis line or a box selection."""
    dpg.delete_item(tags.VIEWPORT_OVERLAY, children_only=True)
    sx, sy = display_px[0] / render_px[0], display_px[1] / render_px[1]
    selected = state.selection.name if state.selection.kind == "light" else None
    _camera_frame(state, sx, sy)
    _gizmo(gizmo_handles, nav.hover, sx, sy)
    if state.view.show_axes:
        _axes_widget(actions.viewport_camera(state, render_px).view_from_world, display_px)
    for name, (x, y), directional, anchor in lights:
        colour = (255, 220, 40, 255) if name == selected else (255, 255, 255, 220)
        p = (x * sx, y * sy)
        if directional and anchor is not None:
            dpg.draw_arrow(p, (anchor[0] * sx, anchor[1] * sy), color=colour, thickness=2,
                           size=6, parent=tags.VIEWPORT_OVERLAY)
        dpg.draw_circle(p, 7, color=(0, 0, 0, 200), thickness=4, parent=tags.VIEWPORT_OVERLAY)
        dpg.draw_circle(p, 7, color=colour, thickness=2, fill=(255, 240, 150, 90),
                        parent=tags.VIEWPORT_OVERLAY)
        dpg.draw_text((p[0] + 10, p[1] - 8), name, color=colour, size=14,
                      parent=tags.VIEWPORT_OVERLAY)
    _modal_overlay(state, nav, sx, sy, display_px)

"""The viewport image: the only code that copies rendered pixels into Dear PyGui.

A frame from the render thread (uint8 (h, w, 3), top row first, like DPG textures) goes into a
preallocated float32 RGB buffer in [0, 1] that backs a ``dpg.add_raw_texture``; DPG uploads
that buffer when it draws. When a frame of another size arrives (the window was resized, or a
reduced-resolution frame while navigating) a texture of the new size replaces the old one.
The image is drawn into the viewport's drawlist, stretched over its whole area, and the light
handles are drawn over it.

Also here: :func:`available_size`, the pixel size the viewport should render at for the room
its window has.
"""
from __future__ import annotations

import dearpygui.dearpygui as dpg
import numpy as np

from .ui import tags

__all__ = ["ViewportImage", "available_size", "draw_overlay"]

_SCALE = np.float32(1.0 / 255.0)
NEW_TEXTURE_FRAMES = 4


class ViewportImage:
    """The raw texture, its buffer and the ``draw_image`` showing it in drawlist
    :data:`tags.VIEWPORT_DRAWLIST`."""

    def __init__(self) -> None:
        self.size_px: tuple[int, int] = (0, 0)  # texture (width, height)
        self.display_px: tuple[int, int] = (1, 1)
        self.texture = None
        self.buffer: np.ndarray | None = None
        self.uploads = 0
        self._allocate((1, 1))
        dpg.draw_image(self.texture, (0, 0), (1, 1), parent=tags.VIEWPORT_IMAGE_LAYER,
                       tag=tags.VIEWPORT_IMAGE)

    def _allocate(self, size_px: tuple[int, int]) -> None:
        w, h = size_px
        buffer = np.zeros((h, w, 3), dtype=np.float32)
        texture = dpg.add_raw_texture(w, h, buffer, format=dpg.mvFormat_Float_rgb,
                                      parent=tags.TEXTURE_REGISTRY)
        old = self.texture
        self.texture, self.buffer, self.size_px = texture, buffer, (w, h)
        if dpg.does_item_exist(tags.VIEWPORT_IMAGE):
            dpg.configure_item(tags.VIEWPORT_IMAGE, texture_tag=texture)
        if old is not None:
            dpg.delete_item(old)

    def show(self, image: np.ndarray) -> int:
        """Copy ``image`` (h, w, 3) uint8, top row first, into the texture. Returns how many
        GUI frames it takes to appear: 1, or :data:`NEW_TEXTURE_FRAMES` when a texture of a
        new size had to be made (DPG creates it on one frame and draws it on a later one)."""
        h, w = image.shape[:2]
        frames = 1
        if (w, h) != self.size_px:
            self._allocate((w, h))
            frames = NEW_TEXTURE_FRAMES
        np.multiply(image, _SCALE, out=self.buffer)
        self.uploads += 1
        return frames

    def fit(self, display_px: tuple[int, int]) -> None:
        """Stretch the image over a drawlist of ``display_px`` (width, height)."""
        if display_px != self.display_px:
            self.display_px = display_px
            dpg.configure_item(tags.VIEWPORT_DRAWLIST, width=display_px[0], height=display_px[1])
            dpg.configure_item(tags.VIEWPORT_IMAGE, pmin=(0, 0), pmax=display_px)

    def pixels(self) -> np.ndarray:
        """The texture's current content as uint8 (h, w, 3) (for tests)."""
        return np.floor(self.buffer * 255.0 + 0.5).astype(np.uint8)


def available_size(window_px: tuple[int, int], *, min_px: int = 16) -> tuple[int, int]:
    """The drawlist size for a viewport window whose content region is ``window_px``."""
    w, h = window_px
    return max(min_px, int(w)), max(min_px, int(h))


def draw_overlay(handles, selected: str | None, display_px, render_px) -> None:
    """Redraw the light handles (from :func:`editor.ui.navigation.light_handles` at
    ``render_px``) over the image shown at ``display_px``: a ring for a point light, an arrow
    from the camera target for a directional light; the selected light in yellow."""
    dpg.delete_item(tags.VIEWPORT_OVERLAY, children_only=True)
    sx, sy = display_px[0] / render_px[0], display_px[1] / render_px[1]
    for name, (x, y), directional, anchor in handles:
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

"""Selection outline: a ring of ``width_px`` pixels around the silhouettes of named objects.

1. Mark: the selected objects are drawn into stencil bit :data:`BIT` (one of the plugin bits),
   with colour writes and the depth test off, so the whole silhouette is marked, hidden parts
   too.
2. Ring: each object is drawn again once per integer pixel offset inside a disc of radius
   ``width_px`` (instanced, ``outline.glsl``) where the bit is not set; the first copy to reach
   a pixel inverts the bit there, so each ring pixel is blended exactly once. The result is the
   silhouette dilated by that disc, minus the silhouette: drawn on top of everything.
3. The bit is cleared again.
"""
from __future__ import annotations

import numpy as np

from planefx.passes import math3d
from planefx.passes.base import STENCIL_PLUGIN_BITS, RenderContext, View
from planefx.passes.frame import Frame
from planefx.passes.glstate import BLEND_ALPHA, GLState, Stencil
from planefx.passes.plugin import RGB, Field, PassSettings, PluginPass

BIT = 0x10
assert BIT & STENCIL_PLUGIN_BITS == BIT

_MARK = GLState(depth_test=False, depth_write=False, color_write=(False,) * 4,
                stencil=Stencil(func="always", ref=BIT, pass_="replace", write_mask=BIT))
_CLEAR = GLState(depth_test=False, depth_write=False, color_write=(False,) * 4,
                 stencil=Stencil(func="always", pass_="zero", write_mask=BIT))
_RING_STENCIL = Stencil(func="==", ref=0, mask=BIT, pass_="invert", write_mask=BIT)


class OutlineSettings(PassSettings):
    """A ring of ``width_px`` pixels around the silhouettes of the named objects."""

    objects: list[str] = Field(default_factory=list, help="names of the objects to outline")
    color: RGB = Field((1.0, 0.6, 0.0), help="outline colour")
    alpha: float = Field(1.0, ge=0.0, le=1.0, help="outline opacity")
    width_px: int = Field(3, ge=1, le=16, unit="px", help="ring width")


class OutlinePass(PluginPass):
    name = "outline"
    after = ("transparent",)
    Settings = OutlineSettings

    def setup(self, rc: RenderContext) -> None:
        self.program = self.load_program(rc.ctx, "outline.glsl")

    def _selected(self, frame: Frame, settings: dict):
        names = settings["objects"]
        return [it for it in frame.items if it.name in names]

    def skip_reason(self, frame: Frame) -> str | None:
        s = self.settings_in(frame)
        if not s["objects"]:
            return "no objects to outline"
        if not self._selected(frame, s):
            return f"none of the objects to outline is in the scene: {s['objects']}"
        return None

    def draw(self, rc: RenderContext, frame: Frame, view: View) -> None:
        s = self.settings_in(frame)
        items = [it for it in self._selected(frame, s) if view.draws(it)]
        missing = sorted(set(s["objects"]) - {it.name for it in frame.items})
        if missing:
            rc.note(f"no object named {', '.join(map(repr, missing))}")
        rc.apply(_MARK, view)
        for it in items:
            rc.painter.draw(it, view, flat=(0.0, 0.0, 0.0, 0.0))
        alpha = float(s["alpha"])
        rc.apply(GLState(depth_test=False, depth_write=False, stencil=_RING_STENCIL,
                         blend=BLEND_ALPHA if alpha < 1.0 else None), view)
        r = int(s["width_px"])
        w, h = view.size_px
        self.program["u_radius"].value = r
        self.program["u_ndc_per_px"].value = (2.0 / w, 2.0 / h)
        self.program["u_color"].value = (*map(float, s["color"]), alpha)
        self.program["u_clip_from_view"].write(math3d.gl_bytes(view.clip_from_view))
        for it in items:
            self.program["u_view_from_local"].write(
                math3d.gl_bytes(view.view_from_world @ it.world_from_local))
            rc.painter.vao(it.mesh, program=self.program).render(instances=(2 * r + 1) ** 2)
        rc.apply(_CLEAR, view)
        rc.painter.fill((0.0, 0.0, 0.0, 0.0))

    def release(self) -> None:
        if hasattr(self, "program"):
            self.program.release()


def ring_mask(silhouette: np.ndarray, width_px: int) -> np.ndarray:
    """(h, w) bool: the pixels the outline covers for a ``silhouette`` mask: its dilation by
    the disc dx² + dy² <= width_px², minus the silhouette (the pass's rule, for tests)."""
    r = int(width_px)
    out = np.zeros_like(silhouette, dtype=bool)
    h, w = silhouette.shape
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            if dx * dx + dy * dy > r * r:
                continue
            src = silhouette[max(0, -dy):h - max(0, dy), max(0, -dx):w - max(0, dx)]
            out[max(0, dy):h - max(0, -dy), max(0, dx):w - max(0, -dx)] |= src
    return out & ~silhouette


PASSES = [OutlinePass]

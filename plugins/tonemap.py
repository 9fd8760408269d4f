"""Tone mapping: exposure, an extended Reinhard curve and a vignette over the finished frame.

A post effect: it declares ``reads = ("color",)``, so the chain hands it a copy of the frame
drawn so far (resolved when multisampled), and one full-screen triangle (``tonemap.glsl``)
writes every pixel again, in linear RGB:

- x = exposure · C per channel;
- y = x · (1 + x / Lw²) / (1 + x), Lw = exposure · white: the frame value ``white`` becomes 1,
  darker values are lifted and brighter ones compressed (with a large ``white``, plain
  Reinhard x / (1 + x));
- y · (1 − vignette · r²), r the distance of the pixel centre from the view's centre over the
  distance of a corner (1 there), clamped to [0, 1].

It runs last (after the transparent pass and the plugins before it in the project) and is not
redrawn inside mirrors: it maps the finished image once.
"""
from __future__ import annotations

import numpy as np

from planefx.passes.base import RenderContext, View
from planefx.passes.frame import Frame
from planefx.passes.plugin import (COLOR_UNIT, FULLSCREEN_STATE, Field, PassSettings,
                                   PluginPass)


class TonemapSettings(PassSettings):
    """Exposure, then extended Reinhard with a white point, then a vignette."""

    exposure: float = Field(1.5, ge=0.05, le=16.0, unit="factor",
                            help="multiplies the frame's colours before the curve")
    white: float = Field(1.0, ge=0.05, le=100.0,
                         help="the frame value that becomes full white; large values give "
                              "plain Reinhard x / (1 + x)")
    vignette: float = Field(0.0, ge=0.0, le=1.0, unit="fraction",
                            help="darkening in the corners (1 − vignette · r², r = 1 in a "
                                 "corner)")


def tonemap(rgb, settings: dict, size_px: tuple[int, int]) -> np.ndarray:
    """The pass's output for an (h, w, 3) image ``rgb`` in [0, 1], top row first, under
    ``settings`` (float64, for tests)."""
    w, h = size_px
    x = settings["exposure"] * np.asarray(rgb, dtype=np.float64)
    lw = settings["exposure"] * settings["white"]
    y = x * (1.0 + x / lw ** 2) / (1.0 + x)
    aspect = np.array([w, h], dtype=np.float64) / max(w, h)
    u = ((np.arange(w) + 0.5) / w - 0.5) * aspect[0]
    v = ((np.arange(h) + 0.5) / h - 0.5) * aspect[1]
    r2 = (u[None, :] ** 2 + v[:, None] ** 2) / (0.25 * (aspect ** 2).sum())
    return np.clip(y * (1.0 - settings["vignette"] * r2)[..., None], 0.0, 1.0)


class TonemapPass(PluginPass):
    name = "tonemap"
    after = ("transparent",)
    reads = ("color",)
    writes = ("color",)
    Settings = TonemapSettings

    def setup(self, rc: RenderContext) -> None:
        self.fs = self.load_fullscreen(rc.ctx, "tonemap.glsl")
        self.fs["u_color"].value = COLOR_UNIT

    def skip_reason(self, frame: Frame) -> str | None:
        s = self.settings_in(frame)
        if s["exposure"] == 1.0 and s["white"] == 1.0 and s["vignette"] == 0.0:
            return "exposure 1, white 1 and no vignette leave the image as it is"
        return None

    def draw(self, rc: RenderContext, frame: Frame, view: View) -> None:
        s = self.settings_in(frame)
        w, h = view.size_px
        self.fs["u_exposure"].value = float(s["exposure"])
        self.fs["u_white"].value = float(s["white"])
        self.fs["u_vignette"].value = float(s["vignette"])
        self.fs["u_aspect"].value = (w / max(w, h), h / max(w, h))
        rc.apply(FULLSCREEN_STATE, view)
        self.fs.draw()

    def release(self) -> None:
        if hasattr(self, "fs"):
            self.fs.release()


PASSES = [TonemapPass]

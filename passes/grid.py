"""A ground grid for an editor's viewport: lines on the plane y = 0 every ``spacing`` scene
units, ``lines`` of them either side of ``centre`` (x, z), the X axis red and the Z axis blue,
fading out towards the grid's edge (per vertex: the lines are cut in pieces). Drawn after the opaque surfaces and their effects, before
the transparent ones, depth-tested against the scene (pulled towards the viewer by a tiny
depth bias so it shows on a floor at y = 0) and not written to depth; never in reflections.

Not a built-in of the chain: an editor adds it (``extra_passes``) and switches it on per
frame through ``frame.passes.plugins["grid"]``, so it never reaches a saved file or a render.
"""
from __future__ import annotations

import numpy as np

from .base import RenderContext, View
from .frame import Frame
from .glstate import BLEND_ALPHA, GLState
from .plugin import Field, PassSettings, PluginPass
from . import math3d

__all__ = ["GridPass", "GridSettings", "grid_lines"]

_STATE = GLState(depth_func="<=", depth_write=False, blend=BLEND_ALPHA)
_MINOR = (0.3, 0.3, 0.33, 0.45)
_AXES = ((0.9, 0.25, 0.25, 0.8), (0.3, 0.45, 0.95, 0.8))  # the X axis (z = 0), the Z axis


class GridSettings(PassSettings):
    """A grid on the ground plane y = 0 (an editor overlay)."""

    enabled: bool = Field(False, help="draw the grid")
    spacing: float = Field(1.0, ge=1e-6, unit="scene units", help="distance between lines")
    lines: int = Field(10, ge=1, le=200, help="lines on each side of the centre")
    centre: tuple[float, float] = Field((0.0, 0.0), unit="scene units",
                                        help="(x, z) the grid is centred on (a multiple of "
                                             "spacing)")


def grid_lines(spacing: float, lines: int, centre, *, pieces: int = 8) -> np.ndarray:
    """(N, 6) float32 line-segment ends ``(x, z, r, g, b, a)``, two per segment: each line cut
    in ``pieces``, alpha fading from full at half the grid's radius to 0 at its edge."""
    cx, cz = (round(float(c) / spacing) * spacing for c in centre)
    r = lines * spacing
    t = np.linspace(-r, r, pieces + 1)
    out = []
    for i in range(-lines, lines + 1):
        x, z = cx + i * spacing, cz + i * spacing
        for ends, rgba in (
                (np.c_[np.full_like(t, x), cz + t], _AXES[1] if abs(x) < 1e-9 * spacing else _MINOR),
                (np.c_[cx + t, np.full_like(t, z)], _AXES[0] if abs(z) < 1e-9 * spacing else _MINOR)):
            d = np.hypot(ends[:, 0] - cx, ends[:, 1] - cz)
            fade = np.clip((r - d) / (0.5 * r), 0.0, 1.0)
            for k in range(pieces):
                for j in (k, k + 1):
                    out.append([*ends[j], *rgba[:3], rgba[3] * fade[j]])
    return np.array(out, dtype=np.float32)


class GridPass(PluginPass):
    name = "grid"
    after = ("opaque",)
    before = ("transparent",)
    Settings = GridSettings
    #: how far (NDC depth) the lines are pulled towards the viewer
    DEPTH_BIAS = 2e-5

    def setup(self, rc: RenderContext) -> None:
        self.program = self.load_program(rc.ctx, "grid.glsl")
        self._key = None
        self._vbo = self._vao = None

    def enabled(self, frame: Frame) -> bool:
        return bool(self.settings_in(frame)["enabled"])

    def draw(self, rc: RenderContext, frame: Frame, view: View) -> None:
        s = self.settings_in(frame)
        key = (float(s["spacing"]), int(s["lines"]), tuple(s["centre"]))
        if key != self._key:
            data = grid_lines(*key)
            if self._vbo is not None:
                self._vao.release()
                self._vbo.release()
            self._vbo = rc.ctx.buffer(data.tobytes())
            self._vao = rc.ctx.vertex_array(self.program,
                                            [(self._vbo, "2f 4f", "in_xz", "in_rgba")])
            self._key = key
        self.program["u_clip_from_world"].write(math3d.gl_bytes(view.clip_from_world))
        self.program["u_depth_bias"].value = self.DEPTH_BIAS
        rc.apply(_STATE, view)
        self._vao.render(rc.ctx.LINES)

    def release(self) -> None:
        for obj in (getattr(self, "_vao", None), getattr(self, "_vbo", None),
                    getattr(self, "program", None)):
            if obj is not None:
                obj.release()

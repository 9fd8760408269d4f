"""Distance fog: opaque surfaces fade into the fog colour with their view depth d (distance
along the camera's view axis, scene units).

Fog factor f (the fraction of fog colour), with s = ``start``:
``exp``: f = 1 − exp(−density · max(d − s, 0)); ``linear``: f = clamp((d − s) / (end − s), 0, 1).
The pixel becomes f · fog + (1 − f) · C. The fog colour is the background's when
``color_from_background`` (the default), else ``color``; the background itself counts as
infinitely far (f = 1).

Runs after the opaque, reflection and shadow passes, before the transparent one: each opaque
item (mirrors included) is drawn again with ``fog.glsl`` where its depth equals the depth
buffer's, blending the fog in; stencil bit :data:`BIT` makes every pixel fogged once. So
shadows are fogged with their receiver, a mirror's reflection with the mirror's own depth, and
transparent objects are not fogged.
"""
from __future__ import annotations

from typing import Literal

import numpy as np

from planefx.passes import math3d
from planefx.passes.base import STENCIL_PLUGIN_BITS, RenderContext, View
from planefx.passes.frame import Frame
from planefx.passes.glstate import BLEND_ALPHA, GLState, Stencil
from planefx.passes.plugin import RGB, Field, PassSettings, PluginPass

BIT = 0x20
assert BIT & STENCIL_PLUGIN_BITS == BIT

_FOG = GLState(depth_func="==", depth_write=False, blend=BLEND_ALPHA,
               stencil=Stencil(func="==", ref=0, mask=BIT, pass_="invert", write_mask=BIT))
_CLEAR = GLState(depth_test=False, depth_write=False, color_write=(False,) * 4,
                 stencil=Stencil(func="always", pass_="zero", write_mask=BIT))


def fog_factor(depth, settings: dict) -> np.ndarray:
    """f for view depth(s) ``depth`` (scene units) under ``settings`` (float64, for tests)."""
    d = np.maximum(np.asarray(depth, dtype=np.float64) - settings["start"], 0.0)
    if settings["mode"] == "exp":
        return 1.0 - np.exp(-settings["density"] * d)
    return np.clip(d / (settings["end"] - settings["start"]), 0.0, 1.0)


class FogSettings(PassSettings):
    """Distance fog: f = 1 − exp(−density·max(d − start, 0)) or linear from start to end."""

    mode: Literal["exp", "linear"] = Field("exp", help="exp: exponential in the distance "
                                                       "past start; linear: from start to end")
    density: float = Field(0.1, ge=0.0, unit="1/scene unit", help="exp fog: how fast it "
                                                                   "thickens")
    start: float = Field(0.0, ge=0.0, unit="scene units", help="view depth where fog begins")
    end: float = Field(30.0, ge=0.0, unit="scene units", help="linear fog: view depth of "
                                                              "full fog")
    color_from_background: bool = Field(True, help="fog in the background's colour")
    color: RGB = Field((0.6, 0.65, 0.7), help="fog colour when not the background's")


class FogPass(PluginPass):
    name = "fog"
    after = ("opaque", "reflection", "shadow")
    before = ("transparent",)
    Settings = FogSettings

    @classmethod
    def check_settings(cls, settings: dict) -> dict[str, str]:
        if settings["mode"] == "linear" and settings["end"] <= settings["start"]:
            return {"end": f"must be > start ({settings['start']!r}) for linear fog, "
                           f"got {settings['end']!r}"}
        return {}

    def setup(self, rc: RenderContext) -> None:
        self.program = self.load_program(rc.ctx, "fog.glsl")

    def skip_reason(self, frame: Frame) -> str | None:
        s = self.settings_in(frame)
        if s["mode"] == "exp" and s["density"] == 0.0:
            return "fog density is 0"
        return None

    def draw(self, rc: RenderContext, frame: Frame, view: View) -> None:
        s = self.settings_in(frame)
        fog = frame.background if s["color_from_background"] else s["color"]
        fog = tuple(float(c) for c in fog)
        u = self.program
        u["u_mode"].value = 0 if s["mode"] == "exp" else 1
        u["u_density"].value = float(s["density"])
        u["u_start"].value = float(s["start"])
        u["u_end"].value = float(s["end"])
        u["u_fog"].value = fog
        u["u_clip_from_view"].write(math3d.gl_bytes(view.clip_from_view))
        rc.apply(_FOG, view)
        for it in frame.items:
            if it.transparent or not view.draws(it):
                continue
            u["u_view_from_local"].write(math3d.gl_bytes(view.view_from_world @ it.world_from_local))
            rc.painter.vao(it.mesh, program=self.program).render()
        if fog != tuple(float(c) for c in frame.background):
            rc.painter.fill((*fog, 1.0), depth=1.0)  # the background: infinitely far, f = 1
        rc.apply(_CLEAR, view)
        rc.painter.fill((0.0, 0.0, 0.0, 0.0))

    def release(self) -> None:
        if hasattr(self, "program"):
            self.program.release()


PASSES = [FogPass]

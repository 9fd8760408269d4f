"""The colour blend factors (src_color, dst_color and their complements): issued by the
tracker, read back from the driver, and blending real pixels as the formulas say."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from planefx.passes import gl
from planefx.passes.glstate import (BLEND_FACTORS, BLEND_MULTIPLY, BASELINE, Blend, GLState,
                                    read_back)
from planefx.passes.lit import ScenePainter
from planefx.passes.plugin import FULLSCREEN_STATE, FullScreen, PluginPass
from planefx.passes.tracker import StateTracker
from planefx.passes.target import FrameTarget
from plugscenes import BOX, FLOOR, frame, without_plugins

COLOR_FACTORS = ("src_color", "one_minus_src_color", "dst_color", "one_minus_dst_color")


def test_every_factor_round_trips_through_the_driver(gl_ctx):
    tracker = StateTracker()
    tracker.force(BASELINE)
    try:
        for f in BLEND_FACTORS:
            for state in (GLState(blend=Blend(f, f, f, f)),
                          GLState(blend=Blend("one", f, f, "zero"))):
                tracker.apply(state)
                assert read_back() == state
    finally:
        tracker.force(BASELINE)


def test_a_factor_no_state_declares_is_reported_not_raised(gl_ctx):
    tracker = StateTracker()
    tracker.force(GLState(blend=Blend()))
    gl.glBlendFuncSeparate(0x8001, 0x8002, gl.ONE, gl.ZERO)  # CONSTANT_COLOR and its complement
    try:
        assert read_back().blend == "Blend(0x8001, 0x8002, one, zero)"
    finally:
        tracker.force(BASELINE)


@pytest.mark.parametrize("factor", COLOR_FACTORS)
def test_colour_factors_blend_real_pixels(gl_ctx, factor):
    """A flat colour S over a cleared colour D with Blend(factor, "zero") gives factor · S."""
    d, s = np.array([0.2, 0.6, 1.0]), np.array([0.5, 0.25, 0.75])
    k = {"src_color": s, "one_minus_src_color": 1 - s, "dst_color": d,
         "one_minus_dst_color": 1 - d}[factor]
    target, painter, tracker = FrameTarget(gl_ctx, (8, 8)), ScenePainter(gl_ctx), StateTracker()
    try:
        tracker.force(BASELINE)
        target.bind()
        target.clear(d)
        tracker.apply(GLState(depth_test=False, blend=Blend(factor, "zero", "one", "zero")))
        painter.fill((*s, 1.0))
        tracker.apply(BASELINE)
        img = target.read()
        want = np.floor(255 * np.clip(k * s, 0, 1) + 0.5)
        assert np.abs(img.reshape(-1, 3) - want).max() <= 1
    finally:
        painter.release()
        target.release()
        gl.glBindFramebuffer(gl.FRAMEBUFFER, 0)


def test_a_multiplying_full_screen_pass(make_renderer):
    """BLEND_MULTIPLY from a full-screen triangle: C = k · C_frame, no read of the frame."""

    class Half(PluginPass):
        name = "half"

        def setup(self, rc):
            self.fs = FullScreen(rc.ctx, "out vec4 f_color;\n"
                                         "void main() { f_color = vec4(0.5, 0.25, 1.0, 1.0); }")

        def draw(self, rc, frame, view):
            rc.apply(replace(FULLSCREEN_STATE, blend=BLEND_MULTIPLY), view)
            self.fs.draw()

        def release(self):
            self.fs.release()

    fr = frame([FLOOR, BOX], plugins={"half": {"enabled": True}})
    r = make_renderer(extra_passes=[Half()])
    img, _ = r.render(fr)
    assert r.chain.reads.copies == []
    plain, _ = make_renderer().render(without_plugins(fr))
    want = np.floor(plain * np.array([0.5, 0.25, 1.0]) + 0.5)
    assert np.abs(img - want).max() <= 1

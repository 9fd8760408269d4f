"""The physical light model's sRGB frame target: GL_FRAMEBUFFER_SRGB on exactly for the draws
that write colour and off after the frame, the background cleared to the reference's encode
byte for byte, and the readback of dark shading within one level of the reference's encode."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from planefx import reference
from planefx.passes import gl
from planefx.passes.glstate import BASELINE, GLState
from planefx.passes.plugin import PluginPass
from planefx.passes.srgb import encode_srgb
from planefx.passes.target import FrameTarget
from planefx.passes.tracker import StateTracker
from physscenes import box, floor, frame, project

LAMP = {"name": "lamp", "position": [0.4, 3.0, 0.3, 1], "intensity": 6.0}
NO_COLOUR = GLState(color_write=(False, False, False, False))
ALPHA_ONLY = GLState(color_write=(False, False, False, True))
#: near black, where the encode is steepest (12.92·c below 0.0031308), and a spread above
DARK = np.concatenate([np.linspace(0.0, 0.012, 97), np.linspace(0.012, 1.0, 83)])


def srgb_enabled() -> bool:
    return gl.is_enabled(gl.FRAMEBUFFER_SRGB)


def test_the_switch_follows_the_colour_writes(gl_ctx):
    t = StateTracker()
    t.force(BASELINE)
    t.set_srgb(True)
    seen = []
    for s in (NO_COLOUR, BASELINE, ALPHA_ONLY, GLState(color_write=(False, True, False, False)),
              NO_COLOUR, replace(NO_COLOUR, depth_func="always")):
        t.apply(s)
        seen.append(srgb_enabled())
    assert seen == [False, True, False, True, False, False]
    t.set_srgb(False)
    t.apply(BASELINE)
    assert not srgb_enabled()


def test_the_clear_is_the_reference_encode_byte_for_byte(gl_ctx):
    target = FrameTarget(gl_ctx, (4, 2), linear=True)
    try:
        got = []
        for v in DARK:
            target.bind()
            target.clear((v, v, v))
            got.append(target.read()[0, 0, 0])
        assert np.array_equal(got, encode_srgb(DARK))
        assert not srgb_enabled()  # on for the clear only
    finally:
        target.release()


def dark_scene(background, ambient=0.002, intensity=0.04):
    data = project([floor(), box("post", (-0.3, 0.0, -0.3), (0.3, 1.2, 0.3))],
                   [dict(LAMP, intensity=intensity)], ambient=ambient, background=background)
    return frame(data)


@pytest.mark.parametrize("samples", [0, 4])
def test_a_dark_frame_is_the_reference_and_leaves_the_switch_off(make_renderer, samples):
    f = dark_scene((0.0021, 0.0009, 0.0031))
    img, _ = make_renderer(samples=samples).render(f)
    assert not srgb_enabled()
    ref = reference.render(f)
    want = ref.to_uint8()
    inner = ref.interior_mask()
    background = inner & (ref.item == -1)
    assert background.sum() > 100
    assert (img[background] == want[background]).all()  # the clear: exact
    lit = inner & (ref.item >= 0)
    assert lit.sum() > 1000 and want[lit].max() < 40  # the dark end of the encode
    assert np.abs(img[lit].astype(int) - want[lit]).max() <= 1


class ColourlessPlugin(PluginPass):
    """Draws into the stencil only (colour writes off), as a plugin's mark would."""

    name = "colourless"

    def draw(self, rc, frame, view):
        rc.apply(NO_COLOUR)
        assert not srgb_enabled()
        rc.painter.fill((1.0, 0.0, 1.0, 1.0))
        rc.apply(BASELINE)
        assert srgb_enabled()


def test_a_plugin_drawing_without_colour_is_not_taken_for_a_leak(make_renderer):
    f = dark_scene((0.2, 0.2, 0.2), ambient=0.2, intensity=6.0)
    disabled = []
    r = make_renderer(extra_passes=[ColourlessPlugin()],
                      on_disable=lambda n, why: disabled.append((n, why)))
    img, stats = r.render(f)
    assert disabled == [] and {p.name: p.ran for p in stats.passes}["colourless"]
    clean, _ = make_renderer().render(f)
    assert np.array_equal(img, clean)

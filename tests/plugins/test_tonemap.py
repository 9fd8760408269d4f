"""The tone-map plugin's pixels: exposure, extended Reinhard and vignette (plugins/tonemap.py:
``tonemap``, float64) applied to the reference image and to the GL frame without the plugin,
with and without MSAA; its skip reason and its settings' bounds."""
from __future__ import annotations

import numpy as np
import pytest

from planefx import reference
from planefx.passes.plugin import validate_settings
from planefx.passes.settings import SettingsError
from planefx.plugins.tonemap import TonemapPass, tonemap
from plugscenes import BOX, FLOOR, SPHERE, bundled_passes, frame, render_both, without_plugins

CASES = {
    "brighter": {"exposure": 2.0, "white": 1.5},
    "reinhard": {"exposure": 1.0, "white": 100.0},
    "darker_vignette": {"exposure": 0.6, "white": 0.8, "vignette": 0.7},
    "white_below_one": {"exposure": 1.5, "white": 0.5, "vignette": 0.2},  # clamps
}


def _frame(raw):
    return frame([FLOOR, BOX, SPHERE], plugins={"tonemap": {"enabled": True, **raw}},
                 background=(0.3, 0.45, 0.6))


@pytest.mark.parametrize("case", sorted(CASES))
def test_tonemap_pixels_follow_the_formula(make_renderer, case):
    fr = _frame(CASES[case])
    settings = validate_settings(TonemapPass, fr.passes.plugins["tonemap"])
    img, plain, stats = render_both(make_renderer, fr)
    rep = {p.name: p for p in stats.passes}["tonemap"]
    assert rep.ran and rep.reason is None
    size = fr.camera.size_px
    # SPEC's check against the reference: every non-edge pixel within 2/255
    ref = reference.render(fr)
    want = reference.quantize(tonemap(ref.rgb, settings, size))
    mask = ref.interior_mask()
    diff = np.abs(img.astype(int) - want.astype(int)).max(axis=2)
    assert mask.mean() > 0.8 and diff[mask].max() <= 2, f"{(diff[mask] > 2).sum()} off"
    # and on the GL frame it read: every pixel within 1/255 (float32 on the GPU)
    exact = np.floor(255 * tonemap(plain / 255.0, settings, size) + 0.5)
    assert np.abs(img - exact).max() <= 1
    assert np.abs(img.astype(int) - plain.astype(int)).max() > 20  # it did something


def test_with_msaa_it_maps_the_resolved_frame(make_renderer):
    fr = _frame(CASES["darker_vignette"])
    settings = validate_settings(TonemapPass, fr.passes.plugins["tonemap"])
    img, _ = make_renderer(extra_passes=bundled_passes(fr), samples=4).render(fr)
    plain, _ = make_renderer(samples=4).render(without_plugins(fr))
    exact = np.floor(255 * tonemap(plain / 255.0, settings, fr.camera.size_px) + 0.5)
    assert np.abs(img - exact).max() <= 1


def test_identity_settings_are_skipped_with_a_reason(make_renderer):
    fr = _frame({"exposure": 1.0, "white": 1.0})
    img, plain, stats = render_both(make_renderer, fr)
    rep = {p.name: p for p in stats.passes}["tonemap"]
    assert not rep.ran and "leave the image as it is" in rep.reason
    assert np.array_equal(img, plain)
    x = np.linspace(0, 1, 11)  # and they are the identity indeed
    assert np.allclose(tonemap(np.stack([x] * 3, -1)[None], fr.passes.plugins["tonemap"]
                               | {"vignette": 0.0}, (11, 1))[0, :, 0], x)


def test_settings_are_bounded():
    with pytest.raises(SettingsError, match=r"\$\.passes\.tonemap\.exposure: must be in "
                                            r"\[0\.05, 16\]"):
        validate_settings(TonemapPass, {"exposure": 0})
    with pytest.raises(SettingsError, match=r"\$\.passes\.tonemap\.vignette: must be in \[0, 1\]"):
        validate_settings(TonemapPass, {"vignette": 1.5})

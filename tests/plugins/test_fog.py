"""The fog plugin's pixels: the reference image (no fog) blended with the fog colour by the fog
formula at each pixel's view depth, worked out in float64 from the ray through the pixel."""
from __future__ import annotations

import numpy as np
import pytest

from planefx import reference
from planefx.plugins.fog import FogPass, fog_factor
from planefx.passes.plugin import validate_settings
from planefx.passes.settings import SettingsError as PluginSettingsError
from plugscenes import BOX, FLOOR, frame, render_both

BOX_LO = np.array([-1.7, 0.0, -1.0])
BOX_HI = np.array([-0.7, 1.0, 0.0])


def view_depth(fr) -> np.ndarray:
    """(h, w) view depth of the first hit on the floor (y = 0) or the box (slab method); inf
    where the ray hits neither. Rays are scaled to unit view depth, so t is the view depth."""
    eye, dirs = reference.primary_rays(fr.camera)
    with np.errstate(divide="ignore", invalid="ignore"):
        t_floor = np.where(dirs[:, 1] < 0, -eye[1] / dirs[:, 1], np.inf)
        t0 = (BOX_LO - eye) / dirs
        t1 = (BOX_HI - eye) / dirs
    near = np.nanmax(np.minimum(t0, t1), axis=1)
    far = np.nanmin(np.maximum(t0, t1), axis=1)
    t_box = np.where((near <= far) & (far > 0), near, np.inf)
    w, h = fr.camera.size_px
    return np.minimum(t_floor, t_box).reshape(h, w)


def expected(fr, settings, fog_rgb):
    ref = reference.render(fr)
    d = view_depth(fr)
    f = np.where(np.isfinite(d), fog_factor(np.where(np.isfinite(d), d, 0), settings), 1.0)
    rgb = f[..., None] * np.asarray(fog_rgb) + (1 - f[..., None]) * ref.rgb
    return ref, reference.quantize(rgb), d


SCENES = {
    "exp": {"mode": "exp", "density": 0.12, "start": 1.0},
    "linear": {"mode": "linear", "start": 7.0, "end": 20.0},
    "exp_own_colour": {"mode": "exp", "density": 0.2, "start": 0.0,
                       "color_from_background": False, "color": [0.9, 0.8, 0.6]},
}


@pytest.mark.parametrize("case", sorted(SCENES))
def test_fog_pixels_follow_the_formula(make_renderer, case):
    raw = {"enabled": True, **SCENES[case]}
    fr = frame([FLOOR, BOX], plugins={"fog": raw}, background=(0.55, 0.6, 0.68))
    settings = validate_settings(FogPass, raw)
    fog_rgb = fr.background if settings["color_from_background"] else settings["color"]
    img, plain, stats = render_both(make_renderer, fr)
    rep = {p.name: p for p in stats.passes}
    assert rep["fog"].ran and rep["fog"].reason is None
    ref, want, depth = expected(fr, settings, fog_rgb)
    mask = ref.interior_mask()
    diff = np.abs(img.astype(int) - want.astype(int)).max(axis=2)
    assert mask.sum() > 0.8 * mask.size
    assert diff[mask].max() <= 2, f"{(diff[mask] > 2).sum()} pixels off, max {diff[mask].max()}"
    # nearer than start: untouched, byte for byte
    near = np.isfinite(depth) & (depth < settings["start"] - 0.05)
    if case == "linear":
        assert near.sum() > 200
    assert np.array_equal(img[near], plain[near])
    # fog really is there: far floor pixels moved towards the fog colour
    far = mask & np.isfinite(depth) & (depth > 12)
    assert far.sum() > 50
    assert np.abs(img[far].astype(int) - plain[far].astype(int)).max() > 20


def test_background_takes_the_fog_colour(make_renderer):
    fr = frame([BOX], plugins={"fog": {"color_from_background": False,
                                       "color": [1.0, 0.5, 0.0]}})
    img, plain, _ = render_both(make_renderer, fr)
    sky = (plain == plain[0, 0]).all(axis=2)
    assert sky.sum() > 0.5 * sky.size
    assert (img[sky] == [255, 128, 0]).all()


def test_settings_are_checked():
    with pytest.raises(PluginSettingsError, match=r"\$\.passes\.fog\.end: must be > start"):
        validate_settings(FogPass, {"mode": "linear", "start": 5, "end": 5})
    with pytest.raises(PluginSettingsError, match=r"\$\.passes\.fog\.mode: must be one of"):
        validate_settings(FogPass, {"mode": "exp2"})
    with pytest.raises(PluginSettingsError, match=r"\$\.passes\.fog\.density: must be in \[0"):
        validate_settings(FogPass, {"density": -1})


def test_zero_density_is_skipped_with_a_reason(make_renderer):
    fr = frame([FLOOR], plugins={"fog": {"density": 0}})
    _, _, stats = render_both(make_renderer, fr)
    rep = {p.name: p for p in stats.passes}["fog"]
    assert not rep.ran and rep.reason == "fog density is 0"

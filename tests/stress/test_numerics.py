"""Numerical stress: the GL chain against the float64 reference on non-edge pixels, in scenes
that push float32 (docs/numerics.md has the measured limits and why).

Every case renders with every pass on (mirror, receiver, transparent object where the scene
has them) and must match ``reference.render`` exactly (tests/pixels.py: within 2/255 on every
non-edge pixel). Degenerate cases must be skipped with their reason, never crash.
"""
from __future__ import annotations


import numpy as np
import pytest

from planefx import reference
from pixels import compare
from stress import scenes

OFFSET_DIR = np.array([1.0, 0.5, -0.7])


def _check(renderer, doc, *, min_compared=2000):
    frame = scenes.frame_of(doc)
    image, stats = renderer.render(frame)
    ref = reference.render(frame)
    c = compare(image, ref)
    assert c.compared >= min_compared, "the scene should fill the image"
    assert c.mismatch_fraction == 0.0, str(c)
    return stats


def _reasons(stats) -> str:
    return " | ".join(f"{p.name}: {p.reason}" for p in stats.passes if p.reason)


@pytest.mark.parametrize("exponent", [3, 4, 5, 6, 7, 8, 9, 10])
def test_scene_far_from_the_origin(make_renderer, exponent):
    """Camera-relative float64 composition (passes/lit.py) keeps float32 uploads small."""
    stats = _check(make_renderer(), scenes.showcase_like(offset=OFFSET_DIR * 10.0 ** exponent))
    assert all(p.ran for p in stats.passes), _reasons(stats)


def test_far_translation_changes_no_pixel(make_renderer):
    """At 1e6 from the origin the image is the very image at the origin (GL against GL)."""
    r = make_renderer()
    near, _ = r.render(scenes.frame_of(scenes.showcase_like()))
    far, _ = r.render(scenes.frame_of(scenes.showcase_like(offset=OFFSET_DIR * 1e6)))
    assert np.abs(near.astype(int) - far).max() <= 1


@pytest.mark.parametrize("scale", [1e-6, 1e-3, 1e3, 1e6])
def test_huge_and_tiny_scales(make_renderer, scale):
    """The whole scene (camera, near/far, light, object scales) scaled by ``scale``."""
    _check(make_renderer(), scenes.showcase_like(scale=scale))


@pytest.mark.parametrize("depth", ["depth24", "depth32f"])
@pytest.mark.parametrize("near,far", [(1e-4, 1e3), (0.1, 1e8)])
def test_extreme_near_far_ratios(make_renderer, depth, near, far):
    """Near/far ratios of 1e7 and 1e9: the scene's depth gaps stay above the resolution."""
    _check(make_renderer(depth=depth), scenes.showcase_like(near=near, far=far))


@pytest.mark.parametrize("near", [0.1, 0.01, 0.001])
def test_depth_resolution_law(make_renderer, near):
    """Two surfaces ``gap`` apart at distance z are ordered right once gap >= 3·z²/(near·2²⁴)
    (standard depth mapping: a float depth buffer resolves no finer, docs/numerics.md)."""
    gap = 3 * 10.0 ** 2 / (near * 2 ** 24)
    for depth in ("depth24", "depth32f"):
        _check(make_renderer(depth=depth), scenes.depth_layers(near, 1000.0, gap),
               min_compared=1000)


@pytest.mark.parametrize("height", [1.0, 1e-2, 1e-3, 1e-4])
def test_light_nearly_on_the_receiver_plane(make_renderer, height):
    """Shadows stretch to the horizon as the light approaches the floor's plane."""
    stats = _check(make_renderer(), scenes.light_near_plane(height))
    assert next(p for p in stats.passes if p.name == "shadow").ran


@pytest.mark.parametrize("height", [1e-5, 1e-7, 0.0])
def test_light_on_the_receiver_plane_is_skipped_with_reason(make_renderer, height):
    """Within 1e-6 of the scene size from the plane the light casts nothing (SPEC §2)."""
    stats = _check(make_renderer(), scenes.light_near_plane(height))
    shadow = next(p for p in stats.passes if p.name == "shadow")
    assert not shadow.ran and "plane" in shadow.reason


@pytest.mark.parametrize("height", [1.0, 0.1, 1e-2, 1e-3])
def test_mirror_at_grazing_angles(make_renderer, height):
    """Eye ``height`` above a floor mirror: grazing angles down to height/200 rad."""
    stats = _check(make_renderer(), scenes.grazing_mirror(height))
    assert next(p for p in stats.passes if p.name == "reflection").ran


def test_mirror_seen_edge_on_is_skipped_with_reason(make_renderer):
    stats = _check(make_renderer(), scenes.grazing_mirror(1e-5))
    refl = next(p for p in stats.passes if p.name == "reflection")
    assert "edge-on" in (refl.reason or ""), _reasons(stats)


@pytest.mark.parametrize("scale", [(1, 1e-3, 1), (1, 1e-6, 1), (1e-4, 1, 1), (1e3, 1, 1e-3)])
def test_near_degenerate_normals(make_renderer, scale):
    """A squashed sphere: its inverse-transpose normal matrix has entries up to 1e6."""
    _check(make_renderer(), scenes.flattened(scale), min_compared=1000)


def test_squashed_sphere_is_shaded_like_a_disc(make_renderer):
    """At scale y = 1e-6 the sphere is a flat disc: its top is lit like the plane y = 0.5
    facing +Y (the normal matrix's 1e6 entry is renormalised, not lost). Checked by hand on
    the reference, then GL against the reference."""
    frame = scenes.frame_of(scenes.flattened((1, 1e-6, 1), rotation=(0, 0, 0)))
    image, _ = make_renderer().render(frame)
    ref = reference.render(frame)
    origin, dirs = reference.primary_rays(frame.camera)
    w = frame.camera.size_px[0]
    light = frame.lights[0].position[:3]
    ys, xs = np.nonzero((ref.item == 1) & ref.interior_mask())
    for y, x in list(zip(ys, xs))[::97]:
        d = dirs[y * w + x]
        p = origin + d * (0.5 - origin[1]) / d[1]  # on the disc's top
        lam = 0.2 + 0.9 * max(0.0, (light - p)[1] / np.linalg.norm(light - p))
        expected = np.floor(255 * np.clip(np.array([0.9, 0.7, 0.3]) * lam, 0, 1) + 0.5)
        assert np.abs(ref.to_uint8()[y, x].astype(int) - expected).max() <= 1
    assert compare(image, ref).mismatch_fraction == 0.0

"""docs/plugins.md's multi-pass examples, run as written: the bloom (two blurs into targets of
its own, then added onto the frame) against its formula in numpy, on the frame it read and on
the reference image; the off-screen target following the view's size; the wireframe's
declared rasterizer state."""
from __future__ import annotations

import sys

import numpy as np
import pytest

from planefx import reference
from planefx.passes.discovery import discover
from planefx.passes.offscreen import OffscreenTarget
from plugscenes import BOX, FLOOR, SPHERE, dilate, frame, without_plugins
from test_docs_example import blocks

BRIGHT = {"name": "lamp", "mesh": {"primitive": "sphere", "radius": 0.45},
          "transform": {"translation": [0.0, 1.6, 0.8]}, "material": {"color": [1, 1, 0.9]}}


@pytest.fixture
def bloom_reg(tmp_path):
    """A registry of the page's bloom plugin, saved with its two .glsl files."""
    (tmp_path / "bloom.py").write_text(blocks("python")[4])
    (tmp_path / "bloom_blur.glsl").write_text(blocks("glsl")[2])
    (tmp_path / "bloom_add.glsl").write_text(blocks("glsl")[3])
    reg = discover([tmp_path], entry_points=False)
    assert reg.names() == ["bloom"] and reg.problems == []
    return reg


def bloom(rgb: np.ndarray, s, weights) -> np.ndarray:
    """The bloom of float ``rgb`` (H, W, 3) in float64: rgb + strength · G(max(rgb −
    threshold, 0)), G the separable blur of the page's ``weights`` with edges clamped;
    clamped to [0, 1]."""
    r = s["radius_px"]
    w = np.array(weights(r))
    src = np.maximum(rgb - s["threshold"], 0.0)
    h, wd = src.shape[:2]

    def blur(a, axis, n):
        return sum(w[abs(i)] * np.take(a, np.clip(np.arange(n) + i, 0, n - 1), axis=axis)
                   for i in range(-r, r + 1))
    return np.clip(rgb + s["strength"] * blur(blur(src, 1, wd), 0, h), 0.0, 1.0)


@pytest.mark.parametrize("raw", [{}, {"threshold": 0.3, "radius_px": 3, "strength": 2.0}])
def test_the_bloom_example_adds_the_blurred_bright_parts(make_renderer, bloom_reg, raw):
    fr = frame([FLOOR, BOX, SPHERE, BRIGHT], plugins={"bloom": raw}, background=(0.05,) * 3)
    passes, problems = bloom_reg.instantiate(fr.passes.plugins)
    assert problems == []
    s, weights = passes[0].settings, sys.modules[type(passes[0]).__module__].weights
    img, stats = make_renderer(extra_passes=passes).render(fr)
    assert {p.name: p.ran for p in stats.passes}["bloom"] and stats.problems == []
    plain, _ = make_renderer().render(without_plugins(fr))
    # on the frame it read: every pixel within 1/255 (half floats in the targets)
    want = np.floor(255 * bloom(plain / 255.0, s, weights) + 0.5)
    assert np.abs(img - want).max() <= 1
    assert np.abs(img.astype(int) - plain).max() > 20  # it did something
    # on the reference image: the pixels whose blur reads no edge pixel, within 2/255
    ref = reference.render(without_plugins(fr))
    want_ref = np.floor(255 * bloom(ref.rgb, s, weights) + 0.5)
    far = ~dilate(~ref.interior_mask(), 2 * s["radius_px"] + 1)
    assert far.mean() > 0.3
    assert np.abs(img - want_ref).max(axis=2)[far].max() <= 2


def test_a_target_follows_the_view_and_is_released(gl_ctx, make_renderer, bloom_reg):
    fr = frame([FLOOR, BRIGHT], plugins={"bloom": {}})
    passes, _ = bloom_reg.instantiate(fr.passes.plugins)
    r = make_renderer(extra_passes=passes)
    r.render(fr)
    assert passes[0].down.size_px == fr.camera.size_px
    from dataclasses import replace
    small = replace(fr, camera=replace(fr.camera, size_px=(40, 30)))
    img, stats = r.render(small)
    assert img.shape == (30, 40, 3) and passes[0].down.size_px == (40, 30)
    assert stats.problems == []
    half = OffscreenTarget(gl_ctx, scale=0.5)
    half.resize((41, 30))
    assert half.size_px == (21, 15)
    half.release()
    assert half.size_px is None and half.texture is None
    with pytest.raises(ValueError, match="unit must be one of 8..15"):
        with half.sampled(5):
            pass


def test_the_wireframe_example_draws_lines_in_its_declared_state(tmp_path, make_renderer):
    (tmp_path / "wireframe.py").write_text(blocks("python")[5])
    reg = discover([tmp_path], entry_points=False)
    assert reg.names() == ["wireframe"] and reg.problems == []
    fr = frame([FLOOR, BOX, SPHERE], plugins={"wireframe": {"color": [1.0, 0.0, 1.0]}})
    passes, _ = reg.instantiate(fr.passes.plugins)
    img, stats = make_renderer(extra_passes=passes).render(fr)
    assert {p.name: p.reason for p in stats.passes}["wireframe"] is None
    assert stats.problems == []  # not disabled: declared raster state is allowed
    plain, _ = make_renderer().render(without_plugins(fr))
    changed = np.any(img != plain, axis=2)
    assert changed.sum() > 100
    assert (img[changed] == [255, 0, 255]).all()
    ref = reference.render(without_plugins(fr))
    objects = ref.item >= 0
    assert not (changed & ~dilate(objects, 1)).any()  # lines only on the objects
    box = ref.item == [it.name for it in fr.items].index("box")
    assert 0.02 < changed[box].mean() < 0.6  # the box's triangle edges, not its faces

"""Textured objects in GL against the reference (the same texel, the same bilinear weights):
opaque, in a mirror, under a shadow, transparent by texture alpha; repeat and clamp, linear
and nearest."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from planefx import reference
from planefx.passes.frame import Texture
from planefx.reference.texture import sample, srgb_to_linear
from glscenes import box_item, frame_of, quad_item
from pixels import compare


def checker(n=8, alpha=None, seed=0) -> np.ndarray:
    """An (n, n, 4) uint8 image: random colours per texel (so a wrong texel shows)."""
    rng = np.random.default_rng(seed)
    img = rng.integers(0, 256, (n, n, 4), dtype=np.uint8)
    img[..., 3] = 255 if alpha is None else alpha
    return img


def tex(img, wrap="repeat", filter="linear", key=None) -> Texture:
    return Texture(key or f"test:{wrap}:{filter}:{img.shape}:{int(img.sum())}", img, wrap, filter)


def textured(item, texture, color=(1.0, 1.0, 1.0)):
    return replace(item, texture=texture, color=np.array(color, float))


def check(make_renderer, frame, *, most=1.0):
    img, _ = make_renderer().render(frame)
    c = compare(img, reference.render(frame))
    assert c.compared > 0.3 * np.prod(frame.camera.size_px), str(c)
    assert c.mismatch_fraction == 0, str(c)
    return img


@pytest.mark.parametrize("wrap", ["repeat", "clamp"])
@pytest.mark.parametrize("filter", ["linear", "nearest"])
def test_textured_box_and_floor_match_reference(make_renderer, wrap, filter):
    floor = textured(quad_item(), tex(checker(8, seed=1), wrap, filter))
    box = textured(box_item(), tex(checker(4, seed=2), wrap, filter), (0.9, 0.8, 1.0))
    check(make_renderer, frame_of([floor, box], size=(128, 96)))


def test_textured_objects_in_a_mirror_and_under_a_shadow(make_renderer):
    mirror = textured(quad_item("mirror", at=(0, 0, -1.5), rotation_deg=(90, 0, 0), alpha=0.4,
                                mirror=True), tex(checker(4, seed=3)))
    floor = textured(quad_item(receiver=True), tex(checker(16, seed=4)))
    box = textured(box_item(), tex(checker(4, seed=5)))
    check(make_renderer, frame_of([mirror, floor, box], size=(128, 96)))


def test_texture_alpha_makes_a_glass(make_renderer):
    alpha = np.tile(np.array([[60, 200], [200, 60]], np.uint8), (2, 2))
    glass = textured(box_item("glass", at=(0.3, 0.5, 0.8)), tex(checker(4, alpha=alpha, seed=6)))
    assert glass.transparent and glass.alpha == 1.0
    floor = textured(quad_item(), tex(checker(8, seed=7)))
    check(make_renderer, frame_of([floor, box_item(at=(-0.6, 0.5, -0.6)), glass], size=(128, 96)))


def test_bilinear_sampling_meets_texel_centres():
    img = checker(4, seed=8)
    t = tex(img, "clamp", "linear")
    centres = np.array([[(i + 0.5) / 4, (j + 0.5) / 4] for j in range(4) for i in range(4)])
    want = srgb_to_linear(img[..., :3].reshape(-1, 3) / 255.0)
    assert np.allclose(sample(t, centres)[:, :3], want)
    mid = sample(t, np.array([[0.25, 0.125]]))[0, :3]  # halfway between texels (0,0), (1,0)
    assert np.allclose(mid, (want[0] + want[1]) / 2)
    assert np.allclose(sample(tex(img, "repeat"), np.array([[1.125, 2.125]])), sample(
        tex(img, "repeat"), np.array([[0.125, 0.125]])))

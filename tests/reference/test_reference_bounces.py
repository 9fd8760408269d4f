"""Mirrors in mirrors (SPEC "Extensions": ``passes.reflection.bounces``), checked by hand.

The scenes are two parallel mirrors, A (z = 0, facing +Z) and B (z = 4, facing −Z): a ray
that leaves A meets B, then A again, and so on. Unfolded, the k-th image of a point X lies at
R_A·R_B·R_A·… (k factors) X, at the view depth of the unfolded path.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from planefx import reference
from planefx.passes import math3d
from refscenes import (at, box_mesh, dir_light, facing_mirrors, item, pixel_of, quad_mesh,
                       shade)

T = math3d.translation
BG = np.array([0.1, 0.1, 0.12])
GAP = 4.0
COLORS = (np.array([0.2, 0.3, 0.9]), np.array([0.9, 0.6, 0.1]))  # A, B (ambient 1: shaded)
ALPHAS = (0.3, 0.4)
R = (math3d.reflection_matrix([0, 0, 0], [0, 0, 1]),
     math3d.reflection_matrix([0, 0, GAP], [0, 0, -1]))


def image_of(x, k):
    """The k-th mirror image of world point x: R_A·R_B·R_A·… (k factors, A first) x."""
    m = np.eye(4)
    for j in range(k):
        m = m @ R[j % 2]
    return (m @ np.array([*x, 1.0]))[:3]


def chain(k, bounces, last):
    """What a ray meeting mirrors A, B, A, … sees when the k-th reflected ray (k = 0: the
    primary ray) shows ``last``: C = a_m·C_m + (1 − a_m)·C_next, a mirror at level ``bounces``
    showing its own colour."""
    c = last
    levels = min(k, bounces)
    if k > bounces:
        c = COLORS[bounces % 2]
    for j in range(levels - 1, -1, -1):
        a = ALPHAS[j % 2]
        c = a * COLORS[j % 2] + (1 - a) * c
    return c


# ---------------------------------------------------------------------------- head-on
def _head_on(**kw):
    """The camera at z = 2 looking straight down −Z: every pixel meets the (unfolded) mirror
    planes at view depths 2, 6, 10, 14, … whatever its direction. No ball."""
    return facing_mirrors((64, 36), ball=None, **kw)


def head_on_expected(bounces, far):
    """Every pixel's colour: mirror j (A for even j) at view depth 2 + 4j, background beyond
    ``far``, the mirror at level ``bounces`` showing its own colour."""
    def level(j):
        if 2.0 + GAP * j >= far:
            return BG
        if j == bounces:
            return COLORS[j % 2]
        a = ALPHAS[j % 2]
        return a * COLORS[j % 2] + (1 - a) * level(j + 1)
    return level(0)


@pytest.mark.parametrize("bounces", [1, 2, 3, 4])
@pytest.mark.parametrize("far", [100.0, 12.0, 8.0, 16.0])
def test_nested_levels_and_depth_ranges_head_on(bounces, far):
    img = reference.render(_head_on(bounces=bounces, far=far))
    want = head_on_expected(bounces, far)
    assert img.interior_mask().all() and len(np.unique(img.signature)) == 1
    np.testing.assert_allclose(img.rgb, np.broadcast_to(want, img.rgb.shape), rtol=0, atol=1e-15)
    # e.g. far = 12, bounces 4: A, B, A at depths 2, 6, 10 are seen, B at 14 is clipped
    if far == 12.0 and bounces >= 3:
        a, b = ALPHAS
        cA, cB = COLORS
        np.testing.assert_allclose(
            img.rgb[0, 0], a * cA + (1 - a) * (b * cB + (1 - b) * (a * cA + (1 - a) * BG)),
            atol=1e-15)


def test_the_chain_is_in_the_signature_even_where_colours_agree():
    # identical mirrors: "A, B shows its colour" and "A, B, A shows its colour" look alike
    same = dict(colors=(COLORS[0], COLORS[0]), alphas=(0.5, 0.5))
    two = reference.render(_head_on(bounces=2, **same))
    three = reference.render(_head_on(bounces=3, **same))
    np.testing.assert_allclose(two.rgb, three.rgb, atol=1e-15)
    assert (two.signature != three.signature).all()


def test_a_mirror_met_from_behind_at_level_two_shows_its_shaded_colour():
    # B faces +Z: the ray reflected by A meets its back, which is lit by the negated normal
    sun = dir_light([0.3, 0.2, -1.0], intensity=0.8)
    f1 = _head_on(bounces=1, b_faces_a=False, lights=[sun], ambient=0.3)
    f2 = _head_on(bounces=2, b_faces_a=False, lights=[sun], ambient=0.3)
    one, two = reference.render(f1), reference.render(f2)
    np.testing.assert_array_equal(one.rgb, two.rgb)
    np.testing.assert_array_equal(one.signature, two.signature)
    c_a = shade(COLORS[0], np.array([0, 0, 1.0]), None, [sun], 0.3)
    c_b_back = shade(COLORS[1], np.array([0, 0, -1.0]), None, [sun], 0.3)
    a = ALPHAS[0]
    np.testing.assert_allclose(two.rgb[18, 32], a * c_a + (1 - a) * c_b_back, atol=1e-15)


def test_transparency_at_every_level():
    # a large pane at z = 3, behind the camera: each reflected ray crosses it once
    pane_c, a_p = np.array([0.1, 0.9, 0.4]), 0.35
    f = _head_on(bounces=3)
    f.items.append(item("pane", quad_mesh(40, 40), T([0, 0, 3]) @ math3d.rotation_x(math.pi / 2),
                        color=pane_c, alpha=a_p))
    img = reference.render(f)

    def level(j):  # j ≥ 1: the pane, then mirror j (A for even j)
        mirror = COLORS[j % 2] if j == 3 else \
            ALPHAS[j % 2] * COLORS[j % 2] + (1 - ALPHAS[j % 2]) * level(j + 1)
        return a_p * pane_c + (1 - a_p) * mirror

    want = ALPHAS[0] * COLORS[0] + (1 - ALPHAS[0]) * level(1)
    np.testing.assert_allclose(img.rgb[18, 32], want, atol=1e-15)
    assert img.interior_mask()[18, 32]


def test_shadows_at_every_level_are_those_of_the_real_scene():
    # the floor (y = -1) is never seen directly from the eye at height 0, only in the mirrors
    sun = dir_light([1.0, 1.0, 0.0], intensity=0.6)
    f = _head_on(bounces=2, floor=True, lights=[sun], ambient=0.4).with_size((192, 108))
    f.items.append(item("bar", box_mesh((0.5, 0.5, 2.4)), T([0.6, -0.75, 2.0]),
                        color=(0.3, 0.8, 0.3)))
    img = reference.render(f)
    lit = shade((0.8, 0.8, 0.8), np.array([0, 1.0, 0]), None, [sun], 0.4)
    dark = 0.5 * lit  # shadow colour black, alpha 0.5
    mirrors = (shade(COLORS[0], np.array([0, 0, 1.0]), None, [sun], 0.4),
               shade(COLORS[1], np.array([0, 0, -1.0]), None, [sun], 0.4))
    # (0.1, -1, 2) is shadowed: its ray towards the sun crosses the bar at heights -0.75..-0.5
    for x, want_floor in (((0.1, -1.0, 2.0), dark), ((-1.0, -1.0, 2.0), lit)):
        for k in (1, 2):
            c = want_floor
            for j in range(k - 1, -1, -1):
                c = ALPHAS[j % 2] * mirrors[j % 2] + (1 - ALPHAS[j % 2]) * c
            np.testing.assert_allclose(at(img, f.camera, image_of(x, k)), c, atol=1e-15,
                                       err_msg=f"point {x} seen after {k} reflections")


# ---------------------------------------------------------------------------- images of a ball
def _oblique(bounces, **kw):
    """The camera off to the side (x = −3, z = 1) looking obliquely at A: the images of the
    ball at (3, 0, 2) (midway, so the unfolded images are 4 apart: z = −2, −6, −10, −14) are
    spread across the picture."""
    return facing_mirrors((192, 108), eye=(-3.0, 0.0, 1.0), target=(3.0, 0.0, -4.6),
                          fov_deg=30.0, ball=(3.0, 0.0, 2.0), bounces=bounces, **kw)


@pytest.mark.parametrize("bounces", [1, 2, 4])
def test_kth_image_of_a_ball_position_and_weights(bounces):
    f = _oblique(bounces)
    img = reference.render(f)
    ball = np.array([0.9, 0.2, 0.2])
    sigs = []
    for k in range(1, 5):
        x = image_of([3.0, 0.0, 2.0], k)
        i, j = pixel_of(f.camera, x)
        assert img.interior_mask()[j, i], f"image {k} centre lies on an edge"
        got = img.rgb[j, i]
        # weights: a_m·(1 − a_m)^… along the chain A, B, A, B; the ball behind them all
        np.testing.assert_allclose(got, chain(k, bounces, ball), atol=1e-15,
                                   err_msg=f"image {k}")
        if k <= bounces:
            sigs.append(img.signature[j, i])
            # the image's outline (where the chain changes) is an edge: a window around its
            # centre holds other signatures
            win = img.signature[max(0, j - 16):j + 17, max(0, i - 16):i + 17]
            assert (win != img.signature[j, i]).any()
        if k == 2 and bounces >= 2:  # the weights written out: a_A, (1 − a_A)·a_B, the rest
            (a, b), (c_a, c_b) = ALPHAS, COLORS
            np.testing.assert_allclose(got, a * c_a + (1 - a) * b * c_b
                                       + (1 - a) * (1 - b) * ball, atol=1e-15)
    assert len(set(sigs)) == len(sigs)  # each chain its own signature


def test_only_the_last_mirrors_plane_clips():
    """A small A: the twice reflected ray passes beside it and sees a ball *behind* A's plane
    (in front of B's, the clip plane of the last mirror), which the once reflected rays never
    see."""
    x = (2.5, 0.0, -1.0)
    f1 = facing_mirrors((192, 108), sizes=(2.0, 40.0), ball=x, bounces=1)
    f2 = facing_mirrors((192, 108), sizes=(2.0, 40.0), ball=x, bounces=2)
    one, two = reference.render(f1), reference.render(f2)
    p = image_of(x, 2)  # (2.5, 0, -9): the path crosses A at x = 0.45, B at 1.36, z = 0 at 2.27
    np.testing.assert_allclose(at(two, f2.camera, p), chain(2, 2, np.array([0.9, 0.2, 0.2])),
                               atol=1e-15)
    np.testing.assert_allclose(at(one, f1.camera, p), chain(2, 1, None), atol=1e-15)
    assert not (one.item == 2).any() and not (two.item == 2).any()  # never seen directly

"""math3d.shadow_matrix: the planar projection of eq. 3 of the seed, property-tested."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from planefx.passes import math3d

coord = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)
vec3 = st.tuples(coord, coord, coord).map(np.array)


@st.composite
def planes(draw):
    """(n, d) with a unit normal and |d| <= 10."""
    v = draw(vec3)
    assume(np.linalg.norm(v) > 1e-2)
    return v / np.linalg.norm(v), draw(coord)


def _h(x, w=1.0):
    return np.array([*x, w])


def _project(S, x):
    y = S @ _h(x)
    return y[:3] / y[3], y[3]


@settings(max_examples=200, deadline=None)
@given(planes(), vec3, vec3, st.sampled_from([0.0, 1.0]))
@example((np.array([0.0, 1.0, 0.0]), 0.0), np.array([4.0, 8.0, 3.0]),
         np.array([1.0, 1.0, 1.0]), 1.0)
def test_projected_points_lie_on_the_plane(plane, light_xyz, x, w):
    n, d = plane
    L = _h(light_xyz, w)
    pl = float(np.r_[n, d] @ L)
    assume(abs(pl) > 1e-2)
    y = math3d.shadow_matrix(L, n, d) @ _h(x)
    assume(abs(y[3]) > 1e-3 * max(1.0, np.abs(y[:3]).max()))  # not sent to infinity
    p = y[:3] / y[3]
    assert abs(n @ p + d) <= 1e-7 * (1.0 + np.abs(p).max())


@settings(max_examples=200, deadline=None)
@given(planes(), vec3, vec3, st.sampled_from([0.0, 1.0]))
def test_projection_lies_on_the_line_through_the_light(plane, light_xyz, x, w):
    """Point light: x' is on the line L–x; directional light: x' − x is parallel to L.xyz."""
    n, d = plane
    L = _h(light_xyz, w)
    assume(abs(float(np.r_[n, d] @ L)) > 1e-2)
    assume(np.linalg.norm(light_xyz) > 1e-2)
    y = math3d.shadow_matrix(L, n, d) @ _h(x)
    assume(abs(y[3]) > 1e-3 * max(1.0, np.abs(y[:3]).max()))
    p = y[:3] / y[3]
    a = (x - light_xyz) if w else light_xyz
    b = p - x
    scale = (1.0 + np.linalg.norm(a)) * (1.0 + np.linalg.norm(b))
    assert np.linalg.norm(np.cross(a, b)) <= 1e-7 * scale


@settings(max_examples=200, deadline=None)
@given(planes(), vec3, st.tuples(coord, coord), st.sampled_from([0.0, 1.0]))
def test_points_of_the_plane_are_fixed(plane, light_xyz, uv, w):
    n, d = plane
    L = _h(light_xyz, w)
    assume(abs(float(np.r_[n, d] @ L)) > 1e-2)
    # a point of the plane: its nearest point to the origin plus two in-plane offsets
    t = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
    t /= np.linalg.norm(t)
    b = np.cross(n, t)
    x = -d * n + uv[0] * t + uv[1] * b
    p, wp = _project(math3d.shadow_matrix(L, n, d), x)
    assert wp == pytest.approx(float(np.r_[n, d] @ L), rel=1e-9, abs=1e-9)
    np.testing.assert_allclose(p, x, atol=1e-8 * (1.0 + np.abs(x).max()))


@settings(max_examples=200, deadline=None)
@given(planes(), vec3)
def test_the_point_lights_own_position_is_degenerate(plane, light_xyz):
    """The light maps to (0, 0, 0, 0): w' = 0, no projected point."""
    n, d = plane
    L = _h(light_xyz)
    assume(abs(float(np.r_[n, d] @ L)) > 1e-2)
    y = math3d.shadow_matrix(L, n, d) @ L
    np.testing.assert_allclose(y, 0.0, atol=1e-9 * (1.0 + np.abs(L).max()) ** 2)


@settings(max_examples=200, deadline=None)
@given(planes(), vec3, vec3)
def test_w_prime_is_the_height_below_a_point_light(plane, light_xyz, x):
    """w' = n·(L − x): positive below the light's height, zero at it, negative beyond it
    (the anti-shadow region the pass clips away)."""
    n, d = plane
    assume(abs(float(n @ light_xyz + d)) > 1e-2)
    y = math3d.shadow_matrix(_h(light_xyz), n, d) @ _h(x)
    assert y[3] == pytest.approx(float(n @ (light_xyz - x)), abs=1e-9 * (1 + np.abs(x).max()))


@settings(max_examples=100, deadline=None)
@given(planes(), vec3)
def test_directional_light_w_prime_is_constant(plane, direction):
    """A directional light is an affine (parallel) projection: w' = n·dir for every point."""
    n, d = plane
    assume(abs(float(n @ direction)) > 1e-2)
    S = math3d.shadow_matrix(_h(direction, 0.0), n, d)
    np.testing.assert_allclose(S[3], [0.0, 0.0, 0.0, float(n @ direction)], atol=1e-12)


def test_the_seed_matrix_for_a_floor():
    """Eq. 3 of the seed for the floor y = 0 under L = (4, 8, 3): (1, 1, 1) lands on the line
    from the light, at y = 0."""
    S = math3d.shadow_matrix([4.0, 8.0, 3.0, 1.0], [0.0, 1.0, 0.0], 0.0)
    expected = np.array([[8.0, -4.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0], [0.0, -3.0, 8.0, 0.0],
                         [0.0, -1.0, 0.0, 8.0]])
    np.testing.assert_array_equal(S, expected)
    p, w = _project(S, np.array([1.0, 1.0, 1.0]))
    assert w == 7.0
    np.testing.assert_allclose(p, [4 / 7, 0.0, 5 / 7])


@pytest.mark.parametrize("light", [[0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 2.0, 0.0]])
def test_light_on_the_plane_or_parallel_raises(light):
    with pytest.raises(math3d.DegenerateError, match="receiver plane"):
        math3d.shadow_matrix(light, [0.0, 1.0, 0.0], 0.0)

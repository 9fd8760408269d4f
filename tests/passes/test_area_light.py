"""passes.area_light: SPEC's Fibonacci sample sets, pinned by hand and property-tested."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from planefx.passes import area_light as al
from planefx.passes.frame import Light
from planefx.passes.math3d import DegenerateError

EPS = np.finfo(np.float64).eps
coord = st.floats(-1e3, 1e3, allow_nan=False)
counts = st.integers(1, 1100)
unit_dirs = st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).filter(
    lambda v: 1e-3 < math.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2))


def test_sphere_points_match_spec_formula_written_out():
    c, r, k = np.array([1.0, 2.0, -3.0]), 0.5, 7
    got = al.sphere_points(c, radius=r, count=k)
    for i in range(k):
        phi = i * math.pi * (3 - math.sqrt(5))
        z = 1 - (2 * i + 1) / k
        rho = math.sqrt(1 - z * z)
        np.testing.assert_allclose(got[i], c + r * np.array([rho * math.cos(phi), z,
                                                             rho * math.sin(phi)]),
                                   rtol=0, atol=4 * EPS * 4)


def test_disc_directions_match_spec_formula_for_a_light_overhead():
    # ℓ = +Y: e = X (|ℓ·X| = 0 < 0.9), u = normalize(Y × X) = −Z, v = ℓ × u = −X
    ell, u, v = al.disc_basis([0.0, 3.0, 0.0])
    np.testing.assert_array_equal(ell, [0, 1, 0])
    np.testing.assert_allclose(u, [0, 0, -1], atol=0)
    np.testing.assert_allclose(v, [-1, 0, 0], atol=0)
    th, k = math.radians(5.0), 9
    got = al.disc_directions([0.0, 3.0, 0.0], angle_rad=th, count=k)
    for i in range(k):
        phi = i * math.pi * (3 - math.sqrt(5))
        s = math.sqrt((i + 0.5) / k)
        d = np.array([0, 1, 0]) + math.tan(th) * (s * math.cos(phi) * u + s * math.sin(phi) * v)
        np.testing.assert_allclose(got[i], d / np.linalg.norm(d), rtol=0, atol=2 * EPS)


def test_disc_basis_switches_to_world_z_near_the_x_axis():
    ell, u, v = al.disc_basis([1.0, 0.1, 0.0])  # |ℓ·X| = 0.995 ≥ 0.9: e = Z
    e_x_z = np.cross(ell, [0, 0, 1])
    np.testing.assert_allclose(u, e_x_z / np.linalg.norm(e_x_z))
    ell, u, v = al.disc_basis([1.0, 0.5, 0.0])  # |ℓ·X| = 0.894 < 0.9: e = X
    np.testing.assert_allclose(u, [0, 0, -1], atol=1e-15)


@settings(max_examples=200, deadline=None)
@given(st.tuples(coord, coord, coord), st.one_of(st.just(0.0), st.floats(1e-100, 1e3)),
       counts)
@example((0.0, 0.0, 0.0), 1.0, 1)
@example((1e3, -1e3, 5.0), 1e-3, 1024)
def test_sphere_points_lie_on_the_sphere_and_are_distinct(c, r, k):
    c = np.array(c)
    s = al.sphere_points(c, radius=r, count=k)
    assert s.shape == (k, 3) and s.dtype == np.float64
    tol = 8 * EPS * (np.abs(c).max() + r)
    np.testing.assert_allclose(np.linalg.norm(s - c, axis=1), r, rtol=0, atol=tol)
    # world y falls strictly from the top sample to the bottom one, symmetric about c
    assert r < 1e-6 * (1 + np.abs(c).max()) or (np.diff(s[:, 1]) < 0).all()
    np.testing.assert_allclose((s[:, 1] - c[1]).mean(), 0.0, atol=tol)
    if r >= 1e-6 * (1 + np.abs(c).max()):
        assert len(np.unique(s, axis=0)) == k


@given(st.tuples(coord, coord, coord), counts)
def test_radius_zero_is_the_light_itself(c, k):
    s = al.sphere_points(np.array(c), radius=0.0, count=k)
    np.testing.assert_array_equal(s, np.tile(c, (k, 1)))


@settings(max_examples=200, deadline=None)
@given(unit_dirs, st.floats(0.0, math.radians(10.0)), counts)
@example((0.0, 1.0, 0.0), math.radians(10.0), 1024)
@example((1.0, 0.0, 0.0), 1e-6, 3)
@example((0.0, 0.75, 0.5), 1e-6, 95)  # offsets ~1e-7: cancellation leaves ~1e-16 absolute
def test_disc_directions_are_unit_inside_the_cone_and_distinct(d, th, k):
    ell = np.array(d) / np.linalg.norm(d)
    out = al.disc_directions(d, angle_rad=th, count=k)
    assert out.shape == (k, 3)
    np.testing.assert_allclose(np.linalg.norm(out, axis=1), 1.0, rtol=0, atol=4 * EPS)
    # every direction within θ of ℓ: its offset on the tangent plane is at most tan θ
    off = out / (out @ ell)[:, None] - ell
    assert (np.linalg.norm(off, axis=1) <= math.tan(th) * (1 + 1e-12) + 8 * EPS).all()
    assert (out @ ell >= math.cos(th) - 4 * EPS).all()
    if th >= 1e-6:
        assert len(np.unique(out, axis=0)) == k
        # sample i lies at tan θ · √((i + ½)/k) from the axis: the angle grows with i
        np.testing.assert_allclose(np.linalg.norm(off, axis=1),
                                   math.tan(th) * np.sqrt((np.arange(k) + 0.5) / k),
                                   rtol=1e-9, atol=8 * EPS)


@given(unit_dirs, counts)
def test_angle_zero_is_the_light_direction_itself(d, k):
    ell, _, _ = al.disc_basis(d)
    np.testing.assert_array_equal(al.disc_directions(d, angle_rad=0.0, count=k),
                                  np.tile(ell, (k, 1)))


@given(unit_dirs)
def test_disc_basis_is_orthonormal_and_right_handed(d):
    ell, u, v = al.disc_basis(d)
    m = np.stack([u, v, ell])
    np.testing.assert_allclose(m @ m.T, np.eye(3), atol=8 * EPS)
    np.testing.assert_allclose(np.cross(u, v), ell, atol=8 * EPS)


def test_sample_lights_of_each_kind():
    hard = Light(np.array([1.0, 4.0, 2.0, 1.0]))
    np.testing.assert_array_equal(al.sample_lights(hard), [[1.0, 4.0, 2.0, 1.0]])
    sun = Light(np.array([-1.0, 2.0, 0.5, 0.0]))
    np.testing.assert_array_equal(al.sample_lights(sun), [[-1.0, 2.0, 0.5, 0.0]])
    ball = Light(np.array([1.0, 4.0, 2.0, 1.0]), radius=0.5, samples=32)
    s = al.sample_lights(ball)
    assert s.shape == (32, 4) and (s[:, 3] == 1.0).all()
    np.testing.assert_array_equal(s[:, :3], al.sphere_points([1, 4, 2], radius=0.5, count=32))
    disc = Light(np.array([-1.0, 2.0, 0.5, 0.0]), angle_rad=math.radians(3), samples=5)
    s = al.sample_lights(disc)
    assert s.shape == (5, 4) and (s[:, 3] == 0.0).all()
    np.testing.assert_array_equal(s[:, :3], al.disc_directions([-1, 2, 0.5],
                                                               angle_rad=math.radians(3), count=5))
    # a homogeneous point with w ≠ 1 is xyz / w
    s = al.sample_lights(Light(np.array([2.0, 8.0, 4.0, 2.0]), radius=0.5, samples=4))
    np.testing.assert_allclose(s[:, :3], al.sphere_points([1, 4, 2], radius=0.5, count=4))


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match=r"sample count must be >= 1, got 0"):
        al.sphere_points([0, 0, 0], radius=1.0, count=0)
    with pytest.raises(TypeError, match=r"must be an integer, got 1.5"):
        al.disc_directions([0, 1, 0], angle_rad=0.1, count=1.5)
    with pytest.raises(TypeError, match=r"must be an integer, got True"):
        al.golden_angles(True)
    with pytest.raises(ValueError, match=r"radius must be finite and >= 0, got -0.1"):
        al.sphere_points([0, 0, 0], radius=-0.1, count=4)
    with pytest.raises(ValueError, match=r"radius must be finite and >= 0, got nan"):
        al.sphere_points([0, 0, 0], radius=float("nan"), count=4)
    with pytest.raises(ValueError, match=r"angle must be in \[0, pi/2\) radians, got 1.6"):
        al.disc_directions([0, 1, 0], angle_rad=1.6, count=4)
    with pytest.raises(DegenerateError, match="light direction"):
        al.disc_directions([0, 0, 0], angle_rad=0.1, count=4)

"""Properties of :func:`passes.math3d.reflection_matrix` (eq. 2 of the seed), float64.

Error bound (measured with ``python tests/passes/test_math_reflection.py``, 200 000 random
planes, plus 100 000 with another seed: unit normals with components from 1e-300 to 1e300
before normalisation, plane offsets |P·V| up to 1e6 and tangential offsets up to 1e6): every
entry of ``M·M − I`` stays below ``8 ε (1 + |P·V|)`` (ε = 2.2e-16; worst seen 7.06 ε, i.e.
1.6e-9 absolute at |P·V| = 1e6), ``|det M + 1|`` (numpy's LU determinant of the 3x3 block)
below ``4 ε`` (worst 4.0 ε), and a point ``p`` of the plane moves by less than
``1.1 ε (|p| + |P|)`` (worst 1.03 ε: the rounding of ``p`` itself, amplified once).
The tests assert these bounds with a margin of 2.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from planefx.passes.frame import Plane
from planefx.passes.math3d import DegenerateError, normalize, reflection_matrix

EPS = float(np.finfo(np.float64).eps)
BOUND_SQUARE = 2 * 8.0   # entries of M·M − I, in units of ε (1 + |P·V|)
BOUND_DET = 2 * 4.0      # |det M + 1| in units of ε
BOUND_FIXED = 2 * 1.1    # |M p − p| for p on the plane, in units of ε (|p| + |P|)


def _extreme_float():
    """Non-zero floats from 1e-300 to 1e300 in magnitude, either sign, log-uniform."""
    return st.builds(lambda m, e, s: s * m * 10.0 ** e,
                     st.floats(1.0, 10.0, exclude_max=True), st.integers(-300, 299),
                     st.sampled_from([-1.0, 1.0]))


def _normal():
    """Directions with wildly different components (some exactly 0), never all 0."""
    comp = st.one_of(_extreme_float(), st.just(0.0), st.floats(-1.0, 1.0))
    return st.tuples(comp, comp, comp).filter(lambda v: any(c != 0.0 for c in v)).map(np.array)


_far = st.floats(-1e6, 1e6, allow_nan=False)


def _plane_case():
    """(V unnormalised, P, s, t): P = dist·v + s·t1 + t·t2 with |dist| from 0 to 1e6."""
    dist = st.one_of(st.floats(-1e6, 1e6), st.sampled_from([1e3, -1e4, 1e5, -1e6, 0.0]))
    return st.tuples(_normal(), dist, _far, _far)


def _tangents(v):
    a = np.eye(3)[int(np.argmin(np.abs(v)))]
    t1 = normalize(np.cross(v, a))
    return t1, np.cross(v, t1)


def _frame(vraw, dist, s, t):
    v = normalize(vraw)
    t1, t2 = _tangents(v)
    p = dist * v + s * t1 + t * t2
    return v, p


@settings(max_examples=400, deadline=None)
@given(_plane_case())
@example((np.array([0.0, 1.0, 0.0]), 1e6, 1e6, -1e6))
@example((np.array([1e-300, 1e300, 0.0]), -1e6, 3.0, 0.0))
def test_involution(case):
    v, p = _frame(*case)
    m = reflection_matrix(p, v)
    err = np.abs(m @ m - np.eye(4)).max()
    assert err <= BOUND_SQUARE * EPS * (1.0 + abs(p @ v))


@settings(max_examples=400, deadline=None)
@given(_plane_case())
def test_det_is_minus_one(case):
    v, p = _frame(*case)
    m = reflection_matrix(p, v)
    assert m[3].tolist() == [0.0, 0.0, 0.0, 1.0]
    assert abs(np.linalg.det(m[:3, :3]) + 1.0) <= BOUND_DET * EPS


@settings(max_examples=400, deadline=None)
@given(_plane_case(), st.floats(-1e6, 1e6), st.floats(-1e6, 1e6))
def test_points_of_the_plane_are_fixed(case, a, b):
    v, p = _frame(*case)
    t1, t2 = _tangents(v)
    q = p + a * t1 + b * t2
    m = reflection_matrix(p, v)
    moved = np.linalg.norm((m @ np.r_[q, 1.0])[:3] - q)
    assert moved <= BOUND_FIXED * EPS * (np.linalg.norm(q) + np.linalg.norm(p)) + 1e-300


@settings(max_examples=400, deadline=None)
@given(_plane_case(), st.floats(1e-3, 1e3))
def test_normal_maps_to_minus_normal(case, h):
    v, p = _frame(*case)
    m = reflection_matrix(p, v)
    np.testing.assert_allclose((m @ np.r_[v, 0.0])[:3], -v, rtol=0, atol=4 * EPS)
    # the point h above the plane lands h below it (up to the plane's own rounding)
    above = (m @ np.r_[p + h * v, 1.0])[:3]
    tol = 8 * EPS * (np.linalg.norm(p) + h)
    assert abs((above - p) @ v + h) <= tol


@settings(max_examples=200, deadline=None)
@given(_normal(), st.tuples(_far, _far, _far).map(np.array),
       st.one_of(_extreme_float(), st.floats(-1e6, -1e-6), st.floats(1e-6, 1e6)))
def test_non_unit_normal_is_normalised(vraw, p, k):
    m = reflection_matrix(p, vraw)
    mk = reflection_matrix(p, k * normalize(vraw))
    scale = 1.0 + np.linalg.norm(p)
    np.testing.assert_allclose(mk, m, rtol=0, atol=8 * EPS * scale)


def test_pins_handedness_and_the_plane_form():
    """Plane y = 0: (1, 2, 3) → (1, −2, 3); plane z = −1 (normal +Z): (0, 0, 1) → (0, 0, −3),
    and M = [[I − 2nnᵀ, −2dn], [0, 1]] for the plane n·x + d = 0 (PEERS §4.1)."""
    m = reflection_matrix([5.0, 0.0, -7.0], [0.0, 2.0, 0.0])
    assert np.allclose(m @ [1, 2, 3, 1], [1, -2, 3, 1], atol=0)
    m = reflection_matrix([0.0, 0.0, -1.0], [0.0, 0.0, 1.0])
    assert np.allclose(m @ [0, 0, 1, 1], [0, 0, -3, 1], atol=0)
    n = normalize([1.0, -2.0, 0.5])
    plane = Plane(n, 3.0)
    expect = np.eye(4)
    expect[:3, :3] -= 2 * np.outer(n, n)
    expect[:3, 3] = -2 * plane.d * n
    np.testing.assert_allclose(reflection_matrix(plane.point, plane.normal), expect, atol=1e-15)


@pytest.mark.parametrize("v", [[0.0, 0.0, 0.0], [0.0, -0.0, 0.0], [math.nan, 1.0, 0.0],
                               [math.inf, 0.0, 0.0]])
def test_degenerate_normal_is_a_clear_error(v):
    with pytest.raises(DegenerateError, match=r"mirror normal .* has no direction"):
        reflection_matrix([0.0, 0.0, 0.0], v)


@pytest.mark.parametrize("v", [[1e-170, 1e-170, 0.0], [1e300, -1e300, 0.0], [5e-324, 0.0, 0.0],
                               [1e200, 1.0, 1.0]])
def test_extreme_but_valid_normals_work(v):
    """|v|² under- or overflows for these; normalize rescales first (a math3d fix)."""
    m = reflection_matrix([0.0, 0.0, 0.0], v)
    assert np.all(np.isfinite(m))
    assert abs(np.linalg.det(m[:3, :3]) + 1.0) <= BOUND_DET * EPS


def _measure(n: int = 200_000, seed: int = 7) -> dict[str, float]:
    """Worst observed errors in the units of the bounds above (see the module docstring)."""
    rng = np.random.default_rng(seed)
    worst = {"square": 0.0, "det": 0.0, "fixed": 0.0}
    for _ in range(n):
        mant = rng.uniform(1, 10, 3) * rng.choice([-1, 1], 3)
        vraw = mant * 10.0 ** rng.integers(-300, 300, 3).astype(float)
        vraw[rng.random(3) < 0.15] = 0.0
        if not vraw.any():
            continue
        v, p = _frame(vraw, rng.uniform(-1e6, 1e6) * rng.choice([1e-6, 1e-3, 1.0]),
                      rng.uniform(-1e6, 1e6), rng.uniform(-1e6, 1e6))
        m = reflection_matrix(p, v)
        worst["square"] = max(worst["square"], np.abs(m @ m - np.eye(4)).max()
                              / (EPS * (1 + abs(p @ v))))
        worst["det"] = max(worst["det"], abs(np.linalg.det(m[:3, :3]) + 1) / EPS)
        t1, t2 = _tangents(v)
        q = p + rng.uniform(-1e6, 1e6) * t1 + rng.uniform(-1e6, 1e6) * t2
        worst["fixed"] = max(worst["fixed"], np.linalg.norm((m @ np.r_[q, 1])[:3] - q)
                             / (EPS * (np.linalg.norm(q) + np.linalg.norm(p))))
    return worst


if __name__ == "__main__":
    print({k: round(v, 3) for k, v in _measure().items()})

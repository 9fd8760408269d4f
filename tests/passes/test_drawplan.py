"""The instance rows of a painter draw (passes/drawplan.py) against the products they replace:
the closed-form 3x3 inverse against LAPACK's, the view's columns of the rows against
``V @ M`` and ``inv((V @ M)[:3, :3])`` computed directly (hypothesis)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from planefx.passes import drawplan, math3d

coord = st.floats(-1e3, 1e3, allow_nan=False)
vec3 = st.tuples(coord, coord, coord).map(np.array)
angle = st.floats(-2 * math.pi, 2 * math.pi)
scale = st.floats(1e-2, 1e2)
transform = st.tuples(vec3, st.tuples(angle, angle, angle), st.tuples(scale, scale, scale))
matrix3 = st.lists(st.floats(-1e3, 1e3, allow_nan=False), min_size=9, max_size=9).map(
    lambda v: np.array(v).reshape(3, 3))


@given(matrix3)
def test_inverse3_matches_lapack(a):
    assume(np.linalg.cond(a) < 1e8)
    inv = drawplan.inverse3(a)
    ref = np.linalg.inv(a)
    assert np.allclose(inv, ref, rtol=1e-12 * np.linalg.cond(a),
                       atol=1e-12 * np.linalg.cond(a) * np.abs(ref).max())
    assert np.allclose(inv @ a, np.eye(3), atol=1e-10 * np.linalg.cond(a))


def test_inverse3_of_a_singular_matrix_raises():
    with pytest.raises(np.linalg.LinAlgError):
        drawplan.inverse3(np.array([[1.0, 2, 3], [2, 4, 6], [0, 0, 1]]))
    with pytest.raises(np.linalg.LinAlgError):
        drawplan.inverse3(np.full((3, 3), np.nan))


def _view(eye, target):
    return math3d.look_at(eye, target, np.array([0.0, 1.0, 0.0]))


@given(st.lists(transform, min_size=1, max_size=5), vec3, vec3, st.booleans())
def test_view_rows_are_the_view_from_local_and_normal_matrices(transforms, eye, target, mirrored):
    f = target - eye
    assume(np.linalg.norm(f) > 1e-2 and np.linalg.norm(np.cross(f, [0, 1, 0])) > 1e-3 *
           np.linalg.norm(f))
    view = _view(eye, target)
    if mirrored:  # a mirror's view: a reflection (det < 0) in the view matrix
        view = view @ math3d.reflection_matrix(np.zeros(3), np.array([0.0, 1.0, 0.0]))
    m = math3d.model_matrices(*zip(*transforms))
    n = len(m)
    table = np.zeros((n, drawplan.INSTANCE_FLOATS), dtype=np.float32)
    free = drawplan.FreePart(m, m, table, None, True)
    rows = free.view_rows(view, drawplan.inverse3(view[:3, :3]), True)
    direct = view @ m
    assert np.allclose(rows[:, 0:16], direct.transpose(0, 2, 1).reshape(n, 16).astype(np.float32),
                       rtol=1e-6, atol=1e-6 * np.abs(direct).max())
    normal = np.linalg.inv(direct[:, :3, :3]).reshape(n, 9)
    assert np.allclose(rows[:, 16:25], normal.astype(np.float32), rtol=1e-5,
                       atol=1e-5 * np.abs(normal).max())
    # the stacked products (the part's by 2-D ones: the same sums), rounded once
    stacked = np.concatenate([
        (np.ascontiguousarray(m.transpose(0, 2, 1)) @ view.T).reshape(n, 16),
        (np.linalg.inv(m[:, :3, :3]) @ drawplan.inverse3(view[:3, :3])).reshape(n, 9)], axis=1)
    assert np.array_equal(rows[:, 0:25], stacked.astype(np.float32))


@given(st.lists(transform, min_size=1, max_size=12), vec3, vec3)
def test_view_rows_products_are_the_stacked_matmuls_to_the_bit(transforms, eye, target):
    """The float64 products behind the rows (one 2-D ``ndarray.dot`` of the stacked
    matrices) are those of the stacked ``np.matmul`` slice by slice, to the bit: the rows of
    any number of items are what the per-item products gave."""
    f = target - eye
    assume(np.linalg.norm(f) > 1e-2 and np.linalg.norm(np.cross(f, [0, 1, 0])) > 1e-3 *
           np.linalg.norm(f))
    view = _view(eye, target)
    m = math3d.model_matrices(*zip(*transforms))
    n = len(m)
    free = drawplan.FreePart(m, m, np.zeros((n, drawplan.INSTANCE_FLOATS), np.float32), None,
                             True)
    local_from_view3 = drawplan.inverse3(view[:3, :3])
    free.view_rows(view, local_from_view3, True)
    vt = np.matmul(np.ascontiguousarray(m.transpose(0, 2, 1)), view.T)
    n3 = np.matmul(np.linalg.inv(m[:, :3, :3]), local_from_view3)
    assert free._vt.tobytes() == vt.tobytes() and free._n3.tobytes() == n3.tobytes()


def test_view_rows_of_a_projective_matrix_invert_the_product():
    """A lit draw through a matrix with a projective last row (not affine): the normal
    matrix is the inverse of the product's 3x3 part, as drawn."""
    m = np.eye(4)[None].copy()
    m[0, 3, :3] = (0.1, -0.2, 0.05)
    view = _view(np.array([3.0, 2.0, 5.0]), np.zeros(3))
    table = np.zeros((1, drawplan.INSTANCE_FLOATS), dtype=np.float32)
    free = drawplan.FreePart(m, np.eye(4)[None], table, None, True)
    rows = free.view_rows(view, drawplan.inverse3(view[:3, :3]), True)
    want = np.linalg.inv((view @ m)[0, :3, :3]).ravel()
    assert np.allclose(rows[0, 16:25], want, rtol=1e-6, atol=1e-6)


@given(st.lists(transform, min_size=1, max_size=5), vec3)
def test_local_points_are_the_point_in_each_items_coordinates(transforms, point):
    m = math3d.model_matrices(*zip(*transforms))
    free = drawplan.FreePart(m, m, np.zeros((len(m), drawplan.INSTANCE_FLOATS), np.float32),
                             None, False)
    p = np.array([*point, 1.0])
    local = free.local_points(p)
    assert np.allclose(np.einsum("nij,nj->ni", m, local), p, rtol=1e-9,
                       atol=1e-9 * (1 + np.abs(p).max()))

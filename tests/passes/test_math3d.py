"""Property tests for the float64 matrix math (hypothesis) and pinned conventions."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, example, given
from hypothesis import strategies as st

from planefx.passes import math3d

coord = st.floats(-1e3, 1e3, allow_nan=False)
vec3 = st.tuples(coord, coord, coord).map(np.array)
angle = st.floats(-2 * math.pi, 2 * math.pi)
scale = st.floats(1e-2, 1e2)


@given(vec3, vec3, vec3)
@example(np.array([0.0, 0, 5]), np.zeros(3), np.array([0.0, 1, 0]))
def test_look_at_sends_eye_to_origin_and_target_down_minus_z(eye, target, up):
    f = target - eye
    assume(np.linalg.norm(f) > 1e-3)
    assume(np.linalg.norm(np.cross(f, up)) > 1e-3 * np.linalg.norm(f) * np.linalg.norm(up))
    m = math3d.look_at(eye, target, up)
    assert np.allclose(m @ [*eye, 1], [0, 0, 0, 1], atol=1e-9 * (1 + np.abs(eye).max()))
    t = m @ [*target, 1]
    assert np.allclose(t[:2], 0, atol=1e-9 * (1 + np.abs(target).max() + np.abs(eye).max()))
    assert t[2] < 0
    assert np.allclose(m[:3, :3] @ m[:3, :3].T, np.eye(3), atol=1e-12)
    assert np.linalg.det(m[:3, :3]) == pytest.approx(1.0)


@given(st.lists(st.tuples(vec3, st.tuples(angle, angle, angle), st.tuples(scale, scale, scale)),
                min_size=1, max_size=6))
def test_model_matrices_are_each_the_product_t_rz_ry_rx_s_to_the_last_bit(transforms):
    """The matrices computed together are the very numbers of each product on its own."""
    together = math3d.model_matrices(*zip(*transforms))
    for (t, (rx, ry, rz), s), m in zip(transforms, together):
        one = (math3d.translation(t) @ math3d.rotation_z(rz) @ math3d.rotation_y(ry)
               @ math3d.rotation_x(rx) @ math3d.scaling(s))
        assert np.array_equal(m, one)
        assert np.array_equal(math3d.model_matrix(t, (rx, ry, rz), s), one)


@given(vec3, st.tuples(angle, angle, angle), st.tuples(scale, scale, scale))
def test_model_matrix_inverse_round_trip_and_normals(t, r, s):
    m = math3d.model_matrix(t, r, s)
    p = np.array([0.3, -1.2, 2.0, 1.0])
    assert np.allclose(np.linalg.inv(m) @ (m @ p), p, atol=1e-8 * (1 + np.abs(t).max()))
    # Normal matrix keeps normals perpendicular to transformed tangents.
    n, tangent = np.array([0.0, 1, 0]), np.array([1.0, 0, 0.5])
    n2 = math3d.normal_matrix(m) @ n
    t2 = m[:3, :3] @ tangent
    assert abs(n2 @ t2) <= 1e-9 * np.linalg.norm(n2) * np.linalg.norm(t2)


@given(st.floats(0.1, 3.0), st.floats(0.1, 10), st.floats(1e-3, 1), st.floats(2, 1e4))
def test_perspective_maps_near_and_far_to_clip_depth_bounds(fov, aspect, near, far):
    m = math3d.perspective(fov, aspect, near, far)
    for z, ndc in ((-near, -1.0), (-far, 1.0)):
        c = m @ [0, 0, z, 1]
        assert c[2] / c[3] == pytest.approx(ndc, abs=1e-9)


def test_handedness_and_rotation_order_are_pinned():
    # Right-handed: rotating +X by 90 degrees about +Z gives +Y; about +Y, +Z gives +X.
    assert np.allclose(math3d.rotation_z(math.pi / 2) @ [1, 0, 0, 1], [0, 1, 0, 1])
    assert np.allclose(math3d.rotation_y(math.pi / 2) @ [0, 0, 1, 1], [1, 0, 0, 1])
    assert np.allclose(math3d.rotation_x(math.pi / 2) @ [0, 1, 0, 1], [0, 0, 1, 1])
    # model = T Rz Ry Rx S: X first. +Y about X by 90 -> +Z, then about Y by 90 -> +X.
    m = math3d.model_matrix((0, 0, 0), (math.pi / 2, math.pi / 2, 0), (1, 1, 1))
    assert np.allclose(m @ [0, 1, 0, 1], [1, 0, 0, 1])


def test_gl_bytes_is_column_major_float32():
    m = np.arange(16, dtype=float).reshape(4, 4)
    got = np.frombuffer(math3d.gl_bytes(m), dtype=np.float32)
    assert got.tolist() == m.T.ravel().tolist()


@pytest.mark.parametrize("call", [
    lambda: math3d.look_at((1, 1, 1), (1, 1, 1), (0, 1, 0)),
    lambda: math3d.look_at((0, 0, 0), (0, 5, 0), (0, 1, 0)),
    lambda: math3d.perspective(0.0, 1.0, 0.1, 10),
    lambda: math3d.plane_from_point_normal((0, 0, 0), (0, 0, 0)),
])
def test_degenerate_inputs_raise_degenerate_error(call):
    with pytest.raises(math3d.DegenerateError):
        call()


@given(vec3, vec3, st.floats(10, 120), st.floats(0.2, 5), st.floats(1e-2, 1), st.floats(2, 1e3))
def test_agrees_with_pyrr(eye, target, fov_deg, aspect, near, far):
    """An independent implementation: pyrr stores row-vector matrices, ours act on columns."""
    import pyrr
    up = np.array([0.0, 1.0, 0.0])
    f = target - eye
    assume(np.linalg.norm(f) > 1e-2 and np.linalg.norm(np.cross(f, up)) > 1e-2 * np.linalg.norm(f))
    ours = math3d.look_at(eye, target, up)
    theirs = pyrr.matrix44.create_look_at(eye, target, up).T
    assert np.allclose(ours, theirs, atol=1e-9 * (1 + np.abs(eye).max()))
    p = pyrr.matrix44.create_perspective_projection(fov_deg, aspect, near, far).T
    assert np.allclose(math3d.perspective(math.radians(fov_deg), aspect, near, far), p,
                       rtol=1e-12, atol=1e-12)


@given(st.tuples(*[st.floats(allow_nan=False)] * 6))
def test_cross3_is_np_cross_to_the_bit(v):
    a, b = np.array(v[:3]), np.array(v[3:])
    with np.errstate(all="ignore"):
        want = np.cross(a, b)
    assert np.array_equal(math3d.cross3(a, b), want, equal_nan=True)
    assert np.signbit(math3d.cross3(a, b)).tolist() == np.signbit(want).tolist()

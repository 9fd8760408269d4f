"""Property tests of the glTF transform math: T·Rz·Ry·Rx·S decomposed and recomposed, rotation
matrices to quaternions and back."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from planefx.editor.gltf_export import quaternion_of
from planefx.editor.gltf_import import decompose
from planefx.editor.gltf_scene import quaternion_matrix
from planefx.passes import math3d

angles = st.floats(-720, 720, allow_nan=False)
scales = st.floats(1e-3, 1e3, allow_nan=False)
coords = st.floats(-1e4, 1e4, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(st.tuples(coords, coords, coords), st.tuples(angles, angles, angles),
       st.tuples(scales, scales, scales))
def test_decompose_recomposes_the_same_matrix(t, r, s):
    m = math3d.model_matrix(t, np.radians(r), s)
    got = decompose(m)
    assert got is not None
    back = math3d.model_matrix(got[0], np.radians(got[1]), got[2])
    assert np.allclose(back, m, rtol=0, atol=1e-9 * max(1.0, np.abs(m).max()))
    assert np.allclose(got[2], s, rtol=1e-9)


@settings(max_examples=200, deadline=None)
@given(st.tuples(angles, angles, angles))
def test_quaternions_round_trip_rotations(r):
    rot = math3d.model_matrix((0, 0, 0), np.radians(r), (1, 1, 1))[:3, :3]
    q = quaternion_of(rot)
    assert abs(np.linalg.norm(q) - 1.0) < 1e-12
    assert np.allclose(quaternion_matrix(q), rot, atol=1e-12)


@given(st.tuples(scales, scales, scales), st.floats(0.05, 5.0))
def test_shear_and_mirrors_are_not_decomposed(s, k):
    shear = np.eye(4)
    shear[0, 1] = k
    assert decompose(math3d.scaling(s) @ shear) is None
    assert decompose(math3d.scaling((-s[0], s[1], s[2]))) is None

"""passes/cullsize.py's rounding test: a group's world corners are trusted to the coverage test
near the origin and refused far from it (relative to the items' size), for affine and
projective (shadow) matrices alike."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planefx.passes import cullsize, math3d, triangles
from planefx.passes.frame import Mesh

_P = np.array([[-1, 0, -1], [1, 0, -1], [1, 1, 1], [-1, 0, 1], [1, 0, 1], [-1, 1, -1]], float)
LOCAL = triangles.mesh_data(Mesh("test:cullsize", _P, np.tile([0.0, 1.0, 0.0], (6, 1)))).corners


def _coarse(m: np.ndarray) -> bool:
    corners = np.ascontiguousarray((m @ LOCAL).transpose(1, 0, 2).reshape(4, -1))
    return cullsize.too_coarse(m, LOCAL, corners)


@pytest.mark.parametrize("offset, scale, coarse", [
    (0.0, 1.0, False), (1e6, 1.0, False), (1e4, 1e-3, False), (1e6, 1e-3, True),
    (1e13, 1.0, True),
    (3e14, 1.0, True), (1.0, 1e-12, True), (1e30, 1e25, False), (1e30, 1e20, True)])
def test_far_for_its_size_is_too_coarse(offset, scale, coarse):
    m = math3d.model_matrices([(offset, 0.5, -offset)], [(0.3, 0.2, 0.1)], [(scale,) * 3])
    assert _coarse(m) is coarse


@settings(max_examples=200, deadline=None)
@given(st.floats(-1e5, 1e5), st.floats(-1e5, 1e5), st.floats(1.5, 50.0))
def test_a_shadow_near_the_origin_is_trusted_and_far_is_not(x, z, height):
    """The shadow matrix (projective) of a light above a caster: trusted near the origin,
    not 1e14 away; a caster corner above the light (w <= 0) never."""
    plane = (np.array([0.0, 1.0, 0.0]), 0.0)
    for at, coarse in ((0.0, False), (1e14, True)):
        light = np.array([x + at, height, z - at, 1.0])
        s = math3d.shadow_matrix(light, *plane)
        m = s @ math3d.model_matrices([(x + at, 0.2, z - at)], [(0, 0, 0)], [(0.5,) * 3])
        assert _coarse(m) is coarse
    light = np.array([x, 0.6, z, 1.0])  # between the caster's bottom and top: w <= 0
    s = math3d.shadow_matrix(light, *plane)
    assert _coarse(s @ math3d.model_matrices([(x, 0.2, z)], [(0, 0, 0)], [(0.5,) * 3]))

"""passes/triangles.py's :func:`visible` against its rule written out per triangle in float64
(hypothesis over views, scissors, viewport sizes and items): a triangle is kept when its
corners' screen bounding box, widened by the margin, holds a pixel centre of the window, or a
corner lies at or behind the eye plane; and by the side it faces. The two may only disagree
within rounding of a boundary (1e-7 pixel of the margin, 1e-9 of the facing tolerance). And
the painter's per-draw culling, from world coordinates, against it from local ones, by the
compiled kernel and by numpy."""
from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from planefx.editor import primitives
from planefx.passes import cullkernel, drawplan, math3d, triangles
from planefx.passes.base import View
from planefx.passes.frame import Mesh

from cullpath import culling_by

_V, _F = primitives.icosphere(2, 1.0)
_P = _V[_F].reshape(-1, 3)
SPHERE = Mesh("test:culling-rule-icosphere", _P, _P / np.linalg.norm(_P, axis=1, keepdims=True))
SLACK_PX = 1e-7

angle = st.floats(-math.pi, math.pi)
item = st.tuples(st.tuples(*[st.floats(-2, 2)] * 3), st.tuples(angle, angle, angle),
                 st.tuples(*[st.floats(0.3, 2.0)] * 3))
#: the ends' integer types: int8 up to 61 pixels a side, int16 up to 16381, else int64
size = st.sampled_from([(16, 9), (24, 14), (61, 34), (62, 35), (160, 90), (40_000, 30)])


@st.composite
def views(draw):
    """(clip_from_view, view_from_world, eye, viewport size, window): eyes from inside the
    items (corners behind the eye) to far away."""
    w, h = draw(size)
    r = draw(st.floats(0.2, 30.0))
    th, ph = draw(st.floats(0.1, math.pi - 0.1)), draw(angle)
    eye = r * np.array([math.sin(th) * math.cos(ph), math.cos(th), math.sin(th) * math.sin(ph)])
    target = np.array(draw(st.tuples(*[st.floats(-1, 1)] * 3)))
    if np.linalg.norm(np.cross(target - eye, [0, 1, 0])) < 1e-3:
        target = target + [0.5, 0.0, 0.0]
    proj = math3d.perspective(math.radians(draw(st.floats(20, 90))), w / h, 0.05, 100.0)
    window = (0, 0, w, h)
    if draw(st.booleans()):
        x0, y0 = draw(st.integers(0, w - 1)), draw(st.integers(0, h - 1))
        window = (x0, y0, draw(st.integers(1, w - x0)), draw(st.integers(1, h - y0)))
    return proj, math3d.look_at(eye, target, [0, 1, 0]), eye, (w, h), window


def _covers(clip_from_local, size_px, window, margin):
    """(K, T): the rule of the coverage test, per triangle, in float64."""
    p = np.concatenate([SPHERE.positions, np.ones((len(SPHERE.positions), 1))], axis=1)
    clip = np.einsum("kij,nj->kni", clip_from_local, p).reshape(len(clip_from_local), -1, 3, 4)
    w = clip[..., 3]
    behind = (w <= 0).any(axis=2)
    safe = np.where(w > 0, w, 1.0)
    held = np.ones(behind.shape, dtype=bool)
    for axis, n in ((0, size_px[0]), (1, size_px[1])):
        s = (clip[..., axis] / safe * 0.5 + 0.5) * n
        first = np.maximum(np.ceil(s.min(axis=2) - 0.5 - margin), window[axis])
        last = np.minimum(np.floor(s.max(axis=2) - 0.5 + margin),
                          window[axis] + window[axis + 2] - 1)
        held &= first <= last
    return held | behind


def _facing(toward_local):
    """(K, T): n·t - w·(n·p0) per triangle, and its tolerance (:data:`triangles.EDGE_ON`)."""
    q = SPHERE.positions.reshape(-1, 3, 3)
    n = np.cross(q[:, 1] - q[:, 0], q[:, 2] - q[:, 0])
    f = toward_local[:, :3] @ n.T - toward_local[:, 3:] * np.einsum("ij,ij->i", n, q[:, 0])
    tol = triangles.EDGE_ON * np.linalg.norm(n, axis=1) * (
        np.linalg.norm(toward_local[:, :3], axis=1, keepdims=True)
        + np.abs(toward_local[:, 3:]) * np.abs(SPHERE.positions).max())
    return f, tol


@settings(max_examples=150, deadline=None)
@given(st.lists(item, min_size=1, max_size=3), views(),
       st.sampled_from(["all", "front", "back", "back_then_front"]), st.booleans())
def test_visible_is_the_rule_within_rounding(items, view, faces, coverage):
    proj, vfw, eye, size_px, window = view
    m = math3d.model_matrices(*zip(*items))
    cfl = proj @ vfw @ m
    toward = np.linalg.inv(m) @ np.array([*eye, 1.0])
    rows = triangles.window_rows(size_px) @ cfl if coverage else None
    got = triangles.visible(SPHERE, rows, window, faces=faces, toward_local=toward)
    again = triangles.visible(SPHERE, rows, window, faces=faces, toward_local=toward)
    assert np.array_equal(got, again)  # an answer kept by its input is the answer
    lo = hi = np.ones((len(m), SPHERE.triangle_count), dtype=bool)
    if coverage:
        lo = _covers(cfl, size_px, window, triangles.MARGIN_PX - SLACK_PX)
        hi = _covers(cfl, size_px, window, triangles.MARGIN_PX + SLACK_PX)
    if faces != "all":
        f, tol = _facing(toward)
        if faces == "back_then_front":
            for side, sign in ((0, -1.0), (1, 1.0)):  # back: f <= 0, front: f > 0
                sure, maybe = sign * f > 1e-9 * tol, sign * f > -1e-9 * tol
                assert not (got[:, side] & ~(hi & maybe)).any()
                assert not ((lo & sure) & ~got[:, side]).any()
            assert not (got[:, 0] & got[:, 1]).any()
            return
        sign = 1.0 if faces == "front" else -1.0
        lo, hi = lo & (sign * f > -tol * (1 - 1e-9)), hi & (sign * f > -tol * (1 + 1e-9))
    assert not (got & ~hi).any(), "kept a triangle the rule drops"
    assert not (lo & ~got).any(), "dropped a triangle the rule keeps"


@settings(max_examples=60, deadline=None)
@given(st.lists(item, min_size=1, max_size=3), views(),
       st.sampled_from(["front", "back", "back_then_front"]),
       st.one_of(st.none(), st.tuples(*[st.floats(-5, 5)] * 3)))
def test_a_draws_culling_in_world_coordinates_is_the_local_test(items, view, faces, toward):
    """The painter's per-draw culling (the group's world corners and planes, kept with the
    draw, times the view's window rows and eye) answers as :func:`visible` does from each
    item's own coordinates, toward the eye or a given point."""
    proj, vfw, eye, size_px, window = view
    scissor = None if window == (0, 0, *size_px) else window
    v = View(vfw, proj, eye, size_px, scissor=scissor)
    m = math3d.model_matrices(*zip(*items))
    free = drawplan.FreePart(m, m, np.zeros((len(m), drawplan.INSTANCE_FLOATS), np.float32),
                             None, False)
    point = None if toward is None else np.array([*toward, 1.0])
    cull = triangles.Culling(v, free, faces, point, coverage=True)
    cull.SMALL_PX = 1e30  # ask whatever the size
    got = cull.visible(SPHERE, None, slice(0, len(m)))
    local = np.linalg.inv(m) @ (np.array([*eye, 1.0]) if point is None else point)
    want = triangles.visible(SPHERE, triangles.window_rows(size_px) @ proj @ vfw @ m,
                             window, faces=faces, toward_local=local)
    assert np.array_equal(got, want)


@settings(max_examples=60, deadline=None)
@given(st.lists(item, min_size=1, max_size=3), views(),
       st.sampled_from(["all", "front", "back", "back_then_front"]),
       st.one_of(st.none(), st.tuples(*[st.floats(-5, 5)] * 3)))
def test_the_compiled_kernel_answers_as_numpy(items, view, faces, toward):
    """The painter's culling by the compiled kernel (passes/cull.c) and by numpy: the same
    answer, eyes inside the items and scissors included."""
    proj, vfw, eye, size_px, window = view
    scissor = None if window == (0, 0, *size_px) else window
    v = View(vfw, proj, eye, size_px, scissor=scissor)
    m = math3d.model_matrices(*zip(*items))
    point = None if toward is None else np.array([*toward, 1.0])
    got = {}
    for path in ("kernel", "numpy"):
        free = drawplan.FreePart(m, m, np.zeros((len(m), drawplan.INSTANCE_FLOATS),
                                                np.float32), None, False)
        cull = triangles.Culling(v, free, faces, point, coverage=True)
        cull.SMALL_PX = 1e30  # ask whatever the size
        with culling_by(path):
            got[path] = cull.visible(SPHERE, None, slice(0, len(m)))
    assert cullkernel.cover() is not None, cullkernel.status()
    assert np.array_equal(got["kernel"], got["numpy"])

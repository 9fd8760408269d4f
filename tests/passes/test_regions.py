"""The screen regions the reflection pass skips by (``passes/regions.py``) and the screen
rectangles of ``View.screen_rects``: conservative, i.e. every point GL may draw lies inside
(hypothesis properties, float64)."""
from __future__ import annotations

import math

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st

from planefx.passes import math3d, regions
from planefx.passes.base import View
from planefx.passes.frame import Camera, DrawItem, Mesh, Plane
from planefx.passes.reflection import ReflectionPass
from planefx.passes.rules import mirror_faces_eye

SIZE = (160, 120)
coord = st.floats(-5.0, 5.0, allow_nan=False).map(lambda x: round(x, 6))
angle = st.floats(-math.pi, math.pi, allow_nan=False)


def _inside(poly: np.ndarray, p: np.ndarray, eps: float = 1e-7) -> np.ndarray:
    """Points ``p`` (N, 2) inside the counter-clockwise convex polygon ``poly`` (or on it)."""
    ok = np.ones(len(p), dtype=bool)
    for i in range(len(poly)):
        a, b = poly[i], poly[(i + 1) % len(poly)]
        e = b - a
        scale = max(1.0, float(np.abs(poly).max()))
        ok &= e[0] * (p[:, 1] - a[1]) - e[1] * (p[:, 0] - a[0]) >= -eps * scale ** 2
    return ok


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(coord, coord), min_size=3, max_size=30))
def test_hull_holds_every_point_counter_clockwise(points):
    p = np.array(points)
    h = regions.hull2d(p)
    if len(h) >= 3:
        assert regions.area2(h) > 0
        assert _inside(h, p).all()


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(coord, coord), min_size=3, max_size=12),
       st.lists(st.tuples(coord, coord), min_size=3, max_size=12),
       st.lists(st.tuples(st.floats(0, 1), st.floats(0, 1), st.floats(0, 1)), min_size=1,
                max_size=20))
def test_clip_is_the_intersection(a, b, mix):
    pa, pb = regions.hull2d(np.array(a)), regions.hull2d(np.array(b))
    if len(pa) < 3 or len(pb) < 3:
        return
    out = regions.clip(pa, pb)
    if len(out):
        assert _inside(pa, out, 1e-6).all() and _inside(pb, out, 1e-6).all()
    # points in both are in the intersection (sampled: convex combinations of A's vertices)
    w = np.array(mix)
    q = (w / np.maximum(w.sum(axis=1, keepdims=True), 1e-12)) @ pa[np.arange(3) % len(pa)]
    both = _inside(pb, q, 0.0) & _inside(pa, q, 0.0)
    if both.any():
        assert len(out) >= 3 and _inside(out, q[both], 1e-6).all()


def _mirror(at, yaw, pitch, size) -> DrawItem:
    """A planar quad mirror (the plane primitive's two triangles)."""
    hx, hz = size
    a, b, c, d = [-hx, 0, hz], [hx, 0, hz], [hx, 0, -hz], [-hx, 0, -hz]
    mesh = Mesh(f"q{hx}:{hz}", np.array([a, b, c, a, c, d], float),
                np.tile([0.0, 1.0, 0.0], (6, 1)))
    m = math3d.translation(at) @ math3d.rotation_y(yaw) @ math3d.rotation_x(pitch)
    n, dd = math3d.transform_plane(m, np.array([0.0, 1.0, 0.0]), 0.0)
    return DrawItem("m", mesh, m, np.ones(3), 0.3, mirror=True, plane=Plane(n, dd))


def _pixels(view: View, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Window pixels (x right, y up) of world points, and which are drawable: in front of the
    near plane and the view's clip plane."""
    m = view.clip_from_world
    c = pts @ m[:, :3].T + m[:, 3]
    ok = c[:, 2] + c[:, 3] >= 1e-9
    if view.clip_plane is not None:
        ok &= pts @ view.clip_plane.normal + view.clip_plane.d >= 0.0
    w = np.where(ok, c[:, 3], 1.0)
    px = np.c_[(c[:, 0] / w + 1) / 2 * SIZE[0], (c[:, 1] / w + 1) / 2 * SIZE[1]]
    return px, ok


def _camera(eye, yaw, pitch):
    target = np.array(eye) + np.array([math.cos(pitch) * math.sin(yaw), math.sin(pitch),
                                       -math.cos(pitch) * math.cos(yaw)])
    return Camera(np.array(eye, float), target, fov_y_rad=math.radians(60), size_px=SIZE)


mirrors = st.builds(_mirror, st.tuples(coord, coord, coord), angle, angle,
                    st.tuples(st.floats(0.05, 4.0), st.floats(0.05, 4.0)))


@settings(max_examples=300, deadline=None)
@given(mirrors, mirrors, st.tuples(coord, coord, coord), angle, st.floats(-1.2, 1.2),
       st.lists(st.tuples(st.floats(0, 1), st.floats(0, 1)), min_size=1, max_size=40))
@example(_mirror((0.0, 3.0, 0.0), -0.5, -math.pi, (2.0, 1.0)),
         _mirror((0.0, 3.0, 0.0), 0.75, 0.0, (0.0625, 2.0)), (0.0, 0.0, 0.0), 1.0, 1.0,
         [(0.0, 0.875)])
@example(_mirror((0.0, 3.0, 0.0), -0.5, -math.pi, (2.0, 1.0)),
         _mirror((0.0, 3.0, 0.0), 0.75, 0.0, (1.0, 2.0)), (0.0, 0.0, 0.0), 1.0, 1.0,
         [(0.5, 0.875)])
def test_a_mirrors_region_holds_every_pixel_it_can_cover(first, second, eye, yaw, pitch, uv):
    """Points of a mirror GL may draw (in front of the near and clip planes, on screen) lie in
    its region; through a first mirror's reflection, inside that mirror's region too. (For
    mirrors facing the view's eye: the pass plans no others. The examples: a second mirror in
    the first's plane, seen through it: on its clip plane, to within rounding.)"""
    cam = _camera(eye, yaw, pitch)
    view = View(cam.view_from_world, cam.clip_from_view, cam.eye, SIZE)
    screen = regions.screen(SIZE)
    s, t = np.array(uv).T

    def points(item):  # on the quad: bilinear in its corners
        hx, _, hz = item.mesh.positions[1]
        local = np.c_[(2 * s - 1) * hx, np.zeros_like(s), (2 * t - 1) * hz, np.ones_like(s)]
        return (local @ item.world_from_local.T)[:, :3]

    def check(v, item, region):
        if not mirror_faces_eye(item.plane, v.eye, 10.0)[0]:
            return None
        poly = regions.seen(v, item, region)
        px, ok = _pixels(v, points(item))
        ok &= (px >= 0).all(axis=1) & (px <= SIZE).all(axis=1)
        if region is not screen:
            ok &= _inside(region, px, 0.0)
        if poly is None:
            assert not ok.any()
        else:
            assert _inside(poly, px[ok], 1e-6).all()
        return poly

    first_region = check(view, first, screen)
    if first_region is None:
        return
    sub = ReflectionPass.mirrored_view(view, first, first.plane, (0, 0, *SIZE))
    check(sub, second, first_region)


@settings(max_examples=300, deadline=None)
@given(st.tuples(coord, coord, coord), angle, st.floats(-1.2, 1.2),
       st.tuples(coord, coord, coord), st.tuples(st.floats(0.01, 6), st.floats(0.01, 6),
                                                 st.floats(0.01, 6)),
       st.lists(st.tuples(st.floats(0, 1), st.floats(0, 1), st.floats(0, 1)), min_size=1,
                max_size=40))
def test_screen_rects_hold_the_hull_in_front_of_the_near_plane(eye, yaw, pitch, lo, ext, mix):
    """Boxes around (and behind) the eye: every point of the box GL may draw (in front of the
    near plane, on screen) lies in its rectangle."""
    cam = _camera(eye, yaw, pitch)
    view = View(cam.view_from_world, cam.clip_from_view, cam.eye, SIZE)
    lo, ext = np.array(lo), np.array(ext)
    corners = np.array([[(i >> 2) & 1, (i >> 1) & 1, i & 1] for i in range(8)]) * ext + lo
    rect = view.screen_rect(corners)
    pts = lo + np.array(mix) * ext
    px, ok = _pixels(view, pts)
    ok &= (px > 0).all(axis=1) & (px < SIZE).all(axis=1)
    if rect is None:
        assert not ok.any()
    else:
        x, y, w, h = rect
        q = px[ok]
        assert ((q[:, 0] >= x) & (q[:, 0] <= x + w) & (q[:, 1] >= y) & (q[:, 1] <= y + h)).all()

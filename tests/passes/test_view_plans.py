"""The passes' per-view plans made from what no view changes: shadow extents from world-space
shadow corners, shadow draws about the casters' centroid, the camera's matrix and few points'
screen rectangles in Python floats, skip reasons and unseen items kept by value; each against
the computation it replaces (on random views: hypothesis)."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from planefx.passes import math3d, screen
from planefx.passes.base import View, bounding_rect, intersect_rects
from planefx.passes.frame import Light, box_corners
from planefx.passes.reflection import ReflectionPass
from planefx.passes.rules import light_casts_on, plane_of
from planefx.passes.shadow import ShadowPass
from planefx.passes.shadow_geometry import (extents_in, sample_extents, shadow_about,
                                            slab_planes)
from test_shadow import BALL, BOX, FLOOR, obj, scene

POST = obj("post", {"primitive": "box", "extents": [0.3, 1.8, 0.3]}, (-0.2, 0.9, 0.2))
FRAME = scene([FLOOR, BOX, BALL, POST], [{"name": "key", "position": [-1.3, 3.0, 1.0, 1.0]}])

coord = st.floats(-6.0, 6.0, allow_nan=False, allow_infinity=False)
point = st.tuples(coord, coord, coord).map(np.array)
lights = st.one_of(
    st.tuples(st.floats(-3, 3), st.floats(0.5, 6), st.floats(-3, 3)).map(
        lambda p: np.array([*p, 1.0])),
    st.tuples(st.floats(-1, 1), st.floats(0.05, 1), st.floats(-1, 1)).map(
        lambda p: np.array([*p, 0.0])))


def view_at(eye, target, size=(160, 120), offset=np.zeros(3)):
    eye, target = np.asarray(eye, float) + offset, np.asarray(target, float) + offset
    return View(math3d.look_at(eye, target, np.array([0.0, 1.0, 0.0])),
                math3d.perspective(0.8, size[0] / size[1], 0.1, 100.0), eye, size)


def old_plan(view, plane, light, casters):
    """The rectangles and reasons as the pass made them before: projected about the eye."""
    n, d = plane
    S_o = shadow_about(light, n, d, view.eye)
    return sample_extents(casters, np.array(slab_planes(light, n, d))[None], S_o[None],
                          view.eye, view)[0]


def _same_within_an_edge(a, b) -> bool:
    """Two rectangles a pixel apart at most per edge, or None and a sliver (at most 2 pixels
    across: at the screen's edge, where a rounding may drop it)."""
    if a is None or b is None:
        r = a or b
        return r is None or min(r[2], r[3]) <= 2
    return np.abs(np.subtract(a, b)).max() <= 1


@settings(max_examples=150, deadline=None)
@given(point, point, lights)
def test_world_shadow_extents_are_the_per_view_ones(eye, target, position):
    """The rectangles from the world-space shadow corners (kept per light) are those projected
    about the eye, within the rounding of a pixel edge; so are the reasons; the plan's box
    holds the rectangles."""
    assume(np.linalg.norm(eye - target) > 0.5 and np.linalg.norm(np.cross(eye - target,
                                                                          [0, 1, 0])) > 0.1)
    view = view_at(eye, target)
    light = Light(position=position)
    plane = plane_of(FRAME.items[0])
    assume(light_casts_on(plane, light, FRAME.scene_size)[0])
    casters = FRAME.items[1:]
    lit = ShadowPass._light_plan(plane, light, casters, FRAME.scene_size)
    new = extents_in(view, lit[2], lit[3])[0]
    for (a, why_a), (b, why_b) in zip(new, old_plan(view, plane, light, casters)):
        assert why_a == why_b or {why_a, why_b} <= {None, "casts its shadow outside the view"}
        assert _same_within_an_edge(a, b)
    notes, box, _ = ShadowPass._plan(view, light, "floor/key", casters, lit)
    assert notes == [f"floor/key: {c.name} {why}" for c, (_, why) in zip(casters, new)
                     if why is not None]
    assert box == bounding_rect(r for r, why in new if why is None)


@pytest.mark.parametrize("exponent", [0, 3, 6, 9])
@pytest.mark.parametrize("position", [[-1.3, 3.0, 1.0, 1.0], [-0.6, 1.0, 0.4, 0.0]],
                         ids=["point", "directional"])
def test_shadow_draws_about_the_casters_agree_with_those_about_the_eye(exponent, position):
    """The casts' model matrices, made once per light about the casters' centroid, put every
    vertex where the matrices about the eye (the pass's before) put it in the view, far below
    float32's precision, also 10^9 from the world origin (the scene and the camera moved
    there)."""
    offset = np.array([1.0, 0.3, -0.7]) * 10.0 ** exponent
    moved = [dict(o, transform=dict(o["transform"], translation=list(
        np.add(o["transform"]["translation"], offset)))) for o in (FLOOR, BOX, BALL, POST)]
    light = Light(position=np.array(position) + np.append(offset * position[3], 0.0))
    frame = scene(moved, [{"name": "k", "position": light.position.tolist()}])
    view = view_at([2.4, 2.6, 3.2], [0, 0, 0], offset=offset)
    plane = plane_of(frame.items[0])
    casters = frame.items[1:]
    lit = ShadowPass._light_plan(plane, light, casters, frame.scene_size)
    _, box, casts = ShadowPass._plan(view, light, "", casters, lit)
    assert box is not None
    n, d = plane
    S_o = shadow_about(light, n, d, view.eye)
    to_world, from_world = math3d.translation(view.eye), math3d.translation(-view.eye)
    for _, pick, world, _ in casts:
        for i, w in zip(pick, world):
            c = casters[i]
            p = np.c_[c.mesh.positions, np.ones(len(c.mesh.positions))]
            got = p @ (view.view_from_world @ w).T
            want = p @ (view.view_from_world @ (to_world @ (S_o @ (
                from_world @ c.world_from_local)))).T
            got, want = got[:, :3] / got[:, 3:], want[:, :3] / want[:, 3:]
            assert np.abs(got - want).max() <= 1e-9 * max(1.0, np.abs(want).max())


def _look_at_numpy(eye, target, up):
    """math3d.look_at as it was written with numpy (the reference for the bits)."""
    eye = np.asarray(eye, dtype=np.float64)
    f = math3d.normalize(np.asarray(target, dtype=np.float64) - eye)
    s = math3d.normalize(np.cross(f, up))
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


wide = st.floats(-1e9, 1e9, allow_nan=False, allow_infinity=False)


@settings(max_examples=300, deadline=None)
@given(st.tuples(wide, wide, wide), st.tuples(coord, coord, coord),
       st.sampled_from([(0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (0.3, 0.9, -0.2)]))
def test_look_at_is_the_numpy_formula_to_the_bit(eye, step, up):
    eye = np.array(eye)
    target = eye + np.array(step)
    assume(np.linalg.norm(np.array(step)) > 1e-3)
    assume(np.linalg.norm(np.cross(np.array(step), up)) > 1e-3 * np.linalg.norm(step))
    assert math3d.look_at(eye, target, np.array(up)).tobytes() == \
        _look_at_numpy(eye, target, np.array(up)).tobytes()


@settings(max_examples=200, deadline=None)
@given(point, point, st.sampled_from([(0.0, 1.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.6, 0.8)]),
       coord)
def test_a_views_products_are_those_of_matmul_to_the_bit(eye, target, normal, offset):
    """The products a view makes per frame by ``ndarray.dot`` (its clip_from_world, a
    mirrored view's matrix and eye) are ``@``'s, to the bit (signed zeros too)."""
    from planefx.passes.frame import Plane
    assume(np.linalg.norm(eye - target) > 0.5 and np.linalg.norm(np.cross(eye - target,
                                                                          [0, 1, 0])) > 0.1)
    view = view_at(eye, target)
    assert view.clip_from_world.tobytes() == (view.clip_from_view @ view.view_from_world
                                              ).tobytes()
    n = np.array(normal)
    plane = Plane(n, float(offset))
    sub = ReflectionPass.mirrored_view(view, FRAME.items[0], plane)
    r = math3d.reflection_matrix(plane.point, plane.normal)
    assert sub.view_from_world.tobytes() == (view.view_from_world @ r).tobytes()
    assert sub.eye.tobytes() == (r[:3, :3] @ view.eye + r[:3, 3]).tobytes()
    assert sub.clip_from_world.tobytes() == (sub.clip_from_view @ sub.view_from_world
                                             ).tobytes()


@settings(max_examples=200, deadline=None)
@given(point, point, st.lists(st.tuples(point, st.tuples(*[st.floats(0.01, 4)] * 3)),
                              min_size=1, max_size=8))
def test_few_points_give_the_numpy_paths_rectangles(eye, target, boxes):
    """The Python-float path of ``View.screen_rects`` (few points) and the numpy path give the
    same rectangles, or ones a pixel apart where a rounding decides an edge."""
    assume(np.linalg.norm(eye - target) > 0.5 and np.linalg.norm(np.cross(eye - target,
                                                                          [0, 1, 0])) > 0.1)
    view = view_at(eye, target)
    unit = np.array([[(i >> 2) & 1, (i >> 1) & 1, i & 1] for i in range(8)], dtype=float)
    pts = np.array([lo + unit * np.array(ext) for lo, ext in boxes])
    few = view.screen_rects(pts)
    old = screen.FEW_POINTS
    try:
        screen.FEW_POINTS = 0
        many = view.screen_rects(pts)
    finally:
        screen.FEW_POINTS = old
    for a, b in zip(few, many):
        assert _same_within_an_edge(a, b)


@settings(max_examples=200, deadline=None)
@given(point, point, st.lists(st.tuples(point, st.tuples(*[st.floats(0.01, 4)] * 3)),
                              min_size=1, max_size=4),
       st.tuples(st.integers(-20, 170), st.integers(-20, 130), st.integers(0, 180),
                 st.integers(0, 140)))
def test_a_centre_shown_inside_a_rectangle_means_the_box_overlaps_it(eye, target, boxes,
                                                                      rect):
    """``View.shows_inside``: a box whose centre shows inside a pixel rectangle has a screen
    rectangle overlapping it (by either path of ``screen_rects``), so the reflection pass may
    call the box seen there without its rectangle."""
    assume(np.linalg.norm(eye - target) > 0.5 and np.linalg.norm(np.cross(eye - target,
                                                                          [0, 1, 0])) > 0.1)
    view = view_at(eye, target)
    unit = np.array([[(i >> 2) & 1, (i >> 1) & 1, i & 1] for i in range(8)], dtype=float)
    pts = np.array([lo + unit * np.array(ext) for lo, ext in boxes])
    old = screen.FEW_POINTS
    for few in (old, 0):
        try:
            screen.FEW_POINTS = few
            rects = view.screen_rects(pts)
        finally:
            screen.FEW_POINTS = old
        for box, r in zip(pts, rects):
            centre = tuple(((box.min(axis=0) + box.max(axis=0)) / 2).tolist())
            if view.shows_inside(centre, rect):
                assert r is not None and 0 not in intersect_rects(r, rect)[2:]


def test_a_mirrors_rectangle_is_that_of_its_corners():
    """``View.item_rect`` projects a mirror's distinct corners (its triangles share them): the
    rectangle of all its corner positions."""
    floor = scene([dict(FLOOR, mirror=True, material={"color": [0.8] * 3, "alpha": 0.5})],
                  []).items[0]
    assert len(floor.world_points) < len(floor.world_positions)
    for eye in ([2.4, 2.6, 3.2], [0.3, 0.4, -2.0], [8.0, 0.2, 0.0]):
        view = view_at(eye, [0, 0, 0])
        assert view.item_rect(floor) == view.screen_rect(floor.world_positions)


def _caches(view, state):
    """Every cache of ``view`` by value (those ``View.derived`` may share)."""
    return (view.key, view.draw_key, view.clip_from_view_bytes, view.near_radius,
            view.clip_from_world.tobytes(), view._clip_rows, view.box_rects(FRAME.items),
            view.confine(state), view.eye_xyz)


@pytest.mark.parametrize("changes", [
    {"scissor": (1, 2, 3, 4)}, {"exclude": frozenset({"box"})},
    {"view_from_world": math3d.translation([0.0, 0.5, 0.0]) @ math3d.look_at(
        np.array([2.4, 2.6, 3.2]), np.zeros(3), np.array([0.0, 1.0, 0.0]))},
    {"mirrored": True, "stencil_require": (0x80, 0xC8)}, {"size_px": (80, 60)},
    {"eye": np.array([1.0, 2.0, 3.0])}],
    ids=["scissor", "exclude", "matrix", "mirrored", "size", "eye"])
def test_derived_views_are_replaced_ones(changes):
    """``View.derived`` gives what ``dataclasses.replace`` gives, caches and all (those it
    shares with the view it was derived from, and the others), and knows its fields."""
    from planefx.passes.shadow import MARK_RECEIVER
    view = view_at([2.4, 2.6, 3.2], [0, 0, 0])
    _caches(view, MARK_RECEIVER)  # made, so that derived views may share them
    got = view.derived(**changes)
    assert type(got) is View
    assert _caches(got, MARK_RECEIVER) == _caches(replace(view, **changes), MARK_RECEIVER)
    with pytest.raises(TypeError, match="scisor"):
        view.derived(scisor=None)


def test_skip_reasons_kept_by_value_follow_the_frame():
    """The shadow pass keeps its skip reason by what it depends on (items, lights, light
    model): a frame whose light moved below the floor gets the new reason, and back."""
    shadow = ShadowPass()
    lit = scene([FLOOR, BOX], [{"name": "key", "position": [-1.3, 3.0, 1.0, 1.0]}])
    under = scene([FLOOR, BOX], [{"name": "key", "position": [-1.3, -3.0, 1.0, 1.0]}])
    fresh = ShadowPass._skip_reason
    for frame in (lit, under, lit, under):
        assert shadow.skip_reason(frame) == fresh(frame)
    assert shadow.skip_reason(lit) is None and "behind" in shadow.skip_reason(under)


@settings(max_examples=60, deadline=None)
@given(point, point, st.sampled_from([(0, 0, 160, 120), (40, 30, 50, 40), (0, 0, 20, 120),
                                      (150, 100, 10, 20)]))
def test_unseen_items_kept_by_value_are_the_fresh_ones(eye, target, scissor):
    """What the reflection pass keeps of its unseen items (per mirror plane and items) gives
    the same names as working them out for the view alone (every item's rectangle against
    the scissor: the pass skips the rectangles of boxes whose centre shows inside it)."""
    from planefx.passes import reflection
    assume(np.linalg.norm(eye - target) > 0.5 and np.linalg.norm(np.cross(eye - target,
                                                                          [0, 1, 0])) > 0.1)
    mirror = scene([dict(FLOOR, mirror=True, material={"color": [0.8] * 3, "alpha": 0.5}),
                    BOX, BALL, POST], [])
    view = view_at(eye, target)
    floor = mirror.items[0]
    assume(float(floor.plane.normal @ view.eye) + floor.plane.d > 1e-3)
    sub = ReflectionPass.mirrored_view(view, floor, floor.plane, scissor)
    reflection._BEHIND.clear()
    first = ReflectionPass.unseen(mirror, sub)
    assert ReflectionPass.unseen(mirror, sub) == first  # kept
    corners = box_corners(mirror.items)
    behind = (corners @ floor.plane.vec4 < 0.0).all(axis=1)
    rects = sub.screen_rects(corners[..., :3])
    want = {it.name for it, b, r in zip(mirror.items, behind, rects)
            if it.name != floor.name and (b or r is None or 0 in intersect_rects(
                r, sub.scissor)[2:])}
    assert first == want


def test_transparent_skip_reason_kept_by_value_follows_the_settings():
    """The transparent pass keeps its skip reason by items, sort settings and light model: a
    bad ``peel_layers`` (1.0 is not an integer, though equal to 1) gets its reason, and back."""
    from planefx.passes.transparent import TransparentPass
    glass = scene([FLOOR, dict(BALL, material={"color": [0.2, 0.3, 0.9], "alpha": 0.5})], [])
    p = TransparentPass()
    for layers, sort in ((1, "depth_peel"), (1.0, "depth_peel"), (1, "depth_peel"),
                         (1.0, "sorted")):
        glass.passes.transparent.sort = sort
        glass.passes.transparent.peel_layers = layers
        assert p.skip_reason(glass) == TransparentPass._skip_reason(glass)
    glass.passes.transparent.sort = "depth_peel"
    assert "peel_layers" in p.skip_reason(glass)

"""The viewport's interactions without a window: picking (checked against the reference
renderer's own item map), selection by clicks, the gizmo's handles and drags, G/R/S, and one
undo step per drag."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planefx import reference
from planefx.editor import actions as A
from planefx.editor.build import camera_of
from planefx.editor.project import load_project
from planefx.editor.state import AppState, RecentFiles, Selection
from planefx.editor.ui import gizmo, navigation

ROOT = Path(__file__).resolve().parents[2]
SHOWCASE = ROOT / "projects" / "showcase.json"
SIZE = (160, 90)


@pytest.fixture
def state(tmp_path) -> AppState:
    s = AppState(project=load_project(SHOWCASE), recent=RecentFiles(path=tmp_path / "r.json"))
    s.view.size_px = SIZE
    return s


@pytest.fixture(scope="module")
def ref():
    frame = A.render_frame(load_project(SHOWCASE), SIZE)
    return frame, reference.render(frame)


def _centre_of(ref_image, k):
    jj, ii = np.nonzero(ref_image.item == k)
    m = len(ii) // 2
    order = np.lexsort((ii, jj))
    return ii[order][m] + 0.5, jj[order][m] + 0.5


# --- picking ----------------------------------------------------------------------------------

def test_pick_agrees_with_the_reference_renderer_on_opaque_pixels(state, ref):
    frame, img = ref
    names = [it.name for it in frame.items]
    rng = np.random.default_rng(7)
    transparent = {k for k, it in enumerate(frame.items) if it.transparent}
    checked = 0
    for _ in range(60):
        i, j = int(rng.integers(0, SIZE[0])), int(rng.integers(0, SIZE[1]))
        k = int(img.item[j, i])
        if not img.interior_mask()[j, i] or frame.items[k].mirror if k >= 0 else False:
            continue
        got = A.pick(state.project, SIZE, (i + 0.5, j + 0.5))
        if got in {names[t] for t in transparent}:
            continue  # a transparent surface in front: picked first, as the user sees it
        assert got == (names[k] if k >= 0 else None), (i, j)
        checked += 1
    assert checked > 30


def test_clicking_an_object_seen_in_the_mirror_picks_the_real_object(state, ref):
    """Where the mirror shows the crate (the pixels that change colour when the crate's
    colour changes, as the reference renders it), a click picks the crate; elsewhere on the
    mirror it does not."""
    size = (320, 180)  # the crate's reflection is a few pixels at SIZE
    frame = A.render_frame(state.project, size)
    img = reference.render(frame)
    mirror = [it.name for it in frame.items].index("mirror")
    recoloured = load_project(SHOWCASE)
    recoloured.object("crate").material.color = (0.0, 0.0, 1.0)
    other = reference.render(A.render_frame(recoloured, size))
    on_mirror = (img.item == mirror) & img.interior_mask() & other.interior_mask()
    shows_crate = np.abs(img.rgb - other.rgb).max(axis=2) > 1e-6
    jj, ii = np.nonzero(on_mirror & shows_crate)
    assert len(ii) > 20
    for i, j in list(zip(ii, jj))[::2]:
        assert A.pick(state.project, size, (i + 0.5, j + 0.5)) == "crate", (i, j)
    jj, ii = np.nonzero(on_mirror & ~shows_crate)
    sample = list(zip(ii, jj))[::25]
    picks = {A.pick(state.project, size, (i + 0.5, j + 0.5)) for i, j in sample}
    assert "crate" not in picks and "mirror" in picks  # where it reflects nothing
    state.project.passes.reflection.enabled = False  # reflections off: just a surface
    off = {A.pick(state.project, size, (i + 0.5, j + 0.5)) for i, j in sample}
    assert "mirror" in off and off <= {"mirror", "glass"}  # the glass stands in front of it


def test_click_selects_shift_click_toggles_background_clears(state, ref):
    frame, img = ref
    names = [it.name for it in frame.items]
    ball = _centre_of(img, names.index("ball"))
    crate = _centre_of(img, names.index("crate"))
    A.click_select(state, ball)
    assert state.selection == Selection("object", "ball")
    A.click_select(state, crate, add=True)
    assert state.selection == Selection("object", "crate", ("ball",))
    A.click_select(state, ball, add=True)
    assert state.selection == Selection("object", "crate")
    A.click_select(state, (2.0, 2.0))  # the background in the top-left corner
    assert state.selection == Selection()


def test_delete_removes_every_selected_object_in_one_step(state):
    A.select(state, "object", "ball")
    A.select(state, "object", "crate", add=True)
    assert A.delete_selected(state)
    assert {o.name for o in state.project.objects}.isdisjoint({"ball", "crate"})
    assert state.selection == Selection() and state.status == "delete 2 objects"
    A.undo(state)
    assert state.project == load_project(SHOWCASE)
    assert state.selection == Selection("object", "crate", ("ball",))


# --- the gizmo --------------------------------------------------------------------------------

def _camera(state):
    return camera_of(state.project.camera, state.view.size_px)


def test_gizmo_handles_sit_on_the_selection_and_are_hit_where_drawn(state):
    A.select(state, "object", "ball")
    origin = A.selection_centre(state)
    assert np.allclose(origin, state.project.object("ball").transform.translation)
    hs = navigation.gizmo_handles(state, SIZE)
    assert {(h.mode, h.axis) for h in hs} == {("translate", 0), ("translate", 1),
                                              ("translate", 2), ("translate", None)}
    for h in hs:
        if h.axis is not None:
            tip = h.points[-1]
            assert gizmo.hit(hs, tip).axis == h.axis
            assert math.dist(h.points[0], h.points[-1]) > 0.15 * gizmo.size_px(_camera(state))
    assert gizmo.hit(hs, hs[-1].points[0]).axis is None  # the centre square
    assert gizmo.hit(hs, (0, 0)) is None
    state.view.gizmo_mode = "rotate"
    assert {h.axis for h in navigation.gizmo_handles(state, SIZE)} == {0, 1, 2}
    state.view.show_gizmo = False
    assert navigation.gizmo_handles(state, SIZE) == []


def test_dragging_an_axis_arrow_moves_along_that_axis_only(state):
    A.select(state, "object", "ball")
    x_arrow = next(h for h in navigation.gizmo_handles(state, SIZE) if h.axis == 0)
    drag = gizmo.Drag(_camera(state), x_arrow, A.selection_centre(state), np.eye(3),
                      x_arrow.points[-1])
    along = x_arrow.points[-1] - x_arrow.points[0]
    change = drag.change(x_arrow.points[-1] + along)  # one more arrow length
    t = change["translate"]
    assert t[0] > 0 and t[1] == 0 and t[2] == 0
    # the grabbed point (the arrow's tip) follows the mouse along the projected axis
    from planefx.passes import math3d
    cam = _camera(state)
    tip = A.selection_centre(state) + gizmo._scale_world(cam, A.selection_centre(state)) * \
        np.array([1.0, 0.0, 0.0])
    (moved,), _ = math3d.project_to_pixels([tip + t], cam.clip_from_world, SIZE)
    assert np.allclose(moved, x_arrow.points[-1] + along, atol=1e-6)
    snapped = drag.change(x_arrow.points[-1] + along, snap=(0.25, 15.0, 0.1))["translate"]
    assert snapped[0] / 0.25 == pytest.approx(round(snapped[0] / 0.25))


def test_a_gizmo_drag_through_the_navigator_is_one_undo_step(state):
    A.select(state, "object", "ball")
    nav = navigation.Navigator(state)
    y_arrow = next(h for h in navigation.gizmo_handles(state, SIZE) if h.axis == 1)
    start = y_arrow.points[-1]
    assert nav.press("left", start)
    assert nav.mode == "gizmo" and state.view.navigating
    for k in range(1, 6):
        nav.move((start[0], start[1] - 4 * k))
    nav.release()
    t = state.project.object("ball").transform.translation
    assert t[1] > 0.6 and t[0] == 1.8 and t[2] == 1.2  # up, along Y only
    assert [s.label for s in state.history.undo] == ["move ball"]
    A.undo(state)
    assert state.project.object("ball").transform.translation == (1.8, 0.6, 1.2)


def test_a_click_selects_and_a_drag_orbits(state, ref):
    frame, img = ref
    nav = navigation.Navigator(state)
    ball = _centre_of(img, [it.name for it in frame.items].index("ball"))
    eye = state.view.camera.eye
    nav.press("left", ball)
    nav.move((ball[0] + 1, ball[1]))  # within CLICK_PX: still a click
    nav.release()
    assert state.selection == Selection("object", "ball")
    assert state.view.camera.eye == eye and not state.history.undo
    nav.press("left", (5.0, 80.0))
    for k in range(1, 8):
        nav.move((5.0 + 5 * k, 80.0))
    nav.release()
    assert state.view.camera.eye != eye and state.selection == Selection("object", "ball")
    assert not state.history.undo and not state.dirty  # the view camera moved, not the project's


@settings(max_examples=30, deadline=None)
@given(st.floats(-170, 170), st.floats(0.2, 5), st.sampled_from([0, 1, 2]))
def test_rotate_and_scale_keep_the_pivot_fixed(angle_deg, factor, axis):
    state = AppState(project=load_project(SHOWCASE))
    A.select(state, "object", "ring")
    starts = A.starting_transforms(state)
    c = A.selection_centre(state)
    q = gizmo.axis_rotation(np.eye(3)[axis], math.radians(angle_deg))
    A.apply_transform(state, starts, rotate=q, pivot=c, precision=1e-9)
    assert np.allclose(A.selection_centre(state), c, atol=1e-6)
    f = [1.0, 1.0, 1.0]
    f[axis] = factor
    A.apply_transform(state, A.starting_transforms(state), scale=f, pivot=c, precision=1e-9)
    assert np.allclose(A.selection_centre(state), c, atol=1e-6)
    assert state.project.object("ring").transform.scale[axis] == pytest.approx(factor, rel=1e-5)


def test_g_x_moves_along_x_and_escape_cancels_without_a_trace(state):
    A.select(state, "object", "crate")
    nav = navigation.Navigator(state)
    t0 = state.project.object("crate").transform.translation
    assert nav.start_modal("g", (80.0, 45.0)) and nav.mode == "modal"
    nav.move((95.0, 50.0))
    moved = state.project.object("crate").transform.translation
    assert moved != t0
    nav.constrain("x", (95.0, 50.0))
    t = state.project.object("crate").transform.translation
    assert t[1:] == t0[1:] and t[0] != t0[0]
    nav.cancel()
    assert state.project.object("crate").transform.translation == t0
    assert not state.history.undo and not state.history.redo
    nav.start_modal("r", (80.0, 45.0))
    nav.move((80.0, 20.0))
    nav.press("left", (80.0, 20.0))  # a click confirms
    nav.release()
    assert nav.mode is None and [s.label for s in state.history.undo] == ["rotate crate"]
    assert state.view.gizmo_mode == "rotate"


def _g(nav, state, start, path, keys=()):
    """G at ``start``, the mouse along ``path``, ``keys`` typed, then Enter."""
    assert nav.start_modal("g", start)
    for p in path:
        nav.move(p)
    for k in keys:
        nav.constrain(k, path[-1] if path else start) if k in "xyz" else nav.type_key(k)
    nav.confirm()


@settings(max_examples=40, deadline=None)
@given(st.floats(-60, 60), st.floats(-40, 40), st.sampled_from([None, "x", "y", "z"]),
       st.sampled_from(["crate", "ball", "ring"]))
def test_a_g_round_trip_returns_to_the_same_float64(dx, dy, axis, name):
    state = AppState(project=load_project(SHOWCASE))
    state.view.size_px = SIZE
    A.select(state, "object", name)
    nav = navigation.Navigator(state)
    t0 = state.project.object(name).transform.translation
    keys = () if axis is None else (axis,)
    start = (80.0, 45.0)
    _g(nav, state, start, [(start[0] + dx / 2, start[1]), (start[0] + dx, start[1] + dy)], keys)
    _g(nav, state, start, [(start[0] - dx, start[1] - dy)], keys)
    assert state.project.object(name).transform.translation == t0
    # within one G: back to the start is the start, whatever the way
    assert nav.start_modal("g", start)
    for k in range(1, 20):
        nav.move((start[0] + 7 * k % 23, start[1] - 5 * k % 17))
    nav.move(start)
    assert state.project.object(name).transform.translation == t0
    nav.confirm()
    assert not state.history.undo or state.project == load_project(SHOWCASE)


def test_typed_g_x_2_moves_by_exactly_2_and_shows_it(state):
    A.select(state, "object", "crate")
    nav = navigation.Navigator(state)
    t0 = state.project.object("crate").transform.translation
    assert nav.start_modal("g", (80.0, 45.0))
    nav.move((91.0, 40.0))
    nav.constrain("x", (91.0, 40.0))
    for ch in "2":
        nav.type_key(ch)
    assert nav.header.startswith("Move X: 2.0")
    nav.confirm()
    t = state.project.object("crate").transform.translation
    assert t == (t0[0] + 2, t0[1], t0[2]) and [s.label for s in state.history.undo] == ["move crate"]
    assert nav.start_modal("r", (80.0, 45.0))
    for ch in "z-90":
        nav.constrain(ch, (80.0, 45.0)) if ch == "z" else nav.type_key(ch)
    nav.confirm()
    assert state.project.object("crate").transform.rotation_deg[2] == pytest.approx(-90.0)
    assert nav.start_modal("s", (80.0, 45.0))
    for ch in "0.5":
        nav.type_key(ch)
    nav.type_key("\b")
    nav.type_key("25")
    nav.confirm()
    assert state.project.object("crate").transform.scale == pytest.approx((0.25,) * 3, rel=1e-9) \
        or state.project.object("crate").transform.scale[0] == pytest.approx(
            0.25 * load_project(SHOWCASE).object("crate").transform.scale[0])


def test_ctrl_snaps_a_move_to_the_world_grid(state):
    A.select(state, "object", "ball")
    nav = navigation.Navigator(state)
    assert nav.start_modal("g", (80.0, 45.0))
    nav.move((97.3, 38.1), ctrl=True)
    nav.confirm()
    t = state.project.object("ball").transform.translation
    assert all(abs(x / state.view.snap_length - round(x / state.view.snap_length)) < 1e-12
               for x in t)


def test_box_select_and_duplicate_copy_the_whole_selection(state):
    state.view.size_px = SIZE
    nav = navigation.Navigator(state)
    nav.press("left", (0.0, 0.0), ctrl=True)
    nav.move((SIZE[0] - 1.0, SIZE[1] - 1.0))
    nav.release()
    boxed = set(state.selection.objects)
    assert len(boxed) >= 3
    n = len(state.project.objects)
    A.duplicate_selected(state)
    assert len(state.project.objects) == n + len(boxed)
    copies = set(state.selection.objects)
    assert len(copies) == len(boxed) and copies.isdisjoint(boxed)
    assert [s.label for s in state.history.undo] == [f"duplicate {len(boxed)} objects"]
    A.undo(state)
    assert len(state.project.objects) == n


def test_ctrl_on_a_gizmo_handle_drags_it_elsewhere_draws_a_box(state):
    A.select(state, "object", "crate")
    nav = navigation.Navigator(state)
    h = next(h for h in navigation.gizmo_handles(state, SIZE) if h.axis == 0)
    assert nav.press("left", tuple(h.points[-1]), ctrl=True) and nav.mode == "gizmo"
    nav.release()
    assert nav.press("left", (2.0, 2.0), ctrl=True) and nav.mode == "box"
    nav.move((3.0, 3.0))
    nav.release()
    assert state.selection == Selection()  # a box holding no object's centre


def test_frame_selected_aims_at_the_selection(state):
    A.select(state, "object", "ball")
    A.frame_selected(state)
    assert np.allclose(state.view.camera.target, (1.8, 0.6, 1.2))
    assert np.linalg.norm(np.subtract(state.view.camera.eye, (1.8, 0.6, 1.2))) < 5
    A.select(state, None)
    A.frame_selected(state)  # nothing selected: the whole scene
    assert state.status == "frame the scene" and not state.history.undo and not state.dirty


def test_renaming_keeps_every_selected_name(state):
    A.select(state, "object", "ball")
    A.select(state, "object", "crate", add=True)
    A.rename(state, "ball", "moon")
    assert state.selection == Selection("object", "crate", ("moon",))

"""The view camera, transforms you can trust, fields and a small window, in a real window
(Xvfb) driven by real X input (xdotool), checked on the screen and in the model: navigation
never dirties the file; numpad 0 shows exactly what ``planefx render`` renders at the
letterbox's size; a G round trip gives the same float64; G X 2 Enter moves by 2; a box
selection duplicated copies every object; Escape in a field keeps the selection, and typed
refusals say what was typed; at 800x500 every panel can be reached. Screenshots:
artifacts/gui/6x_*."""
from __future__ import annotations

import copy
import shutil
import subprocess
import sys

import dearpygui.dearpygui as dpg
import numpy as np
import pytest
from PIL import Image

from planefx.editor import actions
from planefx.editor.project import load_project
from planefx.editor.state import Selection
from planefx.editor.ui import outliner, tags
from planefx.passes import math3d

pytestmark = pytest.mark.skipif(shutil.which("xdotool") is None,
                                reason="xdotool is not installed")


def _px(drv, world) -> tuple[float, float]:
    cam = actions.viewport_camera(drv.app.state)
    (p,), _ = math3d.project_to_pixels([world], cam.clip_from_world, cam.size_px)
    return float(p[0]), float(p[1])


def _to(drv, pos_px) -> None:
    drv.xdo("mousemove", *map(str, drv.screen_xy(pos_px)))


def _key(drv, *keys) -> None:
    for k in keys:
        drv.xdo("key", k)


def _g(drv, start, end) -> None:
    """G with the mouse at ``start`` (viewport pixels), moved to ``end``, a click."""
    _to(drv, start)
    _key(drv, "g")
    assert drv.app.nav.mode == "modal"
    _to(drv, end)
    drv.xdo("click", "1")
    drv.settle()
    assert drv.app.nav.mode is None


def test_navigation_leaves_the_file_clean(live_editor):
    drv, st = live_editor, live_editor.app.state
    saved = load_project(st.project.path)
    view0 = st.view.camera
    x, y, w, h = drv.viewport_rect()
    drv.xdo("mousemove", str(x + w // 3), str(y + h // 2))
    drv.xdo("mousedown", "1")
    for i in range(1, 6):
        drv.xdo("mousemove", str(x + w // 3 + 20 * i), str(y + h // 2 + 5 * i))
    drv.xdo("mouseup", "1")
    drv.xdo("mousedown", "3")  # pan
    drv.xdo("mousemove", str(x + w // 2), str(y + h // 3))
    drv.xdo("mouseup", "3")
    drv.xdo("click", "4")  # the wheel
    _key(drv, "Home", "KP_1", "KP_3", "KP_7", "KP_5", "KP_5")
    actions.select(st, "object", "ball")
    _key(drv, "f")
    drv.settle()
    assert st.view.camera != view0  # the view moved ...
    assert st.project == saved and not st.dirty and not st.history.undo  # ... the project not
    assert not dpg.get_viewport_title().startswith("*")
    actions.select(st, None)
    actions.view.reset_view(st)  # the view back where the project's camera is
    drv.settle()


def test_an_orbit_step_reuses_the_projects_frame(live_editor):
    """A drag moves only the view: the project's frame (and its copy) is built once, every
    frame of the orbit shares its items, and an edit builds it again."""
    drv, st = live_editor, live_editor.app.state
    drv.settle()
    built, view0 = drv.app._built, st.view.camera
    x, y, w, h = drv.viewport_rect()
    drv.xdo("mousemove", str(x + w // 3), str(y + h // 2))
    drv.xdo("mousedown", "1")
    for i in range(1, 6):
        drv.xdo("mousemove", str(x + w // 3 + 25 * i), str(y + h // 2))
        assert drv.app._built is built
    assert drv.app.nav.moving_view and st.view.camera != view0

    def moved():
        f = drv.app.thread._last_frame
        return f is not None and not np.array_equal(f.camera.eye, built[1].camera.eye)
    drv.until(moved, what="an orbit frame rendered")
    frame = drv.app.thread._last_frame
    assert [id(it) for it in frame.items] == [id(it) for it in built[1].items]
    drv.xdo("mouseup", "1")
    drv.settle()
    assert drv.app._built is built and not st.dirty
    assert actions.set_alpha(st, "glass", 0.25)
    drv.settle()
    assert drv.app._built is not built and drv.app._built[0] == st.project
    actions.undo(st)
    actions.view.reset_view(st)
    drv.settle()


def test_numpad_0_shows_what_planefx_render_renders(live_editor, tmp_path):
    drv, st = live_editor, live_editor.app.state
    for which in ("light_handles", "grid", "axes", "outline", "gizmo"):
        actions.set_overlay(st, which, False)
    actions.select(st, None)
    _to(drv, (20, 20))
    _key(drv, "KP_0")
    drv.settle()
    assert st.view.through_camera
    w, h = st.view.size_px
    cw, ch = st.project.camera.size
    assert abs(w / h - cw / ch) < 2.0 / h  # the render's aspect, letterboxed
    x0, y0 = (int(v) for v in dpg.get_item_rect_min(tags.VIEWPORT_DRAWLIST))
    bar = drv.app._offset[1]
    assert drv.app._offset[0] == 0 and bar > 20  # centred, bars above and below
    screen, view = drv.shot("60_camera_view")
    out = tmp_path / "render.png"
    subprocess.run([sys.executable, "-m", "planefx", "render", str(st.project.path), "-o",
                    str(out), "--size", f"{w}x{h}", "--samples", str(st.view.samples)],
                   check=True, capture_output=True)
    want = np.asarray(Image.open(out).convert("RGB"))
    assert view.shape == want.shape
    diff = np.abs(view.astype(int) - want.astype(int)).max(axis=2)
    assert (diff > 1).mean() < 1e-4, f"{(diff > 1).sum()} pixels differ, max {diff.max()}"
    # the bars are the window's background, not picture
    assert screen[y0 - 3, x0 + w // 2].tolist() == screen[y0 - bar + 2, x0 + w // 2].tolist()
    assert screen[y0 + h + 3, x0 + w // 2].tolist() == screen[y0 - 3, x0 + w // 2].tolist()
    _key(drv, "KP_0")
    for which in ("light_handles", "grid", "axes", "outline", "gizmo"):
        actions.set_overlay(st, which, True)
    drv.settle()
    assert not st.view.through_camera and st.view.size_px[1] > h


def test_set_camera_to_view_is_one_undoable_edit(live_editor):
    drv, st = live_editor, live_editor.app.state
    cam0 = st.project.camera
    _to(drv, (40, 40))
    _key(drv, "KP_3")
    _key(drv, "ctrl+alt+KP_0")
    drv.settle()
    assert st.project.camera.eye == st.view.camera.eye and st.dirty and st.view.through_camera
    assert len(st.history.undo) == 1
    _key(drv, "ctrl+z")
    drv.settle()
    assert st.project.camera == cam0 and not st.dirty
    _key(drv, "KP_0")
    drv.settle()


def _selected(drv, name):
    """Select ``name``; its translation and the pixel it is seen at."""
    actions.select(drv.app.state, "object", name)
    drv.settle()
    t0 = drv.app.state.project.object(name).transform.translation
    return t0, _px(drv, t0)


def test_a_g_round_trip_is_exact(live_editor):
    drv, st = live_editor, live_editor.app.state
    t0, c = _selected(drv, "ball")
    start = (c[0] + 60, c[1] + 50)
    for _ in range(3):
        _g(drv, start, (start[0] + 40, start[1]))
        moved = st.project.object("ball").transform.translation
        assert moved != t0
        _g(drv, start, (start[0] - 40, start[1]))
        assert st.project.object("ball").transform.translation == t0
    # and within one G: wander, come back, confirm
    _to(drv, start)
    _key(drv, "g")
    for dx, dy in ((30, 0), (-25, 40), (70, -33), (0, 0)):
        _to(drv, (start[0] + dx, start[1] + dy))
    drv.xdo("click", "1")
    drv.settle()
    assert st.project.object("ball").transform.translation == t0
    while actions.undo(st):
        pass
    drv.settle()


def test_typed_g_x_2_enter_moves_by_2_and_escape_returns_exactly(live_editor):
    drv, st = live_editor, live_editor.app.state
    t0, c = _selected(drv, "crate")
    _to(drv, (c[0] + 30, c[1] + 20))
    _key(drv, "g")
    _to(drv, (c[0] + 70, c[1] + 10))
    _key(drv, "x", "2")
    drv.settle()
    header = drv.app.nav.header
    assert header.startswith("Move X: 2.0") and "[typed 2]" in header
    screen, _ = drv.shot("61_typed_g_x_2")
    _key(drv, "Return")
    drv.settle()
    assert st.project.object("crate").transform.translation == (t0[0] + 2, t0[1], t0[2])
    assert st.history.undo_label == "move crate"
    before = copy.deepcopy(st.project.object("crate").transform)
    _key(drv, "r", "y", "4", "5")
    _to(drv, (c[0] + 90, c[1] + 60))
    assert st.project.object("crate").transform != before
    _key(drv, "Escape")
    drv.settle()
    assert st.project.object("crate").transform == before and drv.app.nav.mode is None
    assert st.history.undo_label == "move crate"
    actions.undo(st)
    drv.settle()
    assert st.project.object("crate").transform.translation == t0


def test_box_select_then_duplicate_copies_every_object(live_editor):
    drv, st = live_editor, live_editor.app.state
    actions.select(st, None)
    drv.settle()
    n0 = len(st.project.objects)
    w, h = st.view.size_px
    _to(drv, (4, 4))
    drv.xdo("keydown", "ctrl")
    drv.xdo("mousedown", "1")
    for k in range(1, 5):
        _to(drv, (4 + (w - 8) * k / 4, 4 + (h - 8) * k / 4))
    drv.shot("62_box_select")
    drv.xdo("mouseup", "1")
    drv.xdo("keyup", "ctrl")
    drv.settle()
    boxed = set(st.selection.objects)
    assert len(boxed) >= 4, boxed
    _key(drv, "ctrl+d")
    drv.settle()
    assert len(st.project.objects) == n0 + len(boxed)
    copies = set(st.selection.objects)
    assert len(copies) == len(boxed) and not copies & boxed
    _key(drv, "ctrl+z")
    drv.settle()
    assert len(st.project.objects) == n0
    # B, then a drag, does the same
    _to(drv, (4, 4))
    _key(drv, "b")
    drv.xdo("mousedown", "1")
    _to(drv, (w - 4, h - 4))
    drv.xdo("mouseup", "1")
    drv.settle()
    assert set(st.selection.objects) == boxed
    actions.select(st, None)
    drv.settle()


def _type_into_number(drv, tag, text: str, dx: float = 0.5) -> None:
    """Ctrl+click number field ``tag`` (typing mode) and type ``text`` (no Enter)."""
    drv.typing_mode(tag, dx)
    drv.xdo("type", "--delay", "30", "--", text, steps=8)


def test_escape_in_a_field_keeps_the_selection_and_refusals_say_what_was_typed(live_editor):
    drv, st = live_editor, live_editor.app.state
    actions.select(st, "object", "ball")
    drv.settle()
    radius = tags.INSP_MESH_PARAM + "radius"
    r0 = st.project.object("ball").mesh.params["radius"]
    _type_into_number(drv, radius, "0.25")
    _key(drv, "Escape")
    drv.settle()
    assert st.selection == Selection("object", "ball")
    assert st.project.object("ball").mesh.params["radius"] == r0 and not st.history.undo
    assert dpg.get_value(radius) == pytest.approx(r0)
    err = tags.field_error(radius)
    _type_into_number(drv, radius, "abc")
    _key(drv, "Return")
    drv.until(lambda: dpg.get_value(err), what="the inline error")
    drv.settle()
    assert dpg.get_value(err) == "'abc' is not a number"
    assert st.project.object("ball").mesh.params["radius"] == r0
    _type_into_number(drv, radius, "-1")
    _key(drv, "Return")
    drv.until(lambda: "-1" in dpg.get_value(err), what="the -1 error")
    drv.settle()
    assert dpg.get_value(err) == "radius must be > 0, got -1", dpg.get_value(err)
    drv.shot("63_typed_refusal")
    _type_into_number(drv, tags.INSP_ALPHA, "0.5")  # a good value elsewhere clears it
    _key(drv, "Return")
    drv.until(lambda: st.project.object("ball").material.alpha == 0.5, what="alpha 0.5")
    drv.settle()
    assert not dpg.get_value(err) and not dpg.is_item_shown(err)
    _type_into_number(drv, radius, "0")
    _key(drv, "Return")
    drv.until(lambda: dpg.get_value(err), what="the 0 error")
    _key(drv, "ctrl+z")  # ... and so does an undo
    drv.settle()
    assert not st.field_errors and st.project.object("ball").material.alpha == 1.0
    actions.select(st, None)
    drv.settle()


def test_800x500_keeps_every_panel_reachable(live_editor):
    drv, st = live_editor, live_editor.app.state
    actions.select(st, "object", "ball")
    w, h = drv.resize(800, 500)
    assert w >= 300 and h >= 300, (w, h)
    drv.shot("64_800x500")
    panel = dpg.get_alias_id(tags.PASS_PANEL)
    assert dpg.is_item_shown(tags.LEFT_PANEL)
    # the pass chain is in a shown, scrollable panel: scroll to its end, it is on screen
    holder = dpg.get_item_parent(panel)
    assert dpg.is_item_shown(holder)
    dpg.set_y_scroll(holder, dpg.get_item_pos(panel)[1] - 30)  # scrolled to the pass chain
    drv.settle()
    drv.shot("65_800x500_passes")
    assert dpg.is_item_visible(tags.PASS_TABLE)
    first = dpg.get_item_children(tags.PASS_TABLE, 1)[0]  # the first row, on the screen
    x, y = dpg.get_item_state(dpg.get_item_children(first, 1)[1])["rect_min"]
    assert 0 <= x < 800 and 0 <= y < 500, (x, y)
    dpg.set_y_scroll(holder, 0)
    drv.resize(1280, 800)
    assert dpg.get_item_parent(panel) in (tags.RIGHT_PANEL, dpg.get_alias_id(tags.RIGHT_PANEL))
    actions.select(st, None)
    drv.settle()


def test_shift_a_adds_at_a_free_spot_and_the_outliner_scrolls_to_it(live_editor):
    drv, st = live_editor, live_editor.app.state
    _to(drv, (st.view.size_px[0] / 2, st.view.size_px[1] / 2))
    n0 = len(st.project.objects)
    for k in range(6):  # enough boxes to push the list past its height
        _key(drv, "shift+a")
        drv.until(lambda: dpg.is_item_shown(tags.ADD_POPUP), what="the add menu")
        drv.settle()
        box = next(i for i in dpg.get_item_children(tags.ADD_POPUP, 1)
                   if dpg.get_item_label(i) == "Box")
        (wx, wy), (ix, iy) = dpg.get_item_pos(tags.ADD_POPUP), dpg.get_item_state(box)["pos"]
        drv.xdo("mousemove", str(wx + ix + 20), str(wy + iy + 8))  # a menu item's pos: in it
        drv.xdo("click", "1")
        drv.until(lambda: len(st.project.objects) == n0 + k + 1, what="a box added")
        drv.settle()
        assert not dpg.is_item_shown(tags.ADD_POPUP)
    items = {it.name: it for it in actions.render_frame(st.project, (16, 16)).items}
    boxes = [n for n in items if n.startswith("box")]
    assert len(boxes) == 6
    for n in boxes:  # none inside another object (the floor they stand on aside)
        a = items[n]
        for m, b in items.items():
            if m != n and m != "floor":
                assert np.any(a.bounds[1] <= b.bounds[0] + 1e-9) or \
                    np.any(a.bounds[0] >= b.bounds[1] - 1e-9), (n, m)
    drv.settle()
    drv.shot("66_added_boxes")
    row = next(r for r, sel in outliner._rows.items() if sel.name == st.selection.name)
    first = next(r for r, sel in outliner._rows.items() if sel.kind == "camera")
    assert dpg.is_item_visible(row) and not dpg.is_item_visible(first)  # scrolled to the new
    while len(st.project.objects) > n0:
        actions.undo(st)
    drv.settle()

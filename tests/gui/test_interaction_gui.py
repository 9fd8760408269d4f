"""The editor as a new user meets it, in a real window (Xvfb) driven by real X input
(xdotool), checked on the screen's pixels (xwd) and in the model: click to select (the
outline shows), drag the gizmo, Delete, Ctrl+Z; typing into fields (nothing applied until
Enter, refusals inline, one undo step per value); importing a mesh by a typed absolute path;
menus and keys; a small window; the pass panel. Screenshots: artifacts/gui/;
``PLANEFX_DOCS_SCREENSHOT=1`` also writes the README's picture, docs/img/editor.png."""
from __future__ import annotations

import os
import shutil
from pathlib import Path

import dearpygui.dearpygui as dpg
import numpy as np
import pytest

from planefx.editor import actions
from planefx.editor.state import Selection
from planefx.editor.ui import fields, navigation, tags
from planefx.editor.viewport import SELECTION_COLOR
from planefx.passes import math3d

pytestmark = pytest.mark.skipif(shutil.which("xdotool") is None,
                                reason="xdotool is not installed")


def _orange(view) -> np.ndarray:
    """(h, w) bool: pixels of the selection outline's colour."""
    want = np.array(SELECTION_COLOR) * 255
    return (np.abs(view.astype(float) - want).max(axis=2) < 40)


def _px(drv, world) -> tuple[float, float]:
    st = drv.app.state
    (p,), _ = math3d.project_to_pixels([world], actions.viewport_camera(st).clip_from_world,
                                       st.view.size_px)
    return float(p[0]), float(p[1])


def _click_viewport(drv, pos_px, *mods) -> None:
    x, y = drv.screen_xy(pos_px)
    drv.xdo("mousemove", str(x), str(y))
    for m in mods:
        drv.xdo("keydown", m)
    drv.xdo("click", "1")
    for m in mods:
        drv.xdo("keyup", m)
    drv.settle()


def _drag(drv, start_px, end_px, steps: int = 8) -> None:
    (x0, y0), (x1, y1) = drv.screen_xy(start_px), drv.screen_xy(end_px)
    drv.xdo("mousemove", str(x0), str(y0))
    drv.xdo("mousedown", "1")
    for k in range(1, steps + 1):
        drv.xdo("mousemove", str(round(x0 + (x1 - x0) * k / steps)),
                str(round(y0 + (y1 - y0) * k / steps)))
    drv.xdo("mouseup", "1")
    drv.settle()


def _type_field(drv, tag, text: str, dx: float = 0.15) -> None:
    """Ctrl+click a number field (typing mode), type ``text``, press Enter."""
    drv.typing_mode(tag, dx)
    drv.xdo("type", "--delay", "30", text, steps=8)
    drv.until(lambda: f"{float(text):g}" in str(dpg.get_value(tag)), what=f"{text} typed")


def test_click_selects_and_the_outline_shows_it(live_editor):
    drv, st = live_editor, live_editor.app.state
    assert st.selection == Selection()
    _, before = drv.shot("30_nothing_selected")
    assert _orange(before).sum() < 20
    _click_viewport(drv, _px(drv, st.project.object("ball").transform.translation))
    assert st.selection == Selection("object", "ball")
    _, after = drv.shot("31_ball_clicked")
    ring = _orange(after) & ~_orange(before)
    assert ring.sum() > 300  # the outline around the ball
    ys, xs = np.nonzero(ring)
    cx, cy = _px(drv, st.project.object("ball").transform.translation)
    sx = drv.app.image.display_px[0] / st.view.size_px[0]
    assert abs(xs.mean() - cx * sx) < 25 and abs(ys.mean() - cy * sx) < 25
    from planefx.editor.ui import outliner
    row = next(r for r, s in outliner._rows.items() if s == Selection("object", "ball"))
    assert dpg.get_value(row) is True  # and in the outliner
    # Shift+click adds the crate; a click on the background clears
    _click_viewport(drv, _px(drv, st.project.object("crate").transform.translation), "shift")
    assert st.selection == Selection("object", "crate", ("ball",))
    _click_viewport(drv, (8.0, 8.0))
    assert st.selection == Selection()
    assert not st.history.undo  # selecting is not an edit


def test_drag_the_gizmo_delete_and_undo(live_editor):
    drv, st = live_editor, live_editor.app.state
    t0 = st.project.object("ball").transform.translation
    _click_viewport(drv, _px(drv, t0))
    _, selected = drv.shot("32_gizmo")
    x_arrow = next(h for h in navigation.gizmo_handles(st, st.view.size_px) if h.axis == 0)
    a, b = x_arrow.points[0], x_arrow.points[-1]
    grab = a + 0.8 * (b - a)
    _drag(drv, grab, grab + 0.7 * (b - a))
    t1 = st.project.object("ball").transform.translation
    assert t1[0] > t0[0] + 0.1 and t1[1:] == t0[1:]  # along X only
    assert [s.label for s in st.history.undo] == ["move ball"]  # one undo step
    _, moved = drv.shot("33_ball_moved")
    ys0, xs0 = np.nonzero(_orange(selected))
    ys1, xs1 = np.nonzero(_orange(moved))
    assert xs1.mean() > xs0.mean() + 10  # the highlighted ball moved right on screen
    drv.xdo("mousemove", *map(str, drv.screen_xy((20.0, 20.0))))
    drv.xdo("key", "Delete")
    drv.settle()
    assert "ball" not in [o.name for o in st.project.objects] and st.status == "delete ball"
    _, deleted = drv.shot("34_ball_deleted")
    assert _orange(deleted).sum() < 20
    drv.xdo("key", "ctrl+z")
    drv.settle()
    assert st.project.object("ball").transform.translation == t1
    assert st.selection == Selection("object", "ball")
    _, back = drv.shot("35_ball_back")
    assert np.abs(back.astype(int) - moved.astype(int)).max(axis=2).__gt__(2).mean() < 0.003
    drv.xdo("key", "ctrl+z")
    drv.settle()
    assert st.project.object("ball").transform.translation == t0


def test_typed_values_apply_on_enter_refusals_show_inline(live_editor):
    drv, st = live_editor, live_editor.app.state
    actions.select(st, "object", "ball")
    drv.settle()
    steps = len(st.history.undo)
    _type_field(drv, tags.INSP_SCALE, "0.05", dx=0.15)
    assert st.project.object("ball").transform.scale == (1.0, 1.0, 1.0)  # not while typing
    drv.xdo("key", "Return")
    drv.until(lambda: st.project.object("ball").transform.scale == (0.05, 1.0, 1.0),
              what="the scale to be applied")
    drv.settle()
    assert not st.messages and not dpg.is_item_shown(tags.MESSAGE_WINDOW)
    assert len(st.history.undo) == steps + 1
    _type_field(drv, tags.INSP_SCALE, "0", dx=0.5)
    drv.xdo("key", "Return")
    err = tags.field_error(tags.INSP_SCALE)
    drv.until(lambda: dpg.get_value(err), what="the inline error")
    drv.settle()
    assert dpg.get_value(err) == "scale[1] must be > 0, got 0" and not st.messages
    screen, _ = drv.shot("36_scale_refused")
    x0, y0 = (int(v) for v in dpg.get_item_rect_min(err))
    w, h = (int(v) for v in dpg.get_item_rect_size(err))
    patch = screen[y0:y0 + h, x0:x0 + w].astype(int)
    assert ((patch[..., 0] > 200) & (patch[..., 1] < 140)).sum() > 50  # red text, on screen
    assert st.project.object("ball").transform.scale == (0.05, 1.0, 1.0)
    # two typed values, two undo steps
    _type_field(drv, tags.INSP_ALPHA, "0.4", dx=0.5)
    drv.xdo("key", "Return")
    drv.until(lambda: st.project.object("ball").material.alpha == 0.4, what="alpha 0.4")
    _type_field(drv, tags.INSP_ALPHA, "0.6", dx=0.5)
    drv.xdo("key", "Return")
    drv.until(lambda: st.project.object("ball").material.alpha == 0.6, what="alpha 0.6")
    drv.settle()
    drv.xdo("key", "ctrl+z")
    drv.until(lambda: st.project.object("ball").material.alpha == 0.4, what="undo to 0.4")
    drv.xdo("key", "ctrl+z")
    drv.until(lambda: st.project.object("ball").material.alpha == 1.0, what="undo to 1.0")
    drv.xdo("key", "ctrl+z")
    drv.until(lambda: st.project.object("ball").transform.scale == (1.0, 1.0, 1.0),
              what="undo the scale")
    drv.settle()


def test_a_field_drag_then_two_typed_values_are_three_undo_steps(live_editor):
    drv, st = live_editor, live_editor.app.state
    actions.select(st, "object", "crate")
    drv.settle()
    steps = len(st.history.undo)
    x0, y = drv.item_xy(tags.INSP_TRANSLATION, 0.12)
    drv.xdo("mousemove", str(x0), str(y))
    drv.xdo("mousedown", "1")
    seen = set()
    for k in range(1, 9):
        drv.xdo("mousemove", str(x0 + 6 * k), str(y))
        seen.add(st.project.object("crate").transform.translation[0])
    drv.xdo("mouseup", "1")
    drv.settle()
    assert len(seen) > 2  # applied live while dragging
    dragged = st.project.object("crate").transform.translation
    assert len(st.history.undo) == steps + 1  # ... as one step
    for text in ("0.25", "0.75"):
        _type_field(drv, tags.INSP_TRANSLATION, text, dx=0.4)
        drv.xdo("key", "Return")
        drv.until(lambda: st.project.object("crate").transform.translation[1] == float(text),
                  what=f"y = {text}")
    assert len(st.history.undo) == steps + 3
    drv.xdo("key", "ctrl+z")
    drv.until(lambda: st.project.object("crate").transform.translation[1] == 0.25,
              what="the last typed value undone")
    drv.xdo("key", "ctrl+z")
    drv.until(lambda: st.project.object("crate").transform.translation == dragged,
              what="the first typed value undone")
    drv.xdo("key", "ctrl+z")
    drv.until(lambda: len(st.history.undo) == steps, what="the drag undone")
    drv.settle()


def test_import_a_mesh_by_a_typed_absolute_path(live_editor, tmp_path_factory):
    import trimesh
    drv, st = live_editor, live_editor.app.state
    scans = tmp_path_factory.mktemp("scans")
    scan = scans / "ant.ply"
    m = trimesh.creation.icosphere(subdivisions=2, radius=0.5)
    m.apply_scale((32.0, 20.0, 24.0))
    m.apply_translation((100.0, 5.0, -40.0))
    m.export(scan)
    actions.select(st, None)
    drv.xdo("mousemove", *map(str, drv.item_xy(tags.OUTLINER_IMPORT)))  # no tooltip on screen
    drv.settle()
    _, before = drv.shot("37_before_import")
    drv.xdo("click", "1")
    drv.until(lambda: st.file_dialog is not None, what="the import dialog")
    drv.settle()
    assert st.file_dialog.folder == drv.work.resolve()  # starts in the project's folder
    drv.type_into(tags.FILE_PATH, str(scan))
    drv.shot("38_import_dialog")
    drv.xdo("key", "Return")
    drv.until(lambda: st.file_dialog is None, what="the import")
    drv.settle()
    obj = st.project.object("ant")
    assert obj.mesh.file == "meshes/ant.ply" and (drv.work / "meshes" / "ant.ply").is_file()
    assert obj.transform.scale[0] < 0.2 and "scaled by" in st.status
    item = next(it for it in actions.render_frame(st.project, (16, 16)).items
                if it.name == "ant")
    assert item.bounds[0][1] == pytest.approx(0.0, abs=1e-6)  # on the floor
    assert np.max(item.bounds[1] - item.bounds[0]) < 3.0  # not 32 units: fitted
    _, after = drv.shot("39_imported")
    changed = np.abs(after.astype(int) - before.astype(int)).max(axis=2) > 8
    ys, xs = np.nonzero(changed)
    cx, cy = _px(drv, (item.bounds[0] + item.bounds[1]) / 2)
    s = drv.app.image.display_px[0] / st.view.size_px[0]
    assert changed.mean() < 0.15  # it did not swallow the scene
    assert abs(np.median(xs) - cx * s) < 60 and abs(np.median(ys) - cy * s) < 60
    drv.xdo("key", "ctrl+z")
    drv.settle()
    assert "ant" not in [o.name for o in st.project.objects]


def test_escape_closes_a_menu_and_shortcuts_work_with_one_open(live_editor):
    drv, st = live_editor, live_editor.app.state
    actions.select(st, "object", "crate")
    actions.set_alpha(st, "crate", 0.9)  # unsaved: Ctrl+N will ask
    drv.settle()
    drv.xdo("mousemove", *map(str, drv.item_xy(tags.MENU_FILE)), "click", "1")
    drv.until(drv.app.events.menu_open, what="the File menu")
    drv.xdo("key", "Escape")
    drv.until(lambda: not drv.app.events.menu_open(), what="the menu to close")
    drv.settle()
    assert st.selection == Selection("object", "crate")  # Escape only closed the menu
    drv.xdo("mousemove", *map(str, drv.item_xy(tags.MENU_EDIT)), "click", "1")
    drv.until(drv.app.events.menu_open, what="the Edit menu")
    drv.xdo("key", "ctrl+n")
    drv.until(lambda: dpg.get_item_state(tags.PROMPT_WINDOW).get("visible"),
              what="the unsaved-changes prompt")
    drv.shot("40_prompt_over_closed_menu")
    assert not drv.app.events.menu_open()
    drv.xdo("key", "Escape")  # Cancel
    drv.until(lambda: st.prompt is None, what="the prompt to close")
    drv.settle()
    actions.undo(st)
    drv.settle()


def test_g_then_x_moves_along_x_and_a_click_confirms(live_editor):
    drv, st = live_editor, live_editor.app.state
    actions.select(st, "object", "crate")
    drv.settle()
    t0 = st.project.object("crate").transform.translation
    start = _px(drv, t0)
    drv.xdo("mousemove", *map(str, drv.screen_xy((start[0] + 60, start[1] + 40))))
    drv.xdo("key", "g")
    drv.xdo("mousemove", *map(str, drv.screen_xy((start[0] + 120, start[1] + 70))))
    drv.xdo("key", "x")
    drv.xdo("mousemove", *map(str, drv.screen_xy((start[0] + 140, start[1] + 60))))
    drv.xdo("click", "1")
    drv.settle()
    t1 = st.project.object("crate").transform.translation
    assert t1[0] != t0[0] and t1[1:] == t0[1:] and drv.app.nav.mode is None
    assert st.history.undo_label == "move crate"
    actions.undo(st)
    drv.settle()


def test_the_status_line_reports_edits(live_editor):
    drv, st = live_editor, live_editor.app.state
    actions.add_primitive(st, "box")
    drv.settle()
    assert dpg.get_value(tags.STATUS_TEXT) == "add box"
    drv.click(passes_row(drv, "reflection")[0], False)
    drv.settle()
    assert dpg.get_value(tags.STATUS_TEXT) == "disable reflection"
    actions.undo(st)
    actions.undo(st)
    drv.settle()


def passes_row(drv, name):
    from planefx.editor.ui import passes as pass_panel
    return pass_panel._rows[name]


def test_pass_rows_keep_their_place_when_a_reason_changes(live_editor):
    drv, st = live_editor, live_editor.app.state
    rows = [passes_row(drv, n)[1] for n in st.pass_names]
    y0 = [dpg.get_item_rect_min(r)[1] for r in rows]
    drv.click(passes_row(drv, "fog")[0], True)  # "skipped: disabled in the project" -> "ran"
    drv.settle()
    assert dpg.get_value(passes_row(drv, "fog")[1]) == "ran"
    drv.click(passes_row(drv, "transparent")[0], False)  # "ran" -> "skipped: disabled..."
    drv.settle()
    assert [dpg.get_item_rect_min(r)[1] for r in rows] == y0
    assert dpg.does_item_exist(tags.setting("transparent", "peel_layers"))
    assert dpg.does_item_exist(tags.PASS_PLOT)
    ys = dpg.get_value(tags.plot_series("opaque"))[1]
    assert len(ys) >= 3 and min(ys) > 0  # the opaque pass's time, frame by frame
    actions.undo(st)
    actions.undo(st)
    drv.settle()


def test_a_small_window_keeps_a_usable_viewport(live_editor):
    drv, st = live_editor, live_editor.app.state
    w, h = drv.resize(500, 350)
    assert w >= 240 and h >= 200, (w, h)
    drv.shot("41_small_window")
    drv.resize(1280, 800)


def test_export_is_the_viewport_s_size_and_readable_by_all(live_editor, tmp_path):
    drv, st = live_editor, live_editor.app.state
    old = os.umask(0o022)
    try:
        actions.request_dialog(st, "export")
        drv.settle()
        assert list(dpg.get_value(tags.EXPORT_SIZE)[:2]) == list(st.view.size_px)
        out = tmp_path / "view.png"
        dpg.set_value(tags.EXPORT_PATH, str(out))
        actions.export_png(st, out, dpg.get_value(tags.EXPORT_SIZE)[:2])
        drv.settle()
        drv.app.thread.wait_idle()
        drv.settle()
        from PIL import Image
        assert Image.open(out).size == tuple(st.view.size_px)
        assert out.stat().st_mode & 0o777 == 0o644
    finally:
        os.umask(old)
        dpg.hide_item(tags.EXPORT_WINDOW)
        drv.settle()


def test_the_grid_and_axes_are_drawn_and_can_be_switched_off(live_editor):
    drv, st = live_editor, live_editor.app.state
    actions.select(st, None)
    drv.settle()
    _, on = drv.shot("42_grid_on")
    actions.set_overlay(st, "grid", False)
    actions.set_overlay(st, "axes", False)
    drv.settle()
    _, off = drv.shot("43_grid_off")
    diff = np.abs(on.astype(int) - off.astype(int)).max(axis=2) > 6
    h, w = diff.shape
    assert diff[h - 90:, :90].mean() > 0.05  # the axes in the bottom-left corner
    assert 0.003 < diff[:, 100:].mean() < 0.2  # thin grid lines, not a wash
    actions.set_overlay(st, "grid", True)
    actions.set_overlay(st, "axes", True)
    drv.settle()
    assert fields.tooltip_text(fields.INSPECTOR["alpha"])


def test_the_readme_picture(live_editor):
    """The glass clicked in the viewport: outline, gizmo, grid, axes, its inspector, the pass
    panel with its plot."""
    drv, st = live_editor, live_editor.app.state
    actions.select(st, None)
    drv.settle()
    glass = st.project.object("glass").transform.translation
    _click_viewport(drv, _px(drv, (glass[0], glass[1] + 0.6, glass[2])))
    assert st.selection == Selection("object", "glass")
    drv.xdo("mousemove", *map(str, drv.screen_xy((st.view.size_px[0] - 30, 30))))
    drv.settle()
    screen, view = drv.shot("44_readme")
    assert _orange(view).sum() > 300
    if os.environ.get("PLANEFX_DOCS_SCREENSHOT"):
        from PIL import Image
        Image.fromarray(screen).save(Path(__file__).resolve().parents[2] / "docs" / "img" /
                                     "editor.png", optimize=True)


def test_edit_on_a_bad_project_says_why_in_the_terminal(live_editor, tmp_path):
    import subprocess
    import sys
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "planefx-project", "version": 1, "camera": {"eye": [0, 0, 1],'
                   ' "target": [0, 0, 1]}, "objects": []}')
    root = Path(__file__).resolve().parents[2]
    proc = subprocess.Popen([sys.executable, "-m", "planefx", "edit", str(bad)], cwd=root,
                            env={**os.environ, "DISPLAY": live_editor.display,
                                 "PYTHONPATH": str(root)},
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        import select
        ready, _, _ = select.select([proc.stderr], [], [], 90)
        line = proc.stderr.readline().strip() if ready else ""
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    assert line == (f"{bad}: $.camera.target: must differ from camera.eye "
                    "(zero-length view direction)")

"""View > Benchmark Results... in a real window (Xvfb), driven by real X input (xdotool): the
window opens from the menu, a typed path loads real ``planefx bench --quick`` output, the
plot is on screen (none before a file is loaded: no empty axes; then the front's red markers
and line), the table holds the rows, a click on a row highlights its point (yellow), a header
sorts, a bad file is one line in the window, never a message box. Screenshots:
artifacts/gui/50_*."""
from __future__ import annotations

import json
import math
import shutil

import dearpygui.dearpygui as dpg
import numpy as np
import pytest

from planefx.editor import actions
from planefx.editor import benchfile as B
from planefx.editor.state import BenchView
from planefx.editor.ui import benchview, tags

pytestmark = pytest.mark.skipif(shutil.which("xdotool") is None,
                                reason="xdotool is not installed")


@pytest.fixture
def bench(live_editor):
    """The editor; afterwards the Benchmark Results window closed and forgotten (the window
    is shared with the other GUI tests; the next step of the loop hides it: not stepped here,
    after the last GUI test the window is gone by now)."""
    yield live_editor
    st = live_editor.app.state
    st.bench = BenchView()
    st.file_dialog = None
    st.changed()


def _plot(drv, name: str) -> np.ndarray:
    """The plot's pixels on screen now (screenshot artifacts/gui/NAME.png)."""
    screen, _ = drv.shot(name)
    (x, y), (w, h) = dpg.get_item_rect_min(tags.BENCH_PLOT), dpg.get_item_rect_size(
        tags.BENCH_PLOT)
    return screen[int(y):int(y + h), int(x):int(x + w)].astype(int)


def _near(img: np.ndarray, rgb) -> int:
    return int((np.abs(img - np.array(rgb)).max(axis=2) < 40).sum())


def _screen_of(drv, x: float, y: float) -> tuple[int, int]:
    """The screen pixel of plot point (time ``x``, error ``y``): the mouse at two places in
    the plot, read back in plot units (implot), fixes the linear time and log error maps."""
    (px, py), (w, h) = dpg.get_item_rect_min(tags.BENCH_PLOT), dpg.get_item_rect_size(
        tags.BENCH_PLOT)
    marks = []
    for f in (0.35, 0.65):
        at = (int(px + f * w), int(py + f * h))
        drv.xdo("mousemove", *map(str, at))
        marks.append((at, dpg.get_plot_mouse_pos()))
    ((ax, ay), (ux, uy)), ((bx, by), (vx, vy)) = marks
    return (round(ax + (x - ux) * (bx - ax) / (vx - ux)),
            round(ay + math.log(y / uy) * (by - ay) / math.log(vy / uy)))


def _table_rows() -> list[list[str]]:
    """The table's rows as their cells' text (a row's first cell is its selectable)."""
    out = []
    for row in dpg.get_item_children(tags.BENCH_TABLE, 1):
        cells = dpg.get_item_children(row, 1)
        out.append([dpg.get_item_label(cells[0]), *(dpg.get_value(c) for c in cells[1:])])
    return out


def test_bench_results_window_plot_table_and_highlight(bench, quick_bench):
    drv, st = bench, bench.app.state
    drv.xdo("mousemove", *map(str, drv.item_xy(tags.MENU_VIEW)), "click", "1")
    drv.until(drv.app.events.menu_open, what="the View menu")
    drv.until(lambda: dpg.get_item_state(tags.MENU_BENCH)["pos"] != [0, 0],
              what="the menu item laid out")
    # a menu item's pos is relative to its menu's popup, which opens under the menu's label,
    # below the menu bar (ImGui: a 13 px font and 2 x 3 px of frame padding)
    (mx, _), (ix, iy) = (dpg.get_item_state(t)["pos"] for t in (tags.MENU_VIEW,
                                                                tags.MENU_BENCH))
    drv.xdo("mousemove", str(mx + ix + 20), str(19 + iy + 7), "click", "1")
    drv.until(lambda: dpg.is_item_shown(tags.BENCH_WINDOW), what="the window")
    drv.settle()
    assert st.bench.open and st.bench.results is None and st.bench.error == ""  # none beside
    drv.shot("50_bench_empty")
    assert not dpg.is_item_shown(tags.BENCH_PLOT)  # nothing loaded: no plot, no empty axes

    shutil.copytree(quick_bench.parent, drv.work / "bench-out")
    drv.type_into(tags.BENCH_PATH, "bench-out/bench.json")  # relative to the project
    drv.xdo("key", "Return")
    drv.until(lambda: st.bench.results is not None, what="the file to load")
    drv.settle()
    assert st.bench.error == "" and st.messages == [] and st.bench.project == "mirror"
    shown = _plot(drv, "51_bench_loaded")
    assert dpg.is_item_shown(tags.BENCH_PLOT) and shown.std() > 10
    assert _near(shown, benchview.FRONT) > 200  # the front
    y0, y1 = dpg.get_axis_limits(tags.BENCH_PLOT_Y)
    assert y0 > 1e-6 and y1 < 1e6  # no empty-axis nonsense

    # the table: the rows of the file, fastest first, with what the CSV says
    res = st.bench.results
    rows = _table_rows()
    order = sorted(range(len(res.rows)), key=lambda i: B.time_of(res.rows[i], res.clock)[0])
    assert [r[0] for r in rows] == [res.rows[i]["setting"] for i in order]
    for cells, i in zip(rows, order):
        r = res.rows[i]
        assert cells[1] == B.interval_text(r, res.clock) and cells[-1] == B.front_text(r)
        assert cells[3] == B.error_text(r, "mae_ss")

    # a real click on the slowest row highlights its point
    last = order[-1]
    drv.xdo("mousemove", *map(str, drv.item_xy(tags.bench_row(last), 0.1)), "click", "1")
    drv.until(lambda: st.bench.selected == last, what="the row to be highlighted")
    drv.settle()
    picked = _plot(drv, "52_bench_row_clicked")
    assert _near(picked, benchview.PICKED) > _near(shown, benchview.PICKED) + 60
    assert dpg.get_value(tags.bench_row(last)) is True

    # the mouse on that point names it in a tooltip; a click there takes the highlight off
    x, _, _ = B.time_of(res.rows[last], res.clock)
    drv.xdo("mousemove", *map(str, _screen_of(drv, x, B.error_of(res.rows[last], "mae_ss"))))
    drv.until(lambda: dpg.is_item_shown(tags.BENCH_TIP), what="the tooltip")
    assert dpg.get_value(tags.BENCH_TIP_TEXT).startswith(res.rows[last]["setting"] + "\n")
    drv.shot("52_bench_tooltip")
    drv.xdo("click", "1")
    drv.until(lambda: st.bench.selected is None, what="the highlight to go")
    actions.bench_select(st, last)

    # a header click sorts (DPG hands the table's callback the sort specs)
    col = next(c for c in dpg.get_item_children(tags.BENCH_TABLE, 0)
               if dpg.get_item_user_data(c) == "time")
    drv.app.run_jobs([[dpg.get_item_callback(tags.BENCH_TABLE), tags.BENCH_TABLE,
                       [[col, -1]], None]])
    drv.settle()
    assert [r[0] for r in _table_rows()] == [res.rows[i]["setting"] for i in order[::-1]]

    # a bad file: its one line in the window, the window and the old results' place kept
    doc = json.loads(quick_bench.read_text())
    doc["rows"][0]["ratio_lo"] = "low"
    (drv.work / "bad.json").write_text(json.dumps(doc))
    dpg.set_value(tags.BENCH_PATH, "")
    drv.type_into(tags.BENCH_PATH, "bad.json")
    drv.xdo("key", "Return")
    drv.until(lambda: st.bench.error != "", what="the error")
    drv.settle()
    assert st.bench.error == (f'{drv.work / "bad.json"}: $.rows[0].ratio_lo: must be a number, '
                              f'got a string ("low")')
    assert dpg.get_value(tags.BENCH_ERROR) == st.bench.error
    assert st.messages == [] and not dpg.is_item_shown(tags.MESSAGE_WINDOW)
    assert dpg.is_item_shown(tags.BENCH_WINDOW) and _table_rows() == []
    drv.shot("53_bench_bad_file")


def test_browse_opens_the_file_dialog_and_loads_the_choice(bench, quick_bench):
    drv, st = bench, bench.app.state
    shutil.copytree(quick_bench.parent, drv.work / "picked", dirs_exist_ok=True)
    actions.open_bench(st)  # on bench-out/bench.json beside the project (the test above)
    drv.settle()
    drv.click(next(c for c in dpg.get_item_children(dpg.get_item_parent(tags.BENCH_PATH), 1)
                   if dpg.get_item_label(c) == "Browse..."))
    drv.settle()
    assert dpg.is_item_shown(tags.FILE_DIALOG) and st.file_dialog.kind == "bench"
    assert st.file_dialog.folder == (drv.work / "bench-out").resolve()  # the file shown's
    drv.type_into(tags.FILE_PATH, str(drv.work / "picked" / "bench.json"))
    drv.xdo("key", "Return")
    drv.until(lambda: st.file_dialog is None, what="the dialog to close")
    drv.settle()
    assert st.bench.results.path == drv.work / "picked" / "bench.json"
    assert len(_table_rows()) == len(st.bench.results.rows)
    drv.xdo("mousemove", *map(str, drv.item_xy(tags.BENCH_TABLE)))
    drv.xdo("key", "Escape")  # Escape closes the window
    drv.until(lambda: not dpg.is_item_shown(tags.BENCH_WINDOW), what="Escape to close it")
    assert not st.bench.open

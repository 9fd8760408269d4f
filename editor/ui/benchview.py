"""The Benchmark Results window (View > Benchmark Results...), drawn from ``state.bench``
(:class:`editor.state.BenchView`; its logic is :mod:`editor.actions.bench`, the file
:mod:`editor.benchfile`).

A file field (Enter or Load; Browse... opens the editor's file dialog) and the reader's one
line when the file does not load; a project, error-column and clock combo; an implot of the
project's rows, error (log) up and time ratio across, one marker per row at its median with
its 95 % interval as a horizontal error bar: red filled on the front, red open on the front
in a tie, grey off it, the front's non-tie points joined (a point of same-image settings
at its fastest member, as in bench.png); the front's points labelled (one
label per point: same-image settings share it), any point named in a tooltip under the mouse,
a click on one highlights its row. Below, a sortable table of the same rows (a click on a
header sorts, a click on a row highlights its point, yellow, labelled)."""
from __future__ import annotations

import math

import dearpygui.dearpygui as dpg

from .. import actions
from .. import benchfile as B
from ..state import AppState
from . import tags
from .filedialog import ERROR_COLOR

FRONT, OFF, PICKED = (214, 39, 40), (150, 150, 150), (255, 210, 0)
_W, _H = 1100, 680
_shown: dict[str, object] = {"key": None, "fit": None, "notes": []}
#: a table cell's usual length in characters, by column (a setting's name, "16.57 [10.51,
#: 17.39]", "tie (depth32f, msaa 2x)"); other columns are as wide as their header
_CELL_CHARS = {"setting": 24, "time": 21, "front": 22}
_CHAR_PX = 7  # Dear PyGui's default font


def _marker_theme(fill, outline, size: float):
    with dpg.theme() as theme:
        with dpg.theme_component(dpg.mvScatterSeries):
            for col, rgb in ((dpg.mvPlotCol_MarkerFill, fill), (dpg.mvPlotCol_MarkerOutline,
                                                                outline)):
                dpg.add_theme_color(col, rgb, category=dpg.mvThemeCat_Plots)
            dpg.add_theme_style(dpg.mvPlotStyleVar_Marker, dpg.mvPlotMarker_Circle,
                                category=dpg.mvThemeCat_Plots)
            dpg.add_theme_style(dpg.mvPlotStyleVar_MarkerSize, size,
                                category=dpg.mvThemeCat_Plots)
            dpg.add_theme_style(dpg.mvPlotStyleVar_MarkerWeight, 2,
                                category=dpg.mvThemeCat_Plots)
    return theme


def _line_theme(component, tag_col, rgb, weight: float = 1.5):
    with dpg.theme() as theme:
        with dpg.theme_component(component):
            for col in {tag_col, dpg.mvPlotCol_Line}:  # Line: the legend's swatch too
                dpg.add_theme_color(col, rgb, category=dpg.mvThemeCat_Plots)
            dpg.add_theme_style(dpg.mvPlotStyleVar_LineWeight, weight,
                                category=dpg.mvThemeCat_Plots)
    return theme


def build(state: AppState) -> None:
    with dpg.window(tag=tags.BENCH_WINDOW, label="Benchmark Results", show=False, width=_W,
                    height=_H, on_close=lambda: actions.close_bench(state)):
        with dpg.group(horizontal=True):
            dpg.add_input_text(tag=tags.BENCH_PATH, width=-170, on_enter=True,
                               hint="bench.json (planefx bench --out DIR writes DIR/bench.json)",
                               callback=lambda s, a: actions.load_bench_file(state, a))
            dpg.add_button(label="Load", callback=lambda: actions.load_bench_file(
                state, dpg.get_value(tags.BENCH_PATH)))
            dpg.add_button(label="Browse...", callback=lambda: actions.browse_bench(state))
        dpg.add_text("", tag=tags.BENCH_ERROR, color=ERROR_COLOR, wrap=_W - 30)
        with dpg.group():
            dpg.add_text("", tag=tags.BENCH_SUMMARY, color=(150, 190, 255), wrap=_W - 30)
            with dpg.group(horizontal=True):
                dpg.add_combo(tag=tags.BENCH_PROJECT, label="project", width=200,
                              callback=lambda s, a: actions.bench_project(state, a))
                dpg.add_combo(list(B.ERRORS), tag=tags.BENCH_COLUMN, label="error", width=130,
                              callback=lambda s, a: actions.bench_column(state, a))
                dpg.add_combo(list(B.CLOCKS), tag=tags.BENCH_CLOCK, label="clock", width=80,
                              callback=lambda s, a: actions.bench_clock(state, a))
            _plot(state)
            _table(state)


def _plot(state: AppState) -> None:
    with dpg.group() as holder, dpg.plot(tag=tags.BENCH_PLOT, height=300, width=-1,
                                         no_title=True):  # a tooltip cannot sit on a plot
        dpg.add_plot_legend(location=dpg.mvPlot_Location_East, outside=True)
        dpg.add_plot_axis(dpg.mvXAxis, tag=tags.BENCH_PLOT_X)
        with dpg.plot_axis(dpg.mvYAxis, tag=tags.BENCH_PLOT_Y, scale=dpg.mvPlotScale_Log10):
            # the intervals have no legend entry (the axis label says what the bars are)
            dpg.add_error_series([], [], [], [], tag=tags.BENCH_BARS, horizontal=True,
                                 label="##95 % interval")
            # one name for the front: its points' entry (the line joining them has none)
            dpg.add_line_series([], [], tag=tags.BENCH_FRONT, label="##the front joined")
            dpg.add_scatter_series([], [], tag=tags.BENCH_OFF, label="off the front")
            dpg.add_scatter_series([], [], tag=tags.BENCH_TIE, label="on the front, tie")
            dpg.add_scatter_series([], [], tag=tags.BENCH_ON, label="on the front")
            dpg.add_scatter_series([], [], tag=tags.BENCH_PICKED, label="highlighted")
    dpg.bind_item_theme(tags.BENCH_BARS, _line_theme(dpg.mvErrorSeries, dpg.mvPlotCol_ErrorBar,
                                                     (170, 170, 170)))
    dpg.bind_item_theme(tags.BENCH_FRONT, _line_theme(dpg.mvLineSeries, dpg.mvPlotCol_Line,
                                                      FRONT))
    with dpg.theme() as padded:  # points off the plot's edges
        with dpg.theme_component(dpg.mvPlot):
            dpg.add_theme_style(dpg.mvPlotStyleVar_FitPadding, 0.08, 0.15,
                                category=dpg.mvThemeCat_Plots)
    dpg.bind_item_theme(tags.BENCH_PLOT, padded)
    dpg.bind_item_theme(tags.BENCH_OFF, _marker_theme(OFF, OFF, 4))
    dpg.bind_item_theme(tags.BENCH_TIE, _marker_theme((255, 255, 255), FRONT, 5))
    dpg.bind_item_theme(tags.BENCH_ON, _marker_theme(FRONT, FRONT, 5))
    dpg.bind_item_theme(tags.BENCH_PICKED, _marker_theme(PICKED, (0, 0, 0), 8))
    with dpg.tooltip(holder, tag=tags.BENCH_TIP, show=False):
        dpg.add_text("", tag=tags.BENCH_TIP_TEXT)
    with dpg.item_handler_registry(tag=tags.BENCH_HANDLERS):
        dpg.add_item_hover_handler(callback=lambda: hover(state))
        dpg.add_item_clicked_handler(callback=lambda: _click(state))
    dpg.bind_item_handler_registry(tags.BENCH_PLOT, tags.BENCH_HANDLERS)


def _table(state: AppState) -> None:
    # columns as wide as their header or a typical cell (never a truncated header); the
    # table scrolls sideways when they do not fit, and a column can be dragged wider
    with dpg.table(tag=tags.BENCH_TABLE, sortable=True, resizable=True, row_background=True,
                   borders_innerV=True, scrollY=True, scrollX=True, freeze_rows=1, height=-1,
                   policy=dpg.mvTable_SizingFixedFit,
                   callback=lambda s, a: _sorted(state, a)):
        for key, header, _ in B.COLUMNS:
            chars = max(len(header), _CELL_CHARS.get(key, 0))
            dpg.add_table_column(label=header, user_data=key, default_sort=key == "time",
                                 width_fixed=True, init_width_or_weight=chars * _CHAR_PX + 14)


def _sorted(state: AppState, specs) -> None:
    """A click on a header: DPG gives [[column, direction]] (1 ascending, -1 descending)."""
    if specs:
        col, direction = specs[0]
        actions.bench_sort(state, dpg.get_item_user_data(col), direction < 0)


def _under(state: AppState) -> int | None:
    """The row whose point is under the mouse in the plot, if any."""
    b = state.bench
    if b.results is None:
        return None
    x0, x1 = dpg.get_axis_limits(tags.BENCH_PLOT_X)
    y0, y1 = dpg.get_axis_limits(tags.BENCH_PLOT_Y)
    spans = (x1 - x0, math.log10(max(y1, 1e-12)) - math.log10(max(y0, 1e-12)))
    return B.nearest(b.results.rows, b.results.rows_of(b.project),
                     tuple(dpg.get_plot_mouse_pos()), b.clock, b.column, spans)


def _click(state: AppState) -> None:
    """A click in the plot on a point highlights its row."""
    i = _under(state)
    if i is not None:
        actions.bench_select(state, i)


def describe(row: dict, clock: str, column: str) -> str:
    """A row in words (the tooltip): its setting, time with interval, error, front."""
    same = f"\nsame image as {row['same_image']}" if row.get("same_image") else ""
    return (f"{row['setting']}\ntime ratio {B.interval_text(row, clock)} ({clock})\n"
            f"{column} {B.error_text(row, column)} {B.ERRORS[column][1]}\n"
            f"front: {B.front_text(row)}{same}")


def hover(state: AppState) -> None:
    """The tooltip names the point under the mouse (none: no tooltip)."""
    i = _under(state)
    if i is not None:
        dpg.set_value(tags.BENCH_TIP_TEXT, describe(state.bench.results.rows[i],
                                                    state.bench.clock, state.bench.column))
    dpg.configure_item(tags.BENCH_TIP, show=i is not None)


def _series(state: AppState) -> None:
    b = state.bench
    rows = b.results.rows if b.results is not None else []
    mine = [i for i in (b.results.rows_of(b.project) if b.results else ())
            if B.error_of(rows[i], b.column) is not None]
    pts = {i: (*B.time_of(rows[i], b.clock), B.error_of(rows[i], b.column)) for i in mine}
    bars = [list(v) for v in zip(*[(x, e, x - lo, hi - x) for x, lo, hi, e in pts.values()])]
    dpg.set_value(tags.BENCH_BARS, bars or [[], [], [], []])
    groups = {tags.BENCH_ON: [], tags.BENCH_TIE: [], tags.BENCH_OFF: []}
    for i in mine:
        r = rows[i]
        which = tags.BENCH_OFF if not r["pareto"] else tags.BENCH_TIE if r["tie"] else \
            tags.BENCH_ON
        groups[which].append(i)
    for tag, ix in groups.items():
        dpg.set_value(tag, [[pts[i][0] for i in ix], [pts[i][3] for i in ix]])
    fastest: dict[object, tuple] = {}  # the front's points, each at its fastest member
    for i in groups[tags.BENCH_ON]:
        k = rows[i].get("point", -1 - i)
        fastest[k] = min(fastest.get(k, (math.inf,)), (pts[i][0], pts[i][3]))
    line = sorted(fastest.values())
    dpg.set_value(tags.BENCH_FRONT, [[p[0] for p in line], [p[1] for p in line]])
    picked = [b.selected] if b.selected in pts else []
    dpg.set_value(tags.BENCH_PICKED, [[pts[i][0] for i in picked], [pts[i][3] for i in picked]])
    for note in _shown["notes"]:
        dpg.delete_item(note)
    _shown["notes"] = [_label(rows, pts, ix, b.selected in ix) for ix in _labelled(
        rows, [*groups[tags.BENCH_ON], *groups[tags.BENCH_TIE]], picked)]
    dpg.configure_item(tags.BENCH_PLOT_X, label=f"frame time / opaque-only frame ({b.clock} "
                                                f"clock): median, 95 % interval")
    dpg.configure_item(tags.BENCH_PLOT_Y, label=f"{b.column} ({B.ERRORS[b.column][1]}, log)")
    fit = (id(b.results), b.project, b.column, b.clock)  # not on a highlight or a sort: the
    if fit != _shown["fit"]:                           # user's zoom stays
        _shown["fit"] = fit
        dpg.fit_axis_data(tags.BENCH_PLOT_X)
        dpg.fit_axis_data(tags.BENCH_PLOT_Y)
        errors = [p[3] for p in pts.values()]
        if errors:  # several labelled ticks on the log axis, whatever its span
            lo, hi = math.log10(min(errors)), math.log10(max(errors))
            pad = max(0.15 * (hi - lo), 0.1)
            dpg.set_axis_ticks(tags.BENCH_PLOT_Y, tuple(B.log_ticks(10 ** (lo - pad),
                                                                    10 ** (hi + pad))))
        else:
            dpg.reset_axis_ticks(tags.BENCH_PLOT_Y)


def _labelled(rows: list[dict], front: list[int], picked: list[int]) -> list[list[int]]:
    """The rows of each label: one per front point (same-image settings share one), and the
    highlighted row's own when its point has none."""
    labels: dict[object, list[int]] = {}
    for i in front:
        labels.setdefault(rows[i].get("point", -1 - i), []).append(i)
    if picked and not any(picked[0] in ix for ix in labels.values()):
        labels["picked"] = picked
    return list(labels.values())


def _label(rows: list[dict], pts: dict, ix: list[int], picked: bool):
    first = min(ix, key=lambda i: pts[i][0])
    return dpg.add_plot_annotation(parent=tags.BENCH_PLOT,
                                   label=" · ".join(rows[i]["setting"] for i in ix),
                                   default_value=(pts[first][0], pts[first][3]),
                                   offset=(10, -10), color=(*(PICKED if picked else FRONT), 220))


def _rows(state: AppState) -> None:
    b = state.bench
    for i in actions.bench_rows(state):
        r = b.results.rows[i]
        with dpg.table_row(parent=tags.BENCH_TABLE):
            dpg.add_selectable(label=r["setting"], span_columns=True, tag=tags.bench_row(i),
                               default_value=i == b.selected, user_data=i,
                               callback=lambda s, a, u: actions.bench_select(state, u))
            dpg.add_text(B.interval_text(r, b.clock))
            dpg.add_text("–" if r.get("frame_ms") is None else f"{r['frame_ms']:.2f}")
            for k in B.ERRORS:
                dpg.add_text(B.error_text(r, k))
            dpg.add_text(B.front_text(r), color=FRONT if r["pareto"] else OFF)


def present(state: AppState) -> None:
    """Show, update or hide the window as ``state.bench`` says."""
    b = state.bench
    if not b.open:  # (hiding is cheap; asking whether it is shown costs a whole config)
        dpg.hide_item(tags.BENCH_WINDOW)
        return
    if not dpg.is_item_shown(tags.BENCH_WINDOW):
        dpg.set_item_pos(tags.BENCH_WINDOW, (60, 40))
        dpg.show_item(tags.BENCH_WINDOW)
        dpg.focus_item(tags.BENCH_WINDOW)
    if b.path != dpg.get_value(tags.BENCH_PATH) and not dpg.is_item_active(tags.BENCH_PATH):
        dpg.set_value(tags.BENCH_PATH, b.path)
    dpg.set_value(tags.BENCH_ERROR, b.error)
    key = (id(b.results), b.project, b.column, b.clock, b.selected, b.sort)
    if key == _shown["key"]:
        return
    _shown["key"] = key
    res = b.results
    dpg.delete_item(tags.BENCH_TABLE, children_only=True, slot=1)
    dpg.configure_item(tags.BENCH_PLOT, show=res is not None)  # no empty axes
    if res is None:
        dpg.set_value(tags.BENCH_SUMMARY, "no results loaded: type a bench.json above, or "
                      "Browse...")
    else:
        dpg.set_value(tags.BENCH_SUMMARY, f"{res.path}: {len(res.rows)} rows, "
                      f"{len(res.projects)} project(s), {res.gl_renderer or 'GL'}; front and "
                      f"ties as the run decided them ({res.clock} clock, mae_ss)")
        dpg.configure_item(tags.BENCH_PROJECT, items=res.projects)
        dpg.set_value(tags.BENCH_PROJECT, b.project)
        dpg.set_value(tags.BENCH_COLUMN, b.column)
        dpg.set_value(tags.BENCH_CLOCK, b.clock)
        _rows(state)
    _series(state)

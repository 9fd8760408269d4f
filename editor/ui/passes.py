"""The pass chain panel: every pass in chain order (plugins included) with its enable switch,
whether it ran in the last frame (or why it was skipped: one line, the whole reason in its
tooltip, so rows never change height) and its time; a plot of each pass's time over the last
frames (Dear PyGui's implot); then every pass's settings, built-in and plugin alike, drawn from
its declaration (:mod:`passes.settings`) by :func:`editor.ui.fields.add`: one widget per
setting, its help text, unit and range as the tooltip, applied on Enter or when dragged."""
from __future__ import annotations

import dearpygui.dearpygui as dpg

from .. import actions
from ..state import AppState
from . import fields, tags
from .fields import to_dpg_color

_rows: dict[str, tuple[int, int, int, int]] = {}  # pass name -> (checkbox, status, tip, ms)
_widgets: dict[tuple[str, str], str] = {}         # (pass, dotted key) -> kind
_W = -90
#: characters of a skip reason shown in its row (the rest is in the tooltip)
STATUS_CHARS = 27


def key(state: AppState) -> tuple:
    return tuple(state.pass_names)


def _has_settings(name: str) -> bool:
    try:
        actions.settings_class_of(name)
    except ValueError:
        return False
    return True


def build(state: AppState) -> None:
    """(Re)build the panel for ``state.pass_names``."""
    dpg.delete_item(tags.PASS_PANEL, children_only=True)
    fields.forget("setting:")
    _rows.clear()
    _widgets.clear()
    with dpg.group(parent=tags.PASS_PANEL):
        dpg.add_text("Pass chain (in order)", color=(150, 190, 255))
        with dpg.table(tag=tags.PASS_TABLE, header_row=True, borders_innerH=True,
                       policy=dpg.mvTable_SizingStretchProp):
            dpg.add_table_column(label="on", width_fixed=True, init_width_or_weight=24)
            dpg.add_table_column(label="pass", init_width_or_weight=1.0)
            dpg.add_table_column(label="ms", width_fixed=True, init_width_or_weight=48)
            for name in state.pass_names:
                with dpg.table_row():
                    box = dpg.add_checkbox(user_data=name, callback=lambda s, a, u:
                                           actions.set_pass_enabled(state, u, a))
                    with dpg.group():
                        dpg.add_text(name)
                        status = dpg.add_text("", color=(150, 150, 150))
                        with dpg.tooltip(status):
                            tip = dpg.add_text("", wrap=300)
                    ms = dpg.add_text("")
                _rows[name] = (box, status, tip, ms)
        dpg.add_text("", tag=tags.PASS_FRAME_MS)
        _plot(state)
        dpg.add_text("", tag=tags.PASS_PROBLEMS, color=(255, 170, 90), wrap=270)
        with dpg.group(tag=tags.PASS_SETTINGS):
            for name in state.pass_names:
                if _has_settings(name):
                    dpg.add_spacer(height=6)
                    dpg.add_text(name.replace("_", " ").capitalize(), color=(150, 190, 255))
                    _settings(state, name, actions.settings_class_of(name).describe(), "")
    sync(state)


def _plot(state: AppState) -> None:
    """Each pass's time (ms) over the frames the render thread remembers."""
    # the legend below the plot: the lines get the panel's whole width
    with dpg.plot(tag=tags.PASS_PLOT, height=250, width=-1, no_menus=True,
                  no_box_select=True, no_mouse_pos=True, no_title=True):
        dpg.add_plot_legend(location=dpg.mvPlot_Location_South, outside=True)
        dpg.add_plot_axis(dpg.mvXAxis, tag=tags.PASS_PLOT_X, no_tick_labels=True)
        with dpg.plot_axis(dpg.mvYAxis, tag=tags.PASS_PLOT_Y, label="ms"):
            for name in state.pass_names:
                dpg.add_line_series([], [], label=name, tag=tags.plot_series(name))


def _settings(state: AppState, name: str, rows: list[dict], prefix: str) -> None:
    """A widget per row of a :meth:`Settings.describe`, groups indented under their name."""
    for row in rows:
        k, kind = prefix + row["key"], row["kind"]
        if k == "enabled":
            continue  # the pass table's switch
        label = row["key"].replace("_", " ")
        if kind == "group":
            with dpg.group(indent=8):
                item = dpg.add_text(label, color=(180, 180, 180))
                with dpg.tooltip(item):
                    dpg.add_text(fields.tooltip_text(row), wrap=300)
                _settings(state, name, row["fields"], k + ".")
            continue
        fields.add(state, row, tags.setting(name, k), label=label, width=_W,
                   commit=lambda v, k=k: actions.set_setting(state, name, k, v))
        _widgets[(name, k)] = kind


def _status(state: AppState, name: str) -> tuple[str, str]:
    reps = {r.name: r for r in (state.stats.passes if state.stats is not None else [])}
    r = reps.get(name)
    if r is None:
        return "not rendered yet", ""
    if not r.ran:
        reason = r.reason or ""
        if reason == "disabled on the command line":
            reason = "disabled in the editor"
        return f"skipped: {reason}", ""
    return ("ran" + (f" ({r.reason})" if r.reason else "")), f"{r.ms:.1f}"


def _one_line(text: str, n: int = STATUS_CHARS) -> str:
    return text if len(text) <= n else text[:n - 3] + "..."


def sync(state: AppState) -> None:
    """Write the state's values (and the last frame's statistics) into the widgets."""
    for name, (box, status, tip, ms) in _rows.items():
        dpg.set_value(box, actions.pass_enabled(state, name))
        text, t = _status(state, name)
        dpg.set_value(status, _one_line(text))
        dpg.set_value(tip, text)
        dpg.set_value(ms, t)
    if state.stats is not None:
        s = state.stats
        dpg.set_value(tags.PASS_FRAME_MS, f"frame {s.frame_ms:.1f} ms at {s.width}x{s.height}, "
                                          f"{s.light_model} light")
    _sync_plot(state)
    dpg.set_value(tags.PASS_PROBLEMS, "\n".join(state.pass_problems))
    values = {}
    for (name, k), kind in _widgets.items():
        if name not in values:
            values[name] = actions.pass_settings(state, name)
        value = values[name]
        for part in k.split("."):
            value = value[part]
        if kind == "rgb":
            value = to_dpg_color(value)
        elif kind == "list":
            value = ", ".join(map(str, value))
        elif kind == "choice":
            value = str(value)
        elif kind == "vector":
            value = list(value)
        if not dpg.is_item_active(tags.setting(name, k)):  # not while typed into / dragged
            dpg.set_value(tags.setting(name, k), value)
    fields.sync_errors(state)


def _sync_plot(state: AppState) -> None:
    hist = state.frame_history
    if not dpg.does_item_exist(tags.PASS_PLOT) or not hist:
        return
    xs = [float(seq) for seq, _ in hist]
    for name in state.pass_names:
        series = tags.plot_series(name)
        if dpg.does_item_exist(series):
            ys = [float(ms.get(name, 0.0)) for _, ms in hist]
            dpg.set_value(series, [xs, ys])
            dpg.configure_item(series, show=any(ys))  # a pass that never ran: no line
    dpg.fit_axis_data(tags.PASS_PLOT_X)
    dpg.fit_axis_data(tags.PASS_PLOT_Y)

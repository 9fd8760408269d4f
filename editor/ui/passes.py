"""The pass chain panel: every pass in chain order (plugins included) with its enable switch,
whether it ran in the last frame (or why it was skipped) and its time; then every pass's
settings, built-in and plugin alike, drawn from its declaration (:mod:`passes.settings`):
one widget per setting, its help text and unit as the tooltip."""
from __future__ import annotations

import dearpygui.dearpygui as dpg

from .. import actions
from ..state import AppState
from . import tags
from .inspector import rgb, to_dpg_color

_rows: dict[str, tuple[int, int, int]] = {}    # pass name -> (checkbox, status, ms)
_widgets: dict[tuple[str, str], str] = {}      # (pass, dotted key) -> kind
_W = -90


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
                        status = dpg.add_text("", color=(150, 150, 150), wrap=190)
                    ms = dpg.add_text("")
                _rows[name] = (box, status, ms)
        dpg.add_text("", tag=tags.PASS_FRAME_MS)
        dpg.add_text("", tag=tags.PASS_PROBLEMS, color=(255, 170, 90), wrap=270)
        with dpg.group(tag=tags.PASS_SETTINGS):
            for name in state.pass_names:
                if _has_settings(name):
                    dpg.add_spacer(height=6)
                    dpg.add_text(name.replace("_", " ").capitalize(), color=(150, 190, 255))
                    _settings(state, name, actions.settings_class_of(name).describe(), "")
    sync(state)


def _tooltip(item, row: dict) -> None:
    text = row.get("help", "")
    if row.get("unit"):
        text += f" ({row['unit']})"
    if "min" in row or "max" in row:
        text += f"\nrange [{row.get('min', '-inf')}, {row.get('max', 'inf')}]"
    if text:
        with dpg.tooltip(item):
            dpg.add_text(text.strip(), wrap=300)


def _settings(state: AppState, name: str, rows: list[dict], prefix: str) -> None:
    """A widget per row of a :meth:`Settings.describe`, groups indented under their name."""
    def set_(s, a, u, convert=lambda a: a):
        actions.set_setting(state, u[0], u[1], convert(a))

    for row in rows:
        k, kind = prefix + row["key"], row["kind"]
        if k == "enabled":
            continue  # the pass table's switch
        label = row["key"].replace("_", " ")
        if kind == "group":
            with dpg.group(indent=8):
                item = dpg.add_text(label, color=(180, 180, 180))
                _tooltip(item, row)
                _settings(state, name, row["fields"], k + ".")
            continue
        tag, u = tags.setting(name, k), (name, k)
        lo, hi = row.get("min"), row.get("max")
        bounds = {**({"min_value": lo} if lo is not None else {}),
                  **({"max_value": hi} if hi is not None else {})}
        if kind == "bool":
            dpg.add_checkbox(label=label, tag=tag, user_data=u, callback=set_)
        elif kind == "choice":
            dpg.add_combo([str(c) for c in row["choices"]], label=label, tag=tag, user_data=u,
                          width=_W, callback=set_)
        elif kind == "int":
            dpg.add_input_int(label=label, tag=tag, user_data=u, width=_W, on_enter=True,
                              min_clamped=lo is not None, max_clamped=hi is not None,
                              callback=set_, **bounds)
        elif kind == "float" and lo is not None and hi is not None:
            dpg.add_slider_float(label=label, tag=tag, user_data=u, width=_W, callback=set_,
                                 **bounds)
        elif kind == "float":
            dpg.add_drag_float(label=label, tag=tag, user_data=u, width=_W, speed=0.05,
                               callback=set_, **bounds)
        elif kind == "rgb":
            dpg.add_color_edit(label=label, tag=tag, user_data=u, width=_W, no_alpha=True,
                               callback=lambda s, a, u: set_(s, a, u, rgb))
        elif kind == "vector":
            n = row["length"]
            dpg.add_input_floatx(label=label, tag=tag, user_data=u, width=_W, size=n,
                                 on_enter=True, callback=lambda s, a, u, n=n:
                                 set_(s, a, u, lambda a: list(a[:n])))
        else:  # str, and list[str] typed as comma-separated text
            split = (lambda a: [t.strip() for t in a.split(",") if t.strip()]) \
                if kind == "list" else (lambda a: a)
            dpg.add_input_text(label=label, tag=tag, user_data=u, width=_W, on_enter=True,
                               callback=lambda s, a, u, split=split: set_(s, a, u, split))
        _widgets[(name, k)] = kind
        _tooltip(tag, row)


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


def sync(state: AppState) -> None:
    """Write the state's values (and the last frame's statistics) into the widgets."""
    for name, (box, status, ms) in _rows.items():
        dpg.set_value(box, actions.pass_enabled(state, name))
        text, t = _status(state, name)
        dpg.set_value(status, text)
        dpg.set_value(ms, t)
    if state.stats is not None:
        s = state.stats
        dpg.set_value(tags.PASS_FRAME_MS, f"frame {s.frame_ms:.1f} ms at {s.width}x{s.height}")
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
        dpg.set_value(tags.setting(name, k), value)

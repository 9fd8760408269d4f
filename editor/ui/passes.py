"""The pass chain panel: every pass in chain order (plugins included) with its enable switch,
whether it ran in the last frame (or why it was skipped) and its time; then the effects'
settings (transparency sort mode, reflection and shadow stencil clipping, shadow colour and
alpha, the stitching offset) and each plugin's settings, drawn from its ``settings_schema``.
"""
from __future__ import annotations

import dearpygui.dearpygui as dpg

from .. import actions
from ..scene import SORT_MODES
from ..state import AppState
from . import tags
from .inspector import rgb, to_dpg_color

_rows: dict[str, tuple[int, int, int]] = {}    # pass name -> (checkbox, status, ms)
_plugin_items: dict[tuple[str, str], tuple[int, str]] = {}  # (pass, key) -> (item, kind)


def key(state: AppState) -> tuple:
    return tuple(state.pass_names)


def build(state: AppState) -> None:
    """(Re)build the panel for ``state.pass_names``."""
    dpg.delete_item(tags.PASS_PANEL, children_only=True)
    _rows.clear()
    _plugin_items.clear()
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

        dpg.add_spacer(height=6)
        dpg.add_text("Transparency", color=(150, 190, 255))
        dpg.add_combo(SORT_MODES, label="sort", tag=tags.SORT_MODE, width=-60,
                      callback=lambda s, a: actions.set_sort(state, a))
        dpg.add_text("Reflection", color=(150, 190, 255))
        dpg.add_checkbox(label="stencil clip to the mirror", tag=tags.REFLECTION_STENCIL,
                         callback=lambda s, a: actions.set_stencil_clip(state, "reflection", a))
        dpg.add_text("Shadow", color=(150, 190, 255))
        dpg.add_checkbox(label="stencil clip to the receiver", tag=tags.SHADOW_STENCIL,
                         callback=lambda s, a: actions.set_stencil_clip(state, "shadow", a))
        dpg.add_color_edit(label="color", tag=tags.SHADOW_COLOR, no_alpha=True, width=-60,
                           callback=lambda s, a: actions.set_shadow_color(state, rgb(a)))
        dpg.add_slider_float(label="alpha", tag=tags.SHADOW_ALPHA, min_value=0.0,
                             max_value=1.0, width=-60,
                             callback=lambda s, a: actions.set_shadow_alpha(state, a))
        dpg.add_checkbox(label="stitching offset (polygon offset)", tag=tags.STITCH_ENABLED,
                         callback=lambda s, a: actions.set_stitching(state, enabled=a))
        dpg.add_drag_float(label="factor", tag=tags.STITCH_FACTOR, speed=0.05, width=-60,
                           callback=lambda s, a: actions.set_stitching(state, factor=a))
        dpg.add_drag_float(label="units", tag=tags.STITCH_UNITS, speed=0.05, width=-60,
                           callback=lambda s, a: actions.set_stitching(state, units=a))
        with dpg.group(tag=tags.PLUGIN_SETTINGS):
            for name in state.pass_names:
                if name in actions.plugin_registry():
                    _plugin(state, name)
    sync(state)


def _plugin(state: AppState, name: str) -> None:
    dpg.add_text(f"Plugin: {name}", color=(150, 190, 255))
    for field in actions.plugin_registry().settings_for_editor(name):
        k, kind = field["key"], field["kind"]
        cb = (lambda s, a, u: actions.set_plugin_setting(state, u[0], u[1], a))
        u = (name, k)
        lo, hi = field.get("min"), field.get("max")
        if kind == "bool":
            item = dpg.add_checkbox(label=k, user_data=u, callback=cb)
        elif kind == "int":
            item = dpg.add_input_int(label=k, user_data=u, callback=cb, on_enter=True,
                                     width=-90)
        elif kind == "float":
            item = dpg.add_drag_float(label=k, user_data=u, callback=cb, speed=0.01, width=-90,
                                      **({"min_value": lo} if lo is not None else {}),
                                      **({"max_value": hi} if hi is not None else {}))
        elif kind == "choice":
            item = dpg.add_combo([str(c) for c in field["choices"]], label=k, user_data=u,
                                 callback=cb, width=-90)
        elif kind == "rgb":
            item = dpg.add_color_edit(label=k, no_alpha=True, user_data=u, width=-90,
                                      callback=lambda s, a, u: actions.set_plugin_setting(
                                          state, u[0], u[1], list(rgb(a))))
        elif kind == "vector":
            n = field["length"]
            item = dpg.add_input_floatx(label=k, size=n, user_data=(name, k, n), on_enter=True,
                                        width=-90, callback=lambda s, a, u:
                                        actions.set_plugin_setting(state, u[0], u[1],
                                                                   list(a[:u[2]])))
        else:  # str and list[str]: edited as text
            item = dpg.add_input_text(label=k, user_data=(name, k, kind), on_enter=True,
                                      width=-90, callback=lambda s, a, u:
                                      actions.set_plugin_text(state, u[0], u[1], u[2], a))
        _plugin_items[(name, k)] = (item, kind)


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
    p = state.project.passes
    dpg.set_value(tags.SORT_MODE, p.transparent.sort)
    dpg.set_value(tags.REFLECTION_STENCIL, p.reflection.stencil_clip)
    dpg.set_value(tags.SHADOW_STENCIL, p.shadow.stencil_clip)
    dpg.set_value(tags.SHADOW_COLOR, to_dpg_color(p.shadow.color))
    dpg.set_value(tags.SHADOW_ALPHA, p.shadow.alpha)
    so = p.shadow.stitching_offset
    dpg.set_value(tags.STITCH_ENABLED, so.enabled)
    dpg.set_value(tags.STITCH_FACTOR, so.factor)
    dpg.set_value(tags.STITCH_UNITS, so.units)
    for (name, k), (item, kind) in _plugin_items.items():
        value = actions.plugin_settings(state, name)[k]
        if kind == "rgb":
            value = to_dpg_color(value)
        elif kind == "list":
            value = ", ".join(map(str, value))
        elif kind == "choice":
            value = str(value)
        dpg.set_value(item, value)

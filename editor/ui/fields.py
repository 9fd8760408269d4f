"""Editable fields, one way for the inspector and the pass panel alike: a widget from a
description row, its tooltip, its inline error, and when its value reaches the model.

A row is a dict in the shape of :meth:`passes.settings.Settings.describe`: ``kind`` (``bool``,
``choice``, ``int``, ``float``, ``vector``, ``rgb``, ``str``, ``list``), ``help``, ``unit``,
``min`` / ``max`` (inclusive bounds; ``range`` overrides how the bounds are said), ``length``
(vectors), ``choices``, and for the inspector ``speed`` (drag speed per pixel), ``format`` and
``widget`` ("input": typed only, no dragging). The inspector's rows are :data:`INSPECTOR`,
derived from the model's declarations (:mod:`editor.declared`).

When a value is applied:

- dragging (the left mouse button is down: a drag, a slider, a colour picker, a +/- button)
  applies every change live, as one undo step for the whole drag (:func:`actions.edit_field`
  with ``gesture``; the mouse release seals it);
- typing (Ctrl+click or double-click on a number, or any text field) applies nothing until
  Enter or leaving the field (Dear PyGui's "deactivated after edit"), then applies the value
  once, as one undo step;
- switches, choices and combo boxes apply at once, one step each.

A refused value never opens a dialog: its reason is shown in red under the field
(``state.field_errors``), saying what was typed (:mod:`.typed`: ``'abc' is not a number``,
``radius must be > 0, got -1``), and the field shows the model's value again; the next value
accepted anywhere, or an undo, clears it. Escape while typing gives the old value back and
changes nothing else (the selection stays).
"""
from __future__ import annotations

from typing import Any, Callable

import dearpygui.dearpygui as dpg
import numpy as np

from .. import actions
from ..scene import (PRIMITIVES, CameraSpec, LightSpec, MaterialSpec, ObjectSpec, Project,
                     TransformSpec)
from ..state import AppState
from . import tags
from . import typed as typed_keys

__all__ = ["INSPECTOR", "tooltip_text", "add", "changed", "committed", "sync_errors",
           "to_dpg_color", "from_dpg_color", "forget", "active_tags"]

ERROR_COLOR = (255, 110, 100)
_LENGTH = "scene units"


def _declared() -> dict[str, dict[str, Any]]:
    """The rows of the model's declared fields (:meth:`editor.declared.Model.rows`), keyed as
    the inspector's tags: an object's own, transform and material fields bare, a primitive's
    parameters ``mesh.KEY``, a light's ``light.KEY``, the camera's ``camera.KEY``, the scene's
    bare."""
    rows = [*ObjectSpec.rows(), *TransformSpec.rows(), *MaterialSpec.rows(),
            *LightSpec.rows("light."), *CameraSpec.rows("camera."), *Project.rows()]
    rows += [p.decl.row(f"mesh.{k}", k) for table in PRIMITIVES.values() for k, p in table.items()]
    return {row["key"]: row for row in rows}


#: Every inspector field, by key: the declared ones, and views the model computes (a mirror's
#: or a receiver's plane, a light's kind and the xyz of its position).
INSPECTOR: dict[str, dict[str, Any]] = {
    **_declared(),
    "mirror.point": {"kind": "vector", "length": 3, "unit": _LENGTH, "widget": "input",
                     "format": "%.4f", "help": "P, a point of the mirror's plane: the centre of "
                     "the mesh's bounding box on it; typing one moves the mirror"},
    "mirror.normal": {"kind": "vector", "length": 3, "widget": "input", "format": "%.4f",
                      "range": "not zero (need not be unit length)",
                      "help": "V, the side the mirror reflects on; typing one turns the mirror "
                              "about P by the smallest rotation"},
    "receiver.normal": {"kind": "vector", "length": 3, "widget": "input", "format": "%.4f",
                        "range": "not zero", "help": "N of the receiver's plane N·x + d = 0 "
                        "(the side that receives); typing one turns the receiver"},
    "receiver.d": {"kind": "float", "unit": _LENGTH, "widget": "input", "format": "%.4f",
                   "help": "d of the receiver's plane N·x + d = 0; typing one slides it along N"},
    "light.type": {"kind": "choice", "choices": ["point", "directional"],
                   "help": "a point light at a position (w = 1), or a directional light from a "
                           "direction, like the sun (w = 0)"},
    "light.position": {"kind": "vector", "length": 3, "unit": _LENGTH, "speed": 0.05,
                       "help": "a point light's position; a directional light's direction "
                               "towards the light (not zero)"},
}


def tooltip_text(row: dict) -> str:
    """What the field is, its unit and its range, one line each."""
    lines = [row.get("help", "")]
    if row.get("unit"):
        lines[0] += f" ({row['unit']})"
    if row.get("range"):
        lines.append(f"range: {row['range']}")
    elif row.get("kind") == "choice":
        lines.append("one of: " + ", ".join(map(str, row.get("choices", ()))))
    elif "min" in row or "max" in row:
        lines.append(f"range: [{row.get('min', '-inf')}, {row.get('max', 'inf')}]")
    return "\n".join(x for x in lines if x).strip()


def to_dpg_color(rgb) -> list[float]:
    return [float(c) * 255.0 for c in rgb] + [255.0]


def from_dpg_color(app_data) -> tuple[float, float, float]:
    """The RGB of a colour widget's value (floats in [0, 1], float32 inside Dear PyGui: the
    shortest decimal that float32 rounds to, so 204/255 reads 0.8, not 0.800000011920929)."""
    return tuple(float(np.format_float_positional(np.float32(c), unique=True, trim="0"))
                 for c in app_data[:3])


#: tag -> (the state, commit, widget value -> action value); errors are keyed by the tag
_fields: dict[str, tuple[AppState, Callable[[Any], Any], Callable[[Any], Any]]] = {}
#: number fields' kind (what was typed into them is checked: :mod:`.typed`)
_numbers: dict[str, str] = {}
#: colour fields' last value from their callback: ``get_value`` of a colour edit reads
#: 0..255 with float32 noise (0.3 reads 76.498), the callback hands the [0, 1] floats
_last_color: dict[str, Any] = {}


def active_tags() -> list[str]:
    """The tags of every field that exists (for "is one being typed into?")."""
    return list(_fields)


def forget(prefix: str, state: AppState | None = None) -> None:
    """Drop the fields whose tags start with ``prefix`` (their panel is being rebuilt), and
    their errors in ``state`` (they were about values of what the panel showed before)."""
    for tag in [t for t in _fields if t.startswith(prefix)]:
        del _fields[tag]
        _last_color.pop(tag, None)
        _numbers.pop(tag, None)
    if state is not None:
        for tag in [t for t in state.field_errors if t.startswith(prefix)]:
            del state.field_errors[tag]


def _handlers() -> str:
    if not dpg.does_item_exist(tags.FIELD_HANDLERS):
        with dpg.item_handler_registry(tag=tags.FIELD_HANDLERS):
            dpg.add_item_activated_handler(callback=lambda s, a: typed_keys.start(_tag(a)))
            dpg.add_item_deactivated_after_edit_handler(callback=lambda s, a: committed(a))
            dpg.add_item_deactivated_handler(callback=lambda s, a: left(a))
    return tags.FIELD_HANDLERS


def _convert(row: dict):
    kind = row["kind"]
    if kind == "vector":
        n = row["length"]
        return lambda a: [float(x) for x in a[:n]]
    if kind == "rgb":
        return from_dpg_color
    if kind == "list":
        return lambda a: [t.strip() for t in a.split(",") if t.strip()]
    return lambda a: a


def add(state: AppState, row: dict, tag: str, commit: Callable[[Any], Any], *,
        label: str, width: int = -1) -> None:
    """The widget for ``row`` (tag ``tag``), applying its value through ``commit(value)`` as
    the module docstring says, with a tooltip and an error line under it."""
    kind, typed = row["kind"], row.get("widget") == "input"
    live = dict(callback=lambda s, a: changed(s, a))
    now = dict(callback=lambda s, a: committed(s, a))
    lo, hi = row.get("min"), row.get("max")
    bounds = {**({"min_value": lo} if lo is not None else {}),
              **({"max_value": hi} if hi is not None else {})}
    fmt = {"format": row["format"]} if "format" in row else {}
    common = dict(label=label, tag=tag, width=width)
    if kind == "bool":
        dpg.add_checkbox(label=label, tag=tag, **now)
    elif kind == "choice":
        if len(row["choices"]) <= 2:
            dpg.add_radio_button([str(c) for c in row["choices"]], tag=tag, horizontal=True,
                                 **now)
        else:
            dpg.add_combo([str(c) for c in row["choices"]], **common, **now)
    elif kind == "int":
        dpg.add_input_int(**common, **live)
    elif kind == "float" and typed:
        dpg.add_input_double(**common, step=0, **fmt, **live)
    elif kind == "float" and lo is not None and hi is not None:
        dpg.add_slider_double(**common, **bounds, **fmt, **live)
    elif kind == "float":
        dpg.add_drag_double(**common, speed=row.get("speed", 0.05), **bounds, **fmt, **live)
    elif kind == "vector" and typed:
        dpg.add_input_doublex(**common, size=row["length"], **fmt, **live)
    elif kind == "vector":
        dpg.add_drag_doublex(**common, size=row["length"], speed=row.get("speed", 0.01),
                             **bounds, **fmt, **live)
    elif kind == "rgb":
        dpg.add_color_edit(**common, no_alpha=True, **live)
    else:  # str, and list[str] typed as comma-separated text
        dpg.add_input_text(**common, on_enter=True, **now)
    dpg.bind_item_handler_registry(tag, _handlers())
    text = tooltip_text(row)
    if text:
        with dpg.tooltip(tag):
            dpg.add_text(text, wrap=300)
    dpg.add_text("", tag=tags.field_error(tag), color=ERROR_COLOR, wrap=260, show=False)
    _fields[tag] = (state, commit, _convert(row))
    if kind in ("float", "int", "vector"):
        _numbers[tag] = kind


def _tag(item) -> str:
    return (dpg.get_item_alias(item) or item) if isinstance(item, int) else item


def _is_color(tag: str) -> bool:
    return dpg.get_item_type(tag).endswith("ColorEdit")


def changed(tag, value) -> bool:
    """A widget's value changed: applied live while the left mouse button is down (a drag),
    else (typing) left for :func:`committed`."""
    tag = _tag(tag)
    if tag not in _fields:
        return False
    if _is_color(tag):
        _last_color[tag] = value
    if not dpg.is_mouse_button_down(dpg.mvMouseButton_Left):
        return False
    state, commit, convert = _fields[tag]
    return actions.edit_field(state, tag, lambda: commit(convert(value)), gesture=True)


def committed(tag, value=None) -> bool:
    """Apply the field's value (``value``, or the widget's own): Enter, leaving the field, or a
    click on a switch."""
    tag = _tag(tag)
    if tag not in _fields:
        return False
    state, commit, convert = _fields[tag]
    if value is None:
        value = _last_color.pop(tag, None) if _is_color(tag) else dpg.get_value(tag)
        if value is None:  # a colour edit left without a change
            return False
    kind = _numbers.get(tag)
    if kind is not None:
        if typed_keys.cancelled(tag):  # Escape: the old value stays
            return False
        if _refuse_typed(state, tag):
            return False
        value = typed_keys.value(tag, kind, value)
    done = actions.edit_field(state, tag, lambda: commit(convert(value)))
    if kind is not None:
        if tag in state.field_errors:
            state.field_errors[tag] = typed_keys.explain(tag, state.field_errors[tag])
        typed_keys.forget(tag)
    return done


def _refuse_typed(state: AppState, tag: str) -> bool:
    """Say so when what was typed into number field ``tag`` is no number."""
    why = typed_keys.problem(tag)
    if why is None:
        return False
    state.field_errors[tag] = why
    state.changed()
    return True


def left(tag) -> None:
    """A field lost the keyboard: a number field typed into with no number in it (which the
    widget dropped, so nothing was edited) still says what was wrong."""
    tag = _tag(tag)
    if tag in _numbers and not typed_keys.cancelled(tag):
        _refuse_typed(_fields[tag][0], tag)


def sync_errors(state: AppState) -> None:
    """Show each field's refusal (``state.field_errors``, by tag) under it."""
    for tag in _fields:
        err = tags.field_error(tag)
        if dpg.does_item_exist(err):
            msg = state.field_errors.get(tag, "")
            dpg.set_value(err, msg)
            dpg.configure_item(err, show=bool(msg))

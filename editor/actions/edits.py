"""The edit protocol every action follows: check the value as the project file would
(:mod:`passes.validate`), record an undo step, change the model, bump ``state.version``, and
say what was done on the status line.

An edit that changes nothing records nothing. Inside a gesture (:func:`begin_gesture` ...
:func:`seal`: a mouse drag) consecutive edits with the same ``merge`` key are one undo step;
outside one every edit is a step of its own. A bad value raises ValueError (TypeError for the
wrong kind of value) reading ``what reason``, e.g. ``alpha must be in [0, 1], got 1.5`` or
``scale[0] must be > 0, got 0``.

Values computed by matrix math are :func:`tidy`'d before they reach the model, so a project
file holds ``0`` and ``1.5`` where a person would write them, not ``-1.04e-16`` or
``1.4999999999999998``.
"""
from __future__ import annotations

import re
from typing import Any, Callable

import numpy as np

from planefx.passes.validate import At, InputError, WrongKind

from ..scene import LightSpec, ObjectSpec, Project
from ..state import AppState, Selection, Snapshot

__all__ = ["say", "checked", "declared", "vec", "num", "flag", "name_of", "tidy", "tidy_vec", "to_precision",
           "record",
           "set_attr", "object_named", "light_named", "unique_name", "begin_gesture", "seal",
           "cancel_gesture", "edit_field", "undo", "redo", "select"]


# --- checking input -------------------------------------------------------------------------

def checked(value, what: str, check: Callable[[At], Any]) -> Any:
    """``check`` run on ``value`` (named ``what``) as the loader runs it on a file's value."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    try:
        return check(At(None, what, value))
    except WrongKind as e:
        raise TypeError(f"{e.json_path} {e.reason}") from None
    except InputError as e:
        raise ValueError(f"{e.json_path} {e.reason}") from None


def declared(model, key: str, value, what: str | None = None) -> Any:
    """``value`` for the declared field ``key`` of ``model`` (an :class:`editor.declared.Model`
    class; named ``what``, default ``key``), checked as the loader checks it."""
    if key not in model.declared():
        raise ValueError(f"unknown field {key!r} (known: {', '.join(model.declared())})")
    return checked(value, what or key, model.declared()[key].check)


def vec(value, n: int, what: str, check: Callable[[At], Any] | None = None) -> tuple:
    """``n`` numbers (each checked by ``check``, default: any finite number)."""
    return checked(value, what, lambda a: a.vector(n, check))


def num(value, what: str, **bounds) -> float:
    """A finite number within ``bounds`` (``ge``, ``gt``, ``le``, ``lt``)."""
    return checked(value, what, lambda a: a.number(**bounds))


def flag(value, what: str) -> bool:
    return checked(value, what, At.boolean)


def name_of(value) -> str:
    """A name: a non-empty string, stripped."""
    return checked(value, "a name", At.string).strip()


def tidy(x: float, scale: float = 1.0, digits: int = 12) -> float:
    """``x`` rounded to ``digits`` significant digits of ``scale`` (the size of the quantity:
    a scene's extent, 1 for unit vectors): a value within ``scale``·10^-digits of zero becomes
    0.0, and float noise such as ``1.4999999999999998`` becomes ``1.5``. Never -0.0."""
    x, scale = float(x), abs(float(scale)) or 1.0
    places = digits - 1 - int(np.floor(np.log10(scale)))
    return round(x, places) + 0.0


def tidy_vec(v, scale: float = 1.0, digits: int = 12) -> tuple[float, ...]:
    """:func:`tidy` of each component."""
    return tuple(tidy(x, scale, digits) for x in v)


def to_precision(v, precision: float) -> tuple[float, ...]:
    """Each component of ``v`` rounded to the decimal place of ``precision`` (0.003: to
    thousandths): for values a mouse drag produced, kept finer than the drag can tell."""
    places = max(0, -int(np.floor(np.log10(max(float(precision), 1e-12)))))
    return tuple(round(float(x), places) + 0.0 for x in v)


def say(value) -> str:
    """A value as the status line says it: ``on`` / ``off``, ``0.3``, ``depth peel``,
    ``(0.1, 0, 0.2)``."""
    if isinstance(value, bool):
        return "on" if value else "off"
    if isinstance(value, str):
        return value.replace("_", " ")
    if isinstance(value, (list, tuple)):
        return "(" + ", ".join(say(x) for x in value) + ")"
    return f"{value:g}" if isinstance(value, float) else str(value)


# --- the edit protocol ----------------------------------------------------------------------

def record(state: AppState, label: str, merge=None) -> None:
    """Remember the state before an edit (joins the open gesture's step of the same ``merge``
    key) and put ``label`` on the status line; a refusal shown next to a field is old news
    then (it is cleared)."""
    state.history.record(label, state.project, state.selection,
                         frozenset(state.disabled_passes), merge)
    state.field_errors.clear()
    state.status = label


def set_attr(state: AppState, target, attr: str, value, label: str, merge=None) -> bool:
    """Set ``target.attr = value`` as an undoable edit; False (and nothing recorded) when it
    already has that value."""
    if getattr(target, attr) == value:
        return False
    record(state, label, merge)
    setattr(target, attr, value)
    state.changed()
    return True


def object_named(state: AppState, name: str) -> ObjectSpec:
    try:
        return state.project.object(name)
    except KeyError:
        raise ValueError(f"no object named {name!r}") from None


def light_named(state: AppState, name: str) -> LightSpec:
    for li in state.project.lights:
        if li.name == name:
            return li
    raise ValueError(f"no light named {name!r}")


def _taken(project: Project) -> set[str]:
    return {o.name for o in project.objects} | {li.name for li in project.lights}


def unique_name(project: Project, base: str) -> str:
    """``base`` if no object or light has that name, else ``base.001``, ``base.002``..."""
    taken = _taken(project)
    base = re.sub(r"\.\d{3}$", "", base) or "object"
    if base not in taken:
        return base
    i = 1
    while f"{base}.{i:03d}" in taken:
        i += 1
    return f"{base}.{i:03d}"


def begin_gesture(state: AppState) -> None:
    """A mouse drag starts: its edits (of one ``merge`` key) make one undo step."""
    state.history.begin()


def seal(state: AppState) -> None:
    """End the current gesture (mouse released): the next edit is a new undo step."""
    state.history.seal()


def cancel_gesture(state: AppState) -> bool:
    """Undo what the open gesture did (Escape or a right click during a G/R/S move) without
    leaving a redo step; False when it had changed nothing."""
    snap = state.history.cancel()
    if snap is None:
        return False
    _restore(state, snap)
    state.status = f"cancelled {snap.label}"
    return True


def edit_field(state: AppState, key: str, edit: Callable[[], Any], *,
               gesture: bool = False) -> bool:
    """Run ``edit()`` (an action) for the inspector field ``key``. A refused value (ValueError,
    TypeError) does not raise: its reason becomes ``state.field_errors[key]``, shown next to the
    field; an accepted one clears it. ``gesture``: a live change during a mouse drag (opens the
    gesture if none is open, so the drag is one undo step); otherwise a committed value (Enter,
    or leaving the field), which also ends any gesture. Returns whether the project changed."""
    if gesture and not state.history.gesture:
        state.history.begin()
    try:
        changed = bool(edit())
    except (ValueError, TypeError) as e:
        state.field_errors[key] = str(e)
        state.changed()
        return False
    finally:
        if not gesture:
            state.history.seal()
    if state.field_errors.pop(key, None) is not None:
        state.changed()
    return changed


def _restore(state: AppState, snap: Snapshot) -> None:
    path = state.project.path
    state.field_errors.clear()
    state.project = snap.project
    state.project.path = path
    state.selection = snap.selection
    state.disabled_passes = set(snap.disabled)
    state.history.seal()
    state.changed()


def _current(state: AppState, label: str) -> Snapshot:
    return Snapshot(label, state.project, state.selection, frozenset(state.disabled_passes))


def _step(state: AppState, source: list, target: list, verb: str) -> bool:
    """Restore the newest snapshot of ``source``, keeping the current state on ``target``
    (undo: undo → redo; redo: the other way); False when ``source`` is empty."""
    if not source:
        return False
    snap = source.pop()
    target.append(_current(state, snap.label))
    _restore(state, snap)
    state.status = f"{verb} {snap.label}"
    return True


def undo(state: AppState) -> bool:
    """Go back one edit (or gesture); False when there is nothing to undo."""
    return _step(state, state.history.undo, state.history.redo, "undid")


def redo(state: AppState) -> bool:
    """Redo the last undone edit; False when there is nothing to redo."""
    return _step(state, state.history.redo, state.history.undo, "redid")


def select(state: AppState, kind: str | None, name: str | None = None, *,
           add: bool = False) -> None:
    """Select an object or light by name, the camera (``kind`` "camera"), or nothing.

    ``add`` (Shift+click) toggles an object in a selection of objects: an unselected one joins
    it and becomes the active one, a selected one leaves it."""
    if kind == "object":
        object_named(state, name)
    elif kind == "light":
        light_named(state, name)
    elif kind == "camera":
        name = None
    elif kind is not None:
        raise ValueError(f"cannot select a {kind!r}; expected object, light or camera")
    cur = state.selection
    if add and kind == "object" and cur.kind == "object":
        names = [n for n in cur.objects if n != name]
        if name not in cur.objects:
            names.insert(0, name)
        sel = Selection("object", names[0], tuple(names[1:])) if names else Selection()
    else:
        sel = Selection(kind, name if kind else None)
    if sel != state.selection:
        if (sel.kind, sel.name) != (cur.kind, cur.name):
            state.field_errors.clear()
        state.selection = sel
        state.changed()

"""The edit protocol every action follows: check the value as the project file would
(:mod:`passes.validate`), record an undo step, change the model, bump ``state.version``.

An edit that changes nothing records nothing. Consecutive edits with the same ``merge`` key
(a slider drag, an orbit) are one undo step until :func:`seal`. A bad value raises
ValueError (TypeError for the wrong kind of value) reading ``what reason``, e.g.
``alpha must be in [0, 1], got 1.5`` or ``scale[0] must be > 0, got 0``.
"""
from __future__ import annotations

import re
from typing import Any, Callable

import numpy as np

from planefx.passes.validate import At, InputError, WrongKind

from ..scene import LightSpec, ObjectSpec, Project
from ..state import AppState, Selection, Snapshot

__all__ = ["checked", "vec", "num", "color", "flag", "name_of", "record", "set_attr",
           "object_named", "light_named", "unique_name", "seal", "undo", "redo", "select"]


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


def vec(value, n: int, what: str, check: Callable[[At], Any] | None = None) -> tuple:
    """``n`` numbers (each checked by ``check``, default: any finite number)."""
    return checked(value, what, lambda a: a.vector(n, check))


def num(value, what: str, **bounds) -> float:
    """A finite number within ``bounds`` (``ge``, ``gt``, ``le``, ``lt``)."""
    return checked(value, what, lambda a: a.number(**bounds))


def color(value, what: str = "color") -> tuple[float, float, float]:
    return checked(value, what, At.color)


def flag(value, what: str) -> bool:
    return checked(value, what, At.boolean)


def name_of(value) -> str:
    """A name: a non-empty string, stripped."""
    return checked(value, "a name", At.string).strip()


# --- the edit protocol ----------------------------------------------------------------------

def record(state: AppState, label: str, merge=None) -> None:
    """Remember the state before an edit (joins an open gesture of the same ``merge`` key)."""
    state.history.record(label, state.project, state.selection,
                         frozenset(state.disabled_passes), merge)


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


def seal(state: AppState) -> None:
    """End the current gesture (mouse released): the next edit is a new undo step."""
    state.history.seal()


def _restore(state: AppState, snap: Snapshot) -> None:
    path = state.project.path
    state.project = snap.project
    state.project.path = path
    state.selection = snap.selection
    state.disabled_passes = set(snap.disabled)
    state.history.seal()
    state.changed()


def _current(state: AppState, label: str) -> Snapshot:
    return Snapshot(label, state.project, state.selection, frozenset(state.disabled_passes))


def undo(state: AppState) -> bool:
    """Go back one edit (or gesture); False when there is nothing to undo."""
    if not state.history.undo:
        return False
    snap = state.history.undo.pop()
    state.history.redo.append(_current(state, snap.label))
    _restore(state, snap)
    state.status = f"undid {snap.label}"
    return True


def redo(state: AppState) -> bool:
    """Redo the last undone edit; False when there is nothing to redo."""
    if not state.history.redo:
        return False
    snap = state.history.redo.pop()
    state.history.undo.append(_current(state, snap.label))
    _restore(state, snap)
    state.status = f"redid {snap.label}"
    return True


def select(state: AppState, kind: str | None, name: str | None = None) -> None:
    """Select an object or light by name, the camera (``kind`` "camera"), or nothing."""
    if kind == "object":
        object_named(state, name)
    elif kind == "light":
        light_named(state, name)
    elif kind == "camera":
        name = None
    elif kind is not None:
        raise ValueError(f"cannot select a {kind!r}; expected object, light or camera")
    sel = Selection(kind, name if kind else None)
    if sel != state.selection:
        state.selection = sel
        state.changed()

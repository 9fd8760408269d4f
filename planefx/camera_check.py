"""The camera of an in-memory project checked alone, as the loader checks it (the same
errors), for :class:`planefx.Renderer` when only the camera changed since the last render;
a camera whose eye and target alone moved from the last one checked costs only the checks
those can change."""
from __future__ import annotations

import dataclasses

from planefx.editor.declared import Model
from planefx.editor.project import (CameraSpec, Project, ProjectError, camera_json,
                                    parse_camera, view_rule_problem)
from planefx.passes.validate import At, InputError


def checked_camera(project: Project, name: str, last=None) -> CameraSpec:
    """``project.camera`` checked as :func:`check_project` checks it (the same errors: its
    types, its JSON form's fields, the rules across them), alone: for a project whose other
    parts were checked before. A :class:`CameraSpec` as the loader makes it. ``last``: a
    camera this made before, or None; a camera moved from it (:func:`_moved`) costs only the
    checks its move can change. Errors name ``name`` as the file."""
    moved = None if last is None else _moved(project.camera, last, name)
    if moved is not None:
        return moved
    from planefx.editor.inmemory import check_parts, document
    try:
        check_parts(project)
        data = document({"camera": camera_json(project.camera)})
        return parse_camera(At(name, "$", data).at("camera", data["camera"]))
    except InputError as e:
        raise ProjectError.of(e, name) from None


def _moved(cam, last, name: str):
    """``cam`` checked, when it differs from the checked camera ``last`` only in ``eye`` and
    ``target``, each 3 plain numbers (a script's orbit): those two fields and the rules across
    fields they can break checked (the others passed before, the same values of the same
    types: :func:`editor.project.view_rule_problem`); None otherwise, or when a check fails
    (the whole check then says why, as it would). The camera made keeps ``cam``'s own values
    where they cannot change (numbers, tuples of numbers): the same objects the next call
    compares at the cost of their identity."""
    if type(cam) is not CameraSpec:
        return None
    now, before = cam.__dict__, last.__dict__
    values = {}
    for attr in _FIELDS:  # in their order
        v = now[attr]
        if attr in _MOVING:
            v = _vector(v, attr)
            if v is None:
                return None
        elif v is not before[attr]:
            if not _same(v, before[attr]):
                return None
            if not _immutable(v):
                v = before[attr]  # checked before: a copy the caller cannot change
        values[attr] = v
    out = object.__new__(CameraSpec)  # dataclasses.replace(last, ...) without __init__
    out.__dict__.update(values)
    if _RULES:
        try:
            out.rules(At(name, "$", None).at("camera", None))
        except InputError:
            return None
    # far, near and the projection passed before, unchanged
    return out if view_rule_problem(out) is None else None


def _vector(v, attr: str) -> tuple | None:
    """``v`` as the check of field ``attr`` (``eye`` or ``target``) gives it, when it is 3
    plain numbers within its bounds; else None. 3 floats within ``max_abs`` are taken as they
    are (the check would give an equal tuple of the same floats)."""
    kind = type(v)
    if kind is tuple and tuple(map(type, v)) == _FLOAT3 and all(map(_BOUND[attr], map(abs, v))):
        return v  # NaN and infinities fail the bound
    if kind is not tuple and kind is not list:
        return None
    return CameraSpec.declared()[attr].plain_vector(list(v))  # 3 plain numbers within bounds


def _immutable(v) -> bool:
    """A number or a tuple of plain numbers: a value no one can change in place."""
    kind = type(v)
    return kind in _PLAIN or kind is tuple and _PLAIN.issuperset(map(type, v))


_MOVING = ("eye", "target")
#: a camera's fields, and the types of a plain vector's numbers
_FIELDS = tuple(f.name for f in dataclasses.fields(CameraSpec))
_PLAIN = frozenset((float, int))
_FLOAT3 = (float, float, float)


def _bound(attr: str):
    """``max_abs.__ge__`` of field ``attr``'s check when that (and 3 numbers) is all it
    asks of a vector of floats; else a test no number passes."""
    d = CameraSpec.declared()[attr]
    plain = (d.kind == "vector" and d.length == 3 and d.item != "int" and d.max_abs is not None
             and d.gt is None and d.ge is None and d.lt is None and d.le is None)
    return float(d.max_abs).__ge__ if plain else (lambda x: False)


_BOUND = {attr: _bound(attr) for attr in _MOVING}
#: does the camera check rules of its own (beyond the loader's, which a move cannot break)?
_RULES = CameraSpec.rules is not Model.rules


def _same(a, b) -> bool:
    """Equal values of the same types (tuples and lists item by item)."""
    kind = type(a)
    if kind is not type(b):
        return False
    if kind is tuple or kind is list:
        types = tuple(map(type, a))
        if types == tuple(map(type, b)) and _PLAIN.issuperset(types):
            return a == b  # plain numbers of the same types, in order
        return len(a) == len(b) and all(map(_same, a, b))
    return a == b

"""The camera of an in-memory project checked alone, as the loader checks it (the same
errors), for :class:`planefx.Renderer` when only the camera changed since the last render;
a camera whose eye and target alone moved from the last one checked costs only the checks
those can change."""
from __future__ import annotations

import dataclasses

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
    (the whole check then says why, as it would)."""
    if type(cam) is not CameraSpec:
        return None
    now, before = cam.__dict__, last.__dict__
    for attr in _FIXED:
        if not _same(now[attr], before[attr]):
            return None
    declared = CameraSpec.declared()
    values = {attr: before[attr] for attr in _FIELDS}  # in their order
    for attr in _MOVING:
        v = now[attr]
        if type(v) is not tuple and type(v) is not list:
            return None
        v = declared[attr].plain_vector(list(v))  # 3 plain numbers within the bounds
        if v is None:
            return None
        values[attr] = v
    out = object.__new__(CameraSpec)  # dataclasses.replace(last, ...) without __init__
    out.__dict__.update(values)
    try:
        out.rules(At(name, "$", None).at("camera", None))
    except InputError:
        return None
    # far, near and the projection passed before, unchanged
    return out if view_rule_problem(out) is None else None


_MOVING = ("eye", "target")
#: a camera's fields, those a moved camera keeps, and the types of a plain vector's numbers
_FIELDS = tuple(f.name for f in dataclasses.fields(CameraSpec))
_FIXED = tuple(f for f in _FIELDS if f not in _MOVING)
_PLAIN = frozenset((float, int))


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

"""What an in-memory project needs before it is checked as a file would be
(:func:`editor.project.check_project`): its parts of their model types, and its values as a
JSON document in which NaN, infinity and numpy values reach the file checks (which name
their JSON path)."""
from __future__ import annotations

import json

import numpy as np

from planefx.passes.builtin import ChainSettings
from planefx.passes.validate import InputError, show

from .scene import CameraSpec, LightSpec, MaterialSpec, MeshSpec, ObjectSpec, Project, TransformSpec

__all__ = ["check_parts", "document"]

#: the parts of an object and their model types
_OBJECT_PARTS = {"mesh": MeshSpec, "transform": TransformSpec, "material": MaterialSpec}


def _need(path: str, value, want: type) -> None:
    if not isinstance(value, want):
        name = want.__name__
        raise InputError(None, path, f"must be {'an' if name[0] in 'AEIOU' else 'a'} {name}, "
                                     f"got {type(value).__name__} ({show(value)})")


def check_parts(project: Project) -> None:
    """InputError at the part of ``project`` that is not of its model type (a dict where an
    :class:`ObjectSpec` belongs...): the JSON checks could not tell."""
    _need("$", project, Project)
    _need("$.camera", project.camera, CameraSpec)
    _need("$.passes", project.passes, ChainSettings)
    for key, want in (("lights", LightSpec), ("objects", ObjectSpec)):
        _need(f"$.{key}", getattr(project, key), list)
        for i, item in enumerate(getattr(project, key)):
            _need(f"$.{key}[{i}]", item, want)
            for part, part_type in (_OBJECT_PARTS.items() if want is ObjectSpec else ()):
                _need(f"$.{key}[{i}].{part}", getattr(item, part), part_type)


def _json_value(v):
    if isinstance(v, (np.generic, np.ndarray)):
        return v.tolist()
    raise TypeError(f"{type(v).__name__} is not a JSON value")


def document(data: dict) -> dict:
    """``data`` (:func:`editor.project.project_to_json` of a model) as the decoded JSON a
    file would give: numpy values as numbers and lists, NaN and infinity kept (the checks
    refuse them with their path); InputError for a value JSON cannot hold."""
    try:
        return json.loads(json.dumps(data, default=_json_value))
    except (TypeError, ValueError) as e:
        raise InputError(None, None, f"cannot be written as JSON: {e}") from None

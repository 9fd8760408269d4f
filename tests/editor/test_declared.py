"""The scene model is declared once (editor/declared.py): every declared field reaches the
loader (checked, with its JSON path), the file's form, the JSON Schema, the docs' field table
and the inspector's rows and edits; a new field is one declaration."""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import pytest

from planefx.editor import schema
from planefx.editor.declared import Model, docs_rows, number
from planefx.editor.project import ProjectError, parse_project, project_to_json
from planefx.editor.scene import (CameraSpec, LightSpec, MaterialSpec, ObjectSpec, Project,
                                  TransformSpec)
from planefx.passes.validate import At, InputError

ROOT = Path(__file__).resolve().parents[2]

#: each model, where its fields sit in a file, and where its rows sit in the inspector
PLACES = [(Project, "$", "", ""), (CameraSpec, "$.camera", "camera.", "camera."),
          (LightSpec, "$.lights[0]", "light.", "lights[]."),
          (ObjectSpec, "$.objects[0]", "", "objects[]."),
          (TransformSpec, "$.objects[0].transform", "", "objects[].transform."),
          (MaterialSpec, "$.objects[0].material", "", "objects[].material.")]
FIELDS = [(cls, attr, path, ui, docs) for cls, path, ui, docs in PLACES
          for attr, d in cls.declared().items() if d.kind != "group"]


def _minimal() -> dict:
    return {"format": "planefx-project", "version": 1,
            "camera": {"eye": [0, 1, 5], "target": [0, 0, 0]},
            "lights": [{"position": [1, 2, 3, 1]}],
            "objects": [{"name": "a", "mesh": {"primitive": "box"}}]}


def _wrong(kind: str):
    return 7 if kind == "str" else "seven"


def _at(data: dict, path: str) -> dict:
    node = data
    for part in path[2:].replace("[0]", ".0").split(".") if path != "$" else []:
        node = node[int(part)] if part.isdigit() else node.setdefault(part, {})
    return node


@pytest.mark.parametrize("cls, attr, path, ui, docs", FIELDS,
                         ids=[f"{c.__name__}.{a}" for c, a, *_ in FIELDS])
def test_every_declared_field_is_checked_published_and_shown(cls, attr, path, ui, docs):
    from planefx.editor.ui import fields  # the inspector's rows (a GUI module, no window)
    decl, key = cls.declared()[attr], cls.file_key(attr)
    data = _minimal()
    _at(data, path)[key] = _wrong(decl.kind)
    with pytest.raises(ProjectError) as e:
        parse_project(data, "p.json", ROOT)
    assert e.value.json_path.startswith(f"{path}.{key}"), str(e.value)
    assert f"| `{docs}{key}` |" in schema.field_table()
    props = schema.project_schema()["properties"]
    node = {"$": props, "$.camera": props["camera"]["properties"],
            "$.lights[0]": props["lights"]["items"]["properties"],
            "$.objects[0]": props["objects"]["items"]["properties"]}
    node["$.objects[0].transform"] = node["$.objects[0]"]["transform"]["properties"]
    node["$.objects[0].material"] = node["$.objects[0]"]["material"]["properties"]
    assert key in node[path]
    if decl.ui is not None:
        row = fields.INSPECTOR[ui + attr]
        assert row["help"] == decl.help and fields.tooltip_text(row)


def test_a_project_round_trips_through_the_declared_form():
    p = parse_project(_minimal(), "p.json", ROOT)
    assert parse_project(json.loads(json.dumps(project_to_json(p))), "p.json", ROOT) == p


@dataclass
class _Sheeny(MaterialSpec):
    """A material with one more field, declared as MaterialSpec's own are."""

    sheen: float = number(0.0, ge=0, le=1, help="a new field's meaning", ui={})


def test_a_new_material_field_is_one_declaration():
    """Everything but its meaning in the GL chain and the reference comes from the line."""
    assert _Sheeny.parse(At("f", "$.m", {"sheen": 0.25})).sheen == 0.25
    assert _Sheeny().sheen == 0.0 and _Sheeny().to_json()["sheen"] == 0.0
    with pytest.raises(InputError, match=r"^f: \$\.m\.sheen: must be in \[0, 1\], got 2$"):
        _Sheeny.parse(At("f", "$.m", {"sheen": 2}))
    with pytest.raises(InputError, match="did you mean 'sheen'"):
        _Sheeny.parse(At("f", "$.m", {"shen": 2}))
    assert _Sheeny.json_schema()["properties"]["sheen"] == {
        "type": "number", "minimum": 0, "maximum": 1, "description": "a new field's meaning",
        "default": 0.0}
    assert "| `objects[].material.sheen` | number, in [0, 1] | `0.0` | a new field's meaning |" \
        in docs_rows(_Sheeny, "objects[].material.")
    row = next(r for r in _Sheeny.rows() if r["attr"] == "sheen")
    assert (row["kind"], row["min"], row["max"]) == ("float", 0, 1)
    assert _Sheeny.checked("sheen", 0.5) == 0.5
    assert issubclass(_Sheeny, Model)

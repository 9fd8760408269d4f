"""The published JSON Schema and the settings table are derived from the declarations and
kept in step with them; every bundled project satisfies the schema."""
from __future__ import annotations

import copy
import json
from pathlib import Path

import jsonschema
import pytest

from planefx.editor import schema
from planefx.editor.project import load_project, parse_project, project_to_json

ROOT = Path(__file__).resolve().parents[2]


def test_the_published_schema_and_table_are_current():
    assert schema.main(["--check", "--root", str(ROOT)]) == 0


@pytest.fixture(scope="module")
def validator():
    doc = json.loads((ROOT / "docs" / "project.schema.json").read_text())
    jsonschema.Draft202012Validator.check_schema(doc)
    return jsonschema.Draft202012Validator(doc)


@pytest.mark.parametrize("path", sorted((ROOT / "projects").glob("*.json")), ids=lambda p: p.stem)
def test_bundled_projects_and_their_saved_form_satisfy_the_schema(validator, path):
    data = json.loads(path.read_text())
    assert not list(validator.iter_errors(data))
    assert not list(validator.iter_errors(project_to_json(load_project(path))))


@pytest.mark.parametrize("edit, where", [
    (lambda d: d["passes"].setdefault("shadow", {}).update(alpha=2), "alpha"),
    (lambda d: d["passes"].setdefault("transparent", {}).update(sort="random"), "sort"),
    (lambda d: d["passes"].setdefault("reflection", {}).update(stencil_clip="on"), "stencil_clip"),
    (lambda d: d["objects"][0].setdefault("transform", {}).update(scale=[1, 0, 1]), "scale"),
    (lambda d: d.update(colour=[1, 1, 1]), "colour"),
])
def test_the_schema_refuses_what_the_loader_refuses(validator, edit, where):
    data = json.loads((ROOT / "projects" / "showcase.json").read_text())
    data.setdefault("passes", {})
    edit(data)
    assert list(validator.iter_errors(data)), where
    with pytest.raises(ValueError):
        parse_project(copy.deepcopy(data), "x.json", ROOT / "projects")


def test_schema_key_is_kept(tmp_path):
    data = json.loads((ROOT / "projects" / "showcase.json").read_text())
    data["$schema"] = "../docs/project.schema.json"
    p = parse_project(data, "x.json", ROOT / "projects")
    assert project_to_json(p)["$schema"] == "../docs/project.schema.json"

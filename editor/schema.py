"""The project file's JSON Schema and the field and pass-settings tables of
docs/project-format.md, derived from the declarations the loader checks against: the scene
model's declared fields (:mod:`editor.declared`, :data:`scene.PRIMITIVES` for meshes) and
each pass's settings class (built-in passes and the bundled plugins).

``python -m planefx.editor.schema`` rewrites ``docs/project.schema.json`` and the tables
between the ``fields`` and ``settings`` markers of ``docs/project-format.md``; ``--check`` only says whether
they are up to date (exit 1 when not). The schema is a guide for editors (VS Code validates
a file whose ``"$schema"`` names it, or through ``json.schemas``); the loader remains the
judge: rules that span fields (a torus's radii, planar mirrors) are its alone.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from planefx.passes.builtin import ChainSettings
from planefx.passes.frame import MAX_LIGHTS
from planefx.passes.settings import PassSettings, docs_table

from .files import write_text
from .declared import docs_rows
from .scene import FORMAT, PRIMITIVES, VERSION, LightSpec, ObjectSpec, Project

__all__ = ["project_schema", "field_table", "settings_tables", "main"]

SCHEMA_ID = "https://planefx.invalid/project.schema.json"
_BEGIN, _END = "<!-- settings:begin (python -m planefx.editor.schema) -->", "<!-- settings:end -->"
_FIELDS_BEGIN, _FIELDS_END = ("<!-- fields:begin (python -m planefx.editor.schema) -->",
                              "<!-- fields:end -->")


def _mesh() -> dict:
    variants = [{"type": "object", "additionalProperties": False, "required": ["file"],
                 "properties": {"file": {"type": "string", "minLength": 1,
                                         "description": "a mesh file trimesh loads, relative "
                                                        "to the project file"}}}]
    for name, table in PRIMITIVES.items():
        props = {"primitive": {"const": name}}
        props.update({key: p.decl.schema(p.default) for key, p in table.items()})
        variants.append({"type": "object", "additionalProperties": False,
                         "required": ["primitive"], "properties": props})
    return {"oneOf": variants}


def _bundled_plugins() -> dict[str, type[PassSettings]]:
    from planefx.passes.discovery import discover
    from planefx.passes.settings import settings_class
    reg = discover(entry_points=False)
    return {name: settings_class(reg[name].cls) for name in reg.names()}


def project_schema() -> dict:
    """The JSON Schema (draft 2020-12) of a project file."""
    passes = {name: cls.json_schema() for name, cls in ChainSettings.declared().items()}
    passes.update({name: cls.json_schema() for name, cls in _bundled_plugins().items()})
    obj = ObjectSpec.json_schema({"mesh": _mesh()}, required=["mesh"])
    top = Project.json_schema()
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": SCHEMA_ID,
        "title": "planefx project",
        "type": "object", "additionalProperties": False,
        "required": ["format", "version", *top["required"], "objects"],
        "properties": {
            "$schema": {"type": "string"},
            "format": {"const": FORMAT}, "version": {"const": VERSION},
            **top["properties"],
            "lights": {"type": "array", "maxItems": MAX_LIGHTS, "items": LightSpec.json_schema()},
            "objects": {"type": "array", "items": obj},
            "passes": {"type": "object", "properties": passes,
                       "additionalProperties": {
                           "type": "object", "description": "a plugin pass's settings",
                           "properties": {"enabled": {"type": "boolean"}}}},
        },
    }


def field_table() -> str:
    """The Markdown table of the scene's declared fields (rules across fields are below it
    in the docs, and the loader's)."""
    out = ["| path | type | default | meaning |", "|---|---|---|---|",
           "| `format`, `version` | string, number | required | `\"planefx-project\"`, `1` |"]
    out += docs_rows(Project, "")
    out += [f"| `lights[]` | objects | `[]` | at most {MAX_LIGHTS} |"]
    out += docs_rows(LightSpec, "lights[].")
    out += docs_rows(ObjectSpec, "objects[].")
    mesh = ["| `objects[].mesh` | object | required | a primitive or `{\"file\": ...}` "
            "(below) |"]
    mesh += [p.decl.docs_row(f"`objects[].mesh.{key}` ({name})", p.default)
             for name, table in PRIMITIVES.items() for key, p in table.items()]
    at = out.index(next(r for r in out if r.startswith("| `objects[].transform")))
    out[at:at] = mesh
    out += ["| `passes.<pass>` | object | — | the pass's settings, below |",
            "| `passes.<plugin>` | object | — | a plugin pass's settings "
            "([plugins.md](plugins.md)) |"]
    return "\n".join(out) + "\n"


def settings_tables() -> str:
    """The Markdown tables of every built-in pass's and bundled plugin's settings."""
    out = []
    for title, table in (("Built-in passes", ChainSettings.declared()),
                         ("Bundled plugins", _bundled_plugins())):
        out += [f"**{title}**", "", "| setting | type | default | meaning |",
                "|---|---|---|---|"]
        for name, cls in table.items():
            out += docs_table(cls, f"passes.{name}.")
        out.append("")
    return "\n".join(out).rstrip() + "\n"


def _between(text: str, begin: str, end: str, table: str) -> str:
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    return f"{head}{begin}\n{table}{end}{tail}"


def _outputs(root: Path) -> dict[Path, str]:
    doc = root / "docs" / "project-format.md"
    text = _between(doc.read_text(encoding="utf-8"), _FIELDS_BEGIN, _FIELDS_END,
                    field_table())
    return {root / "docs" / "project.schema.json":
            json.dumps(project_schema(), indent=2) + "\n",
            doc: _between(text, _BEGIN, _END, settings_tables())}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m planefx.editor.schema",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="only say whether they are current")
    ap.add_argument("--root", type=Path, default=Path(__file__).resolve().parent.parent)
    args = ap.parse_args(argv)
    stale = [p for p, text in _outputs(args.root).items()
             if not p.is_file() or p.read_text(encoding="utf-8") != text]
    if args.check:
        for p in stale:
            print(f"{p}: out of date (python -m planefx.editor.schema rewrites it)")
        return 1 if stale else 0
    for p, text in _outputs(args.root).items():
        if p in stale:
            write_text(p, text)
            print(f"wrote {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

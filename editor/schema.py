"""The project file's JSON Schema and the pass-settings table of docs/project-format.md,
derived from the declarations the loader checks against: :data:`scene.PRIMITIVES` for
meshes and each pass's settings class (built-in passes and the bundled plugins).

``python -m planefx.editor.schema`` rewrites ``docs/project.schema.json`` and the table
between the ``settings`` markers of ``docs/project-format.md``; ``--check`` only says whether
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
from .scene import FORMAT, PRIMITIVES, VERSION, LightSpec

__all__ = ["project_schema", "settings_tables", "main"]

SCHEMA_ID = "https://planefx.invalid/project.schema.json"
_BEGIN, _END = "<!-- settings:begin (python -m planefx.editor.schema) -->", "<!-- settings:end -->"


def _num(**kw) -> dict:
    return {"type": "number", **kw}


def _vec(n: int, item: dict | None = None) -> dict:
    return {"type": "array", "minItems": n, "maxItems": n, "items": item or _num()}


_RGB = _vec(3, _num(minimum=0, maximum=1))


def _obj(props: dict, required=()) -> dict:
    return {"type": "object", "additionalProperties": False, "properties": props,
            **({"required": list(required)} if required else {})}


def _mesh() -> dict:
    kinds = {"length": _num(exclusiveMinimum=0),
             "lengths2": _vec(2, _num(exclusiveMinimum=0)),
             "lengths3": _vec(3, _num(exclusiveMinimum=0))}
    variants = [_obj({"file": {"type": "string", "minLength": 1,
                               "description": "a mesh file trimesh loads, relative to the "
                                              "project file"}}, ["file"])]
    for name, table in PRIMITIVES.items():
        props = {"primitive": {"const": name}}
        for key, p in table.items():
            s = kinds.get(p.kind) or {"type": "integer", "minimum": p.lo, "maximum": p.hi}
            props[key] = {**s, "default": list(p.default) if isinstance(p.default, tuple)
                          else p.default}
        variants.append(_obj(props, ["primitive"]))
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
    light = _obj({
        "name": {"type": "string", "minLength": 1},
        "position": {**_vec(4), "description": "w = 1: a point light at xyz; w = 0: a "
                                               "directional light, xyz towards the light"},
        "color": _RGB, "intensity": _num(minimum=0),
        "radius": _num(minimum=0, description="point light: radius of the area light "
                                              "(scene units)"),
        "angle_deg": _num(minimum=0, maximum=10, description="directional light: angular "
                                                             "radius (degrees)"),
        "samples": {"type": "integer", "minimum": 1, "maximum": 64,
                    "default": LightSpec.samples,
                    "description": "sample lights of an area light"},
    }, ["position"])
    obj = _obj({
        "name": {"type": "string", "minLength": 1},
        "mesh": _mesh(),
        "transform": _obj({"translation": _vec(3), "rotation_deg": _vec(3),
                           "scale": _vec(3, _num(exclusiveMinimum=0))}),
        "material": _obj({"color": _RGB, "alpha": _num(minimum=0, maximum=1)}),
        "mirror": {"type": "boolean"}, "shadow_receiver": {"type": "boolean"},
        "casts_shadow": {"type": "boolean"},
    }, ["name", "mesh"])
    camera = _obj({
        "eye": _vec(3), "target": _vec(3), "up": _vec(3),
        "fov_y": _num(exclusiveMinimum=0, exclusiveMaximum=180),
        "near": _num(exclusiveMinimum=0), "far": _num(),
        "size": _vec(2, {"type": "integer", "minimum": 1, "maximum": 16384}),
    }, ["eye", "target"])
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": SCHEMA_ID,
        "title": "planefx project",
        "type": "object", "additionalProperties": False,
        "required": ["format", "version", "camera", "objects"],
        "properties": {
            "$schema": {"type": "string"},
            "format": {"const": FORMAT}, "version": {"const": VERSION},
            "camera": camera, "background": _RGB, "ambient": _num(minimum=0, maximum=1),
            "lights": {"type": "array", "maxItems": MAX_LIGHTS, "items": light},
            "objects": {"type": "array", "items": obj},
            "passes": {"type": "object", "properties": passes,
                       "additionalProperties": {
                           "type": "object", "description": "a plugin pass's settings",
                           "properties": {"enabled": {"type": "boolean"}}}},
        },
    }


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


def _outputs(root: Path) -> dict[Path, str]:
    doc = root / "docs" / "project-format.md"
    text = doc.read_text(encoding="utf-8")
    head, rest = text.split(_BEGIN, 1)
    _, tail = rest.split(_END, 1)
    return {root / "docs" / "project.schema.json":
            json.dumps(project_schema(), indent=2) + "\n",
            doc: f"{head}{_BEGIN}\n{settings_tables()}{_END}{tail}"}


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

"""Project load / validate / save: every bad-input kind with its JSON path, lossless round
trips, atomic saves."""
from __future__ import annotations

import copy
import json
import os
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from planefx.editor import project as projmod
from planefx.editor.project import (ProjectError, check_project, format_project_json, load_project,
                            parse_project, project_to_json, save_project)
from planefx.editor.scene import (PRIMITIVES, CameraSpec, LightSpec, MaterialSpec, MeshSpec,
                          ObjectSpec, Project, TransformSpec)
from planefx.passes.builtin import ChainSettings
from planefx.passes.shadow import StitchingOffset

ROOT = Path(__file__).resolve().parents[2]

SPEC_EXAMPLE = {
    "format": "planefx-project", "version": 1,
    "camera": {"eye": [6, 4, 8], "target": [0, 0.5, 0], "up": [0, 1, 0],
               "fov_y": 45, "near": 0.1, "far": 100, "size": [1280, 720]},
    "background": [0.1, 0.1, 0.12],
    "ambient": 0.2,
    "lights": [{"name": "key", "position": [4, 8, 3, 1], "color": [1, 1, 1], "intensity": 1.0}],
    "objects": [
        {"name": "floor", "mesh": {"primitive": "plane", "size": [10, 10]},
         "transform": {"translation": [0, 0, 0], "rotation_deg": [0, 0, 0], "scale": [1, 1, 1]},
         "material": {"color": [0.8, 0.8, 0.8], "alpha": 1.0},
         "shadow_receiver": True},
        {"name": "glass", "mesh": {"primitive": "cylinder", "radius": 0.5, "height": 2,
                                   "sections": 48},
         "transform": {"translation": [0, 1, 0]},
         "material": {"color": [0.2, 0.4, 1.0], "alpha": 0.4}},
        {"name": "mirror", "mesh": {"primitive": "plane", "size": [4, 3]},
         "transform": {"translation": [0, 1.5, -3], "rotation_deg": [90, 0, 0]},
         "material": {"color": [0.7, 0.8, 0.9], "alpha": 0.3},
         "mirror": True},
    ],
    "passes": {
        "transparent": {"enabled": True, "sort": "sorted"},
        "reflection": {"enabled": True, "stencil_clip": True},
        "shadow": {"enabled": True, "stencil_clip": True, "color": [0, 0, 0], "alpha": 0.5,
                   "stitching_offset": {"enabled": True, "factor": -1.0, "units": -1.0}},
    },
}

MINIMAL = {"format": "planefx-project", "version": 1,
           "camera": {"eye": [0, 1, 5], "target": [0, 0, 0]}, "objects": []}


def parse(data, base_dir="."):
    return parse_project(data, "scene.json", base_dir)


def error_of(data, base_dir=".") -> ProjectError:
    with pytest.raises(ProjectError) as info:
        parse(data, base_dir)
    return info.value


# --- the good case and defaults -------------------------------------------------------------

def test_spec_example_loads():
    p = parse(SPEC_EXAMPLE)
    assert [o.name for o in p.objects] == ["floor", "glass", "mirror"]
    floor, glass, mirror = p.objects
    assert floor.shadow_receiver and not floor.casts_shadow_effective
    assert glass.casts_shadow_effective and glass.casts_shadow is None
    assert mirror.mirror and not mirror.casts_shadow_effective
    assert glass.transform.rotation_deg == (0.0, 0.0, 0.0)
    assert mirror.transform.rotation_deg == (90.0, 0.0, 0.0)  # degrees kept in the model
    assert glass.mesh["radius"] == 0.5 and glass.mesh.get("sections") == 48


def test_defaults_exactly_as_spec():
    p = parse(MINIMAL)
    c = p.camera
    assert (c.up, c.fov_y_deg, c.near, c.far, c.size) == ((0, 1, 0), 45, 0.1, 100, (1280, 720))
    assert p.background == (0, 0, 0) and p.ambient == 0.2 and p.lights == []
    ps = p.passes
    # "auto": the seed model's "sorted" (docs/transparency.md), the physical model's own order
    assert ps.transparent.enabled and ps.transparent.sort == "auto"
    assert ps.reflection.enabled and ps.reflection.stencil_clip
    assert ps.shadow.enabled and ps.shadow.stencil_clip
    assert ps.shadow.color == (0, 0, 0) and ps.shadow.alpha == 0.5
    so = ps.shadow.stitching_offset
    # factor/units come from the one constant in passes/frame.py
    assert so.enabled and (so.factor, so.units) == (StitchingOffset().factor,
                                                    StitchingOffset().units)
    assert ps.plugins == {}


def test_object_and_mesh_defaults():
    d = copy.deepcopy(MINIMAL)
    d["objects"] = [{"name": "s", "mesh": {"primitive": "sphere"}},
                    {"name": "c", "mesh": {"primitive": "cylinder"}},
                    {"name": "t", "mesh": {"primitive": "torus"}}]
    d["lights"] = [{"position": [0, 5, 0, 1]}, {"position": [1, 1, 0, 0], "name": "sun"}]
    p = parse(d)
    s, c, t = p.objects
    assert s.transform == TransformSpec() and s.material == MaterialSpec()
    assert s.material.color == (0.8, 0.8, 0.8) and s.material.alpha == 1.0
    assert not s.mirror and not s.shadow_receiver and s.casts_shadow is None
    assert s.mesh.params["subdivisions"] == 3
    assert c.mesh.params["sections"] == 32
    assert t.mesh.params["major_sections"] == 32 and t.mesh.params["minor_sections"] == 16
    assert [li.name for li in p.lights] == ["light0", "sun"]
    assert p.lights[0].color == (1, 1, 1) and p.lights[0].intensity == 1.0


def test_casts_shadow_explicit_overrides_default():
    d = copy.deepcopy(SPEC_EXAMPLE)
    d["objects"][0]["casts_shadow"] = True
    d["objects"][1]["casts_shadow"] = False
    p = parse(d)
    assert p.objects[0].casts_shadow_effective is True
    assert p.objects[1].casts_shadow_effective is False


def test_plugins_kept_in_order_with_enabled():
    d = copy.deepcopy(MINIMAL)
    d["passes"] = {"zebra": {"width": 2}, "transparent": {"sort": "depth_peel"},
                   "bloom": {"enabled": False, "radius": [1, 2]}, "fog": {}}
    p = parse(d)
    assert list(p.passes.plugins) == ["zebra", "bloom", "fog"]
    assert p.passes.plugins["zebra"] == {"enabled": True, "width": 2}
    assert p.passes.plugins["bloom"] == {"enabled": False, "radius": [1, 2]}
    assert p.passes.transparent.sort == "depth_peel"
    assert list(project_to_json(p)["passes"]) == ["transparent", "reflection", "shadow",
                                                  "zebra", "bloom", "fog"]


def test_mesh_spec_of_fills_defaults_and_checks_names():
    assert MeshSpec.of("cylinder", radius=2.0).params == {"radius": 2.0, "height": 1.0,
                                                           "sections": 32}
    with pytest.raises(ValueError, match="unknown primitive 'cone'"):
        MeshSpec.of("cone")
    with pytest.raises(ValueError, match=r"no parameter\(s\) \['radius'\]"):
        MeshSpec.of("box", radius=1.0)


# --- bad input: file level ------------------------------------------------------------------

def test_missing_file(tmp_path):
    f = tmp_path / "nope.json"
    with pytest.raises(ProjectError) as info:
        load_project(f)
    e = info.value
    assert e.file == str(f) and e.json_path is None
    assert str(e) == f"{f}: cannot read (No such file or directory)"


def test_directory_is_unreadable(tmp_path):
    with pytest.raises(ProjectError, match=r": cannot read \(it is a directory, not a regular file\)$"):
        load_project(tmp_path)


def test_not_utf8(tmp_path):
    f = tmp_path / "bin.json"
    f.write_bytes(b'{"a": "\xff"}')
    with pytest.raises(ProjectError, match="cannot read .not UTF-8"):
        load_project(f)


@pytest.mark.parametrize("text, line, col", [
    ('{"format": "planefx-project",\n  "version": 1,,}', 2, 16),
    ("", 1, 1),
    ('{"a": [1, 2}', 1, 12),
])
def test_invalid_json(tmp_path, text, line, col):
    f = tmp_path / "bad.json"
    f.write_text(text)
    with pytest.raises(ProjectError) as info:
        load_project(f)
    assert re.fullmatch(rf"{re.escape(str(f))}: line {line} column {col}: not valid JSON \(.+\)",
                        str(info.value)), str(info.value)


def test_str_format_with_path():
    e = ProjectError("scene.json", "$.objects[1].mesh.radius", "must be > 0")
    assert str(e) == "scene.json: $.objects[1].mesh.radius: must be > 0"
    assert (e.file, e.json_path, e.reason) == ("scene.json", "$.objects[1].mesh.radius",
                                              "must be > 0")


def test_load_error_names_file_as_given(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    d = copy.deepcopy(SPEC_EXAMPLE)
    d["objects"][1]["mesh"]["radius"] = -1
    Path("scene.json").write_text(json.dumps(d))
    with pytest.raises(ProjectError) as info:
        load_project("scene.json")
    assert str(info.value) == "scene.json: $.objects[1].mesh.radius: must be > 0, got -1"


@pytest.mark.parametrize("literal", ["NaN", "Infinity", "-Infinity", "1e999"])
def test_nan_and_infinity_literals_rejected(tmp_path, literal):
    f = tmp_path / "nan.json"
    f.write_text(json.dumps(SPEC_EXAMPLE).replace('"ambient": 0.2', f'"ambient": {literal}'))
    with pytest.raises(ProjectError) as info:
        load_project(f)
    assert info.value.json_path == "$.ambient"
    assert "must be a finite number" in info.value.reason


def test_nan_inside_plugin_settings(tmp_path):
    f = tmp_path / "nan.json"
    d = copy.deepcopy(MINIMAL)
    d["passes"] = {"my blur": {"k": [1, 2]}}
    f.write_text(json.dumps(d).replace("[1, 2]", "[1, NaN]"))
    with pytest.raises(ProjectError) as info:
        load_project(f)
    assert info.value.json_path == '$.passes["my blur"].k[1]'


def test_duplicate_json_key(tmp_path):
    f = tmp_path / "dup.json"
    f.write_text(json.dumps(MINIMAL)[:-1] + ', "ambient": 0.1, "ambient": 0.3}')
    with pytest.raises(ProjectError, match=r"\$\.ambient: field given more than once"):
        load_project(f)


# --- bad input: fields ----------------------------------------------------------------------

def _set(path, value):
    """Mutation: set the value at a tuple path of the SPEC example (None deletes)."""
    def mutate(d):
        node = d
        for k in path[:-1]:
            node = node[k]
        if value is _DELETE:
            del node[path[-1]]
        else:
            node[path[-1]] = value
        return d
    return mutate


_DELETE = object()
O = "objects"

BAD = [
    # (mutation, json path, reason regex)
    (lambda d: [], "$", "must be an object, got an array"),
    (_set(("format",), "planefx"), "$.format", "must be 'planefx-project', got \"planefx\""),
    (_set(("format",), _DELETE), "$.format", "required field is missing"),
    (_set(("version",), 2), "$.version", r"unsupported version 2 \(this planefx reads version 1\)"),
    (_set(("version",), True), "$.version", "must be the number 1, got a boolean"),
    (_set(("version",), "1"), "$.version", "must be the number 1, got a string"),
    (_set(("version",), _DELETE), "$.version", "required field is missing"),
    (_set(("colour",), 1), "$.colour", "unknown field"),
    (_set(("backgrund",), [0, 0, 0]), "$.backgrund", "unknown field .did you mean 'background'"),
    # camera
    (_set(("camera",), _DELETE), "$.camera", "required field is missing"),
    (_set(("camera", "eye"), _DELETE), "$.camera.eye", "required field is missing"),
    (_set(("camera", "target"), _DELETE), "$.camera.target", "required field is missing"),
    (_set(("camera", "fov"), 45), "$.camera.fov", "unknown field of camera .did you mean 'fov_y'"),
    (_set(("camera", "eye"), [1, 2]), "$.camera.eye", "must have 3 elements, got 2"),
    (_set(("camera", "eye"), "here"), "$.camera.eye", "must be an array of 3 numbers, got a string"),
    (_set(("camera", "eye"), [1, True, 3]), "$.camera.eye[1]", "must be a number, got a boolean"),
    (_set(("camera", "eye"), [1, None, 3]), "$.camera.eye[1]", "must be a number, got null"),
    (_set(("camera", "target"), [6, 4, 8]), "$.camera.target",
     r"must differ from camera.eye \(zero-length view direction\)"),
    (_set(("camera", "up"), [0, 0, 0]), "$.camera.up", "must not be zero"),
    (_set(("camera", "up"), [-6, -3.5, -8]), "$.camera.up",
     "must not be parallel to the view direction"),
    (_set(("camera", "fov_y"), 0), "$.camera.fov_y", "must be > 0, got 0"),
    (_set(("camera", "fov_y"), 180), "$.camera.fov_y", "must be < 180, got 180"),
    (_set(("camera", "fov_y"), "wide"), "$.camera.fov_y", "must be a number, got a string"),
    (_set(("camera", "near"), 0), "$.camera.near", "must be > 0, got 0"),
    (_set(("camera", "near"), -1), "$.camera.near", "must be > 0, got -1"),
    (_set(("camera", "far"), 0.1), "$.camera.far", r"must be > camera.near \(0.1\), got 0.1"),
    (_set(("camera", "far"), 0.05), "$.camera.far", r"must be > camera.near \(0.1\)"),
    (_set(("camera", "size"), [0, 720]), "$.camera.size[0]", "must be >= 1, got 0"),
    (_set(("camera", "size"), [1280, -720]), "$.camera.size[1]", "must be >= 1, got -720"),
    (_set(("camera", "size"), [1280.5, 720]), "$.camera.size[0]", "must be an integer, got 1280.5"),
    (_set(("camera", "size"), [1280, True]), "$.camera.size[1]", "must be an integer, got a boolean"),
    (_set(("camera", "size"), [1280]), "$.camera.size", "must have 2 elements, got 1"),
    (_set(("camera",), [1, 2]), "$.camera", "must be an object, got an array"),
    # scene-wide
    (_set(("background",), [0, 0, 1.5]), "$.background[2]", r"must be in \[0, 1\], got 1.5"),
    (_set(("background",), [0, -0.1, 0]), "$.background[1]", r"must be in \[0, 1\], got -0.1"),
    (_set(("ambient",), False), "$.ambient", "must be a number, got a boolean"),
    (_set(("ambient",), 2), "$.ambient", r"must be in \[0, 1\], got 2"),
    (_set(("lights",), {}), "$.lights", "must be an array, got an object"),
    # lights
    (_set(("lights", 0, "position"), [4, 8, 3, 2]), "$.lights[0].position[3]",
     "w must be 0 .directional. or 1 .point., got 2"),
    (_set(("lights", 0, "position"), [4, 8, 3, 0.5]), "$.lights[0].position[3]", "w must be 0"),
    (_set(("lights", 0, "position"), [0, 0, 0, 0]), "$.lights[0].position",
     "a directional light .w = 0. needs a non-zero direction"),
    (_set(("lights", 0, "position"), [4, 8, 3]), "$.lights[0].position", "must have 4 elements"),
    (_set(("lights", 0, "position"), _DELETE), "$.lights[0].position", "required field is missing"),
    (_set(("lights", 0, "color"), [1, 1, 2]), "$.lights[0].color[2]", r"must be in \[0, 1\]"),
    (_set(("lights", 0, "intensity"), -1), "$.lights[0].intensity", "must be >= 0, got -1"),
    (_set(("lights", 0, "name"), 3), "$.lights[0].name", "must be a string, got a number"),
    (_set(("lights", 0, "name"), ""), "$.lights[0].name", "must be a non-empty string"),
    (_set(("lights", 0, "kind"), "spot"), "$.lights[0].kind", "unknown field of a light"),
    (_set(("lights", 0), 5), "$.lights[0]", "must be an object, got a number"),
    # objects
    (_set((O,), _DELETE), "$.objects", "required field is missing"),
    (_set((O,), {}), "$.objects", "must be an array, got an object"),
    (_set((O, 1, "name"), _DELETE), "$.objects[1].name", "required field is missing"),
    (_set((O, 1, "name"), ""), "$.objects[1].name", "must be a non-empty string"),
    (_set((O, 2, "name"), "floor"), "$.objects[2].name",
     r"duplicate name 'floor' \(also \$\.objects\[0\]\)"),
    (_set((O, 1, "mesh"), _DELETE), "$.objects[1].mesh", "required field is missing"),
    (_set((O, 1, "visible"), True), "$.objects[1].visible", "unknown field of an object"),
    (_set((O, 1, "mirror"), 1), "$.objects[1].mirror", "must be true or false, got a number"),
    (_set((O, 1, "shadow_receiver"), "yes"), "$.objects[1].shadow_receiver",
     "must be true or false, got a string"),
    (_set((O, 1, "casts_shadow"), None), "$.objects[1].casts_shadow",
     "must be true or false, got null"),
    # mesh
    (_set((O, 1, "mesh"), {"radius": 1}), "$.objects[1].mesh", 'needs "primitive"'),
    (_set((O, 1, "mesh"), "cube"), "$.objects[1].mesh", "must be an object, got a string"),
    (_set((O, 1, "mesh", "primitive"), "cone"), "$.objects[1].mesh.primitive",
     "unknown primitive 'cone' .expected one of plane, box, sphere, cylinder, torus"),
    (_set((O, 1, "mesh", "primitive"), 7), "$.objects[1].mesh.primitive",
     "must be a string, got a number"),
    (_set((O, 1, "mesh", "radius"), -1), "$.objects[1].mesh.radius", "must be > 0, got -1$"),
    (_set((O, 1, "mesh", "radius"), 0), "$.objects[1].mesh.radius", "must be > 0, got 0"),
    (_set((O, 1, "mesh", "height"), "2"), "$.objects[1].mesh.height", "must be a number"),
    (_set((O, 1, "mesh", "sections"), 2), "$.objects[1].mesh.sections", "must be >= 3, got 2"),
    (_set((O, 1, "mesh", "sections"), 8.5), "$.objects[1].mesh.sections",
     "must be an integer, got 8.5"),
    (_set((O, 1, "mesh", "sections"), 10 ** 6), "$.objects[1].mesh.sections", "must be <= 4096"),
    (_set((O, 1, "mesh", "size"), [1, 1]), "$.objects[1].mesh.size",
     "unknown field of a cylinder .expected primitive, radius, height, sections"),
    (_set((O, 1, "mesh", "subdivisions"), 3), "$.objects[1].mesh.subdivisions",
     "unknown field of a cylinder"),
    (_set((O, 0, "mesh", "size"), [10, 0]), "$.objects[0].mesh.size[1]", "must be > 0, got 0"),
    (_set((O, 0, "mesh", "size"), [10, 10, 10]), "$.objects[0].mesh.size", "must have 2 elements"),
    (_set((O, 0, "mesh", "radius"), 1), "$.objects[0].mesh.radius", "unknown field of a plane"),
    (_set((O, 1, "mesh"), {"primitive": "box", "extents": [1, -1, 1]}),
     "$.objects[1].mesh.extents[1]", "must be > 0, got -1"),
    (_set((O, 1, "mesh"), {"primitive": "box", "radius": 1}), "$.objects[1].mesh.radius",
     "unknown field of a box .expected primitive, extents"),
    (_set((O, 1, "mesh"), {"primitive": "sphere", "subdivisions": -1}),
     "$.objects[1].mesh.subdivisions", "must be >= 0, got -1"),
    (_set((O, 1, "mesh"), {"primitive": "sphere", "subdivisions": 9}),
     "$.objects[1].mesh.subdivisions", "must be <= 7, got 9"),
    (_set((O, 1, "mesh"), {"primitive": "sphere", "subdivisions": True}),
     "$.objects[1].mesh.subdivisions", "must be an integer, got a boolean"),
    (_set((O, 1, "mesh"), {"primitive": "sphere", "radius": 1, "height": 2}),
     "$.objects[1].mesh.height", "unknown field of a sphere"),
    (_set((O, 1, "mesh"), {"primitive": "torus", "major_radius": 1, "minor_radius": 1}),
     "$.objects[1].mesh.minor_radius", r"must be < major_radius \(1\), got 1"),
    (_set((O, 1, "mesh"), {"primitive": "torus", "minor_sections": 2}),
     "$.objects[1].mesh.minor_sections", "must be >= 3, got 2"),
    (_set((O, 1, "mesh"), {"primitive": "torus", "major_radius": -2}),
     "$.objects[1].mesh.major_radius", "must be > 0, got -2"),
    (_set((O, 1, "mesh"), {"primitive": "torus", "radius": 1}),
     "$.objects[1].mesh.radius", "unknown field of a torus"),
    (_set((O, 1, "mesh"), {"file": 3}), "$.objects[1].mesh.file", "must be a string, got a number"),
    (_set((O, 1, "mesh"), {"file": "x.obj", "primitive": "box"}), "$.objects[1].mesh.primitive",
     "unknown field of a mesh file"),
    (_set((O, 1, "mesh"), {"file": "meshes/missing.obj"}), "$.objects[1].mesh.file",
     r"cannot read 'meshes/missing.obj' \(No such file or directory\)"),
    # transform
    (_set((O, 1, "transform", "scale"), [1, 0, 1]), "$.objects[1].transform.scale[1]",
     "must be > 0, got 0"),
    (_set((O, 1, "transform", "scale"), [1, 1, -2]), "$.objects[1].transform.scale[2]",
     "must be > 0, got -2"),
    (_set((O, 1, "transform", "scale"), 2), "$.objects[1].transform.scale",
     "must be an array of 3 numbers, got a number"),
    (_set((O, 1, "transform", "rotation"), [0, 0, 0]), "$.objects[1].transform.rotation",
     "unknown field of transform .did you mean 'rotation_deg'"),
    (_set((O, 1, "transform", "translation"), [0, False, 0]),
     "$.objects[1].transform.translation[1]", "must be a number, got a boolean"),
    (_set((O, 1, "transform"), []), "$.objects[1].transform", "must be an object"),
    # material
    (_set((O, 1, "material", "alpha"), 1.5), "$.objects[1].material.alpha",
     r"must be in \[0, 1\], got 1.5"),
    (_set((O, 1, "material", "alpha"), -0.1), "$.objects[1].material.alpha", r"must be in \[0, 1\]"),
    (_set((O, 1, "material", "color"), [0.2, 0.4, 1.01]), "$.objects[1].material.color[2]",
     r"must be in \[0, 1\], got 1.01"),
    (_set((O, 1, "material", "shininess"), 3), "$.objects[1].material.shininess",
     "unknown field of material"),
    # planarity / plane normal
    (_set((O, 2, "mesh"), {"primitive": "box"}), "$.objects[2].mirror",
     "the mesh is not planar"),
    (_set((O, 0, "mesh"), {"primitive": "sphere"}), "$.objects[0].shadow_receiver",
     "the mesh is not planar"),
    # the light model
    (_set(("light_model",), "cycles"), "$.light_model",
     "must be one of 'seed', 'physical', got 'cycles'"),
    (_set(("light_model",), 3), "$.light_model", 'must be one of "seed", "physical", got 3'),
    # passes
    (_set(("passes",), []), "$.passes", "must be an object, got an array"),
    (_set(("passes", "transparent", "sort"), "random"), "$.passes.transparent.sort",
     "must be one of 'sorted', 'unsorted', 'depth_peel', 'auto', got 'random'"),
    (_set(("passes", "transparent", "enabled"), 1), "$.passes.transparent.enabled",
     "must be true or false"),
    (_set(("passes", "transparent", "layers"), 4), "$.passes.transparent.layers",
     "unknown field of passes.transparent"),
    (_set(("passes", "reflection", "clip"), True), "$.passes.reflection.clip",
     "unknown field of passes.reflection"),
    (_set(("passes", "reflection", "stencil_clip"), "on"), "$.passes.reflection.stencil_clip",
     "must be true or false"),
    (_set(("passes", "shadow", "alpha"), 2), "$.passes.shadow.alpha", r"must be in \[0, 1\]"),
    (_set(("passes", "shadow", "color"), [0, 0]), "$.passes.shadow.color", "must have 3"),
    (_set(("passes", "shadow", "blur"), 2), "$.passes.shadow.blur",
     "unknown field of passes.shadow"),
    (_set(("passes", "shadow", "stitching_offset", "factor"), "x"),
     "$.passes.shadow.stitching_offset.factor", "must be a number"),
    (_set(("passes", "shadow", "stitching_offset", "bias"), 1),
     "$.passes.shadow.stitching_offset.bias", "unknown field of passes.shadow.stitching_offset"),
    (_set(("passes", "bloom"), True), "$.passes.bloom",
     "plugin pass settings must be an object, got a boolean"),
    (_set(("passes", "bloom"), {"enabled": "yes"}), "$.passes.bloom.enabled",
     "must be true or false, got a string"),
    (_set(("passes", "my pass"), 3), '$.passes["my pass"]', "must be an object"),
]


@pytest.mark.parametrize("mutate, json_path, reason", BAD,
                         ids=[f"{i}:{b[1]}" for i, b in enumerate(BAD)])
def test_bad_input(tmp_path, mutate, json_path, reason):
    data = mutate(copy.deepcopy(SPEC_EXAMPLE))
    e = error_of(data, tmp_path)
    assert e.file == "scene.json"
    assert e.json_path == json_path, str(e)
    assert re.search(reason, e.reason), e.reason
    assert str(e) == f"scene.json: {json_path}: {e.reason}"
    assert "\n" not in str(e)


def test_zero_normal_mirror(tmp_path):
    # Two triangles with opposite windings: planar, but the area-weighted normal is zero.
    (tmp_path / "flat.obj").write_text(
        "v 0 0 0\nv 1 0 0\nv 0 0 1\nv 3 0 0\nv 4 0 0\nv 3 0 1\nf 1 2 3\nf 4 6 5\n")
    d = copy.deepcopy(SPEC_EXAMPLE)
    d["objects"][2]["mesh"] = {"file": "flat.obj"}
    e = error_of(d, tmp_path)
    assert e.json_path == "$.objects[2].mesh"
    assert "has no plane normal" in e.reason


def test_unloadable_mesh_file(tmp_path):
    (tmp_path / "junk.stl").write_bytes(b"\x00\x01 not a mesh at all")
    d = copy.deepcopy(SPEC_EXAMPLE)
    d["objects"][1]["mesh"] = {"file": "junk.stl"}
    e = error_of(d, tmp_path)
    assert e.json_path == "$.objects[1].mesh.file"
    assert e.reason.startswith("trimesh cannot load 'junk.stl'")


def test_mesh_file_relative_to_project(tmp_path):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "tri.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    d = copy.deepcopy(MINIMAL)
    d["objects"] = [{"name": "t", "mesh": {"file": "meshes/tri.obj"}, "mirror": True}]
    f = tmp_path / "scene.json"
    f.write_text(json.dumps(d))
    p = load_project(f)
    assert p.objects[0].mesh.file == "meshes/tri.obj"
    assert p.path == f


def test_planar_file_mirror_ok_and_slightly_bent_not(tmp_path):
    ok = "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nf 1 3 2\nf 1 4 3\n"
    (tmp_path / "quad.obj").write_text(ok)
    (tmp_path / "bent.obj").write_text(ok.replace("v 1 0 1", "v 1 0.001 1"))
    d = copy.deepcopy(MINIMAL)
    d["objects"] = [{"name": "q", "mesh": {"file": "quad.obj"}, "mirror": True}]
    parse(d, tmp_path)
    d["objects"][0]["mesh"]["file"] = "bent.obj"
    with pytest.raises(ProjectError, match=r"\$\.objects\[0\]\.mirror: the mesh is not planar"):
        parse(d, tmp_path)


# --- round trips ----------------------------------------------------------------------------

def test_spec_example_round_trip(tmp_path):
    p = parse(SPEC_EXAMPLE)
    f = tmp_path / "out.json"
    save_project(p, f)
    q = load_project(f)
    assert q == p
    # the saved file has every field explicit
    saved = json.loads(f.read_text())
    assert saved["objects"][1]["transform"]["rotation_deg"] == [0.0, 0.0, 0.0]
    assert saved["objects"][1]["mesh"]["sections"] == 48
    assert "casts_shadow" not in saved["objects"][1]  # None = the default rule
    # stable: saving again gives the same bytes
    text = f.read_text()
    save_project(q, f)
    assert f.read_text() == text


def test_bundled_projects_round_trip(tmp_path):
    files = sorted((ROOT / "projects").glob("*.json"))
    assert files
    for src in files:
        p = load_project(src)
        out = tmp_path / src.name
        save_project(p, out)  # mesh and texture files (the gallery's) rebased to ../
        assert load_project(out, allow_outside_meshes=True) == p, src.name


def test_save_rebases_mesh_files(tmp_path):
    (tmp_path / "a" / "meshes").mkdir(parents=True)
    (tmp_path / "b").mkdir()
    (tmp_path / "a" / "meshes" / "tri.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    d = copy.deepcopy(MINIMAL)
    d["objects"] = [{"name": "t", "mesh": {"file": "meshes/tri.obj"}}]
    (tmp_path / "a" / "p.json").write_text(json.dumps(d))
    p = load_project(tmp_path / "a" / "p.json")
    save_project(p, tmp_path / "b" / "p.json")
    assert p.objects[0].mesh.file == "../a/meshes/tri.obj"
    # the rebased path now lies outside the project's folder (SPEC "Limits and trust")
    with pytest.raises(ProjectError, match=r"mesh\.file: is outside the project's folder"):
        load_project(tmp_path / "b" / "p.json")
    assert load_project(tmp_path / "b" / "p.json", allow_outside_meshes=True) == p


finite = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)
unit = st.floats(0, 1)
pos = st.floats(1e-3, 1e3)
vec3 = st.tuples(finite, finite, finite)
col = st.tuples(unit, unit, unit)
name = st.text(st.characters(codec="utf-8", exclude_categories=("Cs",)), min_size=1,
               max_size=8).filter(lambda s: s.strip())


@st.composite
def meshes_(draw):
    prim = draw(st.sampled_from(sorted(PRIMITIVES)))
    params = {}
    for k, p in PRIMITIVES[prim].items():
        if p.kind == "length":
            params[k] = draw(pos)
        elif p.kind == "lengths2":
            params[k] = draw(st.tuples(pos, pos))
        elif p.kind == "lengths3":
            params[k] = draw(st.tuples(pos, pos, pos))
        else:  # small counts: the loader builds every mesh (budgets are tested elsewhere)
            params[k] = draw(st.integers(p.lo, min(p.hi, 3 if k == "subdivisions" else 24)))
    if prim == "torus" and not params["minor_radius"] < params["major_radius"]:
        params["minor_radius"] = params["major_radius"] / 2
    return MeshSpec(primitive=prim, params=params)


@st.composite
def projects(draw):
    eye = draw(vec3)
    target = draw(vec3.filter(lambda t: np.linalg.norm(np.subtract(t, eye)) > 1e-3))
    view = np.subtract(target, eye)
    up = draw(st.sampled_from([(0.0, 1.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, 1.0)]))
    if np.linalg.norm(np.cross(view / np.linalg.norm(view), up)) < 1e-3:
        up = tuple(float(x) for x in np.cross(view, (0.3, 0.5, 0.7)))
        if np.linalg.norm(up) < 1e-3:
            up = (0.7, -0.3, 0.5)
    near = draw(st.floats(1e-3, 10))
    camera = CameraSpec(eye=eye, target=target, up=up,
                        fov_y_deg=draw(st.floats(1, 179)), near=near,
                        far=near + draw(st.floats(1e-3, 1e4)),
                        size=(draw(st.integers(1, 4096)), draw(st.integers(1, 4096))))
    lights = []
    for i in range(draw(st.integers(0, 3))):
        w = draw(st.sampled_from([0.0, 1.0]))
        xyz = draw(vec3.filter(lambda v: any(v))) if w == 0 else draw(vec3)
        lights.append(LightSpec(name=draw(name), position=(*xyz, w), color=draw(col),
                                intensity=draw(st.floats(0, 10))))
    objects = []
    for i in range(draw(st.integers(0, 4))):
        mirror = draw(st.booleans())
        receiver = draw(st.booleans())
        mesh = (MeshSpec.of("plane", size=draw(st.tuples(pos, pos))) if mirror or receiver
                else draw(meshes_()))
        objects.append(ObjectSpec(
            name=f"o{i}" + draw(st.text(max_size=3)), mesh=mesh,
            transform=TransformSpec(draw(vec3), draw(vec3), draw(st.tuples(pos, pos, pos))),
            material=MaterialSpec(draw(col), draw(unit)),
            mirror=mirror, shadow_receiver=receiver,
            casts_shadow=draw(st.sampled_from([None, True, False]))))
    passes = ChainSettings()
    passes.transparent.sort = draw(st.sampled_from(["sorted", "unsorted", "depth_peel", "auto"]))
    passes.transparent.enabled = draw(st.booleans())
    passes.reflection.stencil_clip = draw(st.booleans())
    passes.shadow.color = draw(col)
    passes.shadow.alpha = draw(unit)
    passes.shadow.stitching_offset.factor = draw(finite)
    passes.shadow.stitching_offset.units = draw(finite)
    json_value = st.recursive(
        st.none() | st.booleans() | st.integers(-10**6, 10**6) | finite | st.text(max_size=5),
        lambda c: st.lists(c, max_size=3) | st.dictionaries(st.text(max_size=4), c, max_size=3),
        max_leaves=6)
    for pname in draw(st.lists(name.filter(lambda s: s not in ("transparent", "reflection",
                                                                "shadow")),
                               max_size=3, unique=True)):
        settings_ = {"enabled": draw(st.booleans())}
        settings_.update(draw(st.dictionaries(st.text(max_size=4).filter(lambda k: k != "enabled"),
                                              json_value, max_size=3)))
        passes.plugins[pname] = settings_
    return Project(camera=camera, background=draw(col), ambient=draw(unit), lights=lights,
                   objects=objects, passes=passes)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(projects())
def test_round_trip_property(p):
    data = json.loads(format_project_json(project_to_json(p)))
    q = parse_project(data, "mem.json", ".")
    assert q == p
    assert project_to_json(q) == data


@settings(max_examples=15, deadline=None)
@given(projects())
def test_save_load_property(tmp_path_factory, p):
    f = tmp_path_factory.mktemp("rt") / "p.json"
    save_project(p, f)
    assert load_project(f) == p


def test_check_project_on_edited_model():
    p = parse(SPEC_EXAMPLE)
    check_project(p)
    p.objects[1].material.alpha = 3.0
    with pytest.raises(ProjectError, match=r"\$\.objects\[1\]\.material\.alpha: must be in"):
        check_project(p)


# --- atomic save ----------------------------------------------------------------------------

def _listing(d):
    return sorted(os.listdir(d))


def test_save_failure_in_serialisation_keeps_old_file(tmp_path, monkeypatch):
    f = tmp_path / "p.json"
    p = parse(SPEC_EXAMPLE)
    save_project(p, f)
    before = f.read_bytes()

    def boom(*a, **k):
        raise RuntimeError("disk on fire")
    monkeypatch.setattr(projmod.json, "dumps", boom)
    p.ambient = 0.5
    with pytest.raises(RuntimeError):
        save_project(p, f)
    assert f.read_bytes() == before
    assert _listing(tmp_path) == ["p.json"]


def test_save_unserialisable_plugin_value_keeps_old_file(tmp_path):
    f = tmp_path / "p.json"
    p = parse(SPEC_EXAMPLE)
    save_project(p, f)
    before = f.read_bytes()
    p.passes.plugins["bloom"] = {"enabled": True, "weird": {1, 2}}
    with pytest.raises(TypeError):
        save_project(p, f)
    assert f.read_bytes() == before and _listing(tmp_path) == ["p.json"]


def test_save_failure_after_temp_written_removes_temp(tmp_path, monkeypatch):
    f = tmp_path / "p.json"
    p = parse(SPEC_EXAMPLE)
    save_project(p, f)
    before = f.read_bytes()

    def boom(fd):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(projmod.os, "fsync", boom)
    p.ambient = 0.7
    with pytest.raises(OSError):
        save_project(p, f)
    assert f.read_bytes() == before and _listing(tmp_path) == ["p.json"]

    def boom_replace(a, b):
        raise OSError(18, "cross-device link")
    monkeypatch.undo()
    monkeypatch.setattr(projmod.os, "replace", boom_replace)
    with pytest.raises(OSError):
        save_project(p, f)
    assert f.read_bytes() == before and _listing(tmp_path) == ["p.json"]


def test_save_keeps_mode_and_sets_path(tmp_path):
    f = tmp_path / "p.json"
    f.write_text("{}")
    os.chmod(f, 0o640)
    p = parse(SPEC_EXAMPLE)
    save_project(p, f)
    assert (os.stat(f).st_mode & 0o777) == 0o640
    assert p.path == f

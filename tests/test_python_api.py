"""docs/python.md holds: its worked example runs as written and renders what the reference
renderer does; an in-memory project is checked as a file is; every argument is named when
it is wrong; the public names are exported."""
from __future__ import annotations

import copy
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import planefx
from planefx import reference
from planefx.api import load_frame
from planefx.passes.builtin import BUILTIN_PASS_NAMES
from pixels import compare

ROOT = Path(__file__).resolve().parent.parent
DOC = (ROOT / "docs" / "python.md").read_text(encoding="utf-8")
SMALL = (48, 27)


def test_the_worked_example_runs_as_written_and_matches_the_reference(tmp_path):
    example = re.search(r"```python\n(.*?)```", DOC, flags=re.S).group(1)
    proc = subprocess.run([sys.executable, "-c", example], cwd=tmp_path, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "'problems': []" in proc.stdout
    image = np.asarray(Image.open(tmp_path / "ball.png").convert("RGB"))
    project = planefx.load_project(tmp_path / "ball.json")
    assert [o.name for o in project.objects] == ["floor", "ball", "glass"]
    _, frame = load_frame(project)
    c = compare(image, reference.render(frame))
    assert c.mismatch_fraction == 0, c


def test_the_doc_example_of_an_error_is_what_render_raises():
    shown = re.search(r"# planefx\.ProjectError: (.*)", DOC).group(1)
    scene = planefx.Project(objects=[planefx.ObjectSpec("a"), planefx.ObjectSpec("b")])
    scene.objects[1].material.alpha = 2.0
    with pytest.raises(planefx.ProjectError) as e:
        planefx.render(scene)
    assert str(e.value) == shown
    assert (e.value.file, e.value.json_path) == ("<memory>", "$.objects[1].material.alpha")


def test_saving_checks_first_and_writes_nothing_then(tmp_path):
    scene = planefx.Project(objects=[planefx.ObjectSpec("a")])
    scene.objects[0].material.alpha = math.nan
    with pytest.raises(planefx.ProjectError, match=r"<memory>: \$\.objects\[0\]\.material"
                                                   r"\.alpha: must be a finite number"):
        planefx.save_project(scene, tmp_path / "a.json")
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(TypeError, match="path: must be a path, got int"):
        planefx.load_project(3)


def _showcase():
    return planefx.load_project(planefx.bundled_project("showcase"))


@pytest.mark.parametrize("where, value, path, reason", [
    ("material.alpha", -5, "$.objects[1].material.alpha", "must be in [0, 1]"),
    ("material.alpha", math.nan, "$.objects[1].material.alpha", "finite"),
    ("material.alpha", "half", "$.objects[1].material.alpha", "must be a number"),
    ("material.color", (1.0, 0.0, 0.0, 1.0), "$.objects[1].material.color", "3 elements"),
    ("material", {"alpha": 1}, "$.objects[1].material", "must be a MaterialSpec"),
    ("transform.scale", (1.0, 0.0, 1.0), "$.objects[1].transform.scale[1]", "must be > 0"),
    ("mesh.params", {"radius": -1.0}, "$.objects[1].mesh", ""),
])
def test_in_memory_values_are_checked_as_in_a_file(where, value, path, reason):
    project = _showcase()
    target = project.objects[1]
    *parents, last = where.split(".")
    for name in parents:
        target = getattr(target, name)
    setattr(target, last, value)
    with pytest.raises(planefx.ProjectError) as e:
        planefx.render(project, size=SMALL)
    assert e.value.file.endswith("showcase.json (in memory)")
    assert e.value.json_path.startswith(path) and reason in e.value.reason, str(e.value)


def test_numpy_values_in_the_model_render_as_their_numbers():
    project = _showcase()
    plain, _ = planefx.render(project, size=SMALL)
    project.objects[1].material.color = np.asarray(project.objects[1].material.color,
                                                   dtype=np.float32)
    project.camera.eye = np.asarray(project.camera.eye)
    image, _ = planefx.render(copy.deepcopy(project), size=SMALL)
    assert np.abs(image.astype(int) - plain).max() <= 1


@pytest.mark.parametrize("kwargs, error, words", [
    ({"size": "640x360"}, TypeError, "size: must be (width, height)"),
    ({"size": (640.0, 360)}, TypeError, "size: must be (width, height)"),
    ({"size": (0, 360)}, ValueError, "size: width and height must be 1..16384"),
    ({"samples": 3}, ValueError, "samples: must be 0 or a power of two"),
    ({"samples": "4"}, TypeError, "samples: must be an integer"),
    ({"disable": ["glow"]}, ValueError, "disable: unknown pass 'glow' (known: opaque, "),
    ({"disable": 3}, TypeError, "disable: must be a pass name or a list"),
    ({"limits": {"pixels": 5}}, TypeError, "limits: must be a planefx.Limits"),
    ({"allow_outside_meshes": "yes"}, TypeError, "allow_outside_meshes: must be True or False"),
    ({"size": (16000, 16000)}, planefx.BudgetError,
     "over the pixels budget of 8388608 (raise it with limits=planefx.Limits(pixels=N))"),
])
def test_every_argument_is_named_when_it_is_wrong(kwargs, error, words):
    with pytest.raises(error) as e:
        planefx.render(planefx.bundled_project("opaque"), **kwargs)
    assert words in str(e.value)
    assert "--limit" not in str(e.value)


def test_disable_takes_one_name_as_a_string_and_known_plugins():
    path = planefx.bundled_project("shadow")
    _, stats = planefx.render(path, size=SMALL, disable="shadow")
    assert {p.name: p.reason for p in stats.passes}["shadow"] == "disabled on the command line"
    planefx.render(path, size=SMALL, disable=["fog"])  # a plugin this project does not use
    with pytest.raises(TypeError, match="project: must be a planefx.Project or a path"):
        planefx.render(3)


def test_a_project_budget_says_how_to_raise_it_in_python(tmp_path):
    with pytest.raises(planefx.ProjectError, match=r"limits=planefx\.Limits\(mesh_triangles=N\)"):
        planefx.render(planefx.bundled_project("showcase"), size=SMALL,
                       limits=planefx.Limits(mesh_triangles=10))


def test_a_released_renderer_refuses_to_render():
    with planefx.Renderer() as r:
        r.render(planefx.bundled_project("opaque"), size=SMALL)
    with pytest.raises(RuntimeError, match="was released"):
        r.render(planefx.bundled_project("opaque"), size=SMALL)
    with pytest.raises(ValueError, match="samples: must be 0 or a power of two up to"):
        planefx.Renderer(samples=1024)
    with pytest.raises(ValueError, match="depth: must be one of depth24, depth32f"):
        planefx.Renderer(depth="depth16")


def test_the_public_names():
    for name in ("Project", "ObjectSpec", "MeshSpec", "CameraSpec", "LightSpec",
                 "TransformSpec", "MaterialSpec", "parse_project", "check_project",
                 "save_project", "load_project", "render", "Renderer", "ProjectError",
                 "BudgetError", "Limits", "projects_dir", "bundled_project", "FrameStats"):
        assert name in dir(planefx) and name in planefx.__all__ and getattr(planefx, name)
        assert f"`planefx.{name}" in DOC or f"`{name}`" in DOC or f"{name}(" in DOC, name
    assert "annotations" not in dir(planefx)
    assert re.fullmatch(r"\d+\.\d+\.\d+.*", planefx.__version__)
    assert planefx.projects_dir() == planefx.bundled_project("showcase").parent
    with pytest.raises(KeyError, match="bundled: barbershop, gallery, mirror"):
        planefx.bundled_project("nope")
    assert set(BUILTIN_PASS_NAMES) <= set(DOC.split("`"))


def test_the_model_table_lists_every_field():
    import dataclasses
    rows = {line.split("|")[1].strip(" `").removeprefix("planefx."): line
            for line in DOC.splitlines() if line.startswith("| `") and "Spec" in line
            or line.startswith("| `planefx.Project`")}
    for cls in (planefx.Project, planefx.CameraSpec, planefx.LightSpec, planefx.ObjectSpec,
                planefx.TransformSpec, planefx.MaterialSpec):
        row = rows[cls.__name__]
        for f in dataclasses.fields(cls):
            if f.name != "schema":  # the file's "$schema", kept as it is
                assert f"`{f.name}`" in row, (cls.__name__, f.name)

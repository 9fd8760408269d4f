"""The command line, run for real in a subprocess: exit codes, one-line errors, outputs."""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

ROOT = Path(__file__).resolve().parent.parent


def planefx(*args, cwd=None, env=None):
    e = {**os.environ, **(env or {})}
    e["PYTHONPATH"] = str(ROOT)
    return subprocess.run([sys.executable, "-m", "planefx", *map(str, args)], cwd=cwd or ROOT,
                          capture_output=True, text=True, env=e, timeout=300)


def minimal(**over):
    doc = {"format": "planefx-project", "version": 1,
           "camera": {"eye": [3, 2, 4], "target": [0, 0, 0], "size": [64, 48]},
           "lights": [{"position": [2, 4, 3, 1]}],
           "objects": [{"name": "ball", "mesh": {"primitive": "sphere", "radius": 0.8}}]}
    doc.update(over)
    return doc


def test_render_writes_png_and_stats(tmp_path):
    p = tmp_path / "p.json"
    p.write_text(json.dumps(minimal()))
    r = planefx("render", p, "-o", tmp_path / "o.png", "--stats", tmp_path / "s.json",
                "--repeat", "3", "--size", "80x60")
    assert r.returncode == 0, r.stderr
    img = np.asarray(Image.open(tmp_path / "o.png"))
    assert img.shape == (60, 80, 3) and img.dtype == np.uint8
    stats = json.loads((tmp_path / "s.json").read_text())
    assert (stats["width"], stats["height"]) == (80, 60) and stats["frame_ms"] > 0
    names = [p["name"] for p in stats["passes"]]
    assert names[:4] == ["reflection", "opaque", "shadow", "transparent"]  # the chain order
    skipped = {p["name"]: p["reason"] for p in stats["passes"] if not p["ran"]}
    assert "no transparent objects" in skipped["transparent"]
    # the first frame (shader compile) said apart from the warm ones
    assert re.search(r"\(80x60; first frame \d+\.\d ms incl\. shader compile; warm frame "
                     r"\d+\.\d ms \(median of 2\)\)$", r.stdout.strip()), r.stdout
    one = planefx("render", p, "-o", tmp_path / "one.png", "--size", "80x60")
    assert re.search(r"first frame \d+\.\d ms incl\. shader compile\)$", one.stdout.strip())
    assert "warm" not in one.stdout, one.stdout


def one_line_error(r, *parts):
    assert r.returncode == 2, (r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    for part in parts:
        assert part in lines[0], lines[0]
    return lines[0]


@pytest.mark.parametrize("doc, path, reason", [
    (minimal(objects=[{"name": "a", "mesh": {"primitive": "sphere", "radius": -1}}]),
     "$.objects[0].mesh.radius", "must be > 0"),
    (minimal(camera={"eye": [1, 1, 1], "target": [0, 0, 0], "size": [-5, 4]}),
     "$.camera.size[0]", ""),
    (minimal(lights=[{"position": [0, 0, 0, 0]}]), "$.lights[0].position", ""),
    (minimal(objects=[{"name": "a", "mesh": {"primitive": "box"}, "colour": [1, 0, 0]}]),
     "$.objects[0].colour", "unknown"),
    (minimal(ambient="bright"), "$.ambient", "must be a number"),
    (minimal(objects=[{"name": "a", "mesh": {"primitive": "box"}, "mirror": True}]),
     "$.objects[0].mirror", "planar"),
    (minimal(objects=[{"name": "a", "mesh": {"primitive": "box"},
                       "transform": {"scale": [1, 0, 1]}}]), "$.objects[0].transform.scale[1]", ""),
    (minimal(camera={"eye": [1, 1, 1], "target": [1, 1, 1]}), "$.camera", ""),
    (minimal(passes={"transparent": {"sort": "random"}}), "$.passes.transparent.sort", ""),
    (minimal(passes={"fog": {"density": -1}}), "$.passes.fog.density", ""),
])
def test_bad_project_exits_2_with_one_line_and_writes_nothing(tmp_path, doc, path, reason):
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(doc))
    out = tmp_path / "o.png"
    r = planefx("render", p, "-o", out, "--stats", tmp_path / "s.json")
    one_line_error(r, str(p), path, reason)
    assert sorted(x.name for x in tmp_path.iterdir()) == ["bad.json"]


def test_nan_and_invalid_json(tmp_path):
    p = tmp_path / "nan.json"
    p.write_text(json.dumps(minimal()).replace('"radius": 0.8', '"radius": NaN'))
    one_line_error(planefx("render", p, "-o", tmp_path / "o.png"), "$.objects[0].mesh.radius")
    p.write_text(json.dumps(minimal()).replace('"radius": 0.8', '"radius": Infinity'))
    one_line_error(planefx("render", p, "-o", tmp_path / "o.png"), "$.objects[0].mesh.radius")
    p.write_text('{"format": "planefx-project",\n  "version": 1,,}')
    one_line_error(planefx("reference", p, "-o", tmp_path / "o.png"), "line 2 column", "not valid JSON")
    one_line_error(planefx("render", tmp_path / "missing.json", "-o", tmp_path / "o.png"),
                   "missing.json", "cannot read")
    assert sorted(x.name for x in tmp_path.iterdir()) == ["nan.json"]


@pytest.mark.parametrize("args, part", [
    (["--size", "0x10"], "--size"), (["--size", "abc"], "--size"),
    (["--disable", "nosuchpass"], "unknown pass 'nosuchpass'"), (["--repeat", "0"], "--repeat"),
])
def test_bad_arguments(tmp_path, args, part):
    p = tmp_path / "p.json"
    p.write_text(json.dumps(minimal()))
    one_line_error(planefx("render", p, "-o", tmp_path / "o.png", *args), part)
    assert not (tmp_path / "o.png").exists()


def test_output_directory_must_exist(tmp_path):
    p = tmp_path / "p.json"
    p.write_text(json.dumps(minimal()))
    one_line_error(planefx("render", p, "-o", tmp_path / "no" / "o.png"), "cannot write")


def test_edit_without_display_renders_headless_and_says_where(tmp_path):
    env = {"DISPLAY": "", "WAYLAND_DISPLAY": ""}
    r = planefx("edit", cwd=tmp_path, env=env)
    assert r.returncode == 0, r.stderr
    png = tmp_path / "out" / "showcase.png"
    assert str(png) in r.stdout
    assert Image.open(png).size == (1280, 720)


def test_planefx_edit_takes_the_trust_options(tmp_path):
    """``planefx edit --limit`` / ``--allow-outside-meshes`` hold for the editor's session
    (every project it opens) and for its headless render when there is no display."""
    from dataclasses import replace

    from planefx.editor.app import make_state
    from planefx.editor.state import RecentFiles
    from planefx.passes.limits import DEFAULT_LIMITS
    (tmp_path / "m.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n")
    (tmp_path / "proj").mkdir()
    p = tmp_path / "proj" / "p.json"
    p.write_text('{"format": "planefx-project", "version": 1, "camera": {"eye": [1, 1, 1], '
                 '"target": [0, 0, 0]}, "objects": [{"name": "m", "mesh": {"file": "../m.obj"}}]}')
    small = replace(DEFAULT_LIMITS, scene_triangles=1)
    state = make_state(p, recent=RecentFiles(), limits=small, allow_outside_meshes=True)
    assert "scene_triangles budget of 1" in state.messages[-1]  # the budget, not the folder
    state = make_state(p, recent=RecentFiles(), allow_outside_meshes=True)
    assert [o.name for o in state.project.objects] == ["m"] and not state.messages
    env = {"DISPLAY": "", "WAYLAND_DISPLAY": ""}
    r = planefx("edit", p, "--limit", "scene_triangles=1", "--allow-outside-meshes",
                cwd=tmp_path, env=env)
    assert r.returncode == 2 and "scene_triangles budget of 1" in r.stderr, r.stderr
    r = planefx("edit", p, "--allow-outside-meshes", cwd=tmp_path, env=env)
    assert r.returncode == 0 and (tmp_path / "out" / "p.png").exists(), r.stderr


def test_no_command_prints_the_usage_and_the_version_is_the_package_s():
    r = planefx()
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr.startswith("usage: planefx") and "render" in r.stderr
    r = planefx("--bogus")
    assert r.returncode == 2 and "planefx: planefx:" not in r.stderr
    assert r.stderr.startswith("planefx: ") and r.stderr.count("\n") == 1
    import planefx as package
    r = planefx("--version")
    assert r.returncode == 0 and r.stdout.strip() == f"planefx {package.__version__}"

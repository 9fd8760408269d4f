"""Bad textures: one line naming $.objects[i].material.texture, before pixels are decoded."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from planefx.editor.project import ProjectError, load_project
from planefx.passes.limits import Limits

ROOT = Path(__file__).resolve().parents[2]


def project(tmp_path, texture, **material) -> Path:
    doc = {"format": "planefx-project", "version": 1,
           "camera": {"eye": [3, 2, 4], "target": [0, 0, 0], "size": [32, 24]},
           "objects": [{"name": "box", "mesh": {"primitive": "box"},
                        "material": {"texture": texture, **material}}]}
    path = tmp_path / "in" / "p.json"
    path.parent.mkdir(exist_ok=True)
    path.write_text(json.dumps(doc))
    return path


def refused(path, limits=None) -> str:
    with pytest.raises(ProjectError) as e:
        load_project(path, **({"limits": limits} if limits else {}))
    line = str(e.value)
    assert "\n" not in line and "$.objects[0].material.texture" in line, line
    return line


def png(path: Path, w: int, h: int) -> Path:
    Image.fromarray(np.zeros((h, w, 4), np.uint8), "RGBA").save(path)
    return path


def test_missing_outside_and_not_an_image(tmp_path):
    (tmp_path / "secret.png").write_bytes(b"x")
    assert "No such file" in refused(project(tmp_path, "nope.png"))
    assert "outside the project's folder" in refused(project(tmp_path, "../secret.png"))
    (tmp_path / "in").mkdir(exist_ok=True)
    (tmp_path / "in" / "t.png").write_text("not an image")
    assert "not a PNG or JPEG" in refused(project(tmp_path, "t.png"))
    Image.new("RGB", (4, 4)).save(tmp_path / "in" / "t.gif")
    assert "GIF image" in refused(project(tmp_path, "t.gif"))


def test_over_the_budgets_before_decoding(tmp_path):
    (tmp_path / "in").mkdir(exist_ok=True)
    png(tmp_path / "in" / "big.png", 300, 200)
    assert "texture_pixels budget" in refused(project(tmp_path, "big.png"),
                                              Limits(texture_pixels=50_000))
    assert "texture_bytes budget" in refused(project(tmp_path, "big.png"),
                                             Limits(texture_bytes=100))


def test_bad_wrap_and_filter(tmp_path):
    (tmp_path / "in").mkdir(exist_ok=True)
    png(tmp_path / "in" / "t.png", 2, 2)
    with pytest.raises(ProjectError, match=r"\$\.objects\[0\]\.material\.wrap"):
        load_project(project(tmp_path, "t.png", wrap="mirror"))
    with pytest.raises(ProjectError, match=r"\$\.objects\[0\]\.material\.filter"):
        load_project(project(tmp_path, "t.png", filter="cubic"))


def test_the_cli_says_one_line_and_exits_2(tmp_path):
    path = project(tmp_path, "nope.png")
    r = subprocess.run([sys.executable, "-m", "planefx", "render", str(path), "-o",
                        str(tmp_path / "o.png")], capture_output=True, text=True,
                       env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}, timeout=300)
    assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stderr
    assert not (tmp_path / "o.png").exists()

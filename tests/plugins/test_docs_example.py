"""docs/plugins.md's example really works: its plugin file and project snippet, run as written."""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np

from planefx import reference
from planefx.passes.discovery import PLUGIN_PATH_ENV, discover
from plugscenes import BOX, FLOOR, SIZE, SPHERE, dilate, frame, project_dict, without_plugins

DOC = Path(__file__).resolve().parents[2] / "docs" / "plugins.md"


def blocks(lang):
    return re.findall(rf"```{lang}\n(.*?)```", DOC.read_text(), flags=re.S)


def test_tint_example_from_the_docs(tmp_path, make_renderer):
    (tmp_path / "tint.py").write_text(blocks("python")[0])
    passes_json = json.loads(blocks("json")[0])["passes"]
    reg = discover([tmp_path], entry_points=False)
    assert reg.names() == ["tint"] and reg.problems == []
    fr = frame([FLOOR, BOX, SPHERE], plugins=passes_json)
    passes, problems = reg.instantiate(fr.passes.plugins)
    assert problems == []
    img, stats = make_renderer(extra_passes=passes).render(fr)
    assert {p.name: p.ran for p in stats.passes}["tint"]
    plain, _ = make_renderer().render(without_plugins(fr))
    ref = reference.render(without_plugins(fr))
    box = (ref.item == [it.name for it in fr.items].index("box")) & ref.interior_mask()
    assert box.sum() > 100
    s = passes[0].settings
    want = np.floor(255 * (s["strength"] * np.array(s["color"])
                           + (1 - s["strength"]) * plain[box] / 255.0) + 0.5)
    assert np.abs(img[box].astype(int) - want).max() <= 1
    on_box = ref.item == [it.name for it in fr.items].index("box")
    rest = ~dilate(on_box, 1)
    assert np.array_equal(img[rest], plain[rest])


def test_usage_block_runs(tmp_path):
    """The public-API snippet, run as a user would: a fresh process, the plugin on the path."""
    (tmp_path / "plugins").mkdir()
    (tmp_path / "plugins" / "tint.py").write_text(blocks("python")[0])
    data = project_dict([FLOOR, BOX], plugins={**json.loads(blocks("json")[0])["passes"],
                                               "smoke": {"enabled": True}})
    (tmp_path / "my_project.json").write_text(json.dumps(data))
    usage = blocks("python")[1] + (
        "\nassert image.shape == (%d, %d, 3)" % (SIZE[1], SIZE[0])
        + "\nassert {p.name: p.ran for p in stats.passes}['tint']\n")
    proc = subprocess.run([sys.executable, "-c", usage], cwd=tmp_path, capture_output=True,
                          text=True, timeout=120,
                          env={**os.environ, PLUGIN_PATH_ENV: str(tmp_path / "plugins")})
    assert proc.returncode == 0, proc.stderr
    assert "plugin pass 'smoke' is not installed" in proc.stdout


def _install(tmp_path, py_block: int, glsl_block: int, stem: str):
    """The page's plugin file and its .glsl file, side by side in a plugin folder."""
    (tmp_path / f"{stem}.py").write_text(blocks("python")[py_block])
    (tmp_path / f"{stem}.glsl").write_text(blocks("glsl")[glsl_block])
    reg = discover([tmp_path], entry_points=False)
    assert reg.names() == [stem] and reg.problems == []
    return reg


def test_vignette_example_from_the_docs(tmp_path, make_renderer):
    reg = _install(tmp_path, 2, 0, "vignette")
    fr = frame([FLOOR, BOX, SPHERE], plugins={"vignette": {"strength": 0.8}})
    passes, problems = reg.instantiate(fr.passes.plugins)
    img, stats = make_renderer(extra_passes=passes).render(fr)
    assert {p.name: p.ran for p in stats.passes}["vignette"]
    plain, _ = make_renderer().render(without_plugins(fr))
    w, h = SIZE
    u = 2 * (np.arange(w) + 0.5) / w - 1
    v = 2 * (np.arange(h) + 0.5) / h - 1
    k = 1 - 0.8 * (u[None, :] ** 2 + v[:, None] ** 2) / 2
    want = np.floor(plain * k[..., None] + 0.5)
    assert np.abs(img - want).max() <= 1
    assert img[0, 0].max() < 0.3 * plain[0, 0].max()  # the corners darkened


def test_desaturate_example_from_the_docs(tmp_path, make_renderer):
    reg = _install(tmp_path, 3, 1, "desaturate")
    fr = frame([FLOOR, BOX, SPHERE], plugins={"desaturate": {"amount": 0.75}})
    passes, _ = reg.instantiate(fr.passes.plugins)
    r = make_renderer(extra_passes=passes)
    img, _ = r.render(fr)
    assert r.chain.reads.copies == [("desaturate", "color")]
    plain, _ = make_renderer().render(without_plugins(fr))
    c = plain / 255.0
    grey = c @ np.array([0.2126, 0.7152, 0.0722])
    want = np.floor(255 * (0.25 * c + 0.75 * grey[..., None]) + 0.5)
    assert np.abs(img - want).max() <= 1

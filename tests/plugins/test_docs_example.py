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

"""``planefx bench``: a short run works and writes what docs/bench.md describes (not how fast)."""
from __future__ import annotations

import csv
import io
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
from PIL import Image

from planefx.bench import metrics, pareto, run, sweep
from planefx.passes import gl
from planefx.passes.glstate import BASELINE, read_back

ROOT = Path(__file__).resolve().parents[2]


def test_quick_run_writes_csv_json_png(gl_ctx, tmp_path):
    err = io.StringIO()
    _ = gl_ctx.error
    code = run.run_bench([ROOT / "projects" / "showcase.json"], tmp_path / "out", quick=True,
                           stream=err, ctx=gl_ctx)
    assert code == 0
    assert gl_ctx.error == "GL_NO_ERROR"
    assert read_back() == BASELINE
    gl.glBindFramebuffer(gl.FRAMEBUFFER, 0)
    out = tmp_path / "out"

    rows = list(csv.DictReader((out / "bench.csv").open()))
    assert rows and tuple(rows[0].keys()) == run.COLUMNS
    assert {r["group"] for r in rows} == {"default", "msaa", "depth"}
    for r in rows:
        assert r["project"] == "showcase"
        assert float(r["time_ratio"]) > 0 and float(r["baseline_ms"]) > 0
        for k in ("mae_point", "off_point", "off_interior", "mae_ss", "off_ss"):
            assert 0.0 <= float(r[k]) <= 1.0
        assert r["pareto"] in ("True", "False")
        assert "opaque" in r["passes"].split("+")
    assert any(r["pareto"] == "True" for r in rows)
    # samples 0 is the SPEC image: it matches the point reference on non-edge pixels
    default = next(r for r in rows if r["group"] == "default")
    assert float(default["off_interior"]) < 0.01

    doc = json.loads((out / "bench.json").read_text())
    assert doc["format"] == "planefx-bench" and doc["quick"] is True
    assert doc["columns"] == list(run.COLUMNS)
    assert len(doc["rows"]) == len(rows)
    assert doc["projects"][0]["project"] == "showcase"
    assert doc["projects"][0]["pareto"]

    png = Image.open(out / "bench.png")
    assert png.mode == "RGB" and png.size[0] >= 400
    assert len(np.unique(np.asarray(png).reshape(-1, 3), axis=0)) > 2  # something was drawn

    text = err.getvalue()
    assert "\r" in text and "bench [" in text and f"{len(rows) + 1}/{len(rows) + 1}" in text


def test_cli_bench_quick(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "planefx", "bench",
                           str(ROOT / "projects" / "opaque.json"), "--out", str(tmp_path),
                           "--quick"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert {p.name for p in tmp_path.iterdir()} >= {"bench.csv", "bench.json", "bench.png"}
    assert "Pareto front" in proc.stdout


def test_cli_bench_bad_project_exits_2(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "planefx", "bench", str(tmp_path / "nope.json"),
                           "--out", str(tmp_path / "o"), "--quick"], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert "nope.json" in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "o").exists()


def test_pareto_front():
    rows = [{"time_ratio": t, "mae_ss": e, "group": "g", "setting": str(i), "image": str(i)}
            for i, (t, e) in enumerate([(1.0, 0.5), (2.0, 0.2), (2.5, 0.3), (0.5, 0.9),
                                        (1.0, 0.6), (2.0, 0.2)])]
    pareto.mark_pareto(rows)
    assert [r["pareto"] for r in rows] == [True, True, False, True, False, True]


def test_identical_images_are_one_point_led_by_the_project_setting():
    rows = [{"time_ratio": t, "mae_ss": 0.3, "group": g, "setting": g + str(t), "image": "same"}
            for t, g in [(1.2, "offset"), (1.0, "offset"), (1.1, "default")]]
    rows.append({"time_ratio": 1.05, "mae_ss": 0.4, "group": "sort", "setting": "x",
                 "image": "other"})
    pareto.mark_pareto(rows)
    assert [r["pareto"] for r in rows] == [False, False, True, True]  # median 1.1 vs 1.05
    assert "same image as 'default1.1'" in rows[0]["notes"]


def test_resample_and_box_filter():
    img = np.arange(2 * 3 * 3, dtype=np.uint8).reshape(2, 3, 3)
    up = metrics.resample_to(img, (6, 4))
    assert up.shape == (4, 6, 3) and (up[::2, ::2] == img).all() and (up[1::2, 1::2] == img).all()
    assert (metrics.resample_to(up, (3, 2)) == img).all()
    assert metrics.box_down(np.ones((4, 4, 1)) * [[0], [2], [0], [2]], 2).ravel().tolist() == [1] * 4


def test_errors_metrics():
    a = np.zeros((2, 2, 3), dtype=np.uint8)
    b = a.copy()
    b[0, 0] = (3, 0, 0)   # off by 3 > 2
    b[1, 1] = (2, 2, 2)   # off by 2: not counted as off
    mae, off = metrics.errors(b, a)
    assert abs(mae - (3 + 6) / (12 * 255)) < 1e-12 and off == 0.25


def test_settings_skip_what_a_scene_lacks():
    from planefx.editor.build import build_frame
    from planefx.editor.project import load_project
    frame = build_frame(load_project(ROOT / "projects" / "opaque.json"))
    groups = {s.group for s in sweep.settings_for(frame, max_samples=4)}
    assert groups == {"default", "resolution", "msaa", "depth"}  # no sort/offset/stencil rows
    assert all(s.samples <= 4 for s in sweep.settings_for(frame, max_samples=4))

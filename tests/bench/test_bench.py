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

from planefx.bench import metrics, output, run
from planefx.passes import gl
from planefx.passes.glstate import BASELINE, read_back

ROOT = Path(__file__).resolve().parents[2]


def test_quick_run_writes_csv_json_md_png_svg(gl_ctx, tmp_path):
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
    assert rows and tuple(rows[0].keys()) == output.COLUMNS
    assert {r["group"] for r in rows} == {"default", "msaa", "depth"}
    for r in rows:
        assert r["project"] == "showcase"
        assert float(r["baseline_ms"]) > 0 and float(r["cpu_baseline_ms"]) > 0
        for clock in ("ratio", "cpu"):
            lo, mid, hi = (float(r[k]) for k in ({"ratio": ("ratio_lo", "time_ratio", "ratio_hi"),
                                                  "cpu": ("cpu_lo", "cpu_ratio", "cpu_hi")}[clock]))
            assert 0 < lo <= mid <= hi
        assert int(r["rounds"]) == run.QUICK_PLAN.rounds
        for k in ("mae_point", "off_point", "off_interior", "mae_ss", "off_ss"):
            assert 0.0 <= float(r[k]) <= 1.0
        assert r["pareto"] in ("True", "False")
        assert "opaque" in r["passes"].split("+")
    assert any(r["pareto"] == "True" for r in rows)
    # samples 0 is the SPEC image: it matches the point reference on non-edge pixels
    default = next(r for r in rows if r["group"] == "default")
    assert float(default["off_interior"]) < 0.01

    doc = json.loads((out / "bench.json").read_text())
    assert doc["format"] == "planefx-bench" and doc["version"] == 2 and doc["quick"] is True
    assert doc["columns"] == list(output.COLUMNS)
    assert doc["clock"] == run.resolve_clock("auto", doc["gl_renderer"])
    assert len(doc["rows"]) == len(rows)
    assert doc["projects"][0]["project"] == "showcase"
    assert doc["projects"][0]["pareto"] and doc["projects"][0]["truth"] == []
    assert doc["plan"]["rounds"] == run.QUICK_PLAN.rounds and "before" in doc["load"]

    md = (out / "bench.md").read_text()
    assert "## showcase" in md and "| point | settings | time ratio [95 %] |" in md

    png = Image.open(out / "bench.png")
    assert png.mode in ("RGB", "RGBA") and png.size[0] >= 800
    assert len(np.unique(np.asarray(png)[..., :3].reshape(-1, 3), axis=0)) > 2
    assert (out / "bench.svg").read_text().lstrip().startswith("<?xml")

    text = err.getvalue()  # not a terminal: no bar, no carriage returns, a line per project
    assert "\r" not in text
    assert "bench: showcase: 3 settings" in text and "about" in text.splitlines()[0]


def test_cli_bench_quick(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "planefx", "bench",
                           str(ROOT / "projects" / "opaque.json"), "--out", str(tmp_path),
                           "--quick"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert {p.name for p in tmp_path.iterdir()} >= {"bench.csv", "bench.json", "bench.md",
                                                    "bench.png", "bench.svg"}
    assert "Pareto front" in proc.stdout and "\r" not in proc.stderr


def test_cli_bench_bad_project_exits_2(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "planefx", "bench", str(tmp_path / "nope.json"),
                           "--out", str(tmp_path / "o"), "--quick"], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert "nope.json" in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "o").exists()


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


def test_cli_bench_bad_arguments_exit_2(tmp_path):
    for args, says in ((["--rounds", "0"], "--rounds: must be 1..99"),
                       (["--out", "/proc/nope"], "--out: cannot create")):
        proc = subprocess.run([sys.executable, "-m", "planefx", "bench", "--quick", *args,
                               str(ROOT / "projects" / "opaque.json")], cwd=ROOT,
                              capture_output=True, text=True, timeout=120)
        assert proc.returncode == 2, proc.stderr
        assert says in proc.stderr and "Traceback" not in proc.stderr
        assert len(proc.stderr.strip().splitlines()) == 1


def test_auto_clock_is_cpu_for_a_software_rasterizer_only():
    assert run.resolve_clock("auto", "llvmpipe (LLVM 15.0.6, 256 bits)") == "cpu"
    assert run.resolve_clock("auto", "NVIDIA GeForce RTX 3060/PCIe/SSE2") == "wall"
    assert run.resolve_clock("auto", None) == "wall"
    assert run.resolve_clock("wall", "llvmpipe") == "wall"

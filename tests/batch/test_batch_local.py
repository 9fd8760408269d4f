"""``planefx batch`` with the local engine (a pool of real worker processes, real GL):
bad command lines, failures that do not stop the batch, resuming, --check, --strict, a
worker killed mid-batch."""
from __future__ import annotations

import fcntl
import hashlib
import os
import pty
import struct
import subprocess
import sys
import termios

import numpy as np
import pytest

from batchtools import (PLUGINS, ROOT, batch, hang_folder, kill_mid_batch, manifest, pixels,
                        planefx, sphere, write_project)


def one_line(code, err, *parts):
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    for part in parts:
        assert part in lines[0], lines[0]


@pytest.mark.parametrize("extra, part", [
    (["--workers", "0"], "--workers: must be >= 1"),
    (["--workers", "two"], "invalid int value"),
    (["--samples", "-1"], "--samples: must be 0 or a power of two"),
    (["--samples", "3"], "--samples: must be 0 or a power of two (1, 2, 4, ...), got 3"),
    (["--samples", "64"], "--samples: must be 0 or a power of two up to 4 (GL_MAX_SAMPLES"),
    (["--size", "0x5"], "--size"),
    (["--size", "4096x4096"], "--size 4096x4096: 4096x4096 x 1 sample(s) = 16777216 pixels, "
                              "over the pixels budget"),
    (["--size", "2048x2048", "--samples", "4"], "over the pixels budget"),
    (["--timeout", "0"], "--timeout: seconds > 0, got 0"),
    (["--timeout", "nan"], "--timeout: seconds > 0, got nan"),
    (["--max-mean", "0.1"], "--max-mean: only with --check"),
    (["--tolerance", "0.1"], "--tolerance: only with --check"),
    (["--check", "nowhere", "--tolerance", "2"], "--tolerance: a fraction in [0, 1]"),
    (["--check", "nowhere"], "--check: nowhere: no such folder"),
    (["--address", "tcp://127.0.0.1:1"], "--address: only with --engine dask"),
    (["--disable", "glow"], "--disable: unknown pass 'glow'"),
    (["--engine", "spark"], "invalid choice"),
])
def test_bad_options_exit_2_with_one_line_and_write_nothing(tmp_path, extra, part):
    write_project(tmp_path / "in", "a")
    code, _, err = batch(tmp_path / "in", "--out", tmp_path / "out", *extra)
    one_line(code, err, part)
    assert not (tmp_path / "out").exists()


def test_bad_inputs_exit_2_with_one_line_and_write_nothing(tmp_path):
    out = tmp_path / "out"
    (tmp_path / "empty").mkdir()
    one_line(*batch(tmp_path / "nope.json", "--out", out)[::2], "nope.json: no such file")
    one_line(*batch(tmp_path / "empty", "--out", out)[::2], "no *.json project files")
    a1, a2 = write_project(tmp_path / "x", "a"), write_project(tmp_path / "y", "a")
    one_line(*batch(a1, a2, "--out", out)[::2], "would both write a.png")
    (tmp_path / "file").write_text("")
    one_line(*batch(a1, "--out", tmp_path / "file")[::2], "--out", "not a folder")
    assert not out.exists()


def test_a_failing_project_is_reported_and_the_rest_render_then_resume(tmp_path):
    src, out = tmp_path / "in", tmp_path / "out"
    write_project(src, "a")
    write_project(src, "b", objects=[sphere(color=(0.2, 0.9, 0.3))])
    (src / "c.json").write_text('{"format": "planefx-project", ')
    code, stdout, err = batch(src, "--out", out, "--workers", "2")
    assert code == 1
    assert "c.json: line 1 column" in err and "not valid JSON" in err, err
    assert "2 rendered, 0 current, 1 failed" in stdout
    lines = manifest(out)
    assert set(lines) == {"a.png", "b.png", "c.png"}
    for name in ("a.png", "b.png"):
        line = lines[name]
        assert line["error"] is None and line["frame_ms"] > 0
        assert {p["name"] for p in line["passes"]} >= {"opaque", "shadow"}
        assert len(line["input_sha256"]) == 64 and line["options"]["samples"] == 0
        assert line["output_sha256"] == hashlib.sha256((out / name).read_bytes()).hexdigest()
        assert pixels(out / name).shape == (48, 64, 3)
    assert lines["c.png"]["error"].startswith(str(src / "c.json"))
    assert lines["c.png"]["output_sha256"] is None and not (out / "c.png").exists()
    assert not [f for f in os.listdir(out) if f.endswith(".tmp")]

    # again: a and b are current; c is tried again (and fails again)
    code, stdout, err = batch(src, "--out", out)
    assert code == 1 and "0 rendered, 2 current, 1 failed" in stdout
    assert manifest(out)["a.png"] == lines["a.png"]
    # fixed c, a changed project b, a deleted output a: those three render
    write_project(src, "c")
    write_project(src, "b", objects=[sphere(color=(0.9, 0.2, 0.3))])
    (out / "a.png").unlink()
    code, stdout, _ = batch(src, "--out", out)
    assert code == 0 and "3 rendered, 0 current, 0 failed" in stdout
    again = manifest(out)
    assert again["b.png"]["input_sha256"] != lines["b.png"]["input_sha256"]
    assert again["b.png"]["output_sha256"] != lines["b.png"]["output_sha256"]
    assert again["a.png"]["output_sha256"] == lines["a.png"]["output_sha256"]
    # other render options: nothing is current
    code, stdout, _ = batch(src, "--out", out, "--size", "32x24")
    assert code == 0 and "3 rendered, 0 current" in stdout
    assert pixels(out / "a.png").shape == (24, 32, 3)


def test_a_mesh_file_is_part_of_the_inputs(tmp_path):
    src, out = tmp_path / "in", tmp_path / "out"
    obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"
    (src / "meshes").mkdir(parents=True)
    (src / "meshes" / "t.obj").write_text(obj)
    write_project(src, "m", objects=[{"name": "t", "mesh": {"file": "meshes/t.obj"}}])
    assert batch(src, "--out", out)[0] == 0
    first = manifest(out)["m.png"]
    (src / "meshes" / "t.obj").write_text(obj.replace("v 0 0 1", "v 0 0 2"))
    code, stdout, _ = batch(src, "--out", out)
    assert code == 0 and "1 rendered" in stdout
    assert manifest(out)["m.png"]["input_sha256"] != first["input_sha256"]


def test_check_against_golden_images(tmp_path):
    src, golden, out = tmp_path / "in", tmp_path / "golden", tmp_path / "out"
    write_project(src, "a")
    write_project(src, "b", objects=[sphere(color=(0.2, 0.9, 0.3))])
    assert batch(src, "--out", golden)[0] == 0
    code, stdout, err = batch(src, "--out", out, "--check", golden)
    assert code == 0, err
    assert "0 failed the check" in stdout
    for line in manifest(out).values():
        assert line["ok"] is True and line["mismatch_fraction"] == 0
        assert line["compared_pixels"] > 1000 and line["check_error"] is None

    img = pixels(golden / "b.png").copy()
    img[10:30, 20:40] = (255, 0, 255)
    from planefx.editor.files import save_png
    save_png(img, golden / "b.png")
    (golden / "a.png").unlink()
    # b and a are current (not rendered again) but checked again: both fail
    code, stdout, err = batch(src, "--out", out, "--check", golden, "--tolerance", "0.01")
    assert code == 1 and "0 rendered, 2 current" in stdout and "2 failed the check" in stdout
    lines = manifest(out)
    assert lines["b.png"]["ok"] is False and lines["b.png"]["mismatch_fraction"] > 0.01
    assert "differ from" in err and "by more than 2/255" in err, err
    assert lines["a.png"]["ok"] is False and "no golden image" in lines["a.png"]["check_error"]
    # a tolerance above the mismatch lets b pass; without --check the check fields go
    frac = lines["b.png"]["mismatch_fraction"]
    code, _, _ = batch(src / "b.json", "--out", out, "--check", golden, "--tolerance", frac)
    assert code == 0
    assert batch(src, "--out", out)[0] == 0
    assert "ok" not in manifest(out)["b.png"]


def test_strict_fails_a_project_whose_plugin_is_missing(tmp_path):
    src = tmp_path / "in"
    write_project(src, "p", passes={"nosuch": {}})
    code, _, err = batch(src, "--out", tmp_path / "lax")
    assert code == 0 and "plugin pass 'nosuch' is not installed" in err
    code, _, err = batch(src, "--out", tmp_path / "strict", "--strict")
    assert code == 1
    line = manifest(tmp_path / "strict")["p.png"]
    assert line["error"] == f"{src / 'p.json'}: --strict: plugin pass 'nosuch': not installed"


def test_a_plugin_disabled_in_one_project_runs_in_the_next(tmp_path, monkeypatch):
    """The chain disables a failing plugin for good; the worker then starts the next project
    on a fresh renderer, so its image is the one ``planefx render`` gives."""
    monkeypatch.setenv("PLANEFX_PLUGIN_PATH", str(PLUGINS))
    src, out = tmp_path / "in", tmp_path / "out"
    write_project(src, "a", objects=[sphere("boom")], passes={"touchy": {}})
    b = write_project(src, "b", passes={"touchy": {}})
    code, _, err = batch(src, "--out", out, "--workers", "1")
    assert code == 0, err
    lines = manifest(out)
    assert lines["a.png"]["worker"] == lines["b.png"]["worker"]
    touchy = {line["output"]: [p for p in line["passes"] if p["name"] == "touchy"][0]
              for line in lines.values()}
    assert touchy["a.png"]["reason"].startswith("disabled: raised RuntimeError: boom")
    assert touchy["b.png"]["ran"] is True
    r = planefx("render", b, "-o", tmp_path / "b.png", env={"PLANEFX_PLUGIN_PATH": str(PLUGINS)})
    assert r.returncode == 0, r.stderr
    assert np.array_equal(pixels(tmp_path / "b.png"), pixels(out / "b.png"))
    assert (tmp_path / "b.png").read_bytes() == (out / "b.png").read_bytes()


def test_a_worker_killed_mid_batch_is_reported_and_replaced(tmp_path):
    """One worker; the third project's worker is killed (SIGKILL) while rendering it: that
    project is reported as crashed, a new worker renders the rest."""
    src, out, pidfile = tmp_path / "in", tmp_path / "out", tmp_path / "hang.pid"
    hang_folder(src, pidfile)
    pid, r = kill_mid_batch(pidfile, src, "--out", out, "--workers", "1",
                            env={"PLANEFX_PLUGIN_PATH": str(PLUGINS)})
    stderr = r.stderr
    assert r.returncode == 1, stderr
    assert "4 rendered, 0 current, 1 failed" in r.stdout
    lines = manifest(out)
    crashed = lines["c.png"]
    assert crashed["error"] == (f"{src / 'c.json'}: the worker rendering it crashed "
                                f"(killed by SIGKILL); not rendered")
    assert crashed["worker"].endswith(f":{pid}")
    assert crashed["error"] in stderr and "Traceback" not in stderr
    workers = {lines[f"{n}.png"]["worker"] for n in "abde"}
    assert len(workers) == 2 and crashed["worker"] in workers  # a, b before; d, e after
    assert all(lines[f"{n}.png"]["error"] is None for n in "abde")
    # resuming renders just the crashed project (the hang plugin now lets it through)
    r = planefx("batch", src, "--out", out, env={"PLANEFX_PLUGIN_PATH": str(PLUGINS)})
    assert r.returncode == 0 and "1 rendered, 4 current, 0 failed" in r.stdout, r.stderr
    assert manifest(out)["c.png"]["error"] is None


def test_a_progress_bar_on_a_terminal_only(tmp_path):
    """stderr a terminal: tqdm's bar; the tests above (stderr a pipe) see none."""
    write_project(tmp_path / "in", "a")
    leader, follower = pty.openpty()
    # a terminal of 24 x 100 (tqdm draws nothing on one of size 0 x 0, as openpty makes it)
    fcntl.ioctl(follower, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    r = subprocess.run([sys.executable, "-m", "planefx", "batch", tmp_path / "in", "--out",
                        tmp_path / "out"], cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)},
                       stdout=subprocess.PIPE, stderr=follower, timeout=300)
    os.close(follower)
    seen = b""
    try:
        while chunk := os.read(leader, 65536):
            seen += chunk
    except OSError:  # the terminal's other end is closed: everything is read
        pass
    os.close(leader)
    assert r.returncode == 0
    assert b"1/1" in seen and b"100%" in seen and b"project" in seen, seen
    assert b"1 rendered" in r.stdout


def test_trust_options_mesh_paths_and_budgets(tmp_path):
    """SPEC "Limits and trust" holds for batch as for render: a mesh outside the project's
    folder is refused unless --allow-outside-meshes, a budget is named and can be raised."""
    import trimesh
    trimesh.creation.icosphere(subdivisions=1, radius=0.6).export(tmp_path / "ball.obj")
    inside = write_project(tmp_path / "in", "inside")
    outside = write_project(tmp_path / "in", "outside", objects=[
        {"name": "ball", "mesh": {"file": str(tmp_path / "ball.obj")}}])
    code, _, err = batch(inside, outside, "--out", tmp_path / "out", "--workers", "1")
    lines = manifest(tmp_path / "out")
    assert code == 1 and lines["inside.png"]["error"] is None
    assert "outside the project's folder" in lines["outside.png"]["error"]
    code, _, _ = batch(outside, "--out", tmp_path / "out2", "--workers", "1",
                       "--allow-outside-meshes")
    assert code == 0 and manifest(tmp_path / "out2")["outside.png"]["error"] is None
    code, _, err = batch(inside, "--out", tmp_path / "out3", "--workers", "1",
                         "--limit", "pixels=1000")
    error = manifest(tmp_path / "out3")["inside.png"]["error"]
    assert code == 1 and "over the pixels budget of 1000" in error and "--limit pixels=N" in error

"""``planefx batch`` cannot hang or read without bounds (issue 27 item 5), and says what
happened (issue 25): inputs hashed within the budgets after the folder checks, the manifest
read with bounds, a per-project timeout, options checked up front, one project unable to
change another's image, no warnings from workers, the run's first manifest line, no image
left without its line when interrupted, ``--max-mean``."""
from __future__ import annotations

import os
import signal
import time

import numpy as np
import pytest

from batchtools import (PLUGINS, batch, header, manifest, pixels, planefx, sphere,
                        start_batch, write_project)

ENV = {"PLANEFX_PLUGIN_PATH": str(PLUGINS)}
GIB = 1 << 30


def sparse(path, size: int):
    with open(path, "wb") as fh:
        fh.truncate(size)
    return path


def test_huge_and_outside_inputs_are_not_read(tmp_path):
    """A 64 GB sparse project and mesh inside the folder, a 64 GB file and a FIFO outside
    it: each project fails with its one line, quickly (hashing them would take minutes, or
    hang on the FIFO)."""
    src, out, away = tmp_path / "in", tmp_path / "out", tmp_path / "away"
    away.mkdir()
    sparse(src.mkdir() or src / "huge.json", 64 * GIB)
    sparse(src / "big.obj", 64 * GIB)
    sparse(away / "big.obj", 64 * GIB)
    os.mkfifo(away / "fifo.obj")
    for name, file in [("inside", "big.obj"), ("outside", "../away/big.obj"),
                       ("fifo", "../away/fifo.obj")]:
        write_project(src, name, objects=[{"name": "m", "mesh": {"file": file}}])
    write_project(src, "fine")
    t0 = time.monotonic()
    code, stdout, err = batch(src, "--out", out, "--workers", "1")
    assert time.monotonic() - t0 < 60
    assert code == 1 and "1 rendered, 0 current, 4 failed" in stdout, err
    lines = manifest(out)
    assert "over the project_bytes budget" in lines["huge.png"]["error"]
    assert lines["huge.png"]["input_sha256"] is None
    assert "over the mesh_bytes budget" in lines["inside.png"]["error"]
    for name in ("outside", "fifo"):
        assert "is outside the project's folder" in lines[f"{name}.png"]["error"]
    code, stdout, _ = batch(src, "--out", out, "--workers", "1")  # the hashes again: quick
    assert "0 rendered, 1 current, 4 failed" in stdout


@pytest.mark.parametrize("make, line", [
    (lambda p: os.mkfifo(p), "--out: {m}: is a named pipe (FIFO), not a regular file (only "
                             "regular files are written)"),
    (lambda p: os.symlink("/dev/zero", p), "--out: {m}: is a device, not a regular file (only "
                                           "regular files are written)"),
    (lambda p: sparse(p, 300 << 20), "{m}: 314572800 bytes, more than a manifest holds (at "
                                     "most 268435456); move it away to start afresh"),
])
def test_a_manifest_that_is_not_a_regular_file_of_sane_size(tmp_path, make, line):
    src, out = tmp_path / "in", tmp_path / "out"
    write_project(src, "a")
    out.mkdir()
    make(out / "manifest.jsonl")
    proc = start_batch(src, "--out", out)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 2, stderr
    assert stderr.strip().splitlines() == [f"planefx: {line.format(m=out / 'manifest.jsonl')}"]
    assert sorted(p.name for p in out.iterdir()) == ["manifest.jsonl"]


def _rendered_ab(tmp_path):
    """(src, out): projects a and b rendered from src into out."""
    src, out = tmp_path / "in", tmp_path / "out"
    for name in "ab":
        write_project(src, name)
    code, _, err = batch(src, "--out", out)
    assert code == 0, err
    return src, out


def test_bad_manifest_lines_are_dropped_with_one_warning(tmp_path):
    src, out = _rendered_ab(tmp_path)
    good = (out / "manifest.jsonl").read_text().splitlines()
    bad = ['{"output": "a.png", "frame_ms": NaN}', '{"output": "x.png", "wall_ms": 1e999}',
           '{"output": "y.png", "deep": ' + "[" * 5000 + "]" * 5000 + "}",
           '{"output": "z.png", "x": ' + "[" * 20 + "]" * 20 + "}", "not json", "[1, 2]"]
    (out / "manifest.jsonl").write_text("\n".join([good[0], good[2], *bad]) + "\n")
    code, stdout, err = batch(src, "--out", out)
    assert code == 0 and "1 rendered, 1 current" in stdout, err  # a's line was the NaN one
    assert err.strip().splitlines() == [
        f"planefx: {out / 'manifest.jsonl'}: 6 line(s) dropped (not a project's line: invalid "
        f"JSON, NaN or infinity, nested too deep); their projects are rendered again"]
    assert sorted(manifest(out)) == ["a.png", "b.png"]
    code, stdout, err = batch(src, "--out", out)  # and nothing of it is left to fail later
    assert code == 0 and "0 rendered, 2 current" in stdout and err == "", err


def test_a_worker_that_does_not_answer_is_killed_and_replaced(tmp_path):
    """A plugin that swallows the watchdog's exception (and SIGTERM's), one that holds the
    GIL: each project fails after --timeout, its worker killed, and the next renders."""
    src, out = tmp_path / "in", tmp_path / "out"
    write_project(src, "a", passes={"stubborn": {}})
    write_project(src, "b")
    write_project(src, "c", passes={"greedy": {}})
    write_project(src, "d")
    t0 = time.monotonic()
    r = planefx("batch", src, "--out", out, "--workers", "1", "--timeout", "10",
                "--limit", "plugin_seconds=1", env=ENV)
    assert time.monotonic() - t0 < 90
    assert r.returncode == 1 and "2 rendered, 0 current, 2 failed" in r.stdout, r.stderr
    lines = manifest(out)
    for name in "ac":
        error = lines[f"{name}.png"]["error"]
        assert error == (f"{src / (name + '.json')}: gave no answer within --timeout 10 s (its "
                         f"worker was killed); not rendered"), error
        assert error in r.stderr
    assert lines["a.png"]["worker"] != lines["b.png"]["worker"]  # replaced
    assert lines["b.png"]["error"] is None and lines["d.png"]["error"] is None
    assert sorted(p.name for p in out.iterdir()) == ["b.png", "d.png", "manifest.jsonl"]


def test_a_plugin_changing_a_cached_mesh_does_not_change_the_next_project(tmp_path):
    src, out, alone = tmp_path / "in", tmp_path / "out", tmp_path / "alone"
    write_project(src, "a", passes={"vandal": {}})
    write_project(src, "b")  # the same sphere, no plugin, rendered next by the same worker
    r = planefx("batch", src, "--out", out, "--workers", "1", env=ENV)
    assert r.returncode == 0, r.stderr
    lines = manifest(out)
    assert lines["a.png"]["worker"] == lines["b.png"]["worker"]
    code, _, err = batch(src / "b.json", "--out", alone)
    assert code == 0, err
    assert np.array_equal(pixels(out / "b.png"), pixels(alone / "b.png"))


def test_warnings_from_workers_do_not_reach_the_terminal(tmp_path):
    src, out = tmp_path / "in", tmp_path / "out"
    write_project(src, "a", passes={"noisy": {}})
    r = planefx("batch", src, "--out", out, env=ENV)
    assert r.returncode == 0 and r.stderr == "", r.stderr


def test_the_first_line_describes_the_run(tmp_path):
    from importlib.metadata import version
    src, out = tmp_path / "in", tmp_path / "out"
    write_project(src, "a")
    code, _, err = batch(src, "--out", out, "--size", "32x24", "--limit", "objects=9")
    assert code == 0, err
    head = header(out)
    assert head["version"] == version("planefx") and head["golden"] is None
    assert head["arguments"]["size"] == [32, 24] and head["arguments"]["limits"] == {
        "objects": 9}
    code, _, err = batch(src, "--out", tmp_path / "again", "--size", "32x24", "--check", out,
                         "--tolerance", "0.01", "--max-mean", "0.5")
    assert code == 0, err
    head = header(tmp_path / "again")
    assert (head["golden"], head["tolerance"], head["max_mean"]) == (str(out), 0.01, 0.5)
    assert manifest(tmp_path / "again")["a.png"]["mean_diff"] == 0.0


def _floor_and_ball(color) -> list[dict]:
    return [{"name": "floor", "mesh": {"primitive": "plane", "size": [6, 6]},
             "material": {"color": list(color)}}, sphere()]


def test_max_mean_catches_a_uniform_shift_of_one_object(tmp_path):
    """The golden's floor is 0.005 brighter (1.3/255): within the 2/255 rule everywhere,
    caught by its mean."""
    golden, src, out = tmp_path / "golden", tmp_path / "in", tmp_path / "out"
    write_project(tmp_path / "g", "a", objects=_floor_and_ball((0.605, 0.405, 0.305)))
    code, _, err = batch(tmp_path / "g", "--out", golden)
    assert code == 0, err
    write_project(src, "a", objects=_floor_and_ball((0.6, 0.4, 0.3)))
    code, _, err = batch(src, "--out", out, "--check", golden)
    assert code == 0, err
    line = manifest(out)["a.png"]
    assert line["mismatch_fraction"] == 0.0 and line["ok"] and line["mean_diff"] > 0.3, line
    code, _, err = batch(src, "--out", out, "--check", golden, "--max-mean", "0.1")
    assert code == 1 and not manifest(out)["a.png"]["ok"]
    assert f"their mean difference {line['mean_diff']:.3f}/255 (--max-mean 0.1)" in err, err


def test_interrupted_runs_leave_no_image_without_its_line(tmp_path):
    """Ctrl-C while a worker renders: exit 130, and every PNG in DIR is the one its manifest
    line names (the stopped project's image, if any, removed)."""
    src, out, pidfile = tmp_path / "in", tmp_path / "out", tmp_path / "hang.pid"
    write_project(src, "a")
    write_project(src, "b", passes={"hang": {"pidfile": str(pidfile)}})
    write_project(src, "c")
    proc = start_batch(src, "--out", out, "--workers", "1", env=ENV)
    deadline = time.monotonic() + 120
    while not pidfile.exists():
        assert proc.poll() is None and time.monotonic() < deadline, proc.communicate()
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    lines = manifest(out)
    pngs = sorted(p.name for p in out.iterdir() if p.name != "manifest.jsonl")
    assert pngs == sorted(lines) == ["a.png"], (pngs, stderr)


def test_forget_removes_an_image_its_line_does_not_name(tmp_path):
    from planefx.batch.manifest import Manifest
    from planefx.batch.run import Batch, BatchOptions, Reporter
    from planefx.batch.worker import Task
    src, out = _rendered_ab(tmp_path)
    (out / "a.png").write_bytes((out / "a.png").read_bytes() + b"\0")  # not what it names
    (out / "c.png").write_bytes((out / "b.png").read_bytes())  # no line at all
    (out / ".c.png.x1.tmp").write_bytes(b"half")
    opts = BatchOptions(inputs=[str(src)], out=out)
    b = Batch(opts, Manifest.load(out), Reporter(0))
    b.forget([Task(n, str(src / f"{n}.json"), str(out / f"{n}.png")) for n in "abc"])
    assert sorted(p.name for p in out.iterdir()) == ["b.png", "manifest.jsonl"]


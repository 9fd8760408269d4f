"""``planefx batch --engine dask`` on a real Dask local cluster (2 worker processes): the
images are byte-identical to ``planefx render``'s and the local engine's, a second run
resumes, workers keep their renderers, a worker killed mid-batch costs nothing, a project
that kills its worker is reported."""
from __future__ import annotations

import logging
import os
import subprocess
import sys

import numpy as np
import pytest

from batchtools import (PLUGINS, ROOT, batch, hang_folder, kill_mid_batch, manifest, pixels,
                        write_project)

SIZE = "96x54"


@pytest.fixture(scope="module")
def cluster():
    """A LocalCluster of 2 single-threaded worker processes that find the test plugins
    (Dask is in the test extra: no skipping when it is missing)."""
    import distributed
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("PLANEFX_PLUGIN_PATH", str(PLUGINS))  # the workers inherit it
        with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                      dashboard_address=None,
                                      silence_logs=logging.CRITICAL) as c:
            yield c


def render_cli(project, png) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "planefx", "render", project, "-o", png,
                             "--size", SIZE], cwd=ROOT, env={**os.environ,
                                                             "PYTHONPATH": str(ROOT)},
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def test_images_are_byte_identical_to_planefx_render_on_every_engine(tmp_path, cluster,
                                                                     projects_dir):
    """``planefx render`` against the local engine and the Dask cluster, on projects drawing
    every built-in pass (showcase), two mirrors (mirror) and the bundled plugins (plugins)."""
    chosen = [projects_dir / f"{n}.json" for n in ("mirror", "plugins", "showcase")]
    solo = tmp_path / "render"
    solo.mkdir()
    procs = [render_cli(p, solo / f"{p.stem}.png") for p in chosen]
    for proc in procs:
        assert proc.wait(timeout=300) == 0, proc.stderr.read()

    runs = {"local": ["--workers", "2"], "dask": ["--engine", "dask", "--address",
                                                  cluster.scheduler_address]}
    for engine, extra in runs.items():
        code, _, err = batch(*chosen, "--out", tmp_path / engine, "--size", SIZE, *extra)
        assert code == 0, err
    dask_lines = manifest(tmp_path / "dask")
    assert len({line["worker"] for line in dask_lines.values()}) == 2  # both workers rendered
    for p in chosen:
        name = f"{p.stem}.png"
        want = (solo / name).read_bytes()
        for engine in runs:
            got = tmp_path / engine / name
            assert np.array_equal(pixels(got), pixels(solo / name)), (engine, name)
            assert got.read_bytes() == want, (engine, name)


def test_a_second_run_resumes_and_workers_keep_their_renderers(tmp_path, cluster):
    src, out = tmp_path / "in", tmp_path / "out"
    for name in "abcd":
        write_project(src, name)
    address = ["--engine", "dask", "--address", cluster.scheduler_address]
    code, stdout, err = batch(src, "--out", out, *address)
    assert code == 0 and "4 rendered, 0 current" in stdout, err
    first = manifest(out)
    code, stdout, _ = batch(src, "--out", out, *address)
    assert code == 0 and "0 rendered, 4 current" in stdout
    assert manifest(out) == first
    write_project(src, "b", background=[0.3, 0.3, 0.5])
    code, stdout, _ = batch(src, "--out", out, *address)
    assert code == 0 and "1 rendered, 3 current" in stdout
    b = manifest(out)["b.png"]
    assert b["output_sha256"] != first["b.png"]["output_sha256"]
    assert b["warm"] is True  # the worker's renderer outlived the previous batch
    assert b["worker"] in {line["worker"] for line in first.values()}


def test_a_worker_killed_mid_batch_gives_its_project_to_another(tmp_path, cluster):
    """Dask runs a killed worker's task again elsewhere (the nanny restarts the worker):
    every project renders."""
    src, out, pidfile = tmp_path / "in", tmp_path / "out", tmp_path / "hang.pid"
    hang_folder(src, pidfile)
    pid, r = kill_mid_batch(pidfile, src, "--out", out, "--engine", "dask", "--address",
                            cluster.scheduler_address)
    assert r.returncode == 0, r.stderr
    assert "5 rendered, 0 current, 0 failed" in r.stdout
    lines = manifest(out)
    assert all(line["error"] is None for line in lines.values())
    c = lines["c.png"]
    assert not c["worker"].endswith(f":{pid}")
    assert c["attempts"] == 2 and {lines[f"{n}.png"]["attempts"] for n in "abde"} == {1}
    assert (f"planefx: {src / 'c.json'}: 1 worker(s) died rendering it; rendered on attempt 2 "
            f"by {c['worker']}") in r.stderr.splitlines()


def test_error_paths_read_the_same_on_every_engine(tmp_path, cluster, monkeypatch):
    """Relative inputs: the cluster at --address is sent absolute paths, its errors come
    back in the command line's terms, as the local engine's do."""
    monkeypatch.chdir(tmp_path)
    write_project(tmp_path / "in", "a")
    (tmp_path / "in" / "bad.json").write_text('{"format": "planefx-project", "version": 1}')
    errors = {}
    for engine, extra in {"local": [], "dask": ["--engine", "dask", "--address",
                                                cluster.scheduler_address]}.items():
        code, _, err = batch("in", "--out", f"out-{engine}", *extra)
        assert code == 1, err
        errors[engine] = manifest(tmp_path / f"out-{engine}")["bad.png"]["error"]
        assert err.strip().splitlines() == [errors[engine]]
    assert errors["local"] == errors["dask"] == "in/bad.json: $.camera: required field is missing"


def test_a_task_that_does_not_answer_has_its_worker_restarted(tmp_path, cluster):
    src, out = tmp_path / "in", tmp_path / "out"
    write_project(src, "a", passes={"greedy": {}})
    write_project(src, "b")
    code, stdout, err = batch(src, "--out", out, "--engine", "dask", "--address",
                              cluster.scheduler_address, "--timeout", "15")
    assert code == 1 and "1 rendered, 0 current, 1 failed" in stdout, err
    error = manifest(out)["a.png"]["error"]
    assert error.startswith(f"{src / 'a.json'}: gave no answer within --timeout 15 s (its Dask "
                            f"worker tcp://") and error.endswith("was restarted); not rendered")
    assert manifest(out)["b.png"]["error"] is None


def test_a_project_that_kills_every_worker_it_runs_on_is_reported(tmp_path):
    """On the local cluster the command starts (and stops) for the run, with Dask's
    ``allowed-failures`` 0 (default 3): the first worker killed under a project makes Dask
    give up on it. It is reported as crashing its worker, the others render (none was
    queued behind it on that worker), and no Dask log line reaches the terminal."""
    src, out, pidfile = tmp_path / "in", tmp_path / "out", tmp_path / "hang.pid"
    hang_folder(src, pidfile)
    _, r = kill_mid_batch(pidfile, src, "--out", out, "--engine", "dask", "--workers", "2",
                          env={"PLANEFX_PLUGIN_PATH": str(PLUGINS),
                               "DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES": "0"})
    assert r.returncode == 1, r.stderr
    assert "4 rendered, 0 current, 1 failed" in r.stdout
    error = f"{src / 'c.json'}: the Dask worker rendering it crashed; not rendered"
    assert manifest(out)["c.png"]["error"] == error
    assert r.stderr.strip().splitlines() == [error]

"""Helpers of the batch tests: small projects, the command run in this process or in a
subprocess, manifests and PNG pixels."""
from __future__ import annotations

import contextlib
import io
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from PIL import Image

from test_cli import ROOT, minimal, planefx  # noqa: F401  (re-exported)

PLUGINS = Path(__file__).resolve().parent / "plugins"


def write_project(folder: Path, name: str, **over) -> Path:
    """``folder/name.json``: test_cli's small sphere project (64x48), fields ``over``."""
    folder.mkdir(parents=True, exist_ok=True)
    p = folder / f"{name}.json"
    p.write_text(json.dumps(minimal(**over)))
    return p


def sphere(name: str = "ball", radius: float = 0.8, color=(0.8, 0.8, 0.8)) -> dict:
    return {"name": name, "mesh": {"primitive": "sphere", "radius": radius},
            "material": {"color": list(color)}}


def batch(*args) -> tuple[int, str, str]:
    """``planefx batch ARGS`` in this process (workers are still processes of their own):
    (exit code, stdout, stderr)."""
    from planefx.cli import main
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(["batch", *map(str, args)])
        except SystemExit as e:  # argparse's own errors
            code = e.code
    return code, out.getvalue(), err.getvalue()


def start_batch(*args, env=None) -> subprocess.Popen:
    """``python -m planefx batch ARGS`` started in a subprocess (text pipes)."""
    e = {**os.environ, "PYTHONPATH": str(ROOT), **(env or {})}
    return subprocess.Popen([sys.executable, "-m", "planefx", "batch", *map(str, args)],
                            cwd=ROOT, env=e, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def hang_folder(src: Path, pidfile: Path) -> None:
    """Projects a, b, c, d, e in ``src``; c names the ``hang`` plugin (which writes its
    worker's pid to ``pidfile``, then waits)."""
    for name in "abde":
        write_project(src, name)
    write_project(src, "c", passes={"hang": {"pidfile": str(pidfile)}})


def kill_mid_batch(pidfile: Path, *args, env=None) -> tuple[int, subprocess.CompletedProcess]:
    """Run ``planefx batch ARGS`` in a subprocess, SIGKILL the worker the ``hang`` plugin
    names in ``pidfile`` as soon as it does, let the batch finish: (pid killed, result)."""
    proc = start_batch(*args, env=env)
    try:
        deadline = time.monotonic() + 120
        while not pidfile.exists():
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "the hang plugin never ran"
            time.sleep(0.05)
        pid = int(pidfile.read_text())
        os.kill(pid, signal.SIGKILL)
        stdout, stderr = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return pid, subprocess.CompletedProcess(proc.args, proc.returncode, stdout, stderr)


def manifest(out: Path) -> dict[str, dict]:
    """``out/manifest.jsonl``'s project lines by output name (every line is one JSON
    object; the first describes the run)."""
    lines = [json.loads(t) for t in (out / "manifest.jsonl").read_text().splitlines()]
    assert list(lines[0]) == ["planefx_batch"], lines[0]
    lines = lines[1:]
    by_name = {line["output"]: line for line in lines}
    assert len(by_name) == len(lines), "one line per project"
    return by_name


def header(out: Path) -> dict:
    """The run's line of ``out/manifest.jsonl`` (its first)."""
    first = (out / "manifest.jsonl").read_text().splitlines()[0]
    return json.loads(first)["planefx_batch"]


def pixels(path: Path) -> np.ndarray:
    with Image.open(path) as img:
        assert img.mode == "RGB"
        return np.asarray(img)

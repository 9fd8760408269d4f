"""Helpers of the hostile-input tests: run the command line in this process or in a
subprocess, write projects and meshes, and check SPEC's outcome classes.

Outcome classes (SPEC "Command line", "Limits and trust"):

- *rendered*: exit 0 (or 1 with ``--strict``), the PNG written;
- *refused*: exit 2, exactly one line on stderr of at most :data:`MAX_LINE` characters, no
  traceback, nothing written.

Anything else (an exception escaping ``main``, a traceback, several lines, exit 1 without a
reason to) is a bug.
"""
from __future__ import annotations

import contextlib
import io
import json
import os
import subprocess
import sys
import traceback
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT / "tests" / "plugins") not in sys.path:  # the plugin tests' scenes, reused
    sys.path.insert(0, str(ROOT / "tests" / "plugins"))
#: the longest error line allowed ("a few hundred characters")
MAX_LINE = 400


@dataclass
class Outcome:
    code: int | None
    stdout: str
    stderr: str
    crash: str | None = None  # the traceback of an exception that escaped main()

    @property
    def lines(self) -> list[str]:
        return [ln for ln in self.stderr.splitlines() if ln.strip()]


def run_cli(*args) -> Outcome:
    """``planefx ARGS`` in this process (fast: no interpreter start), stdout and stderr
    captured; an exception escaping ``main`` is recorded, not raised."""
    from planefx import cli
    out, err = io.StringIO(), io.StringIO()
    code, crash = None, None
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = cli.main([str(a) for a in args])
        except SystemExit as e:  # argparse's usage errors
            code = e.code
        except BaseException:  # noqa: BLE001 - a bug the tests must see
            crash = traceback.format_exc()
    return Outcome(code, out.getvalue(), err.getvalue(), crash)


def run_sub(*args, env=None, cwd=None, timeout=120) -> Outcome:
    """``python -m planefx ARGS`` in a subprocess (for what could end the process)."""
    e = {**os.environ, **(env or {}), "PYTHONPATH": str(ROOT)}
    r = subprocess.run([sys.executable, "-m", "planefx", *map(str, args)], cwd=cwd or ROOT,
                       capture_output=True, text=True, env=e, timeout=timeout)
    return Outcome(r.returncode, r.stdout, r.stderr)


def refused(o: Outcome, *parts: str) -> str:
    """Assert the *refused* class; returns the line."""
    assert o.crash is None, o.crash
    assert o.code == 2, (o.code, o.stderr)
    assert len(o.lines) == 1, o.stderr
    line = o.lines[0]
    assert "Traceback" not in o.stderr and len(line) <= MAX_LINE, line
    for part in parts:
        assert part in line, line
    return line


def rendered(o: Outcome, png: Path, size=None) -> None:
    """Assert the *rendered* class."""
    assert o.crash is None, o.crash
    assert o.code == 0, (o.code, o.stderr)
    assert "Traceback" not in o.stderr, o.stderr
    assert png.is_file()
    if size is not None:
        from PIL import Image
        assert Image.open(png).size == tuple(size)


def minimal(**over) -> dict:
    doc = {"format": "planefx-project", "version": 1,
           "camera": {"eye": [3, 2, 4], "target": [0, 0, 0], "size": [32, 24]},
           "lights": [{"position": [2, 4, 3, 1]}],
           "objects": [{"name": "ball", "mesh": {"primitive": "sphere", "radius": 0.8}}]}
    doc.update(over)
    return doc


def write_project(folder: Path, doc, name: str = "p.json") -> Path:
    """``doc`` (a dict, or the text itself) as ``folder/name``."""
    folder.mkdir(parents=True, exist_ok=True)
    p = folder / name
    p.write_text(doc if isinstance(doc, str) else json.dumps(doc), encoding="utf-8")
    return p


def with_mesh(folder: Path, file: str, **over) -> Path:
    """A minimal project in ``folder`` whose one object is the mesh file ``file``."""
    return write_project(folder, minimal(objects=[{"name": "m", "mesh": {"file": file}}],
                                         **over))


def listing(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


def scene_frame(n: int = 3):
    """A small frame (floor, box, sphere: the plugin tests' scene) for in-process renders."""
    from plugscenes import BOX, FLOOR, SPHERE, frame
    return frame([FLOOR, BOX, SPHERE][:n])

"""Byte identity against another revision: images this checkout's ``passes/`` renders, compared
with those of revision REV's ``passes/`` (exported and imported as a package of its own,
``bench_floor.renderer_of_revision``), in one process and one GL context.

    PYTHONPATH=. .venv/bin/python benchmarks/identity.py [--against REV]
        every bundled project at its own size: both SHA-256s, and whether they match
    PLANEFX_IDENTITY_REV=REV PYTHONPATH=. .venv/bin/python -m pytest -p benchmarks.identity tests/passes
        every frame the tests render through ``Renderer.render`` is rendered again by REV's
        chain (the same passes, by class name; renderers with other passes are left out) and
        compared; the summary is printed at the end of the run

Frames with area lights (``radius`` or ``angle_deg`` > 0) are left out: a revision without
soft shadows renders them hard; so are frames of the physical light model (a revision
without it renders them with the seed's). REV defaults to ``main``.
"""
from __future__ import annotations

import argparse
import hashlib
import importlib
import os
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks.bench_floor import renderer_of_revision  # noqa: E402
from planefx.passes import renderer as _renderer  # noqa: E402


def _sha(img: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(img).tobytes()).hexdigest()


class Against:
    """REV's Renderer class, and the same chain of REV's passes for a renderer of this
    checkout (None when it has passes REV cannot have: plugins, test passes)."""

    def __init__(self, rev: str) -> None:
        self.rev = rev
        self._tmp = tempfile.TemporaryDirectory()
        self.Renderer = renderer_of_revision(rev, Path(self._tmp.name))
        self._package = self.Renderer.__module__.rsplit(".", 1)[0]
        self._made: dict[int, tuple] = {}

    def chain_of(self, renderer):
        hit = self._made.get(id(renderer))
        if hit is None or hit[0] is not renderer:
            passes = []
            for p in renderer.chain.passes:
                module = type(p).__module__
                if not module.startswith("planefx.passes."):
                    passes = None
                    break
                old = importlib.import_module(f"{self._package}.{module.rsplit('.', 1)[1]}")
                passes.append(getattr(old, type(p).__name__)())
            twin = None if passes is None else self.Renderer(
                ctx=renderer.ctx, passes=passes, samples=renderer.samples, depth=renderer.depth)
            hit = self._made[id(renderer)] = (renderer, twin)
        return hit[1]


def projects(rev: str) -> int:
    against = Against(rev)
    r = _renderer.Renderer()
    old = against.Renderer(ctx=r.ctx)
    from planefx.editor.build import build_frame
    from planefx.editor.project import load_project
    bad = 0
    try:
        for path in sorted((ROOT / "projects").glob("*.json")):
            frame = build_frame(load_project(path))
            if any(light.area for light in frame.lights) or frame.light_model != "seed":
                print(f"{path.name}: area lights or the physical light model "
                      f"(not comparable with {rev})")
                continue
            plugins = set(frame.passes.plugins)
            img, _ = r.render(frame, disabled=plugins)
            a = _sha(img)
            b = _sha(old.render(frame, disabled=plugins)[0])
            r.chain.tracker.force()
            bad += a != b
            print(f"{path.name}: {a[:16]} {b[:16]} {'same' if a == b else 'DIFFERENT'}"
                  f"{' (plugins off)' if plugins else ''}")
    finally:
        old.release()
        r.release()
    return 1 if bad else 0


# --- as a pytest plugin ------------------------------------------------------------------------

_STATS = {"same": 0, "differ": [], "skipped": 0}
_AGAINST: Against | None = None


def pytest_configure(config):
    global _AGAINST
    _AGAINST = Against(os.environ.get("PLANEFX_IDENTITY_REV", "main"))
    original = _renderer.Renderer.render

    def render(self, frame, **kw):
        img, stats = original(self, frame, **kw)
        twin = (None if any(light.area for light in frame.lights)
                or frame.light_model != "seed" else _AGAINST.chain_of(self))
        if twin is None:
            _STATS["skipped"] += 1
            return img, stats
        img = img.copy()
        if np.array_equal(img, twin.render(frame, **kw)[0]):
            _STATS["same"] += 1
        else:
            _STATS["differ"].append(frame.camera.size_px)
        self.chain.tracker.force()  # the twin shares the context
        return img, stats

    _renderer.Renderer.render = render


def pytest_terminal_summary(terminalreporter):
    terminalreporter.write_line(
        f"identity against {_AGAINST.rev}: {_STATS['same']} frames byte-identical, "
        f"{len(_STATS['differ'])} differ {_STATS['differ'][:10]}, {_STATS['skipped']} not "
        "compared (area lights, the physical light model, or passes the revision cannot "
        "have)")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--against", default="main", metavar="REV")
    return projects(ap.parse_args(argv).against)


if __name__ == "__main__":
    raise SystemExit(main())

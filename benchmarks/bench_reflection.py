"""Cost of the reflection pass, as a ratio to the opaque-only frame of the same run.

For ``projects/mirror.json`` (or ``--project``) with its mirror at full size and shrunk to a
small one (same centre, ``--small`` times its size), renders ``--repeat`` frames with every
pass interleaved with ``--repeat`` frames with only the opaque pass, and prints the median
reflection-pass time over the median opaque-only frame time. The small mirror's scissor keeps
the mirrored redraw to its screen rectangle (and the items that cannot show in it are not
drawn); the last row is the same small mirror with neither, to show what they save.

Usage: ``PYTHONPATH=. .venv/bin/python benchmarks/bench_reflection.py [--size 1280x720]
[--repeat 15] [--project P] [--small 0.1]``
"""
from __future__ import annotations

import argparse
import copy
import json
import statistics
from dataclasses import replace
from pathlib import Path

from planefx.editor.build import build_frame
from planefx.editor.project import parse_project
from planefx.passes.base import View
from planefx.passes.reflection import ReflectionPass
from planefx.passes.builtin import BUILTIN_PASS_NAMES, builtin_passes
from planefx.passes.renderer import Renderer

ROOT = Path(__file__).resolve().parent.parent


def _frame(data: dict, project: Path, size):
    return build_frame(parse_project(copy.deepcopy(data), str(project), project.parent), size)


def _shrunk(data: dict, name: str, factor: float) -> dict:
    out = copy.deepcopy(data)
    for o in out["objects"]:
        if o["name"] == name:
            scale = o.setdefault("transform", {}).get("scale", [1.0, 1.0, 1.0])
            o["transform"]["scale"] = [factor * s for s in scale]
    return out


class UnscissoredReflection(ReflectionPass):
    """The reflection pass without its scissor and culling (still stencil-clipped)."""

    @staticmethod
    def mirrored_view(view, mirror, plane, rect=None):
        sub = ReflectionPass.mirrored_view(view, mirror, plane, rect)
        return replace(sub, scissor=None)

    @staticmethod
    def unseen(frame, sub):
        return set()


def _measure(renderer: Renderer, frame, repeat: int) -> tuple[float, float, float]:
    """Median (opaque-only frame ms, reflection pass ms, full frame ms)."""
    others = [n for n in BUILTIN_PASS_NAMES if n != "opaque"]
    renderer.render(frame)  # warm up: programs, llvmpipe state variants
    renderer.render(frame, disabled=others)
    full, base = [], []
    for _ in range(repeat):  # interleaved, so load changes hit both alike
        full.append(renderer.render(frame)[1])
        base.append(renderer.render(frame, disabled=others)[1])
    refl = [next(p for p in s.passes if p.name == "reflection") for s in full]
    if not refl[0].ran:
        raise SystemExit(f"the reflection pass did not run: {refl[0].reason}")
    return (statistics.median(s.frame_ms for s in base), statistics.median(p.ms for p in refl),
            statistics.median(s.frame_ms for s in full))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--project", type=Path, default=ROOT / "projects" / "mirror.json")
    ap.add_argument("--size", default="1280x720")
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--small", type=float, default=0.1, help="linear size of the small mirror")
    args = ap.parse_args(argv)
    size = tuple(int(v) for v in args.size.lower().split("x"))
    data = json.loads(args.project.read_text())
    mirror = next(o["name"] for o in data["objects"] if o.get("mirror"))
    renderer = Renderer()
    passes = builtin_passes()
    passes[[p.name for p in passes].index("reflection")] = UnscissoredReflection()
    unscissored = Renderer(ctx=renderer.ctx, passes=passes)
    try:
        print(f"{args.project.name} at {size[0]}x{size[1]}, median of {args.repeat} frames, "
              f"{renderer.ctx.info['GL_RENDERER']}")
        print(f"{'mirror':>18} {'scissor area':>12} {'opaque-only ms':>15} {'reflection ms':>14} "
              f"{'ratio':>6} {'full frame ms':>14}")
        small = _shrunk(data, mirror, args.small)
        for label, d, r in (("large", data, renderer), ("small", small, renderer),
                            ("small, no scissor", small, unscissored)):
            frame = _frame(d, args.project, size)
            work, _ = ReflectionPass().plan(frame, View.of_frame(frame))
            rect = work[0][2] if work and r is renderer else (0, 0, *size)
            area = rect[2] * rect[3] / (size[0] * size[1])
            base_ms, refl_ms, full_ms = _measure(r, frame, args.repeat)
            print(f"{label:>18} {area:>12.1%} {base_ms:>15.2f} {refl_ms:>14.2f} "
                  f"{refl_ms / base_ms:>6.2f} {full_ms:>14.2f}")
    finally:
        unscissored.release()
        renderer.release()


if __name__ == "__main__":
    main()

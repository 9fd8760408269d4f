"""Transparent pass benchmark: cost and error of the three sort modes (a script, not a test).

For each of ``sorted``, ``unsorted`` and ``depth_peel`` on a project (default
``projects/transparency.json``), prints the frame time as a ratio to the opaque-only frame
(``--disable transparent``) measured in the same run, the transparent pass's own time, and
the fraction of compared (non-edge) pixels that differ from the CPU reference by more than
2/255 (with the largest difference, in 1/255). Frame times are medians over ``--repeat`` frames, in ``--rounds`` interleaved rounds
(median of the round medians), after one warm-up frame per setting (compilation, uploads).

Run: ``PYTHONPATH=. .venv/bin/python benchmarks/bench_transparent.py [--size 640x360]``
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

import reference  # noqa: E402
from planefx.editor.build import build_frame  # noqa: E402
from planefx.editor.project import load_project  # noqa: E402
from planefx.passes.renderer import Renderer  # noqa: E402
from pixels import compare  # noqa: E402

MODES = ("sorted", "unsorted", "depth_peel")


def parse_size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must be WxH, not {text!r}") from None
    if w < 1 or h < 1:
        raise argparse.ArgumentTypeError(f"size must be positive, not {text!r}")
    return w, h


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("project", nargs="?", default=str(ROOT / "projects" / "transparency.json"))
    ap.add_argument("--size", type=parse_size, default=None,
                    help="WxH (default: the project's camera.size)")
    ap.add_argument("--repeat", type=int, default=10, help="frames per measurement")
    ap.add_argument("--rounds", type=int, default=3, help="interleaved rounds")
    args = ap.parse_args(argv)

    frame = build_frame(load_project(args.project), size=args.size)
    w, h = frame.camera.size_px
    t0 = time.perf_counter()
    ref = reference.render(frame)
    ref_s = time.perf_counter() - t0
    renderer = Renderer(samples=0)
    renderer.chain.pass_timing_every = 1  # the same frame, changed between modes: time each
    settings = [("opaque only", None)] + [(m, m) for m in MODES]
    times = {name: [] for name, _ in settings}
    pass_ms = {name: [] for name, _ in settings}
    results = {}
    try:
        for rnd in range(args.rounds + 1):  # round 0: warm-up, not timed
            for name, mode in settings:
                disabled = ["transparent"] if mode is None else []
                if mode is not None:
                    frame.passes.transparent.sort = mode
                img, stats = renderer.render(frame, disabled=disabled,
                                             repeat=1 if rnd == 0 else args.repeat)
                if rnd == 0:
                    results[name] = (compare(img, ref), stats)
                    continue
                times[name].append(stats.frame_ms)
                pass_ms[name].append(next(p.ms for p in stats.passes if p.name == "transparent"))
    finally:
        renderer.release()

    base = statistics.median(times["opaque only"])
    print(f"{Path(args.project).name} at {w}x{h}, samples 0; {args.rounds} rounds x "
          f"{args.repeat} frames; reference {ref_s:.1f} s")
    print(f"{'mode':<12} {'frame ms':>9} {'ratio':>6} {'pass ms':>8} {'mismatch':>9}  "
          f"max  compared  reason")
    for name, _ in settings:
        ms = statistics.median(times[name])
        c, stats = results[name]
        rep = next(p for p in stats.passes if p.name == "transparent")
        error = (f"{'-':>9} {'-':>4} {'-':>9}" if name == "opaque only" else
                 f"{c.mismatch_fraction:9.4%} {c.max_diff:4d} {c.compared:9d}")
        print(f"{name:<12} {ms:9.2f} {ms / base:6.2f} {statistics.median(pass_ms[name]):8.2f} "
              f"{error}  {rep.reason or ''}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

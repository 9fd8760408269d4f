"""Skip what a scene doesn't need, measured.

A scene with no transparent objects, mirrors or receivers (``projects/opaque.json``) rendered
with every pass enabled must cost no more than 1.05× the opaque pass alone. Both frames are
rendered by the same chain on one context, interleaved frame by frame (machine-load drift hits
both alike) at the project's size; the ratio is the median of the per-pair ratios of
``frame_ms`` (render + readback). The "opaque alone" frame disables every other pass (and any
plugin) on the command line, so it is the same work minus what the skipped passes cost: their
``skip_reason`` checks and report bookkeeping. A second ratio compares against a chain built
with the opaque pass only. A script, not a test (timing):

    PYTHONPATH=. .venv/bin/python benchmarks/bench_skip.py [PROJECT] [--frames N]

Exit code 0 when the ratio is <= 1.05, 1 otherwise.
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from planefx.api import load_frame  # noqa: E402
from planefx.passes.opaque import OpaquePass  # noqa: E402
from planefx.passes.builtin import BUILTIN_PASS_NAMES
from planefx.passes.renderer import Renderer  # noqa: E402
from planefx.passes.target import create_context  # noqa: E402

LIMIT = 1.05


def paired_ratio(render_a, render_b, frames: int, warmup: int = 3) -> tuple[float, float, float, float]:
    """(median of a/b per pair, its interquartile range, median a ms, median b ms)."""
    for _ in range(warmup):
        render_a()
        render_b()
    a, b = [], []
    for i in range(frames):  # alternate which goes first, so neither always follows the other
        if i % 2:
            b.append(render_b())
            a.append(render_a())
        else:
            a.append(render_a())
            b.append(render_b())
    pair = sorted(x / y for x, y in zip(a, b))
    q = statistics.quantiles(pair, n=4)
    return statistics.median(pair), q[2] - q[0], statistics.median(a), statistics.median(b)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("project", nargs="?", default=str(ROOT / "projects" / "opaque.json"))
    ap.add_argument("--frames", type=int, default=41)
    args = ap.parse_args(argv)
    _, frame = load_frame(Path(args.project), None)
    ctx = create_context()
    full = Renderer(ctx=ctx)
    alone = Renderer(ctx=ctx, passes=[OpaquePass()])
    others = tuple(n for n in BUILTIN_PASS_NAMES if n != "opaque")
    try:
        _, stats = full.render(frame)
        print(f"{Path(args.project).name} at {stats.width}x{stats.height}, "
              f"{len(frame.items)} objects, {args.frames} interleaved frame pairs")
        for p in stats.passes:
            print(f"  {p.name:12s} ran={p.ran!s:5s} {p.reason or ''}")
        last = {}

        def all_on():
            _, s = full.render(frame)
            last["all"] = s
            return s.frame_ms

        def opaque_only():
            return full.render(frame, disabled=others)[1].frame_ms

        def opaque_chain():
            return alone.render(frame)[1].frame_ms

        r1, iqr1, a1, b1 = paired_ratio(all_on, opaque_only, args.frames)
        r2, iqr2, a2, b2 = paired_ratio(all_on, opaque_chain, args.frames)
        checks = [p for p in full.chain.passes if p.name in others]
        n = 2000
        t0 = time.perf_counter()
        for _ in range(n):
            for p in checks:
                p.enabled(frame) and p.skip_reason(frame)
        check_us = (time.perf_counter() - t0) / n * 1e6
    finally:
        full.release()
        alone.release()
        ctx.release()
    print(f"every pass enabled / others disabled:   {r1:.4f} (IQR {iqr1:.4f}; "
          f"{a1:.2f} ms vs {b1:.2f} ms)")
    print(f"every pass enabled / opaque-only chain: {r2:.4f} (IQR {iqr2:.4f}; "
          f"{a2:.2f} ms vs {b2:.2f} ms)")
    print(f"the skipped passes' enabled/skip_reason checks: {check_us:.1f} us per frame "
          f"({check_us / 1e3 / b1:.4%} of the opaque frame): the noise-free part of the cost")
    skipped = [p for p in last["all"].passes if not p.ran]
    print("skipped: " + "; ".join(f"{p.name} ({p.reason})" for p in skipped))
    ok = r1 <= LIMIT
    print(f"{'PASS' if ok else 'FAIL'}: skip ratio {r1:.3f} {'<=' if ok else '>'} {LIMIT}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())

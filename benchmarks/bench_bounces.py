"""Mirrors in mirrors: cost per bounce, what the skips save, and the error of stopping early.

On ``projects/barbershop.json`` (or PROJECT), one renderer, one process:

1. cost per bounce: the frame at ``bounces`` B = 1 … 4, as a ratio to the B = 1 frame, with
   the views each bounce drew;
2. the structural skips (a mirror not visible inside the reflection it would be seen in: its
   rectangle misses the reflection's scissor, it is wholly behind the reflection's clip plane,
   or its mark is empty by the occlusion query) against none, at B = 3 and 4;
3. the occlusion query where it pays (the default), on every mark, and never;
4. the error of stopping at B = 1, 2, 3 against B = 4: each GL image against the reference
   image at B = 4 (mean absolute error, fraction of non-edge pixels off by more than 2/255),
   and against the reference at its own B (the GL side's own error), at the error size.

Timings are ``frame_ms`` (render and read back, glFinish-bounded by the readback), measured in
rotated blocks: each round renders ``--block`` frames of every variant, the variants' order
rotating round by round; a ratio is the median over rounds of the variant's block median over
the baseline's in the same round (with its interquartile range). Usage:

    PYTHONPATH=. .venv/bin/python benchmarks/bench_bounces.py [PROJECT] [--size 1280x720]
        [--rounds 6] [--block 5] [--error-size 320x180]
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from planefx import reference  # noqa: E402
from planefx.bench.metrics import errors  # noqa: E402
from planefx.editor.build import build_frame  # noqa: E402
from planefx.editor.project import load_project  # noqa: E402
from planefx.passes.reflection import MAX_BOUNCES  # noqa: E402
from planefx.passes.renderer import Renderer  # noqa: E402


def _size(text: str) -> tuple[int, int]:
    w, h = text.lower().split("x")
    return int(w), int(h)


def rotated_blocks(variants: dict, rounds: int, block: int) -> dict[str, tuple]:
    """Per variant ``(median frame ms, median ratio to the first variant, IQR of the ratio)``:
    ``variants`` {name: () -> frame ms}; ``rounds`` rounds of one block of ``block`` frames per
    variant, their order rotated every round (one warm-up block each first). A ratio is taken
    per round (block median over the first variant's block median of the same round), so load
    that drifts between rounds cancels."""
    names = list(variants)
    for n in names:
        for _ in range(block):
            variants[n]()
    times: dict[str, list[float]] = {n: [] for n in names}
    ratios: dict[str, list[float]] = {n: [] for n in names}
    for r in range(rounds):
        med = {}
        for n in names[r % len(names):] + names[:r % len(names)]:
            t = [variants[n]() for _ in range(block)]
            times[n] += t
            med[n] = statistics.median(t)
        for n in names:
            ratios[n].append(med[n] / med[names[0]])
    out = {}
    for n in names:
        q = statistics.quantiles(ratios[n], n=4) if rounds > 1 else [ratios[n][0]] * 3
        out[n] = (statistics.median(times[n]), statistics.median(ratios[n]), q[2] - q[0])
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("project", nargs="?", default=str(ROOT / "projects" / "barbershop.json"))
    ap.add_argument("--size", type=_size, default=(1280, 720))
    ap.add_argument("--rounds", type=int, default=6)
    ap.add_argument("--block", type=int, default=5)
    ap.add_argument("--error-size", type=_size, default=(320, 180))
    args = ap.parse_args(argv)
    project = load_project(Path(args.project))
    frames = {}
    for b in range(1, MAX_BOUNCES + 1):
        frames[b] = build_frame(project, size=args.size)
        frames[b].passes.reflection.bounces = b
    r = Renderer()
    refl = r.chain.pass_named("reflection")
    # pass times are not needed (frame_ms is): no glFinish per pass
    r.chain.pass_timing_every = 10 ** 9

    def variant(b: int, *, skips: bool = True, query: str = "pays"):
        def run() -> float:
            refl.skip_unseen, refl.occlusion_query = skips, query
            return r.render(frames[b])[1].frame_ms
        return run

    try:
        print(f"{Path(args.project).name} at {args.size[0]}x{args.size[1]}, "
              f"{len(frames[1].items)} objects; load average {os.getloadavg()[0]:.2f} "
              f"(2 cores shared); {args.rounds} rounds x {args.block} frames per variant")
        views = {}
        for b, f in frames.items():
            r.render(f)
            views[b] = [x.views for x in refl.bounce_reports]
            print(f"  B = {b}: " + "; ".join(x.text(k) for k, x in
                                              enumerate(refl.bounce_reports, 1)))

        print("\n1. cost per bounce (frame at B / frame at B = 1)")
        t = rotated_blocks({b: variant(b) for b in frames}, args.rounds, args.block)
        print("   B  views/bounce   frame ms   ratio (IQR)      added by this bounce")
        for b in frames:
            ms, ratio, iqr = t[b]
            added = ratio - t[b - 1][1] if b > 1 else 0.0
            print(f"   {b}  {str(views[b]):12s} {ms:9.2f}  {ratio:6.3f} ({iqr:.3f})   "
                  f"{added:+.3f}")

        print("\n2. structural skips (with / without), 3. the occlusion query")
        for b in (3, 4):
            vs = {"skips, query where it pays": variant(b),
                  "skips, query every mark": variant(b, query="always"),
                  "skips, no query": variant(b, query="never"),
                  "no skips (no query)": variant(b, skips=False, query="never")}
            drawn = {}
            for n, run in vs.items():
                run()
                drawn[n] = [x.views for x in refl.bounce_reports]
            t = rotated_blocks(vs, args.rounds, args.block)
            print(f"   B = {b}")
            for n, (ms, ratio, iqr) in t.items():
                print(f"     {n:27s} {ms:8.2f} ms  {ratio:6.3f} ({iqr:.3f})   "
                      f"views {drawn[n]}")
    finally:
        refl.skip_unseen, refl.occlusion_query = True, type(refl).occlusion_query

    print(f"\n4. error against the reference at {args.error_size[0]}x{args.error_size[1]}")
    refs = {b: reference.render(frames[b].with_size(args.error_size)) for b in frames}
    truth = refs[MAX_BOUNCES]
    mask = truth.interior_mask()
    print("   B   vs ref B=4: MAE/255  off>2/255   vs ref at B: off>2/255")
    try:
        for b in frames:
            img, _ = r.render(frames[b].with_size(args.error_size))
            mae, off = errors(img, truth.to_uint8(), mask)
            _, own = errors(img, refs[b].to_uint8(), refs[b].interior_mask())
            print(f"   {b}   {255 * mae:14.3f}  {off:9.4%}   {own:9.4%}")
    finally:
        r.release()
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""What reading the frame costs a post effect: the copy of the colour (resolved with MSAA)
and/or depth into textures that the chain makes before a pass declaring ``reads``.

One process, one context, 1280x720 (the project's size), without and with 4x MSAA. Each case
is a chain of the built-in passes plus one plugin pass, ``probe``, that draws nothing and
declares ``reads`` = (), ("color",), ("depth",) or ("color", "depth"): the frames differ only
by the copies. The cases run in blocks of ``--frames`` frames, one after the other, their
order rotated from round to round; a case's time in a round is the median wall time of its
block (render + readback), its ratio the median over the rounds of case / no-reads of the
same round. The probe's own time (the chain's glFinish-bounded time of that pass, timed on
every frame here) is the copy itself. A script, not a test (timing):

    PYTHONPATH=. .venv/bin/python benchmarks/bench_postread.py [PROJECT] [--rounds 9] [--frames 5]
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
from planefx.passes.plugin import PluginPass  # noqa: E402
from planefx.passes.renderer import Renderer  # noqa: E402
from planefx.passes.target import create_context  # noqa: E402

CASES = {"no reads": (), "color": ("color",), "depth": ("depth",),
         "color+depth": ("color", "depth")}


def probe(reads: tuple[str, ...]) -> PluginPass:
    """A pass that draws nothing and reads ``reads``: its time is the copies'."""
    cls = type("Probe", (PluginPass,), {"name": "probe", "reads": reads, "writes": (),
                                        "draw": lambda self, rc, frame, view: None})
    return cls()


def measure(frame, ctx, samples: int, rounds: int, frames: int, warmup: int = 5) -> dict:
    """{case: (ratio median, ratio IQR, frame ms, probe ms)} for one MSAA setting."""
    renderers = {}
    for case, reads in CASES.items():
        r = Renderer(ctx=ctx, extra_passes=[probe(reads)], samples=samples)
        r.chain.pass_timing_every = 1  # the probe's time on every frame
        renderers[case] = r
    try:
        for r in renderers.values():
            for _ in range(warmup):
                r.render(frame)
        wall = {c: [] for c in CASES}
        copy = {c: [] for c in CASES}
        names = list(CASES)
        for k in range(rounds):
            for i in range(len(names)):
                case = names[(i + k) % len(names)]
                times, probes = [], []
                for _ in range(frames):
                    t0 = time.perf_counter()
                    _, stats = renderers[case].render(frame)
                    times.append((time.perf_counter() - t0) * 1e3)
                    probes.append(next(p.ms for p in stats.passes if p.name == "probe"))
                wall[case].append(statistics.median(times))
                copy[case].append(statistics.median(probes))
            copies = renderers["color+depth"].chain.reads.copies
            assert [b for _, b in copies] == ["color", "depth"], copies
        assert renderers["no reads"].chain.reads.allocated == []
        out = {}
        for case in CASES:
            ratios = sorted(a / b for a, b in zip(wall[case], wall["no reads"]))
            q = statistics.quantiles(ratios, n=4) if len(ratios) > 1 else [ratios[0]] * 3
            out[case] = (statistics.median(ratios), q[2] - q[0], statistics.median(wall[case]),
                         statistics.median(copy[case]))
        return out
    finally:
        for r in renderers.values():
            r.release()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("project", nargs="?", default=str(ROOT / "projects" / "showcase.json"))
    ap.add_argument("--rounds", type=int, default=9)
    ap.add_argument("--frames", type=int, default=5, help="frames per block")
    ap.add_argument("--size", default="1280x720")
    args = ap.parse_args(argv)
    size = tuple(int(v) for v in args.size.split("x"))
    _, frame = load_frame(Path(args.project), size)
    ctx = create_context()
    try:
        rows = {s: measure(frame, ctx, s, args.rounds, args.frames) for s in (0, 4)}
    finally:
        ctx.release()
    with open("/proc/loadavg") as f:
        load = " ".join(f.read().split()[:3])
    print(f"{Path(args.project).name} at {size[0]}x{size[1]}; {args.rounds} rounds of blocks of "
          f"{args.frames} frames, rotated; load average {load}")
    print("| MSAA | reads | frame ms | vs no reads (IQR) | probe pass ms (the copy) |")
    print("|---|---|---|---|---|")
    for samples, cases in rows.items():
        for case, (ratio, iqr, ms, probe_ms) in cases.items():
            print(f"| {samples or 'off'} | {case} | {ms:.2f} | {ratio:.3f} ({iqr:.3f}) | "
                  f"{probe_ms:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())

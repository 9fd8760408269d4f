"""The physical light model's cost: the standard scene (``bench_floor.standard_frame``, N = 1,
1280x720, no MSAA) rendered with ``light_model`` "seed" and "physical", with and without the
shadow pass, and the bare moderngl floor, in rotated blocks of frames in one process.

    PYTHONPATH=. .venv/bin/python benchmarks/bench_light.py [--rounds 9] [--frames 5]
        [--against GIT_REV]
    PYTHONPATH=. .venv/bin/python benchmarks/bench_light.py --errors

Printed, each the median over the rounds of the per-round ratio, by wall time and by CPU
time (this process, all threads: steadier than wall time on a machine shared with others):
- *physical shadows / seed shadows*: (frame − frame without the shadow pass), physical over
  seed: what the shadows themselves cost in each model;
- *physical frame / seed frame*, and without shadows (linear light, float target and the sRGB
  encode, nothing else);
- *physical frame / floor*, *seed frame / floor*.

``--against REV`` also renders both models with ``passes/`` of that revision
(``bench_floor.renderer_of_revision``) in the same rounds: the ratios before and after
of one run.
"""
from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks.bench_floor import _block_ms as _block  # noqa: E402
from benchmarks.bench_floor import renderer_of_revision, standard_frame  # noqa: E402


def measure(rounds: int = 9, frames: int = 5, warmup: int = 10, chains=None) -> dict:
    """``{clock: {chain: ratios}}`` (clock "wall" or "cpu"); ``chains`` = ``[(label,
    Renderer class)]`` measured in the same rounds (default: this checkout's, label "")."""
    from planefx.bench.floor import Floor
    from planefx.passes.renderer import Renderer
    from planefx.passes.target import create_context
    ctx = create_context()
    seed = standard_frame(1)
    physical = replace(seed, light_model="physical")
    floor = Floor(ctx, seed)
    chains = chains or [("", Renderer)]
    renderers = {(label, m): cls(ctx=ctx) for label, cls in chains for m in ("seed", "physical")}
    frames_of = {"seed": seed, "physical": physical}
    cases = {"floor": floor.render}
    for (label, m), r in renderers.items():
        cases[label, m] = lambda r=r, f=frames_of[m]: r.render(f)
        cases[label, m + " no shadow"] = lambda r=r, f=frames_of[m]: r.render(
            f, disabled=["shadow"])
    names = list(cases)
    try:
        for fn in cases.values():
            for _ in range(warmup):
                fn()
        blocks = {n: [] for n in names}
        for k in range(rounds):
            for i in range(len(names)):
                n = names[(i + k) % len(names)]
                blocks[n].append(_block(cases[n], frames))
    finally:
        for r in renderers.values():
            r.release()
        floor.release()
        ctx.release()

    out = {}
    for j, clock in enumerate(("wall", "cpu")):
        t = {n: [b[j] for b in v] for n, v in blocks.items()}
        out[clock] = {label: _ratios({"floor": t["floor"], **{
            n[1]: v for n, v in t.items() if n[0] == label}}, rounds) for label, _ in chains}
    return out


def _ratios(t: dict, rounds: int) -> dict:
    def ratio(f) -> float:
        return statistics.median(f(k) for k in range(rounds))

    return {
        "ms": {n: statistics.median(v) for n, v in t.items()},
        "physical shadows / seed shadows": ratio(
            lambda k: (t["physical"][k] - t["physical no shadow"][k])
            / (t["seed"][k] - t["seed no shadow"][k])),
        "physical frame / seed frame": ratio(lambda k: t["physical"][k] / t["seed"][k]),
        "physical / seed, no shadows": ratio(
            lambda k: t["physical no shadow"][k] / t["seed no shadow"][k]),
        "physical frame / floor": ratio(lambda k: t["physical"][k] / t["floor"][k]),
        "seed frame / floor": ratio(lambda k: t["seed"][k] / t["floor"][k]),
    }


PROJECTS = ("opaque", "shadow", "soft", "mirror", "transparency", "showcase", "barbershop",
            "physical")


def seed_errors(size=(320, 180)) -> list[tuple[str, float, float]]:
    """``(scene, mean error /255, fraction of pixels off by > 2/255)``: the seed model's GL
    frame against the physical model's reference, for the standard scene and every bundled
    project at ``size`` (what the shortcut costs; the ``light model`` row of ``planefx
    bench`` reports the same per project)."""
    from planefx import reference
    from planefx.api import load_frame
    from planefx.bench.metrics import errors
    from planefx.passes.renderer import Renderer
    frames = [("standard scene", standard_frame(1, size))]
    frames += [(p, load_frame(ROOT / "projects" / f"{p}.json", size)[1]) for p in PROJECTS]
    r = Renderer()
    try:
        out = []
        for name, f in frames:
            img, _ = r.render(replace(f, light_model="seed"))
            mae, off = errors(img, reference.render(replace(f, light_model="physical")).to_uint8())
            out.append((name, 255 * mae, off))
        return out
    finally:
        r.release()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=9)
    ap.add_argument("--frames", type=int, default=5, help="frames per block")
    ap.add_argument("--against", metavar="GIT_REV",
                    help="also measure passes/ of this revision (e.g. main), same rounds")
    ap.add_argument("--errors", action="store_true",
                    help="the seed model's error against the physical truth instead")
    args = ap.parse_args(argv)
    if args.errors:
        print("| scene | mean error (/255) | off by > 2/255 |\n|---|---:|---:|")
        for name, mae, off in seed_errors():
            print(f"| {name} | {mae:.1f} | {100 * off:.1f} % |")
        return 0
    from planefx.passes.renderer import Renderer
    chains = [("this", Renderer)]
    tmp = tempfile.TemporaryDirectory()
    try:
        if args.against:
            chains.insert(0, (args.against, renderer_of_revision(args.against, Path(tmp.name))))
        out = measure(args.rounds, args.frames, chains=chains)
    finally:
        tmp.cleanup()
    with open("/proc/loadavg") as f:
        load = " ".join(f.read().split()[:3])
    print(f"{args.rounds} rounds of blocks of {args.frames} frames, rotated; load average {load}")
    labels = [label for label, _ in chains]
    head = " | ".join(f"{label} {clock}" for label in labels for clock in ("wall", "cpu"))
    rule = "|---" + "|---:" * 2 * len(labels) + "|"
    print(f"| case | {head} |\n{rule}")
    ms = {(label, clock): out[clock][label].pop("ms") for label in labels
          for clock in ("wall", "cpu")}
    for n in ms[labels[0], "wall"]:
        print(f"| {n} | " + " | ".join(f"{ms[label, clock][n]:.2f}" for label in labels
                                        for clock in ("wall", "cpu")) + " |")
    print(f"\n| ratio | {head} |\n{rule}")
    for n in out["wall"][labels[0]]:
        print(f"| {n} | " + " | ".join(f"{out[clock][label][n]:.3f}" for label in labels
                                        for clock in ("wall", "cpu")) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

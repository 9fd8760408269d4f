"""Soft shadows (issue 15): time against error per sample count k, and the ways to count samples.

    PYTHONPATH=. .venv/bin/python benchmarks/bench_soft.py [--rounds 9] [--frames 5]
        [--radius 0.5] [--methods] [--error-size 320x180] [--samples N]

``projects/shadow.json`` with its lamp made an area light of ``--radius`` (scene units).

Default: frames at the project's size (1280x720, ``--samples`` MSAA, default none) for the
hard lamp (radius 0) and
k = 1, 4, 16, 64, measured in one process in rotated blocks of ``--frames`` frames (each
round starts one variant later; a block's time is its median frame, wall time of
``Renderer.render``: draw and read back); the time of a variant is the median over the rounds
of its block divided by the k = 1 block of the same round (and, in the last column, by the
hard lamp's). Error at ``--error-size`` against the continuous area light, the reference
with k = 1,024: mean absolute channel difference (/255 levels) over the image and over the
shadowed region (the pixels where that reference differs from the image without shadows),
and the fraction of pixels off by more than 2/255; "spec" is SPEC's check against the
reference with the same k (non-edge pixels off by more than 2/255; pixels where f changes
between neighbours count as edges).

``--methods``: the shipped way of counting (:mod:`passes.soft_shadow`: every sample's bit
OR-ed into a 64-bit target in one instanced draw) against the same with one draw per sample,
and against a count per sample deduplicated in the stencil (the plan of issue 11: a stencil
bit per sample, an additive count, the bit cleared after each sample), at k = 4, 16, 64; time
as a ratio to the shipped method, and whether the images are byte-identical to it.

``--parts``: where the shipped method's time goes, at k = 16 and 64 and at 1280x720 and
320x180: the cast with plain writes instead of the logic op, the cast scissored to one pixel
(its vertex work stays, its rasterization goes), no cast, and the hard lamp.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from planefx import reference  # noqa: E402
from planefx.editor.build import build_frame  # noqa: E402
from planefx.editor.project import parse_project  # noqa: E402
from planefx.passes import gl  # noqa: E402
from planefx.passes.glstate import Blend, GLState, Stencil  # noqa: E402
from planefx.passes.renderer import Renderer  # noqa: E402
from planefx.passes.shadow import ShadowPass  # noqa: E402
from planefx.passes.soft_shadow import SOURCE, UNIT, SoftShadows  # noqa: E402
from planefx.passes.builtin import builtin_passes  # noqa: E402
from planefx.passes.lit import load_program  # noqa: E402

PROJECT = ROOT / "projects" / "shadow.json"
KS = (1, 4, 16, 64)
TRUTH_K = 1024


def frame_of(radius: float, k: int, size=None, *, shadows: bool = True):
    """``projects/shadow.json`` with the lamp's radius and samples (radius 0: the hard lamp)."""
    data = json.loads(PROJECT.read_text())
    if radius > 0:
        data["lights"][0].update(radius=radius, samples=k)
    if size is not None:
        data["camera"]["size"] = list(size)
    data["passes"]["shadow"]["enabled"] = shadows
    return build_frame(parse_project(data, str(PROJECT), PROJECT.parent))


def truth_frame(frame, radius: float):
    """``frame`` with the lamp cast from :data:`TRUTH_K` samples (beyond the file's 64)."""
    lights = list(frame.lights)
    lights[0] = replace(lights[0], radius=radius, samples=TRUTH_K)
    return replace(frame, lights=lights)


def rotated_blocks(fns: dict, *, rounds: int, frames: int, warmup: int = 5) -> dict:
    """{label: [block times, ms]}: per round every fn runs a block of ``frames`` calls (its
    median call), the order rotated by one each round."""
    labels = list(fns)
    for fn in fns.values():
        for _ in range(warmup):
            fn()
    out = {label: [] for label in labels}
    for r in range(rounds):
        for i in range(len(labels)):
            label = labels[(i + r) % len(labels)]
            times = []
            for _ in range(frames):
                t0 = time.perf_counter()
                fns[label]()
                times.append((time.perf_counter() - t0) * 1e3)
            out[label].append(statistics.median(times))
    return out


def ratio(times: dict, label: str, base: str) -> float:
    return statistics.median(a / b for a, b in zip(times[label], times[base]))


def errors(img: np.ndarray, truth: np.ndarray, region: np.ndarray) -> tuple[float, float, float]:
    """(mean abs error /255 over the image, the same over ``region``, fraction of pixels with a
    channel off by > 2/255)."""
    diff = np.abs(img.astype(np.int16) - truth.astype(np.int16))
    return float(diff.mean()), float(diff[region].mean()), float((diff.max(axis=2) > 2).mean())


def spec_check(img: np.ndarray, frame) -> tuple[int, int]:
    """(non-edge pixels off by > 2/255 against the reference with the frame's own k, non-edge
    pixels)."""
    ref = reference.render(frame)
    mask = ref.interior_mask()
    diff = np.abs(img.astype(int) - ref.to_uint8().astype(int)).max(axis=2)
    return int(((diff > 2) & mask).sum()), int(mask.sum())


def per_k(args) -> None:
    r = Renderer(samples=args.samples)
    exact = Renderer(ctx=r.ctx)  # the error images: no MSAA
    try:
        fns, frames = {}, {}
        for k in ("hard", *KS):
            fr = frame_of(0.0 if k == "hard" else args.radius, 1 if k == "hard" else k)
            frames[k] = fr
            fns[k] = (lambda f=fr: r.render(f))
        times = rotated_blocks(fns, rounds=args.rounds, frames=args.frames)
        small = {k: frame_of(0.0 if k == "hard" else args.radius, 1 if k == "hard" else k,
                             args.error_size) for k in fns}
        t0 = time.perf_counter()
        truth = reference.render(truth_frame(small[1], args.radius)).to_uint8()
        truth_s = time.perf_counter() - t0
        bare = reference.render(frame_of(0.0, 1, args.error_size, shadows=False)).to_uint8()
        region = (truth != bare).any(axis=2)
        print(f"{PROJECT.name}, lamp radius {args.radius}: time at "
              f"{frames[1].camera.size_px[0]}x{frames[1].camera.size_px[1]}, MSAA {args.samples} "
              f"({args.rounds} "
              f"rounds of {args.frames} frames), error at {args.error_size[0]}x"
              f"{args.error_size[1]} against the reference with k = {TRUTH_K} "
              f"({truth_s:.1f} s; shadowed region {int(region.sum())} px)")
        print("| k | frame ms | time / k=1 | mae (/255) | mae shadowed (/255) | off > 2/255 "
              "| spec: non-edge off | time / hard |")
        print("|---|---:|---:|---:|---:|---:|---:|---:|")
        for k in fns:
            img, _ = exact.render(small[k])
            mae, mae_s, off = errors(img, truth, region)
            bad, n = spec_check(img, small[k])
            print(f"| {k} | {statistics.median(times[k]):.2f} | {ratio(times, k, 1):.2f} | "
                  f"{mae:.3f} | {mae_s:.2f} | {off:.2%} | {bad} of {n} | "
                  f"{ratio(times, k, 'hard'):.2f} |")
    finally:
        exact.release()
        r.release()


class PerSampleDraws(SoftShadows):
    """The shipped bits, but one cast draw per sample (what drawing all samples at once
    saves)."""

    def _cast(self, rc, view, casters, light, pairs, S_o, planes, flat, state):
        for j in np.unique(pairs[:, 0]):
            sel = pairs[:, 0] == j
            super()._cast(rc, view, casters, light, pairs[sel], S_o, planes, flat[sel], state)


class StencilCount(SoftShadows):
    """Per sample: draw where the receiver's mark is set and bit 0x02 clear, inverting 0x02
    (each pixel once per sample) and adding 1/65535 to the red channel (blend ONE, ONE); then
    clear 0x02 (a glClear with stencil write mask 0x02, scissored). The resolve reads the
    count instead of counting bits."""

    DEDUP = 0x02

    def _program(self, ctx, ms):
        if ms not in self._programs:
            src = SOURCE.replace("bitCount(uvec4(BITS * 65535.0 + 0.5))",
                                 "ivec4(int(BITS.r * 65535.0 + 0.5), 0, 0, 0)")
            prog = load_program(ctx, src, defines=("MULTISAMPLE",) if ms else ())
            prog["u_bits"].value = UNIT
            self._programs[ms] = (prog, ctx.vertex_array(prog, []))
        return self._programs[ms]

    def _cast(self, rc, view, casters, light, pairs, S_o, planes, flat, state):
        count = replace(state, logic_op=None, blend=Blend("one", "one", "one", "one"),
                        stencil=Stencil("==", self.mark, self.mark | self.DEDUP,
                                        pass_="invert", write_mask=self.DEDUP))
        clear = GLState(stencil=Stencil(write_mask=self.DEDUP), scissor=state.scissor)
        one = np.tile([1.0 / 65535.0, 0.0, 0.0, 0.0], (len(pairs), 1))
        for j in np.unique(pairs[:, 0]):
            sel = pairs[:, 0] == j
            super()._cast(rc, view, casters, light, pairs[sel], S_o, planes, one[sel], count)
            rc.apply(clear, view)
            gl.glClear(gl.STENCIL_BUFFER_BIT)


class PlainWrites(SoftShadows):
    """The cast without the logic op (wrong where a sample covers a pixel twice)."""

    def _cast(self, rc, view, casters, light, pairs, S_o, planes, flat, state):
        super()._cast(rc, view, casters, light, pairs, S_o, planes, flat,
                      replace(state, logic_op=None))


class CastScissoredAway(SoftShadows):
    """The cast's vertex work without its rasterization (a one-pixel scissor)."""

    def _cast(self, rc, view, casters, light, pairs, S_o, planes, flat, state):
        super()._cast(rc, view, casters, light, pairs, S_o, planes, flat,
                      replace(state, scissor=(0, 0, 1, 1)))


class NoCast(SoftShadows):
    """Mark, clear and resolve only."""

    def _cast(self, *args):
        pass


def parts(args) -> None:
    variants = {"shipped": SoftShadows, "plain writes": PlainWrites,
                "cast scissored to 1 px": CastScissoredAway, "no cast": NoCast}
    renderers = {label: renderer_with(cls) for label, cls in variants.items()}
    renderers["hard lamp"] = Renderer()
    try:
        for size in ((1280, 720), (320, 180)):
            for k in (16, 64):
                fr, hard = frame_of(args.radius, k, size), frame_of(0.0, 1, size)
                fns = {label: (lambda r=r, f=(hard if label == "hard lamp" else fr): r.render(f))
                       for label, r in renderers.items()}
                times = rotated_blocks(fns, rounds=args.rounds, frames=args.frames)
                print(f"| {size[0]}x{size[1]} | {k} | " + " | ".join(
                    f"{statistics.median(times[label]):.1f} ({ratio(times, label, 'shipped'):.2f})"
                    for label in renderers) + " |")
    finally:
        for r in renderers.values():
            r.release()


def renderer_with(soft_class) -> Renderer:
    passes = builtin_passes()
    for p in passes:
        if isinstance(p, ShadowPass):
            p._soft = soft_class(p._soft.mark)
    return Renderer(passes=passes)


def methods(args) -> None:
    variants = {"bits, one draw (shipped)": SoftShadows, "bits, a draw per sample":
                PerSampleDraws, "stencil count per sample": StencilCount}
    renderers = {label: renderer_with(cls) for label, cls in variants.items()}
    base = next(iter(variants))
    try:
        for k in (4, 16, 64):
            fr = frame_of(args.radius, k)
            fns = {label: (lambda r=r: r.render(fr)) for label, r in renderers.items()}
            times = rotated_blocks(fns, rounds=args.rounds, frames=args.frames)
            ref_img = renderers[base].render(fr)[0].copy()
            for label, r in renderers.items():
                same = np.array_equal(r.render(fr)[0], ref_img)
                print(f"| {k} | {label} | {statistics.median(times[label]):.2f} | "
                      f"{ratio(times, label, base):.2f} | {'yes' if same else 'NO'} |")
    finally:
        for r in renderers.values():
            r.release()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=9)
    ap.add_argument("--frames", type=int, default=5, help="frames per block")
    ap.add_argument("--radius", type=float, default=0.5, help="the lamp's radius")
    ap.add_argument("--error-size", default="320x180",
                    type=lambda s: tuple(int(v) for v in s.lower().split("x")))
    ap.add_argument("--methods", action="store_true", help="compare the ways of counting")
    ap.add_argument("--samples", type=int, default=0, help="MSAA samples of the timed frames")
    ap.add_argument("--parts", action="store_true", help="where the shipped method's time goes")
    args = ap.parse_args(argv)
    print(f"load average before: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    if args.parts:
        print("| size | k | shipped ms | plain writes | cast scissored to 1 px | no cast | "
              "hard lamp |  (ms, and ratio to shipped)")
        print("|---|---:|---:|---:|---:|---:|---:|")
        parts(args)
    elif args.methods:
        print("| k | method | frame ms | time / shipped | same image |")
        print("|---|---|---:|---:|---|")
        methods(args)
    else:
        per_k(args)
    print(f"load average after: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

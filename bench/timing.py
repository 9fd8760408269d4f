"""Run-time ratios measured in rotated blocks of frames, in one process.

Each case is a zero-argument callable that renders one frame and returns only when the frame
is done (a readback, or glFinish: GL timer queries are useless per draw on llvmpipe). One
*round* runs every case for a block of frames, the cases one after the other, with a block of
the baseline before every ``baseline_every`` cases and at the end; the order of the cases
rotates by one from round to round, so no case always follows the same neighbour. Single
alternating frames are not used: they distort a short frame by ~1.5x.

- A case's time in a round is the *fastest* frame of its block: other work on the machine
  only ever adds time, and the first frame of a block, which pays for switching targets and
  caches, is never the fastest.
- Its *ratio* in a round is that time over the median of the round's baseline blocks, so a
  change in machine load between rounds cancels and one disturbed baseline block does not
  move the whole round.
- The result is the median of the per-round ratios with a 95 % bootstrap interval over the
  rounds (:func:`bootstrap_interval`).

A run on a busy machine goes on: while some case's interval on the deciding clock is wider
than ``width`` times its median, another round follows, up to ``max_rounds``.

Blocks are sized by time, not by count: after the warm-up each case gets as many frames as
fill ``block_ms`` (at least ``min_frames``), fixed for the whole run, so cheap and expensive
cases carry the same weight and the run's length is known before it starts
(:func:`estimate_seconds`).

Every frame is timed on two clocks (:data:`CLOCKS`): ``wall``, the elapsed time a user waits
for, and ``cpu``, the CPU time of the whole process (all threads). With a software rasterizer
in the process (llvmpipe) the CPU time is the frame's whole cost and other processes do not
add to it, so it stays reproducible on a busy machine where the wall time cannot; with a GPU
it misses the GPU's work. The clocks are injected (tests drive them without sleeping).
"""
from __future__ import annotations

import math
import statistics
import time
from dataclasses import dataclass
from typing import Callable, Mapping

import numpy as np

#: confidence level of the intervals
LEVEL = 0.95
#: the clocks every frame is timed on (seconds)
CLOCKS: dict[str, Callable[[], float]] = {"wall": time.perf_counter, "cpu": time.process_time}


@dataclass(frozen=True)
class Plan:
    """How a measurement runs: ``rounds`` rotations, and more up to ``max_rounds`` while an
    interval is wider than ``width`` (relative to its median); blocks of about ``block_ms``
    of frames, at least ``min_frames``; a baseline block before every ``baseline_every``
    cases; ``warmup`` frames per case before the first round."""

    rounds: int = 8
    max_rounds: int = 16
    width: float = 0.10
    block_ms: float = 40.0
    min_frames: int = 3
    baseline_every: int = 4
    warmup: int = 2

    def frames_for(self, frame_ms: float) -> int:
        """Frames in a block of a case whose frame takes ``frame_ms``."""
        if not frame_ms > 0:
            return self.min_frames
        return max(self.min_frames, math.ceil(self.block_ms / frame_ms))

    def baseline_blocks(self, cases: int) -> int:
        """Baseline blocks in a round of ``cases`` other cases."""
        return math.ceil(cases / self.baseline_every) + 1


@dataclass(frozen=True)
class Ratio:
    """One case on one clock: ``ms`` its median per-round time, ``baseline_ms`` the
    baseline's; ``per_round`` ratios; ``median`` of them, ``lo``..``hi`` its interval."""

    ms: float
    baseline_ms: float
    per_round: tuple[float, ...]
    median: float
    lo: float
    hi: float


@dataclass(frozen=True)
class Timing:
    """One case's result: a :class:`Ratio` per clock (``ratios["wall"]``) and the frames per
    block."""

    name: str
    ratios: dict[str, Ratio]
    frames: int

    def __getitem__(self, clock: str) -> Ratio:
        return self.ratios[clock]


def bootstrap_interval(values, *, level: float = LEVEL, resamples: int = 4000,
                       seed: int = 0) -> tuple[float, float]:
    """Percentile-bootstrap interval of the median of ``values`` (resampled with replacement,
    a fixed seed: the same values give the same interval)."""
    v = np.asarray(values, dtype=np.float64)
    if v.size == 0:
        raise ValueError("bootstrap_interval: no values")
    if v.size == 1:
        return float(v[0]), float(v[0])
    rng = np.random.default_rng(seed)
    medians = np.median(v[rng.integers(0, v.size, size=(resamples, v.size))], axis=1)
    a = (1.0 - level) / 2.0
    lo, hi = np.quantile(medians, [a, 1.0 - a])
    return float(lo), float(hi)


def estimate_seconds(frame_ms: Mapping[str, float], baseline: str, plan: Plan) -> float:
    """Seconds :func:`measure` takes for cases with these warm frame times (on a quiet
    machine, where a frame's wall time is about its time on either clock; warm-up not
    included)."""
    others = [t for n, t in frame_ms.items() if n != baseline]
    b = frame_ms[baseline]
    per_round = (sum(plan.frames_for(t) * t for t in others)
                 + plan.baseline_blocks(len(others)) * plan.frames_for(b) * b)
    return plan.rounds * per_round / 1e3


def _timed(fn: Callable[[], object], clocks: Mapping[str, Callable[[], float]]) -> dict:
    start = {k: c() for k, c in clocks.items()}
    fn()
    return {k: (c() - start[k]) * 1e3 for k, c in clocks.items()}


def warm_up(cases: Mapping[str, Callable[[], object]], plan: Plan, *,
            clocks: Mapping[str, Callable[[], float]] = CLOCKS,
            size_by: str | None = None) -> dict[str, float]:
    """Run each case ``plan.warmup`` times (compiling, allocating); {name: the fastest of its
    later warm-up frames on clock ``size_by`` (default the first), ms}: what
    :meth:`Plan.frames_for` sizes its blocks with. Sized by the CPU clock, the blocks hold
    the same frames on a busy machine as on a quiet one."""
    key = size_by or next(iter(clocks))
    out = {}
    for name, fn in cases.items():
        times = [_timed(fn, clocks)[key] for _ in range(max(1, plan.warmup))]
        out[name] = min(times[1:] or times)
    return out


def round_order(names: list[str], baseline: str, r: int, every: int) -> list[str]:
    """The blocks of round ``r``: the cases other than ``baseline`` rotated by ``r``, with the
    baseline before every ``every`` of them and at the end."""
    others = [n for n in names if n != baseline]
    order = [others[(i + r) % len(others)] for i in range(len(others))]
    out = []
    for i, n in enumerate(order):
        if i % every == 0:
            out.append(baseline)
        out.append(n)
    return out + [baseline]


def _ratio(best_k: dict, name: str, baseline: str) -> Ratio:
    """One clock's :class:`Ratio` of ``name`` from the fastest frames of every block."""
    base = [statistics.median(b) for b in best_k[baseline]]
    mine = [statistics.median(b) for b in best_k[name]]
    per_round = tuple(t / b for t, b in zip(mine, base))
    lo, hi = bootstrap_interval(per_round)
    return Ratio(statistics.median(mine), statistics.median(base), per_round,
                 statistics.median(per_round), lo, hi)


def _settled(best_k: dict, names, plan: Plan) -> bool:
    """Is every case's interval at most ``plan.width`` of its median wide?"""
    for n in names:
        r = _ratio(best_k, n, names[0])
        if r.hi - r.lo > plan.width * r.median:
            return False
    return True


def measure(cases: Mapping[str, Callable[[], object]], baseline: str, plan: Plan = Plan(), *,
            clocks: Mapping[str, Callable[[], float]] = CLOCKS,
            warm: Mapping[str, float] | None = None, decide_by: str | None = None,
            on_block: Callable[[], None] | None = None) -> dict[str, Timing]:
    """Time ``cases`` ({name: frame callable}, ``baseline`` among them) in rotated blocks;
    {name: :class:`Timing`}, the baseline's ratios 1. ``warm``: what :func:`warm_up` returned
    when it was already run (else it runs here). ``decide_by``: the clock whose intervals
    decide on extra rounds (default the first). ``on_block()`` is called after each block
    (progress)."""
    if baseline not in cases:
        raise ValueError(f"measure: baseline {baseline!r} is not among the cases")
    if plan.rounds < 1:
        raise ValueError(f"measure: rounds must be >= 1, not {plan.rounds!r}")
    names = [baseline, *(n for n in cases if n != baseline)]
    warm = dict(warm) if warm is not None else warm_up(cases, plan, clocks=clocks)
    frames = {n: plan.frames_for(warm[n]) for n in names}
    decide = decide_by or next(iter(clocks))
    # per clock, per case, per round: the fastest frame of each of its blocks
    best = {k: {n: [] for n in names} for k in clocks}
    r = 0
    while r < plan.rounds or (r < plan.max_rounds and not _settled(best[decide], names, plan)):
        for k in clocks:
            for n in names:
                best[k][n].append([])
        for name in round_order(names, baseline, r, max(1, plan.baseline_every)):
            fn = cases[name]
            block = [_timed(fn, clocks) for _ in range(frames[name])]
            for k in clocks:
                best[k][name][r].append(min(f[k] for f in block))
            if on_block is not None:
                on_block()
        r += 1
    return {n: Timing(n, {k: _ratio(best[k], n, baseline) for k in clocks}, frames[n])
            for n in cases}


def blocks_per_round(cases: int, plan: Plan) -> int:
    """Blocks in one round of ``cases`` cases (the baseline among them)."""
    return cases - 1 + plan.baseline_blocks(cases - 1)

"""``planefx bench``: run time against error for every setting that trades one for the other.

For each project and each setting of the sweep (:mod:`.sweep`: resolution scale, MSAA, depth
format, sort mode, shadow offset, stencil clipping, bounces, area-light samples) this measures

- **time**: the frame (render + readback) at the project's real resolution (times the
  setting's scale) as a *ratio* to the project's opaque-only frame (every other pass and
  plugin disabled, project size, no MSAA, depth24), timed with all the project's settings in
  rotated blocks of frames (:mod:`.timing`): the median of the per-round ratios and its 95 %
  bootstrap interval, on the wall clock and on the process's CPU clock;
- **error** at a modest size (the reference renderer is the slow part) against the point
  reference (the SPEC image of the project) and the *truth* (the reference of the project,
  refined by the sweep where it has a better ideal, supersampled) (:mod:`.metrics`).

The Pareto front (:mod:`.pareto`) is decided only where the difference in time exceeds the
intervals; identical images are one point. Outputs: ``bench.csv``, ``bench.json``,
``bench.md`` (the points, times side by side), ``bench.png`` and ``bench.svg``
(:mod:`.plot`). docs/bench.md says how to read them.
"""
from __future__ import annotations

import os
import time
from dataclasses import replace
from pathlib import Path

from planefx.api import load_frame
from planefx.bundled import projects_dir
from planefx.editor.files import OutputPathError, check_outputs, write_json, write_text

from . import estimate, sweep, timing
from .cases import probe_samples
from .measure import Config, measure_project
from .metrics import ERROR_SIZE, SUPERSAMPLE, References
from .output import COLUMNS, markdown, points_table, write_csv
from .pareto import BY_CLOCK
from .plot import plot
from .progress import Progress

#: the timing of a full run and of ``--quick``
FULL_PLAN = timing.Plan()
QUICK_PLAN = timing.Plan(rounds=3, max_rounds=3, block_ms=5.0, min_frames=1, baseline_every=4,
                         warmup=1)
QUICK_SIZE = (160, 90)


class BenchError(ValueError):
    """Bad arguments to the bench; ``str(e)`` is the one line to print (exit 2)."""


def _load() -> float | None:
    try:
        with open("/proc/loadavg") as f:
            return float(f.read().split()[0])
    except (OSError, ValueError, IndexError):
        return None


#: GL renderers that rasterize on the CPU in this process: their frames are the process's CPU
SOFTWARE_RENDERERS = ("llvmpipe", "softpipe", "swrast")


def resolve_clock(clock: str, gl_renderer: str | None) -> str:
    """``"auto"`` -> ``"cpu"`` for a software rasterizer in the process (its GL work is this
    process's CPU time, which other work on the machine does not add to), else ``"wall"``."""
    if clock != "auto":
        return clock
    name = (gl_renderer or "").lower()
    return "cpu" if any(s in name for s in SOFTWARE_RENDERERS) else "wall"


def config(quick: bool, rounds: int | None = None, clock: str = "wall") -> Config:
    """The run's parameters (``rounds`` overrides the plan's)."""
    plan = QUICK_PLAN if quick else FULL_PLAN
    if rounds is not None:
        plan = replace(plan, rounds=rounds, max_rounds=max(rounds, plan.max_rounds * rounds
                                                           // plan.rounds))
    if quick:
        return Config(error_size=(80, 45), k=2, plan=plan, clock=clock)
    return Config(error_size=ERROR_SIZE, k=SUPERSAMPLE, plan=plan, clock=clock)


OUTPUTS = ("bench.csv", "bench.json", "bench.md", "bench.png", "bench.svg")


def _checked_outputs(out_dir: Path, inputs: list[Path]) -> Path:
    """``out_dir`` made absolute, once its :data:`OUTPUTS` are known to be writable
    (regular files or new, not an input: :func:`editor.files.check_outputs`)."""
    for name in OUTPUTS:
        try:
            check_outputs({"--out": out_dir / name}, inputs=inputs)
        except OutputPathError as e:
            raise BenchError(str(e)) from None
    return Path(os.path.abspath(out_dir))


def run_bench(projects: list[Path], out_dir: Path, quick: bool = False, *,
              rounds: int | None = None, clock: str = "auto", stream=None, ctx=None) -> int:
    """Run the sweep over ``projects`` (default: every bundled project), write the outputs
    into ``out_dir`` (created if missing); returns the exit code (0). ``quick``: the first
    project only, a few settings at a small size (for tests); ``rounds``: timing rounds
    (default 8); ``clock``: "wall", "cpu" or "auto" (:func:`resolve_clock`), the time the
    front, the tables and the plot use (both are always measured).
    ``stream``: where progress goes (stderr); ``ctx``: a moderngl context to use (default: a
    headless one made and released here). Project errors propagate as
    :class:`editor.project.ProjectError`; bad arguments are :class:`BenchError`."""
    from planefx.passes.target import create_context
    if clock not in (*BY_CLOCK, "auto"):
        raise BenchError(f"--clock: must be one of {', '.join(BY_CLOCK)}, auto, not {clock!r}")
    if rounds is not None and not 1 <= rounds <= 99:
        raise BenchError(f"--rounds: must be 1..99, not {rounds!r}")
    paths = [Path(p) for p in projects] or sorted(projects_dir().glob("*.json"))
    if quick:
        paths = paths[:1]
    if not paths:
        raise BenchError("bench: no projects to measure")
    out_dir = Path(out_dir)
    frames = [load_frame(p, None)[1] for p in paths]  # validate every project first
    if quick:
        frames = [f.with_size(QUICK_SIZE) for f in frames]
    if out_dir.exists() and not out_dir.is_dir():
        raise BenchError(f"--out {out_dir}: not a folder")
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise BenchError(f"--out: cannot create {str(out_dir)!r} ({e.strerror})") from None
    out_dir = _checked_outputs(out_dir, paths)
    t_start, load_before = time.perf_counter(), _load()
    own_ctx = ctx is None
    ctx = ctx or create_context()
    progress = None
    try:
        clock = resolve_clock(clock, ctx.info.get("GL_RENDERER"))
        cfg = config(quick, rounds, clock)
        max_samples = int(ctx.info.get("GL_MAX_SAMPLES", 8))
        unsupported = [f"msaa {n}x (GL_MAX_SAMPLES is {max_samples})" for n in sweep.MSAA_SAMPLES
                       if n > max_samples and not quick]
        sweeps = [sweep.settings_for(f, quick=quick, max_samples=max_samples) for f in frames]
        samples_gl = probe_samples(ctx, sorted({s.samples for p in sweeps for s in p} - {0}))
        refs = [References(f, cfg.error_size) for f in frames]
        budgets = [estimate.budget(settings, ref, cfg, samples_gl,
                                   estimate.probe(ctx, frame, path, clock))
                   for settings, ref, frame, path in zip(sweeps, refs, frames, paths)]
        ref_s = sum(r.point_seconds + b["reference"] for r, b in zip(refs, budgets))
        time_s = sum(b["timing"] for b in budgets)
        progress = Progress(sum(b["total"] for b in budgets), stream=stream)
        progress.line(f"bench: {len(paths)} project(s), {sum(map(len, sweeps))} settings; about "
                      f"{ref_s + time_s:.0f} s on a quiet machine (references ~{ref_s:.0f} s, "
                      f"timing ~{time_s:.0f} s: {cfg.plan.rounds} rounds; on a busy machine "
                      f"longer, up to {cfg.plan.max_rounds} rounds)")
        all_rows, summaries, done = [], [], 0.0
        for path, frame, settings, ref, budget in zip(paths, frames, sweeps, refs, budgets):
            progress.phase(f"{path.stem}: reference")
            truth, notes = sweep.truth_frame(frame)
            ref.add_truth(truth, cfg.k, notes)
            progress.step(budget["reference"])
            rows, summary = measure_project(path, frame, settings, ctx, cfg, refs=ref,
                                            samples_gl=samples_gl, progress=progress,
                                            steps=budget["steps"])
            done += budget["total"]
            progress.reach(done)
            all_rows += rows
            summaries.append(summary)
            progress.line(f"bench: {summary['project']}: {len(rows)} settings, references "
                          f"{summary['reference_s']:.1f} s, timing {summary['timing_s']:.1f} s")
        info = dict(ctx.info)
    finally:
        if progress is not None:
            progress.close()
        if own_ctx:
            ctx.release()
    load_after = _load()
    doc = {"format": "planefx-bench", "version": 2, "quick": quick,
           "gl_renderer": info.get("GL_RENDERER"), "error_size": list(cfg.error_size),
           "supersample": cfg.k, "clock": clock, "level": timing.LEVEL,
           "plan": {"rounds": cfg.plan.rounds, "block_ms": cfg.plan.block_ms,
                    "min_frames": cfg.plan.min_frames,
                    "baseline_every": cfg.plan.baseline_every, "warmup": cfg.plan.warmup},
           "load": {"before": load_before, "after": load_after, "cores": os.cpu_count()},
           "seconds": round(time.perf_counter() - t_start, 1),
           "pareto_axes": [BY_CLOCK[clock].x, "mae_ss"], "not_measured": unsupported,
           "columns": list(COLUMNS), "projects": summaries, "rows": all_rows}
    ax = BY_CLOCK[clock]
    write_csv(all_rows, out_dir / "bench.csv")
    write_json(out_dir / "bench.json", doc)
    write_text(out_dir / "bench.md", markdown(
        all_rows, summaries, ax, f"# planefx bench ({clock} clock, {info.get('GL_RENDERER')})"))
    plot(all_rows, summaries, out_dir / "bench.png", out_dir / "bench.svg", ax=ax)
    for s in summaries:
        print(f"\n{s['project']}: Pareto front: {', '.join(s['pareto'])}")
        print(points_table([r for r in all_rows if r["project"] == s["project"]], ax))
    for line in unsupported:
        print(f"not measured: {line}")
    cores = os.cpu_count() or 1
    if max(load_before or 0, load_after or 0) > cores:
        print(f"note: the machine was busy (load {load_before:.1f} before, {load_after:.1f} "
              f"after, {cores} cores): the wall-clock ratios vary, read them with their "
              f"intervals" + ("" if clock == "cpu" else " (--clock cpu times the process's "
                              "CPU, which other work does not add to)"))
    print(f"wrote {out_dir / 'bench.csv'}, bench.json, bench.md, bench.png, bench.svg "
          f"({doc['seconds']:.0f} s)")
    return 0

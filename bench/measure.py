"""One project's rows: each setting's error against the references, then every setting and
the opaque-only baseline timed together in rotated blocks (:mod:`.timing`)."""
from __future__ import annotations

import hashlib
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

from planefx.api import plugin_passes

from . import sweep, timing
from .cases import ChainCase, Renderers
from .metrics import References, errors, resample_to
from .pareto import BY_CLOCK, mark_front
from .setting import describe

BASELINE = "opaque only"


@dataclass(frozen=True)
class Steps:
    """How far the progress bar moves per image, for the warm-up and per timed block
    (estimated seconds)."""

    image: float = 1.0
    warm: float = 1.0
    block: float = 1.0


@dataclass(frozen=True)
class Config:
    """A run's parameters: the error size and the reference's supersampling ``k``, the
    timing :class:`~.timing.Plan`, and the clock the front is taken on."""

    error_size: tuple[int, int]
    k: int
    plan: timing.Plan = field(default_factory=timing.Plan)
    clock: str = "wall"


def plugins_for(frame, path: Path) -> list:
    """Fresh instances of the plugin passes the project names."""
    if not frame.passes.plugins:
        return []
    passes, _problems = plugin_passes(frame, path)
    return passes


def _image_errors(img, refs: References, error_size) -> dict:
    img = resample_to(img, error_size)
    mae_p, off_p = errors(img, refs.point_u8)
    _, off_i = errors(img, refs.point_u8, refs.interior)
    mae_s, off_s = errors(img, refs.ss_u8)
    return {"mae_point": round(mae_p, 6), "off_point": round(off_p, 6),
            "off_interior": round(off_i, 6), "mae_ss": round(mae_s, 6), "off_ss": round(off_s, 6),
            "image": hashlib.sha1(img.tobytes()).hexdigest()[:12]}


_NO_IMAGE = dict.fromkeys(("mae_point", "off_point", "off_interior", "mae_ss", "off_ss",
                           "image"))


def light_model_note(frame, setting, images, rows, error_size) -> str:
    """The ``light model`` row's note: the seed model's image (the project's or the row's)
    measured against the physical one's reference (mean absolute error, the fraction of
    pixels off by more than 2/255), and the physical frame's time over the seed frame's."""
    from planefx import reference
    physical = replace(frame, light_model="physical").with_size(error_size)
    truth = reference.render(physical).to_uint8()
    seed, phys = ((setting.label, "project settings") if frame.physical
                  else ("project settings", setting.label))
    if images.get(seed) is None:
        return ""
    mae, off = errors(resample_to(images[seed], error_size), truth)
    ms = {r["setting"]: r["frame_ms"] for r in rows}
    return (f"seed model against the physical truth: mean error {255 * mae:.2f}/255, "
            f"{100 * off:.2f} % of pixels off by > 2/255; physical frame "
            f"{ms[phys] / ms[seed]:.2f}x the seed frame")


def _times(t: timing.Timing) -> dict:
    w, c = t["wall"], t["cpu"]
    return {"frame_ms": round(w.ms, 3), "baseline_ms": round(w.baseline_ms, 3),
            "time_ratio": round(w.median, 4), "ratio_lo": round(w.lo, 4),
            "ratio_hi": round(w.hi, 4), "cpu_ms": round(c.ms, 3),
            "cpu_baseline_ms": round(c.baseline_ms, 3), "cpu_ratio": round(c.median, 4),
            "cpu_lo": round(c.lo, 4), "cpu_hi": round(c.hi, 4), "rounds": len(w.per_round),
            "block_frames": t.frames}


def measure_project(path: Path, frame, settings, ctx, cfg: Config, *, refs: References,
                    samples_gl: dict[int, int], progress,
                    steps: Steps = Steps()) -> tuple[list[dict], dict]:
    """Rows (one per setting) and a summary of ``frame``, the project at ``path``, against
    ``refs``; ``samples_gl`` the driver's MSAA counts (:func:`.cases.probe_samples`);
    ``progress`` a :class:`.progress.Progress` moved by ``steps``."""
    name = path.stem
    plugin_names = [p.name for p in plugins_for(frame, path)]
    pool = Renderers(ctx, lambda: plugins_for(frame, path))
    cases, rows, by_key, timed_as, images = {}, [], {}, {}, {}
    try:
        base = ChainCase(pool, frame, disabled=(*sweep.OPAQUE_ONLY, *plugin_names))
        cases[BASELINE] = base
        progress.phase(f"{name}: images")
        for s in settings:
            key = s.key(samples_gl)
            if key in by_key:
                first = by_key[key]
                rows.append(dict(first, group=s.group, setting=s.label, samples=s.samples,
                                 review=s.review, notes=f"measured once with "
                                 f"{first['setting']!r}: the driver gives the same "
                                 f"configuration"))
                timed_as[s.label] = first["setting"]
                continue
            f = s.apply(frame)
            case = (s.case(ctx, f, s) if s.case is not None else
                    ChainCase(pool, f, scale=s.scale, samples=s.samples, depth=s.depth,
                              mipmaps=s.mipmaps))
            cases[s.label] = case
            timed_as[s.label] = s.label
            img = images[s.label] = case.image(cfg.error_size)
            w, h = case.size_px
            row = {"project": name, "group": s.group, "setting": s.label, "width": w,
                   "height": h, "samples": s.samples, "samples_gl": case.samples_gl,
                   "depth": s.depth, **describe(f),
                   **(_NO_IMAGE if img is None else _image_errors(img, refs, cfg.error_size)),
                   "passes": case.passes, "review": s.review, "notes": case.notes}
            by_key[key] = row
            rows.append(row)
            progress.step(steps.image)
        progress.phase(f"{name}: warm-up")
        runs = {n: c.run for n, c in cases.items()}
        warm = timing.warm_up(runs, cfg.plan, size_by=cfg.clock)
        progress.step(steps.warm)
        estimate = timing.estimate_seconds(warm, BASELINE, cfg.plan)
        progress.phase(f"{name}: timing (~{estimate:.0f} s)")
        t0 = time.perf_counter()
        result = timing.measure(runs, BASELINE, cfg.plan, warm=warm, decide_by=cfg.clock,
                                on_block=lambda: progress.step(steps.block))
        seconds = time.perf_counter() - t0
    finally:
        for c in cases.values():
            c.release()
        pool.release()
    for r in rows:
        r.update(_times(result[timed_as[r["setting"]]]))
    for s in settings:
        if s.group == "light model" and images.get(s.label) is not None:
            row = next(r for r in rows if r["setting"] == s.label)
            row["notes"] = "; ".join(filter(None, [row["notes"], light_model_note(
                frame, s, images, rows, cfg.error_size)]))
    mark_front(rows, BY_CLOCK[cfg.clock])
    summary = {"project": name, "path": str(path), "size": list(frame.camera.size_px),
               "reference_s": round(refs.seconds, 2), "timing_s": round(seconds, 2),
               "timing_estimate_s": round(estimate, 2), "truth": refs.truth_notes,
               "baseline_ms": round(result[BASELINE]["wall"].ms, 3),
               "pareto": [r["setting"] for r in rows if r["pareto"]]}
    return rows, summary


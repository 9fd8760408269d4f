"""How long a bench run will take, said before it runs: the references from the time the
point reference took (the truth has k² times its rays), the timing from one probed frame of
each project (its own settings and its opaque-only baseline) and each setting's expected cost
relative to it; the progress bar moves by the same estimates (:class:`~.measure.Steps`)."""
from __future__ import annotations

from . import sweep, timing
from .measure import Config, Steps, plugins_for

#: seconds for one setting's error image (a first frame: compiling)
IMAGE_S = 0.25
#: a block's wall time over its counted frames (switching, the clock's overhead)
BLOCK_OVERHEAD = 1.15
#: a frame at ``scale`` costs about (A + B · scale²) times the project's frame (fixed work
#: plus pixels; measured on the bundled projects); MSAA about ``MSAA`` times
SCALE_A, SCALE_B, MSAA = 0.4, 0.55, 2.1


def setting_ms(s, project_ms: float, samples_gl: dict[int, int]) -> float:
    """The expected frame time of setting ``s`` from its project's frame time."""
    f = SCALE_A + SCALE_B * s.scale ** 2 if s.scale != 1.0 else 1.0
    if samples_gl.get(s.samples, s.samples):
        f *= MSAA
    return project_ms * f


def probe(ctx, frame, path, clock: str) -> tuple[float, float]:
    """(project frame, opaque-only frame) in ms on ``clock``: the faster of two frames after
    one that compiles, with a renderer made and released here."""
    from planefx.passes.renderer import Renderer
    plugins = plugins_for(frame, path)
    r = Renderer(ctx=ctx, extra_passes=plugins)
    clocks = {clock: timing.CLOCKS[clock]}
    try:
        out = []
        for disabled in ((), (*sweep.OPAQUE_ONLY, *(p.name for p in plugins))):
            run = lambda d=disabled: r.render(frame, disabled=d)  # noqa: E731
            out.append(timing.warm_up({"f": run}, timing.Plan(warmup=3), clocks=clocks)["f"])
        return out[0], out[1]
    finally:
        r.release()


def budget(settings, refs, cfg: Config, samples_gl, probed: tuple[float, float]) -> dict:
    """One project's estimated seconds: ``reference`` (the truth still to render),
    ``timing``, ``total`` and the progress :class:`~.measure.Steps`; ``probed`` from
    :func:`probe`."""
    project_ms, baseline_ms = probed
    unique = {}
    for s in settings:
        unique.setdefault(s.key(samples_gl), setting_ms(s, project_ms, samples_gl))
    frame_ms = {"baseline": baseline_ms, **{str(i): t for i, t in enumerate(unique.values())}}
    timing_s = timing.estimate_seconds(frame_ms, "baseline", cfg.plan) * BLOCK_OVERHEAD
    blocks = cfg.plan.rounds * timing.blocks_per_round(len(frame_ms), cfg.plan)
    warm_s = cfg.plan.warmup * sum(frame_ms.values()) / 1e3
    reference = refs.estimate_truth_seconds(cfg.k)
    return {"reference": reference, "timing": timing_s + warm_s,
            "total": reference + len(unique) * IMAGE_S + warm_s + timing_s,
            "steps": Steps(image=IMAGE_S, warm=warm_s, block=timing_s / blocks)}

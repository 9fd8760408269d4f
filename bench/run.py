"""``planefx bench``: measuring each project's settings and writing the table.

``planefx bench``: run time against error for every setting that trades one for the other.

For each project and each setting (resolution scale, MSAA samples, transparency sort mode,
shadow polygon offset, depth-buffer format, stencil clipping) this measures

- **time**: the frame time (render + readback, :attr:`FrameStats.frame_ms`) at the project's
  real resolution (times the setting's scale), after warm-up, *as a ratio* to the project's
  opaque-only frame (every other pass and plugin disabled, project size, no MSAA, depth24).
  Setting and baseline frames are interleaved one by one, so a change in machine load affects
  both alike; ``time_ratio`` is the median of the per-pair ratios, ``ratio_iqr`` their
  interquartile range (differences below it are noise); ``frame_ms`` and ``baseline_ms`` are
  the medians of the frames;
- **error** at a modest size (:data:`ERROR_SIZE`, the reference renderer is the slow part):
  the GL image rendered with the setting at that size times the scale (resampled to that size:
  pixel replication up, box filter down) against
  ``point``: ``reference.render`` at that size (the SPEC image, one ray per pixel centre) and
  ``ss``: the reference rendered at ``k`` times the size and box-filtered down (the anti-aliased
  ideal each pixel's area average approaches; MSAA is judged against it).
  Metrics: ``mae`` = mean absolute channel difference as a fraction of full scale (times 255:
  8-bit levels), ``off`` = fraction of pixels with a channel off by more than 2/255;
  ``off_interior`` = the SPEC check: fraction of non-edge pixels off by more than 2/255
  against the point reference.

The Pareto front (per project) is taken over (time_ratio, mae_ss): a setting is on it when no
other setting of the project is at least as fast and at least as accurate, and better in one;
settings rendering bit-identical images count as one point (:func:`mark_pareto`).
Outputs: ``bench.csv``, ``bench.json``, ``bench.png`` (error against time, the front marked).
See docs/bench.md for how to read them.
"""
from __future__ import annotations

import csv
import hashlib
import io
import statistics
from pathlib import Path

import numpy as np

from planefx.api import load_frame, plugin_passes
from planefx.bundled import projects_dir
from planefx.editor.files import write_json, write_text

from .metrics import ERROR_SIZE, SUPERSAMPLE, References, errors, resample_to
from .pareto import mark_pareto
from .plot import plot
from .progress import Progress
from .sweep import MSAA_SAMPLES, OPAQUE_ONLY, Setting, _offset_label, settings_for

COLUMNS = ("project", "group", "setting", "width", "height", "samples", "samples_gl", "depth",
           "sort", "offset", "reflection_clip", "shadow_clip", "frame_ms", "baseline_ms",
           "time_ratio", "ratio_iqr", "mae_point", "off_point", "off_interior", "mae_ss",
           "off_ss", "pareto", "image", "passes", "notes")


class _Renderers:
    """One Renderer per (samples, depth) on a shared context, each with its own plugins, and
    a separate one for the opaque-only baseline (so no target is reallocated between the
    interleaved frames)."""

    def __init__(self, ctx, make_plugins):
        self.ctx, self.make_plugins, self._r = ctx, make_plugins, {}

    def get(self, samples: int, depth: str, *, role: str = "setting"):
        from planefx.passes.renderer import Renderer
        key = (role, samples, depth)
        if key not in self._r:
            self._r[key] = Renderer(ctx=self.ctx, extra_passes=self.make_plugins(),
                                    samples=samples, depth=depth)
        return self._r[key]

    def release(self) -> None:
        for r in self._r.values():
            r.release()
        self._r.clear()


_GL_SAMPLES = 0x80A9


def gl_samples(renderer) -> int:
    """The sample count the driver gave the renderer's current target (GL_SAMPLES)."""
    from planefx.passes import gl
    renderer.target.bind()
    return int(gl.get_int(_GL_SAMPLES))


def probe_samples(ctx, counts) -> dict[int, int]:
    """{requested MSAA count: the count the driver allocates} (llvmpipe rounds 2 up to 4)."""
    from planefx.passes import gl
    from planefx.passes.target import FrameTarget
    out = {0: 0}
    for n in counts:
        t = FrameTarget(ctx, (4, 4), samples=n)
        t.bind()
        out[n] = int(gl.get_int(_GL_SAMPLES))
        t.release()
    gl.glBindFramebuffer(gl.FRAMEBUFFER, 0)
    return out


def _scaled(size, scale: float) -> tuple[int, int]:
    return max(1, round(size[0] * scale)), max(1, round(size[1] * scale))


def measure_project(path: Path, frame, settings: list[Setting], ctx, *,
                    progress: Progress, error_size, k: int, frames: int, warmup: int,
                    samples_gl: dict[int, int]) -> tuple[list[dict], dict]:
    """Rows (one per setting) and a summary for ``frame``, the project at ``path``: ``k`` the
    supersampling factor of the reference, ``frames`` the interleaved frame pairs timed per
    setting, ``samples_gl`` the driver's MSAA counts (:func:`probe_samples`)."""
    plugin_names: list[str] = []

    def make_plugins():
        passes = _plugins_for(frame, path)
        plugin_names[:] = [p.name for p in passes]
        return passes

    rs = _Renderers(ctx, make_plugins)
    name = path.stem
    try:
        progress.show(f"{name}: reference images")
        refs = References(frame, error_size, k)
        progress.step(f"{name}: reference done")
        base_r = rs.get(0, "depth24", role="baseline")
        full = frame.camera.size_px
        base_disabled = (*OPAQUE_ONLY, *plugin_names)
        for _ in range(warmup):
            base_r.render(frame, disabled=base_disabled)
        rows, measured = [], {}
        for s in settings:
            progress.show(f"{name}: {s.label}")
            key = s.key(samples_gl)
            if key in measured:
                first = measured[key]
                row = dict(first, group=s.group, setting=s.label, samples=s.samples,
                           notes=f"measured once with {first['setting']!r}: the driver gives "
                                 f"the same configuration")
            else:
                row = _measure_setting(name, frame, s, rs, base_r, base_disabled, full, refs,
                                       error_size, frames=frames, warmup=warmup)
                measured[key] = row
            rows.append(row)
            progress.step(f"{name}: {s.label}")
        mark_pareto(rows)
        summary = {"project": name, "path": str(path), "size": list(full),
                   "reference_s": round(refs.seconds, 2),
                   "pareto": [r["setting"] for r in rows if r["pareto"]]}
        return rows, summary
    finally:
        rs.release()


def _plugins_for(frame, path: Path) -> list:
    """Fresh instances of the plugin passes the project names."""
    if not frame.passes.plugins:
        return []
    passes, _problems = plugin_passes(frame, path)
    return passes


def _measure_setting(name, frame, s: Setting, rs, base_r, base_disabled, full, refs,
                     error_size, *, frames: int, warmup: int) -> dict:
    r = rs.get(s.samples, s.depth)
    f = s.apply(frame)
    timed = f.with_size(_scaled(full, s.scale))
    for _ in range(warmup):
        r.render(timed)
    base_ms, set_ms = [], []
    stats = None
    for _ in range(frames):  # interleaved frame by frame: load drift hits both alike
        base_ms.append(base_r.render(frame, disabled=base_disabled)[1].frame_ms)
        _, stats = r.render(timed)
        set_ms.append(stats.frame_ms)
    samples_gl = gl_samples(r)
    pair = sorted(t / b for t, b in zip(set_ms, base_ms))
    q1, ratio, q3 = (float(np.percentile(pair, q)) for q in (25, 50, 75))
    small, _ = r.render(f.with_size(_scaled(error_size, s.scale)))
    img = resample_to(small, error_size)
    mae_p, off_p = errors(img, refs.point_u8)
    _, off_i = errors(img, refs.point_u8, refs.interior)
    mae_s, off_s = errors(img, refs.ss_u8)
    so = f.passes.shadow.stitching_offset
    b, t = statistics.median(base_ms), statistics.median(set_ms)
    return {
        "project": name, "group": s.group, "setting": s.label,
        "width": timed.camera.size_px[0], "height": timed.camera.size_px[1],
        "samples": s.samples, "samples_gl": samples_gl, "depth": s.depth, "sort": f.passes.transparent.sort,
        "offset": _offset_label((so.factor, so.units) if so.enabled else None),
        "reflection_clip": f.passes.reflection.stencil_clip,
        "shadow_clip": f.passes.shadow.stencil_clip,
        "frame_ms": round(t, 3), "baseline_ms": round(b, 3), "time_ratio": round(ratio, 4),
        "ratio_iqr": round(q3 - q1, 4),
        "mae_point": round(mae_p, 6), "off_point": round(off_p, 6), "off_interior": round(off_i, 6),
        "mae_ss": round(mae_s, 6), "off_ss": round(off_s, 6), "pareto": False,
        "image": hashlib.sha1(img.tobytes()).hexdigest()[:12],
        "passes": "+".join(p.name for p in stats.passes if p.ran),
        "notes": "; ".join(f"{p.name}: {p.reason}" for p in stats.passes if p.reason),
    }


def write_csv(rows: list[dict], path: Path) -> None:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: r[k] for k in COLUMNS})
    write_text(path, buf.getvalue())




def run_bench(projects: list[Path], out_dir: Path, quick: bool = False, *,
              stream=None, ctx=None) -> int:
    """Run the sweep over ``projects`` (default: every ``projects/*.json``), write
    ``bench.csv``, ``bench.json`` and ``bench.png`` into ``out_dir`` (created if missing);
    returns the exit code (0). ``quick``: the first project only, a tiny subset of settings
    at a small size (for tests). ``stream``: where the progress bar goes (stderr); ``ctx``: a
    moderngl context to use (default: a headless one made and released here). Project errors
    propagate as :class:`editor.project.ProjectError`."""
    from planefx.passes.target import create_context
    paths = [Path(p) for p in projects] or sorted(projects_dir().glob("*.json"))
    if quick:
        paths = paths[:1]
    if not paths:
        raise ValueError("bench: no projects to measure")
    out_dir = Path(out_dir)
    frames = [load_frame(p, None)[1] for p in paths]  # validate every project first
    if quick:
        frames = [f.with_size((160, 90)) for f in frames]
    error_size = (80, 45) if quick else ERROR_SIZE
    k = 2 if quick else SUPERSAMPLE
    n_frames, warmup = (2, 1) if quick else (11, 2)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ValueError(f"--out: cannot create {str(out_dir)!r} ({e.strerror})") from None
    own_ctx = ctx is None
    ctx = ctx or create_context()
    max_samples = int(ctx.info.get("GL_MAX_SAMPLES", 8))
    unsupported = [f"msaa {n}x (GL_MAX_SAMPLES is {max_samples})" for n in MSAA_SAMPLES
                   if n > max_samples and not quick]
    plan = [settings_for(f, quick=quick, max_samples=max_samples) for f in frames]
    samples_gl = probe_samples(ctx, sorted({s.samples for p in plan for s in p} - {0}))
    progress = Progress(sum(len(s) + 1 for s in plan), stream=stream)
    all_rows, summaries = [], []
    try:
        for path, frame, settings in zip(paths, frames, plan):
            rows, summary = measure_project(path, frame, settings, ctx, progress=progress,
                                            error_size=error_size, k=k, frames=n_frames,
                                            warmup=warmup, samples_gl=samples_gl)
            all_rows += rows
            summaries.append(summary)
    finally:
        progress.close()
        info = dict(ctx.info)
        if own_ctx:
            ctx.release()
    doc = {"format": "planefx-bench", "version": 1, "quick": quick,
           "gl_renderer": info.get("GL_RENDERER"), "error_size": list(error_size),
           "supersample": k, "frames": n_frames, "warmup": warmup,
           "pareto_axes": ["time_ratio", "mae_ss"], "not_measured": unsupported,
           "columns": list(COLUMNS),
           "projects": summaries, "rows": all_rows}
    write_csv(all_rows, out_dir / "bench.csv")
    write_json(out_dir / "bench.json", doc)
    plot(all_rows, [s["project"] for s in summaries], out_dir / "bench.png")
    for s in summaries:
        print(f"{s['project']}: Pareto front: {', '.join(s['pareto'])}")
    for line in unsupported:
        print(f"not measured: {line}")
    print(f"wrote {out_dir / 'bench.csv'}, bench.json, bench.png")
    return 0

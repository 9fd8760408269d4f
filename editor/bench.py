"""``planefx bench``: run time against error for every setting that trades one for the other.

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

import copy
import csv
import hashlib
import io
import json
import math
import statistics
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from planefx.bundled import projects_dir

ERROR_SIZE = (320, 180)
SUPERSAMPLE = 4
OPAQUE_ONLY = ("reflection", "shadow", "transparent")
SORT_MODES = ("sorted", "unsorted", "depth_peel")
#: Shadow polygon offsets (factor, units) tried; None = stitching offset disabled.
OFFSETS = (None, (-0.5, -0.5), (-1.0, -1.0), (-2.0, -1.0), (-4.0, -4.0), (-16.0, -16.0))
COLUMNS = ("project", "group", "setting", "width", "height", "samples", "samples_gl", "depth",
           "sort", "offset", "reflection_clip", "shadow_clip", "frame_ms", "baseline_ms",
           "time_ratio", "ratio_iqr", "mae_point", "off_point", "off_interior", "mae_ss",
           "off_ss", "pareto", "image", "passes", "notes")


@dataclass(frozen=True)
class Setting:
    """One point of the sweep: the project's own settings except what is named here.

    ``scale`` multiplies the resolution (time at scale × project size, error at scale ×
    :data:`ERROR_SIZE`); ``offset`` "project" keeps the project's stitching offset, None
    disables it, else (factor, units); ``sort``/``reflection_clip``/``shadow_clip`` None keep
    the project's.
    """

    group: str
    label: str
    scale: float = 1.0
    samples: int = 0
    depth: str = "depth24"
    sort: str | None = None
    offset: object = "project"
    reflection_clip: bool | None = None
    shadow_clip: bool | None = None

    def apply(self, frame):
        """A copy of ``frame`` with this setting's pass settings (size unchanged)."""
        ps = copy.deepcopy(frame.passes)
        if self.sort is not None:
            ps.transparent.sort = self.sort
        if self.offset != "project":
            so = ps.shadow.stitching_offset
            if self.offset is None:
                so.enabled = False
            else:
                so.enabled, (so.factor, so.units) = True, self.offset
        if self.reflection_clip is not None:
            ps.reflection.stencil_clip = self.reflection_clip
        if self.shadow_clip is not None:
            ps.shadow.stencil_clip = self.shadow_clip
        return replace(frame, passes=ps)

    def key(self, samples_gl: dict[int, int]) -> tuple:
        """Settings with equal keys render identically (measured once); ``samples_gl`` maps a
        requested MSAA count to the one the driver gives."""
        return (self.scale, samples_gl.get(self.samples, self.samples), self.depth, self.sort,
                self.offset, self.reflection_clip, self.shadow_clip)


def _offset_label(offset) -> str:
    return "off" if offset is None else f"{offset[0]:g},{offset[1]:g}"


MSAA_SAMPLES = (2, 4, 8)


def settings_for(frame, *, quick: bool = False, max_samples: int = 8) -> list[Setting]:
    """The sweep for ``frame``: the project's defaults first, then one change at a time, each
    only where the scene has something it affects (sort: transparent objects; offset: a
    receiver and a light; stencil clip: mirrors / receivers). MSAA counts above
    ``max_samples`` (GL_MAX_SAMPLES) are left out."""
    ps = frame.passes
    out = [Setting("default", "project settings")]
    if quick:
        return out + [Setting("msaa", "msaa 2x", samples=2),
                      Setting("depth", "depth32f", depth="depth32f")]
    out += [Setting("resolution", f"scale {s:g}", scale=s) for s in (0.25, 0.5, 2.0)]
    out += [Setting("msaa", f"msaa {n}x", samples=n) for n in MSAA_SAMPLES if n <= max_samples]
    out.append(Setting("depth", "depth32f", depth="depth32f"))
    items = frame.items
    if any(it.transparent for it in items):
        out += [Setting("sort", f"sort {m}", sort=m) for m in SORT_MODES
                if m != ps.transparent.sort]
    if any(it.receiver for it in items) and frame.lights:
        so = ps.shadow.stitching_offset
        current = (so.factor, so.units) if so.enabled else None
        out += [Setting("offset", f"offset {_offset_label(o)}", offset=o) for o in OFFSETS
                if o != current]
        if ps.shadow.stencil_clip:
            out.append(Setting("stencil", "shadow clip off", shadow_clip=False))
    if any(it.mirror for it in items) and ps.reflection.stencil_clip:
        out.append(Setting("stencil", "reflection clip off", reflection_clip=False))
    return out


# ---------------------------------------------------------------------------- images
def box_down(img: np.ndarray, k: int) -> np.ndarray:
    """(H·k, W·k, C) -> (H, W, C) mean over k×k blocks (float64)."""
    h, w = img.shape[0] // k, img.shape[1] // k
    return img[:h * k, :w * k].reshape(h, k, w, k, -1).mean(axis=(1, 3))


def resample_to(img_u8: np.ndarray, size_px: tuple[int, int]) -> np.ndarray:
    """``img_u8`` (h, w, 3) brought to ``size_px`` (W, H): pixel replication when it is an
    integer factor smaller, box filter (then rounding) when an integer factor larger."""
    h, w = img_u8.shape[:2]
    W, H = size_px
    if (w, h) == (W, H):
        return img_u8
    if W % w == 0 and H % h == 0 and W // w == H // h:
        k = W // w
        return np.repeat(np.repeat(img_u8, k, axis=0), k, axis=1)
    if w % W == 0 and h % H == 0 and w // W == h // H:
        return np.floor(box_down(img_u8.astype(np.float64), w // W) + 0.5).astype(np.uint8)
    raise ValueError(f"cannot resample {w}x{h} to {W}x{H} by an integer factor")


def errors(img_u8: np.ndarray, truth_u8: np.ndarray, mask: np.ndarray | None = None):
    """(mean absolute error in [0, 1], fraction of pixels with a channel off by > 2/255),
    optionally over ``mask`` (h, w) bool only."""
    diff = np.abs(img_u8.astype(np.int16) - truth_u8.astype(np.int16))
    off = diff.max(axis=2) > 2
    if mask is not None:
        n = int(mask.sum())
        return (float(diff[mask].mean()) / 255 if n else 0.0,
                float(off[mask].sum()) / n if n else 0.0)
    return float(diff.mean()) / 255, float(off.mean())


class References:
    """Reference images of one frame at the error size, computed once per run."""

    def __init__(self, frame, error_size, k: int):
        from planefx import reference
        from planefx.reference.image import quantize
        t0 = time.perf_counter()
        small = frame.with_size(error_size)
        point = reference.render(small)
        self.point_u8 = point.to_uint8()
        self.interior = point.interior_mask()
        big = reference.render(frame.with_size((error_size[0] * k, error_size[1] * k)))
        self.ss_u8 = quantize(box_down(big.rgb, k))
        self.seconds = time.perf_counter() - t0


# ---------------------------------------------------------------------------- progress
class Progress:
    """A plain-text progress bar on ``stream`` (stderr), redrawn in place with ``\\r``."""

    def __init__(self, total: int, stream=None, width: int = 30):
        self.total, self.done, self.width = max(total, 1), 0, width
        self.stream = stream if stream is not None else sys.stderr
        self.t0 = time.perf_counter()
        self._last = 0

    def step(self, label: str, n: int = 1) -> None:
        self.done = min(self.done + n, self.total)
        self.show(label)

    def show(self, label: str) -> None:
        filled = int(self.width * self.done / self.total)
        bar = "#" * filled + "." * (self.width - filled)
        line = (f"\rbench [{bar}] {self.done}/{self.total} "
                f"{time.perf_counter() - self.t0:5.0f}s {label}")[:100]
        pad = max(0, self._last - len(line))
        self.stream.write(line + " " * pad)
        self.stream.flush()
        self._last = len(line)

    def close(self) -> None:
        self.stream.write("\n")
        self.stream.flush()


# ---------------------------------------------------------------------------- measuring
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
    from planefx.editor.cli import make_plugins
    passes, _problems = make_plugins(frame, path)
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


def mark_pareto(rows: list[dict], x: str = "time_ratio", y: str = "mae_ss") -> None:
    """Set ``row["pareto"]``: no other point has x <= and y <= with one of them strictly less.

    Rows with the same ``image`` (bit-identical GL images at the error size, e.g. polygon
    offsets that change nothing) are one point: its representative is the project's own
    setting when among them, else the first; its x the median over the group (the members'
    spread is timing noise). The other members are never on the front; their ``notes`` name
    the representative.
    """
    groups: dict[object, list[dict]] = {}
    for i, r in enumerate(rows):
        groups.setdefault(r.get("image", i), []).append(r)
    points = []
    for members in groups.values():
        rep = next((m for m in members if m["group"] == "default"),
                   next((m for m in members if m.get("samples") == m.get("samples_gl")),
                        members[0]))
        points.append((statistics.median(m[x] for m in members), rep[y], rep))
        for m in members:
            m["pareto"] = False
            if m is not rep:
                same = f"same image as {rep['setting']!r}"
                m["notes"] = "; ".join(filter(None, (m.get("notes"), same)))
    for px_, py_, rep in points:
        rep["pareto"] = not any(
            o is not rep and ox <= px_ and oy <= py_ and (ox < px_ or oy < py_)
            for ox, oy, o in points)


# ---------------------------------------------------------------------------- outputs
def write_csv(rows: list[dict], path: Path) -> None:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: r[k] for k in COLUMNS})
    _atomic_text(path, buf.getvalue())


def _atomic_text(path: Path, text: str) -> None:
    from planefx.editor.cli import atomic_write
    atomic_write(path, lambda tmp: tmp.write_text(text))


def plot(rows: list[dict], projects: list[str], path: Path, *, x: str = "time_ratio",
         y: str = "mae_ss") -> None:
    """One panel per project: error (log scale, in /255 levels) against time ratio; dominated
    settings grey, the Pareto front red and joined by a line, every point labelled."""
    from PIL import Image, ImageDraw, ImageFont
    pw, ph, ml, mr, mt, mb = 900, 460, 70, 30, 36, 48
    img = Image.new("RGB", (pw, ph * max(1, len(projects))), "white")
    d = ImageDraw.Draw(img)
    font = ImageFont.load_default()
    for pi, name in enumerate(projects):
        rs = [r for r in rows if r["project"] == name]
        oy = pi * ph
        x0, x1, y0, y1 = ml, pw - mr, oy + mt, oy + ph - mb
        d.rectangle([x0, y0, x1, y1], outline="black")
        d.text((x0, oy + 10), f"{name}: error against the supersampled reference vs frame time "
               f"(ratio to opaque-only); red = Pareto front", fill="black", font=font)
        if not rs:
            continue
        xs = [r[x] for r in rs]
        ys = [max(r[y] * 255, 1e-3) for r in rs]
        xlo, xhi = 0.0, max(xs) * 1.08 or 1.0
        ylo = 10 ** math.floor(math.log10(min(ys)))
        yhi = 10 ** math.ceil(math.log10(max(ys) * 1.01))
        if yhi <= ylo:
            yhi = ylo * 10

        def px(v):
            return x0 + (v - xlo) / (xhi - xlo) * (x1 - x0)

        def py(v):
            v = max(v * 255, 1e-3)
            return y1 - (math.log10(v) - math.log10(ylo)) / (math.log10(yhi) - math.log10(ylo)) \
                * (y1 - y0)

        for t in _nice_ticks(xlo, xhi):
            X = px(t)
            d.line([X, y1, X, y1 + 4], fill="black")
            d.line([X, y0, X, y1], fill=(235, 235, 235))
            d.text((X - 8, y1 + 6), f"{t:g}", fill="black", font=font)
        decade = ylo
        while decade <= yhi * 1.0001:
            for m in (1, 2, 5):
                v = decade * m
                if ylo <= v <= yhi * 1.0001:
                    Y = py(v / 255)
                    d.line([x0 - 4, Y, x0, Y], fill="black")
                    d.line([x0, Y, x1, Y], fill=(235, 235, 235))
                    d.text((x0 - 44, Y - 5), f"{v:g}", fill="black", font=font)
            decade *= 10
        d.text(((x0 + x1) // 2 - 120, y1 + 24), "frame time / opaque-only frame time",
               fill="black", font=font)
        d.text((x0 + 4, y0 + 4), "mean abs error (/255, log)", fill="black", font=font)
        front = sorted((r for r in rs if r["pareto"]), key=lambda r: r[x])
        if len(front) > 1:
            d.line([(px(r[x]), py(r[y])) for r in front], fill=(220, 40, 40), width=2)
        clusters: list[list] = []  # points closer than 8 px share one label
        for r in sorted(rs, key=lambda r: (r[x], r[y])):
            X, Y = px(r[x]), py(r[y])
            col = (220, 40, 40) if r["pareto"] else (120, 120, 120)
            rad = 5 if r["pareto"] else 3
            d.ellipse([X - rad, Y - rad, X + rad, Y + rad], fill=col)
            for c in clusters:
                if abs(c[0] - X) < 8 and abs(c[1] - Y) < 8:
                    c[2].append(r)
                    break
            else:
                clusters.append([X, Y, [r]])
        placed: list[tuple] = []  # label boxes drawn so far: shift a label down until free
        for X, Y, members in clusters:
            names = [m["setting"] for m in members]
            text = "\n".join(", ".join(names[i:i + 3]) for i in range(0, len(names), 3))
            col = (220, 40, 40) if any(m["pareto"] for m in members) else (90, 90, 90)
            ty = Y - 6
            while True:
                box = d.multiline_textbbox((X + 8, ty), text, font=font, spacing=1)
                if not any(box[0] < b[2] and b[0] < box[2] and box[1] < b[3] and b[1] < box[3]
                           for b in placed):
                    break
                ty += 11
            if ty != Y - 6:
                d.line([X + 2, Y + 2, X + 8, ty + 4], fill=col)
            placed.append(box)
            d.multiline_text((X + 8, ty), text, fill=col, font=font, spacing=1)
    from planefx.editor.cli import atomic_write
    atomic_write(path, lambda tmp: img.save(tmp, format="PNG"))


def _nice_ticks(lo: float, hi: float, n: int = 8) -> list[float]:
    raw = (hi - lo) / n
    mag = 10 ** math.floor(math.log10(raw))
    step = min((m * mag for m in (1, 2, 5, 10) if m * mag >= raw), default=mag * 10)
    t = math.ceil(lo / step) * step
    out = []
    while t <= hi + 1e-12:
        out.append(round(t, 10))
        t += step
    return out


def pareto_table(rows: list[dict], project: str) -> str:
    """The Pareto-front rows of ``project`` as a Markdown table (fastest first)."""
    front = sorted((r for r in rows if r["project"] == project and r["pareto"]),
                   key=lambda r: r["time_ratio"])
    lines = ["| setting | size | time ratio | frame ms | mae_ss (/255) | off_ss | "
             "mae_point (/255) | off_interior |", "|---|---|---|---|---|---|---|---|"]
    for r in front:
        lines.append(f"| {r['setting']} | {r['width']}x{r['height']} | {r['time_ratio']:.2f} | "
                     f"{r['frame_ms']:.1f} | {r['mae_ss'] * 255:.2f} | {r['off_ss']:.2%} | "
                     f"{r['mae_point'] * 255:.2f} | {r['off_interior']:.2%} |")
    return "\n".join(lines)


# ---------------------------------------------------------------------------- entry point
def run_bench(projects: list[Path], out_dir: Path, quick: bool = False, *,
              stream=None, ctx=None) -> int:
    """Run the sweep over ``projects`` (default: every ``projects/*.json``), write
    ``bench.csv``, ``bench.json`` and ``bench.png`` into ``out_dir`` (created if missing);
    returns the exit code (0). ``quick``: the first project only, a tiny subset of settings
    at a small size (for tests). ``stream``: where the progress bar goes (stderr); ``ctx``: a
    moderngl context to use (default: a headless one made and released here). Project errors
    propagate as :class:`editor.project.ProjectError`."""
    from planefx.editor.cli import UsageError, load_frame
    from planefx.passes.target import create_context
    paths = [Path(p) for p in projects] or sorted(projects_dir().glob("*.json"))
    if quick:
        paths = paths[:1]
    if not paths:
        raise UsageError("bench: no projects to measure")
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
        raise UsageError(f"--out: cannot create {str(out_dir)!r} ({e.strerror})") from None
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
    _atomic_text(out_dir / "bench.json", json.dumps(doc, indent=1) + "\n")
    plot(all_rows, [s["project"] for s in summaries], out_dir / "bench.png")
    for s in summaries:
        print(f"{s['project']}: Pareto front: {', '.join(s['pareto'])}")
    for line in unsupported:
        print(f"not measured: {line}")
    print(f"wrote {out_dir / 'bench.csv'}, bench.json, bench.png")
    return 0

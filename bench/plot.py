"""The bench's plot: error against time per project, the Pareto front joined (PNG)."""
from __future__ import annotations

import math
from pathlib import Path

from planefx.editor.files import atomic_write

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

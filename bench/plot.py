"""The bench's plot (matplotlib, PNG and SVG): per project, error against time ratio.

One panel per project: error (log scale, 1/255 levels) up, time ratio across. One marker per
point (settings with identical images) at its fastest member's median with that member's 95 %
interval as a horizontal error bar; the other members' medians as ticks on the same line.
Red filled: on the front; red open: on the front in a tie; grey: off the front; the front is
joined. Labels sit in a column right of the panel, spread so they never overlap, each tied to
its point by a leader line.
"""
from __future__ import annotations

import textwrap
from pathlib import Path

from matplotlib.ticker import FuncFormatter

from planefx.editor.files import atomic_write

from .pareto import Axes, fastest, member_label, points

FRONT, OFF = "#d62728", "#7f7f7f"
#: errors below this (1/255 levels) are drawn at it (log axis)
ERROR_FLOOR = 1e-3
_WIDTH_IN, _DPI = 12.0, 110
_AX_LEFT, _AX_RIGHT, _LABEL_X = 0.07, 0.58, 0.60


def spread(targets: list[float], heights: list[float], lo: float, hi: float) -> list[float]:
    """Centres for labels of ``heights`` as close as possible (least squares) to ``targets``
    (same units, up = larger) with no two overlapping, inside [lo, hi] where they fit:
    isotonic regression (pool adjacent violators) on the targets less the stacked offsets."""
    order = sorted(range(len(targets)), key=lambda i: targets[i])
    c, acc = [], 0.0
    for j, i in enumerate(order):
        if j:
            acc += (heights[order[j - 1]] + heights[i]) / 2
        c.append(acc)
    blocks: list[list[float]] = []  # [sum, count]
    for j, i in enumerate(order):
        blocks.append([targets[i] - c[j], 1])
        while len(blocks) > 1 and blocks[-2][0] / blocks[-2][1] > blocks[-1][0] / blocks[-1][1]:
            s, n = blocks.pop()
            blocks[-1][0] += s
            blocks[-1][1] += n
    q = [s / n for s, n in blocks for _ in range(int(n))]
    if order:
        bottom = lo + heights[order[0]] / 2
        top = hi - heights[order[-1]] / 2 - c[-1]
        q = [max(bottom, min(v, top)) if top >= bottom else bottom for v in q]
    out = [0.0] * len(targets)
    for j, i in enumerate(order):
        out[i] = q[j] + c[j]
    return out


def _label(members: list[dict], ax: Axes) -> str:
    """The settings of a point with their time ratios (``name ratio``, ``·``-joined)."""
    text = " · ".join(f"{member_label(m, members)} {m[ax.x]:.2f}" for m in members)
    if len(members) > 1:
        text += " (same image)"
    return "\n".join(textwrap.wrap(text, 60, break_on_hyphens=False))


def _panel(fig, axes, rows: list[dict], summary: dict, ax: Axes) -> None:
    groups = [g for g in points(rows, ax) if fastest(g, ax)[ax.y] is not None]
    if not groups:
        axes.text(0.5, 0.5, "no settings with an image", ha="center", transform=axes.transAxes)
        return
    pts = []
    for g in groups:
        f = fastest(g, ax)
        on = any(m["pareto"] for m in g)
        tie = on and bool(next(m for m in g if m["pareto"])["tie"])
        pts.append((f, g, max(f[ax.y] * 255, ERROR_FLOOR), on, tie))
    for f, g, y, on, tie in pts:
        col = FRONT if on else OFF
        axes.errorbar([f[ax.x]], [y], xerr=[[f[ax.x] - f[ax.lo]], [f[ax.hi] - f[ax.x]]],
                      fmt="o", ms=7 if on else 5, color=col, mfc="white" if tie else col,
                      mec=col, mew=1.5, elinewidth=1.2, capsize=3, zorder=3)
        if len(g) > 1:
            axes.plot([m[ax.x] for m in g], [y] * len(g), "|", color="black", ms=9, mew=1,
                      zorder=4)
    front = sorted((p for p in pts if p[3] and not p[4]), key=lambda p: p[0][ax.x])
    if len(front) > 1:
        axes.plot([p[0][ax.x] for p in front], [p[2] for p in front], "-", color=FRONT,
                  lw=1.2, alpha=0.7, zorder=2)
    xmax = max(p[0][ax.hi] for p in pts)
    axes.set_xlim(0, xmax * 1.06)
    ys = [p[2] for p in pts]
    axes.set_yscale("log")
    axes.set_ylim(min(ys) / 1.6, max(ys) * 1.6)
    axes.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    axes.yaxis.set_minor_formatter(FuncFormatter(
        lambda v, _: f"{v:g}" if f"{v:.0e}"[0] in "25" else ""))
    axes.grid(True, which="both", color="#e5e5e5", lw=0.6)
    axes.set_axisbelow(True)
    truth = ", ".join(summary.get("truth") or []) or "its own settings"
    axes.set_title(f"{summary['project']} ({summary['size'][0]}x{summary['size'][1]}; truth: "
                   f"{truth}; opaque-only frame {summary['baseline_ms']:.1f} ms)",
                   loc="left", fontsize=10)
    clock = "CPU" if ax.x.startswith("cpu") else "wall"
    axes.set_xlabel(f"frame time / opaque-only frame time ({clock} clock): median, 95 % interval")
    axes.set_ylabel("mean abs. error vs truth (1/255, log)")
    _labels(fig, axes, pts, ax)


def _labels(fig, axes, pts, ax: Axes) -> None:
    """The label column: one label per point, spread without overlap, with leader lines."""
    fig_w, fig_h = fig.get_size_inches() * fig.dpi
    box = axes.get_position()
    size = 8.0
    texts = [_label(p[1], ax) for p in pts]
    while True:
        line_px = size * 1.3 * fig.dpi / 72
        heights = [(t.count("\n") + 1) * line_px + 3 for t in texts]
        if sum(heights) <= box.height * fig_h * 1.15 or size <= 5.5:
            break
        size -= 0.5
    ys = [axes.transData.transform((p[0][ax.x], p[2]))[1] for p in pts]
    lo, hi = box.y0 * fig_h - 0.05 * box.height * fig_h, box.y1 * fig_h + 0.1 * box.height * fig_h
    placed = spread(ys, heights, lo, hi)
    for (f, g, y, on, tie), text, py in zip(pts, texts, placed):
        col = FRONT if on else "#444444"
        axes.annotate(text, xy=(f[ax.x], y), xycoords="data",
                      xytext=(_LABEL_X, py / fig_h), textcoords="figure fraction",
                      va="center", ha="left", fontsize=size, color=col,
                      arrowprops=dict(arrowstyle="-", color=col, lw=0.6, alpha=0.6,
                                      shrinkA=2, shrinkB=4),
                      annotation_clip=False)


def figure(rows: list[dict], projects: list[dict], *, ax: Axes = Axes()):
    """The matplotlib Figure of ``rows`` (``projects``: the run's summaries, one panel each);
    no GUI backend, no pyplot state."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    heights = []
    for p in projects:
        n = len(points([r for r in rows if r["project"] == p["project"]], ax))
        heights.append(max(4.2, 0.3 * n + 1.5))
    legend_in, title_in, below_in = 0.35, 0.35, 0.75  # inches: legend row, per panel
    total = sum(heights) + legend_in
    fig = Figure(figsize=(_WIDTH_IN, total), dpi=_DPI)
    FigureCanvasAgg(fig)
    top = legend_in
    for p, h in zip(projects, heights):
        y0 = (total - top - h + below_in) / total
        axes = fig.add_axes((_AX_LEFT, y0, _AX_RIGHT - _AX_LEFT,
                             (h - below_in - title_in) / total))
        _panel(fig, axes, [r for r in rows if r["project"] == p["project"]], p, ax)
        top += h
    handles = [Line2D([], [], ls="", marker="o", color=FRONT, label="on the front"),
               Line2D([], [], ls="", marker="o", color=FRONT, mfc="white",
                      label="on the front, tie (within the intervals)"),
               Line2D([], [], ls="", marker="o", color=OFF, label="off the front"),
               Line2D([], [], ls="", marker="|", color="black", ms=9,
                      label="times of settings with the same image")]
    fig.legend(handles=handles, loc="upper left", bbox_to_anchor=(_AX_LEFT, 1.0), ncol=4,
               frameon=False, fontsize=9)
    return fig


def plot(rows: list[dict], projects: list[dict], png: Path, svg: Path | None = None, *,
         ax: Axes = Axes()) -> None:
    """Write :func:`figure` to ``png`` and ``svg`` (atomically)."""
    fig = figure(rows, projects, ax=ax)
    atomic_write(Path(png), lambda tmp: fig.savefig(tmp, format="png"))
    if svg is not None:
        atomic_write(Path(svg), lambda tmp: fig.savefig(tmp, format="svg"))

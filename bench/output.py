"""The bench's tables: the columns of ``bench.csv`` / ``bench.json`` and the Markdown table of
points (``bench.md``, also printed), where settings with the same image share one line and
their times stand side by side."""
from __future__ import annotations

import csv
import io
from pathlib import Path

from planefx.editor.files import write_text

from .pareto import Axes, fastest, member_label, points

#: one row per (project, setting); docs/bench.md explains each
COLUMNS = ("project", "group", "setting", "point", "same_image", "width", "height", "samples",
           "samples_gl", "depth", "sort", "offset", "reflection_clip", "shadow_clip", "bounces",
           "light_samples", "frame_ms", "baseline_ms", "time_ratio", "ratio_lo", "ratio_hi",
           "cpu_ms", "cpu_baseline_ms", "cpu_ratio", "cpu_lo", "cpu_hi", "rounds",
           "block_frames", "mae_point", "off_point", "off_interior", "mae_ss", "off_ss",
           "pareto", "tie", "image", "passes", "review", "notes")


def write_csv(rows: list[dict], path: Path) -> None:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: r.get(k) for k in COLUMNS})
    write_text(path, buf.getvalue())


def _interval(r: dict, ax: Axes) -> str:
    return f"{r[ax.x]:.2f} [{r[ax.lo]:.2f}, {r[ax.hi]:.2f}]"


def _front(members: list[dict]) -> str:
    on = [m for m in members if m["pareto"]]
    if not on:
        return "no"
    tie = on[0]["tie"]
    return f"tie ({tie})" if tie else "yes"


def points_table(rows: list[dict], ax: Axes = Axes()) -> str:
    """One project's points as a Markdown table, fastest first: the settings of each point
    and their time ratios (median [95 % interval]) side by side, in the same order."""
    lines = ["| point | settings | time ratio [95 %] | mae_ss (/255) | off_interior | front |",
             "|---|---|---|---|---|---|"]
    groups = sorted(points(rows, ax), key=lambda g: fastest(g, ax)[ax.x])
    for g in groups:
        f = fastest(g, ax)
        err = "–" if f[ax.y] is None else f"{f[ax.y] * 255:.3g}"
        off = "–" if f.get("off_interior") is None else f"{f['off_interior']:.2%}"
        lines.append(f"| {f['point']} | {' · '.join(member_label(m, g) for m in g)} | "
                     f"{' · '.join(_interval(m, ax) for m in g)} | {err} | {off} | "
                     f"{_front(g)} |")
    return "\n".join(lines)


def markdown(rows: list[dict], projects: list[dict], ax: Axes, header: str) -> str:
    """``bench.md``: ``header``, then per project its truth and its points table."""
    out = [header, ""]
    for p in projects:
        mine = [r for r in rows if r["project"] == p["project"]]
        truth = ", ".join(p["truth"]) or "the project's own settings"
        out += [f"## {p['project']}", "",
                f"{p['size'][0]}x{p['size'][1]}; error against the reference of {truth}; "
                f"front: {', '.join(p['pareto'])}", "", points_table(mine, ax), ""]
    return "\n".join(out)

"""The Pareto front of a project's settings over (time, error), and its Markdown table."""
from __future__ import annotations

import statistics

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

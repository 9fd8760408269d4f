"""The Pareto front of a project's settings over (time, error), decided only where the
difference in time exceeds the intervals, and the *points* it is taken over.

- Settings whose GL images are bit-identical (same ``image`` hash) are one point: the same
  error, all their names. The point's time is its fastest member's; a member slower than
  that beyond both intervals (``lo`` above the fastest's ``hi``) is off the front (same image,
  more time), the others share the point's place.
- A point is off the front only when another point is at least as accurate (error ≤) and
  faster beyond the intervals (its ``hi`` below this one's ``lo``).
- A point on the front that another beats on the medians alone (error ≤, time ≤, one of
  them strictly) is a *tie*: which is faster is within the noise; ``tie`` names the others
  (by their first setting). The front points that are not ties are the front of the medians.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Axes:
    """The row keys the front is taken over: time (median) ``x``, its interval ``lo``..``hi``,
    error ``y``."""

    x: str = "time_ratio"
    lo: str = "ratio_lo"
    hi: str = "ratio_hi"
    y: str = "mae_ss"


#: the time on the cpu clock (see :mod:`.timing`)
CPU = Axes("cpu_ratio", "cpu_lo", "cpu_hi")
#: the axes of each clock
BY_CLOCK = {"wall": Axes(), "cpu": CPU}


def points(rows: list[dict], ax: Axes = Axes()) -> list[list[dict]]:
    """Rows grouped by identical image (rows without an image alone), in order of first
    appearance; in each group the project's own setting first, then by time."""
    groups: dict[object, list[dict]] = {}
    for i, r in enumerate(rows):
        groups.setdefault(r.get("image") or ("row", i), []).append(r)
    return [sorted(g, key=lambda r: (r["group"] != "default", r[ax.x])) for g in groups.values()]


def fastest(members: list[dict], ax: Axes = Axes()) -> dict:
    """The member a point's time is taken from: the lowest median time."""
    return min(members, key=lambda r: r[ax.x])


def member_label(m: dict, members: list[dict]) -> str:
    """A point member's name; "(slower)" when its point is on the front but it is not (the
    same image, slower beyond the interval)."""
    slower = not m["pareto"] and any(o["pareto"] for o in members)
    return f"{m['setting']} (slower)" if slower else m["setting"]


def _beats(q: dict, p: dict, ax: Axes) -> bool:
    """q is at least as good as p on both medians and better on one."""
    x, y = ax.x, ax.y
    return q[y] <= p[y] and q[x] <= p[x] and (q[y] < p[y] or q[x] < p[x])


def _clearly_beats(q: dict, p: dict, ax: Axes) -> bool:
    """q is at least as accurate and faster beyond both intervals."""
    return q[ax.y] <= p[ax.y] and q[ax.hi] < p[ax.lo]


def mark_front(rows: list[dict], ax: Axes = Axes()) -> list[list[dict]]:
    """Set, on every row of one project, ``point`` (1-based, per :func:`points`),
    ``same_image`` (the other members' names), ``pareto`` (on the front) and ``tie`` (the
    points it ties with, by their first setting's name); rows without an error
    (``mae_ss`` None) are never on the front. Returns the points."""
    groups = points(rows, ax)
    reps = []
    for i, members in enumerate(groups, 1):
        f = fastest(members, ax)
        for m in members:
            m["point"] = i
            m["same_image"] = "; ".join(o["setting"] for o in members if o is not m)
            m["pareto"], m["tie"] = False, ""
        if f[ax.y] is not None:
            reps.append((f, members))
    for f, members in reps:
        others = [(q, ms) for q, ms in reps if q is not f]
        if any(_clearly_beats(q, f, ax) for q, _ in others):
            continue
        tie = "; ".join(ms[0]["setting"] for q, ms in others if _beats(q, f, ax))
        for m in members:
            if m is f or not m[ax.lo] > f[ax.hi]:
                m["pareto"], m["tie"] = True, tie
            else:
                m["notes"] = "; ".join(filter(None, (
                    m.get("notes"), f"same image as {f['setting']!r}, slower beyond the "
                                    f"interval")))
    return groups

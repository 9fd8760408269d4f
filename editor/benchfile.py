"""Reading ``planefx bench`` results (``bench.json``, see docs/bench.md) for the editor's
Benchmark Results window, and what the window shows of a row: no GL, no GUI.

:func:`load_bench` reads the file like a project file (a regular file within the
``project_bytes`` budget, UTF-8, scanned for depth and non-finite numbers) and checks what the
window uses: ``format`` "planefx-bench", ``version`` >= 2, ``clock`` and per row
``project``, ``setting``, both clocks' ratio and interval (> 0), ``pareto``; the error and
frame-time columns may be null or absent. A bad file is an :class:`InputError` whose ``str``
is the one line ``FILE: $.rows[2].time_ratio: reason``. Other fields are kept as they are.

Errors are shown in the units of docs/bench.md: ``mae_*`` in 1/255 levels, ``off_*`` in
per cent of the pixels; on the window's log axis a value below :data:`ERROR_FLOOR` (0 is
common) is drawn at it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from planefx.passes.limits import DEFAULT_LIMITS, Limits
from planefx.passes.validate import At, InputError, scan, show

from .inputs import read_json_file

__all__ = ["log_ticks", "BenchResults", "load_bench", "default_path", "CLOCKS", "ERRORS", "ERROR_FLOOR",
           "DEFAULT_NAME", "time_of", "error_of", "interval_text", "error_text", "front_text",
           "COLUMNS", "sort_rows", "nearest"]

FORMAT = "planefx-bench"
#: where ``planefx bench`` writes by default, relative to the folder it ran in
DEFAULT_NAME = Path("bench-out") / "bench.json"
#: clock -> the row keys of its time ratio: (median, interval low, interval high)
CLOCKS = {"wall": ("time_ratio", "ratio_lo", "ratio_hi"),
          "cpu": ("cpu_ratio", "cpu_lo", "cpu_hi")}
#: error column -> (factor to the shown unit, the unit)
ERRORS = {"mae_ss": (255.0, "1/255"), "mae_point": (255.0, "1/255"),
          "off_interior": (100.0, "%"), "off_ss": (100.0, "%"), "off_point": (100.0, "%")}
#: errors below this (shown units) sit at it on the log axis
ERROR_FLOOR = 1e-3


@dataclass
class BenchResults:
    """A checked ``bench.json``: its ``path``, the ``clock`` its front was decided on, the
    ``projects`` in order of first appearance, every row (dicts as the file has them) and
    the GL renderer it ran on."""

    path: Path
    clock: str
    projects: list[str]
    rows: list[dict] = field(default_factory=list)
    gl_renderer: str = ""

    def rows_of(self, project: str) -> list[int]:
        """Indices into :attr:`rows` of ``project``'s rows, in file order."""
        return [i for i, r in enumerate(self.rows) if r["project"] == project]


def default_path(folder) -> Path | None:
    """``folder/bench-out/bench.json`` when that file exists, else None."""
    p = Path(folder) / DEFAULT_NAME
    return p if p.is_file() else None


def _row(a: At) -> dict:
    if not isinstance(a.value, dict):
        a.wrong_kind("an object")
    f = a.fields(a.value.keys())
    row = dict(a.value)
    row["project"] = f.req("project").string()
    row["setting"] = f.req("setting").string()
    for keys in CLOCKS.values():
        for k in keys:
            row[k] = f.req(k).number(gt=0)
    row["pareto"] = f.req("pareto").boolean()
    row["tie"] = f.get("tie", lambda t: t.string(nonempty=False) if t.value else "", "")
    for k in (*ERRORS, "frame_ms"):
        row[k] = f.get(k, lambda e: None if e.value is None else e.number(ge=0), None)
    return row


def load_bench(path, limits: Limits = DEFAULT_LIMITS) -> BenchResults:
    """The checked results in the ``bench.json`` at ``path`` (see the module docstring)."""
    file = str(path)
    root = At(file, "$", read_json_file(path, "project_bytes", limits))
    scan(root, limits)
    if not isinstance(root.value, dict):
        root.wrong_kind(f"an object (a {FORMAT} file)")
    top = root.fields(root.value.keys())
    fmt = top.req("format")
    if fmt.value != FORMAT:
        fmt.fail(f"must be {FORMAT!r} (written by planefx bench), got {show(fmt.value)}")
    top.req("version").integer(lo=2)
    clock = top.req("clock").choice(tuple(CLOCKS))
    rows = [_row(a) for a in top.req("rows").array()]
    projects = list(dict.fromkeys(r["project"] for r in rows))
    gl = top.get("gl_renderer", lambda g: g.value if isinstance(g.value, str) else "", "")
    return BenchResults(Path(path), clock, projects, rows, gl or "")


# --- what the window shows of a row ---------------------------------------------------------

def time_of(row: dict, clock: str) -> tuple[float, float, float]:
    """(median, low, high) of ``row``'s time ratio on ``clock``."""
    return tuple(row[k] for k in CLOCKS[clock])


def error_of(row: dict, column: str) -> float | None:
    """``row``'s error ``column`` in the shown unit, at least :data:`ERROR_FLOOR`; None
    when the row has none."""
    v = row.get(column)
    return None if v is None else max(v * ERRORS[column][0], ERROR_FLOOR)


def interval_text(row: dict, clock: str) -> str:
    x, lo, hi = time_of(row, clock)
    return f"{x:.2f} [{lo:.2f}, {hi:.2f}]"


def error_text(row: dict, column: str) -> str:
    v = row.get(column)
    return "–" if v is None else f"{v * ERRORS[column][0]:.3g}"


def front_text(row: dict) -> str:
    """"yes", "tie (OTHERS)" or "no": the row on its project's front (docs/bench.md)."""
    if not row["pareto"]:
        return "no"
    return f"tie ({row['tie']})" if row["tie"] else "yes"


def _time_key(clock):
    return lambda r: time_of(r, clock)[0]


#: the table's columns: (key, header, sort key of a row given the clock)
COLUMNS = (("setting", "setting", lambda clock: lambda r: r["setting"].lower()),
           ("time", "time ratio [95 %]", _time_key),
           ("frame_ms", "frame ms", lambda clock: lambda r: r.get("frame_ms")),
           *((k, f"{k} ({ERRORS[k][1]})", lambda clock, k=k: lambda r: r.get(k))
             for k in ERRORS),
           ("front", "front", lambda clock: lambda r: (not r["pareto"], bool(r["tie"]))))


def sort_rows(rows: list[dict], indices: list[int], key: str, descending: bool,
              clock: str) -> list[int]:
    """``indices`` (into ``rows``) ordered by table column ``key``; rows without a value
    last either way, ties in file order."""
    by = next((c[2](clock) for c in COLUMNS if c[0] == key), None)
    if by is None:
        raise ValueError(f"unknown column {key!r}; expected one of "
                         f"{', '.join(c[0] for c in COLUMNS)}")
    have = [i for i in indices if by(rows[i]) is not None]
    none = [i for i in indices if by(rows[i]) is None]
    return sorted(have, key=lambda i: by(rows[i]), reverse=descending) + none


def nearest(rows: list[dict], indices: list[int], at: tuple[float, float], clock: str,
            column: str, spans: tuple[float, float], radius: float = 0.04) -> int | None:
    """The row of ``indices`` whose point is nearest plot position ``at`` (time, error),
    distances measured as fractions of the axes' ``spans`` (time range, log10 error
    range), if within ``radius``; else None."""
    best, best_d = None, radius
    x, y = at
    if y <= 0:
        return None
    for i in indices:
        e = error_of(rows[i], column)
        if e is None:
            continue
        dx = (time_of(rows[i], clock)[0] - x) / max(spans[0], 1e-12)
        dy = (math.log10(e) - math.log10(y)) / max(spans[1], 1e-12)
        d = math.hypot(dx, dy)
        if d <= best_d:
            best, best_d = i, d
    return best


#: mantissas of log-axis ticks, coarse to fine
_MANTISSAS = ((1,), (1, 2, 5), (1, 1.5, 2, 3, 5, 7),
              (1, 1.2, 1.4, 1.6, 1.8, 2, 2.5, 3, 3.5, 4, 5, 6, 7, 8, 9))


def log_ticks(lo: float, hi: float, want: int = 4) -> list[tuple[str, float]]:
    """Labelled ticks for a log axis from ``lo`` to ``hi`` (> 0): the coarsest of 1, 1-2-5,
    1-1.5-2-3-5-7 and a finer set per decade giving at least ``want`` ticks in the range (a
    range of 0.97 to 2.34 gets 1, 1.2, ..., 2), labelled as short as they read (``0.001``,
    ``1.5``)."""
    lo, hi = max(min(lo, hi), 1e-12), max(lo, hi, 1e-12)
    ticks: list[float] = []
    for mantissas in _MANTISSAS:
        ticks = [float(f"{m}e{k}") for k in range(math.floor(math.log10(lo)),
                                              math.ceil(math.log10(hi)) + 1)
                 for m in mantissas if lo <= float(f"{m}e{k}") <= hi]
        if len(ticks) >= want:
            break
    if len(ticks) < 2:  # a range within one step of 1..9: its ends
        ticks = sorted({lo, hi})
    return [(f"{t:.3g}", t) for t in ticks]

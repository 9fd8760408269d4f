"""The Benchmark Results window (View > Benchmark Results...): which ``bench.json`` it shows
(:mod:`editor.benchfile` reads it), the project, error column and clock of its plot, the
table's sort and the highlighted row; ``state.bench`` (:class:`editor.state.BenchView`).

None of these is an edit of the project (no undo, never saved). A file that does not load
leaves the window open with the reader's one line in ``state.bench.error``."""
from __future__ import annotations

from planefx.passes.validate import InputError

from ..benchfile import CLOCKS, COLUMNS, ERRORS, default_path, load_bench, sort_rows
from ..state import AppState
from .files import open_file_dialog, start_folder, typed_path

__all__ = ["open_bench", "close_bench", "load_bench_file", "browse_bench", "bench_project",
           "bench_column", "bench_clock", "bench_select", "bench_sort", "bench_rows"]


def open_bench(state: AppState) -> None:
    """Open the window; the first time, on ``bench-out/bench.json`` beside the project (or
    in the current directory for an untitled one) when that file exists."""
    b = state.bench
    b.open = True
    if not b.path:
        found = default_path(start_folder(state))
        if found is not None:
            load_bench_file(state, str(found))
    state.changed()


def close_bench(state: AppState) -> None:
    state.bench.open = False
    state.changed()


def load_bench_file(state: AppState, text: str) -> bool:
    """Load the ``bench.json`` ``text`` names (a path as the file dialog takes it, relative
    to :func:`start_folder`); True when it loaded. The project shown stays when the new
    file has it, the clock becomes the file's."""
    b = state.bench
    b.path = text
    path = typed_path(start_folder(state), text) if text.strip() else None
    try:
        if path is None:
            raise InputError(None, None, "type the path of a bench.json, or Browse...")
        results = load_bench(path, state.limits)
    except InputError as e:
        b.results, b.error, b.selected = None, str(e), None
        state.changed()
        return False
    b.results, b.error, b.selected, b.clock = results, "", None, results.clock
    if b.project not in results.projects:
        b.project = results.projects[0] if results.projects else ""
    state.status = f"bench results: {path.name}, {len(results.rows)} rows"
    state.changed()
    return True


def browse_bench(state: AppState) -> None:
    """The file dialog for a bench.json, in the folder of the one shown if there is one."""
    fd = open_file_dialog(state, "bench")
    b = state.bench
    if b.results is not None:
        fd.folder = b.results.path.parent.resolve()


def bench_project(state: AppState, name: str) -> None:
    b = state.bench
    if b.results is None or name not in b.results.projects:
        raise ValueError(f"no project {name!r} in the bench results")
    if name != b.project:
        b.project, b.selected = name, None
        state.changed()


def _one_of(state: AppState, what: str, value: str, options) -> None:
    if value not in options:
        raise ValueError(f"{what} must be one of {', '.join(options)}, got {value!r}")
    setattr(state.bench, what.split()[-1], value)
    state.changed()


def bench_column(state: AppState, column: str) -> None:
    """The error column up the plot (:data:`editor.benchfile.ERRORS`)."""
    _one_of(state, "error column", column, ERRORS)


def bench_clock(state: AppState, clock: str) -> None:
    """The clock of the time ratios across the plot and in the table: "cpu" or "wall"."""
    _one_of(state, "clock", clock, CLOCKS)


def bench_select(state: AppState, index: int | None) -> None:
    """Highlight row ``index`` (into the results' rows; of the project shown) in the table
    and its point in the plot; the highlighted row again, or None: no highlight."""
    b = state.bench
    if index is not None and (b.results is None or index not in b.results.rows_of(b.project)):
        raise ValueError(f"no row {index!r} in project {b.project!r}")
    b.selected = None if index == b.selected else index
    state.changed()


def bench_sort(state: AppState, key: str, descending: bool = False) -> None:
    """Order the table by column ``key`` (:data:`editor.benchfile.COLUMNS`)."""
    if key not in [c[0] for c in COLUMNS]:
        raise ValueError(f"unknown column {key!r}")
    state.bench.sort = (key, bool(descending))
    state.changed()


def bench_rows(state: AppState) -> list[int]:
    """The project's rows in the table's order (indices into the results' rows)."""
    b = state.bench
    if b.results is None:
        return []
    return sort_rows(b.results.rows, b.results.rows_of(b.project), *b.sort, b.clock)

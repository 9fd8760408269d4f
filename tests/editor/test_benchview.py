"""The Benchmark Results window without a window: reading real ``planefx bench --quick``
output (:mod:`editor.benchfile`), bad files as one line, and the window's actions (default
file, the file dialog, project / column / clock, sorting, the highlighted row)."""
from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

import pytest

from planefx.editor import actions as A
from planefx.editor import benchfile as B
from planefx.editor.project import load_project
from planefx.editor.state import AppState, RecentFiles

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def bench_json(quick_bench) -> Path:
    """Real ``planefx bench --quick`` output (tests/conftest.py)."""
    return quick_bench


@pytest.fixture
def state(tmp_path, bench_json) -> AppState:
    """The mirror project copied to tmp_path, with the bench output beside it."""
    shutil.copy(ROOT / "projects" / "mirror.json", tmp_path / "mirror.json")
    shutil.copytree(bench_json.parent, tmp_path / "bench-out")
    return AppState(project=load_project(tmp_path / "mirror.json"),
                    recent=RecentFiles(path=tmp_path / "recent.json"))


def test_reads_real_bench_output(bench_json):
    res = B.load_bench(bench_json)
    doc = json.loads(bench_json.read_text())
    table = list(csv.DictReader((bench_json.parent / "bench.csv").open()))
    assert res.clock == doc["clock"] and res.projects == ["mirror"]
    assert [r["setting"] for r in res.rows] == [r["setting"] for r in table]
    assert res.rows_of("mirror") == list(range(len(table)))
    for r, c in zip(res.rows, table):
        x, lo, hi = B.time_of(r, res.clock)
        assert 0 < lo <= x <= hi
        assert B.interval_text(r, "wall") == (f"{float(c['time_ratio']):.2f} "
                                              f"[{float(c['ratio_lo']):.2f}, "
                                              f"{float(c['ratio_hi']):.2f}]")
        assert B.front_text(r) == ("no" if c["pareto"] == "False" else
                                   f"tie ({c['tie']})" if c["tie"] else "yes")
        assert B.error_of(r, "mae_ss") == max(float(c["mae_ss"]) * 255, B.ERROR_FLOOR)
        assert B.error_text(r, "off_interior") == f"{float(c['off_interior']) * 100:.3g}"


def _bad(tmp_path, edit) -> str:
    doc = json.loads(Path(tmp_path / "bench-out" / "bench.json").read_text())
    edit(doc)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(ValueError) as e:
        B.load_bench(path)
    return str(e.value)


def test_bad_files_are_one_line(state, tmp_path):
    f = str(tmp_path / "bad.json")
    assert _bad(tmp_path, lambda d: d["rows"][1].update(time_ratio="fast")) == (
        f'{f}: $.rows[1].time_ratio: must be a number, got a string ("fast")')
    assert _bad(tmp_path, lambda d: d["rows"][0].pop("setting")) == (
        f"{f}: $.rows[0].setting: required field is missing")
    assert _bad(tmp_path, lambda d: d.update(format="planefx-project")) == (
        f"{f}: $.format: must be 'planefx-bench' (written by planefx bench), got "
        f'"planefx-project"')
    assert _bad(tmp_path, lambda d: d.update(clock="sundial")).startswith(
        f"{f}: $.clock: must be one of 'wall', 'cpu'")
    assert _bad(tmp_path, lambda d: d["rows"][2].update(cpu_lo=-1)) == (
        f"{f}: $.rows[2].cpu_lo: must be > 0, got -1")
    (tmp_path / "bad.json").write_text('{"format": "planefx-bench", ')
    with pytest.raises(ValueError, match=r"bad.json: line 1 column \d+: not valid JSON"):
        B.load_bench(tmp_path / "bad.json")
    with pytest.raises(ValueError, match=r"nothing.json: cannot read \(No such file"):
        B.load_bench(tmp_path / "nothing.json")


def test_the_window_opens_on_the_project_s_bench_output(state, tmp_path):
    A.open_bench(state)
    b = state.bench
    assert b.open and b.error == "" and b.project == "mirror"
    assert b.results.path == (tmp_path / "bench-out" / "bench.json").resolve()
    assert b.clock == b.results.clock
    A.close_bench(state)
    assert not state.bench.open and state.bench.results is not None  # kept for next time


def test_no_default_file_is_no_error(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    st = AppState(recent=RecentFiles(path=tmp_path / "recent.json"))
    A.open_bench(st)
    assert st.bench.open and st.bench.results is None and st.bench.error == ""


def test_a_bad_file_is_shown_inline_and_keeps_the_window(state, tmp_path):
    A.open_bench(state)
    (tmp_path / "bad.json").write_text("[1, 2]")
    assert not A.load_bench_file(state, "bad.json")  # relative to the project's folder
    assert state.bench.open and state.bench.results is None and state.messages == []
    assert state.bench.error == f"{tmp_path / 'bad.json'}: $: must be an object (a " \
                                "planefx-bench file), got an array ([1, 2])"
    assert not A.load_bench_file(state, "  ")
    assert state.bench.error == "type the path of a bench.json, or Browse..."
    assert A.load_bench_file(state, "bench-out/bench.json") and state.bench.error == ""


def test_the_file_dialog_loads_a_bench_json(state, tmp_path):
    A.open_bench(state)
    A.browse_bench(state)
    fd = state.file_dialog
    assert fd.kind == "bench" and fd.folder == (tmp_path / "bench-out").resolve()
    assert A.list_folder(fd.folder, A.EXTENSIONS["bench"])[1] == ["bench.json"]
    assert not A.choose_file(state, "missing.json")
    assert "missing.json: no such file" in state.file_dialog.error
    state.bench.results = None
    assert A.choose_file(state, "bench.json")
    assert state.file_dialog is None and state.bench.results.rows


def test_sorting_choosing_and_highlighting(state):
    A.open_bench(state)
    rows = state.bench.results.rows
    order = A.bench_rows(state)  # by time, fastest first
    times = [B.time_of(rows[i], state.bench.clock)[0] for i in order]
    assert times == sorted(times) and sorted(order) == list(range(len(rows)))
    A.bench_sort(state, "mae_ss", True)
    errs = [rows[i]["mae_ss"] for i in A.bench_rows(state)]
    assert errs == sorted(errs, reverse=True)
    A.bench_sort(state, "setting")
    assert [rows[i]["setting"].lower() for i in A.bench_rows(state)] == sorted(
        r["setting"].lower() for r in rows)
    with pytest.raises(ValueError, match="unknown column"):
        A.bench_sort(state, "colour")
    other = "wall" if state.bench.clock == "cpu" else "cpu"
    A.bench_clock(state, other)
    A.bench_column(state, "off_interior")
    assert (state.bench.clock, state.bench.column) == (other, "off_interior")
    for bad in (lambda: A.bench_clock(state, "sundial"), lambda: A.bench_column(state, "x"),
                lambda: A.bench_project(state, "nowhere"), lambda: A.bench_select(state, 99)):
        with pytest.raises(ValueError):
            bad()
    A.bench_select(state, 1)
    assert state.bench.selected == 1
    A.bench_select(state, 1)  # again: off
    assert state.bench.selected is None
    A.bench_select(state, 2)
    A.bench_project(state, "mirror")  # the same project keeps the highlight
    assert state.bench.selected == 2
    assert not state.history.undo  # none of it is an edit


def test_missing_values_sort_last_either_way():
    rows = [{"mae_ss": 0.2}, {"mae_ss": None}, {"mae_ss": 0.1}]
    assert B.sort_rows(rows, [0, 1, 2], "mae_ss", False, "wall") == [2, 0, 1]
    assert B.sort_rows(rows, [0, 1, 2], "mae_ss", True, "wall") == [0, 2, 1]


def test_nearest_point_in_axis_fractions(bench_json):
    res = B.load_bench(bench_json)
    rows, ix = res.rows, res.rows_of("mirror")
    for i in ix:
        x = B.time_of(rows[i], "wall")[0]
        y = B.error_of(rows[i], "mae_ss")
        assert B.error_of(rows[B.nearest(rows, ix, (x, y), "wall", "mae_ss", (10.0, 2.0))],
                          "mae_ss") == y  # a point of the same error (same image: same y)
    assert B.nearest(rows, ix, (1e6, 1e6), "wall", "mae_ss", (10.0, 2.0)) is None
    assert B.nearest(rows, ix, (1.0, 0.0), "wall", "mae_ss", (10.0, 2.0)) is None


@pytest.mark.parametrize("lo, hi, want", [
    (0.97, 2.34, ["1", "1.2", "1.4", "1.6", "1.8", "2"]),  # one decade's part: finer steps
    (0.001, 20.0, ["0.001", "0.01", "0.1", "1", "10"]),
    (0.05, 0.4, ["0.05", "0.07", "0.1", "0.15", "0.2", "0.3"]),
    (1.01, 1.1, ["1.01", "1.1"]),  # within one step: its ends
])
def test_a_log_axis_gets_several_labelled_ticks(lo, hi, want):
    ticks = B.log_ticks(lo, hi)
    assert [label for label, _ in ticks] == want
    assert all(lo <= v <= hi for _, v in ticks) and [float(t) for t in want] == [v for _, v in ticks]

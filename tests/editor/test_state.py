"""The editor state model without a window: history bookkeeping, dirty tracking, recent files."""
from __future__ import annotations

import json
from pathlib import Path

from planefx.editor.project import load_project
from planefx.editor.scene import LightSpec, Project
from planefx.editor.state import AppState, History, RecentFiles, Selection, config_dir

ROOT = Path(__file__).resolve().parents[2]


def test_history_records_deep_copies_and_merges_a_gesture():
    h = History()
    p = Project(lights=[LightSpec(name="a")])
    h.begin()  # a drag starts
    assert h.record("move", p, Selection(), merge=("x",))
    p.lights[0].intensity = 3.0  # the snapshot must not follow the live project
    assert h.undo[-1].project.lights[0].intensity == 1.0
    assert not h.record("move", p, Selection(), merge=("x",))  # same gesture: one step
    assert len(h.undo) == 1
    h.seal()
    assert h.record("move", p, Selection(), merge=("x",))
    assert h.record("move", p, Selection(), merge=("x",))  # no gesture open: steps of their own
    assert [s.label for s in h.undo] == ["move", "move", "move"]
    assert h.record("other", p, Selection())  # no merge key: always a new step
    assert h.undo_label == "other" and h.redo_label is None


def test_a_cancelled_gesture_leaves_no_step():
    h = History()
    p = Project()
    h.record("before", p, Selection())
    h.begin()
    assert h.cancel() is None  # nothing done yet
    h.begin()
    h.record("move", p, Selection(), merge=("g",))
    h.record("move", p, Selection(), merge=("g",))
    snap = h.cancel()
    assert snap.label == "move" and [s.label for s in h.undo] == ["before"] and not h.gesture


def test_selection_holds_its_active_item_and_the_others():
    sel = Selection("object", "a", ("b", "c"))
    assert sel.objects == ("a", "b", "c") and sel.holds("object", "c")
    assert not sel.holds("light", "a") and Selection("light", "k").objects == ()
    assert Selection("camera").holds("camera") and not Selection().holds(None)


def test_history_is_bounded_and_a_new_edit_clears_redo():
    h = History(limit=3)
    p = Project()
    for i in range(5):
        h.record(f"e{i}", p, Selection())
    assert [s.label for s in h.undo] == ["e2", "e3", "e4"]
    h.redo.append(h.undo.pop())
    h.record("new", p, Selection())
    assert h.redo == []


def test_dirty_compares_with_the_saved_project_and_the_title_says_so():
    st = AppState(project=load_project(ROOT / "projects" / "showcase.json"))
    assert not st.dirty and st.title == "showcase.json - planefx"
    st.project.ambient = 0.5
    assert st.dirty and st.title.startswith("*showcase.json")
    st.project.ambient = 0.2
    assert not st.dirty  # back to what is on disk: clean again
    st.project.ambient = 0.7
    st.mark_saved()
    assert not st.dirty


def test_selected_helpers_follow_the_selection():
    st = AppState(project=load_project(ROOT / "projects" / "showcase.json"))
    assert st.selected_object is None and st.selected_light is None
    st.selection = Selection("object", "glass")
    assert st.selected_object.name == "glass"
    st.selection = Selection("light", "key")
    assert st.selected_light.name == "key" and st.selected_object is None
    st.selection = Selection("object", "gone")
    assert st.selected_object is None


def test_config_dir_honours_xdg_config_home(tmp_path):
    assert config_dir({"XDG_CONFIG_HOME": str(tmp_path)}) == tmp_path / "planefx"
    assert config_dir({}).parts[-2:] == (".config", "planefx")


def test_recent_files_round_trip_newest_first_without_duplicates(tmp_path):
    path = tmp_path / "cfg" / "recent.json"
    r = RecentFiles.load(path)
    assert r.files == []
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    assert r.add(a) is None and r.add(b) is None and r.add(a) is None
    assert r.files == [a.resolve(), b.resolve()]
    assert json.loads(path.read_text())["files"] == [str(a.resolve()), str(b.resolve())]
    assert RecentFiles.load(path).files == [a.resolve(), b.resolve()]
    for i in range(15):
        r.add(tmp_path / f"p{i}.json")
    assert len(r.files) == 10 and r.files[0] == (tmp_path / "p14.json").resolve()


def test_recent_files_survive_a_broken_file_and_report_a_failed_write(tmp_path):
    path = tmp_path / "recent.json"
    path.write_text("{not json")
    assert RecentFiles.load(path).files == []
    blocked = tmp_path / "file"
    blocked.write_text("x")
    r = RecentFiles(path=blocked / "recent.json")  # parent is a file: cannot write
    assert "cannot write" in r.add(tmp_path / "a.json")
    assert r.files == [(tmp_path / "a.json").resolve()]


def test_recent_files_default_location_is_under_xdg_config_home(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path))
    r = RecentFiles.load()
    assert r.path == tmp_path / "planefx" / "recent.json"

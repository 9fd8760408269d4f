"""Files without a window: the file dialog's model (start folder, typed paths taken as typed),
importing a mesh (kept beside the project, fitted to the scene), and saved projects holding
exactly what the user typed."""
from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from planefx.editor import actions as A
from planefx.editor.build import build_frame
from planefx.editor.project import load_project
from planefx.editor.state import AppState, RecentFiles
from planefx.editor.ui.fields import from_dpg_color

ROOT = Path(__file__).resolve().parents[2]
SHOWCASE = ROOT / "projects" / "showcase.json"


@pytest.fixture
def state(tmp_path) -> AppState:
    work = tmp_path / "project"
    work.mkdir()
    shutil.copy(SHOWCASE, work / "showcase.json")
    return AppState(project=load_project(work / "showcase.json"),
                    recent=RecentFiles(path=tmp_path / "recent.json"))


def _scan(path: Path, extent=32.0, offset=(100.0, 5.0, -40.0)) -> Path:
    """A mesh ``extent`` units across, far from its own origin (like a scan)."""
    import trimesh
    path.parent.mkdir(parents=True, exist_ok=True)
    m = trimesh.creation.icosphere(subdivisions=1, radius=0.5)
    m.apply_scale((extent, extent * 0.6, extent * 0.75))
    m.apply_translation(offset)
    m.export(path)
    return path


# --- the file dialog --------------------------------------------------------------------------

def test_dialogs_start_in_the_project_s_folder(state, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for kind in ("open", "save_as", "import"):
        A.request_dialog(state, kind)
        assert state.file_dialog.kind == kind
        assert state.file_dialog.folder == (tmp_path / "project").resolve()
    assert state.file_dialog.name == ""
    A.request_dialog(state, "save_as")
    assert state.file_dialog.name == "showcase.json"
    A.request_dialog(state, None)
    assert state.file_dialog is None
    A.new_project(state)  # untitled: the current directory
    A.request_dialog(state, "open")
    assert state.file_dialog.folder == tmp_path.resolve()


def test_typed_paths_are_taken_as_typed(tmp_path):
    folder = tmp_path / "here"
    assert A.typed_path(folder, "/data/scans/ant.ply") == Path("/data/scans/ant.ply")
    assert A.typed_path(folder, "scans/ant.ply") == folder / "scans" / "ant.ply"
    assert A.typed_path(folder, "  ant.stl ") == folder / "ant.stl"  # no extension swapped
    assert A.typed_path(folder, "~/x.obj") == Path.home() / "x.obj"


def test_choosing_a_file(state, tmp_path):
    scan = _scan(tmp_path / "scans" / "ant.ply")
    A.request_dialog(state, "import")
    assert not A.choose_file(state, str(tmp_path / "scans"))  # a folder: opened
    assert state.file_dialog.folder == (tmp_path / "scans").resolve()
    assert A.list_folder(state.file_dialog.folder, A.EXTENSIONS["import"]) == ([], ["ant.ply"])
    assert not A.choose_file(state, "missing.ply")
    assert "cannot read" in state.file_dialog.error and state.file_dialog is not None
    (tmp_path / "scans" / "junk.obj").write_text("not a mesh\n")
    assert not A.choose_file(state, "junk.obj") and "junk.obj" in state.file_dialog.error
    A.browse(state, "..")
    assert state.file_dialog.folder == tmp_path.resolve()
    assert A.choose_file(state, str(scan))  # an absolute path, as typed
    assert state.file_dialog is None and state.selection.name == "ant"
    A.request_dialog(state, "open")
    assert not A.choose_file(state, "nope.json")
    assert state.file_dialog.error.endswith("nope.json: no such file")


# --- importing a mesh -------------------------------------------------------------------------

def test_an_import_from_elsewhere_is_copied_beside_the_project_and_fitted(state, tmp_path):
    scan = _scan(tmp_path / "scans" / "ant.ply")
    name = A.import_mesh(state, scan)
    obj = state.project.object(name)
    assert obj.mesh.file == "meshes/ant.ply"
    copied = tmp_path / "project" / "meshes" / "ant.ply"
    assert copied.read_bytes() == scan.read_bytes()
    assert copied.stat().st_mode & 0o777 == 0o666 & ~_umask()
    item = next(it for it in build_frame(state.project, (16, 16)).items if it.name == name)
    lo, hi = item.bounds
    others = [it for it in build_frame(state.project, (16, 16)).items
              if not (it.mirror or it.receiver) and it.name != name]
    typical = np.median([np.max(it.bounds[1] - it.bounds[0]) for it in others])
    assert np.max(hi - lo) == pytest.approx(typical, rel=0.01)  # the size of the scene's objects
    assert lo[1] == pytest.approx(0.0, abs=1e-6)  # standing on the floor (y = 0)
    for it in others:  # at a free spot (not on the glass at the target, as it once was)
        assert np.any(hi <= it.bounds[0]) or np.any(lo >= it.bounds[1]), it.name
    assert "scaled by" in state.status and "on the floor" in state.status
    assert "copied to meshes/ant.ply" in state.status
    # another file of the same name goes beside it; the same file again is reused
    other = _scan(tmp_path / "elsewhere" / "ant.ply", extent=2.0)
    assert state.project.object(A.import_mesh(state, other)).mesh.file == "meshes/ant-1.ply"
    assert state.project.object(A.import_mesh(state, scan)).mesh.file == "meshes/ant.ply"
    A.undo(state)
    A.undo(state)
    A.undo(state)
    assert [o.name for o in state.project.objects] == [o.name for o in
                                                       load_project(SHOWCASE).objects]


def test_a_mesh_already_inside_the_folder_keeps_its_relative_path(state):
    inside = _scan(state.project.base_dir / "models" / "rock.obj", extent=1.0)
    obj = state.project.object(A.import_mesh(state, inside))
    assert obj.mesh.file == "models/rock.obj"
    assert obj.transform.scale == (1.0, 1.0, 1.0)  # already the size of the scene's objects
    assert not (state.project.base_dir / "meshes").exists()


def test_an_untitled_project_copies_its_meshes_when_first_saved(state, tmp_path):
    scan = _scan(tmp_path / "scans" / "ant.ply")
    A.new_project(state)
    A.import_mesh(state, scan)
    assert Path(state.project.objects[0].mesh.file).is_absolute()
    assert "copied into meshes/" in state.status
    out = tmp_path / "new" / "scene.json"
    out.parent.mkdir()
    assert A.save_as(state, out)
    saved = json.loads(out.read_text())
    assert saved["objects"][0]["mesh"] == {"file": "meshes/ant.ply"}
    assert (out.parent / "meshes" / "ant.ply").read_bytes() == scan.read_bytes()
    assert load_project(out) == state.project and not state.dirty


def _umask() -> int:
    import os
    m = os.umask(0)
    os.umask(m)
    return m


# --- what is saved ----------------------------------------------------------------------------

def test_saved_values_are_what_was_typed_not_float32_or_matrix_noise(state, tmp_path):
    A.set_alpha(state, "glass", 0.6)  # what a double field hands over for "0.6"
    A.set_color(state, "crate", from_dpg_color(np.float32([0.8, 0.1, 0.35, 1.0])))
    A.set_mirror_plane(state, "mirror", normal=(0.0, 0.0, 1.0))
    A.set_mirror_plane(state, "mirror", point=(0.0, 1.5, -3.0))
    A.set_receiver_plane(state, "floor", d=0.0)
    out = tmp_path / "saved.json"
    assert A.save_as(state, out)
    text = out.read_text()
    data = json.loads(text)
    glass = next(o for o in data["objects"] if o["name"] == "glass")
    crate = next(o for o in data["objects"] if o["name"] == "crate")
    mirror = next(o for o in data["objects"] if o["name"] == "mirror")
    assert '"alpha": 0.6,' in text.replace("0.6}", "0.6,") and glass["material"]["alpha"] == 0.6
    assert crate["material"]["color"] == [0.8, 0.1, 0.35]
    assert mirror["transform"]["translation"] == [0.0, 1.5, -3.0]
    assert mirror["transform"]["rotation_deg"] == [90.0, 0.0, 0.0]
    assert not re.search(r"e-\d\d|-0\.0[,\]]|\d{15,}", text), text


def test_tidy_snaps_matrix_noise_only():
    assert A.tidy(-1.04e-16) == 0.0 and str(A.tidy(-0.0)) == "0.0"
    assert A.tidy(1.4999999999999998) == 1.5 and A.tidy(0.1 + 0.2) == 0.3
    assert A.tidy(0.123456789) == 0.123456789 and A.tidy(1e-9) == 1e-9
    assert A.tidy(1e-13, 1.0) == 0.0 and A.tidy(1e-13, 1e-12) == 1e-13
    assert A.to_precision((1.23456, -0.00004), 0.001) == (1.235, 0.0)


def test_projects_reading_meshes_elsewhere_open_only_when_allowed(state, tmp_path):
    import trimesh
    elsewhere = tmp_path / "elsewhere.obj"
    trimesh.creation.box().export(elsewhere)
    data = json.loads(SHOWCASE.read_text())
    data["objects"].append({"name": "far", "mesh": {"file": str(elsewhere)}})
    p = tmp_path / "project" / "far.json"
    p.write_text(json.dumps(data))
    assert not A.open_project(state, p) and "outside the project's folder" in state.messages[0]
    A.allow_outside_meshes(state, True)
    assert A.open_project(state, p) and state.project.object("far")

"""The file dialog's model (:class:`editor.state.FileDialog`): which folder it shows, what is
in it, and what a typed path means.

A dialog starts in the project's folder (the current directory for an untitled project). A
path is taken as typed: ``~`` is expanded, an absolute path is used as it is, a relative one is
relative to the folder shown; no extension is added or replaced (only Save As adds ``.json``
to a name that has none). A path that is a folder opens that folder instead.
"""
from __future__ import annotations

import os

from ..state import AppState, FileDialog
from .bench import load_bench_file
from .files import close_file_dialog, guarded, save_as, typed_path
from .imports import import_mesh
from .scene_import import import_scene

__all__ = ["list_folder", "browse", "pick_file", "show_all_files", "choose_file"]


def list_folder(folder, extensions=None) -> tuple[list[str], list[str]]:
    """(sub-folders, files) of ``folder``, sorted, hidden ones left out; files only with one
    of ``extensions`` (case-insensitive) unless it is None. An unreadable folder is empty."""
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return [], []
    dirs, files = [], []
    for e in entries:
        if e.name.startswith("."):
            continue
        try:
            is_dir = e.is_dir()
        except OSError:
            continue
        if is_dir:
            dirs.append(e.name)
        elif extensions is None or e.name.lower().endswith(tuple(extensions)):
            files.append(e.name)
    return sorted(dirs, key=str.lower), sorted(files, key=str.lower)


def _dialog(state: AppState) -> FileDialog:
    if state.file_dialog is None:
        raise ValueError("no file dialog is open")
    return state.file_dialog


def browse(state: AppState, folder) -> None:
    """Show ``folder`` (relative to the one shown; ``..`` goes up)."""
    fd = _dialog(state)
    new = typed_path(fd.folder, str(folder)).resolve()
    if not new.is_dir():
        fd.error = f"{new}: no such folder"
    else:
        fd.folder, fd.error = new, ""
    state.changed()


def pick_file(state: AppState, name: str) -> None:
    """The text of the dialog's field: typed, or the name of a file clicked in the list."""
    fd = _dialog(state)
    fd.name, fd.error = name, ""
    state.changed()


def show_all_files(state: AppState, on: bool) -> None:
    _dialog(state).all_files = bool(on)
    state.changed()


def choose_file(state: AppState, text: str) -> bool:
    """OK (or Enter) with ``text`` in the dialog's field: open, save or import that file (or
    show that bench.json in the Benchmark Results window), and close the dialog. A folder is opened instead; a refused choice (no such file, a mesh
    trimesh cannot read) keeps the dialog open with the reason. True when the file was used."""
    fd = _dialog(state)
    fd.name = text
    if not text.strip():
        fd.error = "type a file name, or click one in the list"
        state.changed()
        return False
    path = typed_path(fd.folder, text)
    if path.is_dir():
        browse(state, path)
        fd.name = ""
        return False
    if fd.kind in ("open", "bench") and not path.is_file():
        fd.error = f"{path}: no such file"
        state.changed()
        return False
    if fd.kind in ("import", "import_scene"):
        try:
            (import_mesh if fd.kind == "import" else import_scene)(state, path)
        except ValueError as e:
            fd.error = str(e)
            state.changed()
            return False
        close_file_dialog(state)
        return True
    close_file_dialog(state)
    if fd.kind == "bench":
        return load_bench_file(state, str(path))
    if fd.kind == "open":
        guarded(state, "open", path)
        return True
    return save_as(state, path)

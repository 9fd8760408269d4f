"""Files and the session: new, open, save, save as, PNG export, the unsaved-changes guard,
messages and dialogs (the file dialog's browsing is :mod:`.browse`)."""
from __future__ import annotations

import copy
import os
from pathlib import Path

from planefx.passes.failures import describe
from planefx.passes.validate import InputError

from ..project import ProjectError, load_project, save_project
from ..scene import MAX_SIZE_PX, LightSpec, Project
from ..state import GIZMO_MODES, AppState, ExportRequest, FileDialog, Prompt, Selection
from .edits import flag as boolean
from .edits import num, vec
from .imports import localise_meshes
from .passes import plugin_registry
from .view import reset_view

MESH_EXTENSIONS = (".obj", ".stl", ".ply", ".off", ".glb", ".gltf")
#: the files each kind of file dialog lists (unless it lists all files), and its title
EXTENSIONS = {"open": (".json",), "save_as": (".json",), "import": MESH_EXTENSIONS,
              "import_scene": (".glb", ".gltf"), "bench": (".json",)}
TITLES = {"open": "Open project", "save_as": "Save project as", "import": "Import a mesh",
          "import_scene": "Import a glTF scene (a project is made beside it)",
          "bench": "Open bench results (bench.json)"}


def typed_path(folder, text: str) -> Path:
    """What ``text`` typed into a dialog showing ``folder`` names (see the module docstring)."""
    p = Path(os.path.expanduser(text.strip()))
    return p if p.is_absolute() else Path(folder) / p


def starter_project() -> Project:
    """What File > New gives: the default camera, one white key light, no objects."""
    return Project(lights=[LightSpec(name="key", position=(4.0, 8.0, 3.0, 1.0))])


def _replace_project(state: AppState, project: Project) -> None:
    state.project = project
    state.saved = copy.deepcopy(project)
    state.selection = Selection()
    state.history.undo.clear()
    state.history.redo.clear()
    state.history.seal()
    state.disabled_passes.clear()
    reset_view(state)


def new_project(state: AppState) -> None:
    """Start an unsaved starter project (no guard: see :func:`guarded`)."""
    _replace_project(state, starter_project())
    state.status = "new project"


def open_project(state: AppState, path) -> bool:
    """Load the project at ``path``. A bad file leaves everything as it was and tells the
    user the loader's one line (file, JSON path, reason); returns False then."""
    try:
        project = load_project(Path(path), limits=state.limits,
                               allow_outside_meshes=state.view.allow_outside_meshes)
        _check_plugins(project, Path(path))
    except ProjectError as e:
        state.tell(str(e))
        return False
    _replace_project(state, project)
    state.status = f"opened {Path(path).name}"
    problem = state.recent.add(Path(path))
    if problem:
        state.status += f" (recent files: {problem})"
    return True


def _check_plugins(project: Project, path: Path) -> None:
    """Plugin settings are checked against the installed plugins' declarations, as
    ``planefx render`` does, and kept as the validated settings objects; a bad one is a
    :class:`ProjectError`."""
    try:
        project.passes.plugins = plugin_registry().validated(project.passes.plugins)
    except InputError as e:
        raise ProjectError.of(e, path) from None


def dismiss_message(state: AppState) -> None:
    """The user has read the oldest message."""
    if state.messages:
        state.messages.pop(0)
        state.changed()


def save(state: AppState) -> bool:
    """Save to the project's file; with none yet, ask for a name (the Save As dialog)."""
    if state.project.path is None:
        open_file_dialog(state, "save_as")
        return False
    return save_as(state, state.project.path)


def save_as(state: AppState, path) -> bool:
    """Save atomically to ``path`` (".json" added when it has no suffix); a failure (e.g. no
    permission) leaves the old file and is told to the user. Mesh files outside the new
    file's folder are copied into its ``meshes/`` first (:func:`.imports.localise_meshes`), so
    the saved project names them by relative paths."""
    path = Path(path)
    if not path.suffix:
        path = path.with_suffix(".json")
    objects = state.project.objects
    before = [o.mesh.file for o in objects]
    try:
        folder = path.parent.resolve()
        for i, rel in localise_meshes(state.project, folder).items():
            # named relative to the current folder: save_project rebases it to the new one
            objects[i].mesh.file = (Path(os.path.relpath(folder / rel, state.project.base_dir
                                                         .resolve())).as_posix()
                                    if state.project.path is not None else rel)
        save_project(state.project, path)
    except OSError as e:
        for o, f in zip(objects, before):
            o.mesh.file = f
        state.tell(f"{path}: cannot save ({e.strerror or e})")
        return False
    except Exception as e:  # any other failure of the writer: the work stays, the user is told
        state.tell(f"{path}: cannot save ({describe(e)[:200]})")
        return False
    state.mark_saved()
    state.status = f"saved {path}"
    problem = state.recent.add(path)
    if problem:
        state.status += f" (recent files: {problem})"
    then, state.after_save = state.after_save, None
    if then is not None:
        _run(state, then)
    return True


def export_png(state: AppState, path, size_px, samples: int = 0) -> ExportRequest:
    """Queue a headless render of the project at ``size_px`` (width, height) with ``samples``
    MSAA (0 like ``planefx render``), written as PNG to ``path`` (".png" added when missing);
    the app hands it to the render thread."""
    w, h = (int(num(v, "size", ge=1, le=MAX_SIZE_PX)) for v in vec(size_px, 2, "size"))
    samples = int(num(samples, "samples", ge=0, le=64))
    path = Path(path)
    if path.suffix.lower() != ".png":
        path = path.with_name(path.name + ".png")
    if not path.parent.is_dir():
        raise ValueError(f"{path}: cannot write (no such directory)")
    req = ExportRequest(path=path, size_px=(w, h), samples=samples)
    state.exports.append(req)
    state.changed()
    return req


_OPS = {"new": new_project, "open": open_project,
        "quit": lambda state: setattr(state, "quit_requested", True)}


def _run(state: AppState, then: tuple) -> None:
    op, *args = then
    _OPS[op](state, *args)


def guarded(state: AppState, op: str, *args) -> bool:
    """Run ``op`` ("new", "open" with a path, "quit") now if there is nothing unsaved, else
    ask first (``state.prompt``; answer with :func:`answer_prompt`). True if it ran."""
    if op not in _OPS:
        raise ValueError(f"unknown operation {op!r}")
    if state.dirty:
        what = {"new": "starting a new project", "open": f"opening {args[0] if args else ''}",
                "quit": "quitting"}[op]
        state.prompt = Prompt(f"The project has unsaved changes. Save them before {what}?",
                              (op, *args))
        state.changed()
        return False
    _run(state, (op, *args))
    return True


def answer_prompt(state: AppState, choice: str) -> None:
    """``save`` (then continue; asks for a file name first when there is none), ``discard``
    (continue without saving) or ``cancel``."""
    prompt, state.prompt = state.prompt, None
    state.changed()
    if prompt is None or choice == "cancel":
        return
    if choice == "discard":
        _run(state, prompt.then)
    elif choice == "save":
        if state.project.path is None:
            state.after_save = prompt.then
            open_file_dialog(state, "save_as")
        elif save(state):
            _run(state, prompt.then)
    else:
        raise ValueError(f"answer must be save, discard or cancel, got {choice!r}")


OVERLAYS = ("light_handles", "grid", "axes", "outline", "gizmo")


def set_overlay(state: AppState, which: str, on) -> None:
    """Switch one of the viewport's overlays (:data:`OVERLAYS`) on or off: a view
    preference, not an edit (never undone, never saved)."""
    if which not in OVERLAYS:
        raise ValueError(f"unknown overlay {which!r}; expected one of {', '.join(OVERLAYS)}")
    setattr(state.view, f"show_{which}", boolean(on, which))
    state.changed()


def show_light_handles(state: AppState, on) -> None:
    """Draw the lights' handles over the viewport (a view preference, not an edit)."""
    set_overlay(state, "light_handles", on)


def allow_outside_meshes(state: AppState, on) -> None:
    """Let projects opened from now on read mesh files outside their folder (SPEC "Limits
    and trust": off by default); a preference, not an edit."""
    state.view.allow_outside_meshes = boolean(on, "allow_outside_meshes")
    state.status = ("projects opened from now on may read meshes outside their folder" if on
                    else "projects may read meshes only inside their folder")
    state.changed()


def set_gizmo_mode(state: AppState, mode: str) -> None:
    """The gizmo moves ("translate"), turns ("rotate") or scales ("scale") the selection."""
    if mode not in GIZMO_MODES:
        raise ValueError(f"gizmo mode must be one of {', '.join(GIZMO_MODES)}, got {mode!r}")
    state.view.gizmo_mode = mode
    state.changed()


def start_folder(state: AppState) -> Path:
    """Where a file dialog starts: the project's folder, else the current directory."""
    return (state.project.base_dir if state.project.path is not None else Path.cwd()).resolve()


def open_file_dialog(state: AppState, kind: str) -> FileDialog:
    """Open the file dialog of ``kind`` ("open", "save_as", "import", "bench": a
    ``bench.json`` for the Benchmark Results window) in :func:`start_folder`;
    Save As proposes the project's file name."""
    if kind not in EXTENSIONS:
        raise ValueError(f"unknown file dialog {kind!r}; expected one of {', '.join(EXTENSIONS)}")
    name = ""
    if kind == "save_as":
        name = state.project.path.name if state.project.path is not None else "scene.json"
    state.file_dialog = FileDialog(kind, start_folder(state), name=name)
    state.changed()
    return state.file_dialog


def close_file_dialog(state: AppState) -> None:
    if state.file_dialog is not None or state.dialog is not None:
        state.file_dialog = state.dialog = None
        state.changed()


def request_dialog(state: AppState, dialog: str | None) -> None:
    """Ask the GUI for a dialog: a file dialog ("open", "save_as", "import") or the PNG
    export form ("export"); None closes them."""
    if dialog is None:
        close_file_dialog(state)
    elif dialog in EXTENSIONS:
        open_file_dialog(state, dialog)
    else:
        state.dialog = dialog
        state.changed()

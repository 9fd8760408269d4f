"""The editor's state model: everything the GUI shows, as plain data a test can drive.

:class:`AppState` holds the :class:`~editor.scene.Project` being edited, the selection, the
viewport's navigation state, session-only pass switches, the undo/redo :class:`History`, the
unsaved-changes guard (:class:`Prompt`), pending PNG exports, messages for the user, the
latest render statistics and the recent-files list. No GL and no GUI here: the functions of
:mod:`editor.actions` change this state, the builders in :mod:`editor.ui` read it, and the app
loop turns a change of :attr:`AppState.version` into a render request.

Conventions: lengths in scene units, angles of the model in degrees (as in the file), pixel
sizes as (width, height).
"""
from __future__ import annotations

import copy
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from planefx.passes.limits import DEFAULT_LIMITS, Limits

from .scene import CameraSpec, Project

__all__ = ["Selection", "Snapshot", "History", "ViewState", "Prompt", "ExportRequest",
           "RecentFiles", "AppState", "FileDialog", "BenchView", "config_dir", "KINDS", "GIZMO_MODES"]

#: What can be selected: an object, a light (by name) or the camera (name None).
KINDS = ("object", "light", "camera")


@dataclass(frozen=True)
class Selection:
    """``kind`` one of :data:`KINDS` or None (nothing selected); ``name`` the object's or
    light's name (None for the camera): the *active* item, the one the inspector and the gizmo
    show. ``others`` are further selected objects (Shift+click), most recent first; only
    objects are selected together."""

    kind: str | None = None
    name: str | None = None
    others: tuple[str, ...] = ()

    @property
    def objects(self) -> tuple[str, ...]:
        """Every selected object's name, the active one first (empty unless objects)."""
        return (self.name, *self.others) if self.kind == "object" else ()

    def holds(self, kind: str | None, name: str | None = None) -> bool:
        """Is ``kind``/``name`` selected (actively or among the others)?"""
        if kind == "object":
            return name in self.objects
        return (self.kind, self.name) == (kind, name) and kind is not None


@dataclass
class Snapshot:
    """The project, selection and session pass switches before an edit, and what the edit
    was called."""

    label: str
    project: Project
    selection: Selection
    disabled: frozenset = frozenset()


@dataclass
class History:
    """Undo and redo stacks of :class:`Snapshot` (oldest first), at most ``limit`` deep.

    A *gesture* (a mouse drag: an orbit, a slider or gizmo drag) is opened by :meth:`begin`
    and closed by :meth:`seal`. While it is open, consecutive edits with the same ``merge`` key
    make one undo step, so undo returns to the state before the whole gesture. Outside a
    gesture every edit is its own step (two values typed one after the other undo one at a
    time).
    """

    undo: list[Snapshot] = field(default_factory=list)
    redo: list[Snapshot] = field(default_factory=list)
    limit: int = 200
    gesture: bool = False
    merge_key: Any = None
    #: len(undo) when the open gesture began (what :meth:`cancel` goes back to)
    gesture_start: int = 0

    def record(self, label: str, project: Project, selection: Selection,
               disabled: frozenset = frozenset(), merge=None) -> bool:
        """Remember the state before an edit (the project deep-copied). Returns False when the
        edit joins the open gesture's step of the same ``merge`` key instead."""
        self.redo.clear()
        if self.gesture and merge is not None and merge == self.merge_key and self.undo:
            return False
        self.merge_key = merge if self.gesture else None
        self.undo.append(Snapshot(label, copy.deepcopy(project), selection, disabled))
        del self.undo[:-self.limit]
        return True

    def begin(self) -> None:
        """A gesture starts (a mouse button went down on something draggable)."""
        self.gesture, self.merge_key, self.gesture_start = True, None, len(self.undo)

    def cancel(self) -> Snapshot | None:
        """Forget the open gesture's steps; returns the snapshot from before it (None when it
        changed nothing). Closes the gesture."""
        snap = None
        if self.gesture and len(self.undo) > self.gesture_start:
            snap = self.undo[self.gesture_start]
            del self.undo[self.gesture_start:]
        self.seal()
        return snap

    def seal(self) -> None:
        """End the current gesture: the next edit is a new undo step."""
        self.gesture, self.merge_key = False, None

    @property
    def undo_label(self) -> str | None:
        return self.undo[-1].label if self.undo else None

    @property
    def redo_label(self) -> str | None:
        return self.redo[-1].label if self.redo else None


#: The gizmo's modes (G, R, S: as in Blender).
GIZMO_MODES = ("translate", "rotate", "scale")


@dataclass
class ViewState:
    """The viewport: its size in pixels, navigation while a mouse drag is in progress
    (``navigating``: frames are rendered at ``nav_scale`` of the size, then once at full size
    when the drag ends), mouse sensitivities, MSAA samples, the overlays drawn over the
    picture (none of them is saved with the project): light handles, the ground grid, the
    orientation axes, the selection outline and the transform gizmo (``gizmo_mode``, one of
    :data:`GIZMO_MODES`), and whether opened projects may read mesh files outside their folder
    (SPEC "Limits and trust"; off by default, like ``planefx render`` without
    ``--allow-outside-meshes``). Snapping (Ctrl while dragging) moves in steps of
    ``snap_length`` scene units, turns in steps of ``snap_angle_deg`` and scales in steps of
    ``snap_factor``.

    ``camera`` is the *view camera* the viewport looks through (navigation moves it; it is
    never saved and never undone); ``ortho`` draws it orthographically (numpad 5);
    ``through_camera`` looks through the project's camera instead (numpad 0: the picture of
    ``planefx render``, letterboxed to the render's aspect). ``hidden`` are objects hidden in
    the viewport (H; a session's view, not an edit).
    """

    size_px: tuple[int, int] = (960, 540)
    camera: CameraSpec = field(default_factory=CameraSpec)
    ortho: bool = False
    through_camera: bool = False
    hidden: frozenset = frozenset()
    navigating: bool = False
    nav_scale: float = 0.5
    orbit_rad_per_px: float = 0.008
    zoom_per_step: float = 0.88
    samples: int = 4
    show_light_handles: bool = True
    show_grid: bool = True
    show_axes: bool = True
    show_outline: bool = True
    show_gizmo: bool = True
    gizmo_mode: str = "translate"
    snap_length: float = 0.25
    snap_angle_deg: float = 15.0
    snap_factor: float = 0.1
    allow_outside_meshes: bool = False


@dataclass(frozen=True)
class Prompt:
    """The unsaved-changes guard: ``then`` (an operation name and its arguments, see
    :func:`editor.actions.guarded`) waits for the user to save, discard or cancel."""

    message: str
    then: tuple


@dataclass
class FileDialog:
    """An open file dialog: ``kind`` "open", "save_as" or "import"; the ``folder`` it shows
    (absolute); ``name`` the path in its field (typed, or a file clicked in the list);
    ``all_files`` lists every file, not only those of the kind's extensions; ``error`` why
    the last choice was refused (shown in the dialog)."""

    kind: str
    folder: Path
    name: str = ""
    all_files: bool = False
    error: str = ""


@dataclass
class BenchView:
    """The Benchmark Results window (:mod:`editor.actions.bench`): ``open`` or not; ``path``
    the text of its file field; ``results`` the loaded :class:`editor.benchfile.BenchResults`
    or None, ``error`` why the last file did not load (shown in the window); the ``project``
    shown, the error ``column`` up the plot, the ``clock`` of the time ratio across;
    ``selected`` the highlighted row (an index into ``results.rows``) or None; ``sort`` the
    table's (column key, descending)."""

    open: bool = False
    path: str = ""
    results: Any = None
    error: str = ""
    project: str = ""
    column: str = "mae_ss"
    clock: str = "cpu"
    selected: int | None = None
    sort: tuple[str, bool] = ("time", False)


@dataclass(frozen=True)
class ExportRequest:
    """Render the project headless at ``size_px`` with ``samples`` MSAA and write a PNG."""

    path: Path
    size_px: tuple[int, int]
    samples: int = 0


def config_dir(env: dict | None = None) -> Path:
    """``$XDG_CONFIG_HOME/planefx`` (default ``~/.config/planefx``)."""
    env = os.environ if env is None else env
    base = env.get("XDG_CONFIG_HOME") or os.path.join(os.path.expanduser("~"), ".config")
    return Path(base) / "planefx"


@dataclass
class RecentFiles:
    """Most recently used project files, newest first, stored as JSON in ``path``
    (``config_dir() / "recent.json"`` by default). A missing or unreadable file is an empty
    list; a failed write is reported by :meth:`add` returning the reason."""

    path: Path | None = None
    files: list[Path] = field(default_factory=list)
    limit: int = 10

    @classmethod
    def load(cls, path: Path | None = None) -> "RecentFiles":
        path = path if path is not None else config_dir() / "recent.json"
        try:
            data = json.loads(Path(path).read_text(encoding="utf-8"))
            files = [Path(p) for p in data.get("files", []) if isinstance(p, str)]
        except (OSError, ValueError, AttributeError):
            files = []
        return cls(path=Path(path), files=files[:10])

    def add(self, file: Path) -> str | None:
        """Put ``file`` (made absolute) first and save; returns None or why saving failed."""
        file = Path(file).resolve()
        self.files = [file] + [f for f in self.files if f != file]
        del self.files[self.limit:]
        return self.save()

    def save(self) -> str | None:
        if self.path is None:
            return None
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            tmp = self.path.with_name(self.path.name + ".tmp")
            tmp.write_text(json.dumps({"files": [str(f) for f in self.files]}, indent=2) + "\n",
                           encoding="utf-8")
            os.replace(tmp, self.path)
        except OSError as e:
            return f"cannot write {self.path} ({e.strerror or e})"
        return None


@dataclass
class AppState:
    """Everything the editor edits and shows (see the module docstring).

    ``version`` counts changes of anything that affects the image or the panels; the app loop
    renders and refreshes when it moves. ``saved`` is the project as last loaded or saved:
    :attr:`dirty` compares with it, so undoing back to it makes the project clean again.
    ``dialog`` asks the GUI for the export form ("export"); ``file_dialog`` is the open file
    dialog, if any (:class:`FileDialog`);
    ``after_save`` is what to do once a save that a :class:`Prompt` asked for succeeded.
    ``disabled_passes`` are passes switched off for this session only (those the project file
    has no ``enabled`` field for, e.g. ``opaque``). ``stats`` is the
    :class:`passes.chain.FrameStats` of the latest displayed frame; ``pass_names`` the chain's
    passes in order (plugins included), ``pass_problems`` what went wrong finding plugins.
    ``field_errors`` holds, per inspector field, why the last value committed there was refused
    (shown next to the field; cleared when a value is accepted or the selection changes).
    ``frame_history`` is each pass's time (ms) in the last viewport frames, oldest first, as
    ``(frame number, {pass: ms})`` (for the pass panel's plot).
    ``limits`` are the budgets opened projects are checked against (:mod:`passes.limits`).
    ``bench`` is the Benchmark Results window (:class:`BenchView`).
    """

    project: Project = field(default_factory=Project)
    selection: Selection = field(default_factory=Selection)
    history: History = field(default_factory=History)
    view: ViewState = field(default_factory=ViewState)
    disabled_passes: set[str] = field(default_factory=set)
    saved: Project | None = None
    version: int = 0
    prompt: Prompt | None = None
    exports: list[ExportRequest] = field(default_factory=list)
    messages: list[str] = field(default_factory=list)
    status: str = ""
    stats: Any = None
    pass_names: list[str] = field(default_factory=list)
    pass_problems: list[str] = field(default_factory=list)
    recent: RecentFiles = field(default_factory=RecentFiles)
    dialog: str | None = None
    file_dialog: FileDialog | None = None
    after_save: tuple | None = None
    quit_requested: bool = False
    field_errors: dict[str, str] = field(default_factory=dict)
    frame_history: list[tuple[int, dict[str, float]]] = field(default_factory=list)
    limits: Limits = DEFAULT_LIMITS
    bench: BenchView = field(default_factory=BenchView)

    def __post_init__(self):
        if self.saved is None:
            self.saved = copy.deepcopy(self.project)
        self.view.camera = copy.deepcopy(self.project.camera)  # the view starts there

    @property
    def dirty(self) -> bool:
        """Does the project differ from the file it was loaded from / saved to?"""
        return self.project != self.saved

    @property
    def title(self) -> str:
        name = self.project.path.name if self.project.path else "untitled"
        return f"{'*' if self.dirty else ''}{name} - planefx"

    def changed(self) -> None:
        """Something visible changed: render and refresh the panels."""
        self.version += 1

    def mark_saved(self) -> None:
        self.saved = copy.deepcopy(self.project)
        self.changed()

    def tell(self, message: str) -> None:
        """A message the user must see (shown in a dialog by the GUI, one at a time)."""
        self.messages.append(message)
        self.changed()

    @property
    def selected_object(self):
        """The selected :class:`~editor.scene.ObjectSpec`, or None."""
        if self.selection.kind != "object":
            return None
        try:
            return self.project.object(self.selection.name)
        except KeyError:
            return None

    @property
    def selected_light(self):
        """The selected :class:`~editor.scene.LightSpec`, or None."""
        if self.selection.kind != "light":
            return None
        return next((li for li in self.project.lights if li.name == self.selection.name), None)

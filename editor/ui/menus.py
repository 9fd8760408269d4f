"""The menu bar: File, Edit, Add, View, Help. Items show their shortcuts; each callback is one
action (guarded by the unsaved-changes prompt where work could be lost). View holds the
overlays' switches (grid, axes, selection outline, gizmo, light handles), the gizmo's mode and
the Benchmark Results window (``planefx bench`` output: :mod:`.benchview`)."""
from __future__ import annotations

import dearpygui.dearpygui as dpg

from .. import actions
from ..scene import PRIMITIVES
from ..state import AppState
from . import tags


_OVERLAY_LABELS = {"grid": "Grid", "axes": "Orientation Axes", "outline": "Selection Outline",
                   "gizmo": "Gizmo", "light_handles": "Light Handles"}


def build(state: AppState) -> None:
    with dpg.menu_bar(tag=tags.MENU_BAR):
        with dpg.menu(label="File", tag=tags.MENU_FILE):
            dpg.add_menu_item(label="New", shortcut="Ctrl+N",
                              callback=lambda: actions.guarded(state, "new"))
            dpg.add_menu_item(label="Open...", shortcut="Ctrl+O",
                              callback=lambda: actions.request_dialog(state, "open"))
            dpg.add_menu(label="Open Recent", tag=tags.MENU_RECENT)
            dpg.add_separator()
            dpg.add_menu_item(label="Save", shortcut="Ctrl+S",
                              callback=lambda: actions.save(state))
            dpg.add_menu_item(label="Save As...", shortcut="Ctrl+Shift+S",
                              callback=lambda: actions.request_dialog(state, "save_as"))
            dpg.add_separator()
            dpg.add_menu_item(label="Import Mesh...",
                              callback=lambda: actions.request_dialog(state, "import"))
            dpg.add_menu_item(label="Import Scene...", tag=tags.MENU_IMPORT_SCENE,
                              callback=lambda: actions.request_dialog(state, "import_scene"))
            dpg.add_menu_item(label="Export PNG...",
                              callback=lambda: actions.request_dialog(state, "export"))
            dpg.add_menu_item(label="Reload Plugins",
                              callback=lambda: actions.passes.reload_plugins(state))
            dpg.add_separator()
            dpg.add_menu_item(label="Allow Meshes Outside a Project's Folder", check=True,
                              tag=tags.MENU_ALLOW_OUTSIDE,
                              callback=lambda s, a: actions.allow_outside_meshes(state, a))
            dpg.add_separator()
            dpg.add_menu_item(label="Quit", callback=lambda: actions.guarded(state, "quit"))
        with dpg.menu(label="Edit", tag=tags.MENU_EDIT):
            dpg.add_menu_item(label="Undo", tag=tags.MENU_UNDO, shortcut="Ctrl+Z",
                              callback=lambda: actions.undo(state))
            dpg.add_menu_item(label="Redo", tag=tags.MENU_REDO, shortcut="Ctrl+Shift+Z",
                              callback=lambda: actions.redo(state))
            dpg.add_separator()
            dpg.add_menu_item(label="Duplicate", shortcut="Ctrl+D",
                              callback=lambda: actions.duplicate_selected(state))
            dpg.add_menu_item(label="Delete", shortcut="Del, X",
                              callback=lambda: actions.delete_selected(state))
            dpg.add_menu_item(label="Select None", shortcut="Esc",
                              callback=lambda: actions.select(state, None))
        with dpg.menu(label="Add", tag=tags.MENU_ADD):
            add_items(state)
            dpg.add_menu_item(label="Mesh File...",
                              callback=lambda: actions.request_dialog(state, "import"))
        with dpg.menu(label="View", tag=tags.MENU_VIEW):
            dpg.add_menu_item(label="Frame Selected", shortcut="F",
                              callback=lambda: actions.frame_selected(state))
            dpg.add_menu_item(label="Frame the Scene", shortcut="Home",
                              callback=lambda: actions.frame_scene(state))
            dpg.add_separator()
            dpg.add_menu_item(label="Camera", shortcut="Numpad 0", check=True,
                              tag=tags.MENU_CAMERA_VIEW,
                              callback=lambda: actions.look_through_camera(state))
            dpg.add_menu_item(label="Set Camera to View", shortcut="Ctrl+Alt+0",
                              callback=lambda: actions.camera_to_view(state))
            for label, key, view in (("Front", "Numpad 1", "front"),
                                     ("Right", "Numpad 3", "right"),
                                     ("Top", "Numpad 7", "top")):
                dpg.add_menu_item(label=label, shortcut=key, user_data=view,
                                  callback=lambda s, a, u: actions.set_view(state, u))
            dpg.add_menu_item(label="Orthographic", shortcut="Numpad 5", check=True,
                              tag=tags.MENU_ORTHO, callback=lambda: actions.toggle_ortho(state))
            dpg.add_separator()
            dpg.add_menu_item(label="Hide Selected", shortcut="H",
                              callback=lambda: actions.hide_selected(state))
            dpg.add_menu_item(label="Reveal Hidden", shortcut="Alt+H",
                              callback=lambda: actions.unhide_all(state))
            dpg.add_separator()
            for mode, key in (("translate", "G"), ("rotate", "R"), ("scale", "S")):
                dpg.add_menu_item(label=f"Gizmo: {mode.capitalize()}", shortcut=key, check=True,
                                  tag=tags.menu_gizmo(mode), user_data=mode,
                                  callback=lambda s, a, u: actions.set_gizmo_mode(state, u))
            dpg.add_separator()
            for which, label in _OVERLAY_LABELS.items():
                dpg.add_menu_item(label=label, check=True, tag=tags.menu_overlay(which),
                                  user_data=which,
                                  callback=lambda s, a, u: actions.set_overlay(state, u, a))
            dpg.add_separator()
            dpg.add_menu_item(label="Benchmark Results...", tag=tags.MENU_BENCH,
                              callback=lambda: actions.open_bench(state))
        with dpg.menu(label="Help", tag=tags.MENU_HELP):
            dpg.add_menu_item(label="Mouse and Keys...",
                              callback=lambda: dpg.show_item(tags.HELP_WINDOW))


def sync(state: AppState) -> None:
    """Undo/redo labels, the overlays' checks and the gizmo mode."""
    h = state.history
    dpg.configure_item(tags.MENU_UNDO, label=f"Undo {h.undo_label}" if h.undo_label else "Undo",
                       enabled=bool(h.undo))
    dpg.configure_item(tags.MENU_REDO, label=f"Redo {h.redo_label}" if h.redo_label else "Redo",
                       enabled=bool(h.redo))
    for which in _OVERLAY_LABELS:
        dpg.set_value(tags.menu_overlay(which), getattr(state.view, f"show_{which}"))
    for mode in ("translate", "rotate", "scale"):
        dpg.set_value(tags.menu_gizmo(mode), state.view.gizmo_mode == mode)
    dpg.set_value(tags.MENU_ALLOW_OUTSIDE, state.view.allow_outside_meshes)
    dpg.set_value(tags.MENU_CAMERA_VIEW, state.view.through_camera)
    dpg.set_value(tags.MENU_ORTHO, state.view.ortho)


def build_recent(state: AppState) -> None:
    dpg.delete_item(tags.MENU_RECENT, children_only=True)
    if not state.recent.files:
        dpg.add_menu_item(label="(none)", enabled=False, parent=tags.MENU_RECENT)
    for path in state.recent.files:
        dpg.add_menu_item(label=str(path), parent=tags.MENU_RECENT, user_data=path,
                          callback=lambda s, a, u: actions.guarded(state, "open", u))


def build_add_popup(state: AppState) -> None:
    """The Add menu as a window at the mouse (Shift+A); closes after a choice or Escape."""
    with dpg.window(tag=tags.ADD_POPUP, label="Add", show=False, popup=True, no_title_bar=True,
                    autosize=True):
        dpg.add_text("Add", color=(150, 190, 255))
        add_items(state, tags.ADD_POPUP)
        dpg.add_menu_item(label="Mesh File...", callback=lambda: (
            dpg.hide_item(tags.ADD_POPUP), actions.request_dialog(state, "import")))


def add_items(state, close=None) -> None:
    """Menu items adding a primitive or a light (the Add menu, the outliner's Add... popup
    and Shift+A's; ``close`` hides the window they are in after a choice)."""
    def then(run):
        return lambda s, a, u: (run(u), close and dpg.hide_item(close))
    for prim in PRIMITIVES:
        dpg.add_menu_item(label=prim.capitalize(), user_data=prim,
                          callback=then(lambda u: actions.add_primitive(state, u)))
    dpg.add_separator()
    dpg.add_menu_item(label="Point Light", callback=then(lambda u: actions.add_light(state, False)))
    dpg.add_menu_item(label="Directional Light",
                      callback=then(lambda u: actions.add_light(state, True)))

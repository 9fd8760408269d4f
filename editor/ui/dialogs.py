"""File dialogs (open, save as, import mesh), the PNG export form, the unsaved-changes prompt,
messages, and the help window. :func:`present` shows whatever the state asks for."""
from __future__ import annotations

from pathlib import Path

import dearpygui.dearpygui as dpg

from .. import actions
from ..state import AppState
from . import tags

MESH_EXTENSIONS = (".obj", ".stl", ".ply", ".off", ".glb", ".gltf")

HELP = """Viewport
  left drag        orbit around the target
  right/middle drag, Shift + left drag   pan
  wheel            zoom
  drag a light's handle   move the light
  F                frame the whole scene

Keys
  Ctrl+Z           undo        Ctrl+Shift+Z / Ctrl+Y   redo
  Ctrl+S           save        Ctrl+Shift+S            save as
  Ctrl+O           open        Ctrl+N                  new
  Ctrl+D           duplicate   Delete                  delete
  Escape           select nothing"""


def _file_dialog(tag: str, label: str, extensions, callback, *, default_filename=".") -> None:
    with dpg.file_dialog(tag=tag, label=label, show=False, modal=True, width=640, height=420,
                         directory_selector=False, default_filename=default_filename,
                         callback=callback):
        for ext in extensions:
            dpg.add_file_extension(ext)
        dpg.add_file_extension(".*")


def _chosen(app_data) -> str:
    return app_data["file_path_name"]


def build(state: AppState) -> None:
    _file_dialog(tags.OPEN_DIALOG, "Open project", (".json",),
                 lambda s, a: actions.guarded(state, "open", _chosen(a)))
    _file_dialog(tags.SAVE_AS_DIALOG, "Save project as", (".json",),
                 lambda s, a: actions.save_as(state, _chosen(a)), default_filename="scene")
    _file_dialog(tags.IMPORT_DIALOG, "Import a mesh", MESH_EXTENSIONS,
                 lambda s, a: actions.import_mesh(state, _chosen(a)))

    with dpg.window(tag=tags.EXPORT_WINDOW, label="Export PNG", show=False, modal=True,
                    width=440, height=170, no_resize=True):
        dpg.add_input_text(label="file", tag=tags.EXPORT_PATH, default_value="render.png",
                           width=-60)
        dpg.add_input_intx(label="size", tag=tags.EXPORT_SIZE, size=2, width=-60,
                           default_value=(1280, 720, 0, 0))
        dpg.add_input_int(label="MSAA", tag=tags.EXPORT_SAMPLES, default_value=0, width=-60,
                          min_value=0, max_value=16, min_clamped=True, max_clamped=True)
        with dpg.group(horizontal=True):
            dpg.add_button(label="Export", callback=lambda: actions.export_png(
                state, dpg.get_value(tags.EXPORT_PATH), dpg.get_value(tags.EXPORT_SIZE)[:2],
                dpg.get_value(tags.EXPORT_SAMPLES)))
            dpg.add_button(label="Close", callback=lambda: dpg.hide_item(tags.EXPORT_WINDOW))

    with dpg.window(tag=tags.PROMPT_WINDOW, label="Unsaved changes", show=False, modal=True,
                    no_close=True, width=420, height=120, no_resize=True):
        dpg.add_text("", tag=tags.PROMPT_TEXT, wrap=400)
        with dpg.group(horizontal=True):
            dpg.add_button(label="Save", callback=lambda: actions.answer_prompt(state, "save"))
            dpg.add_button(label="Don't save",
                           callback=lambda: actions.answer_prompt(state, "discard"))
            dpg.add_button(label="Cancel",
                           callback=lambda: actions.answer_prompt(state, "cancel"))

    with dpg.window(tag=tags.MESSAGE_WINDOW, label="planefx", show=False, modal=True,
                    no_close=True, width=520, height=130):
        dpg.add_text("", tag=tags.MESSAGE_TEXT, wrap=500)
        dpg.add_button(label="OK", callback=lambda: actions.dismiss_message(state))

    with dpg.window(tag=tags.HELP_WINDOW, label="Mouse and keys", show=False, width=470,
                    height=330):
        dpg.add_text(HELP)


def _centre(tag: str) -> None:
    w, h = dpg.get_viewport_client_width(), dpg.get_viewport_client_height()
    cw = dpg.get_item_width(tag) or 400
    ch = dpg.get_item_height(tag) or 150
    dpg.set_item_pos(tag, (max(0, (w - cw) // 2), max(0, (h - ch) // 3)))


def present(state: AppState) -> None:
    """Show the dialog ``state.dialog`` asks for, the prompt, or the oldest message."""
    if state.dialog is not None:
        which, state.dialog = state.dialog, None
        if which == "open":
            dpg.show_item(tags.OPEN_DIALOG)
        elif which == "save_as":
            dpg.show_item(tags.SAVE_AS_DIALOG)
        elif which == "import":
            dpg.show_item(tags.IMPORT_DIALOG)
        elif which == "export":
            stem = state.project.path.stem if state.project.path else "render"
            folder = state.project.base_dir
            dpg.set_value(tags.EXPORT_PATH, str(Path(folder).resolve() / f"{stem}.png"))
            dpg.set_value(tags.EXPORT_SIZE, [*state.project.camera.size, 0, 0])
            _centre(tags.EXPORT_WINDOW)
            dpg.show_item(tags.EXPORT_WINDOW)
    if state.prompt is not None:
        dpg.set_value(tags.PROMPT_TEXT, state.prompt.message)
        _centre(tags.PROMPT_WINDOW)
        dpg.show_item(tags.PROMPT_WINDOW)
    else:
        dpg.hide_item(tags.PROMPT_WINDOW)
    if state.messages and state.prompt is None:
        dpg.set_value(tags.MESSAGE_TEXT, state.messages[0])
        _centre(tags.MESSAGE_WINDOW)
        dpg.show_item(tags.MESSAGE_WINDOW)
    else:
        dpg.hide_item(tags.MESSAGE_WINDOW)

"""The file dialog (Open, Save As, Import): one modal window drawn from
``state.file_dialog`` (:class:`editor.state.FileDialog`; its logic is
:mod:`editor.actions.browse`). The folder it shows, a list of its sub-folders and files (a
click on a folder opens it, a click on a file puts its name in the field), a field that takes
any path as typed (absolute, relative to the folder shown, ``~``; what it holds is
``state.file_dialog.name``), OK / Enter (:mod:`editor.ui.events`), Cancel / Escape, and the
reason when a choice is refused."""
from __future__ import annotations

import dearpygui.dearpygui as dpg

from .. import actions
from ..state import AppState
from . import tags

ERROR_COLOR = (255, 110, 100)
_shown: dict[str, object] = {"key": None}


def build(state: AppState) -> None:
    with dpg.window(tag=tags.FILE_DIALOG, label="Open", show=False, modal=True, no_close=True,
                    width=660, height=460):
        with dpg.group(horizontal=True):
            dpg.add_button(label="Up", callback=lambda: actions.browse(state, ".."))
            dpg.add_button(label="Project folder", callback=lambda: actions.browse(
                state, actions.start_folder(state)))
            dpg.add_checkbox(label="all files", tag=tags.FILE_ALL,
                             callback=lambda s, a: actions.show_all_files(state, a))
        dpg.add_text("", tag=tags.FILE_FOLDER, wrap=640, color=(150, 190, 255))
        dpg.add_child_window(tag=tags.FILE_LIST, height=-86)
        dpg.add_input_text(label="file", tag=tags.FILE_PATH, width=-50,
                           hint="a name, or a path (absolute, or relative to this folder)",
                           callback=lambda s, a: actions.pick_file(state, a))
        dpg.add_text("", tag=tags.FILE_ERROR, color=ERROR_COLOR, wrap=640)
        with dpg.group(horizontal=True):
            dpg.add_button(label="OK", tag=tags.FILE_OK, width=80, callback=lambda:
                           actions.choose_file(state, state.file_dialog.name))
            dpg.add_button(label="Cancel", width=80,
                           callback=lambda: actions.request_dialog(state, None))


def _list(state: AppState) -> None:
    fd = state.file_dialog
    dpg.delete_item(tags.FILE_LIST, children_only=True)
    exts = None if fd.all_files else actions.EXTENSIONS[fd.kind]
    dirs, files = actions.list_folder(fd.folder, exts)
    for d in dirs:
        dpg.add_selectable(label=f"{d}/", parent=tags.FILE_LIST, user_data=d,
                           callback=lambda s, a, u: actions.browse(state, u))
    for f in files:
        dpg.add_selectable(label=f, parent=tags.FILE_LIST, user_data=f,
                           callback=lambda s, a, u: actions.pick_file(state, u))
    if not dirs and not files:
        dpg.add_text("(nothing here" + ("" if fd.all_files else
                                         f" with {' '.join(exts)}") + ")",
                     parent=tags.FILE_LIST, color=(150, 150, 150))


def present(state: AppState) -> bool:
    """Show, update or hide the dialog as ``state.file_dialog`` says; True when it is shown."""
    fd = state.file_dialog
    if fd is None:
        dpg.hide_item(tags.FILE_DIALOG)  # cheaper than asking whether it is shown
        _shown["key"] = None
        return False
    key = (fd.kind, str(fd.folder), fd.all_files)
    if key != _shown["key"]:
        _list(state)
        dpg.set_item_label(tags.FILE_DIALOG, actions.TITLES[fd.kind])
        dpg.set_value(tags.FILE_FOLDER, f"in {fd.folder}")
        dpg.set_value(tags.FILE_ALL, fd.all_files)
        dpg.configure_item(tags.FILE_OK, label="Save" if fd.kind == "save_as" else
                           "Import" if fd.kind == "import" else "Open")
    if fd.name != dpg.get_value(tags.FILE_PATH) and not dpg.is_item_active(tags.FILE_PATH):
        dpg.set_value(tags.FILE_PATH, fd.name)
    _shown["key"] = key
    dpg.set_value(tags.FILE_ERROR, fd.error)
    if not dpg.is_item_shown(tags.FILE_DIALOG):
        dpg.focus_item(tags.MAIN_WINDOW)  # close any open menu first, or the modal cannot open
        w, h = dpg.get_viewport_client_width(), dpg.get_viewport_client_height()
        dpg.set_item_pos(tags.FILE_DIALOG, (max(0, (w - 660) // 2), max(0, (h - 460) // 3)))
        dpg.show_item(tags.FILE_DIALOG)
        dpg.focus_item(tags.FILE_PATH)
    return True

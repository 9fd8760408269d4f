"""Dialogs: the file dialog (:mod:`.filedialog`), the PNG export form, the unsaved-changes
prompt, messages, the help window and the Benchmark Results window (:mod:`.benchview`).
:func:`present` shows whatever the state asks for;
before a modal window opens, an open menu is closed (Dear PyGui cannot open a modal over one).
"""
from __future__ import annotations

from pathlib import Path

import dearpygui.dearpygui as dpg

from .. import actions
from ..state import AppState
from . import benchview, filedialog, tags

HELP = """Viewport (navigation moves the view camera: never an edit, never saved)
  click            select the object under the cursor (also through a mirror)
  Shift+click      add to / remove from the selection
  Ctrl+drag, B     box select (Shift: add)
  drag the gizmo   move / turn / scale the selection (Ctrl: snap to the grid)
  left drag        orbit the view around its target
  right/middle drag, Shift + left drag   pan the view
  wheel            zoom the view
  drag a light's handle   move the light

Keys (in the viewport)
  G / R / S        move / turn / scale with the mouse; X, Y, Z: along an axis;
                   type a number (G X 2); Ctrl: snap; click or Enter: done;
                   right click or Escape: cancel (back exactly where it was)
  numpad 0         look through the project's camera (the render's framing)
  Ctrl+Alt+0       set the project's camera to the view (an undoable edit)
  numpad 1 / 3 / 7 front / right / top (Ctrl: back / left / bottom); numpad 5 ortho
  F                frame the selection      Home   frame the whole scene
  H / Alt+H        hide the selection / reveal hidden   Shift+A  add menu
  Delete, X        delete the selection     Escape select nothing
  Ctrl+Z           undo        Ctrl+Shift+Z / Ctrl+Y   redo
  Ctrl+S           save        Ctrl+Shift+S            save as
  Ctrl+O           open        Ctrl+N                  new
  Ctrl+D           duplicate the selection

Fields: drag a number, or Ctrl+click / double-click it and type; Enter or leaving the
field applies the value, Escape gives the old one back (the selection stays)."""


def build(state: AppState) -> None:
    benchview.build(state)
    filedialog.build(state)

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

    with dpg.window(tag=tags.HELP_WINDOW, label="Mouse and keys", show=False, width=640,
                    height=560):
        dpg.add_text(HELP)


def _centre(tag: str) -> None:
    w, h = dpg.get_viewport_client_width(), dpg.get_viewport_client_height()
    cw = dpg.get_item_width(tag) or 400
    ch = dpg.get_item_height(tag) or 150
    dpg.set_item_pos(tag, (max(0, (w - cw) // 2), max(0, (h - ch) // 3)))


def _show_modal(tag: str) -> None:
    if not dpg.is_item_shown(tag):
        dpg.focus_item(tags.MAIN_WINDOW)  # closes an open menu: a modal cannot open over one
        _centre(tag)
        dpg.show_item(tag)


def present(state: AppState) -> None:
    """Show the file dialog or the export form the state asks for, the prompt, or the oldest
    message; the Benchmark Results window."""
    benchview.present(state)
    filedialog.present(state)
    if state.dialog == "export":
        state.dialog = None
        stem = state.project.path.stem if state.project.path else "render"
        folder = state.project.base_dir
        dpg.set_value(tags.EXPORT_PATH, str(Path(folder).resolve() / f"{stem}.png"))
        dpg.set_value(tags.EXPORT_SIZE, [*state.view.size_px, 0, 0])  # what the viewport shows
        _show_modal(tags.EXPORT_WINDOW)
    if state.prompt is not None:
        dpg.set_value(tags.PROMPT_TEXT, state.prompt.message)
        _show_modal(tags.PROMPT_WINDOW)
    else:
        dpg.hide_item(tags.PROMPT_WINDOW)
    if state.messages and state.prompt is None:
        dpg.set_value(tags.MESSAGE_TEXT, state.messages[0])
        _show_modal(tags.MESSAGE_WINDOW)
    else:
        dpg.hide_item(tags.MESSAGE_WINDOW)

"""The GUI-only glue between Dear PyGui's input events and the editor: mouse positions in
viewport-render pixels, modifier keys, open menus and dialogs, and which key does what
(:func:`navigation.shortcut`, the G/R/S keys of :class:`navigation.Navigator`).

Rules: keys belong to a text or number field while one is being typed into; with a dialog
open, Escape closes it (Cancel) and nothing else reaches the editor; with a menu open, Escape
only closes the menu, and a shortcut closes the menu before it runs (a menu left open would
also stop a dialog from opening). Every callback ends in one action.
"""
from __future__ import annotations

import dearpygui.dearpygui as dpg

from .. import actions
from ..state import AppState
from . import fields, modal, navigation, tags, typed

__all__ = ["Events", "MENUS", "DIALOGS"]

_KEYS = {"mvKey_Z": "z", "mvKey_Y": "y", "mvKey_X": "x", "mvKey_S": "s", "mvKey_O": "o",
         "mvKey_N": "n", "mvKey_D": "d", "mvKey_F": "f", "mvKey_G": "g", "mvKey_R": "r",
         "mvKey_Delete": "delete", "mvKey_Escape": "escape", "mvKey_Home": "home",
         "mvKey_Return": "enter", "mvKey_NumPadEnter": "enter", "mvKey_B": "b", "mvKey_H": "h",
         "mvKey_A": "a", "mvKey_Back": "backspace", "mvKey_Minus": "-", "mvKey_Subtract": "-",
         "mvKey_Period": ".", "mvKey_Decimal": ".",
         **{f"mvKey_{d}": d for d in "0123456789"},
         **{f"mvKey_NumPad{d}": f"numpad{d}" for d in "0123456789"}}
#: keys typed into a field: characters, or None for keys that edit in place
_TYPED = {**{f"mvKey_{c.upper()}": c for c in "abcdefghijklmnopqrstuvwxyz"},
          **{f"mvKey_{d}": d for d in "0123456789"},
          **{f"mvKey_NumPad{d}": d for d in "0123456789"},
          "mvKey_Minus": "-", "mvKey_Subtract": "-", "mvKey_Period": ".", "mvKey_Decimal": ".",
          "mvKey_Add": "+", "mvKey_Plus": "+", "mvKey_Spacebar": " ", "mvKey_Comma": ",",
          **{f"mvKey_{k}": None for k in ("Back", "Delete", "Left", "Right", "Home", "End")}}
#: text fields outside the inspector and the pass panel
_TEXT_FIELDS = (tags.BENCH_PATH, tags.EXPORT_PATH, tags.EXPORT_SIZE, tags.EXPORT_SAMPLES,
                tags.FILE_PATH)
_BUTTONS = {"mvMouseButton_Left": "left", "mvMouseButton_Right": "right",
            "mvMouseButton_Middle": "middle"}
#: the menus whose being open changes what keys do
MENUS = (tags.MENU_FILE, tags.MENU_EDIT, tags.MENU_ADD, tags.MENU_VIEW, tags.MENU_HELP)
#: modal windows, with what Escape does in each
DIALOGS = {tags.MESSAGE_WINDOW: lambda s: actions.dismiss_message(s),
           tags.PROMPT_WINDOW: lambda s: actions.answer_prompt(s, "cancel"),
           tags.FILE_DIALOG: lambda s: actions.request_dialog(s, None),
           tags.EXPORT_WINDOW: lambda s: dpg.hide_item(tags.EXPORT_WINDOW)}


def _down(*keys) -> bool:
    return any(dpg.is_key_down(k) for k in keys)


class Events:
    """Input handlers of one editor window: ``image`` is its
    :class:`editor.viewport.ViewportImage` (for the drawlist's displayed size)."""

    def __init__(self, state: AppState, nav: navigation.Navigator, image):
        self.state, self.nav, self.image = state, nav, image
        self.menu_was_open = False
        self.was_typing: str | None = None

    def register(self) -> None:
        with dpg.handler_registry(tag=tags.GLOBAL_HANDLERS):
            dpg.add_mouse_click_handler(callback=lambda s, a: self.press(a))
            dpg.add_mouse_release_handler(callback=lambda s, a: self.release())
            dpg.add_mouse_move_handler(callback=lambda s, a: self.move())
            dpg.add_mouse_wheel_handler(callback=lambda s, a: self.wheel(a))
            dpg.add_key_press_handler(callback=lambda s, a: self.key(a))

    # -- state of the window

    def local(self) -> tuple[float, float]:
        """Mouse position in viewport-render pixels (drawlist pixels scaled to the render)."""
        mx, my = dpg.get_mouse_pos(local=False)
        x0, y0 = dpg.get_item_rect_min(tags.VIEWPORT_DRAWLIST)
        dw, dh = self.image.display_px
        rw, rh = self.state.view.size_px
        return (mx - x0) * rw / max(dw, 1), (my - y0) * rh / max(dh, 1)

    def dialog_open(self) -> str | None:
        return next((t for t in DIALOGS if dpg.is_item_shown(t)), None)

    def menu_open(self) -> bool:
        """Is a menu of the menu bar (or the outliner's Add popup) open now?"""
        return any(dpg.get_item_state(m).get("rect_size", [0, 0])[0] > 0 for m in MENUS) \
            or dpg.is_item_shown(tags.OUTLINER_ADD_POPUP) or dpg.is_item_shown(tags.ADD_POPUP)

    def frame_done(self) -> None:
        """Remember, after each GUI frame's callbacks, whether a menu is open (a key pressed
        in the next frame was pressed while it was)."""
        self.menu_was_open = self.menu_open()
        self.was_typing = self.typing()

    @staticmethod
    def close_menus() -> None:
        dpg.focus_item(tags.MAIN_WINDOW)  # closes open menus and popups

    def typing(self) -> str | None:
        """The text or number field being typed into (keys belong to it), if any: an
        inspector or pass field, or a dialog's or the Benchmark Results window's."""
        return next((t for t in (*fields.active_tags(), *_TEXT_FIELDS)
                     if dpg.does_item_exist(t) and dpg.is_item_active(t)), None)

    @staticmethod
    def ctrl() -> bool:
        return _down(dpg.mvKey_LControl, dpg.mvKey_RControl)

    @staticmethod
    def shift() -> bool:
        return _down(dpg.mvKey_LShift, dpg.mvKey_RShift)

    @staticmethod
    def alt() -> bool:
        return _down(dpg.mvKey_LAlt, dpg.mvKey_RAlt)

    # -- handlers

    def press(self, button) -> None:
        if self.dialog_open() or self.menu_was_open \
                or not dpg.is_item_hovered(tags.VIEWPORT_WINDOW):
            return
        name = next((v for k, v in _BUTTONS.items() if getattr(dpg, k) == button), None)
        if name is not None:
            self.nav.press(name, self.local(), shift=self.shift(), ctrl=self.ctrl())

    def release(self) -> None:
        self.nav.release()
        actions.seal(self.state)  # a drag of a field ends with the button, wherever it is

    def move(self) -> None:
        pos = self.local()
        self.nav.move(pos, ctrl=self.ctrl())
        if self.nav.hovering(pos):
            self.state.changed()

    def wheel(self, steps) -> None:
        if not self.dialog_open() and dpg.is_item_hovered(tags.VIEWPORT_WINDOW):
            self.nav.wheel(steps, self.local())

    def key(self, key) -> None:
        name = next((v for k, v in _KEYS.items() if getattr(dpg, k, None) == key), None)
        dialog = self.dialog_open()
        if dialog is not None:
            if name == "escape":
                DIALOGS[dialog](self.state)
            elif name == "enter" and dialog == tags.FILE_DIALOG:
                actions.choose_file(self.state, self.state.file_dialog.name)
            return
        field = self.typing() or self.was_typing  # Escape has let go of the field already
        if field is not None:
            self._typed(field, key)
            return
        if name is None:
            return
        ctrl, shift, alt = self.ctrl(), self.shift(), self.alt()
        if self.menu_was_open or self.menu_open():
            self.close_menus()
            if name == "escape":
                return
        if self.nav.mode == "modal" and not ctrl:
            digit = name[-1] if name.startswith("numpad") else name
            if name in ("x", "y", "z"):
                self.nav.constrain(name, self.local())
            elif digit in modal.TYPED_KEYS or name == "backspace":
                self.nav.type_key("\b" if name == "backspace" else digit)
            elif name == "enter":
                self.nav.confirm()
            elif name == "escape":
                self.nav.cancel()
            return
        if self.nav.mode == "box_armed" and name == "escape":
            self.nav.cancel()
            return
        if name == "escape" and self.state.bench.open:  # Escape closes Benchmark Results
            actions.close_bench(self.state)
            return
        if name in ("g", "r", "s") and not ctrl and not shift and not alt:
            self.nav.start_modal(name, self.local())
            return
        if name == "b" and not ctrl and not shift and not alt:
            self.nav.arm_box()
            return
        if name == "a" and shift and not ctrl:
            self.add_menu()
            return
        action = navigation.shortcut(name, ctrl=ctrl, shift=shift, alt=alt)
        if action is not None:
            action(self.state)

    def _typed(self, field: str, key) -> None:
        """A key typed into ``field`` (recorded for its refusal message; Escape cancels)."""
        if key == dpg.mvKey_Escape:
            typed.cancel(field)
            return
        for k, ch in _TYPED.items():
            if getattr(dpg, k, None) == key:
                typed.key(field, ch.upper() if ch and ch.isalpha() and self.shift() else ch)
                return

    @staticmethod
    def add_menu() -> None:
        """Shift+A: the Add menu at the mouse."""
        x, y = dpg.get_mouse_pos(local=False)
        dpg.configure_item(tags.ADD_POPUP, pos=(int(x), int(y)), show=True)
        dpg.focus_item(tags.ADD_POPUP)

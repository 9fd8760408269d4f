"""The outliner: the camera, the lights and the objects; select (Shift+click adds an object to
the selection or takes it out), add, import, duplicate, delete (renaming is the inspector's
name field).

:func:`build` lists the project under :data:`tags.OUTLINER`; call it again when the set of
names or the selection changes (:func:`key` says when).
"""
from __future__ import annotations

import dearpygui.dearpygui as dpg

from .. import actions
from ..state import AppState, Selection
from . import menus, tags


def key(state: AppState) -> tuple:
    """Changes exactly when the outliner must be rebuilt."""
    p = state.project
    return (tuple((o.name, o.mirror, o.shadow_receiver, o.material.alpha < 1.0)
                  for o in p.objects),
            tuple((li.name, li.directional) for li in p.lights), state.selection,
            state.view.hidden)


def _badges(obj, hidden=frozenset()) -> str:
    marks = [m for m, on in (("mirror", obj.mirror), ("receiver", obj.shadow_receiver),
                             ("transparent", obj.material.alpha < 1.0 and not obj.mirror),
                             ("hidden", obj.name in hidden)) if on]
    return f"  [{', '.join(marks)}]" if marks else ""


def build_toolbar(state: AppState, parent) -> None:
    """Add / import / duplicate / delete buttons above the list."""
    with dpg.group(horizontal=True, parent=parent):
        add = dpg.add_button(label="Add...")
        with dpg.popup(add, mousebutton=dpg.mvMouseButton_Left, tag=tags.OUTLINER_ADD_POPUP):
            menus.add_items(state)
        dpg.add_button(label="Import...", tag=tags.OUTLINER_IMPORT,
                       callback=lambda: actions.request_dialog(state, "import"))
        dpg.add_button(label="Dup", callback=lambda: actions.duplicate_selected(state))
        dpg.add_button(label="Del", callback=lambda: actions.delete_selected(state))


_rows: dict[int, Selection] = {}  # selectable item -> what it stands for
_listed: set[str] = set()  # the names listed last time (a new one is scrolled to)
#: a row's height in the list (text plus item spacing, Dear PyGui's default font)
ROW_PX = 17


def build(state: AppState) -> None:
    """(Re)build the list."""
    dpg.delete_item(tags.OUTLINER, children_only=True)
    _rows.clear()
    sel = state.selection
    with dpg.group(parent=tags.OUTLINER):
        row = dpg.add_selectable(label="Camera", default_value=sel.holds("camera"),
                                 callback=lambda: actions.select(state, "camera"))
        _rows[row] = Selection("camera")
        dpg.add_text("Lights", color=(150, 190, 255))
        for li in state.project.lights:
            kind = "directional" if li.directional else "point"
            row = dpg.add_selectable(label=f"  {li.name}  ({kind})",
                                     default_value=sel.holds("light", li.name),
                                     user_data=li.name,
                                     callback=lambda s, a, u: actions.select(state, "light", u))
            _rows[row] = Selection("light", li.name)
        dpg.add_text("Objects", color=(150, 190, 255))
        for obj in state.project.objects:
            row = dpg.add_selectable(label=f"  {obj.name}{_badges(obj, state.view.hidden)}",
                                     default_value=sel.holds("object", obj.name),
                                     user_data=obj.name,
                                     callback=lambda s, a, u: actions.select(
                                         state, "object", u, add=_shift()))
            _rows[row] = Selection("object", obj.name)
        if not state.project.objects:
            dpg.add_text("  (none: Add... or Import...)", color=(150, 150, 150))
    names = [o.name for o in state.project.objects]
    new = [i for i, n in enumerate(names) if n not in _listed and n in sel.objects]
    if _listed and new:  # an object just added: scroll the list so its row shows
        row_y = (3 + len(state.project.lights) + new[-1]) * ROW_PX
        height = dpg.get_item_height(tags.OUTLINER) or 200
        dpg.set_y_scroll(tags.OUTLINER, max(0.0, row_y - height + 3 * ROW_PX))
    _listed.clear()
    _listed.update(names)


def _shift() -> bool:
    return dpg.is_key_down(dpg.mvKey_LShift) or dpg.is_key_down(dpg.mvKey_RShift)


def sync(state: AppState) -> None:
    """Highlight exactly the selected rows (a click on a selected row toggles it off in DPG)."""
    for row, what in _rows.items():
        dpg.set_value(row, state.selection.holds(what.kind, what.name))

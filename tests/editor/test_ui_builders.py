"""The panel builders under ``dpg.create_context()`` with no viewport (no window, no GL):
they build for every kind of selection, show the state's values, and their callbacks are
wired to actions."""
from __future__ import annotations

from pathlib import Path

import dearpygui.dearpygui as dpg
import pytest

from planefx.editor import actions
from planefx.editor.project import load_project
from planefx.editor.state import AppState, Selection
from planefx.editor.ui import dialogs, inspector, menus, outliner, passes, tags

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def ui():
    dpg.create_context()
    state = AppState(project=load_project(ROOT / "projects" / "showcase.json"))
    state.pass_names = ["opaque", "reflection", "shadow", "fog", "transparent", "outline"]
    with dpg.window(tag=tags.MAIN_WINDOW):
        menus.build(state)
        dpg.add_child_window(tag=tags.OUTLINER)
        dpg.add_group(tag=tags.INSPECTOR)
        dpg.add_group(tag=tags.PASS_PANEL)
    dialogs.build(state)
    yield state
    dpg.destroy_context()


def _call(item, app_data=None):
    cb = dpg.get_item_callback(item)
    args = [item, app_data, dpg.get_item_user_data(item)]
    import inspect
    cb(*args[:len(inspect.signature(cb).parameters)])


@pytest.mark.parametrize("selection", [Selection(), Selection("camera"),
                                       Selection("light", "key"),
                                       Selection("object", "glass"),
                                       Selection("object", "mirror"),
                                       Selection("object", "floor")])
def test_the_inspector_builds_for_every_selection(ui, selection):
    ui.selection = selection
    outliner.build(ui)
    inspector.build(ui)
    if selection.kind == "object":
        obj = ui.project.object(selection.name)
        assert dpg.get_value(tags.INSP_ALPHA) == pytest.approx(obj.material.alpha)
        assert dpg.does_item_exist(tags.INSP_MIRROR_P) == obj.mirror
        assert dpg.does_item_exist(tags.INSP_RECEIVER_D) == obj.shadow_receiver
    elif selection.kind == "light":
        assert dpg.get_value(tags.INSP_LIGHT_POSITION)[:3] == [4.0, 8.0, 3.0]
    else:
        assert dpg.does_item_exist(tags.INSP_AMBIENT)


def test_inspector_callbacks_are_actions(ui):
    ui.selection = Selection("object", "mirror")
    inspector.build(ui)
    _call(tags.INSP_ALPHA, 0.7)
    assert ui.project.object("mirror").material.alpha == 0.7
    _call(tags.INSP_MIRROR_V, [0.0, 1.0, 1.0, 0.0])
    p, v = actions.mirror_plane(ui, "mirror")
    assert v == pytest.approx([0, 2 ** -0.5, 2 ** -0.5])
    inspector.sync(ui)
    assert dpg.get_value(tags.INSP_MIRROR_V)[:3] == pytest.approx([0, 2 ** -0.5, 2 ** -0.5])
    _call(tags.INSP_COLOR, [0.5, 0.25, 1.0, 1.0])  # DPG hands colours in [0, 1]
    assert ui.project.object("mirror").material.color == (0.5, 0.25, 1.0)
    _call(tags.INSP_NAME, "glass mirror")
    assert ui.selection.name == "glass mirror"


def test_the_pass_panel_lists_the_chain_and_drives_the_settings(ui):
    passes.build(ui)
    _call(tags.REFLECTION_STENCIL, False)
    _call(tags.STITCH_ENABLED, False)
    _call(tags.SORT_MODE, "unsorted")
    _call(tags.SHADOW_ALPHA, 0.25)
    p = ui.project.passes
    assert not p.reflection.stencil_clip and not p.shadow.stitching_offset.enabled
    assert p.transparent.sort == "unsorted" and p.shadow.alpha == 0.25
    box, status, _ = passes._rows["fog"]
    assert dpg.get_value(box) is False and dpg.get_value(status) == "not rendered yet"
    _call(box, True)
    assert ui.project.passes.plugins["fog"]["enabled"] is True
    _call(tags.setting("fog", "density"), 0.3)
    assert ui.project.passes.plugins["fog"]["density"] == 0.3
    passes.sync(ui)
    assert dpg.get_value(box) is True


def test_outliner_rows_select(ui):
    outliner.build(ui)
    row = next(r for r, s in outliner._rows.items() if s == Selection("object", "ball"))
    _call(row, True)
    assert ui.selection == Selection("object", "ball")
    outliner.sync(ui)
    assert dpg.get_value(row) is True


def test_dialogs_present_what_the_state_asks_for(ui):
    dpg.create_viewport()  # dialogs centre themselves in the viewport (never shown here)
    actions.request_dialog(ui, "export")
    dialogs.present(ui)
    assert ui.dialog is None and dpg.is_item_shown(tags.EXPORT_WINDOW)
    assert dpg.get_value(tags.EXPORT_PATH).endswith("showcase.png")
    ui.tell("something went wrong")
    dialogs.present(ui)
    assert dpg.get_value(tags.MESSAGE_TEXT) == "something went wrong"
    menus.sync(ui)
    menus.build_recent(ui)

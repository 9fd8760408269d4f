"""The panel builders under ``dpg.create_context()`` with no viewport (no window, no GL):
they build for every kind of selection, show the state's values, every field has a tooltip,
and a field's value reaches its action when it is committed (Enter, leaving the field), a
refused one shown by the field."""
from __future__ import annotations

from pathlib import Path

import dearpygui.dearpygui as dpg
import pytest

from planefx.editor import actions
from planefx.editor.project import load_project
from planefx.editor.state import AppState, Selection
from planefx.editor.ui import dialogs, fields, inspector, menus, outliner, passes, tags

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
    """What Dear PyGui does after a user edit: the widget's value is set, its callback runs,
    and (the field left, or Enter) its deactivated-after-edit handler runs."""
    kind = dpg.get_item_type(item)
    if app_data is not None and not kind.endswith(("Button", "ColorEdit")):
        dpg.set_value(item, app_data)  # (a colour edit's value reads 0..255: not set here)
    cb = dpg.get_item_callback(item)
    args = [item, app_data, dpg.get_item_user_data(item)]
    import inspect
    cb(*args[:len(inspect.signature(cb).parameters)])
    fields.committed(item)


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
    box, status, _, _ = passes._rows["fog"]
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


def test_typing_applies_nothing_until_the_field_is_committed(ui):
    ui.selection = Selection("object", "ball")
    inspector.build(ui)
    dpg.set_value(tags.INSP_SCALE, [0.0, 1.0, 1.0, 0.0])  # "0" typed, still typing
    fields.changed(tags.INSP_SCALE, [0.0, 1.0, 1.0, 0.0])  # no mouse button: not applied
    assert ui.project.object("ball").transform.scale == (1.0, 1.0, 1.0) and not ui.messages
    dpg.set_value(tags.INSP_SCALE, [0.05, 1.0, 1.0, 0.0])  # "0.05", then Enter
    fields.committed(tags.INSP_SCALE)
    assert ui.project.object("ball").transform.scale == (0.05, 1.0, 1.0)
    assert len(ui.history.undo) == 1
    dpg.set_value(tags.INSP_SCALE, [0.0, 1.0, 1.0, 0.0])
    fields.committed(tags.INSP_SCALE)  # refused: said under the field, no dialog
    inspector.sync(ui)
    err = tags.field_error(tags.INSP_SCALE)
    assert dpg.get_value(err) == "scale[0] must be > 0, got 0.0" and dpg.is_item_shown(err)
    assert dpg.get_value(tags.INSP_SCALE)[:3] == [0.05, 1.0, 1.0] and not ui.messages
    dpg.set_value(tags.INSP_SCALE, [0.5, 1.0, 1.0, 0.0])
    fields.committed(tags.INSP_SCALE)
    inspector.sync(ui)
    assert not dpg.is_item_shown(err) and len(ui.history.undo) == 2


@pytest.mark.parametrize("selection", [Selection(), Selection("camera"),
                                       Selection("light", "key"),
                                       Selection("object", "mirror"),
                                       Selection("object", "floor"), Selection("object", "ring"),
                                       Selection("object", "glass"), Selection("object", "ball"),
                                       Selection("object", "crate")])
def test_every_inspector_field_has_a_tooltip_with_its_unit_and_range(ui, selection):
    ui.selection = selection
    inspector.build(ui)
    made = [t for t in fields.active_tags() if t.startswith("insp:")]
    assert made

    def tooltips(item):
        for child in dpg.get_item_children(item, 1) or []:
            if dpg.get_item_type(child).endswith("Tooltip"):
                yield " ".join(dpg.get_value(t) for t in dpg.get_item_children(child, 1))
            yield from tooltips(child)

    shown = list(tooltips(tags.INSPECTOR))
    for tag in made:
        row = fields.INSPECTOR[tag[len("insp:"):]]
        text = fields.tooltip_text(row)
        assert text in shown, tag
        assert row["help"] in text
        if row.get("unit"):
            assert f"({row['unit']})" in text
        if row["kind"] in ("float", "int", "vector") and row.get("widget") != "input":
            assert "range" in text or "min" not in row
    for row in fields.INSPECTOR.values():
        assert row.get("help"), row


def test_peel_layers_has_a_control_with_its_range_and_tooltip(ui):
    passes.build(ui)
    tag = tags.setting("transparent", "peel_layers")
    assert dpg.does_item_exist(tag) and dpg.get_value(tag) == 8
    row = next(r for r in actions.settings_class_of("transparent").describe()
               if r["key"] == "peel_layers")
    assert "range: [1, 64]" in fields.tooltip_text(row) and row["help"]
    _call(tag, 3)
    assert ui.project.passes.transparent.peel_layers == 3
    dpg.set_value(tag, 0)
    fields.committed(tag)
    assert ui.project.passes.transparent.peel_layers == 3
    assert "peel_layers must be" in ui.field_errors[tag]


def test_the_export_form_starts_at_the_viewport_s_size(ui):
    dpg.create_viewport()
    ui.view.size_px = (638, 735)
    actions.request_dialog(ui, "export")
    dialogs.present(ui)
    assert dpg.get_value(tags.EXPORT_SIZE)[:2] == [638, 735]


def test_computed_values_never_show_minus_zero(ui):
    import math
    actions.set_mirror_plane(ui, "mirror", normal=(0.0, 0.0, 1.0))
    actions.set_receiver_plane(ui, "floor", d=0.0)
    for name, tag in (("mirror", tags.INSP_MIRROR_V), ("mirror", tags.INSP_MIRROR_P),
                      ("floor", tags.INSP_RECEIVER_N)):
        ui.selection = Selection("object", name)
        inspector.build(ui)
        shown = dpg.get_value(tag)[:3]
        assert all(math.copysign(1.0, v) > 0 for v in shown if v == 0.0), (tag, shown)
        assert all(v == 0.0 or abs(v) > 1e-9 for v in shown), (tag, shown)
    assert math.copysign(1.0, dpg.get_value(tags.INSP_RECEIVER_D)) > 0


def test_side_panels_give_way_to_the_viewport_in_a_small_window():
    from planefx.editor.app import LEFT_W, RIGHT_W, panel_widths
    assert panel_widths(1280) == (LEFT_W, RIGHT_W)
    for w in (1000, 800, 640, 500, 420, 300):
        left, right = panel_widths(w)
        assert w - 32 - left - right >= min(w - 32, max((w - 32) // 2, 320)) - 1, w
        assert right == 0 or left == LEFT_W  # the pass panel goes first
    assert panel_widths(500)[0] > 0 and panel_widths(300) == (0, 0)


def test_keys_typed_and_committed_do_not_outlive_their_commit(ui):
    """What was typed into a field applies to that commit only: a later commit of the same
    field (a drag, a value set by code) takes the widget's value, not the old keys."""
    from planefx.editor.ui import typed
    ui.selection = Selection("object", "mirror")
    inspector.build(ui)
    typed.start(tags.INSP_ALPHA)
    for ch in "0.25":
        typed.key(tags.INSP_ALPHA, ch)
    dpg.set_value(tags.INSP_ALPHA, 0.25)
    fields.committed(tags.INSP_ALPHA)
    assert ui.project.object("mirror").material.alpha == 0.25
    _call(tags.INSP_ALPHA, 0.7)
    assert ui.project.object("mirror").material.alpha == 0.7

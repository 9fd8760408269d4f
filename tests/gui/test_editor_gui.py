"""The editor in a real Dear PyGui window (Xvfb when there is no display): the showcase on
screen, edits through the real widgets' callbacks, and the viewport pixels read back from
xwd screenshots compared with the CPU reference renderer (the overlays the reference does not
draw are off here: see test_interaction_gui.py for them). Screenshots: artifacts/gui/."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import time
from pathlib import Path

import dearpygui.dearpygui as dpg
import numpy as np
import pytest

from planefx import reference
from planefx.editor import actions
from planefx.editor.project import load_project
from planefx.editor.ui import navigation, outliner, tags
from pixels import compare

ROOT = Path(__file__).resolve().parents[2]
ARTIFACTS = ROOT / "artifacts" / "gui"
MAX_MISMATCH = 0.003  # fraction of non-edge pixels allowed off by > 2/255


def _reference(app):
    """The reference image of the editor's current project at the viewport's size."""
    frame = actions.render_frame(app.state.project, app.state.view.size_px)
    return frame, reference.render(frame)


def _changed(a, b, tol=2):
    return np.abs(a.astype(int) - b.astype(int)).max(axis=2) > tol


def _select(editor, kind, name):
    """Click the outliner row of ``kind``/``name``."""
    row = next(r for r, sel in outliner._rows.items() if (sel.kind, sel.name) == (kind, name))
    editor.click(row, True)
    editor.settle()


def test_the_showcase_is_on_screen_as_the_reference_renders_it(editor):
    app = editor.app
    assert app.state.project.path.name == "showcase.json" and not app.state.messages
    assert app.state.view.samples == 4 and app.last_result.stats.width == app.image.display_px[0]
    screen, view = editor.shot("01_showcase")
    assert view.std() > 20 and len(np.unique(view.reshape(-1, 3), axis=0)) > 500  # not blank
    assert _changed(view, app.image.pixels(), 0).mean() < 0.002  # the texture, 1:1 (+ handles)
    _, ref = _reference(app)
    cmp = compare(view, ref)
    assert cmp.mismatch_fraction < MAX_MISMATCH, str(cmp)
    assert {r.name for r in app.state.stats.passes if r.ran} == {
        "opaque", "reflection", "shadow", "transparent"}


def test_alpha_edited_in_the_inspector_changes_the_pixels_as_equation_1_says(editor):
    app = editor.app
    _select(editor, "object", "glass")
    assert dpg.does_item_exist(tags.INSP_ALPHA) and dpg.get_value(tags.INSP_ALPHA) == pytest.approx(0.4)
    screen, before = editor.shot("02_glass_selected")
    _, ref_before = _reference(app)
    editor.click(tags.INSP_ALPHA, 0.85)
    assert app.state.project.object("glass").material.alpha == 0.85
    editor.settle()
    _, after = editor.shot("03_glass_alpha_0.85")
    _, ref_after = _reference(app)
    cmp = compare(after, ref_after)
    assert cmp.mismatch_fraction < MAX_MISMATCH, str(cmp)
    # the glass's pixels moved, the way the reference says they must
    region = _changed(ref_before.to_uint8(), ref_after.to_uint8()) & ref_after.interior_mask()
    assert region.sum() > 500
    assert _changed(before, after)[region].mean() > 0.98
    assert not _changed(before, after)[~_changed(ref_before.to_uint8(), ref_after.to_uint8(), 0)
                                       & ref_after.interior_mask()].any()
    # undo through the Edit menu restores the image
    editor.click(tags.MENU_UNDO)
    editor.settle()
    _, undone = editor.shot("04_alpha_undone")
    assert app.state.project.object("glass").material.alpha == pytest.approx(0.4)
    assert _changed(undone, before).mean() < 0.001


def test_reflection_stencil_clipping_off_spills_the_reflection(editor):
    app = editor.app
    frame, ref = _reference(app)
    mirror = [it.name for it in frame.items].index("mirror")
    outside = (ref.item != mirror) & ref.interior_mask()
    _, clipped = editor.shot("05_stencil_on")
    editor.click(tags.REFLECTION_STENCIL, False)
    assert not app.state.project.passes.reflection.stencil_clip
    editor.settle()
    _, spilled = editor.shot("06_reflection_stencil_off")
    spill = _changed(clipped, spilled) & outside
    assert spill.sum() > 300, f"only {spill.sum()} pixels outside the mirror changed"
    assert not compare(spilled, ref).mismatch_fraction < MAX_MISMATCH  # departs on purpose
    editor.click(tags.REFLECTION_STENCIL, True)
    editor.settle()
    _, back = editor.shot("07_stencil_on_again")
    assert _changed(back, clipped).mean() < 0.001


def test_the_stitching_offset_toggle(editor):
    app = editor.app
    assert dpg.get_value(tags.STITCH_ENABLED) is True
    _, on = editor.shot("08_stitching_on")
    shown = app.frames_shown
    editor.click(tags.STITCH_ENABLED, False)
    so = app.state.project.passes.shadow.stitching_offset
    assert not so.enabled
    editor.settle()
    assert app.frames_shown > shown  # re-rendered with the offset off
    shadow = next(r for r in app.state.stats.passes if r.name == "shadow")
    assert shadow.ran
    _, off = editor.shot("09_stitching_off")
    (ARTIFACTS / "stitching.json").write_text(json.dumps(
        {"changed_fraction": float(_changed(on, off).mean())}))
    editor.click(tags.STITCH_FACTOR, -3.0)
    assert app.state.project.passes.shadow.stitching_offset.factor == -3.0
    editor.click(tags.STITCH_ENABLED, True)
    editor.settle()
    assert dpg.get_value(tags.STITCH_ENABLED) is True
    _, again = editor.shot("10_stitching_on_again")
    assert not compare(again, _reference(app)[1]).mismatch_fraction >= MAX_MISMATCH
    actions.undo(app.state)
    actions.undo(app.state)
    actions.undo(app.state)
    editor.settle()
    assert app.state.project.passes.shadow.stitching_offset == load_project(
        ROOT / "projects" / "showcase.json").passes.shadow.stitching_offset


def test_nothing_is_rendered_while_nothing_changes(editor):
    app = editor.app
    editor.settle()
    done = app.thread.frames_rendered
    requested = app._seq
    for _ in range(20):  # GUI frames without any change (hover, redraws)
        app.wake()
        app.step()
    assert app.thread.frames_rendered == done and app._seq == requested
    # with wait_for_input the loop sleeps until something happens: a wake-up after 0.2 s
    import threading
    timer = threading.Timer(0.2, app.wake)
    t0 = time.perf_counter()
    timer.start()
    app.step()
    assert time.perf_counter() - t0 >= 0.15 and app.thread.frames_rendered == done


def _idle_screenshot(editor, after_s: float = 3.0):
    """Run the real loop (it blocks while nothing happens) and take a screenshot from another
    thread once it has been idle for a while (only xwd there: DPG calls belong to the loop's
    thread); then wake it and stop. Returns the viewport part."""
    import threading
    from PIL import Image
    from xserver import screenshot
    app, got = editor.app, {}

    def shoot():
        got["screen"] = screenshot(editor.display, ARTIFACTS / "15_idle_after_resize.xwd")
        app.wake()

    threading.Timer(after_s, shoot).start()
    while "screen" not in got:
        app.step()
    Image.fromarray(got["screen"]).save(ARTIFACTS / "15_idle_after_resize.png")
    x, y, w, h = editor.viewport_rect()
    return got["screen"][y:y + h, x:x + w]


def test_the_window_follows_its_size_and_shows_frames_without_more_input(editor):
    app = editor.app
    dpg.set_viewport_width(1180)
    dpg.set_viewport_height(760)
    app.wake()  # the resize event
    view = _idle_screenshot(editor)
    w, h = app.image.display_px
    assert (w, h) == app.state.view.size_px and w < 638 and h < 735
    assert app.last_result.tag == app._seq and app.last_result.image.shape[1::-1] == (w, h)
    assert view.shape[:2] == (h, w) and not _changed(view, app.image.pixels(), 0).mean() > 0.002
    assert view.std() > 20
    dpg.set_viewport_width(1280)
    dpg.set_viewport_height(800)
    app.wake()
    editor.settle()
    assert app.image.display_px == (638, 735)


def test_light_handle_is_drawn_and_light_edits_render(editor):
    app = editor.app
    _select(editor, "light", "key")
    assert dpg.get_value(tags.INSP_LIGHT_DIRECTIONAL) == "point"
    editor.click(tags.INSP_LIGHT_POSITION, [1.5, 3.0, 2.0])
    editor.settle()
    handles = {n: xy for n, xy, _, _ in navigation.light_handles(app.state,
                                                                 app.state.view.size_px)}
    assert "key" in handles
    _, view = editor.shot("11_light_moved")
    x, y = (int(round(v)) for v in handles["key"])
    patch = view[max(0, y - 9):y + 10, max(0, x - 9):x + 10]
    assert ((patch[..., 0] > 200) & (patch[..., 1] > 180) & (patch[..., 2] < 120)).any()  # yellow
    editor.click(tags.INSP_LIGHT_DIRECTIONAL, "directional")
    assert app.state.project.lights[0].position[3] == 0.0
    editor.settle()
    _, ref = _reference(app)
    assert compare(editor.shot("12_directional")[1], ref).mismatch_fraction < MAX_MISMATCH
    actions.undo(app.state)
    actions.undo(app.state)
    editor.settle()


def test_light_radius_and_samples_soften_the_shadow_live(editor):
    """The light inspector's radius and samples fields (SPEC "Soft shadows"): the key light
    gets a radius, the shadow's edge turns into a penumbra on screen as the reference
    draws it, fewer samples band it; the angle field is for directional lights only."""
    app = editor.app
    _select(editor, "light", "key")
    assert dpg.is_item_shown(tags.INSP_LIGHT_RADIUS) and not dpg.is_item_shown(tags.INSP_LIGHT_ANGLE)
    _, hard = editor.shot("13_hard_shadow")
    _, ref_hard = _reference(app)

    def edit(tag, value, attr, name):
        """Type ``value`` into the field ``tag``; the screen then matches the reference."""
        editor.click(tag, value)
        assert getattr(app.state.project.lights[0], attr) == value
        editor.settle()
        _, view = editor.shot(name)
        _, ref = _reference(app)
        cmp = compare(view, ref)
        assert cmp.mismatch_fraction < MAX_MISMATCH, str(cmp)
        return view, ref

    soft, ref_soft = edit(tags.INSP_LIGHT_RADIUS, 1.5, "radius", "14_radius_1.5")
    moved = _changed(ref_hard.to_uint8(), ref_soft.to_uint8()) & ref_hard.interior_mask()
    assert moved.sum() > 300  # the penumbra: what the radius changes, by the reference
    assert _changed(hard, soft)[moved].mean() > 0.9
    banded, _ = edit(tags.INSP_LIGHT_SAMPLES, 4, "samples", "15_samples_4")
    assert _changed(soft, banded).sum() > 100
    editor.click(tags.INSP_LIGHT_DIRECTIONAL, "directional")
    editor.settle()
    assert dpg.is_item_shown(tags.INSP_LIGHT_ANGLE) and not dpg.is_item_shown(tags.INSP_LIGHT_RADIUS)
    for _ in range(3):
        actions.undo(app.state)
    assert app.state.project.lights[0] == load_project(ROOT / "projects" / "showcase.json").lights[0]
    editor.settle()


def test_the_light_model_switch_renders_the_physical_image_and_undoes(editor):
    """The scene panel's light-model switch (SPEC "Physical light"): the viewport shows the
    physical image as the reference renders it, the pass panel names the model, undo goes
    back to the seed's image."""
    app = editor.app
    _select(editor, "camera", None)
    _, seed = editor.shot("16_seed_light")
    editor.click(tags.field("light_model"), "physical")
    assert app.state.project.light_model == "physical"
    editor.settle()
    _, view = editor.shot("17_physical_light")
    frame, ref = _reference(app)
    assert frame.physical and app.state.stats.light_model == "physical"
    cmp = compare(view, ref)
    assert cmp.mismatch_fraction < MAX_MISMATCH, str(cmp)
    assert _changed(seed, view).mean() > 0.2
    assert dpg.get_value(tags.PASS_FRAME_MS).endswith("physical light")
    actions.undo(app.state)
    editor.settle()
    assert app.state.project.light_model == "seed" and app.state.stats.light_model == "seed"


def test_outliner_add_duplicate_delete_and_undo(editor):
    app = editor.app
    n = len(app.state.project.objects)
    actions.add_primitive(app.state, "sphere")  # the Add menu's action
    editor.settle()
    assert dpg.get_value(tags.INSP_NAME) == "sphere"
    editor.click(tags.INSP_NAME, "moon")
    assert app.state.selection.name == "moon"
    editor.settle()
    labels = [dpg.get_item_label(r) for r in outliner._rows]
    assert any("moon" in lab for lab in labels)
    actions.duplicate_selected(app.state)
    actions.delete_selected(app.state)
    editor.settle()
    assert len(app.state.project.objects) == n + 1
    while app.state.history.undo:
        actions.undo(app.state)
    editor.settle()
    assert len(app.state.project.objects) == n and not app.state.dirty


def test_an_invalid_project_opens_to_a_message_not_a_crash(editor):
    app = editor.app
    bad = editor.work / "bad.json"
    bad.write_text('{"format": "planefx-project", "version": 1, "camera": {"eye": [0, 0, 1],'
                   ' "target": [0, 0, 1]}, "objects": []}')
    editor.xdo("key", "ctrl+o")  # real keys: the open dialog, then the typed path
    editor.settle()
    assert dpg.is_item_shown(tags.FILE_DIALOG)
    assert app.state.file_dialog.folder == editor.work.resolve()  # the project's folder
    editor.type_into(tags.FILE_PATH, str(bad))
    editor.xdo("key", "Return")
    editor.until(lambda: app.state.messages, what="the message")
    editor.settle()
    assert not dpg.is_item_shown(tags.FILE_DIALOG)
    assert dpg.is_item_shown(tags.MESSAGE_WINDOW)
    assert dpg.get_value(tags.MESSAGE_TEXT) == (
        f"{bad}: $.camera.target: must differ from camera.eye (zero-length view direction)")
    editor.shot("13_invalid_project")
    assert app.state.project.path.name == "showcase.json"
    editor.click(dpg.get_item_children(tags.MESSAGE_WINDOW, 1)[1])  # OK
    editor.settle()
    assert not dpg.is_item_shown(tags.MESSAGE_WINDOW)


def test_export_png_through_the_headless_path(editor, tmp_path):
    app = editor.app
    out = tmp_path / "export.png"
    actions.request_dialog(app.state, "export")
    editor.settle()
    assert dpg.is_item_shown(tags.EXPORT_WINDOW)
    dpg.set_value(tags.EXPORT_PATH, str(out))
    dpg.set_value(tags.EXPORT_SIZE, [200, 120, 0, 0])
    export_button = dpg.get_item_children(dpg.get_item_children(tags.EXPORT_WINDOW, 1)[3], 1)[0]
    editor.click(export_button)
    app.thread.wait_idle()
    editor.settle()
    assert out.exists(), app.state.messages
    from PIL import Image
    png = np.asarray(Image.open(out).convert("RGB"))
    cli = subprocess.run([str(ROOT / ".venv" / "bin" / "python"), "-m", "planefx", "render",
                          str(app.state.project.path), "-o", str(tmp_path / "cli.png"),
                          "--size", "200x120"], cwd=ROOT, capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert cli.returncode == 0, cli.stderr
    assert np.array_equal(png, np.asarray(Image.open(tmp_path / "cli.png").convert("RGB")))
    dpg.hide_item(tags.EXPORT_WINDOW)


def test_unsaved_changes_guard_on_new(editor):
    app = editor.app
    actions.set_alpha(app.state, "glass", 0.6)
    actions.guarded(app.state, "new")
    editor.settle()
    assert dpg.is_item_shown(tags.PROMPT_WINDOW)
    editor.shot("14_unsaved_prompt")
    cancel = dpg.get_item_children(dpg.get_item_children(tags.PROMPT_WINDOW, 1)[1], 1)[2]
    editor.click(cancel)
    editor.settle()
    assert not dpg.is_item_shown(tags.PROMPT_WINDOW) and app.state.dirty
    actions.undo(app.state)
    editor.settle()
    assert not app.state.dirty


@pytest.mark.skipif(shutil.which("xdotool") is None, reason="xdotool is not installed")
def test_real_mouse_drag_orbits_the_view_and_ctrl_z_has_nothing_to_undo(editor):
    """Real X input events (xdotool): drag in the viewport, then Ctrl+Z."""
    app = editor.app
    env = {**os.environ, "DISPLAY": editor.display}
    x, y, w, h = editor.viewport_rect()
    eye, view = app.state.project.camera.eye, app.state.view.camera.eye
    steps = len(app.state.history.undo)

    def xdo(*args):
        subprocess.run(["xdotool", *args], env=env, check=True)
        for _ in range(4):
            app.wake()
            app.step()

    xdo("mousemove", str(x + w // 2), str(y + h // 2))
    xdo("mousedown", "1")
    for i in range(1, 6):
        xdo("mousemove", str(x + w // 2 + 15 * i), str(y + h // 2))
    assert app.state.view.navigating
    xdo("mouseup", "1")
    editor.settle()
    assert app.state.view.camera.eye != view and not app.state.view.navigating
    assert app.state.project.camera.eye == eye and len(app.state.history.undo) == steps
    assert app.last_result.image.shape[1::-1] == app.image.display_px  # full size again
    xdo("key", "ctrl+z")
    editor.settle()
    assert app.state.project.camera.eye == eye
    actions.open_project(app.state, app.state.project.path)  # the view back where it was
    editor.settle()


def test_plugin_passes_are_listed_with_inspectors_that_render(editor):
    """The pass panel lists the plugin passes in chain order with their settings widgets;
    enabling the fog plugin and editing its density go through those widgets and re-render."""
    from planefx.editor.ui import passes as pass_panel
    app = editor.app
    names = app.state.pass_names
    assert names.index("fog") > names.index("shadow") and "outline" in names
    assert set(pass_panel._rows) >= {"opaque", "reflection", "shadow", "transparent", "fog",
                                     "outline"}
    assert ("fog", "density") in pass_panel._widgets
    assert ("outline", "width_px") in pass_panel._widgets
    before = editor.shot("16_fog_off")[1]
    status = dpg.get_value(pass_panel._rows["fog"][1])
    assert status.startswith("skipped")

    editor.click(pass_panel._rows["fog"][0], True)
    editor.settle()
    fogged = editor.shot("17_fog_on")[1]
    reports = {r.name: r for r in app.state.stats.passes}
    assert reports["fog"].ran and dpg.get_value(pass_panel._rows["fog"][1]).startswith("ran")
    assert _changed(before, fogged).mean() > 0.2  # fog over the whole scene

    editor.click(tags.setting("fog", "density"), 0.5)
    editor.settle()
    denser = editor.shot("18_fog_denser")[1]
    assert app.state.project.passes.plugins["fog"]["density"] == pytest.approx(0.5)
    assert _changed(fogged, denser).mean() > 0.1

    actions.undo(app.state)
    actions.undo(app.state)
    editor.settle()
    assert not _changed(before, editor.shot("19_fog_undone")[1]).any()

"""The sweep's dimensions on synthetic frames: which rows a scene gets, what each edits, the
truth frame; and the rows of area-light samples measured on a synthetic frame."""
from __future__ import annotations

import numpy as np

from pathlib import Path

import pytest

from planefx.bench import measure, run, sweep
from planefx.bench.metrics import References
from planefx.bench.progress import Progress
from planefx.bench.setting import LightEdit, PassEdit, Setting, describe
from planefx.editor.build import build_frame
from planefx.editor.project import load_project, parse_project

ROOT = Path(__file__).resolve().parents[2]


def scene(*, mirrors=1, light=None, transparent=False):
    """A floor (receiver), a box, ``mirrors`` mirrors and one light (``light``: its extra
    fields, e.g. a radius)."""
    objects = [{"name": "floor", "mesh": {"primitive": "plane", "size": [8, 8]},
                "shadow_receiver": True},
               {"name": "box", "mesh": {"primitive": "box", "extents": [1, 1, 1]},
                "transform": {"translation": [0, 0.5, 0]},
                "material": {"alpha": 0.5 if transparent else 1.0}}]
    for i in range(mirrors):
        objects.append({"name": f"mirror{i}", "mesh": {"primitive": "plane", "size": [3, 2]},
                        "transform": {"translation": [-2.5 + 5 * i, 1, -2],
                                      "rotation_deg": [90, 0, 0]},
                        "material": {"alpha": 0.3}, "mirror": True})
    data = {"format": "planefx-project", "version": 1,
            "camera": {"eye": [4, 3, 6], "target": [0, 0.5, 0], "size": [64, 36]},
            "lights": [{"name": "key", "position": [2, 5, 2, 1], **(light or {})}],
            "objects": objects}
    return build_frame(parse_project(data, "synthetic.json", ROOT))


def groups(frame):
    return [s.group for s in sweep.settings_for(frame, max_samples=4)]


def test_settings_skip_what_a_scene_lacks():
    frame = build_frame(load_project(ROOT / "projects" / "opaque.json"))
    assert set(groups(frame)) == {"default", "resolution", "msaa", "depth", "light model",
                                  "floor"}
    assert all(s.samples <= 4 for s in sweep.settings_for(frame, max_samples=4))
    assert [s.label for s in sweep.settings_for(frame, quick=True)] == [
        "project settings", "msaa 2x", "depth32f"]


def test_bounce_rows_only_with_two_mirrors_and_marked_for_review():
    assert "bounces" not in groups(scene(mirrors=1))
    rows = [s for s in sweep.settings_for(scene(mirrors=2)) if s.group == "bounces"]
    assert [s.label for s in rows] == ["bounces 2", "bounces 3", "bounces 4"]
    assert all("2 mirrors" in s.review for s in rows)
    f = rows[1].apply(scene(mirrors=2))
    assert f.passes.reflection.bounces == 3 and describe(f)["bounces"] == 3
    truth, notes = sweep.truth_frame(scene(mirrors=2))
    assert truth.passes.reflection.bounces == sweep.MAX_BOUNCES and notes == ["bounces 4"]
    assert sweep.truth_frame(scene(mirrors=1))[1] == []


def test_light_sample_rows_edit_only_that_light_field():
    hard = scene()
    assert "light samples" not in groups(hard)
    soft = scene(light={"radius": 0.5, "samples": 16})
    rows = [s for s in sweep.settings_for(soft) if s.group == "light samples"]
    assert [s.label for s in rows] == ["key samples 1", "key samples 4", "key samples 64"]
    assert rows[0].edits == (LightEdit(0, "samples", 1),)
    edited = rows[0].apply(soft)
    assert edited.lights[0].samples == 1 and soft.lights[0].samples == 16  # a copy
    assert edited.lights[0].radius == soft.lights[0].radius
    assert describe(edited)["light_samples"] == "key:1"
    truth, notes = sweep.truth_frame(soft)
    assert truth.lights[0].samples == sweep.TRUTH_SAMPLES and notes == [
        f"area lights at {sweep.TRUTH_SAMPLES} samples"]


def test_pass_edits_are_checked_like_a_file():
    frame = scene(transparent=True)
    s = Setting("x", "bad", edits=(PassEdit("transparent", "sort", "random"),))
    with pytest.raises(ValueError, match="sort"):
        s.apply(frame)
    s = Setting("x", "offset", edits=(PassEdit("shadow", "stitching_offset.factor", -8.0),))
    assert s.apply(frame).passes.shadow.stitching_offset.factor == -8.0
    assert frame.passes.shadow.stitching_offset.factor != -8.0


def test_a_new_dimension_needs_no_other_change(gl_ctx):
    """A dimension added to the list gives rows measured and written like every other."""
    extra = sweep.Dimension("alpha", lambda f, env: [
        Setting("alpha", "shadow alpha 0.25", edits=(PassEdit("shadow", "alpha", 0.25),))])
    frame = scene()
    settings = sweep.settings_for(frame, dimensions=[extra])
    assert [s.label for s in settings] == ["project settings", "shadow alpha 0.25"]
    rows = _measure(gl_ctx, frame, settings)
    assert rows[1]["setting"] == "shadow alpha 0.25" and rows[1]["image"] != rows[0]["image"]


def test_area_light_rows_are_measured_against_the_many_sample_truth(gl_ctx):
    frame = scene(light={"radius": 0.4, "samples": 16})
    dims = [d for d in sweep.DIMENSIONS if d.group == "light samples"]
    settings = sweep.settings_for(frame, dimensions=dims)
    rows, summary = _measure(gl_ctx, frame, settings, dims=dims, summary=True)
    assert [r["light_samples"] for r in rows] == ["key:16", "key:1", "key:4", "key:64"]
    assert summary["truth"] == [f"area lights at {sweep.TRUTH_SAMPLES} samples"]
    for r in rows:
        assert r["time_ratio"] > 0 and 0 <= r["mae_ss"] <= 1 and r["ratio_lo"] <= r["ratio_hi"]


def _measure(ctx, frame, settings, *, dims=None, summary=False):
    cfg = run.config(quick=True)
    refs = References(frame, cfg.error_size)
    truth, notes = sweep.truth_frame(frame, dims)
    refs.add_truth(truth, cfg.k, notes)
    rows, s = measure.measure_project(Path("synthetic.json"), frame, settings, ctx, cfg,
                                      refs=refs, samples_gl={0: 0}, progress=Progress(1, _Null()))
    return (rows, s) if summary else rows


class _Null:
    def write(self, text):
        pass

    def flush(self):
        pass


def test_every_project_gets_a_floor_row_with_its_own_image(gl_ctx):
    """The floor (a bare moderngl draw of the same objects) is a row of every project: its
    image is that draw's (no effects), its time what the effects are measured against."""
    from planefx.bench.floor import FloorCase
    frame = build_frame(load_project(ROOT / "projects" / "shadow.json"), size=(64, 36))
    [floor] = [s for s in sweep.settings_for(frame) if s.group == "floor"]
    case = floor.case(gl_ctx, frame, floor)
    try:
        case.run()
        img = case.image((32, 18))
        assert img.shape == (18, 32, 3) and img.dtype == np.uint8
        assert len(np.unique(img.reshape(-1, 3), axis=0)) > 3  # shaded objects, not a blank
    finally:
        case.release()


def test_the_light_model_row_measures_the_seed_model_against_the_physical_truth(gl_ctx):
    """Every project with a light gets the other model's row; its note gives the seed
    model's error against the physical reference and the physical frame's time ratio."""
    frame = scene(transparent=True)
    dims = [d for d in sweep.DIMENSIONS if d.group == "light model"]
    settings = sweep.settings_for(frame, dimensions=dims)
    assert [s.label for s in settings] == ["project settings", "light model physical"]
    assert settings[1].apply(frame).physical and not frame.physical
    rows = _measure(gl_ctx, frame, settings, dims=dims)
    note = rows[1]["notes"]
    assert "seed model against the physical truth: mean error" in note
    assert "x the seed frame" in note and rows[1]["mae_point"] > 0.01
    from dataclasses import replace
    phys = replace(frame, light_model="physical")
    assert [s.label for s in sweep.settings_for(phys, dimensions=dims)][1] == "light model seed"
    assert sweep.settings_for(replace(frame, lights=[]), dimensions=dims)[1:] == []


def test_the_sweep_leaves_the_shared_context_as_it_found_it(gl_ctx, make_renderer):
    """The sweep's cases (the chain's and the floor's: image, warm-up, timing, release) on the
    shared context, then what any later user of it does: a framebuffer made with moderngl
    (which binds its current framebuffer again after) and a normal render. No GL error, and
    the render matches the reference."""
    from planefx import reference
    from planefx.passes.glstate import BASELINE, read_back
    from pixels import compare
    frame = build_frame(load_project(ROOT / "projects" / "shadow.json"), size=(64, 36))
    dims = [d for d in sweep.DIMENSIONS if d.group == "floor"]
    settings = sweep.settings_for(frame, dimensions=dims)
    assert [s.group for s in settings] == ["default", "floor"]
    _measure(gl_ctx, frame, settings, dims=dims)
    assert gl_ctx.error == "GL_NO_ERROR" and read_back() == BASELINE
    _check_a_moderngl_framebuffer_binds_nothing(gl_ctx)
    img, _ = make_renderer().render(frame)
    assert gl_ctx.error == "GL_NO_ERROR"
    c = compare(img, reference.render(frame))
    assert c.mismatch_fraction == 0.0 and c.compared > 0.3 * 64 * 36, c


def test_floors_released_in_the_order_made_leave_no_deleted_framebuffer_current(gl_ctx):
    """A floor made while another one's framebuffer is current, and released after it: the
    framebuffer it found is gone, so it gives back the default one."""
    from planefx.bench.floor import Floor
    frame = build_frame(load_project(ROOT / "projects" / "shadow.json"), size=(16, 9))
    _ = gl_ctx.error
    first = Floor(gl_ctx, frame)
    first.render()
    second = Floor(gl_ctx, frame)
    first.release()
    second.render()
    second.release()
    assert gl_ctx.error == "GL_NO_ERROR"
    _check_a_moderngl_framebuffer_binds_nothing(gl_ctx)


def _check_a_moderngl_framebuffer_binds_nothing(ctx):
    """Making a framebuffer with moderngl raises no GL error and leaves GL's binding as it was
    (moderngl binds its current framebuffer again: a deleted one errs, or binds whichever
    framebuffer took its name)."""
    from planefx.passes import gl
    before = gl.get_int(gl.DRAW_FRAMEBUFFER_BINDING)
    colour = ctx.renderbuffer((4, 4))
    fbo = ctx.framebuffer([colour])
    try:
        assert ctx.error == "GL_NO_ERROR"
        assert gl.get_int(gl.DRAW_FRAMEBUFFER_BINDING) == before
    finally:
        fbo.release()
        colour.release()

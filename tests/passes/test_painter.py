"""The scene painter's CPU culling (passes/triangles.py) leaves out only triangles that produce
no fragment: images with it are bit-identical to images without it, in every pass and view."""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planefx.editor.build import build_frame
from planefx.editor.project import load_project
from planefx.passes import cullkernel, topology, triangles
from stress import scenes

ROOT = Path(__file__).resolve().parents[2]
# plugins.json: plugin passes have their own pixel tests (tests/plugins)
PROJECTS = sorted(p for p in (ROOT / "projects").glob("*.json") if p.stem != "plugins")
_SHOWCASE = scenes.frame_of(scenes.showcase_like())


def _both(make_renderer, frame, monkeypatch, **kw):
    """(image with every draw culled on the CPU, image without CPU culling, culled count)."""
    monkeypatch.setattr(triangles.Culling, "SMALL_PX", 1e30)  # cull every group, however large
    monkeypatch.setattr(triangles.Culling, "MIN_TRIANGLES", 1)  # or small
    r = make_renderer(**kw)
    calls = []
    visible = triangles.Culling.visible

    def counted(*a, **k):
        keep = visible(*a, **k)
        if keep is not None:
            calls.append(keep.size - int(keep.sum()))
        return keep

    monkeypatch.setattr(triangles.Culling, "visible", counted)
    culled, _ = r.render(frame)
    culled = culled.copy()
    r.chain.painter.cpu_culling = False
    whole, _ = r.render(frame)
    return culled, whole, sum(calls)


@pytest.mark.parametrize("path", PROJECTS, ids=lambda p: p.stem)
@pytest.mark.parametrize("size", [(160, 90), (24, 14)], ids=["160x90", "24x14"])
def test_culling_changes_no_pixel_in_the_projects(make_renderer, monkeypatch, path, size):
    frame = build_frame(load_project(path), size=size)
    culled, whole, dropped = _both(make_renderer, frame, monkeypatch)
    assert dropped > 0
    assert np.array_equal(culled, whole)


@pytest.mark.parametrize("doc", [
    scenes.showcase_like(size=(96, 54)),
    scenes.showcase_like(size=(96, 54), offset=(1e6, 0.0, -1e6)),
    scenes.showcase_like(size=(96, 54), offset=(3e14, 0.0, -3e14)),
    scenes.showcase_like(size=(96, 54), offset=(9e14, 0.0, -9e14)),
    scenes.grazing_mirror(0.05, size=(96, 72)),
    scenes.light_near_plane(0.01, size=(96, 54)),
    scenes.flattened((3.0, 1e-3, 1.0), size=(96, 54)),
], ids=["showcase", "far_away", "very_far", "farthest", "grazing_mirror", "low_light",
        "flattened"])
def test_culling_changes_no_pixel_in_the_stress_scenes(make_renderer, monkeypatch, doc):
    culled, whole, dropped = _both(make_renderer, scenes.frame_of(doc), monkeypatch)
    assert dropped > 0
    assert np.array_equal(culled, whole)


def test_culling_changes_no_pixel_for_many_copies(make_renderer, monkeypatch):
    """Sixteen small icospheres (glass and solid) over a polished floor, under a light: many
    items of one mesh take the integer path of the coverage test."""
    doc = scenes.showcase_like(size=(120, 68), transparent=False)
    for i in range(16):
        x, z = (i % 4 - 1.5) * 1.2, (i // 4 - 1.5) * 1.2
        doc["objects"].append(scenes._obj(
            f"s{i}", {"primitive": "sphere", "radius": 0.25, "subdivisions": 3},
            (x, 0.3, z), color=(0.3, 0.5, 0.9), alpha=0.5 if i % 2 else 1.0))
    doc["objects"][0]["mirror"] = True
    doc["objects"][0]["material"]["alpha"] = 0.6
    culled, whole, dropped = _both(make_renderer, scenes.frame_of(doc), monkeypatch)
    assert dropped > 1000
    assert np.array_equal(culled, whole)


@pytest.mark.parametrize("path", ["kernel", "numpy"])
def test_culling_changes_no_pixel_while_the_camera_moves(make_renderer, monkeypatch, path):
    """An orbit's frames, one renderer culling every group (by the compiled kernel, or by
    numpy: its tests' answers kept from frame to frame by their input), one not: every frame
    the same, in every pass and view."""
    if path == "numpy":
        monkeypatch.setattr(cullkernel, "_functions", lambda: None)
    monkeypatch.setattr(triangles.Culling, "SMALL_PX", 1e30)
    monkeypatch.setattr(triangles.Culling, "MIN_TRIANGLES", 1)
    frame = scenes.frame_of(scenes.showcase_like(size=(48, 27)))
    culled, whole = make_renderer(), make_renderer()
    whole.chain.painter.cpu_culling = False
    for k in range(16):
        eye = np.asarray(frame.camera.eye) + k * np.array([0.02, 0.004, -0.013])
        moved = replace(frame, camera=replace(frame.camera, eye=eye))
        a, _ = culled.render(moved)
        a = a.copy()
        b, _ = whole.render(moved)
        assert np.array_equal(a, b), k


@pytest.mark.parametrize("path", ["kernel", "numpy"])
def test_no_coverage_culling_with_msaa(make_renderer, monkeypatch, path):
    """MSAA samples lie off the pixel centre: only the transparent pass's facing split (back
    faces then front faces in one draw) runs on the CPU then (numpy's: the compiled kernel
    does coverage only)."""
    if path == "numpy":
        monkeypatch.setattr(cullkernel, "_functions", lambda: None)
    calls = []
    decide, compiled = triangles.decide, cullkernel.covered

    def recorded(data, p, window, faces, toward):
        calls.append((faces, p is not None))
        return decide(data, p, window, faces, toward)

    def covered(*a):
        calls.append("compiled coverage")
        return compiled(*a)

    monkeypatch.setattr(triangles, "decide", recorded)
    monkeypatch.setattr(cullkernel, "covered", covered)
    make_renderer(samples=4).render(scenes.frame_of(scenes.showcase_like(size=(64, 36))))
    assert calls and set(calls) == {("back_then_front", False)}


def test_closed_meshes():
    frame = scenes.frame_of(scenes.showcase_like())
    closed = {it.name: topology.closed(it.mesh) for it in frame.items}
    assert closed == {"floor": False, "crate": True, "ball": True, "glass": True,
                      "mirror": False}
    cube = frame.items[1].mesh
    flipped = type(cube)("test:inside-out", cube.positions.reshape(-1, 3, 3)[:, ::-1]
                         .reshape(-1, 3), cube.normals)
    assert not topology.closed(flipped)  # inward winding: culling by facing would be wrong
    open_box = type(cube)("test:open", cube.positions[6:], cube.normals[6:])
    assert not topology.closed(open_box)


def test_free_parts_kept_by_identity_follow_changed_values(gl_ctx):
    """The painter keeps a draw's view-free part by its items' identities and its arrays'
    values: an array changed in place, or other items equal in value, give the part a fresh
    computation gives."""
    from planefx.passes import drawplan
    from planefx.passes.lit import ScenePainter

    frame = scenes.frame_of(scenes.showcase_like(size=(48, 27)))
    items = list(frame.items[1:3])
    world = np.stack([it.world_from_local for it in items])
    planes = np.tile([0.0, 1.0, 0.0, 0.5], (2, 1, 1))
    painter = ScenePainter(gl_ctx)
    try:
        for step in range(3):
            free, _ = painter._free(items, None, None, (0.0, 0.0, 0.0, 0.5), world, planes)
            fresh = drawplan.free_part(items, None, (0.0, 0.0, 0.0, 0.5), world, planes, None,
                                       painter._buffers.grouping([it.mesh for it in items]))
            assert np.array_equal(free.table[:, 16:], fresh.table[:, 16:])  # (not the view's)
            assert np.array_equal(free.m, fresh.m)
            world[:, :3, 3] += 0.25  # in place: the same array object, other values
            planes[:, :, 3] -= 0.1
            items = [replace(it) for it in items]  # equal in value, other objects
    finally:
        painter.release()


def test_an_unculled_plan_of_a_new_view_is_a_fresh_one(gl_ctx):
    """A draw the CPU does not cull keeps its calls from its last plan (only the rows are
    the new view's): each view's plan is the one a fresh painter makes."""
    from planefx.passes.base import View
    from planefx.passes.lit import ScenePainter

    frame = scenes.frame_of(scenes.showcase_like(size=(48, 27)))
    items = [it for it in frame.items if not it.transparent][:3]
    kept = ScenePainter(gl_ctx)
    try:
        for k in range(3):
            eye = np.asarray(frame.camera.eye) + k * np.array([0.3, 0.1, -0.2])
            view = View.of_frame(replace(frame, camera=replace(frame.camera, eye=eye)))
            fresh = ScenePainter(gl_ctx)
            try:
                plans = []
                for painter in (kept, fresh):
                    free, _ = painter._free(items, None, None, None, None, None)
                    plans.append(painter._plan_batch(view, None, "all", None, False, free))
                assert plans[0] == plans[1]
            finally:
                fresh.release()
    finally:
        kept.release()


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 4), st.tuples(*[st.floats(-4, 4)] * 3), st.floats(0.0, 2.0),
       st.booleans())
def test_encloses_is_the_grown_world_box(index, point, radius, on_face):
    """topology.encloses: the point within the item's world box grown by the radius and
    1e-6 of its diagonal (its faces included)."""
    item = _SHOWCASE.items[index]
    lo, hi = item.bounds
    p = np.array(point)
    if on_face:  # on a face of the grown box exactly
        pad = radius + 1e-6 * float(np.linalg.norm(hi - lo)) + 1e-12
        p[index % 3] = hi[index % 3] + pad
    pad = radius + 1e-6 * np.linalg.norm(hi - lo) + 1e-12
    assert topology.encloses(item, p, radius) == bool(
        np.all((lo - pad <= p) & (p <= hi + pad)))

"""What the passes keep from one frame for the next by what it depends on follows every edit of
it: a projection's shader bytes and near radius (kept per read-only projection), an item's
corners as Python floats and its transparency (kept with the item), a light plan's shadow
corners (kept per receiver, light and casters), the target's clear (kept per background) and
the last frame's main view (kept per frame and camera). One renderer draws a sequence of
edited frames of the benchmark's standard scene; each image is checked against the reference
renderer and is bit-identical to a fresh renderer's."""
from __future__ import annotations

import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from planefx import reference
from planefx.editor.build import build_frame
from planefx.editor.project import parse_project
from pixels import compare

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))
from bench_floor import standard_scene  # noqa: E402

SIZE = (64, 36)


def _frame():
    return build_frame(parse_project(standard_scene(1, SIZE), "standard.json", ROOT), size=SIZE)


def _item(frame, name: str, **changes):
    """``frame`` with item ``name`` replaced by a copy with ``changes``."""
    return replace(frame, items=[replace(it, **changes) if it.name == name else it
                                 for it in frame.items])


def _moved(frame, name: str, by):
    m = next(it for it in frame.items if it.name == name).world_from_local.copy()
    m[:3, 3] += by
    return _item(frame, name, world_from_local=m)


def _edits():
    """(label, frame) in the order one renderer draws them: each changes what one kept value
    depends on."""
    base = _frame()
    cam = base.camera
    wide = replace(base, camera=replace(cam, fov_y_rad=math.radians(60.0)))
    near = replace(wide, camera=replace(wide.camera, near=0.5))
    light = base.lights[0]
    in_place = replace(base)  # the same frame object, its camera replaced in place
    yield "base", base
    yield "field of view", wide
    yield "near plane", near
    yield "field of view back", base
    yield "background", replace(base, background=np.array([0.3, 0.2, 0.1]))
    yield "background back", base
    yield "glass alpha", _item(base, "sphere0", alpha=0.8)
    yield "glass opaque", _item(base, "sphere0", alpha=1.0)
    yield "glass moved", _moved(base, "sphere0", [-0.6, 0.3, 0.4])
    yield "box moved", _moved(base, "box0", [0.8, 0.0, -0.5])
    yield "light moved", replace(base, lights=[replace(
        light, position=light.position + np.array([-2.0, 1.0, 1.5, 0.0]))])
    yield "frame", in_place
    in_place.camera = replace(cam, eye=cam.eye + np.array([0.5, 0.3, -0.4]))
    yield "camera replaced in place", in_place


def test_kept_values_follow_every_edit(make_renderer):
    r = make_renderer()
    for label, frame in _edits():
        image = r.render(frame)[0].copy()
        fresh = make_renderer().render(frame)[0]
        assert np.array_equal(image, fresh), label
        assert compare(image, reference.render(frame)).mismatch_fraction == 0.0, label


@pytest.mark.parametrize("fov_deg", [30.0, 45.0, 70.0])
def test_a_projection_keeps_its_values_by_identity(fov_deg):
    """The camera's projection is one read-only object per field of view, aspect, near and
    far, and a view's shader bytes and near radius are those of its own projection."""
    from planefx.passes import math3d
    from planefx.passes.base import View
    frame = _frame()
    cam = replace(frame.camera, fov_y_rad=math.radians(fov_deg))
    f = replace(frame, camera=cam)
    view = View.of_frame(f)
    assert view.clip_from_view is replace(cam).clip_from_view
    assert view.clip_from_view_bytes == math3d.gl_bytes(cam.clip_from_view)
    assert view.near_radius == math3d.near_corner_distance(cam.clip_from_view)
    writable = cam.clip_from_view.copy()  # not kept: it could change
    other = replace(view, clip_from_view=writable)
    writable[0, 0] *= 2.0
    assert other.clip_from_view_bytes == math3d.gl_bytes(writable)

"""The opaque pass against the reference renderer (SPEC §1), on real pixels."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from planefx import reference
from planefx.editor.build import build_frame
from planefx.editor.project import load_project
from glscenes import box_item, frame_of, quad_item
from planefx.passes.frame import Light
from pixels import compare

PROJECTS = sorted(Path(__file__).resolve().parents[2].joinpath("projects").glob("*.json"))


def opaque_only(frame):
    """The frame with every effect but the opaque pass turned off in its settings (the
    reference honours the same settings: mirrors show their own colour, no shadows, no
    transparent objects)."""
    frame.passes.reflection.enabled = False
    frame.passes.shadow.enabled = False
    frame.passes.transparent.enabled = False
    return frame


@pytest.mark.parametrize("path", PROJECTS, ids=lambda p: p.stem)
def test_bundled_projects_match_reference(make_renderer, path):
    frame = opaque_only(build_frame(load_project(path), size=(192, 108)))
    img, stats = make_renderer().render(frame, disabled=[p for p in frame.passes.plugins])
    c = compare(img, reference.render(frame))
    assert c.compared > 0.5 * 192 * 108, str(c)
    assert c.mismatch_fraction == 0, str(c)


@pytest.mark.parametrize("light", [
    Light(np.array([1.5, 3.0, 2.0, 1.0])),                               # point
    Light(np.array([-1.0, 2.0, 0.5, 0.0]), np.array([1.0, 0.8, 0.6]), 1.3),  # directional
])
def test_point_and_directional_lights(make_renderer, light):
    frame = frame_of([quad_item(size=5), box_item(rotation_deg=(10, 35, 0))], lights=[light])
    img, _ = make_renderer().render(frame)
    c = compare(img, reference.render(frame))
    assert c.mismatch_fraction == 0 and c.compared > 3000, str(c)


def test_back_faces_are_lit_with_the_negated_normal(make_renderer):
    # The quad seen from below: its +Y normal faces away, SPEC shades it with -n.
    below = Light(np.array([0.3, -3.0, 0.2, 1.0]))
    frame = frame_of([quad_item(size=3, color=(0.3, 0.9, 0.5))], eye=(1.5, -3, 2.5),
                     target=(0, 0, 0), lights=[below], ambient=0.1)
    img, _ = make_renderer().render(frame)
    ref = reference.render(frame)
    c = compare(img, ref)
    assert c.mismatch_fraction == 0 and c.compared > 1000, str(c)
    centre = ref.to_uint8()[36, 48].astype(float)
    assert centre[1] > 0.9 * 255 * 0.9 * 0.5  # lit from below, not just ambient


def test_several_lights_and_clamping(make_renderer):
    lights = [Light(np.array([2.0, 4, 2, 1])), Light(np.array([-2.0, 4, 1, 1]), intensity=1.5),
              Light(np.array([0.0, 1, 0, 0]), np.array([0.5, 0.5, 1.0]))]
    frame = frame_of([quad_item(size=5), box_item()], lights=lights)
    img, _ = make_renderer().render(frame)
    ref = reference.render(frame)
    assert (ref.to_uint8() == 255).any()  # clamping is exercised
    c = compare(img, ref)
    assert c.mismatch_fraction == 0, str(c)


_COARSE = {  # coarse tessellations: interpolating unnormalised corner normals shows most
    "plane": {"primitive": "plane", "size": [1.2, 1.2]},
    "box": {"primitive": "box", "extents": [0.8, 0.8, 0.8]},
    "sphere": {"primitive": "sphere", "radius": 0.5, "subdivisions": 1},
    "cylinder": {"primitive": "cylinder", "radius": 0.4, "height": 1.0, "sections": 8},
    "torus": {"primitive": "torus", "major_radius": 0.45, "minor_radius": 0.18,
              "major_sections": 10, "minor_sections": 6},
    "file": None,  # an icosphere from an OBJ file (trimesh's vertex normals)
}


@pytest.mark.parametrize("mirrored", [False, True], ids=["direct", "in_a_floor_mirror"])
@pytest.mark.parametrize("kind", list(_COARSE))
def test_non_uniform_scale_renormalises_the_normals(make_renderer, tmp_path, kind, mirrored):
    """Scale (3, 0.6, 1): the inverse transpose changes the corner normals' lengths, so they
    must be renormalised per corner before interpolation (SPEC), also through a mirror."""
    import trimesh

    from planefx.editor.build import build_frame
    from planefx.editor.project import parse_project
    from stress.scenes import _obj
    mesh = _COARSE[kind]
    if mesh is None:
        trimesh.creation.icosphere(subdivisions=1, radius=0.5).export(tmp_path / "ball.obj")
        mesh = {"file": "ball.obj"}  # inside the project's folder (tmp_path)
    floor = _obj("floor", {"primitive": "plane", "size": [8, 8]}, (0, -0.4, 0),
                 color=(0.5, 0.5, 0.55), alpha=0.4 if mirrored else 1.0, mirror=mirrored)
    doc = {"format": "planefx-project", "version": 1,
           "camera": {"eye": [0, 2.2, 3.6], "target": [0, 0.2 if mirrored else 0.4, 0],
                      "size": [128, 96]},
           "background": [0.1, 0.1, 0.12], "ambient": 0.15,
           "lights": [{"position": [2, 4, 3, 1], "intensity": 0.8},
                      {"position": [-1, 0.5, 1, 0], "intensity": 0.4}],
           "objects": [floor, _obj(kind, mesh, (0, 0.5, 0), (25, 40, 10), (3, 0.6, 1),
                                   color=(0.9, 0.7, 0.3))]}
    frame = build_frame(parse_project(doc, "stress.json", tmp_path))
    img, _ = make_renderer().render(frame)
    ref = reference.render(frame)
    c = compare(img, ref)
    assert c.compared > 5000 and c.mismatch_fraction == 0, str(c)
    if kind != "plane":  # the object really is curved or faceted in view, not a sliver
        assert (ref.item == 1).sum() > 800


def test_items_kept_by_identity_follow_a_changed_item_list():
    """The pass keeps which items it draws (and which are closed) by the identity of the
    frame's items: an item replaced in the very same list, an item excluded or resolved in
    the view, each give what a fresh pass gives."""
    from dataclasses import replace

    from planefx.passes.base import View
    from planefx.passes.opaque import OpaquePass
    from stress import scenes

    frame = scenes.frame_of(scenes.showcase_like(size=(48, 27)))
    frame = replace(frame, items=list(frame.items))
    view = View.of_frame(frame)
    kept = OpaquePass()

    def same(view, done=frozenset()):
        got = kept._opaque(frame, view, set(done))
        fresh = OpaquePass()._opaque(frame, view, set(done))
        assert [it.name for it in got[0]] == [it.name for it in fresh[0]]
        assert [a is b for a, b in zip(got[0], fresh[0])] == [True] * len(fresh[0])
        assert got[1] == fresh[1]

    same(view)
    k = next(i for i, it in enumerate(frame.items) if not it.transparent and not it.mirror)
    frame.items[k] = replace(frame.items[k], alpha=0.5)  # now transparent: not drawn here
    same(view)
    same(view.derived(exclude=frozenset({frame.items[0].name})))
    same(view, {frame.items[0].name})

"""Every editor action without a window: edits, undo/redo, plane <-> transform round trips,
camera navigation, pass settings, files and the unsaved-changes guard."""
from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from planefx.editor import actions as A
from planefx.editor.build import build_frame, build_item
from planefx.editor.project import load_project, project_to_json
from planefx.editor.state import AppState, RecentFiles, Selection
from planefx.passes import math3d

ROOT = Path(__file__).resolve().parents[2]
SHOWCASE = ROOT / "projects" / "showcase.json"


@pytest.fixture
def state(tmp_path) -> AppState:
    s = AppState(project=load_project(SHOWCASE), recent=RecentFiles(path=tmp_path / "recent.json"))
    return s


def finite(lo=-50.0, hi=50.0):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


vec3 = st.tuples(finite(), finite(), finite())
unit3 = vec3.filter(lambda v: np.linalg.norm(v) > 1e-3)


# --- edits and undo ---------------------------------------------------------------------------

def test_set_alpha_is_undoable_and_validated(state):
    assert A.set_alpha(state, "glass", 0.8)
    assert state.project.object("glass").material.alpha == 0.8 and state.dirty
    assert A.undo(state)
    assert state.project.object("glass").material.alpha == 0.4 and not state.dirty
    assert A.redo(state)
    assert state.project.object("glass").material.alpha == 0.8
    assert not A.redo(state)
    with pytest.raises(ValueError, match=r"alpha must be in \[0, 1\], got 1.5"):
        A.set_alpha(state, "glass", 1.5)
    with pytest.raises(TypeError, match=r'alpha must be a number, got a string \("x"\)'):
        A.set_alpha(state, "glass", "x")
    with pytest.raises(ValueError, match="no object named 'nope'"):
        A.set_alpha(state, "nope", 0.5)
    assert state.project.object("glass").material.alpha == 0.8


def test_the_light_model_switch_is_undoable_and_reaches_the_frame(state):
    assert state.project.light_model == "seed"
    assert A.set_scene(state, "light_model", "physical")
    assert state.project.light_model == "physical" and state.dirty
    assert build_frame(state.project).physical
    assert project_to_json(state.project)["light_model"] == "physical"
    assert A.undo(state)
    assert state.project.light_model == "seed" and not build_frame(state.project).physical
    with pytest.raises(ValueError, match="light_model must be one of 'seed', 'physical'"):
        A.set_scene(state, "light_model", "cycles")


def test_a_slider_drag_is_one_undo_step_and_a_no_op_records_nothing(state):
    A.begin_gesture(state)  # the mouse went down on the slider
    for a in (0.5, 0.6, 0.7):
        A.set_alpha(state, "glass", a)
    assert len(state.history.undo) == 1
    A.seal(state)  # ... and up
    A.set_alpha(state, "glass", 0.1)
    assert len(state.history.undo) == 2
    assert not A.set_alpha(state, "glass", 0.1)
    assert len(state.history.undo) == 2
    A.undo(state)
    assert state.project.object("glass").material.alpha == 0.7
    A.undo(state)
    assert state.project.object("glass").material.alpha == 0.4
    assert not A.undo(state)


def test_values_typed_one_after_the_other_undo_one_at_a_time(state):
    """Type 0.6 + Enter, then 0.8 + Enter: Ctrl+Z gives 0.6 back, not the original 0.4."""
    A.set_alpha(state, "glass", 0.6)
    A.set_alpha(state, "glass", 0.8)
    A.undo(state)
    assert state.project.object("glass").material.alpha == 0.6
    A.undo(state)
    assert state.project.object("glass").material.alpha == 0.4
    # a drag, then two typed values: three steps
    A.begin_gesture(state)
    for x in (1.1, 1.2, 1.3):
        A.set_translation(state, "ball", (x, 0.6, 1.2))
    A.seal(state)
    A.set_translation(state, "ball", (2.0, 0.6, 1.2))
    A.set_translation(state, "ball", (3.0, 0.6, 1.2))
    assert [s.label for s in state.history.undo] == ["move ball"] * 3
    A.undo(state)
    assert state.project.object("ball").transform.translation == (2.0, 0.6, 1.2)
    A.undo(state)
    A.undo(state)
    assert state.project == load_project(SHOWCASE)


def test_every_edit_says_what_it_did_on_the_status_line(state):
    A.add_primitive(state, "box")
    assert state.status == "add box"
    A.delete_selected(state)
    assert state.status == "delete box"
    A.set_mirror_plane(state, "mirror", point=(0, 1.5, -2.5))
    assert state.status == "plane of mirror"
    A.set_pass_enabled(state, "reflection", False)
    assert state.status == "disable reflection"
    A.set_setting(state, "transparent", "peel_layers", 4)
    assert state.status == "Transparent: peel layers 4"
    A.set_setting(state, "shadow", "stitching_offset.enabled", False)
    assert state.status == "Shadow: stitching offset off"
    A.set_setting(state, "shadow", "alpha", 0.3)
    assert state.status == "Shadow: alpha 0.3" and state.history.undo_label == "Shadow: alpha"
    A.set_setting(state, "transparent", "sort", "depth_peel")
    assert state.status == "Transparent: sort depth peel"
    A.set_light_size(state, "key", radius=0.25)
    assert state.status == "key: radius 0.25" and state.history.undo_label == "radius of key"


def test_a_refused_field_value_is_kept_as_that_field_s_error(state):
    """What the inspector does with a typed value: no exception, the reason by the field."""
    assert not A.edit_field(state, "insp:scale", lambda: A.set_scale(state, "ball", (0, 1, 1)))
    assert state.field_errors == {"insp:scale": "scale[0] must be > 0, got 0"}
    assert state.project.object("ball").transform.scale == (1.0, 1.0, 1.0)
    assert A.edit_field(state, "insp:scale",
                        lambda: A.set_scale(state, "ball", (0.05, 1, 1)))
    assert state.field_errors == {} and len(state.history.undo) == 1
    A.edit_field(state, "insp:scale", lambda: A.set_scale(state, "ball", (0, 1, 1)))
    A.select(state, "object", "crate")
    assert state.field_errors == {}  # another object: its fields start clean


def test_transform_color_and_mesh_edits(state):
    A.set_translation(state, "crate", (1, 2, 3))
    A.set_rotation(state, "crate", (10, 20, 30))
    A.set_scale(state, "crate", (1, 2, 0.5))
    A.set_color(state, "crate", (0.1, 0.2, 0.3))
    A.set_mesh_param(state, "ball", "radius", 0.9)
    A.set_mesh_param(state, "ball", "subdivisions", 3)
    o = state.project.object("crate")
    assert o.transform.translation == (1, 2, 3) and o.transform.rotation_deg == (10, 20, 30)
    assert o.transform.scale == (1, 2, 0.5) and o.material.color == (0.1, 0.2, 0.3)
    assert state.project.object("ball").mesh.params["radius"] == 0.9
    with pytest.raises(ValueError, match=r"scale\[1\] must be > 0, got 0"):
        A.set_scale(state, "crate", (1, 0, 1))
    with pytest.raises(ValueError, match=r"color\[0\] must be in \[0, 1\], got 2"):
        A.set_color(state, "crate", (2, 0, 0))
    with pytest.raises(ValueError, match=r"translation\[1\] must be a finite number, got NaN"):
        A.set_translation(state, "crate", (1, float("nan"), 0))
    with pytest.raises(ValueError, match="minor_radius must be < major_radius"):
        A.set_mesh_param(state, "ring", "minor_radius", 0.6)
    with pytest.raises(ValueError, match="has no mesh parameter 'radius'"):
        A.set_mesh_param(state, "crate", "radius", 1.0)
    for _ in range(6):
        A.undo(state)
    assert state.project == load_project(SHOWCASE)


def test_rename_keeps_names_unique_and_the_selection(state):
    A.select(state, "object", "crate")
    assert A.rename(state, "crate", "  box  ")
    assert state.selection == Selection("object", "box")
    with pytest.raises(ValueError, match="the name 'glass' is already taken"):
        A.rename(state, "box", "glass")
    with pytest.raises(ValueError, match="the name 'key' is already taken"):
        A.rename(state, "box", "key")  # lights and objects share one namespace
    with pytest.raises(ValueError, match="must be a non-empty string"):
        A.rename(state, "box", "   ")
    A.rename(state, "key", "sun")
    assert [li.name for li in state.project.lights] == ["sun"]
    A.undo(state)
    A.undo(state)
    assert state.project.object("crate") and state.selection == Selection("object", "crate")


def _overlapping(state, name) -> list[str]:
    """The objects whose world boxes overlap ``name``'s (touching is no overlap)."""
    items = {it.name: it for it in build_frame(state.project, (16, 16)).items}
    a = items.pop(name)
    return [n for n, it in items.items()
            if np.all(a.bounds[0] < it.bounds[1] - 1e-9) and np.all(it.bounds[0] < a.bounds[1] - 1e-9)]


def test_new_objects_stand_on_the_floor_apart_from_the_others(state):
    floor = state.project.object("floor")
    top = build_item(floor, state.project.base_dir).bounds[1][1]
    names = [A.add_primitive(state, p) for p in ("box", "sphere", "box", "cylinder", "torus")]
    assert names[:3] == ["box", "sphere", "box.001"]
    for n in names:
        item = build_item(state.project.object(n), state.project.base_dir)
        assert item.bounds[0][1] == pytest.approx(top, abs=1e-9), n
        assert _overlapping(state, n) == [], n
    target = state.view.camera.target  # the first one as near the view's target as is free
    first = build_item(state.project.object("box"), state.project.base_dir)
    assert np.linalg.norm(((first.bounds[0] + first.bounds[1]) / 2 - target)[[0, 2]]) < 3.0


def test_add_duplicate_delete_and_undo(state):
    name = A.add_primitive(state, "torus")
    assert name == "torus" and state.selection == Selection("object", "torus")
    assert A.add_primitive(state, "torus") == "torus.001"
    dup = A.duplicate(state, "object", "glass")
    assert dup == "glass.001"
    g, d = state.project.object("glass"), state.project.object(dup)
    assert d.material == g.material and d.mesh == g.mesh
    assert d.transform.translation == (g.transform.translation[0] + 0.5,
                                       *g.transform.translation[1:])
    assert A.duplicate(state, "object", dup) == "glass.002"
    A.select(state, "object", "glass")
    A.delete_selected(state)
    assert "glass" not in [o.name for o in state.project.objects]
    assert state.selection == Selection()
    light = A.add_light(state, directional=True)
    assert state.project.lights[-1].directional and state.selection.name == light
    A.duplicate_selected(state)
    assert len(state.project.lights) == 3
    A.delete(state, "light", light)
    with pytest.raises(ValueError, match="cannot delete the camera"):
        A.delete(state, "camera", None)
    with pytest.raises(ValueError, match="unknown primitive 'cone'"):
        A.add_primitive(state, "cone")
    while A.undo(state):
        pass
    assert state.project == load_project(SHOWCASE) and not state.dirty


def test_import_mesh_from_a_file(state, tmp_path):
    import trimesh
    mesh_file = tmp_path / "meshes" / "wedge.obj"
    mesh_file.parent.mkdir()
    trimesh.creation.box(extents=(1, 2, 3)).export(mesh_file)
    state.project.path = tmp_path / "scene.json"  # a saved project: stored relative
    name = A.import_mesh(state, mesh_file)
    obj = state.project.object(name)
    assert name == "wedge" and obj.mesh.file == "meshes/wedge.obj"
    frame = build_frame(state.project, (32, 24))
    item = next(it for it in frame.items if it.name == "wedge")
    assert np.allclose(item.bounds[1] - item.bounds[0], (1, 2, 3))
    with pytest.raises(ValueError, match="cannot read"):
        A.import_mesh(state, tmp_path / "missing.obj")
    bad = tmp_path / "bad.obj"
    bad.write_text("this is not a mesh\n")
    with pytest.raises(ValueError, match="bad.obj"):
        A.import_mesh(state, bad)


def test_mirror_and_receiver_flags_need_a_planar_mesh(state):
    with pytest.raises(ValueError, match="'crate' cannot be a mirror: its mesh is not planar"):
        A.set_flag(state, "crate", "mirror", True)
    assert A.set_flag(state, "floor", "mirror", True)  # a polished floor: both
    assert A.set_flag(state, "crate", "casts_shadow", False)
    assert not A.set_flag(state, "ball", "casts_shadow", True)  # already the default
    with pytest.raises(ValueError, match="unknown flag 'shiny'"):
        A.set_flag(state, "crate", "shiny", True)


# --- planes -----------------------------------------------------------------------------------

def _frame_plane(state, name):
    item = next(it for it in build_frame(state.project, (32, 24)).items if it.name == name)
    return item.plane.normal, item.plane.d


def test_the_mirror_plane_is_p_and_v_of_the_transform(state):
    p, v = A.mirror_plane(state, "mirror")
    assert np.allclose(p, (0, 1.5, -3)) and np.allclose(v, (0, 0, 1))
    n, d = _frame_plane(state, "mirror")  # what the renderer uses
    assert np.allclose(n, v) and math.isclose(d, -float(v @ p), abs_tol=1e-12)
    A.set_translation(state, "mirror", (1, 2, -4))  # editing the object moves the plane
    p, v = A.mirror_plane(state, "mirror")
    assert np.allclose(p, (1, 2, -4)) and np.allclose(v, (0, 0, 1))


@settings(max_examples=60, deadline=None)
@given(point=vec3, normal=unit3)
@example(point=(0.0, 1.0, 0.0), normal=(0.0, 0.0, -1.0))  # a half turn
@example(point=(0.0, 0.0, 0.0), normal=(1.0, 0.0, 0.0))   # gimbal-lock rotation
@example(point=(0.0, 0.0, 0.0), normal=(20.0, 1e-06, 0.0))  # next to it
@example(point=(0.0, 14.0, 0.0), normal=(16.0, 1.192092896e-07, 0.0))  # and far from the origin
def test_setting_the_mirror_plane_moves_the_object_onto_it(point, normal):
    state = AppState(project=load_project(SHOWCASE))
    A.set_scale(state, "mirror", (1.5, 1.0, 0.5))  # non-uniform scale must not matter
    A.set_mirror_plane(state, "mirror", point=point, normal=normal)
    p, v = A.mirror_plane(state, "mirror")
    want = np.asarray(normal) / np.linalg.norm(normal)
    # 1e-7: near gimbal lock Euler angles in degrees carry ~1e-9 of the normal, no more
    assert np.allclose(p, point, atol=1e-7) and np.allclose(v, want, atol=1e-7)
    n, d = _frame_plane(state, "mirror")
    # d = -n·p: the normal's error times |p|
    tol = 1e-7 * max(1.0, float(np.linalg.norm(p)))
    assert np.allclose(n, want, atol=1e-7) and math.isclose(d, -want @ p, abs_tol=tol)
    A.undo(state)
    assert np.allclose(A.mirror_plane(state, "mirror")[0], (0, 1.5, -3))


@settings(max_examples=60, deadline=None)
@given(normal=unit3, d=finite(-20, 20))
def test_setting_the_receiver_plane_round_trips(normal, d):
    state = AppState(project=load_project(SHOWCASE))
    A.set_receiver_plane(state, "floor", normal=normal, d=d)
    n, got_d = A.receiver_plane(state, "floor")
    want = np.asarray(normal) / np.linalg.norm(normal)
    assert np.allclose(n, want, atol=1e-7) and math.isclose(got_d, d, abs_tol=1e-7)
    fn, fd = _frame_plane(state, "floor")
    assert np.allclose(fn, want, atol=1e-7) and math.isclose(fd, d, abs_tol=1e-7)


def test_receiver_plane_d_slides_the_object_and_the_object_moves_the_plane(state):
    A.set_receiver_plane(state, "floor", d=-0.5)  # the plane y = 0.5
    assert np.allclose(state.project.object("floor").transform.translation, (0, 0.5, 0))
    A.set_translation(state, "floor", (3, 2, 1))
    n, d = A.receiver_plane(state, "floor")
    assert np.allclose(n, (0, 1, 0)) and math.isclose(d, -2.0)
    with pytest.raises(ValueError, match="plane normal must not be zero"):
        A.set_receiver_plane(state, "floor", normal=(0, 0, 0))
    with pytest.raises(ValueError, match="'glass' is not a shadow receiver"):
        A.set_receiver_plane(state, "glass", d=1.0)
    with pytest.raises(ValueError, match="'floor' is not a mirror"):
        A.set_mirror_plane(state, "floor", point=(0, 0, 0))


@settings(max_examples=200, deadline=None)
@given(a=unit3, b=unit3)
@example(a=(0.0, 0.0, 1.0), b=(0.0, 1e-05, -8.0))  # nearly opposite
@example(a=(0.0, 0.0, 1.0), b=(0.0, 0.0, -1.0))
def test_rotation_between_is_a_rotation_taking_a_to_b(a, b):
    a = np.asarray(a) / np.linalg.norm(a)
    b = np.asarray(b) / np.linalg.norm(b)
    q = A.rotation_between(a, b)
    assert np.allclose(q @ a, b, atol=1e-12)
    assert np.allclose(q @ q.T, np.eye(3), atol=1e-12) and np.isclose(np.linalg.det(q), 1.0)
    if a @ b >= 0:  # the smallest: the axis is perpendicular to both
        assert np.allclose(q @ np.cross(a, b), np.cross(a, b), atol=1e-12)


@settings(max_examples=100, deadline=None)
@given(rx=finite(-180, 180), ry=finite(-89.9, 89.9), rz=finite(-180, 180))
@example(rx=30.0, ry=90.0, rz=10.0)
@example(rx=0.0, ry=-90.0, rz=0.0)
def test_euler_angles_round_trip_through_the_matrix(rx, ry, rz):
    def rot(a, b, c):
        return (math3d.rotation_z(math.radians(c)) @ math3d.rotation_y(math.radians(b))
                @ math3d.rotation_x(math.radians(a)))[:3, :3]
    r = rot(rx, ry, rz)
    assert np.allclose(rot(*A.euler_xyz_deg(r)), r, atol=1e-9)


# --- lights, scene, camera ------------------------------------------------------------------

def test_light_edits(state):
    A.set_light_position(state, "key", (1, 2, 3))
    assert state.project.lights[0].position == (1, 2, 3, 1.0)
    A.set_light_directional(state, "key", True)
    assert state.project.lights[0].position == (1, 2, 3, 0.0)
    with pytest.raises(ValueError, match="non-zero direction"):
        A.set_light_position(state, "key", (0, 0, 0))
    A.set_light_color(state, "key", (1, 0.5, 0))
    A.set_light_intensity(state, "key", 2.5)
    with pytest.raises(ValueError, match="intensity must be >= 0, got -1"):
        A.set_light_intensity(state, "key", -1)
    with pytest.raises(ValueError, match="no light named 'sun'"):
        A.set_light_color(state, "sun", (1, 1, 1))
    A.set_background(state, (0.2, 0.2, 0.2))
    A.set_ambient(state, 0.4)
    li = state.project.lights[0]
    assert (li.color, li.intensity, state.project.ambient) == ((1, 0.5, 0), 2.5, 0.4)
    while A.undo(state):
        pass
    assert state.project == load_project(SHOWCASE)


def test_light_size_edits_make_area_lights(state, tmp_path):
    """Radius, angle and samples (SPEC "Soft shadows"), checked as the loader checks them; a
    drag is one undo step; they reach the frame and the saved file; switching a light's kind
    drops the size of the other kind."""
    A.begin_gesture(state)  # a drag of the radius field
    for r in (0.2, 0.35, 0.5):
        A.set_light_size(state, "key", radius=r)
    A.seal(state)
    A.set_light_size(state, "key", samples=8)
    li = state.project.lights[0]
    assert (li.radius, li.samples, li.area) == (0.5, 8, True)
    light = build_frame(state.project).lights[0]
    assert (light.radius, light.samples, light.area) == (0.5, 8, True)
    assert not A.set_light_size(state, "key", radius=0.5)  # no change, nothing recorded
    for kw, match in (({"radius": -1}, "radius must be >= 0, got -1"),
                      ({"samples": 65}, "samples must be <= 64, got 65"),
                      ({"samples": 2.5}, "samples must be an integer, got 2.5"),
                      ({"angle_deg": 2}, "a point light has a radius, not an angle_deg")):
        with pytest.raises(ValueError, match=match):
            A.set_light_size(state, "key", **kw)
    A.save_as(state, tmp_path / "soft.json")
    saved = json.loads((tmp_path / "soft.json").read_text())["lights"][0]
    assert (saved["radius"], saved["samples"]) == (0.5, 8) and "angle_deg" not in saved
    A.set_light_directional(state, "key", True)
    assert (li.radius, li.directional) == (0.0, True)
    A.set_light_size(state, "key", angle_deg=3)
    assert build_frame(state.project).lights[0].angle_rad == pytest.approx(math.radians(3))
    with pytest.raises(ValueError, match=r"angle_deg must be in \[0, 10\], got 12"):
        A.set_light_size(state, "key", angle_deg=12)
    with pytest.raises(ValueError, match="a directional light has an angle_deg, not a radius"):
        A.set_light_size(state, "key", radius=1)
    labels = []
    while A.undo(state):
        labels.append(state.history.redo_label)
    assert labels[:3] == ["angle of key", "directional key", "samples of key"]
    assert labels[3] == "radius of key" and len(labels) == 4
    assert state.project == load_project(SHOWCASE)


def test_orbit_keeps_target_and_distance_and_never_edits_the_project(state):
    cam0 = copy.deepcopy(state.view.camera)
    assert cam0 == state.project.camera  # the view starts where the project's camera is
    dist0 = np.linalg.norm(np.subtract(cam0.eye, cam0.target))
    A.begin_gesture(state)
    for _ in range(10):
        A.orbit(state, 12, -3)
    cam = state.view.camera
    assert cam.target == cam0.target
    assert math.isclose(np.linalg.norm(np.subtract(cam.eye, cam.target)), dist0, rel_tol=1e-10)
    # dragging right moves the eye towards the camera's left
    right = np.cross(np.subtract(cam0.target, cam0.eye), cam0.up)
    assert np.subtract(cam.eye, cam0.eye) @ right < 0
    assert not state.history.undo and not state.dirty and state.project.camera == cam0
    for _ in range(1000):  # elevation is clamped short of the pole
        A.orbit(state, 0, 50)
    off = np.subtract(state.view.camera.eye, state.view.camera.target)
    assert off[1] / np.linalg.norm(off) < math.sin(math.radians(89.5))


def test_pan_zoom_and_frame_move_the_view_only(state):
    cam0 = copy.deepcopy(state.view.camera)
    A.pan(state, 40, 10)
    cam = state.view.camera
    moved = np.subtract(cam.target, cam0.target)
    assert np.allclose(np.subtract(cam.eye, cam0.eye), moved) and np.linalg.norm(moved) > 0
    A.seal(state)
    d0 = np.linalg.norm(np.subtract(cam.eye, cam.target))
    A.zoom(state, 2)
    cam = state.view.camera
    assert math.isclose(np.linalg.norm(np.subtract(cam.eye, cam.target)), d0 * 0.88 ** 2)
    A.frame_scene(state)
    frame = build_frame(state.project, (32, 24))
    lo = np.min([it.bounds[0] for it in frame.items], axis=0)
    hi = np.max([it.bounds[1] for it in frame.items], axis=0)
    assert np.allclose(state.view.camera.target, (lo + hi) / 2)
    assert not state.history.undo and not state.dirty and state.project.camera == cam0
    with pytest.raises(ValueError, match=r"camera.far must be > camera.near \(200\)"):
        A.set_camera(state, near=200.0)
    with pytest.raises(ValueError, match="parallel to the view direction"):
        A.set_camera(state, up=np.subtract(cam.target, cam.eye))
    A.set_camera(state, fov_y_deg=60.0)
    assert state.project.camera.fov_y_deg == 60.0


def test_numpad_views_camera_view_and_set_camera_to_view(state):
    cam0 = copy.deepcopy(state.project.camera)
    dist = np.linalg.norm(np.subtract(cam0.eye, cam0.target))
    for name, direction in (("front", (0, 0, 1)), ("right", (1, 0, 0)), ("top", (0, 1, 0))):
        A.set_view(state, name)
        v = state.view.camera
        assert np.allclose(np.subtract(v.eye, v.target), np.multiply(direction, dist))
        assert A.viewport_camera(state, (64, 48)).view_from_world is not None
    A.orbit(state, 10, 0)  # off the top view: no jump to another side, no NaN
    off = np.subtract(state.view.camera.eye, state.view.camera.target)
    assert np.all(np.isfinite(off)) and off[2] > 0 and off[1] / dist > 0.99
    persp = A.viewport_camera(state, (640, 360))
    A.toggle_ortho(state)
    ortho = A.view_spec(state)
    assert np.isclose(np.linalg.norm(np.subtract(ortho.eye, ortho.target)),
                      dist * A.view.ORTHO_DISTANCE)
    # the same framing in the target's plane; farther and nearer points barely move apart
    cam = A.viewport_camera(state, (640, 360))
    r, up, back, _ = math3d.camera_axes(persp.eye, persp.target, persp.up)
    t = np.asarray(persp.target)
    near_far = [t + r, t + up, t + r + back * dist / 2, t + r - back * dist / 2]
    p0, _ = math3d.project_to_pixels(near_far, persp.clip_from_world, (640, 360))
    p1, _ = math3d.project_to_pixels(near_far, cam.clip_from_world, (640, 360))
    assert np.allclose(p0[:2], p1[:2], atol=0.05)
    assert np.linalg.norm(p1[2] - p1[3]) < 0.02 * np.linalg.norm(p0[2] - p0[3]) + 1.0
    A.toggle_ortho(state)
    A.look_through_camera(state)
    assert A.view_spec(state) == cam0 and state.view.through_camera
    A.look_through_camera(state)
    A.set_view(state, "front")
    assert state.project.camera == cam0 and not state.dirty and not state.history.undo
    assert A.camera_to_view(state)
    assert state.project.camera.eye == state.view.camera.eye and state.dirty
    assert state.view.through_camera and [s.label for s in state.history.undo] == ["camera"]
    A.undo(state)
    assert state.project.camera == cam0 and not state.dirty
    saved = json.loads(json.dumps(project_to_json(state.project)))
    assert "editor" not in saved and saved["camera"]["eye"] == list(cam0.eye)


def test_letterbox_keeps_the_render_aspect():
    assert A.letterbox((1000, 800), (1280, 720)) == ((0, 119), (1000, 562))
    assert A.letterbox((600, 200), (1280, 720)) == ((122, 0), (356, 200))
    assert A.letterbox((640, 360), (1280, 720)) == ((0, 0), (640, 360))


def test_hide_and_reveal(state):
    A.select(state, "object", "ball")
    A.select(state, "object", "glass", add=True)
    assert A.hide_selected(state) == 2 and state.selection == Selection()
    assert {it.name for it in A.viewport_frame(state, (32, 24)).items}.isdisjoint({"ball", "glass"})
    assert not state.dirty and not state.history.undo
    assert A.unhide_all(state) == 2 and set(state.selection.objects) == {"ball", "glass"}
    assert len(A.viewport_frame(state, (32, 24)).items) == len(state.project.objects)


# --- passes -----------------------------------------------------------------------------------

def test_pass_switches_and_effect_settings(state):
    A.set_pass_enabled(state, "reflection", False)
    assert not state.project.passes.reflection.enabled
    A.set_pass_enabled(state, "opaque", False)  # no switch in the file: this session only
    assert state.disabled_passes == {"opaque"} and not A.pass_enabled(state, "opaque")
    A.set_setting(state, "reflection", "stencil_clip", False)
    A.set_setting(state, "shadow", "stencil_clip", False)
    A.set_setting(state, "shadow", "stitching_offset.enabled", False)
    A.set_setting(state, "shadow", "stitching_offset.factor", -2.0)
    A.set_setting(state, "shadow", "stitching_offset.units", -4.0)
    A.set_setting(state, "transparent", "sort", "depth_peel")
    A.set_setting(state, "shadow", "color", (0.1, 0, 0.2))
    A.set_setting(state, "shadow", "alpha", 0.8)
    p = state.project.passes
    assert not p.reflection.stencil_clip and not p.shadow.stencil_clip
    so = p.shadow.stitching_offset
    assert (so.enabled, so.factor, so.units) == (False, -2.0, -4.0)
    assert p.transparent.sort == "depth_peel" and p.shadow.alpha == 0.8
    with pytest.raises(ValueError, match="sort must be one of 'sorted', 'unsorted', 'depth_peel', 'auto'"):
        A.set_setting(state, "transparent", "sort", "random")
    with pytest.raises(ValueError, match="pass 'transparent' has no setting 'stencil_clip'"):
        A.set_setting(state, "transparent", "stencil_clip", True)
    while A.undo(state):
        pass
    assert state.project == load_project(SHOWCASE) and state.disabled_passes == set()


def test_plugin_passes_are_listed_but_off_unless_the_project_names_them(state):
    reg = A.plugin_registry()
    assert "fog" in reg
    frame = A.render_frame(state.project, (32, 24))
    assert frame.passes.plugins["fog"] == {"enabled": False}
    assert not A.pass_enabled(state, "fog")
    A.set_pass_enabled(state, "fog", True)  # the project names it now: its validated settings
    assert state.project.passes.plugins["fog"] == A.settings_class_of("fog")(enabled=True)
    A.set_setting(state, "fog", "density", 0.5)
    A.set_setting(state, "fog", "mode", "linear")
    assert A.pass_settings(state, "fog")["density"] == 0.5
    with pytest.raises(ValueError, match=r"density must be in \[0, inf\]"):
        A.set_setting(state, "fog", "density", -1.0)
    with pytest.raises(ValueError, match="has no setting 'colour'"):
        A.set_setting(state, "fog", "colour", [1, 1, 1])
    data = project_to_json(state.project)["passes"]["fog"]  # every setting, as built-ins'
    assert data == {**A.settings_class_of("fog")().to_json(), "density": 0.5, "mode": "linear"}
    A.undo(state)
    A.undo(state)
    A.undo(state)
    assert "fog" not in state.project.passes.plugins


# --- files ------------------------------------------------------------------------------------

def test_save_and_load_an_edited_scene(state, tmp_path):
    A.set_alpha(state, "glass", 0.65)
    A.set_mirror_plane(state, "mirror", normal=(0.2, 0.1, 1.0))
    A.add_primitive(state, "sphere")
    A.set_setting(state, "shadow", "stitching_offset.enabled", False)
    A.set_pass_enabled(state, "fog", True)
    out = tmp_path / "edited"
    assert A.save_as(state, out)  # ".json" added
    assert state.project.path == tmp_path / "edited.json" and not state.dirty
    loaded = load_project(tmp_path / "edited.json")
    assert loaded == state.project
    assert state.recent.files[0] == (tmp_path / "edited.json").resolve()
    p, v = A.mirror_plane(AppState(project=loaded), "mirror")
    assert np.allclose(v, np.array([0.2, 0.1, 1.0]) / np.linalg.norm([0.2, 0.1, 1.0]))
    A.set_alpha(state, "glass", 0.1)
    assert A.save(state)  # to its own file now
    assert load_project(tmp_path / "edited.json").object("glass").material.alpha == 0.1


def test_save_without_a_file_asks_for_one(state):
    A.new_project(state)
    assert state.project.path is None and [li.name for li in state.project.lights] == ["key"]
    assert not A.save(state) and state.file_dialog.kind == "save_as"
    assert state.file_dialog.name == "scene.json" and state.file_dialog.folder == Path.cwd()


def test_opening_a_bad_file_leaves_everything_and_says_why(state, tmp_path):
    A.set_alpha(state, "glass", 0.9)
    before = copy.deepcopy(state.project)
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "planefx-project", "version": 1, "camera": {"eye": [0, 0, 1], '
                   '"target": [0, 0, 0]}, "objects": [{"name": "a", "mesh": {"primitive": '
                   '"sphere", "radius": -1}}]}')
    assert not A.open_project(state, bad)
    assert state.messages == [f"{bad}: $.objects[0].mesh.radius: must be > 0, got -1"]
    assert state.project == before and len(state.history.undo) == 1
    A.dismiss_message(state)
    (tmp_path / "broken.json").write_text("{nope")
    A.open_project(state, tmp_path / "broken.json")
    assert "line 1 column 2: not valid JSON" in state.messages[0]
    A.open_project(state, tmp_path / "absent.json")
    assert "cannot read" in state.messages[1]
    plug = json.loads(SHOWCASE.read_text())
    plug["passes"]["fog"] = {"enabled": True, "density": "thick"}
    (tmp_path / "plug.json").write_text(json.dumps(plug))
    A.open_project(state, tmp_path / "plug.json")
    assert state.messages[2].startswith(f"{tmp_path / 'plug.json'}: $.passes.fog.density: must be")


def test_a_failed_save_keeps_the_old_file_and_says_why(state, tmp_path):
    A.set_alpha(state, "glass", 0.9)
    blocker = tmp_path / "not_a_dir"
    blocker.write_text("x")
    assert not A.save_as(state, blocker / "scene.json")
    assert "cannot save" in state.messages[0]
    assert state.project.path == SHOWCASE and state.dirty and blocker.read_text() == "x"


def test_the_unsaved_changes_guard(state, tmp_path):
    other = tmp_path / "other.json"
    other.write_text(SHOWCASE.read_text())
    assert A.guarded(state, "open", other)  # nothing unsaved: straight through
    A.set_alpha(state, "glass", 0.2)
    assert not A.guarded(state, "new")
    assert state.prompt is not None and "unsaved changes" in state.prompt.message
    A.answer_prompt(state, "cancel")
    assert state.prompt is None and state.project.object("glass").material.alpha == 0.2
    A.guarded(state, "open", SHOWCASE)
    A.answer_prompt(state, "save")  # saves other.json, then opens the showcase
    assert load_project(other).object("glass").material.alpha == 0.2
    assert state.project.path == SHOWCASE and not state.dirty
    A.set_alpha(state, "glass", 0.3)
    A.guarded(state, "quit")
    A.answer_prompt(state, "discard")
    assert state.quit_requested


def test_saving_from_the_guard_of_an_untitled_project_asks_for_a_name(state, tmp_path):
    A.new_project(state)
    A.add_primitive(state, "box")
    A.guarded(state, "new")
    A.answer_prompt(state, "save")
    assert state.file_dialog.kind == "save_as" and state.after_save == ("new",)
    A.save_as(state, tmp_path / "mine.json")  # the file dialog's answer
    assert state.project.objects == [] and state.project.path is None  # "new" ran after
    assert load_project(tmp_path / "mine.json").objects[0].name == "box"


def test_export_requests_are_checked_and_queued(state, tmp_path):
    req = A.export_png(state, tmp_path / "shot", (320, 200), samples=4)
    assert req.path == tmp_path / "shot.png" and req.size_px == (320, 200)
    assert state.exports == [req]
    with pytest.raises(ValueError, match=r"size must be in \[1, 16384\]"):
        A.export_png(state, tmp_path / "x.png", (0, 10))
    with pytest.raises(ValueError, match="no such directory"):
        A.export_png(state, tmp_path / "missing" / "x.png", (10, 10))


def test_unique_names():
    from planefx.editor.scene import ObjectSpec, Project
    p = Project(objects=[ObjectSpec(name="box"), ObjectSpec(name="box.001")])
    assert A.unique_name(p, "box") == "box.002"
    assert A.unique_name(p, "box.001") == "box.002"
    assert A.unique_name(p, "sphere") == "sphere"

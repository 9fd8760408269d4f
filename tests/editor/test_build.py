"""Project → passes.frame.Frame."""
from __future__ import annotations

import copy
import math
import time
from pathlib import Path

import numpy as np
import pytest

from planefx.passes.limits import Limits
from planefx.editor.build import build_frame, world_from_local
from planefx.editor.project import load_project, parse_project
from planefx.editor.scene import MeshSpec, ObjectSpec, Project, TransformSpec
from planefx.passes import frame as fr
from planefx.passes.builtin import ChainSettings
from planefx.passes.shadow import StitchingOffset
from planefx.passes import math3d

ROOT = Path(__file__).resolve().parents[2]
OPAQUE = ROOT / "projects" / "opaque.json"

SPEC_EXAMPLE = {
    "format": "planefx-project", "version": 1,
    "camera": {"eye": [6, 4, 8], "target": [0, 0.5, 0]},
    "lights": [{"name": "key", "position": [4, 8, 3, 1]}],
    "objects": [
        {"name": "floor", "mesh": {"primitive": "plane", "size": [10, 10]},
         "shadow_receiver": True},
        {"name": "glass", "mesh": {"primitive": "cylinder", "radius": 0.5, "height": 2},
         "transform": {"translation": [0, 1, 0]},
         "material": {"color": [0.2, 0.4, 1.0], "alpha": 0.4}},
        {"name": "mirror", "mesh": {"primitive": "plane", "size": [4, 3]},
         "transform": {"translation": [0, 1.5, -3], "rotation_deg": [90, 0, 0]},
         "material": {"color": [0.7, 0.8, 0.9], "alpha": 0.3}, "mirror": True},
    ],
}


def test_opaque_project_frame():
    p = load_project(OPAQUE)
    f = build_frame(p)
    assert isinstance(f, fr.Frame)
    assert f.camera.size_px == (1280, 720)
    assert f.camera.fov_y_rad == pytest.approx(math.radians(p.camera.fov_y_deg))
    assert [it.name for it in f.items] == ["floor", "box", "sphere", "cylinder", "torus"]
    # opaque only: no mirror, no receiver, nothing transparent
    assert not any(it.mirror or it.receiver or it.transparent for it in f.items)
    assert all(it.casts_shadow for it in f.items) and all(it.plane is None for it in f.items)
    assert {li.directional for li in f.lights} == {True, False} and len(f.lights) == 2
    assert [li.name for li in f.lights] == [li.name for li in p.lights]
    # everything rests on or above the floor and is in front of the camera
    view = f.camera.view_from_world
    for it in f.items:
        lo, hi = it.bounds
        assert lo[1] >= -1e-9
        centre = np.append((lo + hi) / 2, 1.0)
        assert (view @ centre)[2] < -f.camera.near
    # valid matrices for the GL side
    f.camera.clip_from_view


def test_size_override():
    f = build_frame(load_project(OPAQUE), size=(320, 200))
    assert f.camera.size_px == (320, 200)
    with pytest.raises(ValueError):
        build_frame(load_project(OPAQUE), size=(0, 10))


def test_items_transforms_flags_planes():
    p = parse_project(copy.deepcopy(SPEC_EXAMPLE), "scene.json", ".")
    f = build_frame(p)
    floor, glass, mirror = f.items
    assert floor.receiver and not floor.casts_shadow and not floor.mirror
    assert glass.transparent and glass.alpha == pytest.approx(0.4) and glass.casts_shadow
    assert mirror.mirror and not mirror.casts_shadow and not mirror.transparent
    # model = T Rz Ry Rx S from degrees
    expect = math3d.model_matrix((0, 1.5, -3), (math.pi / 2, 0, 0), (1, 1, 1))
    assert np.allclose(mirror.world_from_local, expect)
    # planes in world space: floor y = 0 facing +Y; mirror (plane rotated 90 deg about X) z = -3
    # facing +Z (towards the camera at z = 8)
    assert np.allclose(floor.plane.normal, [0, 1, 0]) and floor.plane.d == pytest.approx(0)
    assert np.allclose(mirror.plane.normal, [0, 0, 1])
    assert mirror.plane.distance([0, 0, -3]) == pytest.approx(0)
    assert np.allclose(mirror.plane.distance(mirror.world_positions), 0, atol=1e-12)
    assert glass.plane is None
    # passes converted, colors as arrays
    assert isinstance(f.passes, ChainSettings)
    assert np.array_equal(f.passes.shadow.color, [0, 0, 0])
    assert f.passes.shadow.stitching_offset.factor == StitchingOffset().factor
    assert isinstance(glass.color, np.ndarray)


def test_plane_follows_scale_and_rotation():
    obj = ObjectSpec(name="m", mesh=MeshSpec.of("plane", size=(2.0, 2.0)),
                     transform=TransformSpec((1, 2, 3), (0, 0, 90), (2, 3, 4)), mirror=True)
    f = build_frame(Project(objects=[obj]))
    it = f.items[0]
    # +Y rotated 90 degrees about Z is -X; the plane passes through the translation
    assert np.allclose(it.plane.normal, [-1, 0, 0])
    assert it.plane.distance([1, 2, 3]) == pytest.approx(0)
    assert np.allclose(it.world_from_local, world_from_local(obj))


def test_frame_does_not_alias_model():
    p = load_project(OPAQUE)
    p.passes.plugins["bloom"] = {"enabled": True, "radius": [1, 2]}
    f = build_frame(p)
    f.passes.plugins["bloom"]["radius"].append(3)
    assert p.passes.plugins["bloom"]["radius"] == [1, 2]


def test_256_objects_fast():
    p = load_project(OPAQUE)
    src = p.objects[1:]
    objs = []
    for i in range(256):
        o = copy.deepcopy(src[i % len(src)])
        o.name = f"o{i}"
        o.transform.translation = (i % 16 - 8.0, 0.5, i // 16 - 8.0)
        objs.append(o)
    p.objects = objs
    many = Limits(scene_triangles=500_000)  # 256 objects of opaque.json: 488,192 triangles
    build_frame(p, limits=many)  # warm the mesh cache
    t = time.perf_counter()
    f = build_frame(p, limits=many)
    elapsed = time.perf_counter() - t
    assert len(f.items) == 256
    assert len({id(it.mesh) for it in f.items}) == len(src)  # meshes shared
    assert elapsed < 0.25, elapsed


def _fields(cam: fr.Camera) -> tuple:
    return (tuple(cam.eye), tuple(cam.target), tuple(cam.up), cam.fov_y_rad, cam.near, cam.far,
            cam.size_px, cam.eye.dtype, cam.target.dtype, cam.up.dtype)


@pytest.mark.parametrize("change", ["eye", "eye and target", "up", "fov", "size"])
def test_a_camera_made_like_the_last_one_equals_one_made_anew(change):
    """``camera_of(spec, size, like=(last spec, last camera))`` shares what the two specs
    share (read-only) and equals a camera made from ``spec`` alone, whatever changed."""
    from dataclasses import replace
    from planefx.editor.build import camera_of
    spec = load_project(ROOT / "projects" / "showcase.json").camera
    last = camera_of(spec, (64, 36))
    moved = replace(spec, eye=tuple(e + 0.5 for e in spec.eye))
    size = (64, 36)
    if change == "eye and target":
        moved = replace(moved, target=tuple(t - 0.25 for t in spec.target))
    elif change == "up":
        moved = replace(moved, up=(0.0, 1.0, 0.25))
    elif change == "fov":
        moved = replace(moved, fov_y_deg=spec.fov_y_deg + 1.0)
    elif change == "size":
        size = (32, 18)
    made = camera_of(moved, size, like=(spec, last))
    assert _fields(made) == _fields(camera_of(moved, size))
    if change in ("eye", "eye and target"):
        assert made.up is last.up and not made.up.flags.writeable
        assert (made.target is last.target) == (change == "eye")
        assert not made.target.flags.writeable and made.eye is not last.eye

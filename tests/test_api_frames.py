"""``planefx.Renderer.render(project)`` keeps the last project's frame and, when only the
camera changed (by value), reuses its items, lights and settings with the new camera: every
render after others equals a fresh renderer's render of the same project, whether the project
is a new object or the same one changed in place."""
from __future__ import annotations

import copy
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import planefx
from planefx.editor.project import load_project
from planefx.fingerprint import Watch

ROOT = Path(__file__).resolve().parents[1]
SIZE = (64, 36)


def _fresh(gl_ctx, project):
    with planefx.Renderer(ctx=gl_ctx) as r:
        return r.render(project, size=SIZE)[0].copy()


def _edits(project):
    """The project, then with the camera moved, the light moved, a caster moved, a caster's
    colour changed, and the camera moved back (each a new object)."""
    cam = project.camera
    moved_cam = replace(project, camera=replace(cam, eye=tuple(e + d for e, d in zip(
        cam.eye, (0.4, 0.2, -0.3)))))
    lit = copy.deepcopy(moved_cam)
    x, y, z, w = lit.lights[0].position
    lit.lights[0].position = (x + 0.5, y, z - 0.5, w)
    cast = copy.deepcopy(lit)
    obj = next(o for o in cast.objects if not (o.mirror or o.shadow_receiver))
    t = obj.transform.translation
    obj.transform.translation = (t[0] + 0.3, t[1], t[2] + 0.2)
    painted = copy.deepcopy(cast)
    next(o for o in painted.objects if o.name == obj.name).material.color = (0.9, 0.1, 0.1)
    back = replace(painted, camera=project.camera)
    return [project, moved_cam, lit, cast, painted, back]


@pytest.mark.parametrize("name", ["showcase", "mirror"])
def test_renders_after_others_equal_fresh_renders(gl_ctx, name):
    projects = _edits(load_project(ROOT / "projects" / f"{name}.json"))
    fresh = [_fresh(gl_ctx, p) for p in projects]
    assert not np.array_equal(fresh[0], fresh[1])  # the camera move shows
    with planefx.Renderer(ctx=gl_ctx) as r:
        for step, k in enumerate((0, 1, 2, 3, 4, 5, 1, 0, 4)):
            items = None if r._last is None else r._last.frame.items
            assert np.array_equal(r.render(projects[k], size=SIZE)[0], fresh[k]), f"project {k}"
            if step in (1, 5, 7):  # only the camera changed: the last frame's very items
                assert r._last.frame.items is items


def test_a_project_changed_in_place_is_seen(gl_ctx):
    project = load_project(ROOT / "projects" / "showcase.json")
    with planefx.Renderer(ctx=gl_ctx) as r:
        r.render(project, size=SIZE)
        project.camera.eye = tuple(e + 0.3 for e in project.camera.eye)
        assert np.array_equal(r.render(project, size=SIZE)[0], _fresh(gl_ctx, project))
        project.objects[-1].material.alpha = 0.5 * project.objects[-1].material.alpha
        assert np.array_equal(r.render(project, size=SIZE)[0], _fresh(gl_ctx, project))
        project.camera.size = (48, 30)
        image, _ = r.render(project)
        assert image.shape == (30, 48, 3)
        with planefx.Renderer(ctx=gl_ctx) as fresh:
            assert np.array_equal(image, fresh.render(project)[0])


def test_a_bad_camera_after_cached_frames_is_refused_as_a_fresh_render_refuses_it(gl_ctx):
    project = load_project(ROOT / "projects" / "showcase.json")
    bad = replace(project, camera=replace(project.camera, fov_y_deg=-5.0))
    with planefx.Renderer(ctx=gl_ctx) as fresh:
        with pytest.raises(planefx.ProjectError) as want:
            fresh.render(bad, size=SIZE)
    with planefx.Renderer(ctx=gl_ctx) as r:
        r.render(project, size=SIZE)
        with pytest.raises(planefx.ProjectError) as got:
            r.render(bad, size=SIZE)
    assert str(got.value) == str(want.value) and "camera" in str(got.value)


def _moved_cameras(cam):
    """Cameras that differ from ``cam`` only in eye or target: bad ones (for the check of a
    moved camera) and good ones of other types (a numpy eye, an integer target); and cameras
    whose other fields hold equal values of other types (checked whole)."""
    return {"eye at the target": dict(eye=tuple(cam.target)),
            "eye not finite": dict(eye=(float("nan"), 1.0, 2.0)),
            "eye of two numbers": dict(eye=(1.0, 2.0)),
            "eye with a string": dict(eye=(1.0, "2", 3.0)),
            "target too far": dict(target=(1e300, 0.0, 0.0)),
            "view along up": dict(eye=tuple(np.add(cam.target, np.multiply(cam.up, 3.0)))),
            "numpy eye": dict(eye=np.add(cam.eye, 0.25)),
            "integer target": dict(target=(0, 1, 0)),
            "up as a list": dict(up=list(cam.up)),
            "up of integers": dict(up=tuple(int(x) for x in cam.up)),
            "up with a bool": dict(up=(0.0, True, 0.0)),
            "size of floats": dict(size=tuple(float(x) for x in cam.size)),
            "size not a pair": dict(size=None)}


@pytest.mark.parametrize("case", list(_moved_cameras(load_project(
    ROOT / "projects" / "showcase.json").camera)))
def test_a_moved_camera_after_cached_frames_is_checked_as_a_fresh_render_checks_it(gl_ctx,
                                                                                   case):
    project = load_project(ROOT / "projects" / "showcase.json")
    moved = replace(project, camera=replace(project.camera,
                                            **_moved_cameras(project.camera)[case]))
    with planefx.Renderer(ctx=gl_ctx) as fresh:
        try:
            want = fresh.render(moved, size=SIZE)[0].copy()
        except planefx.ProjectError as e:
            want = str(e)
    with planefx.Renderer(ctx=gl_ctx) as r:
        r.render(project, size=SIZE)
        r.render(replace(project, camera=replace(project.camera, eye=tuple(
            e + 0.1 for e in project.camera.eye))), size=SIZE)  # a moved camera: cached
        try:
            got = r.render(moved, size=SIZE)[0]
        except planefx.ProjectError as e:
            got = str(e)
    if isinstance(want, str):
        assert got == want and "camera" in got
    else:
        assert not isinstance(got, str) and np.array_equal(got, want)


def _in_place_edits(project):
    """Edits of ``project``'s own objects, lists and settings (none makes a new project)."""
    caster = next(o for o in project.objects if not (o.mirror or o.shadow_receiver))
    glass = next((o for o in project.objects if o.material.alpha < 1.0), caster)
    return {
        "a colour": lambda: setattr(caster.material, "color", (0.9, 0.1, 0.1)),
        "a vector made a list, then an item changed": lambda: (
            setattr(caster.transform, "translation", list(caster.transform.translation)),
            caster.transform.translation.__setitem__(1, caster.transform.translation[1] + 0.3)),
        "a mesh parameter": lambda: caster.mesh.params.__setitem__(
            next(k for k, v in caster.mesh.params.items() if isinstance(v, float)),
            0.7 * next(v for v in caster.mesh.params.values() if isinstance(v, float))),
        "an opacity": lambda: setattr(glass.material, "alpha", 0.5 * glass.material.alpha),
        "the shadow's alpha": lambda: project.passes.shadow.__setitem__("alpha", 0.9),
        "a light moved": lambda: setattr(project.lights[0], "position", tuple(
            x + d for x, d in zip(project.lights[0].position, (0.5, 0.0, -0.5, 0.0)))),
        "an object appended": lambda: project.objects.append(replace(
            copy.deepcopy(caster), name="copy", transform=replace(
                caster.transform, translation=tuple(
                    x + d for x, d in zip(caster.transform.translation, (0.6, 0.0, 0.6)))))),
        "the last object removed": lambda: project.objects.pop(),
        "the ambient": lambda: setattr(project, "ambient", 0.45),
    }


@pytest.mark.parametrize("kept", [False, True], ids=["after a frame built", "after a kept frame"])
def test_a_project_edited_in_place_between_orbit_frames_renders_as_the_reference_says(gl_ctx,
                                                                                      kept):
    """Each edit of the project's parts in place after a frame built anew (compared by its
    pickle) or after an orbit's frame kept (compared by identity: it kept the first one's
    items) shows in the next frame as the reference renderer draws the project now."""
    from planefx import reference
    from planefx.api import load_frame
    from pixels import compare
    project = load_project(ROOT / "projects" / "showcase.json")
    edits = _in_place_edits(project)
    with planefx.Renderer(ctx=gl_ctx) as r:
        r.render(project, size=SIZE)
        for what, edit in edits.items():
            if kept:
                items = r._last.frame.items
                project.camera.eye = tuple(e + 0.05 for e in project.camera.eye)
                r.render(project, size=SIZE)
                assert r._last.frame.items is items  # only the camera moved: the frame kept
                assert isinstance(r._last.seen, Watch)  # from now on compared by identity
            else:  # the last frame was built anew: compared by its pickle
                assert not isinstance(r._last.seen, Watch)
            edit()
            got = r.render(project, size=SIZE)[0].copy()
            assert np.array_equal(got, _fresh(gl_ctx, project)), what
            c = compare(got, reference.render(load_frame(project, SIZE)[1]))
            assert c.mismatch_fraction == 0.0, f"{what}: {c}"


def test_an_array_in_the_project_edited_in_place_between_orbit_frames_is_seen(gl_ctx):
    """A part compared by its pickle, not by identity (a numpy colour): its edit in place
    shows as the reference draws it."""
    from planefx import reference
    from planefx.api import load_frame
    from pixels import compare
    project = load_project(ROOT / "projects" / "showcase.json")
    caster = next(o for o in project.objects if not (o.mirror or o.shadow_receiver))
    caster.material.color = np.array(caster.material.color)
    with planefx.Renderer(ctx=gl_ctx) as r:
        for _ in range(2):
            project.camera.eye = tuple(e + 0.05 for e in project.camera.eye)
            r.render(project, size=SIZE)
        caster.material.color[:] = (0.9, 0.1, 0.1)
        got = r.render(project, size=SIZE)[0].copy()
    assert np.array_equal(got, _fresh(gl_ctx, project))
    assert compare(got, reference.render(load_frame(project, SIZE)[1])).mismatch_fraction == 0


def test_a_camera_list_edited_in_place_between_orbit_frames_is_checked_and_drawn(gl_ctx):
    """A moved camera keeps the project's own numbers only where no one can change them in
    place: an ``up`` given as a list and edited in place after two orbit frames is seen (drawn
    as the reference says), and a bad edit of it is refused as a fresh render refuses it."""
    from planefx import reference
    from planefx.api import load_frame
    from pixels import compare
    project = load_project(ROOT / "projects" / "showcase.json")
    project.camera.up = list(project.camera.up)
    with planefx.Renderer(ctx=gl_ctx) as r:
        for _ in range(2):
            project.camera.eye = tuple(e + 0.05 for e in project.camera.eye)
            r.render(project, size=SIZE)
        project.camera.up[0] = 0.4
        got = r.render(project, size=SIZE)[0].copy()
        assert np.array_equal(got, _fresh(gl_ctx, project))
        assert compare(got, reference.render(load_frame(project, SIZE)[1])).mismatch_fraction == 0
        project.camera.up[:] = [0.0, 0.0, 0.0]
        with pytest.raises(planefx.ProjectError) as got_error:
            r.render(project, size=SIZE)
    with planefx.Renderer(ctx=gl_ctx) as fresh:
        with pytest.raises(planefx.ProjectError) as want:
            fresh.render(project, size=SIZE)
    assert str(got_error.value) == str(want.value) and "up" in str(got_error.value)

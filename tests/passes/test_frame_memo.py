"""What the chain keeps from one frame for the next (passes/memo.py: the painter's plans of
draws, the transparent and shadow passes' plans, the reflection's views) changes no pixel:
frames rendered after other frames, by one renderer, are bit-identical to the same frames
rendered first by a fresh one."""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from planefx.editor.build import build_frame
from planefx.editor.project import load_project
from planefx.passes.memo import Memo

ROOT = Path(__file__).resolve().parents[2]
PROJECTS = sorted(p for p in (ROOT / "projects").glob("*.json") if p.stem != "plugins")


def _variants(frame):
    """The frame, with the camera moved, with its first item that is neither mirror nor
    receiver moved, with its last item's alpha changed, and with the camera and the first
    light moved (what a shadow plan keeps without the view is kept per light)."""
    cam = frame.camera
    moved_cam = replace(frame, camera=replace(cam, eye=cam.eye + np.array([0.4, 0.2, -0.3])))
    i = next(k for k, it in enumerate(frame.items) if not (it.mirror or it.receiver))
    m = frame.items[i].world_from_local.copy()
    m[:3, 3] += [0.25, 0.0, 0.1]
    items = list(frame.items)
    items[i] = replace(items[i], world_from_local=m)
    moved = replace(frame, items=items)
    last = frame.items[-1]
    faded = replace(frame, items=[*frame.items[:-1], replace(last, alpha=0.5 * last.alpha)])
    lit = moved_cam
    if frame.lights:
        light = frame.lights[0]
        shift = np.array([0.3, 0.0, -0.2, 0.0])  # a point moved, a direction turned
        lit = replace(moved_cam, lights=[replace(light, position=light.position + shift),
                                         *frame.lights[1:]])
    return [frame, moved_cam, moved, faded, lit]


@pytest.mark.parametrize("path", PROJECTS, ids=lambda p: p.stem)
@pytest.mark.parametrize("size", [(160, 90), (16, 9)], ids=["160x90", "16x9"])
def test_frames_after_other_frames_are_bit_identical(make_renderer, path, size):
    frames = _variants(build_frame(load_project(path), size=size))
    first = []
    for f in frames:
        image, _ = make_renderer().render(f)
        first.append(image.copy())
    r = make_renderer()
    for k in (0, 1, 0, 2, 0, 3, 3, 1, 4, 1, 0, 2, 4):  # each after others and after itself
        image, _ = r.render(frames[k])
        assert np.array_equal(image, first[k]), f"frame {k}"


def test_a_rebuilt_frame_hits_and_draws_the_same(make_renderer):
    project = load_project(ROOT / "projects" / "showcase.json")
    a, b = build_frame(project, size=(96, 54)), build_frame(project, size=(96, 54))
    assert [x is y for x, y in zip(a.items, b.items)] == [True] * len(a.items)
    r = make_renderer()
    image_a = r.render(a)[0].copy()
    assert np.array_equal(r.render(b)[0], image_a)


def test_memo_keeps_two_generations_and_stays_bounded():
    m = Memo(limit=3)
    m.put("a", 1)
    m.next_frame()
    assert m.get("a") == 1  # from the last generation, now in this one again
    m.next_frame()
    m.next_frame()
    assert m.get("a") is None  # two generations old
    for i in range(10):
        m.put(i, i)
    assert m.get(0) is None and m.get(9) == 9  # a full generation starts the next one
    m = Memo(max_bytes=100)
    m.put("big", 1, nbytes=80)
    m.put("more", 2, nbytes=80)  # over the bytes: a new generation, "big" still in the last
    m.put("again", 3, nbytes=80)
    assert m.get("big") is None and m.get("more") == 2


def test_memo_start_begins_a_generation_per_marker():
    m = Memo()
    first, second = object(), object()
    m.start(first)
    m.put("a", 1)
    m.start(first)  # the same frame: nothing dropped
    m.start(second)
    m.start(object())
    assert m.get("a") is None


def test_changed_states_are_kept_by_value():
    from planefx.passes.glstate import BASELINE, GLState, changed
    a = changed(BASELINE, scissor=(1, 2, 3, 4), cull="back")
    assert a == replace(BASELINE, scissor=(1, 2, 3, 4), cull="back")
    assert changed(GLState(), cull="back", scissor=(1, 2, 3, 4)) is a  # an equal state
    assert changed(BASELINE, scissor=(1, 2, 3, 5)) != a
    # the hash is by value and worked out once
    assert hash(replace(a, cull=None)) == hash(changed(BASELINE, scissor=(1, 2, 3, 4)))


def _orbit(frame, steps: int):
    """``steps`` frames of ``frame`` whose camera eye moves a little each time, never back
    (an editor orbit), with edits on the way: an item recoloured (what a draw keeps across
    views is new), the ambient changed (the lights' rows), a light dimmed."""
    out = []
    i = next(k for k, it in enumerate(frame.items) if not (it.mirror or it.receiver))
    for k in range(steps):
        f = replace(frame, camera=replace(frame.camera, eye=frame.camera.eye
                                          + k * np.array([2e-3, 1e-3, -1.5e-3])))
        if k >= 3:
            items = list(f.items)
            items[i] = replace(items[i], color=np.array([0.9, 0.1, 0.2]))
            f = replace(f, items=items)
        if k >= 4:
            f = replace(f, ambient=0.35)
        if k >= 5 and f.lights:
            f = replace(f, lights=[replace(f.lights[0], intensity=0.5), *f.lights[1:]])
        out.append(f)
    return out


@pytest.mark.parametrize("name", ["showcase", "barbershop", "gallery", "physical", "soft"])
@pytest.mark.parametrize("size", [(16, 9), (96, 54)], ids=["16x9", "96x54"])
def test_an_orbit_renders_as_fresh_renders_do(make_renderer, name, size):
    """What a moving camera's frames keep across views (a draw's model matrices, colours,
    clip planes and grouping; plans without culling by the view matrix alone, so a mirror's
    mark and a receiver's share one; the lights' rows by value; the scene size by the items)
    changes no pixel, and an edit on the way is seen."""
    frames = _orbit(build_frame(load_project(ROOT / "projects" / f"{name}.json"), size=size), 6)
    r = make_renderer()
    for k, f in enumerate(frames):
        got = r.render(f)[0].copy()
        assert np.array_equal(got, make_renderer().render(f)[0]), f"frame {k}"


def test_the_scene_size_follows_the_items_not_the_frame():
    frame = build_frame(load_project(ROOT / "projects" / "showcase.json"), size=(16, 9))
    again = replace(frame, camera=replace(frame.camera, eye=frame.camera.eye + 1.0))
    assert again.scene_size == frame.scene_size
    m = frame.items[1].world_from_local.copy()
    m[:3, 3] += [50.0, 0.0, 0.0]
    moved = replace(frame, items=[frame.items[0], replace(frame.items[1], world_from_local=m),
                                  *frame.items[2:]])
    assert moved.scene_size > frame.scene_size + 40.0

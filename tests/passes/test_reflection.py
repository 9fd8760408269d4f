"""The reflection pass with real GL pixels against the CPU reference (SPEC §3, §5).

Scenes are small project dicts (SPEC project format) built with the editor's loader, so the
meshes are the real primitives. Every pixel claim is checked against ``reference.render``.
"""
from __future__ import annotations

import copy
import json
from dataclasses import replace

import numpy as np
import pytest

from planefx import reference
from planefx.editor.build import build_frame
from planefx.editor.project import load_project, parse_project
from planefx.passes.base import STENCIL_LEVEL_BITS, STENCIL_MIRROR_BIT, Pass, View
from planefx.passes.glstate import BASELINE, GLState, Stencil, read_back
from planefx.passes.opaque import OpaquePass
from planefx.passes.reflection import (REASON_NO_MIRRORS, REASON_OFF_SCREEN, REASON_OPAQUE,
                               ReflectionPass)
from planefx.passes.builtin import builtin_passes
from pixels import TOLERANCE, compare

SIZE = (128, 96)

# A wall mirror on z = -1 (normal +Z) behind a box, a sphere and a card, over a floor.
# "hidden" sits behind the mirror exactly where its reflection would show inside the mirror
# if the clip plane were missing. "back_light" sits between the objects and the mirror, so
# the faces only the mirror shows are lit: the reflection must be lit as the real scene is.
BASE = {
    "format": "planefx-project", "version": 1,
    "camera": {"eye": [1.0, 2.0, 5.0], "target": [0.0, 1.0, 0.0], "size": list(SIZE)},
    "background": [0.1, 0.1, 0.15],
    "ambient": 0.15,
    "lights": [{"name": "key", "position": [2.0, 4.0, 3.0, 1.0], "intensity": 0.8},
               {"name": "back_light", "position": [0.3, 1.2, -0.6, 1.0],
                "color": [1.0, 0.8, 0.6], "intensity": 0.7},
               {"name": "sky", "position": [-1.0, 1.0, 0.5, 0.0], "intensity": 0.3}],
    "objects": [
        {"name": "mirror", "mesh": {"primitive": "plane", "size": [3.0, 2.0]},
         "transform": {"translation": [0.0, 1.0, -1.0], "rotation_deg": [90.0, 0.0, 0.0]},
         "material": {"color": [0.7, 0.8, 0.9], "alpha": 0.3}, "mirror": True},
        {"name": "floor", "mesh": {"primitive": "plane", "size": [6.0, 6.0]},
         "material": {"color": [0.6, 0.6, 0.5]}},
        {"name": "box", "mesh": {"primitive": "box", "extents": [0.5, 0.5, 0.5]},
         "transform": {"translation": [0.5, 1.0, 1.0], "rotation_deg": [0.0, 30.0, 0.0]},
         "material": {"color": [0.9, 0.3, 0.2]}},
        {"name": "sphere", "mesh": {"primitive": "sphere", "radius": 0.4},
         "transform": {"translation": [-0.7, 0.6, 0.0]}, "material": {"color": [0.2, 0.5, 0.9]}},
        {"name": "card", "mesh": {"primitive": "plane", "size": [0.6, 0.6]},
         "transform": {"translation": [0.9, 0.5, -0.3], "rotation_deg": [70.0, 20.0, 0.0]},
         "material": {"color": [0.9, 0.8, 0.2]}},
        {"name": "hidden", "mesh": {"primitive": "box", "extents": [0.6, 0.6, 0.6]},
         "transform": {"translation": [-0.3, 1.5, -2.0]}, "material": {"color": [0.0, 1.0, 0.0]}},
    ],
}


def frame_of(data: dict, size=SIZE):
    return build_frame(parse_project(copy.deepcopy(data), "test.json", "."), size=size)


def edit(data: dict, name: str, **fields) -> dict:
    """A copy of ``data`` with object ``name``'s top-level fields (or material) replaced."""
    out = copy.deepcopy(data)
    for o in out["objects"]:
        if o["name"] == name:
            for k, v in fields.items():
                if k in ("color", "alpha"):
                    o.setdefault("material", {})[k] = v
                else:
                    o[k] = v
    return out


def without(data: dict, name: str) -> dict:
    out = copy.deepcopy(data)
    out["objects"] = [o for o in out["objects"] if o["name"] != name]
    return out


def region_of(ref, frame, name: str) -> np.ndarray:
    """(h, w) bool: pixels whose primary opaque hit is item ``name`` (by the reference)."""
    return ref.item == [it.name for it in frame.items].index(name)


def report(stats, name: str = "reflection"):
    return next(p for p in stats.passes if p.name == name)


def _diff(a, b) -> np.ndarray:
    return np.abs(a.astype(int) - b.astype(int)).max(axis=2)


# --------------------------------------------------------------------------- pixels


def test_mirror_pixels_match_the_reference(make_renderer):
    frame = frame_of(BASE)
    img, stats = make_renderer().render(frame)
    ref = reference.render(frame)
    mirror = region_of(ref, frame, "mirror")
    inside = compare(img, ref, region=mirror)
    assert inside.compared > 800, inside
    assert inside.mismatch_fraction == 0.0, inside
    whole = compare(img, ref)
    assert whole.mismatch_fraction == 0.0, whole
    assert report(stats).ran and report(stats).reason is None
    # the reflection is really there: the mirror differs from its own shaded colour
    plain, _ = make_renderer().render(frame, disabled=["reflection"])
    assert (_diff(img, plain)[mirror & ref.interior_mask()] > 10).mean() > 0.5


def test_object_behind_the_mirror_never_shows(make_renderer):
    frame = frame_of(BASE)
    img, _ = make_renderer().render(frame)
    ref = reference.render(frame)
    mirror = region_of(ref, frame, "mirror")
    assert compare(img, ref, region=mirror).mismatch_fraction == 0.0
    gone, _ = make_renderer().render(frame_of(without(BASE, "hidden")))
    assert _diff(img, gone)[mirror].max() == 0  # not a single mirror pixel changes

    class NoClipPlane(ReflectionPass):
        """The same pass without the mirror's clip plane (nor the culling of what lies behind
        it): proves the check above can fail."""

        @staticmethod
        def mirrored_view(view, mirror, plane, rect=None):
            return replace(ReflectionPass.mirrored_view(view, mirror, plane, rect),
                           clip_plane=None)

        @staticmethod
        def unseen(frame, sub):
            return set()

    passes = builtin_passes()
    passes[1] = NoClipPlane()
    leaky, _ = make_renderer(passes=passes).render(frame)
    def green(im):
        g = im.astype(int)
        return (g[..., 1] > g[..., 0] + 40) & (g[..., 1] > g[..., 2] + 40) & mirror

    assert green(leaky).sum() > 15
    assert not green(img).any()


def test_stencil_clip_off_spills_outside_the_mirror(make_renderer):
    frame = frame_of(BASE)
    ref = reference.render(frame)
    mirror = region_of(ref, frame, "mirror")
    clipped, _ = make_renderer().render(frame)
    data = copy.deepcopy(BASE)
    data["passes"] = {"reflection": {"stencil_clip": False}}
    loose_frame = frame_of(data)
    loose, stats = make_renderer().render(loose_frame)
    assert report(stats).ran
    outside = ~mirror & ref.interior_mask()
    spilled = (_diff(loose, ref.to_uint8()) > TOLERANCE) & outside
    assert compare(clipped, ref, region=outside).mismatch_fraction == 0.0
    assert spilled.sum() > 200, spilled.sum()
    # the spill is the reflected scene drawn over what should be background
    assert (spilled & (ref.item == -1)).sum() > 40
    # inside the mirror nothing changes
    assert compare(loose, ref, region=mirror).mismatch_fraction == 0.0


TWO = {
    "format": "planefx-project", "version": 1,
    "camera": {"eye": [2.5, 2.0, 4.0], "target": [-0.5, 0.8, -0.5], "size": list(SIZE)},
    "background": [0.05, 0.05, 0.08],
    "lights": [{"position": [2.0, 5.0, 2.0, 1.0]}, {"position": [1.0, 0.5, 1.0, 0.0],
                                                     "intensity": 0.3}],
    "objects": [
        {"name": "back", "mesh": {"primitive": "plane", "size": [3.0, 2.0]},
         "transform": {"translation": [0.0, 1.0, -2.0], "rotation_deg": [90.0, 0.0, 0.0]},
         "material": {"color": [0.8, 0.8, 0.9], "alpha": 0.25}, "mirror": True},
        {"name": "side", "mesh": {"primitive": "plane", "size": [3.0, 2.0]},
         "transform": {"translation": [-2.0, 1.0, 0.0], "rotation_deg": [0.0, 0.0, -90.0]},
         "material": {"color": [0.9, 0.8, 0.7], "alpha": 0.4}, "mirror": True},
        {"name": "floor", "mesh": {"primitive": "plane", "size": [5.0, 5.0]},
         "transform": {"translation": [-0.5, 0.0, -0.5]}, "material": {"color": [0.5, 0.55, 0.5]}},
        {"name": "red", "mesh": {"primitive": "box", "extents": [0.6, 0.6, 0.6]},
         "transform": {"translation": [0.3, 0.5, -1.0]}, "material": {"color": [0.9, 0.2, 0.2]}},
        {"name": "blue", "mesh": {"primitive": "sphere", "radius": 0.35},
         "transform": {"translation": [-1.2, 0.6, 0.6]}, "material": {"color": [0.2, 0.3, 0.9]}},
    ],
}


def test_two_mirrors_each_show_only_their_own_reflection(make_renderer):
    frame = frame_of(TWO)
    img, stats = make_renderer().render(frame)
    ref = reference.render(frame)
    for name in ("back", "side"):
        region = region_of(ref, frame, name)
        c = compare(img, ref, region=region)
        assert c.compared > 500 and c.mismatch_fraction == 0.0, (name, c)
    assert compare(img, ref).mismatch_fraction == 0.0
    # each mirror is clipped to itself: with the other mirror's reflection skipped (alpha 1),
    # not one of its own pixels changes
    for name, other in (("back", "side"), ("side", "back")):
        solo, st = make_renderer().render(frame_of(edit(TWO, other, alpha=1.0)))
        assert REASON_OPAQUE in report(st).reason
        region = region_of(ref, frame, name)
        assert _diff(img, solo)[region].max() == 0, name


def test_floor_mirror_with_shadows_and_transparency_in_the_reflection(make_renderer):
    """A polished floor: mirror and shadow receiver at once; a transparent object in front of
    a wall; its shadow and the transparent object both appear in the reflection."""
    data = {
        "format": "planefx-project", "version": 1,
        "camera": {"eye": [3.0, 2.5, 4.0], "target": [0.0, 0.4, 0.0], "size": list(SIZE)},
        "background": [0.2, 0.2, 0.25],
        "lights": [{"position": [1.5, 4.0, 1.0, 1.0], "intensity": 0.8},
                   {"position": [-0.5, 1.0, 0.8, 0.0], "intensity": 0.3}],
        "objects": [
            {"name": "floor", "mesh": {"primitive": "plane", "size": [5.0, 5.0]},
             "material": {"color": [0.6, 0.6, 0.65], "alpha": 0.5},
             "mirror": True, "shadow_receiver": True},
            {"name": "wall", "mesh": {"primitive": "plane", "size": [5.0, 3.0]},
             "transform": {"translation": [0.0, 1.5, -2.5], "rotation_deg": [90.0, 0.0, 0.0]},
             "material": {"color": [0.8, 0.7, 0.5]}, "shadow_receiver": True},
            {"name": "box", "mesh": {"primitive": "box", "extents": [0.6, 0.6, 0.6]},
             "transform": {"translation": [0.6, 0.5, 0.2], "rotation_deg": [0.0, 25.0, 0.0]},
             "material": {"color": [0.9, 0.3, 0.2]}},
            {"name": "glass", "mesh": {"primitive": "cylinder", "radius": 0.35, "height": 1.0,
                                       "sections": 24},
             "transform": {"translation": [-0.8, 0.7, -0.4]},
             "material": {"color": [0.2, 0.5, 1.0], "alpha": 0.4}},
        ],
    }
    frame = frame_of(data)
    img, stats = make_renderer().render(frame)
    ref = reference.render(frame)
    floor = region_of(ref, frame, "floor")
    c = compare(img, ref, region=floor)
    assert c.compared > 2000 and c.mismatch_fraction == 0.0, c
    assert compare(img, ref).mismatch_fraction == 0.0
    assert all(p.ran for p in stats.passes), stats.as_json()
    # the reflection really holds shadow and glass: turning each off changes the floor
    for off in ("shadow", "transparent"):
        other, _ = make_renderer().render(frame, disabled=[off])
        assert (_diff(img, other)[floor & ref.interior_mask()] > 8).sum() > 30, off


def test_msaa_keeps_the_mirror_clean(make_renderer):
    """With 4 samples the stencil mark, depth reset and restore work per sample: interior
    mirror pixels still match the reference."""
    frame = frame_of(BASE)
    img, _ = make_renderer(samples=4).render(frame)
    ref = reference.render(frame)
    c = compare(img, ref, region=region_of(ref, frame, "mirror"))
    assert c.mismatch_fraction < 0.01, c


def test_mirror_project_matches_the_reference(make_renderer, projects_dir):
    project = load_project(projects_dir / "mirror.json")
    frame = build_frame(project, size=(160, 90))
    img, stats = make_renderer().render(frame)
    ref = reference.render(frame)
    assert report(stats).ran
    c = compare(img, ref, region=region_of(ref, frame, "mirror"))
    assert c.compared > 1000 and c.mismatch_fraction == 0.0, c
    whole = compare(img, ref)
    assert whole.mismatch_fraction < 0.002, whole  # SPEC: sorted transparency may interleave
    # what stands behind the mirror never shows in it
    data = json.loads((projects_dir / "mirror.json").read_text())
    data["objects"] = [o for o in data["objects"] if o["name"] != "behind_mirror"]
    assert len(data["objects"]) == len(project.objects) - 1
    gone, _ = make_renderer().render(
        build_frame(parse_project(data, "mirror.json", projects_dir), size=(160, 90)))
    assert _diff(img, gone)[region_of(ref, frame, "mirror")].max() == 0


# --------------------------------------------------------------------------- GL state


class StencilProbe(Pass):
    """Paints magenta wherever any stencil bit is still set (runs last)."""

    name = "stencil_probe"
    state = GLState(depth_test=False, stencil=Stencil("!=", 0, 0xFF, write_mask=0))

    def draw(self, rc, frame, view):
        rc.apply(self.state, view)
        rc.painter.fill((1.0, 0.0, 1.0, 1.0))


def _magenta(img) -> np.ndarray:
    return (img[..., 0] == 255) & (img[..., 1] == 0) & (img[..., 2] == 255)


def test_gl_state_and_stencil_are_back_to_baseline(make_renderer):
    frame = frame_of(TWO)
    r = make_renderer(extra_passes=[StencilProbe()])
    img, stats = r.render(frame)
    assert read_back() == BASELINE
    assert report(stats, "stencil_probe").ran, stats.as_json()
    assert not _magenta(img).any()

    class Leaky(ReflectionPass):
        """Keeps the mark after resolving: the probe must see it."""

        resolve_states = tuple(s and replace(s, stencil=replace(s.stencil, write_mask=0))
                               for s in ReflectionPass.resolve_states)

    leaky, _ = make_renderer(passes=[OpaquePass(), Leaky()],
                             extra_passes=[StencilProbe()]).render(frame)
    assert _magenta(leaky).sum() > 500
    assert read_back() == BASELINE


class ViewProbe(Pass):
    """Records the views it is drawn through (an in_reflections pass)."""

    name = "view_probe"
    in_reflections = True

    def __init__(self):
        super().__init__()
        self.views: list[View] = []

    def draw(self, rc, frame, view):
        self.views.append(view)


def test_the_mirrored_view(make_renderer):
    """The reflected draw: mirrored, clipped to the front side, the mirror excluded, confined
    to the mark and the mirror's screen rectangle; the eye reflected, lights unmoved."""
    frame = frame_of(BASE)
    probe = ViewProbe()
    make_renderer(passes=[OpaquePass(), ReflectionPass(), probe]).render(frame)
    assert len(probe.views) == 2
    sub, main = probe.views  # drawn inside the reflection first, then in the main view
    assert sub.mirrored and not main.mirrored
    plane = frame.items[0].plane
    assert sub.clip_plane == plane
    assert sub.exclude == {"mirror", "hidden"}  # itself, and what is wholly behind it
    assert sub.stencil_require == (STENCIL_MIRROR_BIT, STENCIL_LEVEL_BITS)  # level 1
    assert sub.mirrors == ("mirror",) and sub.level == 1 and main.level == 0
    assert sub.scissor == main.screen_rect(frame.items[0].world_positions)
    assert sub.scissor[2] * sub.scissor[3] < 0.5 * SIZE[0] * SIZE[1]
    assert np.allclose(sub.eye, [1.0, 2.0, -7.0])
    assert np.linalg.det(sub.view_from_world[:3, :3]) < 0
    # a point and its mirror image land on the same view-space spot
    p = np.array([0.3, 1.2, 0.4, 1.0])
    q = np.array([0.3, 1.2, -2.4, 1.0])
    assert np.allclose(sub.view_from_world @ p, main.view_from_world @ q)
    assert sub.confine(GLState()).front_face == "cw"


def test_small_mirror_gets_a_small_scissor(make_renderer):
    data = edit(BASE, "mirror", mesh={"primitive": "plane", "size": [0.5, 0.4]},
                transform={"translation": [-0.9, 1.7, -1.0], "rotation_deg": [90.0, 0.0, 0.0]})
    frame = frame_of(data)
    probe = ViewProbe()
    make_renderer(passes=[OpaquePass(), ReflectionPass(), probe]).render(frame)
    sub = probe.views[0]
    x, y, w, h = sub.scissor
    assert w * h < 0.03 * SIZE[0] * SIZE[1]
    # what cannot show in so small a mirror is not drawn at all
    assert {"mirror", "hidden", "box", "card"} <= sub.exclude
    img, _ = make_renderer().render(frame)
    ref = reference.render(frame)
    c = compare(img, ref, region=region_of(ref, frame, "mirror"))
    assert c.compared > 20 and c.mismatch_fraction == 0.0, c


# --------------------------------------------------------------------------- skips


def _reason(make_renderer, data) -> tuple[bool, str | None]:
    _, stats = make_renderer().render(frame_of(data))
    rep = report(stats)
    return rep.ran, rep.reason


def test_skip_no_mirrors(make_renderer):
    data = edit(BASE, "mirror", mirror=False)
    assert _reason(make_renderer, data) == (False, REASON_NO_MIRRORS)


def test_skip_mirror_seen_from_behind(make_renderer):
    data = copy.deepcopy(BASE)
    data["camera"]["eye"] = [0.5, 1.5, -5.0]
    ran, why = _reason(make_renderer, data)
    assert not ran and why == f"'mirror': {reference.REASON_MIRROR_BEHIND}"
    # and it shows its own shaded colour, as the reference says
    frame = frame_of(data)
    img, _ = make_renderer().render(frame)
    ref = reference.render(frame)
    c = compare(img, ref, region=region_of(ref, frame, "mirror"))
    assert c.compared > 100 and c.mismatch_fraction == 0.0


def test_skip_mirror_seen_edge_on(make_renderer):
    data = copy.deepcopy(BASE)
    data["camera"]["eye"] = [3.0, 1.5, -1.0]
    ran, why = _reason(make_renderer, data)
    assert not ran and why == f"'mirror': {reference.REASON_MIRROR_EDGE_ON}"


@pytest.mark.parametrize("target", [[1.866, 2.0, 4.5], [0.0, 1.0, 10.0]],
                         ids=["beside", "behind_the_eye"])
def test_skip_mirror_off_screen(make_renderer, target):
    data = copy.deepcopy(BASE)
    data["camera"]["target"] = target
    assert _reason(make_renderer, data) == (False, f"'mirror': {REASON_OFF_SCREEN}")


def test_skip_mirror_with_alpha_one(make_renderer):
    assert _reason(make_renderer, edit(BASE, "mirror", alpha=1.0)) == (
        False, f"'mirror': {REASON_OPAQUE}")


def test_one_mirror_skipped_the_other_drawn(make_renderer):
    """A skipped mirror is a note of a pass that still ran."""
    ran, why = _reason(make_renderer, edit(TWO, "side", alpha=1.0))
    assert ran and why == f"'side': {REASON_OPAQUE}"


def test_disabled_in_the_project(make_renderer):
    data = copy.deepcopy(BASE)
    data["passes"] = {"reflection": {"enabled": False}}
    frame = frame_of(data)
    img, stats = make_renderer().render(frame)
    assert (report(stats).ran, report(stats).reason) == (False, "disabled in the project")
    ref = reference.render(frame)  # the reference also shows the mirror's own colour then
    assert compare(img, ref).mismatch_fraction == 0.0


@pytest.mark.parametrize("where", ["corner", "behind_eye"])
def test_mirror_partly_off_screen_or_around_the_eye(make_renderer, where):
    """A mirror cut by the image border, and one so large that part of it is behind the eye
    (its screen rectangle is then the whole screen)."""
    data = copy.deepcopy(BASE)
    if where == "corner":
        data["camera"]["target"] = [1.6, 1.8, 0.0]
    else:
        data = edit(data, "mirror", mesh={"primitive": "plane", "size": [30.0, 12.0]})
        data["camera"]["eye"] = [1.0, 1.5, 0.0]
        data["camera"]["target"] = [-1.0, 1.0, -1.0]
        data["objects"] = [o for o in data["objects"] if o["name"] != "hidden"]
    frame = frame_of(data)
    img, stats = make_renderer().render(frame)
    assert report(stats).ran
    ref = reference.render(frame)
    c = compare(img, ref, region=region_of(ref, frame, "mirror"))
    assert c.compared > 300 and c.mismatch_fraction == 0.0, c


@pytest.mark.parametrize("first", [False, True], ids=["front_mirror_last", "front_mirror_first"])
def test_a_mirror_in_front_of_another(make_renderer, first):
    """The reflected scene is drawn first into an empty frame; a mirror that covers part of an
    already resolved one must start from the background there (colour and depth), one behind
    a resolved one is marked only where it shows, and each shows only its own reflection."""
    data = copy.deepcopy(TWO)
    data["objects"].insert(0 if first else len(data["objects"]),
        {"name": "front", "mesh": {"primitive": "plane", "size": [1.2, 0.9]},
         "transform": {"translation": [0.2, 1.1, -0.6], "rotation_deg": [90.0, 0.0, 0.0]},
         "material": {"color": [0.6, 0.9, 0.6], "alpha": 0.35}, "mirror": True})
    frame = frame_of(data)
    probe = ViewProbe()
    r = make_renderer(passes=[*builtin_passes(), probe])
    img, stats = r.render(frame)
    ref = reference.render(frame)
    for name in ("back", "side", "front"):
        c = compare(img, ref, region=region_of(ref, frame, name))
        assert c.compared > 150 and c.mismatch_fraction == 0.0, (name, c)
    assert compare(img, ref).mismatch_fraction == 0.0
    # three reflections were drawn, and the front mirror covers part of the back one
    assert sum(v.mirrored for v in probe.views) == 3
    front = region_of(ref, frame, "front")
    bare = without(data, "front")
    behind = reference.render(frame_of(bare)).item == [o["name"] for o in bare["objects"]].index(
        "back")
    assert (front & behind).sum() > 100


def test_a_reflected_mirror_is_shaded_once(make_renderer):
    """The reflection pass draws a mirror it reflects with its own shading over the reflected
    scene; the opaque pass then leaves it out of the main view (a floor mirror is lit once),
    while it still draws mirrors that are not reflected (their own colour)."""
    from collections import Counter
    frame = frame_of(TWO)
    r = make_renderer()
    lit = Counter()
    draw_batch = r.chain.painter.draw_batch

    def counted(items, view, **kw):
        if kw.get("flat") is None and not view.mirrored:
            lit.update(it.name for it in items)
        return draw_batch(items, view, **kw)

    r.chain.painter.draw_batch = counted
    img, _ = r.render(frame)
    assert lit["back"] == 1 and lit["side"] == 1  # the resolves, nothing from the opaque pass
    lit.clear()
    r.render(frame_of(edit(TWO, "side", alpha=1.0)))
    assert lit["back"] == 1 and lit["side"] == 1  # "side" not reflected: the opaque pass

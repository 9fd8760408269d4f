"""The transparent pass (SPEC §4) against the reference renderer, on real pixels.

Scenes are project dicts (the SPEC's primitives through the project loader), rendered small.
Transparent objects float a little above the floor: a cap lying in the floor's plane would
z-fight with it, in GL and in the reference alike.
"""
from __future__ import annotations

import copy
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from planefx import reference
from planefx.editor.build import build_frame
from planefx.editor.project import load_project, parse_project
from planefx.passes import math3d
from planefx.passes.base import Pass, View
from planefx.passes.frame import DrawItem, Frame, Light, Mesh, Plane
from planefx.passes.glstate import GLState, Stencil
from planefx.passes.opaque import OpaquePass
from planefx.passes.frame import box_corners
from planefx.passes.transparent import (TransparentPass, interleaving, overlap_matrix,
                                        screen_rects, view_depths)
from pixels import compare

SIZE = (128, 96)
ROOT = Path(__file__).resolve().parents[2]
PROJECT = ROOT / "projects" / "transparency.json"


def obj(name, mesh, at, color, alpha=1.0, rot=(0, 0, 0)):
    return {"name": name, "mesh": mesh, "material": {"color": list(color), "alpha": alpha},
            "transform": {"translation": list(at), "rotation_deg": list(rot)}}


def sphere(r):
    return {"primitive": "sphere", "radius": r, "subdivisions": 3}


def cylinder(r, h):
    return {"primitive": "cylinder", "radius": r, "height": h, "sections": 40}


def box(x, y, z):
    return {"primitive": "box", "extents": [x, y, z]}


STAGE = [obj("floor", {"primitive": "plane", "size": [10, 10]}, (0, 0, 0), (0.75, 0.72, 0.7)),
         obj("wall", box(8, 3, 0.2), (0, 1.5, -2.5), (0.85, 0.35, 0.25)),
         obj("post", box(0.6, 2.0, 0.6), (1.4, 1.0, -1.5), (0.3, 0.5, 0.9))]

#: convex, non-intersecting, overlapping on screen; listed nearest first (so file order is
#: the wrong order for blending)
CONVEX = [obj("near", cylinder(0.5, 1.8), (-0.5, 0.95, 1.6), (0.2, 0.4, 1.0), 0.4),
          obj("mid", sphere(0.6), (-0.1, 1.0, 0.3), (0.2, 1.0, 0.4), 0.6),
          obj("far", box(1.0, 1.0, 1.0), (-0.8, 1.0, -1.2), (1.0, 0.8, 0.2), 0.5, rot=(20, 30, 0))]

#: objects that pass through each other
INTERPENETRATING = [obj("ball_a", sphere(0.7), (-0.35, 1.0, 0.0), (0.2, 0.4, 1.0), 0.5),
                    obj("ball_b", sphere(0.6), (0.35, 1.1, 0.2), (1.0, 0.3, 0.6), 0.45),
                    obj("rod", box(2.4, 0.3, 0.3), (0.0, 0.8, 0.3), (0.9, 0.9, 0.2), 0.6,
                        rot=(0, 25, 10))]


def make_frame(objects, sort="sorted", size=SIZE, eye=(0.8, 2.4, 6.0), peel_layers=8,
               light_model="seed", **passes) -> Frame:
    """The frame of a project with ``objects`` (``sort`` None: the default order);
    ``peel_layers`` is set on the frame (the project format does not carry it yet)."""
    data = {"format": "planefx-project", "version": 1,
            "camera": {"eye": list(eye), "target": [0, 0.9, 0], "fov_y": 40, "size": list(size)},
            "background": [0.1, 0.1, 0.12], "ambient": 0.2,
            "lights": [{"position": [3, 6, 4, 1], "intensity": 0.8},
                       {"position": [-1, 1, 0.5, 0], "color": [0.5, 0.6, 0.8], "intensity": 0.4}],
            "objects": copy.deepcopy(objects),
            "light_model": light_model,
            "passes": {"transparent": {**({} if sort is None else {"sort": sort}), **passes}}}
    frame = build_frame(parse_project(data, "test.json", "."))
    frame.passes.transparent.peel_layers = peel_layers
    return frame


def report(stats, name="transparent"):
    return next(p for p in stats.passes if p.name == name)


def overlap_region(frame, names) -> np.ndarray:
    """Pixels where the reference's rays meet every named transparent object."""
    masks = []
    for n in names:
        others = [it for it in frame.items if not it.transparent or it.name == n]
        alone = reference.render(replace(frame, items=others))
        base = reference.render(replace(frame, items=[it for it in frame.items
                                                      if not it.transparent]))
        masks.append(alone.signature != base.signature)
    return np.logical_and.reduce(masks)


# ---------------------------------------------------------------------------- exactness
@pytest.mark.parametrize("sort", ["sorted", "depth_peel"])
def test_convex_objects_match_the_reference(make_renderer, sort):
    frame = make_frame(STAGE + CONVEX, sort)
    img, stats = make_renderer().render(frame)
    c = compare(img, reference.render(frame))
    assert report(stats).ran and report(stats).reason is None
    assert c.compared > 0.6 * SIZE[0] * SIZE[1]
    assert c.mismatch_fraction == 0, str(c)


def test_interpenetrating_objects_need_depth_peeling(make_renderer):
    r = make_renderer()
    peeled = make_frame(STAGE + INTERPENETRATING, "depth_peel")
    ref = reference.render(peeled)
    c = compare(r.render(peeled)[0], ref)
    assert c.mismatch_fraction == 0, str(c)
    # sorting whole objects cannot be right where they interleave along a ray
    c_sorted = compare(r.render(make_frame(STAGE + INTERPENETRATING, "sorted"))[0], ref)
    assert c_sorted.mismatch_fraction > 0.005, str(c_sorted)


def test_unsorted_departs_where_order_matters(make_renderer):
    r = make_renderer()
    frame = make_frame(STAGE + CONVEX, "unsorted")
    ref = reference.render(frame)
    img, _ = r.render(frame)
    both = overlap_region(frame, ["near", "far"])
    assert both.sum() > 100
    # in file order the nearer cylinder is drawn first, then the box behind it over it
    c_both = compare(img, ref, region=both)
    assert c_both.compared > 50 and c_both.mismatch_fraction > 0.9, str(c_both)
    # elsewhere too (inside one object, front faces drawn before the back faces behind them);
    # the sorted mode is right everywhere on the same scene
    c = compare(img, ref)
    assert c.mismatch_fraction > 0.02, str(c)
    c_sorted = compare(r.render(make_frame(STAGE + CONVEX, "sorted"))[0], ref)
    assert c_sorted.mismatch_fraction == 0, str(c_sorted)


def test_depth_peel_on_a_depth32f_target(make_renderer):
    frame = make_frame(STAGE + INTERPENETRATING, "depth_peel")
    img, _ = make_renderer(depth="depth32f").render(frame)
    c = compare(img, reference.render(frame))
    assert c.mismatch_fraction == 0, str(c)


def test_sorted_with_msaa_blends_into_the_target(make_renderer):
    frame = make_frame(STAGE + CONVEX, "sorted")
    img, _ = make_renderer(samples=4).render(frame)
    c = compare(img, reference.render(frame))
    assert c.mismatch_fraction < 0.002, str(c)


# ---------------------------------------------------------------------------- depth writes
class DepthWritingTransparentPass(TransparentPass):
    """The experiment of the docs: the transparent pass with depth writes left on."""

    both_faces = replace(TransparentPass.both_faces, depth_write=True)


def test_depth_writes_would_hide_objects_behind(make_renderer):
    # A pane (one surface, so it cannot hide parts of itself) in front of a sphere, the pane
    # first in file order (unsorted draws in file order).
    pane = {"primitive": "plane", "size": [1.4, 1.4]}
    objects = STAGE + [obj("front", pane, (0.0, 1.0, 1.2), (0.2, 0.4, 1.0), 0.4, rot=(90, 0, 0)),
                       obj("behind", sphere(0.6), (0.3, 1.0, -0.5), (1.0, 0.9, 0.2), 0.7)]
    frame = make_frame(objects, "unsorted")
    without_behind = replace(frame, items=[it for it in frame.items if it.name != "behind"])
    ref_without = reference.render(without_behind)
    both = overlap_region(frame, ["front", "behind"])
    assert both.sum() > 100
    writing = make_renderer(passes=[OpaquePass(), DepthWritingTransparentPass()])
    img_on, _ = writing.render(frame)
    img_off, _ = make_renderer().render(frame)
    # writes on: through the pane the sphere behind has vanished, exactly as if it were not in
    # the scene at all
    c_on = compare(img_on, ref_without, region=both)
    assert c_on.compared > 100 and c_on.mismatch_fraction == 0, str(c_on)
    # writes off: it shows through the pane
    c_off = compare(img_off, ref_without, region=both)
    assert c_off.mismatch_fraction > 0.9, str(c_off)


# ---------------------------------------------------------------------------- skips, alpha 0
def test_skipped_without_transparent_objects(make_renderer):
    frame = make_frame(STAGE)
    img, stats = make_renderer().render(frame)
    rep = report(stats)
    assert not rep.ran and rep.reason == "no transparent objects"
    assert compare(img, reference.render(frame)).mismatch_fraction == 0


def test_disabled_in_the_project(make_renderer):
    frame = make_frame(STAGE + CONVEX, enabled=False)
    img, stats = make_renderer().render(frame)
    assert report(stats).reason == "disabled in the project"
    assert compare(img, reference.render(frame)).mismatch_fraction == 0


@pytest.mark.parametrize("sort", ["sorted", "unsorted", "depth_peel"])
def test_alpha_zero_costs_nothing(make_renderer, sort):
    objects = STAGE + CONVEX[:2] + [obj("ghost", sphere(0.7), (0.4, 1.0, 1.5), (1, 0, 0), 0.0)]
    frame = make_frame(objects, sort)
    r = make_renderer()
    img, stats = r.render(frame)
    assert report(stats).reason == "alpha 0, not drawn: ghost"
    without = replace(frame, items=[it for it in frame.items if it.name != "ghost"])
    assert np.array_equal(img, r.render(without)[0])
    only_ghost = make_frame(STAGE + objects[-1:], sort)
    _, stats = r.render(only_ghost)
    assert report(stats).reason == "every transparent object has alpha 0 (invisible)"


# ---------------------------------------------------------------------------- layer limit
def stacked_panes(n):
    """``n`` equal horizontal panes above each other, pane0 lowest: seen from above, every
    pixel that sees pane0 sees all ``n``."""
    colors = [(1, 0.2, 0.2), (0.2, 1, 0.2), (0.2, 0.3, 1), (1, 1, 0.2), (1, 0.3, 1)]
    return [obj(f"pane{i}", {"primitive": "plane", "size": [2.4, 2.4]},
                (0, 0.3 + 0.3 * i, 0), colors[i % len(colors)], 0.35) for i in range(n)]


def test_depth_peel_layer_limit(make_renderer):
    r = make_renderer()
    kw = dict(eye=(0.001, 6.0, 0.0), size=(96, 72))
    panes = stacked_panes(5)
    full = make_frame(STAGE[:1] + panes, "depth_peel", peel_layers=5, **kw)
    img, stats = r.render(full)
    assert report(stats).reason is None
    assert compare(img, reference.render(full)).mismatch_fraction == 0
    # three layers: where all five panes are seen, the two lowest (the farthest surfaces)
    # are dropped, as if they were not there
    limited = make_frame(STAGE[:1] + panes, "depth_peel", peel_layers=3, **kw)
    img, stats = r.render(limited)
    assert "more than 3 transparent layers" in report(stats).reason
    five = overlap_region(full, ["pane0"])
    nearest3 = make_frame(STAGE[:1] + panes[2:], "depth_peel", **kw)
    c = compare(img, reference.render(nearest3), region=five)
    assert c.compared > 1500 and c.mismatch_fraction == 0, str(c)


# ---------------------------------------------------------------------------- inside a mirror
def reflect_item(it: DrawItem, r: np.ndarray) -> DrawItem:
    """``it`` carried by the reflection ``r`` as real world geometry (winding restored)."""
    swap = np.arange(len(it.mesh.positions)).reshape(-1, 3)[:, [0, 2, 1]].ravel()
    mesh = Mesh(it.mesh.key + ":reflected", it.mesh.positions[swap], it.mesh.normals[swap])
    return replace(it, mesh=mesh, world_from_local=r @ it.world_from_local)


class StencilMirror(Pass):
    """A stand-in for the reflection pass: marks the left half of the image in the mirror's
    stencil bit, clears it to the background and redraws the scene there through a view
    mirrored about x = 0, with a clip plane and a scissor, like a reflection does. The
    scissor is wider than the stencil region, so each of them has to hold."""

    name = "stencil_mirror"
    after = ("transparent",)

    def draw(self, rc, frame, view):
        w, h = view.size_px
        region = (0, 0, w // 2, h)
        r = math3d.reflection_matrix(np.zeros(3), np.array([1.0, 0.0, 0.0]))
        mirrored = replace(view, view_from_world=view.view_from_world @ r,
                           eye=r[:3, :3] @ view.eye, mirrored=True,
                           stencil_require=(0x80, 0x80), scissor=(0, 0, w * 3 // 4, h),
                           clip_plane=Plane(np.array([0.0, 0.0, 1.0]), 50.0))
        mark = GLState(depth_test=False, depth_write=False, color_write=(False,) * 4,
                       stencil=Stencil(ref=0x80, pass_="replace", write_mask=0x80), scissor=region)
        rc.apply(mark)
        rc.painter.fill((0, 0, 0, 0))
        rc.apply(GLState(depth_func="always"), mirrored)
        rc.painter.fill((*frame.background, 1.0), depth=1.0)
        rc.draw_scene(frame, mirrored)
        rc.apply(replace(mark, stencil=Stencil(ref=0, pass_="replace", write_mask=0x80)))
        rc.painter.fill((0, 0, 0, 0))


@pytest.mark.parametrize("sort", ["sorted", "depth_peel"])
def test_inside_a_mirror(make_renderer, sort):
    frame = make_frame(STAGE + CONVEX, sort, eye=(0.0, 2.4, 6.0))
    r = math3d.reflection_matrix(np.zeros(3), np.array([1.0, 0.0, 0.0]))
    mirror_world = replace(frame, items=[reflect_item(it, r) for it in frame.items],
                           lights=[Light(r @ L.position, L.color, L.intensity)
                                   for L in frame.lights])
    img, stats = make_renderer(passes=[OpaquePass(), TransparentPass(),
                                       StencilMirror()]).render(frame)
    w = SIZE[0]
    left = np.zeros(SIZE[::-1], dtype=bool)
    left[:, :w // 2 - 1] = True
    right = np.zeros_like(left)
    right[:, w // 2 + 1:] = True
    c_left = compare(img, reference.render(mirror_world), region=left)
    c_right = compare(img, reference.render(frame), region=right)
    assert c_left.compared > 2500 and c_right.compared > 2500
    assert c_left.mismatch_fraction == 0, f"inside the mirror: {c_left}"
    assert c_right.mismatch_fraction == 0, f"outside the mirror: {c_right}"


def test_sort_key_is_the_view_depth_in_the_given_view():
    frame = make_frame(STAGE + CONVEX)
    view = View.of_frame(frame)
    near, mid, far = (next(it for it in frame.items if it.name == n)
                      for n in ("near", "mid", "far"))
    d_near, d_mid, d_far = view_depths([near, mid, far], view)
    assert d_near < d_mid < d_far
    # mirrored about the plane z = 0.3 (through mid's centre), the order turns around
    r = math3d.reflection_matrix(np.array([0.0, 0.0, 0.3]), np.array([0.0, 0.0, 1.0]))
    mirrored = replace(view, view_from_world=view.view_from_world @ r, mirrored=True)
    m_near, m_mid, m_far = view_depths([near, mid, far], mirrored)
    assert m_far < m_mid < m_near
    lo, hi = mid.bounds
    centre = view.view_from_world @ np.array([*(lo + hi) / 2, 1.0])
    assert math.isclose(d_mid, -centre[2])


# ---------------------------------------------------------------------------- the default order
@pytest.mark.parametrize("light_model", ["seed", "physical"])
def test_depth_peel_of_a_textured_glass_twice_in_one_renderer(make_renderer, light_model):
    """Every frame peels its own layers: the textured variant of the peel program learns
    which layer is the first one as the untextured one does (a stale flag peeled the second
    frame's textured layers against the first frame's depth)."""
    glass = obj("glass", box(1.2, 1.2, 1.2), (-0.2, 1.0, 0.4), (1, 1, 1), 0.5, rot=(10, 30, 0))
    glass["material"].update(texture=str(ROOT / "projects/textures/gallery_2.png"))
    frame = make_frame(STAGE + [glass, CONVEX[1]], "depth_peel", light_model=light_model)
    ref = reference.render(frame)
    r = make_renderer(samples=0)
    for i in range(2):
        c = compare(r.render(copy.deepcopy(frame))[0], ref)
        assert c.compared > 0.6 * SIZE[0] * SIZE[1]
        assert c.mismatch_fraction == 0, f"frame {i}: {c}"


def test_the_default_order_is_sorted_in_the_seed_model(make_renderer):
    r = make_renderer()
    auto = make_frame(STAGE + INTERPENETRATING, None)
    assert auto.passes.transparent.sort == "auto"
    img, stats = r.render(auto)
    assert report(stats).reason is None
    assert np.array_equal(img, r.render(make_frame(STAGE + INTERPENETRATING, "sorted"))[0])


def test_the_physical_default_peels_where_objects_interleave(make_renderer):
    r = make_renderer()
    frame = make_frame(STAGE + INTERPENETRATING, None, light_model="physical")
    img, stats = r.render(frame)
    assert report(stats).reason.startswith("auto: depth_peel (ball_a and ball_b may interleave")
    c = compare(img, reference.render(frame))
    assert c.mismatch_fraction == 0, str(c)
    # the explicit setting keeps its meaning
    frame.passes.transparent.sort = "sorted"
    img, stats = r.render(frame)
    assert report(stats).reason is None
    assert compare(img, reference.render(frame)).mismatch_fraction > 0.005


@pytest.mark.parametrize("objects", [CONVEX[1:2], [CONVEX[0], CONVEX[2]]], ids=["one", "apart"])
def test_the_physical_default_sorts_objects_that_cannot_interleave(make_renderer, objects):
    """One glass, or two whose depth ranges do not overlap, keep the sorted order."""
    frame = make_frame(STAGE + objects, None, light_model="physical")
    img, stats = make_renderer().render(frame)
    assert report(stats).reason == "auto: sorted (no two transparent objects interleave)"
    c = compare(img, reference.render(frame))
    assert c.mismatch_fraction == 0, str(c)


def test_interleaving_needs_overlap_on_screen_in_depth_and_in_space():
    frame = make_frame(STAGE + CONVEX + INTERPENETRATING)
    view = View.of_frame(frame)
    glass = [it for it in frame.items if it.transparent]
    names = [it.name for it in glass]
    rects = screen_rects(view, glass)
    assert interleaving(view, glass, rects) is not None
    a, b = names.index("ball_a"), names.index("ball_b")
    assert interleaving(view, [glass[a], glass[b]], [rects[a], rects[b]]) is not None
    apart = [(0, 0, 10, 10), (20, 20, 10, 10)]  # the same boxes, apart on screen
    assert interleaving(view, [glass[a], glass[b]], apart) is None
    near, far = names.index("near"), names.index("far")  # apart in depth
    assert interleaving(view, [glass[near], glass[far]], [rects[near], rects[far]]) is None


@pytest.mark.parametrize("x, parted", [(-0.5, True), (-0.2, False)])
def test_a_plane_between_the_boxes_keeps_the_sorted_order(make_renderer, x, parted):
    """Two cubes side by side overlap on screen and in depth; with a gap between their boxes
    (x = -0.1 .. 0.1) every ray meets them in the sorted order, overlapping boxes peel."""
    cubes = [obj("a", box(0.8, 0.8, 0.8), (x, 1.0, 0.3), (1, 0.2, 0.2), 0.5),
             obj("b", box(0.8, 0.8, 0.8), (0.5, 1.0, 0.3), (0.2, 1, 0.2), 0.5)]
    frame = make_frame(STAGE + cubes, None, light_model="physical")
    view = View.of_frame(frame)
    glass = [it for it in frame.items if it.transparent]
    rects = screen_rects(view, glass)
    z = box_corners(glass)[..., :3] @ view.view_from_world[2, :3]
    assert overlap_matrix(rects)[0, 1] and z.min(axis=1).max() < z.max(axis=1).min()
    img, stats = make_renderer().render(frame)
    assert report(stats).reason.startswith("auto: sorted" if parted else "auto: depth_peel")
    c = compare(img, reference.render(frame))
    assert c.mismatch_fraction == 0, str(c)


# ---------------------------------------------------------------------------- the seed's figure
def test_transparency_project(make_renderer):
    frame = build_frame(load_project(PROJECT), size=(192, 108))
    alphas = sorted(it.alpha for it in frame.items if it.transparent)
    assert alphas == [0.1, 0.4, 0.7]
    ref = reference.render(frame)
    r = make_renderer()
    for sort in ("sorted", "depth_peel", "unsorted"):
        frame.passes.transparent.sort = sort
        c = compare(r.render(frame)[0], ref)
        if sort == "unsorted":
            assert c.mismatch_fraction > 0.01, str(c)
        else:
            assert c.mismatch_fraction == 0, f"{sort}: {c}"
    _, stats = r.render(frame, disabled=["transparent"])
    assert report(stats).reason == "disabled on the command line"


@pytest.mark.parametrize("sort", ["sorted", "depth_peel"])
def test_seen_in_a_real_mirror(make_renderer, sort):
    # the built-in reflection pass redraws this pass through the mirror (in_reflections)
    mirror = {"name": "mirror", "mesh": {"primitive": "plane", "size": [5, 2.6]},
              "mirror": True, "transform": {"translation": [0, 1.4, -2.2],
                                            "rotation_deg": [90, 0, 0]},
              "material": {"color": [0.7, 0.8, 0.9], "alpha": 0.3}}
    frame = make_frame(STAGE[:1] + [mirror] + STAGE[2:] + CONVEX, sort, eye=(2.5, 2.0, 5.5))
    ref = reference.render(frame)
    in_mirror = ref.item == [it.name for it in frame.items].index("mirror")
    no_glass = copy.deepcopy(frame)
    no_glass.passes.transparent.enabled = False
    # mirror pixels that show transparent objects (reflected, or in front of the mirror)
    glass_on_mirror = in_mirror & (reference.render(no_glass).signature != ref.signature)
    img, _ = make_renderer().render(frame)
    c_glass = compare(img, ref, region=glass_on_mirror)
    assert c_glass.compared > 300 and c_glass.mismatch_fraction == 0, str(c_glass)
    c = compare(img, ref)
    assert c.mismatch_fraction == 0, str(c)

"""The physical shadows' fast path (passes/shadow_removal.py: the blocked light removed in the
frame target, V in its alpha), real pixels against the CPU reference: the scenes it draws
(a glass and an opaque caster, two glass sheets crossing, two lights on a floor and a wall, a
polished floor with a wall mirror, 4x MSAA) and those it leaves to the visibility targets,
each with the reason in the stats (no ambient, an unshadowed colour over 1, an area light, a
textured receiver, a glass torus, casters whose texels are glass); a receiver seen from
behind; the stencil bits back at 0; the caster counts; and the rounding bound against the
8-bit sRGB pipeline simulated in float64."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planefx.api import load_frame
from planefx.passes import shadow_removal
from planefx.passes.glstate import BASELINE, read_back
from planefx.passes.opaque import OpaquePass
from planefx.passes.reflection import ReflectionPass
from planefx.passes.shadow import ShadowPass
from planefx.passes.transparent import TransparentPass
from planefx.reference.image import srgb
from physscenes import box, floor, frame, obj, project, sheet
from test_physical import GLASS, POST, WALL, check
from test_shadow import StencilProbe

FAST = "light removed in the frame's alpha (fast path)"
#: lit for the fast path: the light at most about 1.7x the ambient on the floor
DIM = {"name": "dim", "position": [0.4, 3.0, 0.3, 1], "intensity": 2.0}
RED = {"name": "red", "position": [-1.5, 3.0, 0.5, 1], "color": [1, 0.4, 0.3], "intensity": 1.2}
SUN = {"name": "sun", "position": [1.8, 2.5, 1.4, 0.0], "color": [0.4, 0.5, 1],
       "intensity": 0.25}
SHEETS = [sheet("low", 0.7, 0.6, alpha=0.5), sheet("high", 1.2, 0.45, alpha=0.4,
                                                    color=(0.9, 0.5, 0.3))]
WALL_MIRROR = obj("mirror", {"primitive": "plane", "size": [4, 2.5]}, (0, 1.3, -2.0),
                  (0.7, 0.8, 0.9), rot=(90, 0, 0), alpha=0.3, mirror=True)


def shadow_notes(stats) -> str:
    return next(p for p in stats.as_json()["passes"] if p["name"] == "shadow")["reason"]


FAST_SCENES = {
    "a glass and a post": project([floor(), GLASS, POST], [DIM], ambient=0.3),
    "two glass sheets crossing (V kept in alpha)": project([floor(), *SHEETS, POST], [DIM],
                                                           ambient=0.3),
    "two lights on a floor and a wall": project([floor(), WALL, POST, GLASS], [RED, SUN],
                                                ambient=0.3),
    "a polished floor and a wall mirror": project(
        [floor(alpha=0.6, mirror=True), WALL_MIRROR, GLASS, POST], [DIM], ambient=0.3,
        passes={"reflection": {"bounces": 2}}),
}


@pytest.mark.parametrize("name", list(FAST_SCENES))
def test_the_fast_path_matches_the_reference(make_renderer, name):
    f = frame(FAST_SCENES[name])
    notes = shadow_notes(check(make_renderer, f))
    receivers = [it.name for it in f.items if it.receiver]
    for r in receivers:
        assert f"{r}: {FAST}" in notes, notes
    assert "visibility targets" not in notes


@pytest.mark.parametrize("f", [
    frame(FAST_SCENES["two glass sheets crossing (V kept in alpha)"]),
    frame(project([floor(alpha=0.6, mirror=True), GLASS, POST], [DIM], ambient=0.3))])
def test_the_fast_path_under_msaa(make_renderer, f):
    assert FAST in shadow_notes(check(make_renderer, f, samples=4))


def test_the_fast_path_leaves_the_stencil_bits_at_zero(make_renderer):
    f = frame(project([floor(alpha=0.6, mirror=True), WALL, *SHEETS, POST], [DIM],
                      ambient=0.3))
    passes = [ReflectionPass(), OpaquePass(), ShadowPass(), TransparentPass(), StencilProbe()]
    img, stats = make_renderer(passes=passes).render(f)
    assert FAST in shadow_notes(stats)
    assert not (img == [255, 0, 255]).all(axis=2).any()
    assert read_back() == BASELINE


def textured(o: dict, filter_: str) -> dict:
    """Object ``o`` with the texture whose texels have alpha 0.2-0.8."""
    o["material"].update(texture="projects/textures/gallery_2.png", filter=filter_)
    return o


HOT = {"name": "hot", "position": [0.4, 2.0, 0.3, 1], "intensity": 4.0}
TORUS = obj("ring", {"primitive": "torus", "major_radius": 0.5, "minor_radius": 0.15},
            (0.2, 1.2, 0.0), (0.3, 0.6, 0.9), alpha=0.5)
FALLBACKS = {
    "rounding error": project([floor(), POST, GLASS], [DIM], ambient=0.0),
    "may exceed 1 (clamped)": project([floor(), POST], [HOT], ambient=0.5),
    "area light dim": project([floor(), GLASS], [dict(DIM, radius=0.3, samples=4)],
                              ambient=0.3),
    "neither flat nor closed and convex": project([floor(), TORUS], [DIM], ambient=0.3),
    "a light may be inside transparent caster shade": project(
        [floor(), POST, box("shade", (0.0, 2.6, -0.1), (0.8, 3.4, 0.7), alpha=0.5)], [DIM],
        ambient=0.3),
    # texels of alpha 0.2-0.8: on a sheet of material alpha 1 (no longer an opaque caster)
    # and on a closed convex glass (every face drawn, no back-face shortcut); one image
    # sampled two ways (nearest and linear: two GL textures)
    "caster pane's texture has texels of alpha < 1": project(
        [floor(), POST, textured(sheet("pane", 1.0, 0.55), "nearest"),
         textured(box("cube", (-1.2, 0.5, 0.3), (-0.6, 1.1, 0.9), alpha=0.7), "linear")],
        [DIM], ambient=0.3),
}


@pytest.mark.parametrize("why", list(FALLBACKS))
def test_the_other_scenes_take_the_visibility_targets_and_say_why(make_renderer, why):
    f = frame(FALLBACKS[why])
    notes = shadow_notes(check(make_renderer, f))
    assert "floor: visibility targets (" in notes and why in notes, notes
    assert FAST not in notes


def test_a_textured_receiver_takes_the_visibility_targets(make_renderer, projects_dir):
    _, f = load_frame(projects_dir / "gallery.json", (96, 54))
    _, stats = make_renderer().render(replace(f, light_model="physical"))
    assert "visibility targets (textured receiver)" in shadow_notes(stats)


def test_caster_crossings_and_the_drawn_factors():
    f = frame(project([floor(), GLASS, TORUS, sheet("sheet", 1.0, 0.5, alpha=0.5),
                       obj("ball", {"primitive": "sphere", "radius": 0.3}, alpha=0.5)],
                      [DIM]))
    items = {it.name: it for it in f.items}
    got = {n: shadow_removal.crossings(items[n].mesh)
           for n in ("floor", "glass", "ring", "sheet", "ball")}
    assert got == {"floor": 1, "glass": 2, "ring": None, "sheet": 1, "ball": 2}
    casters = [items[n] for n in ("glass", "sheet", "ball")]
    through, cullable = shadow_removal.removal_factors(casters, np.array([0.6, 0.5, 0.5]))
    assert np.allclose(through, [0.36, 0.5, 0.25])
    assert cullable.tolist() == [True, False, True]


def _q(x):
    """A linear value stored in an 8-bit sRGB target and read back (GL's round trip)."""
    s = np.round(255.0 * srgb(x)) / 255.0
    return np.where(s <= 0.04045, s / 12.92, np.power((s + 0.055) / 1.055, 2.4))


@settings(max_examples=300, deadline=None)
@given(base=st.floats(0.05, 1.0), ambient=st.floats(0.02, 1.0), t=st.floats(0.0, 3.0),
       a1=st.floats(0.05, 1.0), a2=st.floats(0.05, 0.95), two=st.booleans())
def test_the_rounding_bound_holds_for_the_8_bit_srgb_pipeline(base, ambient, t, a1, a2, two):
    """C1 = base·(ambient + t) written, then a1·T removed (V = 1), and with ``two`` a second
    glass: a2·T·V with V = 1 − a1 rounded to 8 bits in alpha: the result's distance from the
    exact value, in levels, is within :func:`error_bound` (for a clamp-free colour)."""
    c1 = base * (ambient + t)
    if c1 > 1.0:
        return
    T = base * t
    x = _q(c1) - a1 * T
    v = 1.0 - a1
    exact = c1 - a1 * T
    if two:
        x = _q(x) - a2 * T * np.round(255.0 * v) / 255.0
        exact -= a2 * T * v
    got = np.round(255.0 * srgb(x))
    bound = shadow_removal.error_bound(np.full(3, base), ambient, np.full((1, 3), t),
                                       2 if two else 1, 1 if two else 0)
    assert abs(got - 255.0 * srgb(exact)) <= bound + 1e-9


def test_a_receiver_seen_from_behind_gets_no_shadow(make_renderer):
    """The pass skips it before choosing a method (the reference agrees); the wall in front
    still takes the fast path."""
    f = frame(project([floor(), WALL, POST, GLASS], [DIM], ambient=0.3, eye=(3.0, -2.5, 4.5),
                      target=(0, 0.5, 0)))
    notes = shadow_notes(check(make_renderer, f, min_shadowed=0))
    assert "floor: receiver seen from behind" in notes and f"wall: {FAST}" in notes, notes

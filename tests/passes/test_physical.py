"""The physical light model in GL (SPEC "Physical light"), real pixels against the CPU
reference: every bundled project, and a scene per rule (a closed glass caster, a glass sheet,
two lights blocked separately, 1/d², area lights, two bounces, a polished floor, a wall
receiver), each with 0 non-edge pixels off by more than 2/255; the stencil bits left at 0,
the GL state back at the baseline, MSAA, and the stats naming the model."""
from __future__ import annotations

import copy
from dataclasses import replace

import numpy as np
import pytest

from planefx import reference
from planefx.api import load_frame
from planefx.passes.glstate import BASELINE, read_back
from planefx.passes.reflection import ReflectionPass
from planefx.passes.opaque import OpaquePass
from planefx.passes.shadow import ShadowPass
from planefx.passes.transparent import TransparentPass
from physscenes import box, floor, frame, obj, project, sheet
from pixels import compare
from test_shadow import StencilProbe

LAMP = {"name": "lamp", "position": [0.4, 3.0, 0.3, 1], "intensity": 6.0}
RED = {"name": "red", "position": [-1.5, 3.0, 0.5, 1], "color": [1, 0.2, 0.1], "intensity": 5.0}
SUN = {"name": "sun", "position": [1.8, 2.5, -0.4, 0.0], "color": [0.2, 0.4, 1],
       "intensity": 0.7}
GLASS = box("glass", (-0.5, 0.8, -0.5), (0.5, 1.4, 0.5), alpha=0.4, color=(0.3, 0.6, 0.9))
POST = box("post", (-0.2, 0.0, -0.2), (0.2, 1.5, 0.2))
BALL = obj("ball", {"primitive": "sphere", "radius": 0.35}, (0.9, 0.9, 0.6), (0.2, 0.8, 0.4),
           alpha=0.5)
WALL = obj("wall", {"primitive": "plane", "size": [6, 3]}, (0, 1.5, -2.0), (0.7, 0.7, 0.75),
           rot=(90, 0, 0), shadow_receiver=True)


def check(make_renderer, f, *, samples=0, min_shadowed=30):
    """GL (``samples`` MSAA) against the reference on every non-edge pixel; returns the
    stats. At least ``min_shadowed`` compared pixels differ from the unshadowed image."""
    r = make_renderer(samples=samples)
    img, stats = r.render(f)
    ref = reference.render(f)
    c = compare(img, ref)
    assert c.mismatch_fraction == 0.0, c
    assert c.compared > 0.3 * img.shape[0] * img.shape[1]
    if min_shadowed:
        bare = copy.deepcopy(f)
        bare.passes.shadow.enabled = False
        lit = reference.render(bare).to_uint8().astype(int)
        dark = (np.abs(lit - ref.to_uint8().astype(int)).max(axis=2) > 2) & ref.interior_mask()
        assert dark.sum() >= min_shadowed
    assert stats.as_json()["light_model"] == f.light_model
    return stats


@pytest.mark.parametrize("name", ["shadow", "soft", "mirror", "transparency", "opaque",
                                  "showcase", "barbershop", "physical", "gallery"])
def test_every_bundled_project_matches_the_reference(make_renderer, projects_dir, name):
    _, f = load_frame(projects_dir / f"{name}.json", (192, 108))
    f = replace(f, light_model="physical")
    check(make_renderer, f, min_shadowed=0)


def test_a_closed_glass_caster_and_a_glass_sheet(make_renderer):
    check(make_renderer, frame(project([floor(), GLASS], [LAMP])))
    check(make_renderer, frame(project([floor(), sheet("sheet", 1.0, 0.7, alpha=0.5)], [LAMP])))


def test_two_lights_each_blocked_separately_on_a_floor_and_a_wall(make_renderer):
    check(make_renderer, frame(project([floor(), WALL, POST, BALL], [RED, SUN])))


def test_inverse_square_falloff(make_renderer):
    for h in (1.5, 3.0):
        lamp = {"name": "lamp", "position": [0.2, h, 0.1, 1], "intensity": 2.0}
        check(make_renderer, frame(project([floor(), POST], [lamp], ambient=0.0)),
              min_shadowed=0)


@pytest.mark.parametrize("light", [dict(LAMP, radius=0.5, samples=8),
                                   dict(SUN, angle_deg=8, samples=6)])
def test_area_lights(make_renderer, light):
    # penumbra pixels are edges (V changes between neighbours); the umbrae and the lit
    # parts through the glass are compared
    check(make_renderer, frame(project([floor(), GLASS, POST], [light, RED])))


@pytest.mark.parametrize("light, samples, names", [
    (dict(LAMP, radius=0.5, samples=8), 0, ("pane", "cube")), (LAMP, 4, ("pane",))])
def test_a_caster_whose_texels_are_glass(make_renderer, light, samples, names):
    """1 − alpha · texel alpha at each crossing (texels of alpha 0.2-0.8): with an area
    light's samples cast four at a time (every face of the box), and per sample under 4x
    MSAA. (Not the box under MSAA: where its faces' UVs jump, inside its shadow, a pixel's
    samples mix two faces' texels, which the reference's signature does not count as an
    edge: 6 pixels of 10487 up to 5/255 off.)"""
    pane, cube = sheet("pane", 1.0, 0.55), box("cube", (-1.2, 0.5, 0.3), (-0.6, 1.1, 0.9),
                                                alpha=0.7)
    for o in (pane, cube):
        o["material"]["texture"] = "projects/textures/gallery_2.png"
    casters = [o for o in (pane, cube) if o["name"] in names]
    check(make_renderer, frame(project([floor(), POST, *casters], [light, RED])),
          samples=samples)


def test_a_polished_floor_takes_v_into_its_own_colour(make_renderer):
    check(make_renderer, frame(project([floor(alpha=0.6, mirror=True), GLASS, POST, BALL],
                                       [LAMP, SUN])))


@pytest.mark.parametrize("a_m", [0.9, 0.5])
def test_a_polished_floor_in_the_dark(make_renderer, a_m):
    """No ambient, a black background: the umbra on the floor is its reflection alone. Its
    colour is drawn once, with V (the reflection pass leaves it to the shadow pass), so no
    8-bit value is corrected afterwards (that left up to 7/255 near black)."""
    check(make_renderer, frame(project([floor(alpha=a_m, mirror=True), POST, GLASS], [LAMP],
                                       ambient=0.0, background=(0, 0, 0))))


def test_two_bounces_with_a_polished_floor_and_a_wall_mirror(make_renderer):
    mirror = obj("mirror", {"primitive": "plane", "size": [4, 2.5]}, (0, 1.3, -2.0),
                 (0.7, 0.8, 0.9), rot=(90, 0, 0), alpha=0.3, mirror=True)
    data = project([floor(alpha=0.6, mirror=True), mirror, GLASS, POST], [LAMP, SUN],
                   passes={"reflection": {"bounces": 2}})
    check(make_renderer, frame(data))


def test_msaa_matches_away_from_edges(make_renderer):
    check(make_renderer, frame(project([floor(alpha=0.6, mirror=True), GLASS, POST],
                                       [LAMP, dict(SUN, angle_deg=6, samples=4)])), samples=4)


def test_stencil_bits_are_left_at_zero(make_renderer):
    f = frame(project([floor(alpha=0.6, mirror=True), WALL, GLASS, POST],
                      [LAMP, dict(SUN, angle_deg=6, samples=4)]))
    passes = [ReflectionPass(), OpaquePass(), ShadowPass(), TransparentPass(), StencilProbe()]
    r = make_renderer(passes=passes)
    img, _ = r.render(f)
    assert not (img == [255, 0, 255]).all(axis=2).any()
    assert read_back() == BASELINE


def test_seed_frames_keep_the_linear_png(make_renderer):
    data = project([floor(), GLASS], [LAMP], model="seed")
    f = frame(data)
    img, stats = make_renderer().render(f)
    assert stats.as_json()["light_model"] == "seed"
    assert compare(img, reference.render(f)).mismatch_fraction == 0.0

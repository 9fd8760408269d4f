"""Soft shadows from area lights in GL (SPEC "Extensions", "Soft shadows"), real pixels against
the CPU reference: point lights with a radius and directional lights with an angle, on floor
and wall receivers, overlapping casters, a caster straddling the light's height, samples on
and behind the receiver plane, a polished floor and a wall mirror.

Every test compares the whole image with ``reference.render`` on non-edge pixels (within
2/255; a pixel where the blocked count f changes between neighbours is an edge: the
reference's signature holds the count) and checks that the penumbra is really compared: some
non-edge receiver pixels lie strictly between lit and fully shadowed.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from planefx import reference
from planefx.passes.base import View
from planefx.passes.frame import Light
from planefx.passes.glstate import GLState, read_back
from planefx.passes.opaque import OpaquePass
from planefx.passes.reflection import ReflectionPass
from planefx.passes.shadow import ShadowPass
from planefx.passes.shadow_geometry import (extents_in, sample_extents, shadow_about,
                                            slab_planes)
from planefx.passes.area_light import sample_lights
from planefx.passes.rules import plane_of
from pixels import compare
from test_shadow import (BALL, BOX, FLOOR, KEY, SUN, Confined, StencilProbe, obj, reason,
                         receiver_mask, render, scene, without_shadows)

__all__ = ["render"]  # the fixture, shared with test_shadow

SOFT_KEY = dict(KEY, radius=0.4, samples=16)
SOFT_SUN = dict(SUN, angle_deg=6.0, samples=16)
WALL = obj("wall", {"primitive": "plane", "size": [4, 2.5]}, (0, 1.25, -1.2), (90, 0, 0),
           (0.75, 0.75, 0.7), shadow_receiver=True)
POST = obj("post", {"primitive": "box", "extents": [0.3, 1.8, 0.3]}, (-0.2, 0.9, 0.2),
           color=(0.3, 0.8, 0.3))
BAR = obj("bar", {"primitive": "box", "extents": [0.25, 0.25, 1.8]}, (0.6, 0.8, -0.4),
          color=(0.9, 0.3, 0.2))
RING = obj("ring", {"primitive": "torus", "major_radius": 0.45, "minor_radius": 0.12},
           (0.5, 0.7, 0.6), (60, 20, 0), (0.9, 0.8, 0.25))
MIRROR = obj("mirror", {"primitive": "plane", "size": [3, 1.6]}, (0, 0.8, -1.6), (90, 0, 0),
             (0.7, 0.8, 0.9), alpha=0.3, mirror=True)


def penumbra(ref, bare, frame, name="floor", alpha=0.5):
    """Pixels of receiver ``name`` away from geometric edges (``bare``: the reference without
    shadows, whose signatures hold no counts) strictly between lit and one full shadow of
    alpha ``alpha`` (black)."""
    lit, rgb = bare.rgb, ref.rgb
    partial = ((rgb < lit - 1e-6) & (rgb > (1 - alpha) * lit + 1e-6)).any(axis=2)
    return partial & bare.interior_mask() & receiver_mask(ref, frame, name)


def check(img, frame, *, receivers=("floor",), min_penumbra=30):
    """SPEC's check on the whole image (no non-edge pixel off by more than 2/255), and a
    stricter one of each receiver's penumbra, at least ``min_penumbra`` pixels of it: the
    pixels where f changes between neighbours, which SPEC counts as edges, compared too. A
    penumbra pixel may differ where a sample's shadow boundary passes within rounding of its
    centre (llvmpipe snaps vertices to 1/256 pixel, the reference is float64): then by one
    sample of a light at most (255·a_s/k levels), and on few of them (a penumbra pixel here
    is crossed by at most about 3 samples' boundaries, each within 1/256 of its centre with a
    chance of about 2/256: at most 3 %)."""
    ref = reference.render(frame)
    c = compare(img, ref)
    assert c.mismatch_fraction == 0.0, str(c)
    bare = reference.render(without_shadows(frame))
    step = sum(255 * 0.5 / light.samples for light in frame.lights if light.area)
    diff = np.abs(img.astype(int) - ref.to_uint8().astype(int)).max(axis=2)
    for name in receivers:
        pen = penumbra(ref, bare, frame, name)
        assert pen.sum() >= min_penumbra, name
        if pen.any():
            assert diff[pen].max() <= np.ceil(step) + 2, name
            assert ((diff > 2) & pen).sum() <= 0.03 * pen.sum(), name
    return ref


CASES = {
    "point-floor": ([FLOOR, BOX, BALL], [SOFT_KEY], {}),
    "directional-floor": ([FLOOR, BOX, BALL], [SOFT_SUN], {}),
    "both-lights": ([FLOOR, BOX, BALL], [SOFT_KEY, SOFT_SUN], {}),
    "point-wall": ([FLOOR, WALL, BOX, BALL], [dict(SOFT_KEY, position=[0.6, 1.6, 2.2, 1.0])],
                   {"receivers": ("floor", "wall")}),
    "directional-wall": ([FLOOR, WALL, BOX, BALL],
                         [dict(SOFT_SUN, position=[0.3, 0.8, 1.0, 0.0])],
                         {"receivers": ("floor", "wall")}),
    "overlapping-casters": ([FLOOR, POST, BAR, RING], [SOFT_KEY], {}),
}


@pytest.mark.parametrize("case", list(CASES))
def test_soft_shadows_match_the_reference(render, case):
    objects, lights, kw = CASES[case]
    f = scene(objects, lights)
    img, stats = render(f)
    check(img, f, **kw)
    assert reason(stats)[0]


def test_overlapping_samples_and_casters_blend_once(render):
    """Where two casters' penumbrae cross, and where a torus overlaps itself in projection,
    the shadow is a_s·f with f counting each sample once: a pixel in both umbrae is darkened
    by exactly a_s, not twice."""
    f = scene([FLOOR, POST, BAR, RING], [SOFT_KEY])
    img, _ = render(f)
    ref = check(img, f)
    bare, _ = render(without_shadows(f))
    umbra = (np.abs(ref.rgb - 0.5 * reference.render(without_shadows(f)).rgb) < 1e-9).all(axis=2)
    umbra &= ref.interior_mask() & receiver_mask(ref, f)
    assert umbra.sum() > 30
    expect = np.floor(0.5 * bare[umbra].astype(float) + 0.5)
    assert np.abs(img[umbra].astype(float) - expect).max() <= 2


def test_caster_straddling_the_lights_height(render):
    """A post passing close beside the lamp, from the floor to above it: each sample casts
    the post's part below its own height (the part between the lamp's centre and a higher
    sample lands on the floor here), nothing of the part above it; a ball above every sample
    casts nothing."""
    low = {"name": "low", "position": [0.5, 2.0, 0.5, 1.0], "radius": 0.5, "samples": 16}
    post = obj("post", {"primitive": "box", "extents": [0.2, 3.0, 0.2]}, (0.1, 1.5, 0.5))
    above = obj("above", {"primitive": "sphere", "radius": 0.25, "subdivisions": 2},
                (0.4, 3.2, 0.4))
    f = scene([FLOOR, post, above, BOX], [low], eye=(3.5, 4.5, 4.5))
    img, stats = render(f)
    check(img, f)
    assert "above is beyond the light" in reason(stats)[1]


@pytest.mark.parametrize("y", [0.0, -0.15], ids=["centre-on-plane", "centre-behind"])
def test_samples_on_or_behind_the_receiver_cast_nothing_but_count(render, y):
    """A lamp whose centre lies on (or just under) the floor: the hard rules would skip it;
    per sample, those above the floor cast and the others count in k, so even the umbra is
    lighter than a full shadow."""
    lamp = {"name": "lamp", "position": [1.2, y, 1.2, 1.0], "radius": 0.6, "samples": 32}
    f = scene([FLOOR, BOX], [lamp], eye=(2.6, 3.2, 3.6))
    img, stats = render(f)
    ran, why = reason(stats)
    assert ran and "samples lie on or behind the receiver plane" in why
    ref = check(img, f, min_penumbra=10)
    bare = reference.render(without_shadows(f))
    floor = receiver_mask(ref, f) & ref.interior_mask()
    darkest = (ref.rgb[floor] / np.maximum(bare.rgb[floor], 1e-9)).min()
    assert 0.5 < darkest < 1.0  # some shadow, never the full a_s = 0.5


def test_every_sample_behind_the_receiver_is_skipped_with_the_reason(render):
    lamp = {"name": "lamp", "position": [0.5, -2.0, 0.5, 1.0], "radius": 0.5}
    f = scene([FLOOR, BOX], [lamp, KEY])
    img, stats = render(f)
    assert "floor/lamp: light is behind the receiver" in reason(stats)[1]
    check(img, f, min_penumbra=0)
    f2 = scene([FLOOR, BOX], [lamp])
    _, stats2 = render(f2)
    assert reason(stats2) == (False, "no light in front of a receiver "
                                     "(floor/lamp: light is behind the receiver)")


@pytest.mark.parametrize("polished", [False, True], ids=["wall-mirror", "polished-floor"])
def test_soft_shadows_in_a_mirror_and_on_a_polished_floor(render, polished):
    """The reflection pass redraws the shadow pass through its mirrored, stencil-confined
    view: soft shadows seen in a wall mirror, and on a floor that is a mirror and a receiver
    at once, match the reference on the whole image; the shadow bits end at 0."""
    floor = FLOOR if not polished else obj(
        "floor", {"primitive": "plane", "size": [4, 4]}, color=(0.6, 0.6, 0.65), alpha=0.5,
        shadow_receiver=True, mirror=True)
    f = scene([floor, BOX, BALL, MIRROR], [SOFT_KEY, SOFT_SUN], eye=(1.5, 2.0, 3.5))
    img, _ = render(f, passes=[OpaquePass(), ReflectionPass(), ShadowPass(), StencilProbe()])
    ref = check(img, f)
    bare = reference.render(without_shadows(f))
    assert penumbra(ref, bare, f, "mirror", alpha=1.0).sum() > 10  # shadows seen in the mirror


@pytest.mark.parametrize("clip", [True, False])
def test_stencil_bits_are_left_at_zero(render, clip):
    f = scene([FLOOR, BOX, BALL], [SOFT_KEY, KEY, SOFT_SUN], shadow={"stencil_clip": clip})
    img, _ = render(f, passes=[OpaquePass(), ShadowPass(), StencilProbe()])
    assert not (img == [255, 0, 255]).all(axis=2).any()


def test_soft_shadows_compose_with_a_confining_view(render):
    f = scene([FLOOR, BOX, BALL], [SOFT_KEY])
    ref = reference.render(f)
    bare = reference.render(without_shadows(f))
    soft = penumbra(ref, bare, f)
    split = int(np.median(np.nonzero(soft)[1]))
    img, _ = render(f, passes=[OpaquePass(), Confined(split), StencilProbe()])
    left = np.zeros(soft.shape, dtype=bool)
    left[:, :split - 1] = True
    floor = receiver_mask(ref, f)
    assert (soft & left).sum() > 10 and (soft & ~left).sum() > 10
    c_left = compare(img, ref, region=floor & left)
    c_right = compare(img, bare, region=floor & ~left & (np.arange(soft.shape[1]) > split + 1))
    assert c_left.mismatch_fraction == 0.0, str(c_left)
    assert c_right.mismatch_fraction == 0.0, str(c_right)


SMALL = obj("floor", {"primitive": "plane", "size": [2, 2]}, shadow_receiver=True)
TALL = obj("tall", {"primitive": "box", "extents": [0.4, 1.2, 0.4]}, (0.5, 0.6, 0.5))
SIDE = {"name": "side", "position": [-2.0, 2.5, -1.5, 1.0], "radius": 0.6, "samples": 16}
ABOVE = {"eye": (1.5, 4.5, 4.0), "target": (0.5, 0, 0.5)}


def test_stencil_clip_off_spills_blended_once(render):
    """A soft shadow falling over a small floor's edge: with ``stencil_clip`` it ends there
    (the image matches the reference); without, it hangs over the background (SPEC §5), once:
    nowhere darker there than one full shadow of the background."""
    on = scene([SMALL, TALL], [SIDE], **ABOVE)
    off = scene([SMALL, TALL], [SIDE], shadow={"stencil_clip": False}, **ABOVE)
    img_on, _ = render(on)
    ref = check(img_on, on, min_penumbra=15)
    img_off, _ = render(off)
    outside = ref.interior_mask() & (ref.item == -1)
    spill = outside & (np.abs(img_off.astype(int) - ref.to_uint8()) > 2).any(axis=2)
    assert spill.sum() > 50
    bg = np.floor(255 * np.array([0.3, 0.35, 0.4]) * 0.5 + 0.5)
    assert (img_off[outside].astype(float) >= bg - 1).all()  # background blended once


def test_a_caster_whose_penumbra_misses_the_receiver_is_not_drawn(render):
    far = obj("far", {"primitive": "box", "extents": [0.3, 0.3, 0.3]}, (-2.5, 0.3, 0.5))
    f = scene([SMALL, TALL, far], [SIDE], **ABOVE)
    img, stats = render(f)
    assert "floor/side: far casts its shadow outside the receiver" in reason(stats)[1]
    check(img, f, min_penumbra=15)


def test_no_radius_and_no_angle_is_todays_hard_light(render, make_renderer):
    """``radius`` 0 / ``angle_deg`` 0 with any ``samples``: byte-identical to the light
    without the keys, and the soft machinery is never touched (no bit target made)."""
    hard = scene([FLOOR, BOX, BALL], [KEY, SUN])
    zero = scene([FLOOR, BOX, BALL], [dict(KEY, radius=0.0, samples=7),
                                      dict(SUN, angle_deg=0.0, samples=64)])
    shadow = ShadowPass()
    r = make_renderer(passes=[OpaquePass(), shadow])
    a, _ = r.render(hard)
    a = a.copy()
    b, _ = r.render(zero)
    assert np.array_equal(a, b)
    assert shadow._soft._bits is None


def test_msaa_soft_shadows_are_counted_per_sample(make_renderer):
    """Under 4x MSAA the bit target has the frame's samples and the resolve runs per sample:
    away from edges the image is the single-sample one (each sample of a non-edge pixel sees
    the same count), and the GL state is clean (the fixture checks)."""
    f = scene([FLOOR, BOX, BALL], [SOFT_KEY, SOFT_SUN])
    one, _ = make_renderer(passes=[OpaquePass(), ShadowPass()]).render(f)
    four, _ = make_renderer(passes=[OpaquePass(), ShadowPass()], samples=4).render(f)
    ref = reference.render(f)
    inner = ref.interior_mask()
    for _ in range(2):  # away from every edge of the reference's signature, by two pixels
        inner[1:-1, 1:-1] &= inner[:-2, 1:-1] & inner[2:, 1:-1] & inner[1:-1, :-2] & inner[1:-1, 2:]
    diff = np.abs(one.astype(int) - four.astype(int)).max(axis=2)
    assert inner.sum() > 2000
    assert diff[inner].max() <= 2


def test_logic_op_is_tracked_state(make_renderer):
    r = make_renderer()
    tracker = r.chain.tracker
    tracker.force()
    tracker.apply(GLState(logic_op="or"))
    assert read_back().logic_op == "or"
    tracker.apply(GLState())
    assert read_back() == GLState()
    with pytest.raises(ValueError, match="unknown logic op 'xor'"):
        GLState(logic_op="xor")


@pytest.mark.parametrize("light", [SOFT_KEY, SOFT_SUN], ids=["point", "directional"])
def test_sample_extents_are_each_samples_shadow_extents(light):
    """The vectorised extents of k samples (projected about the eye) are, sample by sample,
    the hard light's (the shadow pass's world corners, about the casters' centroid), within the
    rounding of a pixel edge."""
    f = scene([FLOOR, BOX, BALL, POST], [light])
    view = View.of_frame(f)
    n, d = plane_of(f.items[0])
    casters = f.items[1:]
    samples = sample_lights(f.lights[0])
    S_o = shadow_about(samples, n, d, view.eye)
    planes = slab_planes(samples, n, d)
    got = sample_extents(casters, planes, S_o, view.eye, view)
    for s, row in zip(samples, got):
        lit = ShadowPass._light_plan((n, d), Light(position=s), casters, f.scene_size)
        hard = extents_in(view, lit[2], lit[3])[0]
        assert [why for _, why in row] == [why for _, why in hard]
        for (a, _), (b, _) in zip(row, hard):
            assert a is None or np.abs(np.subtract(a, b)).max() <= 1


def test_soft_project_matches_the_reference(render, projects_dir):
    """``projects/soft.json``: a lamp with a radius and a sun with an angle, a floor and a
    wall receiving both."""
    from planefx.editor.build import build_frame
    from planefx.editor.project import load_project
    f = build_frame(load_project(projects_dir / "soft.json"), size=(256, 144))
    assert all(light.area for light in f.lights)
    img, stats = render(f)
    check(img, f, receivers=("floor", "wall"))

"""The shadow pass, real pixels against the CPU reference (SPEC §2).

Scenes are project dicts built through the editor's loader, rendered small (160x120) with the
opaque and shadow passes. Receiver pixels away from edges must match ``reference.render``
within 2/255; the toggles (stencil clip, stitching offset) are checked for the departures
SPEC §5 describes.
"""
from __future__ import annotations

import copy
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from planefx import reference
from planefx.editor.build import build_frame
from planefx.editor.project import load_project, parse_project
from planefx.passes.base import STENCIL_SHADOW_BITS, Pass
from planefx.passes.glstate import GLState, Stencil
from planefx.passes.opaque import OpaquePass
from planefx.passes.reflection import ReflectionPass
from planefx.passes.builtin import builtin_passes
from planefx.passes.shadow import ShadowPass
from pixels import compare

SIZE = (160, 120)
ROOT = Path(__file__).resolve().parents[2]


def obj(name, mesh, at=(0, 0, 0), rot=(0, 0, 0), color=(0.8, 0.8, 0.8), **flags):
    o = {"name": name, "mesh": mesh, "material": {"color": list(color)},
         "transform": {"translation": list(at), "rotation_deg": list(rot)}}
    alpha = flags.pop("alpha", None)
    if alpha is not None:
        o["material"]["alpha"] = alpha
    o.update(flags)
    return o


FLOOR = obj("floor", {"primitive": "plane", "size": [4, 4]}, shadow_receiver=True)
BOX = obj("box", {"primitive": "box", "extents": [0.6, 0.6, 0.6]}, (0.3, 0.45, 0.2),
          (0, 25, 0), (0.9, 0.3, 0.2))
BALL = obj("ball", {"primitive": "sphere", "radius": 0.3, "subdivisions": 2}, (-0.5, 0.9, -0.3),
           color=(0.2, 0.3, 0.9))
KEY = {"name": "key", "position": [-1.3, 3.0, 1.0, 1.0]}
SUN = {"name": "sun", "position": [-0.6, 1.0, 0.4, 0.0], "intensity": 0.8}


def scene(objects, lights, *, eye=(2.4, 2.6, 3.2), target=(0, 0, 0), shadow=None, **cam):
    data = {"format": "planefx-project", "version": 1,
            "camera": {"eye": list(eye), "target": list(target), "size": list(SIZE), **cam},
            "background": [0.3, 0.35, 0.4], "ambient": 0.25, "lights": lights,
            "objects": objects, "passes": {"shadow": shadow or {}}}
    return build_frame(parse_project(copy.deepcopy(data), "test.json", ROOT))


@pytest.fixture
def render(make_renderer):
    """``render(frame, depth=, passes=)`` -> (image, stats); by default with the opaque and
    shadow passes only (one renderer per depth format, reused)."""
    plain = {}

    def go(frame, depth="depth24", passes=None):
        if passes is not None:
            return make_renderer(passes=passes, depth=depth).render(frame)
        if depth not in plain:
            plain[depth] = make_renderer(passes=[OpaquePass(), ShadowPass()], depth=depth)
        return plain[depth].render(frame)

    return go


def receiver_mask(ref, frame, name="floor"):
    idx = [it.name for it in frame.items].index(name)
    return ref.item == idx


def without_shadows(frame):
    lit = copy.copy(frame)
    lit.passes = copy.deepcopy(frame.passes)
    lit.passes.shadow.enabled = False
    return lit


def shadowed(frame):
    """(reference, (h, w) bool: the non-edge pixels the reference darkens with shadows)."""
    ref = reference.render(frame)
    bare = reference.render(without_shadows(frame))
    return ref, (ref.rgb < bare.rgb - 1e-9).any(axis=2) & ref.interior_mask()


def reason(stats, name="shadow"):
    rep = next(p for p in stats.passes if p.name == name)
    return rep.ran, rep.reason or ""


def assert_receiver_matches(img, ref, frame, name="floor"):
    c = compare(img, ref, region=receiver_mask(ref, frame, name))
    assert c.compared > 500
    assert c.mismatch_fraction == 0.0, str(c)


@pytest.mark.parametrize("light", [KEY, SUN], ids=["point", "directional"])
def test_receiver_matches_reference(render, light):
    f = scene([FLOOR, BOX, BALL], [light])
    img, stats = render(f)
    ref, dark = shadowed(f)
    assert dark.sum() > 100  # there is a shadow to get right
    assert_receiver_matches(img, ref, f)
    assert reason(stats) == (True, "")


def test_overlapping_shadows_are_blended_once(render):
    """A post's shadow crosses a floating bar's (and each box's front and back faces overlap
    in projection): every shadowed pixel is darkened exactly once, to a·shadow + (1 − a)·C."""
    post = obj("post", {"primitive": "box", "extents": [0.3, 1.8, 0.3]}, (-0.2, 0.9, 0.2),
               color=(0.3, 0.8, 0.3))
    bar = obj("bar", {"primitive": "box", "extents": [0.25, 0.25, 1.8]}, (0.6, 0.8, -0.4),
              color=(0.9, 0.3, 0.2))
    f = scene([FLOOR, post, bar], [KEY])
    img, _ = render(f)
    ref, dark = shadowed(f)
    one = [shadowed(scene([FLOOR, c], [KEY]))[1] for c in (post, bar)]
    both = one[0] & one[1] & dark
    assert both.sum() > 100
    assert_receiver_matches(img, ref, f)
    bare, _ = render(without_shadows(f))
    expect = np.floor(0.5 * bare[both].astype(float) + 0.5)
    assert np.abs(img[both].astype(float) - expect).max() <= 2


def test_no_anti_shadow_behind_the_receiver_or_beyond_the_light(render):
    """A deep box sunk into the floor casts only with its part above it (unclipped, its part
    below would darken the floor between it and the light); a ball above the light casts
    nothing; a post reaching past the light casts only with its part below the light. (With
    a perspective camera the frustum also rejects what lies beyond the light, as its
    projection lands behind the eye; the slab clip makes that independent of the camera.)"""
    sunk = obj("sunk", {"primitive": "box", "extents": [0.8, 1.8, 0.8]}, (-1.2, -0.6, -1.2),
               color=(0.9, 0.6, 0.2))
    above = obj("above", {"primitive": "sphere", "radius": 0.3, "subdivisions": 2},
                (0.4, 3.0, 0.4))
    post = obj("post", {"primitive": "box", "extents": [0.3, 3.0, 0.3]}, (-0.2, 2.0, 1.0))
    light = {"name": "low", "position": [0.5, 2.0, 0.5, 1.0]}
    f = scene([FLOOR, sunk, above, post], [light], eye=(3.5, 4.5, 4.5))
    img, stats = render(f)
    ref, dark = shadowed(f)
    assert dark.sum() > 100
    assert_receiver_matches(img, ref, f)
    assert "above is beyond the light" in reason(stats)[1]
    # without the ball the receiver is identical: it cast no anti-shadow anywhere
    f2 = scene([FLOOR, sunk, post], [light], eye=(3.5, 4.5, 4.5))
    img2, _ = render(f2)
    m = receiver_mask(ref, f) & ref.interior_mask()
    assert np.array_equal(img[m], img2[m])


def test_light_behind_the_receiver_casts_nothing(render):
    under = {"name": "under", "position": [0.5, -3.0, 0.5, 1.0]}
    f = scene([FLOOR, BOX, BALL], [under])
    img, stats = render(f)
    assert reason(stats) == (False, "no light in front of a receiver "
                                    "(floor/under: light is behind the receiver)")
    ref, dark = shadowed(f)
    assert not dark.any()
    assert_receiver_matches(img, ref, f)
    # with a second light in front, only that one shadows; the other is reported
    f2 = scene([FLOOR, BOX, BALL], [under, KEY])
    img2, stats2 = render(f2)
    assert reason(stats2) == (True, "floor/under: light is behind the receiver")
    ref2, dark2 = shadowed(f2)
    assert dark2.sum() > 100
    assert_receiver_matches(img2, ref2, f2)


@pytest.mark.parametrize("position,why", [
    ([0.5, 0.0, 0.5, 1.0], "light lies on the receiver plane"),
    ([0.5, 3e-6, 0.5, 1.0], "light lies on the receiver plane"),  # within 1e-6 · scene size
    ([1.0, 0.0, 0.3, 0.0], "directional light is parallel to the receiver plane"),
    ([1.0, -1e-7, 0.0, 0.0], "directional light is parallel to the receiver plane"),
    ([1.0, -0.2, 0.0, 0.0], "light is behind the receiver"),
])
def test_degenerate_lights_are_skipped_with_a_reason(render, position, why):
    f = scene([FLOOR, BOX], [{"name": "l", "position": position}])
    img, stats = render(f)
    assert reason(stats) == (False, f"no light in front of a receiver (floor/l: {why})")
    assert_receiver_matches(img, reference.render(f), f)


def test_skip_reasons(render):
    cases = [
        (scene([BOX, BALL], [KEY]), "no shadow receivers"),
        (scene([FLOOR, BOX], []), "no lights"),
        (scene([FLOOR, obj("mirror", {"primitive": "plane", "size": [1, 1]}, (0, 1, -1),
                           (90, 0, 0), mirror=True)], [KEY]), "no shadow casters"),
        (scene([FLOOR, BOX], [KEY], shadow={"enabled": False}), "disabled in the project"),
    ]
    for f, why in cases:
        _, stats = render(f)
        assert reason(stats) == (False, why)


def test_receiver_seen_from_behind_gets_no_shadow(render):
    f = scene([FLOOR, BOX, BALL], [KEY], eye=(2.0, -2.5, 3.0))
    img, stats = render(f)
    assert reason(stats) == (True, "floor: receiver seen from behind")
    ref, dark = shadowed(f)
    assert not dark.any()
    assert_receiver_matches(img, ref, f)


def test_caster_whose_shadow_is_out_of_view_is_skipped(render):
    """The camera looks at one corner of a big floor; the other caster's shadow is far away."""
    far = obj("far", {"primitive": "box", "extents": [0.5, 0.5, 0.5]}, (-7, 0.25, -7))
    big = obj("floor", {"primitive": "plane", "size": [20, 20]}, shadow_receiver=True)
    f = scene([big, BOX, far], [KEY], target=(0.3, 0, 0.2))
    img, stats = render(f)
    assert reason(stats) == (True, "floor/key: far casts its shadow outside the view")
    ref, dark = shadowed(f)
    assert dark.sum() > 100
    assert_receiver_matches(img, ref, f)


def test_several_receivers_and_lights(render):
    """A floor and a tilted ramp, each shadowed by a point and a directional light; the
    ramp's own shadow falls on the floor (a receiver may cast when asked to)."""
    ramp = obj("ramp", {"primitive": "plane", "size": [1.6, 1.6]}, (0.5, 0.4, -0.6), (0, 0, 15),
               (0.6, 0.7, 0.9), shadow_receiver=True, casts_shadow=True)
    ball = obj("ball", {"primitive": "sphere", "radius": 0.35, "subdivisions": 2},
               (0.0, 1.2, -0.2), color=(0.2, 0.3, 0.9))
    f = scene([FLOOR, ramp, BOX, ball], [KEY, SUN], eye=(2.0, 3.5, 3.0))
    img, stats = render(f)
    ref, dark = shadowed(f)
    assert (dark & receiver_mask(ref, f, "ramp")).sum() > 100
    assert (dark & receiver_mask(ref, f, "floor")).sum() > 100
    assert_receiver_matches(img, ref, f, "floor")
    assert_receiver_matches(img, ref, f, "ramp")
    # darkened by one light and by both
    levels = {tuple(v) for v in img[dark & receiver_mask(ref, f)]}
    assert len(levels) >= 2


def test_transparent_casters_cast_full_shadows(render):
    """SPEC: transparent objects cast full shadows; with the whole chain, the glass is then
    composited over its own shadow (every non-edge pixel compared)."""
    glass = obj("glass", {"primitive": "cylinder", "radius": 0.3, "height": 1.0},
                (-0.4, 0.5, -0.3), color=(0.2, 0.4, 1.0), alpha=0.3)
    f = scene([FLOOR, glass, BOX], [KEY])
    img, _ = render(f, passes=builtin_passes())
    ref, dark = shadowed(f)
    assert dark.sum() > 300
    c = compare(img, ref)
    assert c.mismatch_fraction == 0.0, str(c)


def test_stencil_clip_keeps_shadows_on_the_receiver(render):
    """A shadow falling over the floor's edge: with stencil_clip it ends at the edge (the
    whole image matches the reference); without, it hangs over the background, blended once."""
    small = obj("floor", {"primitive": "plane", "size": [2, 2]}, shadow_receiver=True)
    tall = obj("tall", {"primitive": "box", "extents": [0.4, 1.2, 0.4]}, (0.5, 0.6, 0.5))
    side = {"name": "side", "position": [-2.0, 2.5, -1.5, 1.0]}
    on = scene([small, tall], [side], eye=(1.5, 4.5, 4.0), target=(0.5, 0, 0.5))
    off = scene([small, tall], [side], eye=(1.5, 4.5, 4.0), target=(0.5, 0, 0.5),
                shadow={"stencil_clip": False})
    ref = reference.render(on)
    img_on, _ = render(on)
    img_off, _ = render(off)
    c = compare(img_on, ref)
    assert c.mismatch_fraction == 0.0, str(c)
    assert_receiver_matches(img_off, ref, off)
    outside = ref.interior_mask() & (ref.item == -1)
    spill = outside & (np.abs(img_off.astype(int) - ref.to_uint8()) > 2).any(axis=2)
    assert spill.sum() > 50
    bg = np.floor(255 * np.array([0.3, 0.35, 0.4]) * 0.5 + 0.5)
    assert np.abs(img_off[spill].astype(float) - bg).max() <= 1  # background blended once


def stitching_fraction(img, ref, dark):
    diff = np.abs(img.astype(int) - ref.to_uint8().astype(int)).max(axis=2) > 2
    return float((diff & dark).sum()) / float(dark.sum())


@pytest.mark.parametrize("depth", ["depth24", "depth32f"])
def test_stitching_offset_toggle(render, depth):
    """Offset off: the coplanar shadow fights with the receiver (visible stitching); on,
    with the project defaults: a clean shadow."""
    objects = [obj("floor", {"primitive": "plane", "size": [6, 6]}, shadow_receiver=True),
               obj("slab", {"primitive": "box", "extents": [1.6, 0.2, 1.6]}, (0, 1.5, 0))]
    on = scene(objects, [KEY], eye=(3.0, 2.0, 4.5))
    off = scene(objects, [KEY], eye=(3.0, 2.0, 4.5),
                shadow={"stitching_offset": {"enabled": False}})
    ref, dark = shadowed(on)
    assert dark.sum() > 500
    img_on, _ = render(on, depth)
    img_off, _ = render(off, depth)
    assert stitching_fraction(img_on, ref, dark) == 0.0
    assert stitching_fraction(img_off, ref, dark) > 0.05


class StencilProbe(Pass):
    """Paints magenta wherever a shadow stencil bit is still set after the shadow pass."""

    name = "probe"
    state = GLState(depth_test=False, depth_write=False,
                    stencil=Stencil("!=", 0, STENCIL_SHADOW_BITS, write_mask=0))

    def draw(self, rc, frame, view):
        rc.apply(self.state, view)
        rc.painter.fill((1.0, 0.0, 1.0, 1.0))


@pytest.mark.parametrize("clip", [True, False])
def test_stencil_bits_are_left_at_zero(render, clip):
    f = scene([FLOOR, BOX, BALL], [KEY, SUN], shadow={"stencil_clip": clip})
    img, _ = render(f, passes=[OpaquePass(), ShadowPass(), StencilProbe()])
    assert not (img == [255, 0, 255]).all(axis=2).any()


class Confined(Pass):
    """Runs the shadow pass the way the reflection pass does: through a view confined to a
    stencil region (here the columns left of ``split``, marked in the mirror bit)."""

    name = "confined"
    bit = 0x80

    def __init__(self, split):
        super().__init__()
        self.inner = ShadowPass()
        self.split = split

    def draw(self, rc, frame, view):
        region = Stencil("always", self.bit, pass_="replace", write_mask=self.bit)
        rc.apply(GLState(depth_test=False, depth_write=False, color_write=(False,) * 4,
                         stencil=region, scissor=(0, 0, self.split, view.size_px[1])))
        rc.painter.fill((0, 0, 0, 0))
        self.inner.draw(rc, frame, replace(view, stencil_require=(self.bit, self.bit)))
        rc.apply(GLState(depth_test=False, depth_write=False, color_write=(False,) * 4,
                         stencil=replace(region, pass_="zero")))
        rc.painter.fill((0, 0, 0, 0))


def test_shadow_pass_composes_with_a_confining_view(render):
    f = scene([FLOOR, BOX, BALL], [KEY])
    ref, dark = shadowed(f)
    split = int(np.median(np.nonzero(dark)[1]))
    img, _ = render(f, passes=[OpaquePass(), Confined(split), StencilProbe()])
    bare = reference.render(without_shadows(f))
    left = np.zeros(dark.shape, dtype=bool)
    left[:, :split - 1] = True
    right = np.zeros(dark.shape, dtype=bool)
    right[:, split + 1:] = True
    floor = receiver_mask(ref, f)
    assert (dark & left).sum() > 30 and (dark & right).sum() > 30
    c_left = compare(img, ref, region=floor & left)
    c_right = compare(img, bare, region=floor & right)
    assert c_left.mismatch_fraction == 0.0, str(c_left)
    assert c_right.mismatch_fraction == 0.0, str(c_right)


@pytest.mark.parametrize("polished", [False, True], ids=["floor", "polished-floor"])
def test_shadows_in_a_mirror_and_on_a_polished_floor(render, polished):
    """The reflection pass redraws this pass through its mirrored, stencil-confined view:
    shadows seen in a wall mirror, and on a floor that is a mirror and a receiver at once
    (shadow over its colour after the reflection), match the reference on the whole image."""
    mirror = obj("mirror", {"primitive": "plane", "size": [3, 1.6]}, (0, 0.8, -1.6), (90, 0, 0),
                 (0.7, 0.8, 0.9), alpha=0.3, mirror=True)
    floor = FLOOR if not polished else obj(
        "floor", {"primitive": "plane", "size": [4, 4]}, color=(0.6, 0.6, 0.65), alpha=0.5,
        shadow_receiver=True, mirror=True)
    f = scene([floor, BOX, BALL, mirror], [KEY, SUN], eye=(1.5, 2.0, 3.5))
    img, _ = render(f, passes=[OpaquePass(), ReflectionPass(), ShadowPass(), StencilProbe()])
    ref, dark = shadowed(f)
    assert (dark & receiver_mask(ref, f, "mirror")).sum() > 30  # shadows seen in the mirror
    assert (dark & receiver_mask(ref, f, "floor")).sum() > 100
    c = compare(img, ref)
    assert c.mismatch_fraction == 0.0, str(c)


def test_shadow_project_matches_reference(render, projects_dir):
    f = build_frame(load_project(projects_dir / "shadow.json"), size=(192, 108))
    img, stats = render(f)
    assert reason(stats)[0]
    ref, dark = shadowed(f)
    assert dark.sum() > 300
    c = compare(img, ref)
    assert c.mismatch_fraction == 0.0, str(c)


def test_a_transparent_receiver_receives_no_shadow_in_either_renderer(make_renderer):
    """SPEC §4 composites transparent surfaces with their §1 colour, so a receiver with
    alpha < 1 shows no shadow; the GL pass says why and matches the reference."""
    import numpy as np

    from planefx import reference
    from glscenes import box_item, frame_of, quad_item
    from planefx.passes.frame import Light
    from pixels import compare

    glass_floor = quad_item("glass_floor", size=5, receiver=True, alpha=0.5)
    base = quad_item("base", size=6, at=(0, -0.5, 0), color=(0.3, 0.6, 0.9))
    frame = frame_of([base, glass_floor, box_item(at=(0, 0.8, 0), scale=(0.6, 0.6, 0.6))],
                     lights=[Light(np.array([0.5, 4.0, 0.5, 1.0]))])
    img, stats = make_renderer().render(frame)
    reasons = {p.name: p.reason for p in stats.passes}
    assert "transparent receivers get no shadows" in (reasons["shadow"] or "")
    c = compare(img, reference.render(frame))
    assert c.mismatch_fraction == 0 and c.compared > 3000, str(c)

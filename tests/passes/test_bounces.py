"""Mirrors in mirrors (SPEC "Extensions": ``passes.reflection.bounces``) with real GL pixels,
every pixel claim against the CPU reference (non-edge pixels within 2/255)."""
from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from planefx import reference
from planefx.editor.build import build_frame
from planefx.editor.project import load_project
from planefx.passes import math3d
from planefx.passes.builtin import builtin_passes
from planefx.passes.reflection import (REASON_HIDDEN, REASON_NOTHING_INSIDE, REASON_OFF_SCREEN,
                                       REASON_OUTSIDE)
from mirrorpairs import KINDS, T, facing_mirrors, item, pair, quad_mesh, sphere_mesh
from pixels import compare
from test_reflection import ViewProbe


def _diff(a, b) -> np.ndarray:
    return np.abs(a.astype(int) - b.astype(int)).max(axis=2)


def _reports(renderer):
    return renderer.chain.pass_named("reflection").bounce_reports


@pytest.mark.parametrize("bounces", [1, 2, 3, 4])
@pytest.mark.parametrize("kind", KINDS)
def test_mirror_pairs_match_the_reference(make_renderer, kind, bounces):
    """Facing, angled (a 60° wedge) and perpendicular mirrors with a ball, a box straddling
    A's plane, a transparent block and a shadow-receiving floor between them."""
    frame = pair(kind, bounces)
    r = make_renderer()
    img, stats = r.render(frame)
    ref = reference.render(frame)
    c = compare(img, ref)
    assert c.compared > 0.6 * img.shape[0] * img.shape[1], c
    assert c.mismatch_fraction == 0.0, c
    assert all(p.ran for p in stats.passes), stats.as_json()
    drawn = [b.views for b in _reports(r)]
    assert len(drawn) == bounces and drawn[0] >= 1
    if bounces > 1 and drawn[-1]:  # the last bounce added something: the image changed
        fewer, _ = make_renderer().render(pair(kind, bounces - 1))
        assert (_diff(img, fewer) > 8).sum() > 20


def test_how_deep_each_pair_goes(make_renderer):
    """What the pairs show: the facing mirrors reflect at every level, the 60° wedge three
    times, the mirrored corner twice (the third reflection would meet the back of a mirror)."""
    got = {}
    for kind in KINDS:
        r = make_renderer()
        r.render(pair(kind, 4))
        got[kind] = [b.views for b in _reports(r)]
    assert got["facing"] == [1, 1, 1, 1]
    assert got["angled"] == [2, 2, 2, 0]
    assert got["perpendicular"] == [2, 2, 0, 0]


def _level_two_region(make_renderer, frame_at):
    """Pixels a second bounce changes (the reflections seen in reflections)."""
    one, _ = make_renderer().render(frame_at(1))
    two, _ = make_renderer().render(frame_at(2))
    return _diff(one, two) > 8, two


@pytest.mark.parametrize("effect", ["shadow", "transparent"])
def test_shadows_and_transparency_two_bounces_deep(make_renderer, effect):
    """The floor's shadows and the transparent block are seen in the reflections of
    reflections (and match the reference there, as every pixel does)."""
    region, two = _level_two_region(make_renderer, lambda b: pair("facing", b))
    assert region.sum() > 300
    without, _ = make_renderer().render(pair("facing", 2), disabled=[effect])
    assert ((_diff(two, without) > 8) & region).sum() > 25, effect
    ref = reference.render(pair("facing", 2))
    c = compare(two, ref, region=region)
    assert c.compared > 200 and c.mismatch_fraction == 0.0, c



def _soft_pair(bounces: int):
    """The facing pair lit by an area light: the point light given a radius (SPEC "Soft
    shadows"), its penumbrae on the floor seen in the mirrors."""
    f = pair("facing", bounces)
    f.lights[0] = replace(f.lights[0], radius=0.35, samples=8)
    return f


def test_soft_shadows_two_bounces_deep(make_renderer):
    """Issues 14 and 15 together: an area light's penumbrae are seen in the reflections of
    reflections, and match the reference there (f counted per sample in every view)."""
    region, two = _level_two_region(make_renderer, _soft_pair)
    hard, _ = make_renderer().render(pair("facing", 2))
    assert ((_diff(two, hard) > 4) & region).sum() > 10  # the penumbra is in the level-2 view
    ref = reference.render(_soft_pair(2))
    c = compare(two, ref)
    assert c.compared > 0.6 * two.shape[0] * two.shape[1] and c.mismatch_fraction == 0.0, c


def test_only_the_last_mirrors_plane_clips(make_renderer):
    """A small A: the twice reflected rays pass beside it and see a ball behind A's plane
    (in front of B's), which no once reflected ray sees (the reference test's scene)."""
    behind = (2.5, 0.0, -1.0)
    frames = {b: facing_mirrors((192, 108), sizes=(2.0, 40.0), ball=behind, bounces=b)
              for b in (1, 2)}
    imgs = {b: make_renderer().render(f)[0] for b, f in frames.items()}
    for b, f in frames.items():
        c = compare(imgs[b], reference.render(f))
        assert c.mismatch_fraction == 0.0, (b, c)
    gone = {b: make_renderer().render(facing_mirrors((192, 108), sizes=(2.0, 40.0), ball=None,
                                                     bounces=b))[0] for b in (1, 2)}
    assert (_diff(imgs[2], gone[2]) > 20).sum() > 20  # the ball behind A, seen twice reflected
    assert not _diff(imgs[1], gone[1]).any()


@pytest.mark.parametrize("far", [100.0, 12.0, 8.0])
def test_nested_depth_range_head_on(make_renderer, far):
    """Two facing mirrors seen head-on: the unfolded mirror images lie at view depths 2, 6,
    10, 14: a level whose mirror lies beyond ``far`` shows the background, as the reference
    says."""
    f = facing_mirrors((64, 36), ball=None, bounces=4, far=far)
    img, _ = make_renderer().render(f)
    c = compare(img, reference.render(f))
    assert c.compared > 0.9 * 64 * 36 and c.mismatch_fraction == 0.0, c


def test_a_mirror_met_from_behind_at_level_two(make_renderer):
    f = facing_mirrors((96, 54), b_faces_a=False, bounces=2, eye=(1.5, 0.5, 2.5),
                       target=(-0.5, 0.0, 0.0))
    r = make_renderer()
    img, stats = r.render(f)
    c = compare(img, reference.render(f))
    assert c.mismatch_fraction == 0.0, c
    reason = next(p for p in stats.passes if p.name == "reflection").reason
    assert f"bounce 2: skipped, {REASON_NOTHING_INSIDE} (mirror seen from behind: " \
           "'B' in 'A'" in reason, reason


def _stack():
    """A at z = 0 facing the camera; behind the camera C (large) and D (small), both facing
    A, D right behind C as A's reflection sees them: D is hidden by C inside A's reflection."""
    rx = math3d.rotation_x(-math.pi / 2)
    items = [item("A", quad_mesh(8, 8), math3d.rotation_x(math.pi / 2), color=(0.3, 0.4, 0.8),
                  alpha=0.3, mirror=True),
             item("C", quad_mesh(3, 3), T([0, 0, 6]) @ rx, color=(0.8, 0.6, 0.2), alpha=0.4,
                  mirror=True),
             item("D", quad_mesh(1, 1), T([0, 0, 7]) @ rx, color=(0.2, 0.8, 0.3), alpha=0.4,
                  mirror=True),
             item("ball", sphere_mesh(0.4, 2), T([0.5, 0.0, 2.0]), color=(0.9, 0.2, 0.2))]
    f = facing_mirrors((96, 72), ball=None, bounces=4, eye=(0.3, 0.2, 5.0))
    f.items[:] = items
    return f


def test_skips_per_bounce_in_stats(make_renderer):
    """--stats says per bounce how many views were drawn and why others were not: off screen
    (behind the camera), hidden behind another mirror inside the reflection (the occlusion
    query: its region lies inside C's, and three bounces would be drawn inside it), and none
    of the skipped views is drawn."""
    f = _stack()
    probe = ViewProbe()
    r = make_renderer(passes=[*builtin_passes(), probe])
    img, stats = r.render(f)
    c = compare(img, reference.render(f))
    assert c.mismatch_fraction == 0.0, c
    reason = next(p for p in stats.passes if p.name == "reflection").reason
    assert reason.startswith(f"bounce 1: 1 view, 2 skipped ({REASON_OFF_SCREEN}: 'C', 'D'); "
                             f"bounce 2: 1 view, 1 skipped ({REASON_HIDDEN}: 'D' in 'A')"), reason
    # (at bounce 4, the last, D is not asked about: one empty view costs less than the query)
    assert [b.views for b in _reports(r)] == [1, 1, 1, 2]
    assert sorted(v.mirrors for v in probe.views) == [
        (), ("A",), ("A", "C"), ("A", "C", "A"), ("A", "C", "A", "C"), ("A", "C", "A", "D")]
    # without the query D's reflection is drawn, empty, and the image is the same
    refl = r.chain.pass_named("reflection")
    refl.occlusion_query = "never"
    probe.views.clear()
    same, _ = r.render(f)
    assert np.array_equal(img, same)
    assert ("A", "D") in {v.mirrors for v in probe.views}
    assert [b.views for b in _reports(r)] == [1, 2, 2, 4]


def test_a_mirror_outside_the_reflection_costs_nothing(make_renderer):
    """The polished floor of the barbershop cannot show the back mirror (behind the camera,
    and its image in the floor misses the floor): skipped without a draw."""
    f = build_frame(load_project(_barbershop()), size=(160, 90))
    f.passes.reflection.bounces = 2
    probe = ViewProbe()
    r = make_renderer(passes=[*builtin_passes(), probe])
    _, stats = r.render(f)
    reason = next(p for p in stats.passes if p.name == "reflection").reason
    assert f"{REASON_OUTSIDE}: 'mirror_back' in 'floor'" in reason, reason
    assert ("floor", "mirror_back") not in {v.mirrors for v in probe.views}
    # without the skips the view is drawn (into an empty stencil region): same image
    refl = r.chain.pass_named("reflection")
    img, _ = r.render(f)
    refl.skip_unseen = False
    probe.views.clear()
    loose, _ = r.render(f)
    assert ("floor", "mirror_back") in {v.mirrors for v in probe.views}
    assert np.array_equal(img, loose)


def _barbershop():
    return Path(__file__).resolve().parents[2] / "projects" / "barbershop.json"


def test_barbershop_project(make_renderer):
    """The bundled project shows three bounces and matches the reference."""
    project = load_project(_barbershop())
    assert project.passes.reflection.bounces == 3
    f = build_frame(project, size=(192, 108))
    r = make_renderer()
    img, stats = r.render(f)
    assert all(b.views for b in _reports(r)) and len(_reports(r)) == 3
    c = compare(img, reference.render(f))
    assert c.mismatch_fraction < 0.001, c  # SPEC: sorted transparency may interleave


@pytest.mark.parametrize("target", [{"samples": 4}, {"depth": "depth32f"}], ids=["msaa", "depth32f"])
def test_bounces_with_msaa_and_a_float_depth_buffer(make_renderer, target):
    """The levels are per sample with MSAA (interior pixels still match), and the depth format
    does not matter to them."""
    frame = pair("angled", 3)
    img, _ = make_renderer(**target).render(frame)
    c = compare(img, reference.render(frame))
    assert c.mismatch_fraction < (0.01 if "samples" in target else 1e-9), c

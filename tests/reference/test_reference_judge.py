"""The physical light model judged by an independent direct-light tracer (``tracer``, written
from docs/image.md's rules, no code of ``planefx.reference``): the reference and GL must be
within 2/255 on at least 99.5 % of the non-edge pixels of random scenes (``randscenes``) and of
every bundled project switched to the physical model. The tracer itself is first checked
against the floor worked out by hand (``physscenes``)."""
from __future__ import annotations

import copy
from dataclasses import replace

import numpy as np
import pytest

from planefx import reference
from planefx.api import load_frame
from judge import BAR, judge, scene_frame, worst
from physscenes import (box, expected_floor, floor, floor_points, frame, project, sheet,
                        through_box, through_sheet)
import randscenes
import tracer

SEEDS = range(36)
#: GL against the tracer on these (4 and 5 with casters whose texels are glass): the first
#: nine but seed 7, whose transparent objects interleave along a ray (``sort`` = "sorted":
#: 99.23 %; exact with "depth_peel")
GL_SEEDS = [0, 1, 2, 3, 4, 5, 6, 8]
BUNDLED = ["shadow", "soft", "mirror", "transparency", "opaque", "showcase", "barbershop",
           "physical", "gallery", "plugins"]
LAMP = {"name": "lamp", "position": [0.4, 3.0, 0.3, 1], "intensity": 6.0}


def textured_glass_scene(filter_="linear", alpha=1.0):
    """A floor under a sheet of alpha ``alpha`` whose texture's texels have alpha 0.2–0.8."""
    sh = sheet("glass", 1.0, 0.7, alpha=alpha)
    sh["material"].update(texture=randscenes.GLASS_TEXTURE, filter=filter_)
    return frame(project([floor(), sh], [LAMP]))


def assert_all(verdicts):
    bad = [v for v in verdicts if not v.ok]
    print("\nworst:\n" + worst(verdicts))
    assert not bad, "\n".join(str(v) for v in bad)


def test_the_tracer_computes_the_floor_worked_out_by_hand():
    glass = ("box", (-0.5, 0.8, -0.5), (0.5, 1.4, 0.5), 0.4)
    pane = ("sheet", 1.6, 0.4, 0.5)
    sun = {"name": "sun", "position": [0.5, 2.0, 0.3, 0], "color": [0.3, 0.5, 1],
           "intensity": 0.8}
    f = frame(project([floor(), box("glass", glass[1], glass[2], alpha=0.4),
                       sheet("pane", 1.6, 0.4, alpha=0.5)], [LAMP, sun]))
    got = tracer.trace(f)
    p = floor_points(f)
    on = np.isfinite(p[:, 0]) & (np.abs(p[:, 0]) < 2.9) & (np.abs(p[:, 2]) < 2.9)
    eye = np.asarray(f.camera.eye, float)
    seen = ~(through_box(p, eye, np.array(glass[1]), np.array(glass[2]), False)
             | through_sheet(p, eye, 1.6, 0.4, False))
    on &= seen & got.interior().ravel()
    assert on.sum() > 3000
    want = expected_floor(f, p[on], [glass, pane])
    assert np.abs(got.rgb.reshape(-1, 3)[on] - want).max() < 1e-9


def test_the_judge_catches_a_textured_glass_caster_cast_as_opaque():
    """The judge is not the reference in disguise: the reference's old image of a caster
    whose texels are glass (cast as opaque) fails it."""
    f = textured_glass_scene()
    ref = reference.render(f)
    opaque = copy.deepcopy(f)
    opaque.items[1].texture = None  # a plain sheet of alpha 1: fully opaque to light
    v = judge("opaque sheet", f, reference.render(opaque).to_uint8(), ref)
    assert v.within < 0.99 and v.max_diff > 50


def test_random_scenes_reference_against_the_tracer():
    assert_all([judge(f"seed {s}", scene_frame(s)) for s in SEEDS])


@pytest.mark.parametrize("filter_", ["linear", "nearest"])
@pytest.mark.parametrize("alpha", [1.0, 0.6])
def test_a_textured_glass_caster_lets_its_texels_light_through(filter_, alpha):
    f = textured_glass_scene(filter_, alpha)
    v = judge("textured glass", f)
    assert v.ok and v.max_diff <= 2, v
    assert v.compared > 0.8 * f.camera.size_px[0] * f.camera.size_px[1]


def test_every_bundled_project_in_the_physical_model(projects_dir):
    verdicts = []
    for name in BUNDLED:
        _, f = load_frame(projects_dir / f"{name}.json", randscenes.SIZE)
        verdicts.append(judge(name, replace(f, light_model="physical")))
    assert_all(verdicts)


def test_gl_against_the_tracer(make_renderer):
    r = make_renderer(samples=0)
    verdicts = []
    for s in GL_SEEDS:
        f = scene_frame(s)
        verdicts.append(judge(f"seed {s} GL", f, r.render(copy.deepcopy(f))[0]))
    assert_all(verdicts)


def test_gl_textured_glass_caster(make_renderer):
    f = textured_glass_scene()
    v = judge("textured glass GL", f, make_renderer(samples=0).render(copy.deepcopy(f))[0])
    assert v.ok, v


def test_gl_depth_peel_of_a_textured_glass_twice(make_renderer):
    f = textured_glass_scene(alpha=0.5)
    f.passes.transparent.sort = "depth_peel"
    f.items[1].casts_shadow = False  # only the peeling is judged here
    r = make_renderer(samples=0)
    verdicts = [judge(f"depth_peel frame {i}", f, r.render(copy.deepcopy(f))[0])
                for i in range(2)]
    assert_all(verdicts)


#: random scenes (at judge.py's size) whose glass objects interleave along a ray: sorted by
#: object, GL falls just under the bar there; the physical model's default order (auto)
#: peels them
INTERLEAVING_SEEDS = [7, 29, 80]


@pytest.mark.parametrize("seed", INTERLEAVING_SEEDS)
def test_gl_default_order_where_glass_interleaves(make_renderer, seed):
    f = scene_frame(seed, size=(160, 90), samples=16)
    assert f.passes.transparent.sort == "auto"
    r = make_renderer(samples=0)
    img, stats = r.render(copy.deepcopy(f))
    report = next(p for p in stats.passes if p.name == "transparent")
    assert report.reason.startswith("auto: depth_peel ("), report.reason
    v = judge(f"seed {seed} GL", f, img)
    assert v.ok and v.max_diff <= 2, v
    f.passes.transparent.sort = "sorted"
    v = judge(f"seed {seed} GL sorted", f, r.render(copy.deepcopy(f))[0])
    assert not v.ok, v  # the explicit setting keeps its meaning (and its departure)

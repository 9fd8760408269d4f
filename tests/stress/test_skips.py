"""Skip what a scene doesn't need: the stats name every skipped pass with its reason, and
per-object work is not done for fully transparent objects, invisible mirrors and shadows that
fall outside the view (counted at ScenePainter.draw_batch, the one place scene geometry is drawn).
Every image is still checked against the reference: skipping must change no pixel. The
timing side (<= 1.05x the opaque pass alone) is benchmarks/bench_skip.py.
"""
from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest

from planefx import reference
from planefx.editor.build import build_frame
from planefx.editor.project import load_project
from pixels import compare
from stress import scenes

ROOT = Path(__file__).resolve().parents[2]


def counting(renderer) -> Counter:
    """Count draws per item name through ``renderer``'s scene painter (real draws, counted at
    ``draw_batch``, which every draw goes through: an item drawn within a batch counts once)."""
    painter = renderer.chain.painter
    counts: Counter = Counter()
    draw_batch = painter.draw_batch

    def counted_batch(items, view, **kw):
        counts.update(it.name for it in items)
        return draw_batch(items, view, **kw)

    painter.draw_batch = counted_batch
    return counts


def render_checked(renderer, frame):
    image, stats = renderer.render(frame)
    c = compare(image, reference.render(frame))
    assert c.mismatch_fraction == 0.0, str(c)
    return {p.name: p for p in stats.passes}


def test_opaque_project_skips_every_other_pass_with_reasons(make_renderer):
    frame = build_frame(load_project(ROOT / "projects" / "opaque.json"), size=(128, 72))
    r = make_renderer()
    counts = counting(r)
    passes = render_checked(r, frame)
    assert passes["opaque"].ran
    assert (passes["reflection"].ran, passes["reflection"].reason) == (False, "no mirrors")
    assert (passes["shadow"].ran, passes["shadow"].reason) == (False, "no shadow receivers")
    assert (passes["transparent"].ran, passes["transparent"].reason) == (
        False, "no transparent objects")
    assert all(n == 1 for n in counts.values()) and len(counts) == len(frame.items)


def test_disabled_in_project_and_on_command_line_are_reported(make_renderer):
    doc = scenes.showcase_like()
    doc["passes"] = {"shadow": {"enabled": False}}
    frame = scenes.frame_of(doc)
    image, stats = make_renderer().render(frame, disabled=("transparent",))
    passes = {p.name: p for p in stats.passes}
    assert passes["shadow"].reason == "disabled in the project" and not passes["shadow"].ran
    assert passes["transparent"].reason == "disabled on the command line"
    assert passes["reflection"].ran


def _with(doc, name, **changes):
    for o in doc["objects"]:
        if o["name"] == name:
            for k, v in changes.items():
                if k in ("alpha", "color"):
                    o["material"][k] = v
                else:
                    o[k] = v
    return doc


def test_fully_transparent_object_is_not_drawn(make_renderer):
    """alpha 0: the transparent pass draws nothing of it (the report names it); it still
    casts its shadow (SPEC: transparent objects cast full shadows)."""
    doc = scenes.showcase_like(mirror=False)
    doc["objects"].append(dict(doc["objects"][-1], name="ghost",
                               material={"color": [1, 0, 0], "alpha": 0.0},
                               transform={"translation": [-1.0, 1.0, 2.0]}))
    frame = scenes.frame_of(doc)
    r = make_renderer()
    counts = counting(r)
    passes = render_checked(r, frame)
    assert "ghost" in (passes["transparent"].reason or "")
    assert counts["glass"] >= 2  # its faces (one or two draws), its shadow
    assert counts["ghost"] == 1  # its shadow only


def test_only_invisible_transparent_objects_skip_the_pass(make_renderer):
    doc = _with(scenes.showcase_like(mirror=False), "glass", alpha=0.0)
    r = make_renderer()
    counts = counting(r)
    passes = render_checked(r, scenes.frame_of(doc))
    assert not passes["transparent"].ran and "alpha 0" in passes["transparent"].reason
    assert counts["glass"] == 1  # the shadow


@pytest.mark.parametrize("case,why", [
    ("opaque", "alpha is 1"),
    ("behind", "behind"),
    ("off_screen", "off screen"),
])
def test_invisible_mirror_reflects_nothing(make_renderer, case, why):
    """An opaque mirror, one seen from behind and one off screen: no reflected scene is drawn
    (every other object is drawn once by the opaque pass, once for its shadow)."""
    doc = scenes.showcase_like(transparent=False)
    if case == "opaque":
        _with(doc, "mirror", alpha=1.0)
    elif case == "behind":
        next(o for o in doc["objects"] if o["name"] == "mirror")["transform"]["rotation_deg"] = \
            [-90.0, 0.0, 0.0]
    else:
        next(o for o in doc["objects"] if o["name"] == "mirror")["transform"]["translation"] = \
            [40.0, 1.5, -3.0]
    r = make_renderer()
    counts = counting(r)
    passes = render_checked(r, scenes.frame_of(doc))
    assert not passes["reflection"].ran and why in passes["reflection"].reason
    assert counts["crate"] == 2 and counts["ball"] == 2


def test_visible_mirror_draws_the_scene_again(make_renderer):
    """The counterpart of the above: a visible mirror redraws the other objects."""
    r = make_renderer()
    counts = counting(r)
    passes = render_checked(r, scenes.frame_of(scenes.showcase_like(transparent=False)))
    assert passes["reflection"].ran
    assert counts["crate"] > 2 and counts["ball"] > 2


def test_shadow_outside_the_view_is_not_drawn(make_renderer):
    """A box 30 units to the side under its own light: its shadow is off screen, so the shadow
    pass does not draw it (the report says so), while the ball's shadow is drawn."""
    doc = scenes.showcase_like(mirror=False, transparent=False)
    doc["objects"][0]["mesh"]["size"] = [80, 80]
    next(o for o in doc["objects"] if o["name"] == "crate")["transform"]["translation"] = \
        [-30.0, 0.5, 12.0]
    r = make_renderer()
    counts = counting(r)
    passes = render_checked(r, scenes.frame_of(doc))
    assert passes["shadow"].ran
    assert "crate casts its shadow outside the view" in passes["shadow"].reason
    assert counts["crate"] == 1 and counts["ball"] == 2

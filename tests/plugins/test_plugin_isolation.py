"""Broken plugins are disabled with a clear reason, and the frame is the frame without them,
byte for byte; the GL state is back at the baseline (checked by ``make_renderer``)."""
from __future__ import annotations

import re

import moderngl
import numpy as np
import pytest

from planefx.passes import gl
from planefx.passes.base import Pass, STENCIL_PLUGIN_BITS
from planefx.passes.glstate import GLState, Stencil
from planefx.passes.opaque import OpaquePass
from planefx.passes.plugin import PluginPass
from plugscenes import BOX, FLOOR, SPHERE, bundled_passes, frame

RED = (1.0, 0.0, 0.0, 1.0)


class RaisesInDraw(PluginPass):
    name = "raises_in_draw"

    def draw(self, rc, frame, view):
        rc.apply(GLState(depth_test=False), view)
        rc.painter.fill(RED)  # pixels drawn before the failure must not survive
        raise RuntimeError("boom")


class RaisesInSetup(PluginPass):
    name = "raises_in_setup"

    def setup(self, rc):
        rc.ctx.program(vertex_shader="#version 330\nvoid main() { gl_Position = nope; }")

    def draw(self, rc, frame, view):
        raise AssertionError("never drawn")


class LeaksThroughModernGL(PluginPass):
    name = "leaks_moderngl"

    def draw(self, rc, frame, view):
        rc.ctx.enable(moderngl.CULL_FACE)
        rc.painter.fill(RED)


class LeaksThroughRawGL(PluginPass):
    name = "leaks_raw_gl"

    def draw(self, rc, frame, view):
        gl.glEnable(gl.SCISSOR_TEST)
        gl.glScissor(0, 0, 10, 10)


class RaisesInSkipReason(PluginPass):
    name = "raises_in_skip_reason"

    def skip_reason(self, frame):
        return frame.no_such_field

    def draw(self, rc, frame, view):
        raise AssertionError("never drawn")


CASES = [
    (RaisesInDraw, r"^disabled: raised RuntimeError: boom \(at .*test_plugin_isolation\.py:\d+\)$"),
    (RaisesInSetup, r"^disabled: setup failed: raised Error: GLSL Compiler failed / [^\n]*nope"
                    r"[^\n]* \(at .*test_plugin_isolation\.py:\d+\)$"),
    (LeaksThroughModernGL, r"^disabled: left GL state changed: cull='back'$"),
    (LeaksThroughRawGL, r"^disabled: left GL state changed: scissor=\(0, 0, 10, 10\)$"),
    (RaisesInSkipReason, r"^disabled: raised AttributeError: .*no_such_field"),
]


@pytest.mark.parametrize("cls, reason", CASES, ids=[c.__name__ for c, _ in CASES])
def test_broken_plugin_is_disabled_and_changes_no_pixel(make_renderer, cls, reason):
    fr = frame([FLOOR, BOX, SPHERE])
    clean, _ = make_renderer().render(fr)
    disabled = []
    r = make_renderer(extra_passes=[cls()], on_disable=lambda n, why: disabled.append((n, why)))
    img, stats = r.render(fr)
    rep = {p.name: p for p in stats.passes}[cls.name]
    assert not rep.ran
    assert re.search(reason, rep.reason, flags=re.S), rep.reason
    assert [n for n, _ in disabled] == [cls.name]
    assert np.array_equal(img, clean)
    img2, stats2 = r.render(fr)  # stays disabled, says so, still the clean frame
    assert np.array_equal(img2, clean)
    assert {p.name: p for p in stats2.passes}[cls.name].reason == rep.reason
    assert len(disabled) == 1


def test_good_plugins_keep_running_beside_a_broken_one(make_renderer):
    fr = frame([FLOOR, BOX, SPHERE], plugins={"outline": {"objects": ["box"]},
                                              "fog": {"density": 0.2}})
    good, _ = make_renderer(extra_passes=bundled_passes(fr)).render(fr)
    img, stats = make_renderer(extra_passes=[*bundled_passes(fr), RaisesInDraw()]).render(fr)
    assert np.array_equal(img, good)
    ran = {p.name: p.ran for p in stats.passes}
    assert ran["fog"] and ran["outline"] and not ran["raises_in_draw"]


class Mirrorish(Pass):
    """A trusted pass that redraws the scene's in-reflection passes, as the reflection pass does."""

    name = "mirrorish"
    after = ("opaque",)

    def draw(self, rc, frame, view):
        rc.draw_scene(frame, view)


class RaisesInReflection(PluginPass):
    name = "raises_in_reflection"
    in_reflections = True
    calls = 0

    def draw(self, rc, frame, view):
        type(self).calls += 1
        if type(self).calls == 2:  # fine in the main view, fails inside the "reflection"
            raise ValueError("bad mirror")


def test_failure_inside_another_pass_draw_scene(make_renderer):
    fr = frame([FLOOR, BOX])
    clean, _ = make_renderer(passes=[OpaquePass(), Mirrorish()]).render(fr)
    r = make_renderer(passes=[OpaquePass(), Mirrorish()], extra_passes=[RaisesInReflection()])
    img, stats = r.render(fr)
    rep = {p.name: p for p in stats.passes}
    assert rep["mirrorish"].ran
    assert rep["raises_in_reflection"].reason.startswith("disabled: raised ValueError: bad mirror")
    assert np.array_equal(img, clean)


class StencilLeftovers(Pass):
    """Trusted check: paints red wherever a plugin stencil bit is still set."""

    name = "stencil_leftovers"
    after = ("fog", "outline")

    def draw(self, rc, frame, view):
        rc.apply(GLState(depth_test=False, stencil=Stencil(func="!=", ref=0,
                                                           mask=STENCIL_PLUGIN_BITS)), view)
        rc.painter.fill(RED)


def test_bundled_plugins_leave_their_stencil_bits_at_zero(make_renderer):
    fr = frame([FLOOR, BOX, SPHERE], plugins={"outline": {"objects": ["box", "sphere"]},
                                              "fog": {"density": 0.2}})
    from planefx.passes.builtin import builtin_passes
    r = make_renderer(passes=[*builtin_passes(), StencilLeftovers()],
                      extra_passes=bundled_passes(fr))
    with_check, stats = r.render(fr)
    assert all(p.ran for p in stats.passes if p.name in ("fog", "outline", "stencil_leftovers"))
    without, _ = make_renderer(extra_passes=bundled_passes(fr)).render(fr)
    assert np.array_equal(with_check, without)

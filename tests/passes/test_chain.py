"""The chain: order, skips, timing, and the GL state it leaves between passes (real GL)."""
from __future__ import annotations

import numpy as np
import pytest

from planefx.passes.base import Pass
from planefx.passes.chain import ChainError, order_passes
from planefx.passes.glstate import BASELINE, Blend, GLState, Stencil, read_back
from planefx.passes.builtin import BUILTIN_PASS_NAMES, builtin_passes

from glscenes import box_item, frame_of, quad_item


class Named(Pass):
    def __init__(self, name, after=(), before=()):
        super().__init__()
        self.name, self.after, self.before = name, tuple(after), tuple(before)


def names(passes):
    return [p.name for p in passes]


def test_order_keeps_given_order_and_moves_only_as_constraints_demand():
    ps = [Named("a"), Named("b"), Named("c", before=("a",)), Named("d", after=("b",))]
    assert names(order_passes(ps)) == ["c", "a", "b", "d"]


@pytest.mark.parametrize("bad, match", [
    ([Named("a"), Named("a")], "duplicate"),
    ([Named("a", after=("zzz",))], "unknown pass 'zzz'"),
    ([Named("a", after=("b",)), Named("b", after=("a",))], "cyclic"),
])
def test_order_rejects_bad_chains(bad, match):
    with pytest.raises(ChainError, match=match):
        order_passes(bad)


def test_builtin_chain_order_comes_from_the_declarations():
    """The reflected scene is drawn first (the reflection pass declares ``before opaque``), the
    shadows after the surfaces they darken, transparency over everything opaque."""
    ordered = names(order_passes(builtin_passes()))
    assert sorted(ordered) == sorted(BUILTIN_PASS_NAMES)
    assert ordered == ["reflection", "opaque", "shadow", "transparent"]
    for p in builtin_passes():
        for before in p.after:
            assert ordered.index(before) < ordered.index(p.name)
        for after in p.before:
            assert ordered.index(p.name) < ordered.index(after)


class Probe(Pass):
    """Records the driver's GL state (glGet) when the chain reaches it."""

    def __init__(self, name, log):
        super().__init__()
        self.name, self.log = name, log

    def draw(self, rc, frame, view):
        self.log.append((self.name, read_back()))


class Dirty(Pass):
    """A trusted pass that sets a lot of state through rc.apply and returns without undoing it."""

    name = "dirty"

    def draw(self, rc, frame, view):
        rc.apply(GLState(depth_test=False, depth_write=False, color_write=(True, False, True, False),
                         blend=Blend(), cull="front", front_face="cw",
                         stencil=Stencil("==", 3, 0x0F, "keep", "zero", "replace", 0x0F),
                         polygon_offset=(-2.0, -1.0), clip_distances=2, scissor=(1, 2, 30, 20)))
        assert read_back() != BASELINE


def test_state_is_baseline_after_every_pass(make_renderer):
    log = []
    chain = []
    for p in [*builtin_passes(), Dirty()]:
        chain += [p, Probe(f"after-{p.name}", log)]
    r = make_renderer(passes=chain)
    frame = frame_of([quad_item(mirror=True, alpha=0.5), quad_item("recv", at=(0, -0.01, 0), size=8,
                      receiver=True), box_item(), box_item("glass", at=(1, 0.5, 1), alpha=0.5)])
    r.render(frame)
    assert [n for n, _ in log] == [f"after-{n}" for n in (*BUILTIN_PASS_NAMES, "dirty")]
    for name, state in log:
        assert state == BASELINE, name


def test_skipped_pass_is_reported_with_reason(make_renderer):
    r = make_renderer()
    _, stats = r.render(frame_of([box_item()]))
    by = {p.name: p for p in stats.passes}
    assert by["opaque"].ran and by["opaque"].ms > 0
    assert not by["reflection"].ran and by["reflection"].reason
    assert not by["transparent"].ran and "no transparent" in by["transparent"].reason
    _, stats = r.render(frame_of([box_item()]), disabled=["opaque"])
    assert {p.name: p for p in stats.passes}["opaque"].reason == "disabled on the command line"


def test_stats_shape_and_injected_clock(make_renderer):
    ticks = iter(np.arange(0, 1000, 0.001))
    r = make_renderer(clock=lambda: next(ticks))
    _, stats = r.render(frame_of([box_item()]), repeat=3)
    doc = stats.as_json()
    assert set(doc) == {"width", "height", "frame_ms", "light_model", "passes", "problems"}
    assert (doc["width"], doc["height"], doc["light_model"]) == (96, 72, "seed")
    assert all(set(p) == {"name", "ran", "ms", "reason"} for p in doc["passes"])
    opaque = next(p for p in doc["passes"] if p["name"] == "opaque")
    assert opaque["ms"] == pytest.approx(1.0)  # one injected tick per clock read: 1 ms


def test_msaa_target_renders_and_resolves(make_renderer):
    r = make_renderer(samples=4)
    img, _ = r.render(frame_of([box_item()]))
    assert img.shape == (72, 96, 3) and img.max() > 100


def test_background_only_frame(make_renderer):
    r = make_renderer()
    img, stats = r.render(frame_of([], background=(0.2, 0.4, 0.6)))
    assert (img == np.floor(255 * np.array([0.2, 0.4, 0.6]) + 0.5)).all()
    assert {p.name: p.ran for p in stats.passes}["opaque"] is False


def test_passes_are_timed_on_a_sample_of_frames(make_renderer, monkeypatch):
    """A glFinish per pass only on the first two frames of a set of passes (and target size)
    and then on one frame in ``pass_timing_every``; the frames in between report the last
    times measured."""
    from planefx.passes import gl
    finishes = []
    real = gl.glFinish
    monkeypatch.setattr(gl, "glFinish", lambda: (finishes.append(1), real())[1])
    r = make_renderer()
    r.chain.pass_timing_every = 4
    frame = frame_of([box_item()])
    per_frame = []
    for _ in range(8):
        before = len(finishes)
        _, stats = r.render(frame)
        per_frame.append(len(finishes) - before)
        assert {p.name: p.ms > 0 for p in stats.passes if p.ran} == {"opaque": True}
    assert [n > 0 for n in per_frame] == [True, True, False, False, False, True, False, False]
    r.render(frame, disabled=["opaque"])  # another set of passes: timed again at once
    before = len(finishes)
    r.render(frame)
    assert len(finishes) > before
    r.render(frame)
    r.render(frame)
    before = len(finishes)
    r.render(frame.with_size((48, 36)))  # another target size
    assert len(finishes) > before


class Mark(Pass):
    """Logs its name when drawn; ``skip``: says the frame does not need it."""

    def __init__(self, name, log, skip=False):
        super().__init__()
        self.name, self.log, self.skip = name, log, skip

    def skip_reason(self, frame):
        return "not needed" if self.skip else None

    def draw(self, rc, frame, view):
        self.log.append(self.name)


def test_a_new_view_flushes_once_after_the_first_pass_that_runs(make_renderer, monkeypatch):
    """A frame of a new view (its first, a moved camera, another size) flushes once, right
    after the first pass that ran (a skipped one does not count), timed frames or not: llvmpipe
    rasterizes it while the later passes work the view out. A repeated view does not flush.
    The image is the one drawn without the flush, and the reference renderer's."""
    from dataclasses import replace
    from planefx.passes import gl
    log = []
    real = gl.glFlush
    monkeypatch.setattr(gl, "glFlush", lambda: (log.append("flush"), real())[1])
    r = make_renderer(passes=[Mark("skipped", log, skip=True), Mark("a", log), Mark("b", log)])
    r.chain.pass_timing_every = 3
    frame = frame_of([box_item()])
    moved = replace(frame, camera=replace(frame.camera, eye=frame.camera.eye + 0.01))
    for f, flushes in [(frame, True), (frame, False), (frame, False), (moved, True),
                       (moved, False), (frame.with_size((48, 36)), True), (frame, True)]:
        log.clear()
        r.render(f)
        assert log == (["a", "flush", "b"] if flushes else ["a", "b"])
    frame = frame_of([quad_item(mirror=True, alpha=0.5), box_item(),
                      box_item("glass", at=(1, 0.5, 1), alpha=0.5)])
    flushed, _ = make_renderer().render(frame)
    monkeypatch.setattr(gl, "glFlush", lambda: None)
    unflushed, _ = make_renderer().render(frame)
    assert (flushed == unflushed).all()
    from planefx import reference
    from pixels import compare
    assert compare(flushed, reference.render(frame)).mismatch_fraction == 0.0

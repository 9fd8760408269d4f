"""The render chain: orders passes, skips what a frame does not need, applies and restores GL
state around every pass, times each one, and isolates passes that misbehave.

One frame: bind and clear the target (colour to the background, depth 1, stencil 0), then each
pass in order; after each, the baseline :data:`~passes.glstate.BASELINE` is restored. A pass that
is not *trusted* (plugins) is checked after it runs: if it raised, or left GL state different
from the baseline (read back with glGet; the pixel store and bindings of
:mod:`passes.bindings` too, set to their baseline before it draws), it is disabled for good
with the reason in its report and ``stats.problems``, and the frame is drawn again without
it, so its failure costs one frame's time and changes no pixel. One that damaged the frame
target (deleted or detached its GL objects) is disabled the same way and the frame drawn
into a new target (:class:`TargetLost`, which the Renderer handles). Its code runs contained (:mod:`passes.containment`: a time budget per call,
exits and every exception stopped at the boundary) and sees the frame read-only
(:mod:`passes.readonly`).
"""
from __future__ import annotations

import functools
import inspect
import statistics
import time
from dataclasses import dataclass, field, replace
from typing import Callable, Iterable

from . import bindings, gl
from .base import Pass, RenderContext, View
from .containment import Containment, PluginFailure
from .frame import Frame
from .glstate import BASELINE, GLState, read_back, read_target_binding
from .lit import ScenePainter
from .postread import FrameReads, check_declaration
from .readonly import read_only
from .target import FrameTarget
from .tracker import StateTracker, srgb_on


class ChainError(ValueError):
    """The passes cannot form a chain (unknown or duplicate names, cyclic order)."""


class _Restart(BaseException):
    """An untrusted pass failed (and is now disabled): draw the frame again without it.
    A BaseException so that a trusted pass calling ``rc.draw_scene`` does not swallow it."""


class TargetLost(_Restart):
    """An untrusted pass damaged the frame target (deleted or detached its GL objects) and is
    now disabled: the frame is drawn again without it into a new target (the Renderer's)."""


@dataclass
class PassReport:
    """One pass in one frame: ``ran``, its time in ms (glFinish-bounded wall time) and, when it
    did not run or skipped part of its work, the ``reason``."""

    name: str
    ran: bool
    ms: float = 0.0
    reason: str | None = None

    def as_json(self) -> dict:
        return {"name": self.name, "ran": self.ran, "ms": round(self.ms, 4), "reason": self.reason}


def order_passes(passes: Iterable[Pass]) -> list[Pass]:
    """Passes in chain order: the given order, moved only as ``after``/``before`` demand."""
    passes = list(passes)
    names = [p.name for p in passes]
    for p in passes:
        if not p.name:
            raise ChainError(f"pass {type(p).__name__} has no name")
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        raise ChainError(f"duplicate pass names: {sorted(dup)}")
    deps: dict[str, set[str]] = {n: set() for n in names}
    for p in passes:
        for other in (*p.after, *p.before):
            if other not in deps:
                raise ChainError(f"pass {p.name!r} is ordered against unknown pass {other!r}; "
                                 f"known: {names}")
        deps[p.name].update(p.after)
        for other in p.before:
            deps[other].add(p.name)
    by_name = {p.name: p for p in passes}
    ordered: list[Pass] = []
    state: dict[str, str] = {}  # name -> "visiting" | "done"

    def place(p: Pass) -> None:
        if state.get(p.name) == "done":
            return
        if state.get(p.name) == "visiting":
            raise ChainError(f"cyclic pass order through {p.name!r}")
        state[p.name] = "visiting"
        for dep in [n for n in names if n in deps[p.name]]:
            place(by_name[dep])
        state[p.name] = "done"
        ordered.append(p)

    for p in passes:
        place(p)
    return ordered


@dataclass
class FrameStats:
    width: int
    height: int
    frame_ms: float
    passes: list[PassReport] = field(default_factory=list)
    #: what went wrong with the plugin passes the project names, one line each: those
    #: disabled for misbehaving (set-up, draw...), and (from the API) what finding them found
    problems: list[str] = field(default_factory=list)
    #: of a median over repeated frames: the first frame's ms (a cold renderer's includes
    #: compiling shaders) and the median of the others (None: one frame)
    first_ms: float | None = None
    warm_ms: float | None = None
    #: the frame's light model ("seed" or "physical")
    light_model: str = "seed"

    def as_json(self) -> dict:
        return {"width": self.width, "height": self.height, "frame_ms": round(self.frame_ms, 4),
                "light_model": self.light_model,
                "passes": [p.as_json() for p in self.passes], "problems": list(self.problems)}

    @staticmethod
    def median(runs: list["FrameStats"]) -> "FrameStats":
        """Per-field median over repeated frames of the same chain; of one frame, its own
        stats with ``first_ms`` set (the chain makes a frame's stats for that frame alone)."""
        first = runs[0]
        if len(runs) == 1:
            first.first_ms = first.frame_ms
            return first
        reports = []
        for i, rep in enumerate(first.passes):
            ms = statistics.median(r.passes[i].ms for r in runs)
            reports.append(PassReport(rep.name, rep.ran, ms, runs[-1].passes[i].reason))
        warm = statistics.median(r.frame_ms for r in runs[1:])
        return FrameStats(first.width, first.height,
                          statistics.median(r.frame_ms for r in runs), reports,
                          list(runs[-1].problems), first_ms=first.frame_ms, warm_ms=warm,
                          light_model=first.light_model)


class Chain:
    """Runs ``passes`` (ordered by :func:`order_passes`) into a :class:`FrameTarget`.

    ``trusted`` names the passes whose state hygiene is not checked (the built-ins, which only
    change state through ``rc.apply``). ``clock`` returns seconds (injectable for tests).
    The others run contained: ``plugin_seconds`` per call, then ``on_stuck(name, what)``
    for a call that cannot be interrupted (:class:`passes.containment.Containment`).

    Per-pass times are glFinish-bounded, and a glFinish per pass costs what the rasterizer
    threads would otherwise overlap (most of a tiny frame, 12 % of the editor's). So passes
    are timed on one frame in ``pass_timing_every``, and on the first two frames whenever the
    set of passes that run, the target's size or its samples change (the first one may include
    compiling llvmpipe's state variants); the frames in between report the last times measured
    (a display refreshed every 16 frames; a tool comparing across changed frames sets it to 1).
    ``frame_ms`` is measured on every frame. A frame of a new view (a moving camera) flushes
    after its first pass: llvmpipe rasterizes it while the others work the new view out.
    """

    def __init__(self, ctx, passes: Iterable[Pass], *, trusted: Iterable[str] | None = None,
                 clock: Callable[[], float] = time.perf_counter,
                 on_disable: Callable[[str, str], None] | None = None,
                 plugin_seconds: float = 10.0,
                 on_stuck: Callable[[str, str], None] | None = None,
                 pass_timing_every: int = 16):
        self.ctx = ctx
        self.passes = order_passes(passes)
        for p in self.passes:
            check_declaration(p)
        self.reads = FrameReads()  # the frame's copies for passes that read it
        self._reading = any(p.reads for p in self.passes)  # else no pass needs them
        self.trusted = set(p.name for p in self.passes) if trusted is None else set(trusted)
        self.clock = clock
        self.on_disable = on_disable
        self.painter = ScenePainter(ctx)
        self.tracker = StateTracker()
        self.broken: dict[str, str] = {}  # pass name -> why it was disabled
        self._ready: set[str] = set()
        self.containment = Containment(seconds=plugin_seconds, passthrough=(_Restart,),
                                       on_stuck=on_stuck)
        self._read_only: tuple[Frame, Frame] | None = None  # (frame, its read-only view)
        if pass_timing_every < 1:
            raise ValueError(f"pass_timing_every must be >= 1, not {pass_timing_every!r}")
        self.pass_timing_every = pass_timing_every
        self._untimed = 0  # frames since passes were last timed
        self._pass_ms: dict[str, float] = {}  # the last time measured per pass
        self._timed_set = None  # (passes that ran, size, samples) when timing last restarted
        self._timed_count = 0  # frames timed since
        self._clean = False  # GL state is known to be the baseline (a frame completed)
        self._flushed_view = None  # the last frame's main view's draw_key

    def pass_named(self, name: str) -> Pass:
        for p in self.passes:
            if p.name == name:
                return p
        raise KeyError(name)

    def _context(self, target: FrameTarget) -> RenderContext:
        return RenderContext(self.ctx, target, self.painter, self.tracker.apply)

    def setup(self, target: FrameTarget) -> None:
        """Compile every pass not yet set up (excluded from frame timings)."""
        for p in self.passes:
            if p.name in self._ready or p.name in self.broken:
                continue
            self._clean = False
            try:
                self._run(p, "setup", p.setup, self._context(target))
                self._ready.add(p.name)
            except PluginFailure as e:
                self._disable(p, f"setup failed: {e.reason}")
            self._check_target(p, target, "setup failed: ")

    def _disable(self, p: Pass, why: str) -> None:
        self.broken[p.name] = why
        self._clean = False
        if self.on_disable is not None:
            self.on_disable(p.name, why)

    def _active(self, frame: Frame, disabled: set[str], target: FrameTarget
                ) -> list[tuple[Pass, str | None]]:
        """(pass, skip reason or None) for every pass of the chain."""
        out = []
        for p in self.passes:
            if p.name in self.broken:
                out.append((p, f"disabled: {self.broken[p.name]}"))
            elif p.name in disabled:
                out.append((p, "disabled on the command line"))
            elif p.name in self.trusted:  # called directly, on the frame itself
                out.append((p, "disabled in the project" if not p.enabled(frame)
                            else p.skip_reason(frame)))
            else:
                seen = self._frame_for(p, frame)
                try:
                    out.append((p, "disabled in the project"
                                if not self._run(p, "enabled", p.enabled, seen)
                                else self._run(p, "skip_reason", p.skip_reason, seen)))
                except PluginFailure as e:
                    self._disable(p, e.reason)
                    out.append((p, f"disabled: {self.broken[p.name]}"))
                self._check_target(p, target)
        return out

    def _check_target(self, p: Pass, target: FrameTarget, prefix: str = "") -> None:
        """After untrusted ``p`` ran: a damaged target disables it (:class:`TargetLost`)."""
        if p.name in self.trusted:
            return
        damage = target.damage()
        if damage:
            self._disable(p, prefix + damage)
            raise TargetLost

    def _draw(self, p: Pass, rc: RenderContext, frame: Frame, view: View) -> None:
        """``p.draw``; an untrusted pass that raises or leaks GL state is disabled (_Restart)."""
        if p.name in self.trusted:
            p.draw(rc, frame, view)
            return
        bindings.force(rc.target.glo)  # what the check below compares with
        try:
            self._run(p, "draw", p.draw, rc, self._frame_for(p, frame), view)
        except PluginFailure as e:
            self._disable(p, e.reason)
            raise _Restart from None
        self._check_target(p, rc.target)
        leaked = _leaked_state(self.tracker.current, rc.target, srgb=self.tracker.srgb)
        bindings.reset_tolerated()
        if leaked:
            self._disable(p, f"left GL state changed: {leaked}")
            raise _Restart

    def render(self, target: FrameTarget, frame: Frame, *, disabled: Iterable[str] = ()):
        """Draw ``frame`` into ``target`` and read it back.

        Returns ``(image, stats)``: image (h, w, 3) uint8 top row first (a view of the target's
        reused buffer: copy it to keep it), stats of this frame.
        """
        self.setup(target)
        disabled = set(disabled)
        while True:
            done = self._render_once(target, frame, disabled)
            if done is not None:
                return done

    def _render_once(self, target: FrameTarget, frame: Frame, disabled: set[str]):
        t_start = self.clock()
        active = self._active(frame, disabled, target)
        in_reflections = [p for p, why in active if why is None and p.in_reflections]
        rc = self._context(target)
        rc.running = running = frozenset(p.name for p, why in active if why is None)

        def draw_scene(frame_: Frame, view: View) -> None:
            for sub in in_reflections:
                before = len(rc.notes)
                self._draw(sub, rc, frame_, view)
                self.tracker.apply(BASELINE)
                # what a pass noted inside a mirror is about the reflection, and says so (the
                # note lands in the reflection pass's report)
                rc.notes[before:] = [f"in {' in '.join(reversed(view.mirrors))}: {sub.name}: "
                                     f"{n}" for n in rc.notes[before:]]

        rc.draw_scene = draw_scene
        if not self._clean:
            self.tracker.force(BASELINE)
            bindings.force(target.glo)
        self.tracker.set_srgb(target.linear)  # the physical light model's sRGB target
        self._clean = False
        running = (running, target.size_px, target.samples)
        if running != self._timed_set:
            # another set of passes or target: time its first two frames (see the class)
            self._timed_set, self._timed_count = running, 0
        timed = self._timed_count < 2 or self._untimed + 1 >= self.pass_timing_every
        self._untimed = 0 if timed else self._untimed + 1
        self._timed_count += timed
        self.painter.exact_coverage = target.samples == 0
        self.painter.next_frame()
        target.bind()
        target.clear(frame.background)
        reading = self._reading
        if reading:
            self.reads.start()
        main_view = View.of_frame(frame)
        reports = []
        flush, self._flushed_view = main_view.draw_key != self._flushed_view, main_view.draw_key
        for p, why in active:
            if why is not None:
                reports.append(PassReport(p.name, False, 0.0, why))
                continue
            rc.notes = []
            t0 = self.clock()
            if reading:
                self.reads.before(p, rc)
            try:
                self._draw(p, rc, frame, main_view)
            except TargetLost:
                raise
            except _Restart:
                return None
            if flush:
                gl.glFlush()
                flush = False
            self.tracker.apply(BASELINE)
            if reading:
                self.reads.after(p)
            if timed:
                gl.glFinish()
                self._pass_ms[p.name] = (self.clock() - t0) * 1e3
            reports.append(PassReport(p.name, True, self._pass_ms[p.name],
                                      "; ".join(rc.notes) or None))
        image = target.read()
        self.tracker.set_srgb(False)
        self._clean = True
        disabled_now = [f"plugin pass {n!r} disabled: {why}" for n, why in self.broken.items()]
        return image, FrameStats(*target.size_px, (self.clock() - t_start) * 1e3, reports,
                                 disabled_now, light_model=frame.light_model)

    def release(self) -> None:
        """Free every pass's GL objects; a plugin failing to is reported (``on_disable``),
        never raised: the frames it drew are not lost."""
        for p in self.passes:
            try:
                self._run(p, "release", p.release)
            except PluginFailure as e:
                if self.on_disable is not None:
                    self.on_disable(p.name, f"release failed: {e.reason}")
        self.painter.release()
        self.reads.release()

    # -- containment of untrusted passes

    def _run(self, p: Pass, what: str, fn, *args):
        """``fn(*args)``: directly for a trusted pass, else contained (PluginFailure)."""
        if p.name in self.trusted:
            return fn(*args)
        return self.containment.call(p.name, what, fn, *args, prefer=_source(type(p)))

    def _frame_for(self, p: Pass, frame: Frame) -> Frame:
        """``frame`` for a trusted pass, its read-only view (made once per frame) else."""
        if p.name in self.trusted:
            return frame
        if self._read_only is None or self._read_only[0] is not frame:
            self._read_only = (frame, read_only(frame))
        return self._read_only[1]


@functools.lru_cache(maxsize=256)
def _source(cls: type) -> str | None:
    """The file of pass class ``cls`` (the place its failures are reported at)."""
    try:
        return inspect.getsourcefile(cls)
    except TypeError:
        return None


def _leaked_state(believed: GLState | None, target: FrameTarget | None = None, *,
                  srgb: bool = False) -> str:
    """What the driver's state differs in from what the tracker believes (with ``srgb``:
    GL_FRAMEBUFFER_SRGB as :func:`passes.tracker.srgb_on` says), from the target's binding
    (framebuffer, draw buffer, viewport) and from :data:`passes.bindings.BINDINGS_BASELINE`
    reading from the target; empty: nothing."""
    actual = read_back()
    believed = believed or BASELINE
    if srgb_on(believed, srgb):
        believed = replace(believed, raster=replace(
            believed.raster, enabled=believed.raster.enabled | {"framebuffer_srgb"}))
    diffs = [f"{k}={getattr(actual, k)!r}" for k in GLState.__dataclass_fields__
             if k != "raster" and getattr(actual, k) != getattr(believed, k)]
    diffs += believed.raster.diff(actual.raster)
    if target is not None:
        viewport, fbo, draw_buffer = read_target_binding()
        if viewport != (0, 0, *target.size_px):
            diffs.append(f"viewport={viewport!r}")
        if fbo != target.glo:
            diffs.append(f"draw framebuffer={fbo} (not the frame target's)")
        elif draw_buffer != gl.COLOR_ATTACHMENT0:
            diffs.append(f"draw buffer=0x{draw_buffer:04x}")
        expected = bindings.Bindings(read_framebuffer=target.glo)
        diffs += expected.diff(bindings.read_bindings())
    return ", ".join(diffs)

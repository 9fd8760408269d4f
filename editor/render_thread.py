"""The editor's renderer, in a thread of its own with its own headless GL context.

Dear PyGui's GL context and a moderngl EGL context in the same thread break each other, so the
:class:`passes.renderer.Renderer` is created, used and released inside :class:`RenderThread`'s
thread only. The GUI thread hands it immutable :class:`passes.frame.Frame` data and takes back
finished images (uint8, top row first) with their :class:`passes.chain.FrameStats`.

Render on demand: the thread blocks on a condition variable until there is work, so an editor
where nothing changes renders nothing and uses no CPU. Viewport requests are latest-wins (a
request replaces one that has not started); PNG exports queue and go first. ``wake`` is called
(from this thread) after every finished job so a GUI blocked waiting for input can draw it.
The thread remembers each pass's time in the last :data:`HISTORY` viewport frames
(:meth:`RenderThread.history`, the pass panel's plot).

Bounded: after each job the GPU buffers of meshes that job's frame does not use are freed
(:meth:`passes.lit.ScenePainter.evict`), so edits that make new meshes keep memory flat.
Contained: plugin code runs under a time budget (:mod:`passes.containment`); a plugin call
that cannot be interrupted (stuck outside Python, e.g. in a blocking sleep) makes the thread
*abandoned*: a new thread with a new GL context takes over the queued work, the plugin
disabled, and the stuck one is left to finish or not (its results are dropped).

Cheap while the camera moves: a viewport frame that differs from the one before only by its
camera's view (an orbit, a pan, a zoom: same size, items, lights and settings) is rendered
with ``moving_samples`` (default 0: no MSAA, which on llvmpipe costs the 960x540 frame 2.3x
its time); once no new request has come for :data:`SETTLE` seconds, the last one is rendered
again with the viewport's ``samples`` under the same tag, so the picture that stays on screen
(and every frame of an edit) is the MSAA one. Until then the thread is not :attr:`idle`.

Reloadable: :meth:`RenderThread.reload_passes` (Reload Plugins) makes the thread build its
plugin passes again (``make_passes``) on the same context, every plugin given another chance,
and render the last viewport frame again with them.
"""
from __future__ import annotations

import dataclasses
import threading
import time
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable

from planefx.passes.containment import overrunning
from planefx.passes.failures import describe
from planefx.passes.frame import Frame
from planefx.passes.limits import DEFAULT_LIMITS, Limits

from .render_results import ExportResult, ViewResult, camera_moved

__all__ = ["RenderThread", "HISTORY"]

#: viewport frames whose pass times :meth:`RenderThread.history` keeps
HISTORY = 120
#: seconds without a new request after which a moving camera's last frame gets its MSAA
SETTLE = 0.15


@dataclass
class _Job:
    frame: Frame
    disabled: frozenset = frozenset()
    tag: object = None
    path: Path | None = None
    samples: int | None = None
    #: time the passes on one frame in this many (1: every frame, so a still picture's
    #: pass times are its own)
    timing_every: int = 16


_RELOAD = _Job(frame=None)  # the job "build the plugin passes again"


@dataclass
class _Shared:
    pending: _Job | None = None
    exports: deque = field(default_factory=deque)
    view: ViewResult | None = None
    exported: list = field(default_factory=list)
    disabled_notes: list = field(default_factory=list)
    history: deque = field(default_factory=lambda: deque(maxlen=HISTORY))
    busy: bool = False
    stop: bool = False
    current: _Job | None = None  # the job being rendered
    generation: int = 0  # of the thread doing the work; an abandoned one has an older one
    banned: dict = field(default_factory=dict)  # plugin pass name -> why (stuck)
    reload: bool = False  # build the plugin passes again before the next job
    last_view: _Job | None = None  # the last viewport job taken (rendered again on reload)
    unsettled: _Job | None = None  # a moving camera's last job, drawn without its MSAA yet


class RenderThread:
    """Owns the renderer and renders :class:`Frame` requests in its own thread.

    ``samples``: MSAA of the viewport (4 by default in the editor). ``make_passes`` returns the
    plugin passes to add (called in the thread; ``(passes, problems)``). ``wake`` is called
    after each finished job. ``clock`` returns seconds. Raises the context error in
    :meth:`start` if the thread cannot make a GL context. ``limits.plugin_seconds`` is the
    time budget of each plugin call. ``moving_samples``: the MSAA of frames whose camera
    alone moved, until it rests for ``settle`` seconds (module docstring). ``trusted``: the
    names of passes among ``make_passes``' that are the editor's own (its overlays), run as
    the built-in passes are, without a plugin's containment (on llvmpipe that was a quarter
    of the render thread's CPU time of a 480x270 orbit frame).
    """

    def __init__(self, *, samples: int = 4,
                 make_passes: Callable[[], tuple[list, list]] | None = None,
                 wake: Callable[[], None] | None = None,
                 clock: Callable[[], float] = time.perf_counter,
                 limits: Limits = DEFAULT_LIMITS, moving_samples: int = 0,
                 settle: float = SETTLE, trusted: Iterable[str] = ()):
        self.samples = samples
        self.moving_samples, self.settle = moving_samples, settle
        self._last_frame: Frame | None = None  # the last viewport frame rendered (this thread)
        self.limits = limits
        self.trusted = frozenset(trusted)
        self._make_passes = make_passes
        self._wake = wake or (lambda: None)
        self._clock = clock
        self._cond = threading.Condition()
        self._s = _Shared()
        self._ready = threading.Event()
        self._startup_error: BaseException | None = None
        self.problems: list[str] = []
        self.pass_names: list[str] = []
        self.frames_rendered = 0
        self.abandoned: list[threading.Thread] = []  # threads left stuck in plugin code
        self._thread = self._new_thread(0)

    def _new_thread(self, generation: int) -> threading.Thread:
        return threading.Thread(target=self._main, args=(generation,), name="planefx-render",
                                daemon=True)

    # -- GUI-thread side

    def start(self) -> "RenderThread":
        self._thread.start()
        self._ready.wait()
        if self._startup_error is not None:
            raise self._startup_error
        return self

    def request(self, frame: Frame, *, disabled: Iterable[str] = (), tag=None,
                timing_every: int = 16) -> None:
        """Render ``frame`` for the viewport, its passes timed on one frame in
        ``timing_every``; replaces a request that has not started yet."""
        with self._cond:
            self._s.pending = _Job(frame, frozenset(disabled), tag, timing_every=timing_every)
            self._cond.notify()

    def export(self, frame: Frame, path, *, samples: int = 0) -> None:
        """Render ``frame`` at its camera size with ``samples`` MSAA and write it as a PNG to
        ``path`` (temporary file, then rename). Exports are never dropped."""
        with self._cond:
            self._s.exports.append(_Job(frame, path=Path(path), samples=int(samples)))
            self._cond.notify()

    def reload_passes(self) -> None:
        """Build the plugin passes again (``make_passes``, in the render thread, before its
        next job) and render the last viewport frame again with them. Any thread may call it."""
        with self._cond:
            self._s.reload = True
            self._cond.notify_all()

    def take(self) -> ViewResult | None:
        """The newest finished viewport frame not taken yet, or None (never blocks)."""
        with self._cond:
            out, self._s.view = self._s.view, None
            return out

    @property
    def has_results(self) -> bool:
        """A finished viewport frame, export or message waits to be taken (never blocks):
        the GUI loop looks before it waits, as the wake that came with it may have gone to a
        GUI frame drawn in between."""
        with self._cond:
            return bool(self._s.view is not None or self._s.exported or self._s.disabled_notes)

    def take_exports(self) -> list[ExportResult]:
        with self._cond:
            out, self._s.exported = self._s.exported, []
            return out

    def history(self) -> list[tuple[int, dict[str, float]]]:
        """``(frame number, {pass: ms})`` of the last :data:`HISTORY` viewport frames, oldest
        first (a skipped pass: 0 ms)."""
        with self._cond:
            return list(self._s.history)

    def take_notes(self) -> list[str]:
        """Messages from the chain (a plugin pass disabled for misbehaving...)."""
        with self._cond:
            out, self._s.disabled_notes = self._s.disabled_notes, []
            return out

    @property
    def idle(self) -> bool:
        """Nothing queued and nothing being rendered."""
        with self._cond:
            return not (self._s.busy or self._s.pending or self._s.exports)

    def wait(self, timeout: float = 30.0) -> ViewResult | None:
        """Block until a viewport frame is ready (for tests and benchmarks), then take it."""
        deadline = time.monotonic() + timeout
        with self._cond:
            while self._s.view is None:
                left = deadline - time.monotonic()
                if left <= 0 or not self._thread.is_alive():
                    return None
                self._cond.wait(left)
            out, self._s.view = self._s.view, None
            return out

    def wait_idle(self, timeout: float = 60.0) -> bool:
        deadline = time.monotonic() + timeout
        with self._cond:
            while self._s.busy or self._s.pending or self._s.exports:
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                self._cond.wait(left)
            return True

    def stop(self) -> None:
        """Stop the thread: wait for the job in progress (at most 30 s), not for one stuck
        in plugin code."""
        with self._cond:
            self._s.stop = True
            self._cond.notify_all()
        deadline = time.monotonic() + 30
        while self._thread.is_alive() and time.monotonic() < deadline:
            if overrunning(self._thread.ident):
                break
            self._thread.join(timeout=0.05)

    # -- render-thread side

    def _note(self, name: str, why: str) -> None:
        with self._cond:
            self._s.disabled_notes.append(f"pass {name!r} was disabled: {why}")

    def _stuck(self, name: str, what: str) -> None:
        """(the watchdog's thread) Plugin ``name`` is stuck in ``what`` in the render thread:
        abandon that thread, give its work to a new one, the plugin disabled there."""
        why = f"stuck in {what} (it did not stop when interrupted); its render was abandoned"
        with self._cond:
            if self._s.stop or not overrunning(self._thread.ident):
                return  # closing anyway, or an abandoned thread stuck again
            self._s.banned[name] = why
            self._s.generation += 1
            job, self._s.current = self._s.current, None
            if job is not None:  # redo it in the new thread
                if job.path is not None:
                    self._s.exports.appendleft(job)
                elif self._s.pending is None:
                    self._s.pending = job
            self._s.busy = False
            self.abandoned.append(self._thread)
            self._thread = self._new_thread(self._s.generation)
            self._s.disabled_notes.append(f"pass {name!r} was disabled: {why}")
            self._thread.start()
        self._wake()

    def _main(self, generation: int) -> None:
        from planefx.passes.renderer import Renderer
        try:
            extra, problems = self._make_passes() if self._make_passes else ([], [])
            renderer = Renderer(extra_passes=extra, samples=self.samples, on_disable=self._note,
                                plugin_seconds=self.limits.plugin_seconds,
                                on_stuck=self._stuck)
            renderer.chain.trusted.update(self.trusted)
            with self._cond:
                renderer.chain.broken.update(self._s.banned)
            self.problems = list(problems)
            self.pass_names = [p.name for p in renderer.chain.passes]
        except BaseException as e:  # reported by start() in the GUI thread
            if generation:
                self._note("render thread", f"could not start again: {describe(e)}")
            self._startup_error = e
            self._ready.set()
            return
        self._ready.set()
        try:
            self._loop(renderer, generation)
        finally:
            if generation == self._s.generation:  # an abandoned thread's context is let go
                renderer.release()

    def _next(self, generation: int) -> _Job | None:
        with self._cond:
            while not (self._s.stop or self._s.pending or self._s.exports or self._s.reload
                       or generation != self._s.generation):
                if self._s.unsettled is None:
                    self._cond.wait()
                elif not self._cond.wait(self.settle) and not (
                        self._s.pending or self._s.exports or self._s.reload or self._s.stop):
                    job, self._s.unsettled = self._s.unsettled, None  # the camera rests
                    self._s.current = job
                    return job
            if self._s.stop or generation != self._s.generation:
                return None
            self._s.busy = True
            if self._s.reload:
                self._s.reload = False
                return _RELOAD
            if self._s.exports:
                job = self._s.exports.popleft()
            else:
                job, self._s.pending = self._s.pending, None
                self._s.last_view, self._s.unsettled = job, None
            self._s.current = job
            return job

    def _loop(self, renderer, generation: int) -> None:
        while True:
            job = self._next(generation)
            if job is None:
                return
            if job is _RELOAD:
                self._rebuild(renderer)
            elif job.path is not None:
                done = self._export(renderer, job)
                renderer.chain.painter.evict(it.mesh.key for it in job.frame.items)
                with self._cond:
                    if generation == self._s.generation:
                        self._s.exported.append(done)
            else:
                job = self._moving(job)
                t0 = self._clock()
                try:
                    renderer.samples = self.samples if job.samples is None else job.samples
                    renderer.chain.pass_timing_every = job.timing_every
                    image, stats = renderer.render(job.frame, disabled=job.disabled)
                    done = ViewResult(job.tag, image, stats, (self._clock() - t0) * 1e3)
                    self.frames_rendered += 1
                    times = {r.name: (r.ms if r.ran else 0.0) for r in stats.passes}
                    with self._cond:
                        self._s.history.append((self.frames_rendered, times))
                except Exception as e:  # a broken frame is reported, never fatal
                    done = ViewResult(job.tag, None, error=describe(e))
                finally:
                    renderer.samples = self.samples
                painter = renderer.chain.painter
                painter.evict(it.mesh.key for it in job.frame.items)
                done = dataclasses.replace(done, gl_objects=painter.gl_object_count)
                with self._cond:
                    if generation == self._s.generation:
                        self._s.view = done
            with self._cond:
                if generation != self._s.generation:
                    return  # abandoned meanwhile: a new thread has the work
                self._s.busy = self._s.unsettled is not None  # its MSAA frame is to come
                self._s.current = None
                self._cond.notify_all()
            self._wake()

    def _moving(self, job: _Job) -> _Job:
        """``job`` to render now: with ``moving_samples`` when only its camera's view moved
        since the last viewport frame (then kept as ``unsettled``, to be drawn again with the
        viewport's samples once the camera rests), else as it is."""
        last, self._last_frame = self._last_frame, job.frame
        if (job.samples is not None or self.moving_samples >= self.samples
                or last is None or not camera_moved(last, job.frame)):
            return job
        with self._cond:
            if self._s.pending is None:  # no newer frame waits: this one is the resting one
                self._s.unsettled = job
        return dataclasses.replace(job, samples=self.moving_samples)

    def _rebuild(self, renderer) -> None:
        """The plugin passes made again (after their modules were reloaded), the last
        viewport job queued again (unless a newer one waits)."""
        try:
            extra, problems = self._make_passes() if self._make_passes else ([], [])
            renderer.replace_plugins(extra)
            renderer.chain.trusted.update(self.trusted)
        except Exception as e:  # the old chain keeps rendering
            self._note("render thread", f"could not rebuild its passes: {describe(e)}")
            return
        self.problems = list(problems)
        self.pass_names = [p.name for p in renderer.chain.passes]
        with self._cond:
            self._s.banned.clear()
            if self._s.pending is None and self._s.last_view is not None:
                self._s.pending = self._s.last_view

    def _export(self, renderer, job: _Job) -> ExportResult:
        from .files import save_png
        size = tuple(job.frame.camera.size_px)
        renderer.samples = job.samples
        try:
            image, stats = renderer.render(job.frame)
            save_png(image, job.path)
            return ExportResult(job.path, size, stats=stats)
        except Exception as e:
            return ExportResult(job.path, size, error=describe(e))
        finally:
            renderer.samples = self.samples

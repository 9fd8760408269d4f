"""The editor's renderer, in a thread of its own with its own headless GL context.

Dear PyGui's GL context and a moderngl EGL context in the same thread break each other, so the
:class:`passes.renderer.Renderer` is created, used and released inside :class:`RenderThread`'s
thread only. The GUI thread hands it immutable :class:`passes.frame.Frame` data and takes back
finished images (uint8, top row first) with their :class:`passes.chain.FrameStats`.

Render on demand: the thread blocks on a condition variable until there is work, so an editor
where nothing changes renders nothing and uses no CPU. Viewport requests are latest-wins (a
request replaces one that has not started); PNG exports queue and go first. ``wake`` is called
(from this thread) after every finished job so a GUI blocked waiting for input can draw it.
"""
from __future__ import annotations

import threading
import time
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

from planefx.passes.failures import describe
from planefx.passes.frame import Frame

__all__ = ["RenderThread", "ViewResult", "ExportResult"]


@dataclass(frozen=True)
class ViewResult:
    """A finished viewport frame: ``image`` (h, w, 3) uint8 top row first (None when the
    render failed: see ``error``), the chain's ``stats``, ``tag`` as given to
    :meth:`RenderThread.request`, ``wall_ms`` render + readback as the thread measured it."""

    tag: object
    image: np.ndarray | None
    stats: object = None
    wall_ms: float = 0.0
    error: str | None = None


@dataclass(frozen=True)
class ExportResult:
    """A finished PNG export: ``path`` written, or ``error`` saying why not."""

    path: Path
    size_px: tuple[int, int]
    error: str | None = None
    stats: object = None


@dataclass
class _Job:
    frame: Frame
    disabled: frozenset = frozenset()
    tag: object = None
    path: Path | None = None
    samples: int | None = None


@dataclass
class _Shared:
    pending: _Job | None = None
    exports: deque = field(default_factory=deque)
    view: ViewResult | None = None
    exported: list = field(default_factory=list)
    disabled_notes: list = field(default_factory=list)
    busy: bool = False
    stop: bool = False


class RenderThread:
    """Owns the renderer and renders :class:`Frame` requests in its own thread.

    ``samples``: MSAA of the viewport (4 by default in the editor). ``make_passes`` returns the
    plugin passes to add (called in the thread; ``(passes, problems)``). ``wake`` is called
    after each finished job. ``clock`` returns seconds. Raises the context error in
    :meth:`start` if the thread cannot make a GL context.
    """

    def __init__(self, *, samples: int = 4,
                 make_passes: Callable[[], tuple[list, list]] | None = None,
                 wake: Callable[[], None] | None = None,
                 clock: Callable[[], float] = time.perf_counter):
        self.samples = samples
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
        self._thread = threading.Thread(target=self._main, name="planefx-render", daemon=True)

    # -- GUI-thread side

    def start(self) -> "RenderThread":
        self._thread.start()
        self._ready.wait()
        if self._startup_error is not None:
            raise self._startup_error
        return self

    def request(self, frame: Frame, *, disabled: Iterable[str] = (), tag=None) -> None:
        """Render ``frame`` for the viewport; replaces a request that has not started yet."""
        with self._cond:
            self._s.pending = _Job(frame, frozenset(disabled), tag)
            self._cond.notify()

    def export(self, frame: Frame, path, *, samples: int = 0) -> None:
        """Render ``frame`` at its camera size with ``samples`` MSAA and write it as a PNG to
        ``path`` (temporary file, then rename). Exports are never dropped."""
        with self._cond:
            self._s.exports.append(_Job(frame, path=Path(path), samples=int(samples)))
            self._cond.notify()

    def take(self) -> ViewResult | None:
        """The newest finished viewport frame not taken yet, or None (never blocks)."""
        with self._cond:
            out, self._s.view = self._s.view, None
            return out

    def take_exports(self) -> list[ExportResult]:
        with self._cond:
            out, self._s.exported = self._s.exported, []
            return out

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
        with self._cond:
            self._s.stop = True
            self._cond.notify_all()
        if self._thread.is_alive():
            self._thread.join(timeout=30)

    # -- render-thread side

    def _note(self, name: str, why: str) -> None:
        with self._cond:
            self._s.disabled_notes.append(f"pass {name!r} was disabled: {why}")

    def _main(self) -> None:
        from planefx.passes.renderer import Renderer
        try:
            extra, problems = self._make_passes() if self._make_passes else ([], [])
            renderer = Renderer(extra_passes=extra, samples=self.samples, on_disable=self._note)
            self.problems = list(problems)
            self.pass_names = [p.name for p in renderer.chain.passes]
        except BaseException as e:  # reported by start() in the GUI thread
            self._startup_error = e
            self._ready.set()
            return
        self._ready.set()
        try:
            self._loop(renderer)
        finally:
            renderer.release()

    def _next(self) -> _Job | None:
        with self._cond:
            while not (self._s.stop or self._s.pending or self._s.exports):
                self._cond.wait()
            if self._s.stop:
                return None
            self._s.busy = True
            if self._s.exports:
                return self._s.exports.popleft()
            job, self._s.pending = self._s.pending, None
            return job

    def _loop(self, renderer) -> None:
        while True:
            job = self._next()
            if job is None:
                return
            if job.path is not None:
                done = self._export(renderer, job)
                with self._cond:
                    self._s.exported.append(done)
            else:
                t0 = self._clock()
                try:
                    image, stats = renderer.render(job.frame, disabled=job.disabled)
                    done = ViewResult(job.tag, image, stats, (self._clock() - t0) * 1e3)
                    self.frames_rendered += 1
                except Exception as e:  # a broken frame is reported, never fatal
                    done = ViewResult(job.tag, None, error=describe(e))
                with self._cond:
                    self._s.view = done
            with self._cond:
                self._s.busy = False
                self._cond.notify_all()
            self._wake()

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

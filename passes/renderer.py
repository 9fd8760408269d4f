"""The headless renderer: one GL context, a frame target and the chain of passes.

Used the same way by ``planefx render``, the editor's render thread, the benchmarks and the
tests. Not thread-safe: make it, use it and release it in one thread.
"""
from __future__ import annotations

import time
from typing import Callable, Iterable


from .base import Pass
from .builtin import builtin_passes
from .chain import Chain, FrameStats, TargetLost
from .frame import Frame
from .target import FrameTarget, create_context

class Renderer:
    """Renders :class:`Frame` objects to (h, w, 3) uint8 images, top row first.

    ``passes`` defaults to the built-ins; ``extra_passes`` (plugins) are added and checked for
    state hygiene and run contained (``plugin_seconds`` per call, ``on_stuck``: see
    :class:`passes.chain.Chain`). ``samples`` is the MSAA sample count (0: none), ``depth``
    the depth-buffer format ("depth24" or "depth32f"). A plugin that damages the frame
    target (:class:`passes.chain.TargetLost`) costs it: the target is abandoned and the frame
    drawn again into a new one.
    """

    def __init__(self, *, ctx=None, passes: Iterable[Pass] | None = None,
                 extra_passes: Iterable[Pass] = (), samples: int = 0, depth: str = "depth24",
                 clock: Callable[[], float] = time.perf_counter,
                 on_disable: Callable[[str, str], None] | None = None,
                 plugin_seconds: float = 10.0,
                 on_stuck: Callable[[str, str], None] | None = None, mipmaps: bool = False):
        self.ctx = ctx or create_context()
        self._own_ctx = ctx is None
        self._passes = None if passes is None else list(passes)
        self._chain_options = dict(clock=clock, on_disable=on_disable,
                                   plugin_seconds=plugin_seconds, on_stuck=on_stuck)
        self.mipmaps = mipmaps
        self.chain = self._chain(extra_passes)
        self.samples, self.depth = samples, depth
        self.target: FrameTarget | None = None

    def _chain(self, extra_passes: Iterable[Pass]) -> Chain:
        base = builtin_passes() if self._passes is None else self._passes
        chain = Chain(self.ctx, base + list(extra_passes), trusted=[p.name for p in base],
                      **self._chain_options)
        chain.painter.mipmaps = self.mipmaps
        return chain

    def replace_plugins(self, extra_passes: Iterable[Pass]) -> None:
        """Release the chain and make a new one, on the same context and target, of fresh
        built-in passes (or the ``passes`` given, set up again) and ``extra_passes``: the
        plugins after their modules were imported again (the editor's Reload Plugins)."""
        chain = self._chain(extra_passes)
        self.chain.release()
        self.chain = chain

    def _target_for(self, size_px, linear: bool = False) -> FrameTarget:
        size_px = tuple(int(v) for v in size_px)
        t = self.target
        if (t is None or t.size_px != size_px or t.samples != self.samples
                or t.depth != self.depth or t.linear != linear):
            if t is not None:
                t.release()
            self.target = FrameTarget(self.ctx, size_px, samples=self.samples, depth=self.depth,
                                      linear=linear)
        return self.target

    def render(self, frame: Frame, *, disabled: Iterable[str] = (), repeat: int = 1):
        """Render ``frame`` ``repeat`` times; returns (image, median FrameStats). The image
        (h, w, 3) uint8, top row first, is the caller's: no later frame writes into it."""
        if repeat < 1:
            raise ValueError(f"repeat must be >= 1, not {repeat!r}")
        target = self._target_for(frame.camera.size_px, frame.physical)
        runs: list[FrameStats] = []
        image = None
        for _ in range(repeat):
            while True:
                try:
                    image, stats = self.chain.render(target, frame, disabled=disabled)
                    break
                except TargetLost:  # a plugin damaged it (and is disabled): a new target
                    self.target = None  # abandoned, not released (FrameTarget.damage)
                    target = self._target_for(frame.camera.size_px, frame.physical)
            runs.append(stats)
        return image, FrameStats.median(runs)

    def release(self) -> None:
        self.chain.release()
        if self.target is not None:
            self.target.release()
            self.target = None
        if self._own_ctx:
            self.ctx.release()

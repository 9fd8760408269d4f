"""Plugin passes for the batch tests (found through ``PLANEFX_PLUGIN_PATH``).

- ``hang``: the first time it draws (its ``pidfile`` does not exist yet), it writes the
  worker's pid there and waits (at most 60 s) so that the test can kill the worker mid-batch;
  after that it draws nothing.
- ``touchy``: paints every item half red, and raises when the scene has an item named
  ``boom`` (so the chain disables it, for good, in that renderer).
- ``stubborn``: never returns from ``draw``, swallowing every exception the watchdog raises
  in it; ``greedy``: holds the GIL in one long C call (neither answers: ``--timeout``).
- ``vandal``: makes every item's cached mesh writeable and squashes it to half its height
  (what the next project of the same worker must not see).
- ``noisy``: warns (a library's warning, which must not reach the terminal).
"""
from __future__ import annotations

import os
import time
import warnings
from pathlib import Path

import numpy as np

from planefx.passes.glstate import BLEND_ALPHA, GLState
from planefx.passes.plugin import Field, PassSettings, PluginPass


class HangSettings(PassSettings):
    pidfile: str = Field("", help="where to write the worker's pid before waiting")


class HangPass(PluginPass):
    name = "hang"
    Settings = HangSettings

    def draw(self, rc, frame, view):
        pidfile = Path(self.settings_in(frame)["pidfile"])
        if pidfile.exists():
            return
        tmp = pidfile.with_suffix(".tmp")
        tmp.write_text(str(os.getpid()))
        tmp.replace(pidfile)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            time.sleep(0.05)


class TouchyPass(PluginPass):
    name = "touchy"
    state = GLState(depth_func="<=", depth_write=False, blend=BLEND_ALPHA)

    def draw(self, rc, frame, view):
        if any(item.name == "boom" for item in frame.items):
            raise RuntimeError("boom")
        rc.apply(self.state, view)
        for item in frame.items:
            if view.draws(item):
                rc.painter.draw(item, view, flat=(1.0, 0.0, 0.0, 0.5))


class StubbornPass(PluginPass):
    name = "stubborn"

    def draw(self, rc, frame, view):
        while True:
            try:
                time.sleep(0.05)
            except BaseException:  # noqa: BLE001 - the watchdog's, swallowed on purpose
                pass


class GreedyPass(PluginPass):
    name = "greedy"

    def draw(self, rc, frame, view):
        sum(range(10 ** 11))  # one C call: the GIL is never given up


class VandalPass(PluginPass):
    name = "vandal"

    def draw(self, rc, frame, view):
        for item in frame.items:
            a = item.mesh.positions
            while isinstance(a.base, np.ndarray):
                a = a.base
            a.flags.writeable = True
            a[:, 1] *= 0.5


class NoisyPass(PluginPass):
    name = "noisy"

    def draw(self, rc, frame, view):
        warnings.warn("a library's warning from a worker", UserWarning)


PASSES = [HangPass, TouchyPass, StubbornPass, GreedyPass, VandalPass, NoisyPass]

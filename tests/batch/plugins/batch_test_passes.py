"""Plugin passes for the batch tests (found through ``PLANEFX_PLUGIN_PATH``).

- ``hang``: the first time it draws (its ``pidfile`` does not exist yet), it writes the
  worker's pid there and waits (at most 60 s) so that the test can kill the worker mid-batch;
  after that it draws nothing.
- ``touchy``: paints every item half red, and raises when the scene has an item named
  ``boom`` (so the chain disables it, for good, in that renderer).
"""
from __future__ import annotations

import os
import time
from pathlib import Path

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


PASSES = [HangPass, TouchyPass]

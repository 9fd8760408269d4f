"""The bench's sweep: the settings that trade run time for accuracy, one change at a time
from a project's own, each only where the scene has something it affects."""
from __future__ import annotations

import copy
from dataclasses import dataclass, replace

from planefx.passes.transparent import SORT_MODES

OPAQUE_ONLY = ("reflection", "shadow", "transparent")
#: Shadow polygon offsets (factor, units) tried; None = stitching offset disabled.
OFFSETS = (None, (-0.5, -0.5), (-1.0, -1.0), (-2.0, -1.0), (-4.0, -4.0), (-16.0, -16.0))

@dataclass(frozen=True)
class Setting:
    """One point of the sweep: the project's own settings except what is named here.

    ``scale`` multiplies the resolution (time at scale × project size, error at scale ×
    :data:`ERROR_SIZE`); ``offset`` "project" keeps the project's stitching offset, None
    disables it, else (factor, units); ``sort``/``reflection_clip``/``shadow_clip`` None keep
    the project's.
    """

    group: str
    label: str
    scale: float = 1.0
    samples: int = 0
    depth: str = "depth24"
    sort: str | None = None
    offset: object = "project"
    reflection_clip: bool | None = None
    shadow_clip: bool | None = None

    def apply(self, frame):
        """A copy of ``frame`` with this setting's pass settings (size unchanged)."""
        ps = copy.deepcopy(frame.passes)
        if self.sort is not None:
            ps.transparent.sort = self.sort
        if self.offset != "project":
            so = ps.shadow.stitching_offset
            if self.offset is None:
                so.enabled = False
            else:
                so.enabled, (so.factor, so.units) = True, self.offset
        if self.reflection_clip is not None:
            ps.reflection.stencil_clip = self.reflection_clip
        if self.shadow_clip is not None:
            ps.shadow.stencil_clip = self.shadow_clip
        return replace(frame, passes=ps)

    def key(self, samples_gl: dict[int, int]) -> tuple:
        """Settings with equal keys render identically (measured once); ``samples_gl`` maps a
        requested MSAA count to the one the driver gives."""
        return (self.scale, samples_gl.get(self.samples, self.samples), self.depth, self.sort,
                self.offset, self.reflection_clip, self.shadow_clip)


def _offset_label(offset) -> str:
    return "off" if offset is None else f"{offset[0]:g},{offset[1]:g}"


MSAA_SAMPLES = (2, 4, 8)


def settings_for(frame, *, quick: bool = False, max_samples: int = 8) -> list[Setting]:
    """The sweep for ``frame``: the project's defaults first, then one change at a time, each
    only where the scene has something it affects (sort: transparent objects; offset: a
    receiver and a light; stencil clip: mirrors / receivers). MSAA counts above
    ``max_samples`` (GL_MAX_SAMPLES) are left out."""
    ps = frame.passes
    out = [Setting("default", "project settings")]
    if quick:
        return out + [Setting("msaa", "msaa 2x", samples=2),
                      Setting("depth", "depth32f", depth="depth32f")]
    out += [Setting("resolution", f"scale {s:g}", scale=s) for s in (0.25, 0.5, 2.0)]
    out += [Setting("msaa", f"msaa {n}x", samples=n) for n in MSAA_SAMPLES if n <= max_samples]
    out.append(Setting("depth", "depth32f", depth="depth32f"))
    items = frame.items
    if any(it.transparent for it in items):
        out += [Setting("sort", f"sort {m}", sort=m) for m in SORT_MODES
                if m != ps.transparent.sort]
    if any(it.receiver for it in items) and frame.lights:
        so = ps.shadow.stitching_offset
        current = (so.factor, so.units) if so.enabled else None
        out += [Setting("offset", f"offset {_offset_label(o)}", offset=o) for o in OFFSETS
                if o != current]
        if ps.shadow.stencil_clip:
            out.append(Setting("stencil", "shadow clip off", shadow_clip=False))
    if any(it.mirror for it in items) and ps.reflection.stencil_clip:
        out.append(Setting("stencil", "reflection clip off", reflection_clip=False))
    return out

"""One point of the bench's sweep: a :class:`Setting` is the project's own frame with a few
named changes (:class:`PassEdit`, :class:`LightEdit`) and a renderer configuration (scale,
MSAA samples, depth format), or a custom case (e.g. a bare draw) that renders it its own way.
"""
from __future__ import annotations

import copy
from dataclasses import dataclass, replace
from typing import Any, Callable


@dataclass(frozen=True)
class PassEdit:
    """Set pass ``pass_``'s setting ``key`` (dotted into groups:
    ``stitching_offset.factor``) to ``value``, checked as a project file's value is."""

    pass_: str
    key: str
    value: Any

    def apply(self, passes) -> None:
        """Edit ``passes`` (a :class:`~planefx.passes.builtin.ChainSettings`) in place."""
        target = passes.of(self.pass_)
        if target is None:
            raise ValueError(f"bench: the project has no pass {self.pass_!r}")
        *groups, leaf = self.key.split(".")
        for g in groups:
            target = target[g]
        checked = getattr(type(target), "checked", None)
        target[leaf] = checked(leaf, self.value) if checked else self.value


@dataclass(frozen=True)
class LightEdit:
    """Set field ``field`` of the frame's light ``index`` (:class:`~planefx.passes.frame.Light`,
    e.g. ``samples``) to ``value``."""

    index: int
    field: str
    value: Any

    def apply_lights(self, lights: list) -> None:
        """Replace the light in ``lights`` (a list, edited in place)."""
        lights[self.index] = replace(lights[self.index], **{self.field: self.value})


@dataclass(frozen=True)
class Setting:
    """The project's own settings except what is named here.

    ``scale`` multiplies the resolution (time at scale × the project's size, error at scale ×
    the error size); ``samples`` MSAA (0 none), ``depth`` the depth format, ``mipmaps``
    material textures sampled through mipmaps (:attr:`ScenePainter.mipmaps`); ``edits`` change
    pass settings or lights, applied in order. ``review`` says why a person should look at
    this row (rows for features that may not be rendered yet). ``case``, when set, is
    ``case(ctx, frame, setting) -> Case`` (see :mod:`.cases`): a setting that is not drawn by
    the chain (the lead's floor benchmark row); None draws it with the chain.
    """

    group: str
    label: str
    scale: float = 1.0
    samples: int = 0
    depth: str = "depth24"
    mipmaps: bool = False
    edits: tuple = ()
    review: str = ""
    case: Callable | None = None
    #: the frame's light model ("seed" / "physical"); None: the project's
    light_model: str | None = None

    def apply(self, frame):
        """A copy of ``frame`` with this setting's edits (size unchanged)."""
        if self.light_model is not None:
            frame = replace(frame, light_model=self.light_model)
        if not self.edits:
            return frame
        passes, lights = copy.deepcopy(frame.passes), list(frame.lights)
        for e in self.edits:
            if isinstance(e, LightEdit):
                e.apply_lights(lights)
            else:
                e.apply(passes)
        return replace(frame, passes=passes, lights=lights)

    def key(self, samples_gl: dict[int, int]) -> tuple:
        """Settings with equal keys render identically (measured once); ``samples_gl`` maps a
        requested MSAA count to the one the driver gives."""
        return (self.scale, samples_gl.get(self.samples, self.samples), self.depth,
                self.mipmaps, self.edits, self.case, self.light_model)


def describe(frame) -> dict:
    """The columns that say what ``frame`` was rendered with (pass settings and lights that
    the sweep varies): ``sort``, ``offset``, ``reflection_clip``, ``shadow_clip``, ``bounces``,
    ``light_samples`` (``name:k`` for each area light, ``;``-joined)."""
    ps = frame.passes
    so = ps.shadow.stitching_offset
    return {"sort": ps.transparent.sort,
            "offset": offset_label((so.factor, so.units) if so.enabled else None),
            "reflection_clip": ps.reflection.stencil_clip,
            "shadow_clip": ps.shadow.stencil_clip,
            "bounces": ps.reflection.bounces,
            "light_samples": ";".join(f"{li.name or i}:{li.samples}"
                                      for i, li in enumerate(frame.lights) if li.area)}


def offset_label(offset) -> str:
    """``(factor, units)`` as ``"f,u"``; None (disabled) as ``"off"``."""
    return "off" if offset is None else f"{offset[0]:g},{offset[1]:g}"

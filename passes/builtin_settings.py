"""The built-in passes' declared settings and :class:`ChainSettings`, the settings of a whole
chain (what a project's and a frame's ``passes`` holds).

They live apart from the passes' code so that frame data (:mod:`passes.frame`) can hold a
chain's settings without importing the passes (which import the frame): no import cycle.
Each pass module re-exports its own (``passes.shadow.ShadowSettings``).

The plugin passes the project names keep their settings in ``ChainSettings.plugins`` as the
file gives them until the plugin is found (:meth:`ChainSettings.resolve`): then they are the
plugin's validated settings objects, like the built-ins'.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from types import MappingProxyType
from typing import Literal

from .settings import RGB, Field, PassSettings, Settings, json_ready

__all__ = ["StitchingOffset", "ShadowSettings", "ReflectionSettings", "TransparentSettings",
           "ChainSettings", "MAX_BOUNCES", "MAX_PEEL_LAYERS", "SORT_MODES", "may_peel"]

#: reflections within reflections the stencil's level field can tell apart
#: (``len(base.STENCIL_LEVELS) - 1``, tests/passes/test_stencil_layout.py)
MAX_BOUNCES = 4
SORT_MODES = ("sorted", "unsorted", "depth_peel", "auto")
MAX_PEEL_LAYERS = 64


def may_peel(sort: str, physical: bool, glass: int) -> bool:
    """Whether the transparent pass may depth-peel a frame of ``glass`` visible transparent
    objects: ``sort`` "depth_peel" with one, or the physical model's "auto" with two (it
    peels the views where two may interleave). What the budgets count peeling by."""
    return glass >= 1 and sort == "depth_peel" or glass >= 2 and sort == "auto" and physical


class StitchingOffset(Settings):
    """glPolygonOffset(factor, units) of the shadow draw; negative pulls it towards the viewer.

    The defaults are measured (``benchmarks/bench_shadow.py``, docs/shadows.md): the smallest
    offsets clean at every tested camera distance and elevation with both depth formats were
    (-1, -2) and (-2, -2); (-2, -2) keeps a step of margin in both terms."""

    enabled: bool = Field(True, help="offset the shadow against the receiver (off: they "
                                     "z-fight, docs/image.md §5)")
    factor: float = Field(-2.0, help="glPolygonOffset factor: times the polygon's depth slope")
    units: float = Field(-2.0, help="glPolygonOffset units: times the depth buffer's "
                                    "smallest step")


class ShadowSettings(PassSettings):
    """Projected planar shadows (docs/image.md §2)."""

    stencil_clip: bool = Field(True, help="keep shadows on the receiver's visible pixels "
                                          "(off: they hang over its edge, docs/image.md §5)")
    color: RGB = Field((0.0, 0.0, 0.0), help="shadow colour (linear RGB)")
    alpha: float = Field(0.5, ge=0.0, le=1.0, help="shadow opacity a_s: "
                                                   "C = a_s·shadow + (1 − a_s)·C")
    stitching_offset: StitchingOffset = Field(default_factory=StitchingOffset,
                                              help="polygon offset against stitching")


class ReflectionSettings(PassSettings):
    """Planar reflections (docs/image.md §3)."""

    stencil_clip: bool = Field(True, help="confine the reflection to the mirror's visible "
                                          "pixels (off: it spills outside, docs/image.md §5)")
    bounces: int = Field(1, ge=1, le=MAX_BOUNCES,
                         help="reflections a ray may take: mirrors seen in mirrors reflect "
                              "again up to this depth")


class TransparentSettings(PassSettings):
    """Transparency (docs/image.md §4): how transparent objects are ordered and blended."""

    sort: Literal["sorted", "unsorted", "depth_peel", "auto"] = Field(
        "auto", help="sorted: back to front by object (exact unless objects interleave); "
                     "unsorted: file order (the naive method); depth_peel: order independent; "
                     "auto: sorted in the seed model; in the physical model depth_peel for "
                     "the views where two transparent objects may interleave, else sorted")
    peel_layers: int = Field(8, ge=1, le=MAX_PEEL_LAYERS,
                             help="transparent surfaces per pixel depth_peel composites "
                                  "exactly (the nearest ones)")


@dataclass
class ChainSettings:
    """Every pass's settings for one project (or frame). The built-in passes' are attributes
    named like the passes, in the file's order; ``plugins`` maps each plugin pass the project
    names (in file order) to its validated settings object once the plugin is found
    (``Registry.validated``), and until then to its settings as the file gives them
    (``{"enabled": bool, ...}``, checked against the plugin's declaration when the plugin is
    instantiated)."""

    transparent: TransparentSettings = field(default_factory=TransparentSettings)
    reflection: ReflectionSettings = field(default_factory=ReflectionSettings)
    shadow: ShadowSettings = field(default_factory=ShadowSettings)
    plugins: dict[str, dict] = field(default_factory=dict)

    @classmethod
    def declared(cls) -> Mapping[str, type[PassSettings]]:
        """{built-in pass name: its settings class}, in file order (worked out once per
        class: the chain asks per pass and frame; read-only)."""
        own = cls.__dict__.get("_declared")
        if own is None:
            own = MappingProxyType({f.name: f.default_factory for f in fields(cls)
                                    if f.name != "plugins"})
            type.__setattr__(cls, "_declared", own)
        return own

    def of(self, name: str):
        """The settings of pass ``name``: a built-in's, a plugin's, or None."""
        if name in self.declared():
            return getattr(self, name)
        return self.plugins.get(name)

    def to_json(self) -> dict:
        """The file's ``passes``: every built-in's settings, then each plugin's (``enabled``
        first), JSON-ready."""
        out = {name: getattr(self, name).to_json() for name in self.declared()}
        for name, settings in self.plugins.items():
            out[name] = {"enabled": settings.get("enabled", True),
                         **{k: json_ready(v) for k, v in settings.items() if k != "enabled"}}
        return out

    def put(self, name: str, settings: PassSettings) -> None:
        """Make ``settings`` (validated) pass ``name``'s, a built-in's or a plugin's."""
        if name in self.declared():
            setattr(self, name, settings)
        else:
            self.plugins[name] = settings

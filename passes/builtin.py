"""The built-in passes, in chain order, and the settings of a whole chain.

:class:`ChainSettings` is what a project's ``passes`` holds and what a frame carries: the
declared settings of each built-in pass that has some (its class's ``Settings``), and the
plugin passes the project names with their settings as the file gives them.
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields

from .base import Pass
from .opaque import OpaquePass
from .reflection import ReflectionPass, ReflectionSettings
from .settings import PassSettings
from .shadow import ShadowPass, ShadowSettings
from .transparent import TransparentPass, TransparentSettings

__all__ = ["BUILTIN_PASSES", "BUILTIN_PASS_NAMES", "builtin_passes", "ChainSettings"]

BUILTIN_PASSES: tuple[type[Pass], ...] = (OpaquePass, ReflectionPass, ShadowPass,
                                          TransparentPass)
BUILTIN_PASS_NAMES = tuple(p.name for p in BUILTIN_PASSES)


def builtin_passes() -> list[Pass]:
    """Fresh instances of the built-in passes, in chain order."""
    return [cls() for cls in BUILTIN_PASSES]


@dataclass
class ChainSettings:
    """Every pass's settings for one project (or frame). The built-in passes' are attributes
    named like the passes, in the file's order; ``plugins`` maps each plugin pass the project
    names to its settings as the file gives them (``{"enabled": bool, ...}``, in file order),
    checked against the plugin's declaration when the plugin is instantiated."""

    transparent: TransparentSettings = field(default_factory=TransparentSettings)
    reflection: ReflectionSettings = field(default_factory=ReflectionSettings)
    shadow: ShadowSettings = field(default_factory=ShadowSettings)
    plugins: dict[str, dict] = field(default_factory=dict)

    @classmethod
    def declared(cls) -> dict[str, type[PassSettings]]:
        """{built-in pass name: its settings class}, in file order."""
        return {f.name: f.default_factory for f in fields(cls) if f.name != "plugins"}

    def of(self, name: str):
        """The settings of pass ``name``: a built-in's, a plugin's dict, or None."""
        if name in self.declared():
            return getattr(self, name)
        return self.plugins.get(name)

"""The built-in passes, in chain order, and the settings of a whole chain.

:class:`ChainSettings` is what a project's ``passes`` holds and what a frame carries: the
declared settings of each built-in pass that has some (its class's ``Settings``), and the
plugin passes the project names with their settings as the file gives them.
"""
from __future__ import annotations

from .base import Pass
from .builtin_settings import ChainSettings
from .opaque import OpaquePass
from .reflection import ReflectionPass
from .shadow import ShadowPass
from .transparent import TransparentPass

__all__ = ["BUILTIN_PASSES", "BUILTIN_PASS_NAMES", "builtin_passes", "ChainSettings"]

BUILTIN_PASSES: tuple[type[Pass], ...] = (OpaquePass, ReflectionPass, ShadowPass,
                                          TransparentPass)
BUILTIN_PASS_NAMES = tuple(p.name for p in BUILTIN_PASSES)


def builtin_passes() -> list[Pass]:
    """Fresh instances of the built-in passes, in chain order."""
    return [cls() for cls in BUILTIN_PASSES]

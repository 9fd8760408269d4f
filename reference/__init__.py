"""CPU reference renderer: float64 ray casting of a :class:`passes.frame.Frame`.

Computes exactly SPEC "What an image means" §1–§4 (the ideal image; the §5 toggles are
ignored) with the "Extensions" mirrors in mirrors (``passes.reflection.bounces``) and soft
shadows (area lights, samples from ``passes.area_light``). ``render(frame)`` →
:class:`RefImage` (``rgb`` float64, ``signature`` int64, ``to_uint8()``,
``interior_mask()``). ``light_casts_on`` and ``mirror_faces_eye`` (from :mod:`passes.rules`) are
the degenerate-case rules shared with the GL passes.
"""
from __future__ import annotations

from planefx.passes.rules import (REASON_BEHIND, REASON_MIRROR_BEHIND, REASON_MIRROR_EDGE_ON,
                          REASON_ON_PLANE, REASON_PARALLEL, light_casts_on, mirror_faces_eye,
                          plane_of)

from .image import RefImage, quantize
from .tracer import hash_combine, primary_rays, render

__all__ = [
    "RefImage", "render", "quantize", "light_casts_on",
    "mirror_faces_eye", "plane_of", "primary_rays", "hash_combine", "REASON_BEHIND",
    "REASON_ON_PLANE", "REASON_PARALLEL", "REASON_MIRROR_BEHIND", "REASON_MIRROR_EDGE_ON",
]

"""CPU reference renderer: float64 ray casting of a :class:`passes.frame.Frame`.

Computes exactly SPEC "What an image means" §1–§4 (the ideal image; the §5 toggles are
ignored) with the "Extensions" mirrors in mirrors (``passes.reflection.bounces``) and soft
shadows (area lights, samples from ``passes.area_light``). ``render(frame)`` →
:class:`RefImage` (``rgb`` float64, ``signature`` int64, ``to_uint8()``); ``save_png``;
``render_to_png``. ``light_casts_on`` and ``mirror_faces_eye`` (from :mod:`passes.rules`) are
the degenerate-case rules shared with the GL passes.
"""
from __future__ import annotations

import os

from planefx.passes.rules import (REASON_BEHIND, REASON_MIRROR_BEHIND, REASON_MIRROR_EDGE_ON,
                          REASON_ON_PLANE, REASON_PARALLEL, light_casts_on, mirror_faces_eye,
                          plane_of)

from .image import RefImage, quantize, save_png
from .tracer import hash_combine, primary_rays, render

__all__ = [
    "RefImage", "render", "render_to_png", "save_png", "quantize", "light_casts_on",
    "mirror_faces_eye", "plane_of", "primary_rays", "hash_combine", "REASON_BEHIND",
    "REASON_ON_PLANE", "REASON_PARALLEL", "REASON_MIRROR_BEHIND", "REASON_MIRROR_EDGE_ON",
]


def render_to_png(frame, path) -> RefImage:
    """Render ``frame`` and write its 8-bit PNG to ``path`` (via a temporary file, then
    rename, so a failed render never leaves a half-written image). Returns the image."""
    img = render(frame)
    path = os.fspath(path)
    tmp = os.path.join(os.path.dirname(os.path.abspath(path)),
                       f".{os.path.basename(path)}.{os.getpid()}.tmp")
    try:
        save_png(img.to_uint8(), tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return img

"""The texture coordinates a mesh without its own gets (every mesh can be textured).

Each triangle is projected along the axis its face normal is largest in (x, then y, then z
on ties), onto the other two axes of the mesh's local bounding box, scaled so the box spans
[0, 1]: seen along +X, u = z and v = y; along +Y, u = x and v = z; along +Z, u = x and v = y
(v measured downwards from the box's top where y is an axis, so an upright image stands
upright). So each face of a box shows the whole texture, and a plane shows it once from
above. A flat axis of the box (zero extent) maps to 0.
"""
from __future__ import annotations

import numpy as np

__all__ = ["default_uvs"]

# per dominant axis: (u axis, v axis, v from the top)
_AXES = ((2, 1, True), (0, 2, False), (0, 1, True))


def default_uvs(positions: np.ndarray) -> np.ndarray:
    """``(3T, 2)`` float64 UVs of the corners ``positions`` (3T, 3) (see the module)."""
    p = np.asarray(positions, dtype=np.float64)
    if len(p) == 0:
        return np.zeros((0, 2))
    lo, hi = p.min(axis=0), p.max(axis=0)
    ext = hi - lo
    unit = (p - lo) / np.where(ext > 0, ext, 1.0)
    tri = p.reshape(-1, 3, 3)
    face = np.abs(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]))
    axis = np.repeat(np.argmax(face, axis=1), 3)
    uv = np.empty((len(p), 2))
    for a, (ua, va, top) in enumerate(_AXES):
        sel = axis == a
        uv[sel, 0] = unit[sel, ua]
        uv[sel, 1] = 1.0 - unit[sel, va] if top else unit[sel, va]
    return uv

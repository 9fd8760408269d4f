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

# per dominant axis (x, y, z): the u axis, the v axis, v measured from the top
_U, _V, _TOP = np.array([2, 0, 0]), np.array([1, 2, 1]), np.array([True, False, True])


def default_uvs(positions: np.ndarray) -> np.ndarray:
    """``(3T, 2)`` float64 UVs of the corners ``positions`` (3T, 3) (see the module)."""
    p = np.asarray(positions, dtype=np.float64)
    if len(p) == 0:
        return np.zeros((0, 2))
    lo, hi = p.min(axis=0), p.max(axis=0)
    ext = hi - lo
    unit = (p - lo) / np.where(ext > 0, ext, 1.0)
    tri = p.reshape(-1, 3, 3)
    e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    face = np.abs(np.stack([e1[:, 1] * e2[:, 2] - e1[:, 2] * e2[:, 1],
                            e1[:, 2] * e2[:, 0] - e1[:, 0] * e2[:, 2],
                            e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]], axis=1))
    axis = np.repeat(np.argmax(face, axis=1), 3)
    rows = np.arange(len(p))
    uv = np.empty((len(p), 2))
    uv[:, 0] = unit[rows, _U[axis]]
    v = unit[rows, _V[axis]]
    uv[:, 1] = np.where(_TOP[axis], 1.0 - v, v)
    return uv

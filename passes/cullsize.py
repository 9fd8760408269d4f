"""How large and how exact a group of a draw is, for the CPU culling (``passes/triangles.py``):
its projected area (is the coverage test worth asking) and the rounding of its world corners
(can the coverage test be trusted with them)."""
from __future__ import annotations

import numpy as np


def projected_area_px(box: np.ndarray, clip_from_local: np.ndarray, size_px) -> float | None:
    """Pixels covered by the screen rectangles of the items' bounding boxes (summed; ``box``
    (8, 4): the mesh's box corners, homogeneous; ``clip_from_local`` (K, 4, 4)), or None when
    a box reaches behind the eye."""
    clip = clip_from_local @ box.T  # (K, 4, 8)
    w = clip[:, 3]
    if (w <= 0.0).any():
        return None
    x, y = clip[:, 0] / w, clip[:, 1] / w
    span_x = np.minimum(x.max(axis=1), 1.0) - np.maximum(x.min(axis=1), -1.0)
    span_y = np.minimum(y.max(axis=1), 1.0) - np.maximum(y.min(axis=1), -1.0)
    area = np.maximum(span_x, 0.0) * np.maximum(span_y, 0.0)
    return float(area.sum()) * size_px[0] * size_px[1] / 4.0


#: the largest rounding of a group's world corners (a few ulps of the products' magnitudes,
#: 2^-50 of them, for the CPU's products and the GPU's V·M alike) the coverage test takes,
#: relative to each item's extent: at 2^-24 an item P pixels across is off by about
#: 6e-8 P pixels (within the margin up to 250,000 pixels); an item 3e14 from the origin
#: (ulp 0.06) by pixels
ROUNDING = 2.0 ** -24


def too_coarse(m: np.ndarray, local: np.ndarray, corners: np.ndarray) -> bool:
    """Are the world ``corners`` (4, K U) of items drawn by ``m`` (K, 4, 4) from ``local``
    corners (4, U) too coarse for the coverage test: rounded by more than :data:`ROUNDING` of an
    item's extent (a projective ``m``, a shadow's, included; a corner at or behind w = 0, or
    one not finite, is too coarse)?"""
    k = len(m)
    c = corners.reshape(4, k, -1)
    if not c.shape[2]:
        return False  # no corners
    w = c[3]
    if not (w > 0.0).all():
        return True
    pts = c[:3] / w  # (3, K, U)
    mag = (np.abs(m) @ np.abs(local)).transpose(1, 0, 2)  # (4, K, U): |m| |p|
    err = 2.0 ** -50 * (mag[:3] + np.abs(pts) * mag[3]) / w
    extent = (pts.max(axis=2) - pts.min(axis=2)).max(axis=0)  # (K,)
    return not (err.max(axis=(0, 2)) <= ROUNDING * extent).all()

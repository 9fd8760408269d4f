"""The order of the transparent pass's items: their view depths (the sorted order's key),
which of their screen rectangles overlap, and whether two may interleave along a ray (the
physical model's ``auto`` order peels only then)."""
from __future__ import annotations

import numpy as np

from .base import View
from .frame import DrawItem, box_corners


def view_depths(items: list[DrawItem], view: View) -> np.ndarray:
    """View depths (scene units in front of the eye) of the items' world bounding-box centres."""
    lo = np.array([it.bounds[0] for it in items]).reshape(-1, 3)
    hi = np.array([it.bounds[1] for it in items]).reshape(-1, 3)
    v = view.view_from_world
    return -((lo + hi) / 2.0 @ v[2, :3] + v[2, 3])


def overlap_matrix(rects: list) -> np.ndarray:
    """(M, M) bool: rectangles i and j (x, y, w, h) share a pixel (i != j)."""
    r = np.array(rects, dtype=np.int64).reshape(-1, 4)
    x0, y0 = r[:, 0], r[:, 1]
    x1, y1 = x0 + r[:, 2], y0 + r[:, 3]
    out = ((x0[:, None] < x1[None]) & (x0[None] < x1[:, None])
           & (y0[:, None] < y1[None]) & (y0[None] < y1[:, None]))
    np.fill_diagonal(out, False)
    return out


def interleaving(view: View, items: list[DrawItem], rects: list) -> tuple[int, int] | None:
    """The first pair (i, j) of ``items`` (on screen in ``rects``) that the sorted order may
    blend wrongly, or None: their rectangles share a pixel, their bounding boxes' view-depth
    ranges overlap, and no plane x_k = c between their world bounding boxes has the one
    :func:`view_depths` puts nearer on the eye's side. Such a plane makes every ray from the
    eye meet the item on its side first; so do disjoint depth ranges. (Exact for convex
    items, as ``sorted`` is.)"""
    if len(items) < 2:
        return None
    z = box_corners(items) @ view.view_from_world[2]  # (M, 8) view z (-depth) of the corners
    near, far = -z.max(axis=1), -z.min(axis=1)
    both = overlap_matrix(rects) & (near[:, None] < far[None]) & (near[None] < far[:, None])
    pairs = np.argwhere(np.triu(both))
    if not len(pairs):
        return None
    lo = np.array([it.bounds[0] for it in items]).reshape(-1, 3)
    hi = np.array([it.bounds[1] for it in items]).reshape(-1, 3)
    eye = np.linalg.solve(view.view_from_world, [0.0, 0.0, 0.0, 1.0])
    eye, depth = eye[:3] / eye[3], view_depths(items, view)
    for i, j in pairs:
        if not any(_front(a, b, k, lo, hi, eye, depth)
                   for a, b in ((i, j), (j, i)) for k in range(3)):
            return int(i), int(j)
    return None


def _front(a, b, k, lo, hi, eye, depth) -> bool:
    """Does the plane x_k = lo[b, k] part boxes a and b (a below it), with the item on the
    eye's side also the nearer by ``depth`` (the sorted order right on every ray)?"""
    if hi[a, k] > lo[b, k]:
        return False
    first, second = (a, b) if eye[k] <= lo[b, k] else (b, a)
    return bool(depth[first] < depth[second])

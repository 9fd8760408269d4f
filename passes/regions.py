"""Convex screen regions of mirrors seen in mirrors: what the reflection pass skips by.

A reflection of level k can only cover the pixels where its mirror is visible inside the
reflection of level k − 1, and so on up to the real view: inside the intersection of the
mirrors' screen polygons along the chain (each cut by the clip plane and the near plane of the
view it is seen through, as GL clips it). The pass keeps that intersection per reflection, as
a convex polygon in window pixels (x right, y up from the bottom-left corner, as
``glScissor``), grown by :data:`MARGIN` pixels at every level so that it holds every pixel
centre GL may rasterise there; a mirror whose polygon misses it is not visible inside the
reflection, and the polygon's bounding rectangle is the reflection's scissor.

Only the mirrors' shapes are known here, not what hides them: a mirror behind another one at
the same level passes this test (the occlusion query of the pass catches that).
"""
from __future__ import annotations

import weakref

import numpy as np

from . import math3d
from .frame import DrawItem

#: pixels a region grows by at each level (GL rasterises float32 positions; a pixel centre is
#: covered when it lies inside the triangle, up to sub-pixel snapping)
MARGIN = 1.0
#: twice the area (pixels²) below which a polygon holds no pixel centre
_EMPTY = 1e-9
#: distance from a view's clip plane, relative to the coordinates' size, within which GL's
#: float32 clip distance may keep a point (a mirror lying in the plane of the mirror it is
#: seen through: its region is the whole of it, not what rounding leaves)
ON_PLANE = 1e-6

_HULLS: "weakref.WeakKeyDictionary[DrawItem, np.ndarray]" = weakref.WeakKeyDictionary()


def hull2d(points: np.ndarray) -> np.ndarray:
    """The convex hull (K, 2) of 2D ``points``, counter-clockwise, no repeated vertex
    (monotone chain)."""
    p = np.unique(np.asarray(points, dtype=np.float64).reshape(-1, 2), axis=0)
    if len(p) < 3:
        return p

    def half(pts):
        out: list = []
        for q in pts:
            while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (q[1] - out[-2][1])
                                     - (out[-1][1] - out[-2][1]) * (q[0] - out[-2][0])) <= 0:
                out.pop()
            out.append(q)
        return out[:-1]

    return np.array(half(p) + half(p[::-1]))


def mirror_outline(item: DrawItem) -> np.ndarray:
    """The convex hull of a planar mirror's corners, (K, 3) world points in order around it
    (computed once per item)."""
    hit = _HULLS.get(item)
    if hit is None:
        p = np.asarray(item.world_positions, dtype=np.float64)
        n = item.plane.normal if item.plane is not None else np.array([0.0, 1.0, 0.0])
        u = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 0.0, 1.0])
        u /= np.linalg.norm(u)
        v = np.cross(n, u)
        origin = p.mean(axis=0)
        h = hull2d(np.c_[(p - origin) @ u, (p - origin) @ v])
        hit = _HULLS[item] = origin + h[:, :1] * u + h[:, 1:2] * v
    return hit


def cut(poly: np.ndarray, dist: np.ndarray) -> np.ndarray:
    """The part of the convex polygon ``poly`` (K, D), vertices in order, where ``dist`` (K,),
    an affine function of the points, is ≥ 0 (one Sutherland–Hodgman step)."""
    if (dist >= 0.0).all():
        return poly
    out = []
    k = len(poly)
    for i in range(k):
        j = (i + 1) % k
        if dist[i] >= 0.0:
            out.append(poly[i])
        if (dist[i] >= 0.0) != (dist[j] >= 0.0):
            t = dist[i] / (dist[i] - dist[j])
            out.append(poly[i] + t * (poly[j] - poly[i]))
    return np.array(out).reshape(-1, poly.shape[1])


def clip(subject: np.ndarray, region: np.ndarray) -> np.ndarray:
    """``subject`` ∩ ``region``, both convex polygons (K, 2) in counter-clockwise order."""
    out = subject
    for i in range(len(region)):
        if len(out) == 0:
            break
        a, b = region[i], region[(i + 1) % len(region)]
        e = b - a
        out = cut(out, e[0] * (out[:, 1] - a[1]) - e[1] * (out[:, 0] - a[0]))
    return out


def area2(poly: np.ndarray) -> float:
    """Twice the signed area of polygon ``poly`` (K, 2) (> 0: counter-clockwise)."""
    if len(poly) < 3:
        return 0.0
    x, y = poly[:, 0], poly[:, 1]
    return float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def holds(outer: np.ndarray, inner: np.ndarray) -> bool:
    """Does the convex polygon ``outer`` (counter-clockwise) hold every vertex of ``inner``?"""
    if len(outer) < 3:
        return False
    e = np.roll(outer, -1, axis=0) - outer  # (K, 2) edges
    d = inner[None, :, :] - outer[:, None, :]  # (K, J, 2)
    return bool((e[:, None, 0] * d[..., 1] - e[:, None, 1] * d[..., 0] >= 0.0).all())


def thickness(poly: np.ndarray) -> float:
    """2 · area / perimeter of a convex polygon (pixels): its width, for a thin one."""
    if len(poly) < 3:
        return 0.0
    perimeter = float(np.linalg.norm(np.roll(poly, -1, axis=0) - poly, axis=1).sum())
    return abs(area2(poly)) / perimeter if perimeter > 0.0 else 0.0


def grown(poly: np.ndarray, margin: float = MARGIN) -> np.ndarray:
    """``poly`` ⊕ the square [−margin, margin]² (a convex polygon, counter-clockwise)."""
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], dtype=np.float64) * margin
    return hull2d((poly[:, None, :] + corners[None]).reshape(-1, 2))


def screen(size_px) -> np.ndarray:
    """The whole window as a region."""
    w, h = size_px
    return np.array([[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]])


def seen(view, item: DrawItem, region: np.ndarray) -> np.ndarray | None:
    """The region (K, 2) of mirror ``item`` seen through ``view`` inside ``region``: its
    outline cut by the view's clip plane (within :data:`ON_PLANE`) and near plane, projected,
    grown by :data:`MARGIN`, intersected with ``region``; None when that holds no pixel."""
    if len(region) < 3:
        return None
    poly = mirror_outline(item)
    if view.clip_plane is not None:  # kept within GL's float32 rounding of the plane
        d = poly @ view.clip_plane.normal + view.clip_plane.d
        poly = cut(poly, d + ON_PLANE * max(1.0, abs(view.clip_plane.d), np.abs(poly).max()))
    if len(poly):
        m = view.clip_from_world
        poly = cut(poly, poly @ (m[2, :3] + m[3, :3]) + (m[2, 3] + m[3, 3]))  # z + w >= 0
    if len(poly) < 3:
        return None
    px, _ = math3d.project_to_pixels(poly, view.clip_from_world, view.size_px)
    px[:, 1] = view.size_px[1] - px[:, 1]  # y up, as glScissor
    out = clip(grown(hull2d(px)), region)
    return out if abs(area2(out)) > _EMPTY else None


def rect(poly: np.ndarray, size_px) -> tuple[int, int, int, int]:
    """The pixel rectangle (x, y, w, h, from the bottom left) holding region ``poly``."""
    w, h = size_px
    x0, y0 = np.floor(poly.min(axis=0))
    x1, y1 = np.ceil(poly.max(axis=0))
    x0, y0 = max(0, int(x0)), max(0, int(y0))
    x1, y1 = min(w, int(x1)), min(h, int(y1))
    return x0, y0, max(0, x1 - x0), max(0, y1 - y0)

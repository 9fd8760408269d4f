"""Screen rectangles of world point sets: the pixel rectangle (x, y, w, h from the bottom
left, a pixel of margin) holding the part of each set's convex hull in front of the near plane,
as :meth:`passes.base.View.screen_rects` gives them (scissors and skip tests of the passes).

:func:`shows_inside` says when one point settles that a set's rectangle overlaps a given one;
:func:`bounding_rect` and :func:`intersect_rects` combine rectangles (``passes.base`` exports
them too).

Few points wholly in front of the near plane are projected in Python floats (fewer numpy calls
than the numbers), more by numpy; the two give the same rectangles but where a rounding puts
an edge on the other side of a pixel boundary (the margin holds either).
"""
from __future__ import annotations

import math

import numpy as np

#: point sets larger than this that the near plane cuts get the whole screen as their rectangle
MAX_CUT_POINTS = 16
#: at most this many points in all are projected in Python floats
FEW_POINTS = 64


def rects(clip_from_world: np.ndarray, rows: list, points, size_px) -> list:
    """Per point set of ``points`` (M, N, 3) its rectangle, or None when none of its hull's
    part in front of the near plane is on the ``size_px`` screen. ``rows``: the rows of
    ``clip_from_world`` as Python floats."""
    points = np.asarray(points, dtype=np.float64)
    w, h = size_px
    if points.shape[0] * points.shape[1] > FEW_POINTS:
        return _rects_of_many(clip_from_world, points, w, h)
    return _rects_of_sets(clip_from_world, rows, points.tolist(), w, h, points)


def rects_of_sets(clip_from_world: np.ndarray, rows: list, sets: list, size_px) -> list:
    """:func:`rects` of M point sets of N points each given as sequences of (x, y, z) in
    Python floats (kept by the caller: no array is made for few points)."""
    w, h = size_px
    if len(sets) * len(sets[0]) > FEW_POINTS:
        return _rects_of_many(clip_from_world, np.array(sets, dtype=np.float64), w, h)
    return _rects_of_sets(clip_from_world, rows, sets, w, h)


def _rects_of_sets(m: np.ndarray, rows: list, sets: list, w: int, h: int, points=None):
    """:func:`_rects_of_few`, the sets the near plane may cut by numpy (``points``: the sets
    as an array, when there is one)."""
    out = _rects_of_few(rows, sets, w, h)
    cut = [i for i, r in enumerate(out) if r is _CUT]
    if cut:
        cut_points = points[cut] if points is not None else np.array(
            [sets[i] for i in cut], dtype=np.float64)
        for i, r in zip(cut, _rects_of_many(m, cut_points, w, h)):
            out[i] = r
    return out


def _rects_of_many(m: np.ndarray, points: np.ndarray, w: int, h: int) -> list:
    """:func:`rects` by numpy, ``m`` the clip_from_world matrix (the hulls the near plane
    cuts are cut at it as GL clips them)."""
    clip = points @ m[:, :3].T + m[:, 3]
    s = clip[..., 2] + clip[..., 3]  # >= 0: on or in front of the near plane (w >= near)
    front = s >= 0.0
    if front.all() and (clip[..., 3] > 0.0).all():
        return _rects_in_front(clip, w, h)
    behind_near = ~front.any(axis=1)
    cut = ~behind_near & ~front.all(axis=1)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        ndc = clip[..., :2] / clip[..., 3:4]  # used only where w >= near
    lo = np.where(front[..., None], ndc, np.inf).min(axis=1)
    hi = np.where(front[..., None], ndc, -np.inf).max(axis=1)
    whole = np.zeros(len(clip), dtype=bool)
    if cut.any():
        if clip.shape[1] > MAX_CUT_POINTS:
            whole = cut
        else:  # the hull's edges from a point in front to one behind, cut at the plane
            c, sc = clip[cut], s[cut]
            si, sj = sc[:, :, None], sc[:, None, :]
            edge = (si >= 0.0) & (sj < 0.0)
            t = np.where(edge, si / np.where(edge, si - sj, 1.0), 0.0)[..., None]
            q = c[:, :, None] + t * (c[:, None, :] - c[:, :, None])  # w = near > 0
            qn = (q[..., :2] / np.where(edge, q[..., 3], 1.0)[..., None]).reshape(
                len(c), -1, 2)
            e = edge.reshape(len(c), -1, 1)
            lo[cut] = np.minimum(lo[cut], np.where(e, qn, np.inf).min(axis=1))
            hi[cut] = np.maximum(hi[cut], np.where(e, qn, -np.inf).max(axis=1))
    off = (hi < -1).any(axis=1) | (lo > 1).any(axis=1)
    with np.errstate(invalid="ignore"):
        x0 = np.maximum(0, np.floor((lo[:, 0] + 1) / 2 * w) - 1)
        y0 = np.maximum(0, np.floor((lo[:, 1] + 1) / 2 * h) - 1)
        x1 = np.minimum(w, np.ceil((hi[:, 0] + 1) / 2 * w) + 1)
        y1 = np.minimum(h, np.ceil((hi[:, 1] + 1) / 2 * h) + 1)
    out = []
    for i in range(len(clip)):
        if behind_near[i]:
            out.append(None)
        elif whole[i]:
            out.append((0, 0, w, h))
        elif off[i] or x1[i] <= x0[i] or y1[i] <= y0[i]:
            out.append(None)
        else:
            out.append((int(x0[i]), int(y0[i]), int(x1[i] - x0[i]), int(y1[i] - y0[i])))
    return out


def _rects_of_few(rows, sets: list, w: int, h: int) -> list:
    """:func:`rects` of point sets ``sets`` (lists of [x, y, z]) in Python floats,
    ``rows`` the rows of ``clip_from_world``; :data:`_CUT` for a set with a point not in front
    of the near plane (w > 0 and z + w >= 0: the numpy path cuts its hull there)."""
    (a0, a1, a2, a3), (b0, b1, b2, b3), (c0, c1, c2, c3), (d0, d1, d2, d3) = rows
    out = []
    for pts in sets:
        lx = ly = math.inf
        hx = hy = -math.inf
        for x, y, z in pts:
            cw = d0 * x + d1 * y + d2 * z + d3
            if not (cw > 0.0 and c0 * x + c1 * y + c2 * z + c3 + cw >= 0.0):
                out.append(_CUT)
                break
            nx = (a0 * x + a1 * y + a2 * z + a3) / cw
            ny = (b0 * x + b1 * y + b2 * z + b3) / cw
            if nx < lx:
                lx = nx
            if nx > hx:
                hx = nx
            if ny < ly:
                ly = ny
            if ny > hy:
                hy = ny
        else:
            out.append(_pixel_rect(lx, ly, hx, hy, w, h))
    return out


_CUT = object()  # a set of _rects_of_few's that the near plane may cut


def _pixel_rect(lx: float, ly: float, hx: float, hy: float, w: int, h: int):
    """The pixel rectangle (x, y, w, h) of the NDC box [lx, hx] x [ly, hy] with a pixel of
    margin, clamped to the ``w`` x ``h`` screen; None when it misses the screen."""
    if hx < -1 or hy < -1 or lx > 1 or ly > 1:
        return None
    x0 = max(0, math.floor((lx + 1) / 2 * w) - 1)
    y0 = max(0, math.floor((ly + 1) / 2 * h) - 1)
    x1 = min(w, math.ceil((hx + 1) / 2 * w) + 1)
    y1 = min(h, math.ceil((hy + 1) / 2 * h) + 1)
    return None if x1 <= x0 or y1 <= y0 else (x0, y0, x1 - x0, y1 - y0)


def _rects_in_front(clip: np.ndarray, w: int, h: int) -> list:
    """:func:`_rects_of_many` where every point is in front of the near plane (w > 0):
    the same numbers, the last steps in Python floats (fewer numpy calls for few sets)."""
    ndc = clip[..., :2] / clip[..., 3:4]
    return [_pixel_rect(lx, ly, hx, hy, w, h)
            for (lx, ly), (hx, hy) in zip(ndc.min(axis=1).tolist(), ndc.max(axis=1).tolist())]


def shows_inside(rows, point, rect, size_px) -> bool:
    """Does world ``point`` ``(x, y, z)`` (Python floats) lie in front of the near plane and
    project strictly inside the pixel rectangle ``rect`` (x, y, w, h) of the ``size_px``
    screen (``rows``: as :func:`rects`)? Then the rectangle :func:`rects` gives any point set
    whose hull holds it overlaps ``rect`` (it holds the pixel of each of the hull's points in
    front, with a pixel of margin). False says nothing."""
    (a0, a1, a2, a3), (b0, b1, b2, b3), (c0, c1, c2, c3), (d0, d1, d2, d3) = rows
    x, y, z = point
    cw = d0 * x + d1 * y + d2 * z + d3
    if not (cw > 0.0 and c0 * x + c1 * y + c2 * z + c3 + cw >= 0.0):
        return False
    w, h = size_px
    px = ((a0 * x + a1 * y + a2 * z + a3) / cw + 1) / 2 * w
    py = ((b0 * x + b1 * y + b2 * z + b3) / cw + 1) / 2 * h
    rx, ry, rw, rh = rect
    return max(0, rx) < px < min(w, rx + rw) and max(0, ry) < py < min(h, ry + rh)


def bounding_rect(rects):
    """The rectangle (x, y, w, h) holding all of ``rects`` (None when there are none)."""
    rects = iter(rects)
    first = next(rects, None)
    if first is None:
        return None
    x0, y0, w, h = first
    x1, y1 = x0 + w, y0 + h
    for x, y, w, h in rects:
        x0, y0, x1, y1 = min(x0, x), min(y0, y), max(x1, x + w), max(y1, y + h)
    return x0, y0, x1 - x0, y1 - y0


def intersect_rects(a, b):
    if a is None:
        return b
    x0, y0 = max(a[0], b[0]), max(a[1], b[1])
    x1, y1 = min(a[0] + a[2], b[0] + b[2]), min(a[1] + a[3], b[1] + b[3])
    return x0, y0, max(0, x1 - x0), max(0, y1 - y0)

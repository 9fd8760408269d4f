"""Where projected shadows fall: the shadow matrix about a nearby origin, the slab of what may
cast, and the screen rectangles of casters' shadows (pure float64 math for the shadow pass).

A light here is homogeneous, ``(4,)`` (or a :class:`passes.frame.Light`, its ``position``):
w = 1 a point light at xyz, w = 0 a directional light whose xyz points towards the light. The
sample lights of an area light (:func:`passes.area_light.sample_lights`) are lights of the
same kind, one row each. A receiver plane is ``(n, d)``: n·x + d = 0, front side > 0.
"""
from __future__ import annotations

import numpy as np

from . import math3d
from .base import View
from .frame import DrawItem, box_corners


def _position(light) -> np.ndarray:
    return np.asarray(getattr(light, "position", light), dtype=np.float64)


def slab_planes(light, n: np.ndarray, d: float) -> list[np.ndarray] | np.ndarray:
    """World planes (4,) whose front sides (≥ 0) bound what may cast onto the plane (n, d):
    the receiver's front side, and for a point light the side of the plane through the light
    parallel to the receiver that faces the receiver. K lights of one kind, (K, 4): their
    planes at once, (K, P, 4)."""
    pos = _position(light)
    if pos.ndim == 2:
        planes = np.broadcast_to(np.array([*n, d]), (len(pos), 1, 4))
        if pos[0, 3] == 0.0:
            return planes
        side = np.concatenate([np.broadcast_to(-n, (len(pos), 3)),
                               (pos[:, :3] / pos[:, 3:]) @ n[:, None]], axis=1)
        return np.concatenate([planes, side[:, None]], axis=1)
    planes = [np.array([*n, d])]
    if pos[3] != 0.0:
        lxyz = pos[:3] / pos[3]
        planes.append(np.array([*(-n), float(n @ lxyz)]))
    return planes


def shadow_about(light, n: np.ndarray, d: float, origin: np.ndarray) -> np.ndarray:
    """The shadow matrix for coordinates relative to ``origin`` (world x − origin).

    In world coordinates far from the origin the entries of S grow with the square of the
    distance (P·L ~ 1e18 at 1e9) and cancel badly once composed with the model and view
    matrices; about a nearby origin (the casters' centroid, or the eye) they stay the
    size of the scene. The world
    shadow matrix is T(origin) · S_o · T(−origin). K lights (K, 4): K matrices (K, 4, 4).
    """
    pos = _position(light)
    shifted = np.concatenate([pos[..., :3] - pos[..., 3:] * origin, pos[..., 3:]], axis=-1)
    return math3d.shadow_matrix(shifted, n, d + float(n @ origin))


def caster_boxes(items: list[DrawItem], planes: np.ndarray):
    """``(corners, behind, beyond)`` of :func:`sample_extents` (no view in them): the items'
    world bounding-box corners (M, 8, 4), whether each box is wholly behind the receiver (M,),
    wholly beyond each light (K, M); ``planes`` (K, P, 4)."""
    c = box_corners(items)  # (M, 8, 4)
    behind = (c @ planes[0, 0] <= 0.0).all(axis=1)
    beyond = ((c[None] @ planes[:, None, 1, :, None])[..., 0] <= 0.0).all(axis=2) \
        if planes.shape[1] > 1 else np.zeros((len(planes), len(c)), bool)
    return c, behind, beyond


def shadow_corners(boxes, S_o: np.ndarray, origin: np.ndarray):
    """``(points, finite)``: the shadows of the :func:`caster_boxes` corners through K shadow
    matrices ``S_o`` (K, 4, 4) about ``origin`` (:func:`shadow_about`), in world space (no
    view in them): ``points`` (K, M, 8, 3) and ``finite`` (K, M), whether every corner of the
    box projects with w' > 0 (its points are then those of its shadow, else 0)."""
    proj = (boxes[0] - np.append(origin, 0.0))[None] @ np.swapaxes(S_o, 1, 2)[:, None]
    w = proj[..., 3]  # (K, M, 8)
    finite = (w > 1e-12 * np.abs(proj[..., :3]).max(axis=(2, 3))[..., None]).all(axis=2)
    with np.errstate(divide="ignore", invalid="ignore"):
        points = np.where(finite[..., None, None], proj[..., :3] / w[..., None] + origin, 0.0)
    return points, finite


def sample_extents(items: list[DrawItem], planes: np.ndarray, S_o: np.ndarray,
                   origin: np.ndarray, view: View, *, boxes=None
                   ) -> list[list[tuple[tuple | None, str | None]]]:
    """Per light of K lights of one kind (the samples of an area light), per item, ``(rect,
    None)``: a pixel rectangle (x, y, w, h from the bottom left) holding all of its shadow
    through ``view``, or ``(None, why)`` when it casts nothing visible (:func:`extents_in`).
    ``planes`` (K, P, 4): their :func:`slab_planes`, ``S_o`` (K, 4, 4): their shadow matrices
    about ``origin``; ``boxes``: the :func:`caster_boxes` of ``items`` and ``planes``, when the
    caller keeps them."""
    boxes = caster_boxes(items, planes) if boxes is None else boxes
    return extents_in(view, boxes, shadow_corners(boxes, S_o, origin))


def extents_in(view: View, boxes, corners, sets: list | None = None
               ) -> list[list[tuple[tuple | None, str | None]]]:
    """Per light, per item ``(rect, None)`` or ``(None, why)`` through ``view``, from the
    :func:`caster_boxes` ``boxes`` and their :func:`shadow_corners` ``corners`` (``sets``:
    its points as K·M lists of 8 ``[x, y, z]``, when the caller keeps them so).

    Decided from the world bounding boxes, all at once: wholly behind the receiver, wholly
    beyond the light, or a shadow whose rectangle misses the view. The rectangle is that of the
    box's projected corners when all of them project with w' > 0 (their hull then holds the
    projection of the clipped box), else the whole view."""
    _, behind, beyond = boxes
    points, finite = corners
    K, M = finite.shape
    rects = (view.screen_rects(points.reshape(K * M, 8, 3)) if sets is None
             else view.point_set_rects(sets))
    out = []
    for k in range(K):
        row = []
        for i in range(M):
            if behind[i]:
                row.append((None, "is behind the receiver"))
            elif beyond[k, i]:
                row.append((None, "is beyond the light"))
            elif not finite[k, i]:
                row.append(((0, 0, *view.size_px), None))
            elif rects[k * M + i] is None:
                row.append((None, "casts its shadow outside the view"))
            else:
                row.append((rects[k * M + i], None))
        out.append(row)
    return out

"""The transform gizmo's geometry and drags, in window pixels (x right, y down): pure math,
no Dear PyGui (the viewport draws what :func:`handles` returns; the navigator turns drags into
:func:`actions.apply_transform`).

The gizmo sits at the centre of the selection and is :data:`SIZE_PX` long on screen
whatever the distance (at most :data:`MAX_SHARE` of a small viewport's height). Modes (:data:`editor.state.GIZMO_MODES`):

- ``translate``: an arrow per world axis (X red, Y green, Z blue) moves along that axis; the
  square at the centre moves in the view plane. An arrow pointing at the viewer is hidden.
- ``rotate``: a ring per world axis turns about that axis (through the origin).
- ``scale``: a line with a box per axis of the object's own frame scales along it; the centre
  box scales uniformly.

A drag turns the mouse's motion into a world change: along an axis, the closest point of the
mouse's ray to the axis line; in the view plane, the ray's hit on the plane through the origin
facing the camera; a rotation, the angle the mouse turned about the gizmo's centre on screen;
a scale, the ratio of the mouse's distances from the centre along the axis on screen. With
snapping, lengths go in steps of ``snap_length``, angles of ``snap_angle_deg`` and factors of
``snap_factor`` (:class:`editor.state.ViewState`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planefx.passes import frame as fr
from planefx.passes import math3d

from ..actions import pixel_ray

__all__ = ["axis_rotation", "Handle", "Drag", "SIZE_PX", "PICK_PX", "AXIS_COLORS", "handles",
           "hit"]

SIZE_PX = 90.0
MAX_SHARE = 0.3
PICK_PX = 8.0
CENTRE_PX = 7.0
AXIS_COLORS = ((235, 70, 70), (110, 210, 60), (70, 130, 245))
_RING_POINTS = 64


@dataclass(frozen=True)
class Handle:
    """One grabbable part: ``axis`` 0, 1, 2 or None (the centre: the view plane, or all
    axes); ``points`` (N, 2) window pixels of its polyline (``closed``: a ring, whose
    ``facing`` (N,) says which points are on the half turned to the viewer); ``box`` a
    square's half size in pixels drawn at the last point (0: none)."""

    mode: str
    axis: int | None
    points: np.ndarray
    color: tuple[int, int, int]
    closed: bool = False
    box: float = 0.0
    facing: np.ndarray | None = None


def size_px(camera: fr.Camera) -> float:
    """The gizmo's length on screen in ``camera``'s viewport."""
    return min(SIZE_PX, MAX_SHARE * camera.size_px[1])


def _scale_world(camera: fr.Camera, origin) -> float:
    """World length of the gizmo (:func:`size_px` pixels) at ``origin``'s view depth."""
    depth = -float((camera.view_from_world @ np.array([*origin, 1.0]))[2])
    return math3d.world_per_pixel(max(depth, camera.near), camera.fov_y_rad,
                                  camera.size_px[1]) * size_px(camera)


def _px(camera: fr.Camera, points):
    return math3d.project_to_pixels(points, camera.clip_from_world, camera.size_px)


def handles(camera: fr.Camera, origin, axes, mode: str) -> list[Handle]:
    """The handles of the gizmo at world point ``origin`` with unit axes ``axes`` (3, 3), one
    per row (world axes for translate and rotate, the object's for scale), as seen by
    ``camera``. Empty when the origin is behind the camera."""
    origin = np.asarray(origin, dtype=np.float64)
    (c,), front = _px(camera, [origin])
    if not front[0]:
        return []
    length = _scale_world(camera, origin)
    out = []
    for k in range(3):
        a = np.asarray(axes[k], dtype=np.float64)
        col = AXIS_COLORS[k]
        if mode == "rotate":
            u = np.cross(a, np.eye(3)[int(np.argmin(np.abs(a)))])
            u /= np.linalg.norm(u)
            v = np.cross(a, u)
            ang = np.linspace(0.0, 2.0 * math.pi, _RING_POINTS, endpoint=False)
            ring = origin + length * (np.outer(np.cos(ang), u) + np.outer(np.sin(ang), v))
            pts, ok = _px(camera, ring)
            if ok.all():
                facing = (ring - origin) @ (np.asarray(camera.eye) - origin) >= 0.0
                out.append(Handle(mode, k, pts, col, closed=True, facing=facing))
            continue
        pts, ok = _px(camera, [origin, origin + length * a])
        if not ok.all() or np.linalg.norm(pts[1] - pts[0]) < 0.15 * size_px(camera):
            continue  # pointing at (or away from) the viewer: not grabbable
        out.append(Handle(mode, k, pts, col, box=4.0 if mode == "scale" else 0.0))
    if mode in ("translate", "scale"):
        out.append(Handle(mode, None, np.array([c]), (230, 230, 230), box=CENTRE_PX))
    return out


def _segment_distance(p, a, b) -> float:
    ab = b - a
    t = float(np.clip((p - a) @ ab / max(float(ab @ ab), 1e-12), 0.0, 1.0))
    return float(np.linalg.norm(p - (a + t * ab)))


def hit(hs: list[Handle], pos_px) -> Handle | None:
    """The handle under ``pos_px`` (within :data:`PICK_PX`), the nearest when several are."""
    p = np.asarray(pos_px, dtype=np.float64)
    best, best_d = None, PICK_PX
    for h in hs:
        if h.box and len(h.points) == 1:
            d = float(np.max(np.abs(p - h.points[0]))) - h.box
            d = max(d, 0.0) * 0.5  # the centre wins ties with an axis through it
        else:
            pts = np.vstack([h.points, h.points[:1]]) if h.closed else h.points
            d = min(_segment_distance(p, pts[i], pts[i + 1]) for i in range(len(pts) - 1))
            if h.box:
                d = min(d, max(float(np.max(np.abs(p - pts[-1]))) - h.box, 0.0))
        if d <= best_d:
            best, best_d = h, d
    return best


def _axis_param(o, d, origin, a) -> float | None:
    """Parameter s of the point ``origin + s·a`` closest to the ray ``o + t·d`` (None when the
    ray runs along the axis)."""
    w = o - origin
    b = float(d @ a)
    denom = 1.0 - b * b
    if denom < 1e-6:
        return None
    return (b * float(d @ w) - float(a @ w)) / -denom


def _snap(x: float, step: float) -> float:
    return round(x / step) * step if step > 0 else x


class Drag:
    """A drag that started on handle ``handle`` of the gizmo at ``origin`` (world) with axes
    ``axes``, the mouse at ``start_px``. :meth:`change` gives the change so far for the mouse
    at ``pos_px``: ``{"translate": vec}``, ``{"rotate": 3x3, "pivot": origin}`` or
    ``{"scale": factors}``, or None when the motion means nothing (a ray along the axis)."""

    def __init__(self, camera: fr.Camera, handle: Handle, origin, axes, start_px):
        self.camera, self.handle = camera, handle
        self.origin = np.asarray(origin, dtype=np.float64)
        self.axes = np.asarray(axes, dtype=np.float64)
        self.start = np.asarray(start_px, dtype=np.float64)
        (self.centre,), _ = _px(camera, [self.origin])
        self._s0 = self._along(start_px)
        self._p0 = self._on_view_plane(start_px)
        #: scene units of a tenth of a pixel at the origin (what results are kept to)
        self.precision = _scale_world(camera, self.origin) / size_px(camera) / 10.0

    def _along(self, pos_px):
        if self.handle.axis is None:
            return None
        o, d = pixel_ray(self.camera, pos_px)
        return _axis_param(o, d, self.origin, self.axes[self.handle.axis])

    def _on_view_plane(self, pos_px):
        o, d = pixel_ray(self.camera, pos_px)
        n = np.asarray(self.camera.eye, dtype=np.float64) - self.origin
        n /= np.linalg.norm(n)
        den = float(d @ n)
        if abs(den) < 1e-9:
            return None
        return o + d * (float((self.origin - o) @ n) / den)

    def change(self, pos_px, *, snap=None) -> dict | None:
        """``snap``: (length, angle_deg, factor) steps, or None for no snapping."""
        h, p = self.handle, np.asarray(pos_px, dtype=np.float64)
        if h.mode == "translate":
            if h.axis is None:
                p1 = self._on_view_plane(p)
                if p1 is None or self._p0 is None:
                    return None
                delta = p1 - self._p0
                if snap:
                    delta = np.array([_snap(x, snap[0]) for x in delta])
                return {"translate": delta}
            s1 = self._along(p)
            if s1 is None or self._s0 is None:
                return None
            ds = s1 - self._s0
            if snap:
                ds = _snap(ds, snap[0])
            return {"translate": ds * self.axes[h.axis]}
        if h.mode == "rotate":
            a0 = math.atan2(*(self.start - self.centre)[::-1])
            a1 = math.atan2(*(p - self.centre)[::-1])
            turn = (a1 - a0 + math.pi) % (2.0 * math.pi) - math.pi
            axis = self.axes[h.axis]
            facing = float(axis @ (np.asarray(self.camera.eye) - self.origin)) > 0
            # a positive turn about an axis pointing at the viewer looks counter-clockwise,
            # which is a decreasing screen angle (screen y points down)
            angle = -turn if facing else turn
            if snap:
                angle = math.radians(_snap(math.degrees(angle), snap[1]))
            return {"rotate": axis_rotation(axis, angle), "pivot": self.origin}
        # scale
        r0, r1 = self.start - self.centre, p - self.centre
        if h.axis is None:
            f = float(np.linalg.norm(r1)) / max(float(np.linalg.norm(r0)), 1e-9)
            f = max(_snap(f, snap[2]) if snap else f, 0.01)
            return {"scale": (f, f, f)}
        u = h.points[-1] - h.points[0]
        u /= max(float(np.linalg.norm(u)), 1e-9)
        f = float(r1 @ u) / (float(r0 @ u) if abs(float(r0 @ u)) > 1e-9 else 1e-9)
        f = max(_snap(f, snap[2]) if snap else f, 0.01)
        factors = [1.0, 1.0, 1.0]
        factors[h.axis] = f
        return {"scale": tuple(factors)}


def axis_rotation(axis, angle: float) -> np.ndarray:
    """(3, 3) rotation by ``angle`` radians about unit ``axis`` (right-handed)."""
    x, y, z = axis
    c, s = math.cos(angle), math.sin(angle)
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + s * k + (1.0 - c) * (k @ k)

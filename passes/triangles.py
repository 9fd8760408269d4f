"""Which triangles of a draw can change a pixel: the scene painter's CPU culling.

On llvmpipe a triangle costs about 200 ns of single-threaded vertex and setup work whatever its
size, one that GL culls (a back face) about 35 ns, and a frame of small objects spends most of
its time on triangles that cover no pixel centre at all (an icosphere of 1280 triangles 10
pixels across). numpy decides the same thing faster, for all items of a draw at once: a
triangle is left out when

- its screen bounding box holds no pixel centre inside the viewport and scissor (with a margin
  of 1/32 pixel for rounding: llvmpipe snaps to 1/256 pixel; the float64 positions here and
  the float32 ones of the GPU differ by far less), or
- ``faces`` asks for one side and it clearly faces the other way (the same test as GL's
  culling, kept on both sides when it is within rounding of edge-on, so GL decides those).

Both rules only remove triangles that produce no fragment, so the image is the same to the bit.
A triangle with a corner at or behind the eye plane (clip w <= 0) is always kept. Only valid
without MSAA (samples sit off the pixel centre): the painter asks for it then.
"""
from __future__ import annotations

import weakref
from typing import TYPE_CHECKING

import numpy as np

from . import topology
from .frame import Mesh

if TYPE_CHECKING:
    from .base import View

#: pixels of slack around each triangle's bounding box
MARGIN_PX = 1.0 / 32.0
_XYW = np.array([0, 1, 3])  # the rows of a clip matrix the coverage test needs
#: relative width of "edge-on" for the facing test
EDGE_ON = 1e-6

#: per mesh object (not key: a mesh the scene no longer holds takes its entry with it)
_MESHES: "weakref.WeakKeyDictionary[Mesh, tuple]" = weakref.WeakKeyDictionary()


def mesh_data(mesh: Mesh):
    """``(corners, tri, normals, offsets, tol, box)`` of ``mesh`` (cached by key): its distinct
    corner positions (U, 3), each triangle's corner ids (3, T), face normals by winding
    (3, T, unnormalised), n·p0 per triangle (T,), the facing tolerance per triangle and unit
    of distance ((T,): :data:`EDGE_ON` |n|; and |n|·max|p|, for a light's w) and the 8 corners
    of its bounding box, homogeneous (8, 4)."""
    hit = _MESHES.get(mesh)
    if hit is None:
        p = np.asarray(mesh.positions, dtype=np.float64)
        corners, ids = topology.weld(p)
        tri = np.ascontiguousarray(ids.reshape(-1, 3).T)
        q = p.reshape(-1, 3, 3)
        normals = np.cross(q[:, 1] - q[:, 0], q[:, 2] - q[:, 0])
        offsets = np.einsum("ij,ij->i", normals, q[:, 0])
        length = EDGE_ON * np.linalg.norm(normals, axis=1)
        tol = (length, length * (float(np.abs(p).max()) if len(p) else 0.0))
        lo, hi = p.min(axis=0), p.max(axis=0)
        box = np.array([[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])])
        hit = _MESHES[mesh] = (corners, tri, np.ascontiguousarray(normals.T), offsets, tol,
                                   box)
    return hit


def visible(mesh: Mesh, clip_from_local: np.ndarray, window, size_px, *, faces: str = "all",
            toward_local: np.ndarray | None = None, coverage: bool = True) -> np.ndarray:
    """(K, T) bool: triangle t of item k may produce a fragment.

    ``clip_from_local`` (K, 4, 4) per item; ``window`` (x, y, w, h) the pixels that can be
    written (viewport within the scissor); ``size_px`` the viewport (w, h). ``faces`` "front" /
    "back" keeps only the triangles facing ``toward_local`` (K, 4): a homogeneous point in
    each item's local coordinates (the eye, or a light; w = 0 a direction) / facing away.
    "back_then_front" returns (K, 2, T): each triangle on exactly one side (nothing is culled
    by GL then: edge-on ones go by sign). ``coverage`` False: only the facing."""
    corners, tri, normals, offsets, (tol_xyz, tol_w), _ = mesh_data(mesh)
    keep = True
    if coverage:
        m = clip_from_local[:, _XYW]  # (K, 3, 4): the rows of clip x, y and w
        clip = m[:, :, :3] @ corners.T + m[:, :, 3:]  # (K, 3, U)
        w = clip[:, 2]
        behind = w <= 0.0
        half = 0.5 / np.where(behind, 1.0, w)
        k = len(clip)
        xy = clip[:, :2] * half[:, None] + 0.5  # (K, 2, U): window x, y over the viewport size
        xy[:, 0] *= size_px[0]
        xy[:, 1] *= size_px[1]
        x0, y0, ww, wh = window
        both = _holds_a_centre(xy.reshape(2 * k, -1), tri,  # x and y of every item at once
                               np.array([[x0], [y0]] * k), np.array([[ww], [wh]] * k))
        both = both.reshape(k, 2, -1)
        keep = both[:, 0] & both[:, 1]
        if behind.any():
            keep |= behind[:, tri[0]] | behind[:, tri[1]] | behind[:, tri[2]]
    if faces == "all":
        return keep
    t = np.asarray(toward_local, dtype=np.float64)
    f = t[:, :3] @ normals - t[:, 3:4] * offsets
    if faces == "back_then_front":
        sides = np.empty((len(f), 2, f.shape[1]), dtype=bool)
        np.greater(f, 0.0, out=sides[:, 1])  # front
        np.logical_not(sides[:, 1], out=sides[:, 0])
        if coverage:
            sides &= keep[:, None]
        return sides
    scale = np.sqrt((t[:, :3] * t[:, :3]).sum(axis=1, keepdims=True))
    tol = scale * tol_xyz + np.abs(t[:, 3:4]) * tol_w
    return keep & ((f > -tol) if faces == "front" else (f < tol))


def _holds_a_centre(s: np.ndarray, tri: np.ndarray, lo_px, n_px) -> np.ndarray:
    """(K, T): the span of each triangle's window coordinates (``s`` (K, U) per corner) holds
    a pixel centre i + 1/2 with lo_px <= i < lo_px + n_px (with the margin; ``lo_px`` and
    ``n_px`` numbers, or (K, 1) arrays: one per row).

    The first and last centre index are rounded and clamped to the window (one past it) per
    corner (ceil, floor and the clamps commute with the min and max over a triangle's
    corners; a first beyond the window or a last before it still never meet), then
    gathered per triangle together (the lasts negated, so one min serves both; ``np.take``, a
    third of fancy indexing's time here), as int32 for many corners (half the bytes to
    gather: 0.6x the time for 64 icospheres)."""
    hi_px = lo_px + n_px - 1
    k = len(s)
    per_corner = np.empty((2 * k, s.shape[1]))  # (2K, U): firsts, then -lasts
    first, last = per_corner[:k], per_corner[k:]
    np.ceil(np.subtract(s, 0.5 + MARGIN_PX, out=first), out=first)
    np.minimum(np.maximum(first, lo_px, out=first), hi_px + 1, out=first)
    np.floor(np.subtract(s, 0.5 - MARGIN_PX, out=last), out=last)
    np.negative(np.minimum(np.maximum(last, lo_px - 1, out=last), hi_px, out=last), out=last)
    if per_corner.size >= 16384:
        per_corner = per_corner.astype(np.int32)
    key = ((id(tri), per_corner.dtype.char, per_corner.shape, per_corner.tobytes())
           if per_corner.nbytes <= _CENTRES_KEY_BYTES else None)
    hit = _CENTRES.get(key)
    if hit is not None and hit[0] is tri:
        return hit[1]
    a, b, c = (np.take(per_corner, corner, axis=1) for corner in tri)
    ends = np.minimum(np.minimum(a, b), c)  # (2K, T)
    held = ends[:k] <= -ends[k:]
    if key is not None:
        held.flags.writeable = False
        if len(_CENTRES) >= _CENTRES_KEPT:
            _CENTRES.clear()
        _CENTRES[key] = (tri, held)
    return held


#: (id of a mesh's corner ids, the clamped first and last centres per corner: their dtype,
#: shape and bytes) -> the result of :func:`_holds_a_centre` (with the corner ids, so a
#: reused id never matches): a camera moving a little mostly leaves every corner's first and
#: last pixel centre as they were
_CENTRES: dict = {}
_CENTRES_KEPT = 64
_CENTRES_KEY_BYTES = 64 << 10  # larger groups (many items or corners) are not kept


#: (model matrices, point) by value -> the point in each item's local coordinates: a light
#: is the same for every view (cleared at _LOCAL_POINTS entries)
_LOCAL: dict = {}
_LOCAL_POINTS = 256


def _local_points(own: np.ndarray, point: np.ndarray) -> np.ndarray:
    """``inv(own) @ point``: the homogeneous ``point`` (4,) in the local coordinates of each
    model matrix of ``own`` (M, 4, 4), kept by value."""
    key = (own.tobytes(), point.tobytes())
    hit = _LOCAL.get(key)
    if hit is None:
        if len(_LOCAL) >= _LOCAL_POINTS:
            _LOCAL.clear()
        hit = _LOCAL[key] = np.linalg.inv(own) @ point
        hit.flags.writeable = False
    return hit


def projected_area_px(mesh: Mesh, clip_from_local: np.ndarray, size_px) -> float | None:
    """Pixels covered by the screen rectangles of the items' bounding boxes (summed), or None
    when a box reaches behind the eye."""
    box = mesh_data(mesh)[5]
    clip = clip_from_local @ box.T  # (K, 4, 8)
    w = clip[:, 3]
    if (w <= 0.0).any():
        return None
    x, y = clip[:, 0] / w, clip[:, 1] / w
    span_x = np.minimum(x.max(axis=1), 1.0) - np.maximum(x.min(axis=1), -1.0)
    span_y = np.minimum(y.max(axis=1), 1.0) - np.maximum(y.min(axis=1), -1.0)
    area = np.maximum(span_x, 0.0) * np.maximum(span_y, 0.0)
    return float(area.sum()) * size_px[0] * size_px[1] / 4.0


class Culling:
    """What :func:`visible` needs for one draw of the painter, and when it is worth asking: the
    group has enough triangles, and they are small on screen (fewer than
    :data:`SMALL_PX` pixels of the items' projected bounding boxes per triangle, about a
    pixel per front face; larger ones nearly all cover a pixel centre, and GL culls back
    faces cheaply enough)."""

    #: below this many triangles a mesh costs GL less than the numpy that would cull it
    MIN_TRIANGLES = 256
    #: at most this many triangles a draw (numpy's arrays), and per mesh (its first use
    #: welds its corners: well under a second here)
    MAX_TRIANGLES = 400_000
    MAX_MESH = 100_000
    SMALL_PX = 1.0

    def __init__(self, view: View, clip_from_local, own, faces: str, toward, *,
                 coverage: bool, toward_local=None) -> None:
        self.view, self.clip_from_local, self.own = view, clip_from_local, own
        self.faces, self.toward = faces, np.asarray(toward, dtype=np.float64)
        self.coverage = coverage
        self._toward_local = toward_local  # ``toward`` per item, local (computed when asked)
        w, h = view.size_px
        self.window = (0, 0, w, h) if view.scissor is None else view.scissor

    def visible(self, mesh: Mesh, order, rows: slice):
        """(count, T) keep mask of the group at ``rows`` (of the table, sorted by ``order``),
        (count, 2, T) back and front for "back_then_front", or None to draw it whole."""
        count = rows.stop - rows.start
        split = self.faces == "back_then_front"
        if not split and not (self.MIN_TRIANGLES <= mesh.triangle_count <= self.MAX_MESH
                              and count * mesh.triangle_count <= self.MAX_TRIANGLES):
            return None
        idx = np.arange(len(self.own))[order][rows] if order is not None else rows
        cfl = self.clip_from_local[idx]
        coverage = self.coverage and (mesh.triangle_count >= self.MIN_TRIANGLES
                                      and self._small(mesh, cfl))
        if not (split or coverage):
            return None
        toward = None
        if self.faces != "all":
            if self._toward_local is None:
                self._toward_local = _local_points(self.own, self.toward)
            toward = self._toward_local[idx]
        return visible(mesh, cfl, self.window, self.view.size_px, faces=self.faces,
                                 toward_local=toward, coverage=coverage)

    def _small(self, mesh: Mesh, cfl) -> bool:
        w, h = self.view.size_px
        if w * h < self.SMALL_PX * mesh.triangle_count:
            return True  # the whole view is smaller than that
        area = projected_area_px(mesh, cfl, self.view.size_px)
        return area is not None and area < self.SMALL_PX * len(cfl) * mesh.triangle_count

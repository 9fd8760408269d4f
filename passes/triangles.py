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
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from . import cullkernel, cullsize, topology
from .frame import Mesh

if TYPE_CHECKING:
    from .base import View

#: pixels of slack around each triangle's bounding box
MARGIN_PX = 1.0 / 32.0
#: relative width of "edge-on" for the facing test
EDGE_ON = 1e-6

#: per mesh object (not key: a mesh the scene no longer holds takes its entry with it)
_MESHES: "weakref.WeakKeyDictionary[Mesh, MeshData]" = weakref.WeakKeyDictionary()


class MeshData(NamedTuple):
    """What the culling needs of a mesh, view-free: its distinct corners, homogeneous
    ``corners`` (4, U); each triangle's corner ids ``tri`` (3, T); ``planes`` (6, T): each
    triangle's plane by winding (n, -n·p0; n unnormalised) and its facing tolerance per unit
    of distance and of w (:data:`EDGE_ON` |n|, and that times max|p|, for a light's w); and the
    8 corners of its bounding box, homogeneous ``box`` (8, 4); and ``kept``: kind -> input ->
    answer, of :func:`_holds_a_centre` and :func:`_facing` (:data:`KEPT` of a kind at most);
    ``tri_at``: the address of ``tri``'s data (the compiled kernel's argument)."""

    corners: np.ndarray
    tri: np.ndarray
    planes: np.ndarray
    box: np.ndarray
    kept: dict
    tri_at: int  # tri's address, for the compiled kernel


def mesh_data(mesh: Mesh) -> MeshData:
    """The :class:`MeshData` of ``mesh`` (cached per mesh object)."""
    hit = _MESHES.get(mesh)
    if hit is None:
        p = np.asarray(mesh.positions, dtype=np.float64)
        corners, ids = topology.weld(p)
        q = p.reshape(-1, 3, 3)
        normals = np.cross(q[:, 1] - q[:, 0], q[:, 2] - q[:, 0])
        planes = np.empty((6, len(q)))
        planes[:3] = normals.T
        planes[3] = -np.einsum("ij,ij->i", normals, q[:, 0])
        planes[4] = EDGE_ON * np.linalg.norm(normals, axis=1)
        planes[5] = planes[4] * (float(np.abs(p).max()) if len(p) else 0.0)
        lo, hi = p.min(axis=0), p.max(axis=0)
        box = np.array([[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])])
        tri = np.ascontiguousarray(ids.reshape(-1, 3).T, dtype=np.int64)
        hit = _MESHES[mesh] = MeshData(
            np.ascontiguousarray(np.vstack([corners.T, np.ones(len(corners))])),
            tri, planes, box, {}, tri.ctypes.data)
    return hit


def visible(mesh: Mesh, window_from_local: np.ndarray | None, window, *, faces: str = "all",
            toward_local: np.ndarray | None = None) -> np.ndarray:
    """(K, T) bool: triangle t of item k may produce a fragment.

    ``window_from_local`` (K, 5, 4) per item: :func:`window_rows` of the viewport times the
    item's clip_from_local (None: no coverage test, only the facing); ``window`` (x, y, w, h)
    the pixels that can be written (the viewport within the scissor). ``faces`` "front" /
    "back" keeps only the triangles facing ``toward_local`` (K, 4): a homogeneous point in
    each item's local coordinates (the eye, or a light; w = 0 a direction) / facing away.
    "back_then_front" returns (K, 2, T): each triangle on exactly one side (nothing is culled
    by GL then: edge-on ones go by sign). The test from each item's own coordinates; the
    painter's :class:`Culling` asks :func:`decide` the same from world coordinates."""
    data = mesh_data(mesh)
    p = None
    if window_from_local is not None:
        k = len(window_from_local)
        rows = np.array(window_from_local, dtype=np.float64)
        rows[:, :4] -= _window_bounds(window).bias[:, None] * rows[:, 4:]
        p = (rows.reshape(5 * k, 4) @ data.corners).reshape(k, 5, -1).transpose(1, 0, 2)
    t = None if faces == "all" else np.asarray(toward_local, dtype=np.float64)
    return decide(data, p, window, faces, t @ data.planes[:4] if faces == "back_then_front" else t)


def decide(data: MeshData, p, window, faces: str, toward) -> np.ndarray:
    """:func:`visible` of the mesh of ``data`` (:func:`mesh_data`) from ``p`` (5, K, U):
    :func:`window_rows` less the ``window``'s :attr:`Bounds.bias` (times ``w``) at every
    corner of every item (None: no coverage test), and ``toward``: for "back_then_front"
    each triangle's plane at the eye (K, T), else the point to face per item, local (K, 4)."""
    keep = True if p is None else _covering(data, p, window)
    if faces == "all":
        return keep
    if faces == "back_then_front":
        sides = np.empty((len(toward), 2, toward.shape[1]), dtype=bool)  # back, front
        front = sides[:, 1]
        np.greater(toward, 0.0, out=front)
        if p is None:
            np.logical_not(front, out=sides[:, 0])
        else:
            np.greater(keep, front, out=sides[:, 0])  # kept and not front
            front &= keep
        return sides
    return keep & _facing(data, toward, faces)


def _facing(data: MeshData, t: np.ndarray, faces: str) -> np.ndarray:
    """(K, T): the triangles facing ``t`` (K, 4), within :data:`EDGE_ON` ("front"), or not
    clearly facing it ("back"); kept by ``t`` (a light's is the same for every view)."""
    key = (faces, t.tobytes()) if len(t) * data.planes.shape[1] <= KEPT_BYTES else None
    hit = data.kept.get("facing", _NONE).get(key)
    if hit is not None:
        return hit
    # f ± tol by one product: the point, then its scale per unit of distance and of w
    sign = 1.0 if faces == "front" else -1.0
    tt = np.empty((len(t), 6))
    tt[:, :4] = t
    tt[:, 4] = sign * np.sqrt((t[:, :3] * t[:, :3]).sum(axis=1))
    tt[:, 5] = sign * np.abs(t[:, 3])
    f = tt @ data.planes
    return _keep(data, "facing", key, (f > 0.0) if faces == "front" else (f < 0.0))


def _keep(data: MeshData, kind: str, key, answer: np.ndarray) -> np.ndarray:
    """``answer``, kept (read-only) in ``data.kept[kind]`` under ``key`` (None: not kept);
    :data:`KEPT` answers of a kind at most."""
    if key is not None:
        answer.flags.writeable = False
        kept = data.kept.setdefault(kind, {})
        if len(kept) >= KEPT:
            kept.clear()
        kept[key] = answer
    return answer


#: answers of a kind kept per mesh (a moving camera mostly leaves every corner's first and
#: last pixel centre as they were, and a light's facing as it was), and their largest size
KEPT = 16
KEPT_BYTES = 64 << 10
_NONE: dict = {}


def _covering(data: MeshData, p: np.ndarray, window) -> np.ndarray:
    """(K, T): the screen bounding box of each triangle of each item holds a pixel centre of
    ``window`` (with the margin), or the triangle has a corner at or behind the eye plane.

    ``p`` (5, K, U): :func:`window_rows` less the bias at every corner, so per corner the
    first and last centre index on each axis (``ceil(x - 1/2 - margin)``,
    ``floor(x - 1/2 + margin)`` in window pixels: the lasts negated, so one min per triangle
    serves both) less the bias once divided by w, clamped to the window (one past it: ceil,
    floor and the clamps commute with the min and max over a triangle's corners; a first
    beyond the window or a last before it still never meet): at most 0 then, so the integer
    conversion's truncation is the ceiling; :func:`_holds_a_centre` takes it from there."""
    w = p[4]
    behind = None
    if not w.min() > 0.0:
        behind = w <= 0.0
        w = np.where(behind, 1.0, w)
    ends = np.divide(p[:4], w)  # (4, K, U)
    b = _window_bounds(window)
    np.fmin(np.fmax(ends, b.lo, out=ends), b.hi, out=ends)  # (NaN corners: kept)
    held = _holds_a_centre(data, ends.astype(b.dtype), b.limit)
    if behind is not None and behind.any():
        held = held | behind[:, data.tri].any(axis=1)
    return held


def _holds_a_centre(data: MeshData, ends: np.ndarray, limit: int) -> np.ndarray:
    """(K, T) from ``ends`` (4, K, U): per corner the clamped first x and y centre and the
    negated last x and y, less the bias: the minima over each triangle's corners
    (``np.take``, a third of fancy indexing's time) meet, on both axes (first + negated last
    <= 0, so less the bias <= ``limit``, :attr:`Bounds.limit`). Kept by ``ends``."""
    key = (limit, ends.dtype.char, ends.shape, ends.tobytes()) \
        if ends.nbytes <= KEPT_BYTES else None
    hit = data.kept.get("centres", _NONE).get(key)
    if hit is not None:
        return hit
    e = np.take(ends, data.tri, axis=2).min(axis=2)  # (4, K, T)
    s = np.add(e[:2], e[2:])  # first + negated last, on each axis: (2, K, T)
    held = np.maximum(s[0], s[1], out=s[0]) <= limit
    return _keep(data, "centres", key, held)


_BOUNDS: dict = {}  # window -> _window_bounds


def window_rows(size_px) -> np.ndarray:
    """(5, 4): rows that take clip coordinates to ``w`` times the first x, y centre, the
    negated last x, y centre (before rounding; window pixels of the viewport ``size_px``,
    the margin included) and ``w``."""
    hw, hh = size_px[0] / 2.0, size_px[1] / 2.0
    rows = np.zeros((5, 4))
    rows[0, 0], rows[0, 3] = hw, hw - 0.5 - MARGIN_PX
    rows[1, 1], rows[1, 3] = hh, hh - 0.5 - MARGIN_PX
    rows[2, 0], rows[2, 3] = -hw, -(hw - 0.5 + MARGIN_PX)
    rows[3, 1], rows[3, 3] = -hh, -(hh - 0.5 + MARGIN_PX)
    rows[4, 3] = 1.0
    return rows


class Bounds(NamedTuple):
    """What :func:`_covering` needs of a window (x0, y0, w, h): the ``bias`` (4,) subtracted
    from each corner's first x, y and negated last x, y centre, ``x0 + w``, ``y0 + h``,
    ``c - x0 - w``, ``c - y0 - h`` with ``c = max(w, h) + 1`` (each row's clamp less the
    bias is at most 0 then); the clamps less the bias (4, 1, 1), ``lo`` and ``hi``: the
    first centres to [x0, x0 + w], the lasts to [x0 - 1, x0 + w - 1] (negated); ``limit``
    ``-c``: a first and negated last meet when their sum less the bias is at most that; and
    the integer ``dtype`` that holds them and their sums."""

    bias: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    limit: int
    dtype: type
    at: tuple[int, int]  # lo's and hi's addresses, for the compiled kernel


def _window_bounds(window) -> Bounds:
    """The :class:`Bounds` of ``window`` (x, y, w, h)."""
    window = tuple(window)
    hit = _BOUNDS.get(window)
    if hit is None:
        x0, y0, ww, wh = window
        c = max(ww, wh) + 1
        bias = np.array([x0 + ww, y0 + wh, c - x0 - ww, c - y0 - wh], dtype=np.float64)
        lo = np.array([x0, y0, 1 - x0 - ww, 1 - y0 - wh], dtype=np.float64) - bias
        hi = np.array([x0 + ww, y0 + wh, 1 - x0, 1 - y0], dtype=np.float64) - bias
        big = 2 * c + 2
        if len(_BOUNDS) >= 64:
            _BOUNDS.clear()
        dtype = np.int8 if big < 1 << 7 else np.int16 if big < 1 << 15 else np.int64
        hit = _BOUNDS[window] = Bounds(bias, lo[:, None, None], hi[:, None, None], -c, dtype,
                                       (lo.ctypes.data, hi.ctypes.data))
    return hit


class Culling:
    """What :func:`decide` needs for one draw of the painter, and when it is worth asking: the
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

    #: at most this many columns (items times corners and triangles) of world corners and
    #: planes kept per group of a draw (128 KiB: a draw's free part is counted without them)
    MAX_KEPT_COLUMNS = 1 << 12

    def __init__(self, view: View, free, faces: str, toward, *, coverage: bool) -> None:
        self.view, self.faces, self.coverage = view, faces, coverage
        self._free = free  # the draw's drawplan.FreePart: m, own_inverses(), kept
        if toward is not None:  # (the kernel reads 4 numbers)
            toward = np.asarray(toward, dtype=np.float64)
            if toward.shape != (4,):
                raise ValueError(f"toward must be a homogeneous point (4,), not {toward.shape}")
        self._toward = toward  # the homogeneous world point (4,) to face, None: the eye
        w, h = view.size_px
        self.window = (0, 0, w, h) if view.scissor is None else view.scissor
        self._toward_local = None

    def visible(self, mesh: Mesh, order, rows: slice):
        """(count, T) keep mask of the group at ``rows`` (of the table, sorted by ``order``),
        (count, 2, T) back and front for "back_then_front", or None to draw it whole.

        The group's corners and (for "back_then_front") triangle planes in world coordinates
        are view-free (kept with the draw), so a product with the view's window rows
        (:func:`_view_rows`) gives every corner's window rows, and one with its eye every
        plane at the eye."""
        count = rows.stop - rows.start
        split = self.faces == "back_then_front"
        if not split and not (self.MIN_TRIANGLES <= mesh.triangle_count <= self.MAX_MESH
                              and count * mesh.triangle_count <= self.MAX_TRIANGLES):
            return None
        idx = np.arange(len(self._free.m))[order][rows] if order is not None else rows
        coverage = self.coverage and (mesh.triangle_count >= self.MIN_TRIANGLES
                                      and self._small(mesh, idx, count))
        if not (split or coverage):
            return None
        world = self._world(mesh, idx, (rows.start, rows.stop, split))
        if world[5]:  # far from the origin for its size: its world corners too coarse
            coverage = False
            if not split:
                return None
        data, corners, planes = world[:3]
        left, left_at = _view_rows(self.view, self.window)
        fn = cullkernel.cover() if coverage else None
        if fn is not None:
            point = None
            if split:
                point = left[5] if self._toward is None else self._toward
            keep = cullkernel.covered(fn, data, left_at, world, count,
                                      _window_bounds(self.window), point)
            if split or self.faces == "all":
                return keep
            return keep & _facing(data, self._local_toward(idx), self.faces)
        p = toward = None
        if coverage:
            p = (left[:5] @ corners).reshape(5, count, -1)
        if split:  # each plane at the eye (or the point to face): its own product, or
            # where the kernel would have split it, its sum term by term as the kernel's (BLAS
            # fuses multiply-adds: a triangle edge-on to the eye could go to the other side)
            point = left[5] if self._toward is None else self._toward
            toward = (point[0] * planes[0] + point[1] * planes[1] + point[2] * planes[2]
                      + point[3] * planes[3] if coverage else point @ planes).reshape(count, -1)
        elif self.faces != "all":
            toward = self._local_toward(idx)
        return decide(data, p, self.window, self.faces, toward)

    def _local_toward(self, idx) -> np.ndarray:
        """(K, 4): the point to face (the eye, or the given one) in each item's coordinates."""
        if self._toward_local is None:
            point = _view_rows(self.view, self.window)[0][5] if self._toward is None \
                else self._toward
            self._toward_local = self._free.local_points(point)
        return self._toward_local[idx]

    def _world(self, mesh: Mesh, idx, key):
        """``(mesh_data(mesh), (4, K U), (4, K T) or None, the two's addresses, too far)``:
        the group's corners in world coordinates (by the draw's matrices) and, to split it by
        facing, its triangles' planes (by the items' own: ``inv(own)ᵀ`` times the local
        planes), each item's together, and whether they are too far for the coverage test
        (:func:`cullsize.too_coarse`); kept with the draw."""
        hit = self._free.kept.get(key)
        if hit is None:
            data = mesh_data(mesh)
            m = self._free.m[idx]
            corners = np.ascontiguousarray((m @ data.corners).transpose(1, 0, 2).reshape(4, -1))
            planes = None
            if key[2]:
                inv = self._free.own_inverses()[idx]
                planes = np.ascontiguousarray((inv.transpose(0, 2, 1) @ data.planes[:4])
                                              .transpose(1, 0, 2).reshape(4, -1))
            hit = (data, corners, planes, corners.ctypes.data,
                   None if planes is None else planes.ctypes.data,
                   cullsize.too_coarse(m, data.corners, corners))
            if corners.shape[1] + (0 if planes is None else planes.shape[1]) <= \
                    self.MAX_KEPT_COLUMNS:
                self._free.kept[key] = hit
        return hit

    def _small(self, mesh: Mesh, idx, count: int) -> bool:
        w, h = self.view.size_px
        if w * h < self.SMALL_PX * mesh.triangle_count:
            return True  # the whole view is smaller than that
        area = cullsize.projected_area_px(mesh_data(mesh).box,
                                          self.view.clip_from_world @ self._free.m[idx],
                                          self.view.size_px)
        return area is not None and area < self.SMALL_PX * count * mesh.triangle_count


_VIEW_ROWS: dict = {}  # id(view) -> (view, its rows, their address)
_WINDOW_ROWS: dict = {}  # (viewport size, window) -> window_rows less the bias


def _view_rows(view: View, window) -> tuple[np.ndarray, int]:
    """(6, 4): :func:`window_rows` of ``view``'s size, less the :attr:`Bounds.bias` of
    ``window`` (its viewport within its scissor) times ``w``, times its
    ``clip_from_world``; and its eye, homogeneous (kept per view object); and its address."""
    hit = _VIEW_ROWS.get(id(view))
    if hit is None or hit[0] is not view:
        if len(_VIEW_ROWS) >= 64:
            _VIEW_ROWS.clear()
            _WINDOW_ROWS.clear()
        key = (tuple(view.size_px), tuple(window))
        left = _WINDOW_ROWS.get(key)
        if left is None:  # whole before it is shared (another thread may read it next)
            left = window_rows(key[0])
            left[:4, 3] -= _window_bounds(window).bias
            _WINDOW_ROWS[key] = left
        rows = np.empty((6, 4))
        left.dot(view.clip_from_world, out=rows[:5])  # (@'s sums at less of its cost)
        rows[5, :3], rows[5, 3] = view.eye, 1.0
        hit = _VIEW_ROWS[id(view)] = (view, rows, rows.ctypes.data)
    return hit[1:]

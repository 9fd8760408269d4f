"""The instance rows of a scene painter draw: what no view changes, kept per draw, and what
each view adds to it.

A draw's :class:`FreePart` holds what no view changes (the painter keeps it across views: a
moving camera asks for it every frame): the model matrices, the instance rows but the view's
columns (colours, clip planes), the grouping by mesh, and what makes a view's columns two
matrix products (:meth:`FreePart.view_rows`): the model matrices transposed and stacked, so
``(V M_i)ᵀ = M_iᵀ Vᵀ`` (the column-major upload of ``view_from_local``) is one product for all
items, and the inverses of their 3x3 parts, so the normal matrix ``(V₃ M₃)⁻¹ = M₃⁻¹ V₃⁻¹``
is one more (``V₃⁻¹`` by :func:`inverse3`, once per view matrix). Float64 throughout, the
rows float32.
"""
from __future__ import annotations

import numpy as np

from .drawbuffers import INSTANCE_FLOATS

NO_CLIP = np.array([0.0, 0.0, 0.0, 1.0])
_NO_CLIPS = np.tile(NO_CLIP, 3)


def inverse3(a: np.ndarray) -> np.ndarray:
    """The inverse of the (3, 3) matrix ``a`` by its adjugate over its determinant, in Python
    floats (float64; a few ulps from ``np.linalg.inv``, at 0.4 of its time here, and more so
    between GL draws, where LAPACK's call is cold). A singular ``a`` raises
    ``np.linalg.LinAlgError``."""
    (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = a.tolist()
    k0, k1, k2 = b1 * c2 - b2 * c1, b2 * c0 - b0 * c2, b0 * c1 - b1 * c0
    det = a0 * k0 + a1 * k1 + a2 * k2
    if det == 0.0 or det != det:
        raise np.linalg.LinAlgError("singular 3x3 matrix")
    r = 1.0 / det
    return np.array([[k0 * r, (a2 * c1 - a1 * c2) * r, (a1 * b2 - a2 * b1) * r],
                     [k1 * r, (a0 * c2 - a2 * c0) * r, (a2 * b0 - a0 * b2) * r],
                     [k2 * r, (a1 * c0 - a0 * c1) * r, (a0 * b1 - a1 * b0) * r]])


class FreePart:
    """The view-free part of a draw of ``n`` items: ``m`` (n, 4, 4) the matrices drawn with,
    ``own`` the items' own model matrices, ``table`` (n, INSTANCE_FLOATS) float32 the
    instance rows (the view's columns rewritten by :meth:`view_rows`), ``grouping`` the
    draw's grouping by mesh (:meth:`~passes.drawbuffers.DrawBuffers.grouping`), ``kept``
    what the culling keeps with the draw (:class:`~passes.triangles.Culling`, bounded there;
    not in :attr:`nbytes`), ``whole`` the last plan the painter made of it unculled (its
    calls serve every view: :class:`~passes.drawbuffers.Plan`, or None)."""

    __slots__ = ("m", "own", "table", "grouping", "kept", "whole", "_mt", "_normal",
                 "_inv_own", "_vt", "_n3", "_copies")

    def __init__(self, m, own, table, grouping, lit: bool) -> None:
        self.m, self.own, self.table, self.grouping = m, own, table, grouping
        n = len(m)
        # each M_iᵀ, stacked (4n, 4)
        self._mt = np.ascontiguousarray(m.transpose(0, 2, 1)).reshape(4 * n, 4)
        # M₃⁻¹ stacked (3n, 3), for an affine m (a lit draw: the normal matrices); else None
        self._normal = (np.linalg.inv(m[:, :3, :3]).reshape(3 * n, 3)
                        if lit and not m[:, 3, :3].any() else None)
        # the products in float64, rewritten per view, and the table's columns they go to
        self._vt, self._n3 = np.empty((4 * n, 4)), np.empty((3 * n, 3))
        self._copies = ((table[:, 0:16], self._vt.reshape(n, 16)),
                        (table[:, 16:25], self._n3.reshape(n, 9)))
        self._inv_own = None
        self.kept: dict = {}
        self.whole = None

    @property
    def nbytes(self) -> int:
        return self.m.nbytes + self.table.nbytes + 2 * (self._vt.nbytes + self._n3.nbytes)

    def view_rows(self, view_from_world: np.ndarray, local_from_view3, lit: bool) -> np.ndarray:
        """The instance rows with ``view_from_world``'s columns written (the normal matrices
        too when ``lit``; ``local_from_view3`` the inverse of its 3x3 part): this part's own
        table, rewritten per call. (All items' by one 2-D ``ndarray.dot`` of the stacked
        matrices: the sums of a stacked ``np.matmul``, slice by slice, at a third of its
        cost.)"""
        self._mt.dot(view_from_world.T, out=self._vt)  # (V M_i)ᵀ: column-major
        np.copyto(*self._copies[0])
        if not lit:
            return self.table
        if self._normal is not None:
            self._normal.dot(local_from_view3, out=self._n3)
        else:  # a projective m: the 3x3 part of the product is not V₃ M₃
            n = len(self.m)
            self._n3[...] = np.linalg.inv(self._vt.reshape(n, 4, 4)[:, :3, :3].transpose(
                0, 2, 1)).reshape(3 * n, 3)
        np.copyto(*self._copies[1])
        return self.table

    def own_inverses(self) -> np.ndarray:
        """(n, 4, 4): the inverses of the items' own model matrices."""
        if self._inv_own is None:
            self._inv_own = _inverses(self.own)
        return self._inv_own.reshape(-1, 4, 4)

    def local_points(self, point) -> np.ndarray:
        """(n, 4): the homogeneous world ``point`` (4,) in each item's own local
        coordinates."""
        self.own_inverses()
        return self._inv_own.dot(np.asarray(point, dtype=np.float64)).reshape(-1, 4)


#: own model matrices' bytes -> their inverses, stacked (4n, 4), for up to _INVERSES_ITEMS
#: items: a draw whose other matrices change every frame (a shadow's casts about the eye)
#: keeps its items' own
_INVERSES: dict = {}
_INVERSES_ITEMS = 64


def _inverses(own: np.ndarray) -> np.ndarray:
    key = own.tobytes() if len(own) <= _INVERSES_ITEMS else None
    hit = _INVERSES.get(key)
    if hit is None:
        hit = np.linalg.inv(own).reshape(4 * len(own), 4)
        if key is not None:
            if len(_INVERSES) >= 256:
                _INVERSES.clear()
            _INVERSES[key] = hit
    return hit


def free_part(items, alpha, flat, world_from_local, clip_planes_local, plane,
              grouping) -> FreePart:
    """The :class:`FreePart` of a draw of ``items`` (the painter's ``draw_batch`` arguments;
    ``plane`` the view's clip plane, ``grouping`` that of the items' meshes)."""
    n = len(items)
    own = items[0].world_from_local[None] if n == 1 else np.stack(
        [it.world_from_local for it in items])
    m = own if world_from_local is None else np.asarray(world_from_local, dtype=np.float64)
    table = np.empty((n, INSTANCE_FLOATS), dtype=np.float32)
    if flat is None:
        if n == 1:
            table[0, 25:28] = items[0].color
            table[0, 28] = items[0].alpha if alpha is None else alpha
        else:
            table[:, 25:28] = [it.color for it in items]
            table[:, 28] = [it.alpha for it in items] if alpha is None else alpha
    else:
        table[:, 16:25] = 0.0  # unused by the flat program
        table[:, 25:29] = flat
    planes = 0
    if plane is not None:
        table[:, 29:33] = plane.vec4 @ m
        planes = 1
    if clip_planes_local is not None:
        extra = np.asarray(clip_planes_local, dtype=np.float64)
        if planes + extra.shape[1] > 3:
            raise ValueError("at most 3 clip planes per draw")
        table[:, 29 + 4 * planes:29 + 4 * (planes + extra.shape[1])] = extra.reshape(n, -1)
        planes += extra.shape[1]
    table[:, 29 + 4 * planes:41] = _NO_CLIPS[:4 * (3 - planes)]
    return FreePart(m, own, table, grouping, flat is None)

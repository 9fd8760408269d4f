"""Which meshes are closed: the fact that lets a pass leave half of a mesh's triangles out.

A closed mesh (every edge shared by exactly two triangles, in opposite directions, enclosing a
positive volume: outward winding) seen from outside hides its back faces behind its front
faces, and the shadow of its front faces (those turned towards the light) is its whole shadow.
So the opaque pass culls the back faces of closed items and the shadow pass the faces turned
away from the light, exactly. On llvmpipe every triangle that survives culling costs about six
times one that does not, whatever its size (docs/numerics.md, "Where the time goes").
"""
from __future__ import annotations

import weakref

import numpy as np

from .frame import DrawItem, Mesh

#: per mesh object (not key: a mesh the scene no longer holds takes its entry with it)
_CLOSED: "weakref.WeakKeyDictionary[Mesh, bool]" = weakref.WeakKeyDictionary()
#: larger meshes are not examined (welding them takes seconds): treated as open, drawn whole
MAX_TRIANGLES = 200_000


def closed(mesh: Mesh) -> bool:
    """Is ``mesh`` a closed surface with outward, consistent winding? (Cached by mesh key.)

    Corners are welded by exact coordinates; degenerate triangles (a corner repeated) make the
    answer False, as does any edge not matched by exactly one reverse edge, and so does a mesh
    of more than :data:`MAX_TRIANGLES` triangles (not examined).
    """
    hit = _CLOSED.get(mesh)
    if hit is None:
        hit = _CLOSED[mesh] = (mesh.triangle_count <= MAX_TRIANGLES and
                                   _is_closed(np.asarray(mesh.positions, dtype=np.float64)))
    return hit


def weld(positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(corners, ids)``: the distinct rows of ``positions`` (N, 3) and each row's index into
    them (exact coordinates, -0.0 equal to 0.0; a lexicographic sort of the bit patterns, a
    few times faster than ``np.unique(axis=0)``)."""
    q = np.ascontiguousarray(positions, dtype=np.float64) + 0.0  # -0.0 becomes 0.0
    if not len(q):
        return q, np.zeros(0, dtype=np.int64)
    b = q.view(np.uint64).reshape(-1, 3)
    order = np.lexsort((b[:, 2], b[:, 1], b[:, 0]))
    s = b[order]
    new = np.empty(len(s), dtype=bool)
    new[0] = True
    new[1:] = (s[1:] != s[:-1]).any(axis=1)
    ids = np.empty(len(s), dtype=np.int64)
    ids[order] = np.cumsum(new) - 1
    return q[order[new]], ids


def _is_closed(positions: np.ndarray) -> bool:
    if len(positions) < 12 or len(positions) % 3:
        return False
    _, ids = weld(positions)
    tri = ids.reshape(-1, 3)
    if ((tri[:, 0] == tri[:, 1]) | (tri[:, 1] == tri[:, 2]) | (tri[:, 2] == tri[:, 0])).any():
        return False
    n = int(ids.max()) + 1
    a, b = tri, np.roll(tri, -1, axis=1)
    edges = (a * n + b).ravel()
    reverse = (b * n + a).ravel()
    if len(np.unique(edges)) != len(edges):
        return False  # an edge used twice in the same direction
    if not np.array_equal(np.sort(edges), np.sort(reverse)):
        return False  # an edge without its twin: a hole, or inconsistent winding
    p = positions.reshape(-1, 3, 3)
    volume = np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6.0
    return bool(volume > 0.0)


def encloses(item: DrawItem, point, radius: float = 0.0) -> bool:
    """Could ``point`` (world), or a point within ``radius`` of it, be inside ``item``? (By its
    world bounding box, grown by ``radius`` and 1e-6 of its size: conservative.) With the eye
    and the near plane's corner distance as radius: could the near plane cut into the item?
    (A tuple ``point`` is taken as Python floats ``(x, y, z)``.)"""
    (x0, y0, z0), (x1, y1, z1), diagonal = _box(item)
    pad = radius + 1e-6 * diagonal + 1e-12
    x, y, z = point if type(point) is tuple else np.asarray(  # Python floats
        point, dtype=np.float64)[:3].tolist()
    return (x0 - pad <= x <= x1 + pad and y0 - pad <= y <= y1 + pad
            and z0 - pad <= z <= z1 + pad)


#: item -> (lo, hi, |hi - lo|) of its world bounding box in Python floats (items do not
#: change once made)
_BOXES: "weakref.WeakKeyDictionary[DrawItem, tuple]" = weakref.WeakKeyDictionary()


def _box(item: DrawItem) -> tuple[list, list, float]:
    box = _BOXES.get(item)
    if box is None:
        lo, hi = item.bounds
        box = _BOXES[item] = (lo.tolist(), hi.tolist(), float(np.linalg.norm(hi - lo)))
    return box

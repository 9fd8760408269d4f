"""Which meshes are closed: the fact that lets a pass leave half of a mesh's triangles out.

A closed mesh (every edge shared by exactly two triangles, in opposite directions, enclosing a
positive volume: outward winding) seen from outside hides its back faces behind its front
faces, and the shadow of its front faces (those turned towards the light) is its whole shadow.
So the opaque pass culls the back faces of closed items and the shadow pass the faces turned
away from the light, exactly. On llvmpipe every triangle that survives culling costs about six
times one that does not, whatever its size (docs/numerics.md, "Where the time goes").
"""
from __future__ import annotations

import numpy as np

from .frame import DrawItem, Mesh

_CLOSED: dict[str, bool] = {}


def closed(mesh: Mesh) -> bool:
    """Is ``mesh`` a closed surface with outward, consistent winding? (Cached by mesh key.)

    Corners are welded by exact coordinates; degenerate triangles (a corner repeated) make the
    answer False, as does any edge not matched by exactly one reverse edge.
    """
    hit = _CLOSED.get(mesh.key)
    if hit is None:
        hit = _CLOSED[mesh.key] = _is_closed(np.asarray(mesh.positions, dtype=np.float64))
    return hit


def _is_closed(positions: np.ndarray) -> bool:
    if len(positions) < 12 or len(positions) % 3:
        return False
    _, ids = np.unique(positions, axis=0, return_inverse=True)
    tri = ids.reshape(-1, 3).astype(np.int64)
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
    and the near plane's corner distance as radius: could the near plane cut into the item?"""
    lo, hi = item.bounds
    pad = radius + 1e-6 * float(np.linalg.norm(hi - lo)) + 1e-12
    p = np.asarray(point, dtype=np.float64)[:3]
    return bool(((p >= lo - pad) & (p <= hi + pad)).all())

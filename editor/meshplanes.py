"""The plane of a planar mesh, and how far a mesh is from planar (SPEC "Flags": planar means
every vertex within :data:`PLANAR_TOLERANCE` of the local bounding-box diagonal from the plane).

Planes are in the mesh's local coordinates, ``(n, d)`` with n·x + d = 0 and n unit; they are
cached per :class:`passes.frame.Mesh` while the mesh lives.
"""
from __future__ import annotations

import weakref

import numpy as np

from planefx.passes.frame import Mesh
from planefx.passes.math3d import DegenerateError

__all__ = ["PLANAR_TOLERANCE", "mesh_plane", "plane_deviation", "fit_deviation", "is_planar",
           "clear_cache"]

PLANAR_TOLERANCE = 1e-6

_plane_cache: "weakref.WeakKeyDictionary[Mesh, tuple[np.ndarray, float]]" = (
    weakref.WeakKeyDictionary())


def clear_cache() -> None:
    _plane_cache.clear()


def mesh_plane(mesh: Mesh) -> tuple[np.ndarray, float]:
    """Local plane ``(n, d)`` (n·x + d = 0, n unit) of a planar mesh.

    +Y through the origin for a ``plane`` primitive, else the area-weighted face normal through
    the mean corner. Raises :class:`passes.math3d.DegenerateError` when the area-weighted normal
    is zero (no area, or faces cancelling).
    """
    cached = _plane_cache.get(mesh)
    if cached is not None:
        return cached[0].copy(), cached[1]
    if mesh.key.startswith("primitive:plane:"):
        n, d = np.array([0.0, 1.0, 0.0]), 0.0
    else:
        tri = mesh.positions.reshape(-1, 3, 3)
        s = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]).sum(axis=0)
        length = float(np.linalg.norm(s))
        scale = float(np.abs(mesh.positions).max()) if len(mesh.positions) else 0.0
        if not length > 1e-12 * max(scale, 1e-300) ** 2:
            raise DegenerateError("the mesh has no plane normal (zero area-weighted normal)")
        n = s / length
        d = -float(n @ mesh.positions.mean(axis=0))
    _plane_cache[mesh] = (n, d)
    return n.copy(), d


def plane_deviation(mesh: Mesh) -> tuple[float, float]:
    """``(max distance of a vertex from mesh_plane(mesh), tolerance)``; the tolerance is
    :data:`PLANAR_TOLERANCE` times the local bounding-box diagonal."""
    n, d = mesh_plane(mesh)
    p = mesh.positions
    diag = float(np.linalg.norm(p.max(axis=0) - p.min(axis=0)))
    return float(np.abs(p @ n + d).max()), PLANAR_TOLERANCE * diag


def fit_deviation(mesh: Mesh) -> tuple[float, float]:
    """Like :func:`plane_deviation` but against the least-squares plane of the vertices (needs
    no face normal): tells a closed, non-planar mesh from a flat one whose faces cancel."""
    p = mesh.positions
    c = p - p.mean(axis=0)
    diag = float(np.linalg.norm(p.max(axis=0) - p.min(axis=0)))
    normal = np.linalg.svd(c, full_matrices=False)[2][-1]
    return float(np.abs(c @ normal).max()), PLANAR_TOLERANCE * diag


def is_planar(mesh: Mesh) -> bool:
    """Every vertex within 1e-6 of the bounding-box diagonal from :func:`mesh_plane`."""
    try:
        dev, tol = plane_deviation(mesh)
    except DegenerateError:
        return False
    return dev <= tol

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

import numpy as np

from .frame import Mesh

#: pixels of slack around each triangle's bounding box
MARGIN_PX = 1.0 / 32.0
#: relative width of "edge-on" for the facing test
EDGE_ON = 1e-6

_MESHES: dict[str, tuple] = {}


def mesh_data(mesh: Mesh):
    """``(corners, tri, normals, offsets, radius)`` of ``mesh`` (cached by key): its distinct
    corner positions (U, 3), each triangle's corner ids (T, 3), face normals by winding
    (T, 3, unnormalised), n·p0 per triangle (T,) and the largest |p| (for tolerances)."""
    hit = _MESHES.get(mesh.key)
    if hit is None:
        p = np.asarray(mesh.positions, dtype=np.float64)
        corners, ids = np.unique(p, axis=0, return_inverse=True)
        tri = ids.reshape(-1, 3)
        q = p.reshape(-1, 3, 3)
        normals = np.cross(q[:, 1] - q[:, 0], q[:, 2] - q[:, 0])
        offsets = np.einsum("ij,ij->i", normals, q[:, 0])
        radius = float(np.abs(p).max()) if len(p) else 0.0
        hit = _MESHES[mesh.key] = (corners, tri, normals, offsets, radius)
    return hit


def visible(mesh: Mesh, clip_from_local: np.ndarray, window, size_px, *, faces: str = "all",
            toward_local: np.ndarray | None = None) -> np.ndarray:
    """(K, T) bool: triangle t of item k may produce a fragment.

    ``clip_from_local`` (K, 4, 4) per item; ``window`` (x, y, w, h) the pixels that can be
    written (viewport within the scissor); ``size_px`` the viewport (w, h). ``faces`` "front" /
    "back" keeps only the triangles facing ``toward_local`` (K, 4): a homogeneous point in
    each item's local coordinates (the eye, or a light; w = 0 a direction) / facing away."""
    corners, tri, normals, offsets, radius = mesh_data(mesh)
    clip = np.einsum("kij,uj->kui", clip_from_local[:, :, :3], corners)
    clip += clip_from_local[:, None, :, 3]
    w = clip[..., 3]
    behind = w <= 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        inv_w = np.where(behind, 0.0, 0.5 / w)
    vw, vh = size_px
    sx = (clip[..., 0] * inv_w + 0.5) * vw  # window x of each corner, pixels
    sy = (clip[..., 1] * inv_w + 0.5) * vh
    x0, y0, ww, wh = window
    keep = _holds_a_centre(sx[:, tri], x0, ww) & _holds_a_centre(sy[:, tri], y0, wh)
    keep |= behind[:, tri].any(axis=2)
    if faces != "all":
        t = np.asarray(toward_local, dtype=np.float64)
        f = t[:, :3] @ normals.T - t[:, 3:4] * offsets[None]
        tol = EDGE_ON * np.linalg.norm(normals, axis=1)[None] * (
            np.linalg.norm(t[:, :3], axis=1) + np.abs(t[:, 3]) * radius)[:, None]
        keep &= (f > -tol) if faces == "front" else (f < tol)
    return keep


def _holds_a_centre(t: np.ndarray, lo_px: int, n_px: int) -> np.ndarray:
    """(K, T): the span of each triangle's window coordinates ``t`` (K, T, 3) holds a pixel
    centre i + 1/2 with lo_px <= i < lo_px + n_px (with the margin)."""
    first = np.maximum(np.ceil(t.min(axis=2) - 0.5 - MARGIN_PX), lo_px)
    last = np.minimum(np.floor(t.max(axis=2) - 0.5 + MARGIN_PX), lo_px + n_px - 1)
    return first <= last

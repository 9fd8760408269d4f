"""Texture sampling in float64, as GL samples sRGB texels (decoded, then filtered), no mipmaps.

Texel (i, j)'s centre is at UV ((i + 0.5) / W, (j + 0.5) / H). ``nearest`` takes the texel
containing the point (floor(u·W), floor(v·H)); ``linear`` the four texels around
(u·W − 0.5, v·H − 0.5), weighted bilinearly. Each texel's colour is decoded from sRGB to
linear before it is weighted (as GL does), its alpha is linear. ``repeat`` wraps texel indices
modulo the size, ``clamp`` clamps them to the edge texels.
"""
from __future__ import annotations

import numpy as np

from planefx.passes.frame import Texture

__all__ = ["srgb_to_linear", "sample", "texel_of", "textured"]


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    """The sRGB transfer function inverted (IEC 61966-2-1), on values in [0, 1]."""
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


#: an 8-bit texel value -> linear (colour channels) and alpha
_LINEAR = srgb_to_linear(np.arange(256) / 255.0)
_ALPHA = np.arange(256) / 255.0


def _texels(tex: Texture, index: np.ndarray) -> np.ndarray:
    """``(N, 4)`` linear RGBA of the texels at flat indices ``index``."""
    c = tex.rgba.reshape(-1, 4)[index]
    out = np.empty(c.shape, dtype=np.float64)
    out[:, :3] = _LINEAR[c[:, :3]]
    out[:, 3] = _ALPHA[c[:, 3]]
    return out


def _index(i: np.ndarray, n: int, wrap: str) -> np.ndarray:
    return np.mod(i, n) if wrap == "repeat" else np.clip(i, 0, n - 1)


def texel_of(tex: Texture, uv: np.ndarray) -> np.ndarray:
    """The flat index j·W + i of the texel ``nearest`` sampling reads at each UV (N, 2)."""
    w, h = tex.size
    i = _index(np.floor(uv[:, 0] * w).astype(np.int64), w, tex.wrap)
    j = _index(np.floor(uv[:, 1] * h).astype(np.int64), h, tex.wrap)
    return j * w + i


def sample(tex: Texture, uv: np.ndarray) -> np.ndarray:
    """``(N, 4)`` linear RGBA of ``tex`` at UVs ``uv`` (N, 2) (see the module)."""
    w, h = tex.size
    uv = np.asarray(uv, dtype=np.float64)
    if tex.filter == "nearest":
        return _texels(tex, texel_of(tex, uv))
    x = uv[:, 0] * w - 0.5
    y = uv[:, 1] * h - 0.5
    x0, y0 = np.floor(x), np.floor(y)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]
    i0, j0 = x0.astype(np.int64), y0.astype(np.int64)
    i = (_index(i0, w, tex.wrap), _index(i0 + 1, w, tex.wrap))
    j = (_index(j0, h, tex.wrap), _index(j0 + 1, h, tex.wrap))
    top = (1.0 - fx) * _texels(tex, j[0] * w + i[0]) + fx * _texels(tex, j[0] * w + i[1])
    bottom = (1.0 - fx) * _texels(tex, j[1] * w + i[0]) + fx * _texels(tex, j[1] * w + i[1])
    return (1.0 - fy) * top + fy * bottom


def textured(items, geom, item, tri, u, v, albedo, alpha, sig):
    """``(albedo, alpha, signature seed)`` of surface points (item ``item``, triangle ``tri``,
    barycentric ``u``, ``v``) with their items' textures multiplied in. A ``nearest``
    texture's texel seeds the signature, so texel borders count as edges."""
    albedo, alpha, sig = albedo.copy(), alpha.copy(), sig.copy()
    for k in np.unique(item):
        tex = items[k].texture
        if tex is None:
            continue
        sel = np.nonzero(item == k)[0]
        uv = geom.point_uv(tri[sel], u[sel], v[sel])
        rgba = sample(tex, uv)
        albedo[sel] *= rgba[:, :3]
        alpha[sel] *= rgba[:, 3]
        if tex.filter == "nearest":
            sig[sel] = (texel_of(tex, uv) + 1).astype(np.uint64)
    return albedo, alpha, sig

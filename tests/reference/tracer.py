"""An independent judge of the physical light model: a direct-light ray tracer written from the
rules of docs/image.md ("The physical light model"), sharing nothing with ``planefx.reference``.

It takes only the scene a :class:`planefx.passes.frame.Frame` holds (world-space triangle
corners and normals, materials, flags, receiver/mirror planes, lights, camera) and computes,
per pixel centre (float64, numpy, vectorised over rays):

- the nearest opaque surface (mirrors count as opaque), shaded
  ``color · (ambient + Σ V · intensity · light.color · max(0, n·l) · F)`` clamped to [0, 1],
  F = 1/d² for a point light (its centre), 1 for a directional one;
- V = 1 but on an opaque receiver seen from its front: the mean over the light's samples
  (a point area light: the disc facing the receiver; a directional one: its cone) of
  Π (1 − alpha) over every crossing of the open shadow segment with a shadow-casting
  surface, 0 for an opaque one or a mirror; a sample behind (or on) the receiver plane
  lets its light through;
- a mirror seen from its front, reflected fewer than ``bounces`` times:
  ``a_m · C_mirror + (1 − a_m) · C_reflected``, the reflected ray starting on the mirror;
- every transparent surface in front of the opaque one composited back to front on linear
  values, ``a · Cs + (1 − a) · C``; the background linear;
- the PNG value floor(255 · s(c) + ½), s the sRGB transfer function.

Acceleration: per item a few boxes of up to :data:`LEAF` triangles (a median split), a slab
test per (ray, box), Möller–Trumbore per (ray, triangle) in the boxes a ray enters.
Textures (``Frame`` items with ``texture``): sampled as GL does (sRGB texels decoded, then
``nearest`` or bilinear, ``repeat`` or ``clamp``), their alpha multiplying the material's.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

LEAF = 16  # triangles per box
PAIRS = 1 << 21  # (ray, box) or (ray, triangle) pairs tested at once
GOLDEN = math.pi * (3.0 - math.sqrt(5.0))


# ----------------------------------------------------------------------------- colour
def srgb_encode(c: np.ndarray) -> np.ndarray:
    """floor(255 · s(c) + ½) of linear values (clamped to [0, 1]) as uint8."""
    c = np.clip(c, 0.0, 1.0)
    s = np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1 / 2.4) - 0.055)
    return np.floor(255.0 * s + 0.5).astype(np.uint8)


def _decode(v8: np.ndarray) -> np.ndarray:
    c = v8 / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def _sample_texture(tex, uv: np.ndarray) -> np.ndarray:
    """(N, 4) linear RGBA of ``tex`` at ``uv`` (N, 2): texel (i, j)'s centre at
    ((i + ½)/W, (j + ½)/H), row 0 the image's top."""
    h, w = tex.rgba.shape[:2]
    px = tex.rgba.reshape(-1, 4).astype(np.float64)
    lin = np.concatenate([_decode(px[:, :3]), px[:, 3:] / 255.0], axis=1)

    def fetch(i, j):
        if tex.wrap == "repeat":
            i, j = np.mod(i, w), np.mod(j, h)
        else:
            i, j = np.clip(i, 0, w - 1), np.clip(j, 0, h - 1)
        return lin[j * w + i]

    x, y = uv[:, 0] * w, uv[:, 1] * h
    if tex.filter == "nearest":
        return fetch(np.floor(x).astype(np.int64), np.floor(y).astype(np.int64))
    x, y = x - 0.5, y - 0.5
    i, j = np.floor(x).astype(np.int64), np.floor(y).astype(np.int64)
    fx, fy = (x - i)[:, None], (y - j)[:, None]
    return ((1 - fy) * ((1 - fx) * fetch(i, j) + fx * fetch(i + 1, j))
            + fy * ((1 - fx) * fetch(i, j + 1) + fx * fetch(i + 1, j + 1)))


# ----------------------------------------------------------------------------- geometry
class Soup:
    """Every item's world triangles; ray queries with per-item boxes of triangles."""

    def __init__(self, items):
        v, n, uv, owner = [], [], [], []
        for k, it in enumerate(items):
            p = np.asarray(it.world_positions, np.float64).reshape(-1, 3, 3)
            v.append(p)
            n.append(np.asarray(it.world_normals, np.float64).reshape(-1, 3, 3))
            uv.append(np.asarray(it.mesh.texcoords, np.float64).reshape(-1, 3, 2)
                      if it.texture is not None else np.zeros((len(p), 3, 2)))
            owner.append(np.full(len(p), k))
        self.v = np.concatenate(v) if v else np.zeros((0, 3, 3))
        self.n = np.concatenate(n) if n else np.zeros((0, 3, 3))
        self.uv = np.concatenate(uv) if uv else np.zeros((0, 3, 2))
        self.owner = np.concatenate(owner) if owner else np.zeros(0, np.int64)
        self.e1 = self.v[:, 1] - self.v[:, 0]
        self.e2 = self.v[:, 2] - self.v[:, 0]
        self.gn = np.cross(self.e1, self.e2)  # by the winding: front is counter-clockwise
        self.leaves = []  # (item, triangle ids)
        for k in range(len(items)):
            self._split(k, np.nonzero(self.owner == k)[0])
        self.leaf_item = np.array([k for k, _ in self.leaves], np.int64)
        corners = [self.v[t].reshape(-1, 3) for _, t in self.leaves]
        self.lo = np.array([c.min(axis=0) for c in corners]).reshape(-1, 3)
        self.hi = np.array([c.max(axis=0) for c in corners]).reshape(-1, 3)

    def _split(self, k, tris):
        if len(tris) == 0:
            return
        if len(tris) <= LEAF:
            self.leaves.append((k, tris))
            return
        c = self.v[tris].mean(axis=1)
        axis = int(np.argmax(c.max(axis=0) - c.min(axis=0)))
        order = tris[np.argsort(c[:, axis], kind="stable")]
        half = len(order) // 2
        self._split(k, order[:half])
        self._split(k, order[half:])

    def hits(self, o, d, tmin, tmax, items):
        """Every (ray, triangle, t, u, v) with tmin < t < tmax on the triangles of ``items``
        (a bool mask over items), ``o``/``d`` (R, 3): per item, the rays entering its box,
        then the rays entering each of its leaves' boxes."""
        out = [[] for _ in range(5)]
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / d
        for k in np.nonzero(items)[0]:
            leaves = np.nonzero(self.leaf_item == k)[0]
            if len(leaves) == 0:
                continue
            ray = _enter(o, inv, tmin, tmax, self.lo[leaves].min(axis=0, keepdims=True),
                         self.hi[leaves].max(axis=0, keepdims=True))[0]
            step = max(1, PAIRS // len(leaves))
            for r0 in range(0, len(ray), step):
                rs = ray[r0:r0 + step]
                sub, leaf = _enter(o[rs], inv[rs], tmin[rs], tmax[rs], self.lo[leaves],
                                   self.hi[leaves])
                if len(sub) == 0:
                    continue
                tris = [self.leaves[leaves[j]][1] for j in leaf]
                rr = np.repeat(rs[sub], [len(t) for t in tris])
                res = self._mt(o, d, tmin, tmax, rr, np.concatenate(tris))
                for lst, x in zip(out, res):
                    lst.append(x)
        if not out[0]:
            return tuple(np.zeros(0, dt) for dt in (np.int64, np.int64, float, float, float))
        return tuple(np.concatenate(x) for x in out)

    def _mt(self, o, d, tmin, tmax, r, t):
        dd, e1, e2 = d[r], self.e1[t], self.e2[t]
        pv = np.cross(dd, e2)
        det = np.einsum("ij,ij->i", e1, pv)
        ok = det != 0.0
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        tv = o[r] - self.v[t, 0]
        u = np.einsum("ij,ij->i", tv, pv) * inv
        qv = np.cross(tv, e1)
        v = np.einsum("ij,ij->i", dd, qv) * inv
        s = np.einsum("ij,ij->i", e2, qv) * inv
        m = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (s > tmin[r]) & (s < tmax[r])
        return r[m], t[m], s[m], u[m], v[m]


def _enter(o, inv, tmin, tmax, lo, hi):
    """(ray, box) index pairs of the rays (``inv`` = 1/d) that meet boxes [lo, hi] (B, 3)
    inside (tmin, tmax) (a slab test, widened by a hair)."""
    with np.errstate(invalid="ignore"):
        a = (lo[None] - o[:, None]) * inv[:, None]
        b = (hi[None] - o[:, None]) * inv[:, None]
    near = np.maximum(np.nanmax(np.minimum(a, b), axis=2), tmin[:, None])
    far = np.minimum(np.nanmin(np.maximum(a, b), axis=2), tmax[:, None])
    return np.nonzero(near <= far + 1e-9 * np.abs(far) + 1e-12)


def first_per_ray(r, t, *rest):
    """The smallest-``t`` hit of each ray among hits (r, t, ...): index arrays per ray."""
    order = np.lexsort((t, r))
    r = r[order]
    first = np.r_[True, r[1:] != r[:-1]] if len(r) else np.zeros(0, bool)
    return (r[first], t[order][first], *(x[order][first] for x in rest))


# ----------------------------------------------------------------------------- lights
def _basis(axis):
    a = np.asarray(axis, np.float64)
    a = a / np.linalg.norm(a)
    e = np.array([1.0, 0, 0]) if abs(a[0]) < 0.9 else np.array([0, 0, 1.0])
    u = np.cross(a, e)
    u /= np.linalg.norm(u)
    return a, u, np.cross(a, u)


def light_samples(light, normal):
    """(k, 3) sample points (point light) or unit directions (directional light) of
    ``light`` for a receiver of plane normal ``normal``; ``(samples, is_point)``."""
    pos = np.asarray(light.position, np.float64)
    point = pos[3] != 0.0
    area = (light.radius > 0) if point else (light.angle_rad > 0)
    if not area:
        return ((pos[:3] / pos[3]) if point else pos[:3] / np.linalg.norm(pos[:3]))[None], point
    k = int(light.samples)
    i = np.arange(k, dtype=np.float64)
    phi = i * GOLDEN
    rad = np.sqrt((i + 0.5) / k)
    x, y = rad * np.cos(phi), rad * np.sin(phi)
    if point:
        _, u, v = _basis(normal)
        return pos[:3] / pos[3] + light.radius * (x[:, None] * u + y[:, None] * v), True
    ell, u, v = _basis(pos[:3])
    dirs = ell + math.tan(light.angle_rad) * (x[:, None] * u + y[:, None] * v)
    return dirs / np.linalg.norm(dirs, axis=1, keepdims=True), False


# ----------------------------------------------------------------------------- the tracer
@dataclass
class Traced:
    """``rgb`` (H, W, 3) linear, ``key`` (H, W) int64: equal on neighbours that see the same
    surfaces (opaque, reflected, layers) with shadow rays crossing the same casters; ``to_uint8()`` the PNG."""

    rgb: np.ndarray
    key: np.ndarray

    def to_uint8(self) -> np.ndarray:
        return srgb_encode(self.rgb)

    def interior(self) -> np.ndarray:
        """Pixels whose 3x3 neighbourhood has their key."""
        k = self.key
        h, w = k.shape
        pad = np.pad(k, 1, mode="edge")
        ok = np.ones((h, w), bool)
        for dy in range(3):
            for dx in range(3):
                ok &= pad[dy:dy + h, dx:dx + w] == k
        return ok


def _mix(key, v):
    """A running hash of int64 arrays (wrapping)."""
    with np.errstate(over="ignore"):
        return (key * np.int64(1000003)) ^ (np.asarray(v, np.int64) + np.int64(0x9E3779B9))


class Tracer:
    def __init__(self, frame):
        self.frame = frame
        items = frame.items
        self.items = items
        self.soup = Soup(items)
        self.color = np.array([np.asarray(it.color, np.float64)[:3] for it in items]).reshape(-1, 3)
        self.alpha = np.array([float(it.alpha) for it in items])
        self.mirror = np.array([bool(it.mirror) for it in items], bool)
        self.receiver = np.array([bool(it.receiver) for it in items], bool)
        self.textured = np.array([it.texture is not None for it in items], bool)
        see = np.array([it.alpha < 1 or (it.texture is not None
                                          and bool((it.texture.rgba[..., 3] < 255).any()))
                        for it in items], bool)
        ps = frame.passes
        self.transparent = see & ~self.mirror & bool(ps.transparent.enabled)
        # an invisible layer (alpha 0, untextured) changes nothing
        self.layer = self.transparent & ~((self.alpha <= 0) & ~self.textured)
        self.opaque = ~self.transparent & ~(see & ~self.mirror)
        self.caster = np.array([bool(it.casts_shadow) for it in items], bool)
        self.through = np.where(self.mirror | (self.alpha >= 1.0), 0.0, 1.0 - self.alpha)
        self.reflect = bool(ps.reflection.enabled)
        self.bounces = int(ps.reflection.bounces)
        self.shadows = bool(ps.shadow.enabled)
        self.lights = list(frame.lights)
        self.ambient = float(frame.ambient)
        self.background = np.asarray(frame.background, np.float64)[:3]
        self.size = float(frame.scene_size)
        self.eps = 1e-7 * self.size
        self.planes = {}
        for k, it in enumerate(items):
            if it.mirror or it.receiver:
                n = np.asarray(it.plane.normal, np.float64)
                self.planes[k] = (n, float(it.plane.d))

    # ------------------------------------------------------------------ rays
    def camera_rays(self):
        cam = self.frame.camera
        w, h = cam.size_px
        eye = np.asarray(cam.eye, np.float64)
        f = np.asarray(cam.target, np.float64) - eye
        f /= np.linalg.norm(f)
        s = np.cross(f, np.asarray(cam.up, np.float64))
        s /= np.linalg.norm(s)
        u = np.cross(s, f)
        ty = math.tan(cam.fov_y_rad / 2)
        x = (2 * (np.arange(w) + 0.5) / w - 1) * ty * w / h
        y = (1 - 2 * (np.arange(h) + 0.5) / h) * ty
        d = f + x[None, :, None] * s + y[:, None, None] * u  # unit view depth per t
        return eye, d.reshape(-1, 3)

    # ------------------------------------------------------------------ surfaces
    def _point(self, tri, u, v, d):
        """Normal (facing the viewer's side by the winding), albedo and alpha."""
        sp = self.soup
        w = np.stack([1 - u - v, u, v], axis=1)
        n = np.einsum("ij,ijk->ik", w, sp.n[tri])
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        back = np.einsum("ij,ij->i", sp.gn[tri], d) > 0
        n[back] *= -1
        item = sp.owner[tri]
        albedo, alpha = self.color[item].copy(), self.alpha[item].copy()
        for k in np.unique(item[self.textured[item]]):
            sel = np.nonzero(item == k)[0]
            uv = np.einsum("ij,ijk->ik", w[sel], sp.uv[tri[sel]])
            rgba = _sample_texture(self.items[k].texture, uv)
            albedo[sel] *= rgba[:, :3]
            alpha[sel] *= rgba[:, 3]
        return n, albedo, alpha, back

    def _shade(self, p, n, albedo, vis):
        light = np.full((len(p), 3), self.ambient)
        for li, L in enumerate(self.lights):
            pos = np.asarray(L.position, np.float64)
            if pos[3] == 0:
                to = np.broadcast_to(pos[:3] / np.linalg.norm(pos[:3]), p.shape)
                fall = 1.0
            else:
                to = pos[:3] / pos[3] - p
                dist2 = np.einsum("ij,ij->i", to, to)
                to = to / np.sqrt(dist2)[:, None]
                fall = 1.0 / dist2
            ndl = np.maximum(0.0, np.einsum("ij,ij->i", n, to)) * fall * vis[:, li]
            light += (L.intensity * ndl)[:, None] * np.asarray(L.color, np.float64)[:3]
        return np.clip(albedo * light, 0.0, 1.0)

    # ------------------------------------------------------------------ V
    def visibility(self, p, rc):
        """(P, lights) V of points ``p`` of receiver ``rc`` (seen from its front), and a key
        (P,) of which casters each shadow ray crosses."""
        n, dpl = self.planes[rc]
        vis = np.ones((len(p), len(self.lights)))
        key = np.zeros(len(p), np.int64)
        casters = self.caster.copy()
        casters[rc] = False
        if not casters.any():
            return vis, key
        for li, L in enumerate(self.lights):
            samples, point = light_samples(L, n)
            acc = np.zeros(len(p))
            for s in samples:
                if point:
                    lit = (s @ n + dpl) > 1e-6 * self.size  # light behind or on the plane
                    if not lit:
                        acc += 1.0
                        continue
                    d = s - p
                    ln = np.linalg.norm(d, axis=1)
                    t0, t1 = self.eps / ln, 1 - self.eps / ln
                else:
                    if s @ n <= 0:
                        acc += 1.0
                        continue
                    d = np.broadcast_to(s, p.shape).copy()
                    t0, t1 = np.full(len(p), self.eps), np.full(len(p), np.inf)
                v, crossed = self._transmit(p, d, t0, t1, casters)
                acc += v
                key = _mix(key, crossed)
            vis[:, li] = acc / len(samples)
        return vis, key

    def _transmit(self, o, d, t0, t1, casters):
        """Π of the factors of every caster surface the rays cross (shared edges once), and
        per ray a hash of the surfaces crossed."""
        r, tri, t, u, w = self.soup.hits(o, d, t0, t1, casters)
        v = np.ones(len(o))
        crossed = np.zeros(len(o), np.int64)
        if len(r) == 0:
            return v, crossed
        item = self.soup.owner[tri]
        side = np.einsum("ij,ij->i", self.soup.gn[tri], d[r]) > 0
        order = np.lexsort((side, item, t, r))
        r, t, item, side = r[order], t[order], item[order], side[order]
        span = np.linalg.norm(d[r], axis=1) * np.r_[np.inf, np.diff(t)]
        dup = np.r_[False, (r[1:] == r[:-1]) & (item[1:] == item[:-1]) & (side[1:] == side[:-1])]
        dup &= span <= 1e-9 * self.size
        r, tri, item = r[~dup], tri[order][~dup], item[~dup]
        factor = self.through[item]
        tex = np.nonzero(self.textured[item] & ~self.mirror[item])[0]
        if len(tex):  # a textured surface lets through 1 − alpha · texel alpha
            _, _, alpha, _ = self._point(tri[tex], u[order][~dup][tex], w[order][~dup][tex],
                                         d[r[tex]])
            factor[tex] = 1.0 - alpha
        np.multiply.at(v, r, factor)
        with np.errstate(over="ignore"):
            np.add.at(crossed, r, (2 * item + 1) * np.int64(0x5851F42D4C957F2D))
        return v, crossed

    # ------------------------------------------------------------------ one level
    def trace(self, o, d, tmin, tmax, level, skip=-1):
        """Linear colour and key of rays o + t·d (t in (tmin, tmax), view depth units)."""
        nr = len(d)
        o = np.broadcast_to(o, (nr, 3))
        rgb = np.tile(self.background, (nr, 1))
        key = np.full(nr, -1, np.int64)
        sel = self.opaque.copy()
        if skip >= 0:
            sel[skip] = False
        r, tri, t, u, v = self.soup.hits(o, d, tmin, tmax, sel)
        r, t, tri, u, v = first_per_ray(r, t, tri, u, v)
        t_op = tmax.copy()
        if len(r):
            t_op[r] = t
            dh = d[r]
            p = o[r] + t[:, None] * dh
            n, albedo, alpha, back = self._point(tri, u, v, dh)
            item = self.soup.owner[tri]
            vis = np.ones((len(r), len(self.lights)))
            k = _mix(_mix(np.zeros(len(r), np.int64), item), back)
            if self.shadows:
                for rc in self.planes:
                    if not self.receiver[rc] or not self.opaque[rc]:
                        continue
                    nrm, _ = self.planes[rc]
                    on = np.nonzero((item == rc) & (dh @ nrm < 0))[0]
                    if len(on):
                        vis[on], crossed = self.visibility(p[on], rc)
                        k[on] = _mix(k[on], crossed)
            c = self._shade(p, n, albedo, vis)
            if self.reflect and level < self.bounces:
                for m in np.nonzero(self.mirror)[0]:
                    nrm, _ = self.planes[m]
                    on = np.nonzero((item == m) & (dh @ nrm < 0) & (alpha < 1))[0]
                    if len(on) == 0:
                        continue
                    dm = dh[on]
                    rd = dm - 2 * (dm @ nrm)[:, None] * nrm
                    lo = np.full(len(on), self.eps) / np.linalg.norm(dm, axis=1)
                    hi = tmax[r[on]] - t[on]
                    cr, kr = self.trace(p[on], rd, lo, hi, level + 1, skip=int(m))
                    am = alpha[on, None]
                    c[on] = am * c[on] + (1 - am) * cr
                    k[on] = _mix(k[on], kr)
            rgb[r] = c
            key[r] = k
        if self.layer.any():
            rgb, key = self._composite(o, d, tmin, t_op, rgb, key, skip)
        return rgb, key

    def _composite(self, o, d, tmin, t_op, rgb, key, skip):
        sel = self.layer.copy()
        if skip >= 0:
            sel[skip] = False
        r, tri, t, u, v = self.soup.hits(o, d, tmin, t_op, sel)
        if len(r) == 0:
            return rgb, key
        item = self.soup.owner[tri]
        side = np.einsum("ij,ij->i", self.soup.gn[tri], d[r]) > 0
        order = np.lexsort((-t, r))  # per ray, back to front
        r, tri, t, u, v, item, side = (x[order] for x in (r, tri, t, u, v, item, side))
        span = np.linalg.norm(d[r], axis=1) * np.r_[np.inf, np.abs(np.diff(t))]
        dup = np.r_[False, (r[1:] == r[:-1]) & (item[1:] == item[:-1]) & (side[1:] == side[:-1])]
        dup &= span <= 1e-9 * self.size
        keep = ~dup
        r, tri, t, u, v, item = r[keep], tri[keep], t[keep], u[keep], v[keep], item[keep]
        p = o[r] + t[:, None] * d[r]
        n, albedo, alpha, back = self._point(tri, u, v, d[r])
        c = self._shade(p, n, albedo, np.ones((len(r), len(self.lights))))
        start = np.r_[0, np.nonzero(r[1:] != r[:-1])[0] + 1]
        rank = np.arange(len(r)) - np.repeat(start, np.diff(np.r_[start, len(r)]))
        for lv in range(int(rank.max()) + 1):  # back (rank 0) to front
            q = np.nonzero(rank == lv)[0]
            a = alpha[q, None]
            rgb[r[q]] = a * c[q] + (1 - a) * rgb[r[q]]
            key[r[q]] = _mix(_mix(key[r[q]], item[q] + 7919), back[q])
        return rgb, key


def trace(frame) -> Traced:
    """The physical image of ``frame`` at its camera size, by this module's rules."""
    tr = Tracer(frame)
    cam = frame.camera
    w, h = cam.size_px
    eye, d = tr.camera_rays()
    n = len(d)
    rgb, key = tr.trace(eye, d, np.full(n, float(cam.near)), np.full(n, float(cam.far)), 0)
    return Traced(rgb.reshape(h, w, 3), key.reshape(h, w))

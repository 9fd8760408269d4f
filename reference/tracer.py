"""The CPU reference: SPEC "What an image means" §1–§4, float64 ray casting.

One ray per pixel centre from the eye. Per ray: the nearest opaque hit (§1 shading; §3 for a
mirror seen from its front; then §2 for a receiver seen from its front), then every
transparent surface in front of it, shaded by §1 alone (so a transparent receiver receives
no shadow) and composited back to front (§4).
A ray reflected k < B times (B = ``passes.reflection.bounces``) that meets a mirror from its
front is reflected again; after B reflections a mirror shows its shaded color. A reflected
ray starts on the mirror it left (so it sees only what lies in front of that plane), and its
depth range is that of the mirrored point seen through the real camera: the unfolded path's
length in view depth, which must lie in (near, far) at every level. Every level is shaded,
shadowed (in the real scene) and composited like the primary one.
Shadows (§2, "Soft shadows") count, per receiver point and light, the light's samples
(``passes.area_light``; a hard light is its own one sample) that casters hide it from
(``shadow_rays``). docs/reflection.md and docs/shadows.md state the definitions.
"""
from __future__ import annotations

import numpy as np

from planefx.passes import math3d
from planefx.passes.area_light import physical_samples, sample_lights
from planefx.passes.frame import Frame
from planefx.passes.rules import light_casts_on, plane_of

from .accel import Geometry
from .image import RefImage
from .shadow_rays import blocked_counts, visibility
from .texture import textured

# ---------------------------------------------------------------------------- signatures
_U = np.uint64
_GOLD = _U(0x9E3779B97F4A7C15)
_BACKGROUND = 0x5BD1E995
_TAG_MIRROR = 0x1F3D5B79
_TAG_LAYER = 0x2545F491
_TAG_SHADOW = 0x7FEB352D
_TAG_SOFT = 0x68E31DA4
_TAG_VISIBLE = 0x4F1BBCDD
_TAG_AMBIGUOUS = 0x3C6EF372 << 20

#: relative view-depth difference below which two surfaces along a ray count as coplanar
#: (their order is decided by depth-buffer rounding in GL, so such pixels are marked)
DEPTH_TOL = 1e-5


def _mix(x: np.ndarray) -> np.ndarray:
    """splitmix64 finaliser on uint64 arrays (wrapping arithmetic)."""
    x = np.asarray(x).astype(np.uint64)
    with np.errstate(over="ignore"):
        x = (x ^ (x >> _U(30))) * _U(0xBF58476D1CE4E5B9)
        x = (x ^ (x >> _U(27))) * _U(0x94D049BB133111EB)
    return x ^ (x >> _U(31))


def hash_combine(h: np.ndarray, v) -> np.ndarray:
    """boost-style hash_combine of uint64 arrays ``h`` with values ``v`` (ints, broadcast)."""
    h = np.asarray(h, dtype=np.uint64)
    v = _mix(np.asarray(v, dtype=np.int64).astype(np.uint64))
    with np.errstate(over="ignore"):
        return h ^ (v + _GOLD + (h << _U(6)) + (h >> _U(2)))


# ---------------------------------------------------------------------------- rays
def primary_rays(camera) -> tuple[np.ndarray, np.ndarray]:
    """``(origin (3,), dirs (H·W, 3))`` through the pixel centres, row-major from the top
    row. Directions are scaled to unit view depth (view-space z = −1), so a hit's ray
    parameter t *is* its view depth."""
    w, h = camera.size_px
    view = camera.view_from_world
    proj = camera.clip_from_view
    i = np.arange(w, dtype=np.float64)
    j = np.arange(h, dtype=np.float64)
    x = 2.0 * (i + 0.5) / w - 1.0
    y = 1.0 - 2.0 * (j + 0.5) / h
    ip = np.linalg.inv(proj)
    # unproject NDC (x, y, -1) (the near plane): homogeneous view-space point, per column
    hv = (ip[:, 0][None, None, :] * x[None, :, None] + ip[:, 1][None, None, :] * y[:, None, None]
          + (ip[:, 3] - ip[:, 2])[None, None, :])
    pv = hv[..., :3] / hv[..., 3:4]
    dv = (pv / (-pv[..., 2:3])).reshape(-1, 3)
    world_from_view = np.linalg.inv(view)
    dirs = dv @ world_from_view[:3, :3].T
    return world_from_view[:3, 3].copy(), dirs


class _Tracer:
    def __init__(self, frame: Frame):
        self.frame = frame
        items = frame.items
        self.items = items
        self.size = float(frame.scene_size)
        self.geom = Geometry(items, self.size)
        g = self.geom
        self.color = np.array([np.asarray(it.color, np.float64)[:3] for it in items]).reshape(-1, 3)
        self.alpha = np.array([float(it.alpha) for it in items])
        ps = frame.passes
        tr_on = bool(ps.transparent.enabled)
        self.reflect_on = bool(ps.reflection.enabled)
        self.bounces = int(ps.reflection.bounces)
        self.shadow_on = bool(ps.shadow.enabled)
        self.shadow_color = np.asarray(ps.shadow.color, np.float64)[:3]
        self.shadow_alpha = float(ps.shadow.alpha)
        self.opaque = [k for k, it in enumerate(items) if not it.transparent]
        self.layers = [k for k, it in enumerate(items)
                       if it.transparent and tr_on and it.alpha > 0.0]
        self.casters = [k for k, it in enumerate(items) if it.casts_shadow]
        self.is_mirror = np.array([bool(it.mirror) for it in items], dtype=bool)
        self.is_receiver = np.array([bool(it.receiver) for it in items], dtype=bool)
        self.planes = {k: plane_of(it) for k, it in enumerate(items) if it.mirror or it.receiver}
        # lights
        self.lights = list(frame.lights)
        self.ambient = float(frame.ambient)
        # per light its sample lights; per receiver and light, the samples that cast on it
        self.samples = [sample_lights(L) for L in self.lights]
        self.physical = frame.physical
        self.casts = {}
        self.samples_on = {}  # physical light: per receiver (a point area light's disc faces it)
        for k, it in enumerate(items):
            if it.receiver:
                if self.physical:
                    self.samples_on[k] = [physical_samples(L, self.planes[k][0])
                                          for L in self.lights]
                ss_k = self.samples_on[k] if self.physical else self.samples
                self.casts[k] = [np.array([i for i, s in enumerate(ss)
                                           if light_casts_on(self.planes[k], s, self.size)[0]],
                                          dtype=np.int64) for ss in ss_k]
        # physical light: what each item lets through (0: opaque caster or mirror; NaN: per
        # hit, a texture with texels of alpha < 1)
        self.factor = np.where(self.is_mirror | (self.alpha >= 1.0), 0.0, 1.0 - self.alpha)
        for k, it in enumerate(items):
            if it.texture is not None and it.texture.has_alpha and not it.mirror:
                self.factor[k] = np.nan
        self.eps = 1e-7 * self.size
        self.background = np.asarray(frame.background, np.float64)[:3]
        self._tri_item = g.tri_item

    def _texel_alpha(self, tri, u, v, key=False):
        """The alpha (material times texel) of shadow-ray hits on textured casters; with
        ``key``, what identifies it up to continuous change (a ``nearest`` texel, else 0)."""
        item = self._tri_item[tri]
        _, alpha, sig = textured(self.items, self.geom, item, tri, u, v, self.color[item],
                                 self.alpha[item], np.zeros(len(tri), np.uint64))
        return sig.astype(np.float64) if key else alpha

    # ------------------------------------------------------------------ §1
    def _surface(self, p, d, tri, u, v, vis=None):
        """Shaded color (§1; physical light: with the 1/d² falloff and, for receivers, the
        visibility ``vis`` (P, lights)) and signature of surface points; also the item and
        the alpha (the material's, times its texture's)."""
        g = self.geom
        item = self._tri_item[tri]
        back = np.einsum("ij,ij->i", g.gnormal[tri], d) > 0.0
        n = g.point_normal(tri, u, v)
        n[back] = -n[back]
        light = np.full((len(p), 3), self.ambient)
        for li, L in enumerate(self.lights):
            pos = np.asarray(L.position, np.float64)
            if pos[3] == 0.0:
                ldir = np.broadcast_to(math3d.normalize(pos[:3], what="light direction"),
                                       p.shape)
            else:
                ldir = pos[:3] / pos[3] - p
                ln = np.linalg.norm(ldir, axis=1, keepdims=True)
                ldir = ldir / np.where(ln > 0, ln, 1.0)
            ndl = np.maximum(0.0, np.einsum("ij,ij->i", n, ldir))
            if self.physical:
                if pos[3] != 0.0:
                    ndl = ndl / np.maximum(ln[:, 0], 1e-300) ** 2
                if vis is not None:
                    ndl = ndl * vis[:, li]
            light += float(L.intensity) * ndl[:, None] * np.asarray(L.color, np.float64)[:3]
        albedo, alpha, sig = self.color[item], self.alpha[item], np.zeros(len(p), np.uint64)
        if g.uv is not None:
            albedo, alpha, sig = textured(self.items, g, item, tri, u, v, albedo, alpha, sig)
        rgb = np.clip(albedo * light, 0.0, 1.0)
        sig = hash_combine(hash_combine(hash_combine(sig, item + 1),
                                        g.tri_group[tri]), back.astype(np.int64))
        return rgb, sig, item, alpha

    # ------------------------------------------------------------------ §2
    def _shadows(self, rgb, sig, p, d, item):
        """Darken receiver points seen from their front side, once per light in file order:
        C = a_s·f·shadow.color + (1 − a_s·f)·C, f = (samples hidden) / k."""
        if not self.shadow_on or not self.casts:
            return rgb, sig
        for rc, casts in self.casts.items():
            n, _ = self.planes[rc]
            sel = np.nonzero((item == rc) & (d @ n < 0.0))[0]
            if len(sel) == 0:
                continue
            casters = [c for c in self.casters if c != rc]
            ps = p[sel]
            for li, L in enumerate(self.lights):
                if len(casts[li]) == 0:
                    continue
                count = blocked_counts(self.geom, ps, self.planes[rc],
                                       self.samples[li][casts[li]], casters, eps=self.eps)
                hit = count > 0
                af = (self.shadow_alpha * (count[hit] / len(self.samples[li])))[:, None]
                rgb[sel[hit]] = af * self.shadow_color + (1.0 - af) * rgb[sel[hit]]
                if L.area:
                    sig[sel] = hash_combine(hash_combine(sig[sel], _TAG_SOFT + li), count)
                else:
                    sig[sel] = hash_combine(sig[sel], _TAG_SHADOW + 2 * li + count)
        return rgb, sig

    def _visibility(self, sig, p, d, item):
        """Physical light: (P, lights) V of each point for each light (SPEC "Physical
        light"): 1 but on receivers seen from their front, where it is the mean over the
        light's samples of Π (1 − alpha) over the caster surfaces the shadow ray crosses
        (a textured caster's alpha is the material's times the texel's at the crossing).
        Each receiver point's signature takes every light's V (up to a texture's smooth
        alpha: ``shadow_rays.visibility``'s key)."""
        vis = np.ones((len(p), len(self.lights)))
        if not self.shadow_on:
            return vis, sig
        for rc, casts in self.casts.items():
            n, _ = self.planes[rc]
            sel = np.nonzero((item == rc) & (d @ n < 0.0))[0]
            if len(sel) == 0 or self.items[rc].transparent:
                continue
            casters = [c for c in self.casters if c != rc]
            for li in range(len(self.lights)):
                if len(casts[li]) == 0:
                    continue
                ss = self.samples_on[rc][li]
                v, vk = visibility(self.geom, p[sel], self.planes[rc], ss[casts[li]], casters,
                                   self.factor, eps=self.eps, texel_alpha=self._texel_alpha)
                # samples that cast nothing on the receiver let all their light through
                off = len(ss) - len(casts[li])
                vis[sel, li] = (v * len(casts[li]) + off) / len(ss)
                vk = (vk * len(casts[li]) + off) / len(ss)
                sig[sel] = hash_combine(hash_combine(sig[sel], _TAG_VISIBLE + li),
                                        np.round(vk * (1 << 24)).astype(np.int64))
        return vis, sig

    # ------------------------------------------------------------------ one level
    def trace(self, o, d, tmin, tmax, level: int, exclude=(), depth0=None, pix=None):
        """Color, signature and opaque item of rays ``o + t·d``, t in (tmin, tmax); ``d`` is
        scaled so that the view depth of the hit is ``depth0 + t`` (for reflected rays: of the
        mirrored point). ``level``: how many reflections the rays have taken (mirrors reflect
        while it is below ``bounces``). ``pix``: the pixel index of each ray (for per-pixel
        ambiguity marks in the signature)."""
        nr = len(d)
        depth0 = np.zeros(nr) if depth0 is None else depth0
        pix = np.arange(nr) if pix is None else pix
        o = np.broadcast_to(o, (nr, 3))
        rgb = np.broadcast_to(self.background, (nr, 3)).copy()
        sig = hash_combine(np.zeros(nr, np.uint64), np.full(nr, _BACKGROUND))
        opaque = [k for k in self.opaque if k not in exclude]
        t, tri, u, v = self.geom.intersect(o, d, tmin, tmax, opaque, "nearest")
        hit = np.nonzero(tri >= 0)[0]
        first = np.full(nr, -1, dtype=np.int64)
        if len(hit):
            dh = d[hit]
            ph = o[hit] + t[hit, None] * dh
            vis = None
            if self.physical:
                vis, s0 = self._visibility(np.zeros(len(hit), np.uint64), ph, dh,
                                           self._tri_item[tri[hit]])
            c, s, item, a_hit = self._surface(ph, dh, tri[hit], u[hit], v[hit], vis)
            if self.physical:
                s = hash_combine(s, s0.view(np.int64))
            first[hit] = item
            if self.reflect_on and level < self.bounces:
                for m in np.nonzero(self.is_mirror)[0]:
                    if not self.items[m].see_through:  # the reflection has no weight
                        continue
                    n, _ = self.planes[m]
                    sel = np.nonzero((item == m) & (dh @ n < 0.0))[0]
                    if len(sel) == 0:
                        continue
                    dm = dh[sel]
                    rd = dm - 2.0 * (dm @ n)[:, None] * n
                    th = t[hit[sel]]
                    scale = np.linalg.norm(dm, axis=1)
                    lo = np.maximum(tmin[hit[sel]] - th, self.eps / scale)
                    hi = tmax[hit[sel]] - th
                    cr, sr, _ = self.trace(ph[sel], rd, lo, hi, level + 1, exclude=(int(m),),
                                           depth0=depth0[hit[sel]] + th, pix=pix[hit[sel]])
                    am = a_hit[sel, None]
                    c[sel] = am * c[sel] + (1.0 - am) * cr
                    s[sel] = hash_combine(hash_combine(s[sel], _TAG_MIRROR), sr.view(np.int64))
            if not self.physical:
                c, s = self._shadows(c, s, ph, dh, item)
            rgb[hit] = c
            sig[hit] = s
        if self.layers:
            rgb, sig = self._composite(o, d, tmin, tmax, t, tri >= 0, rgb, sig, exclude,
                                       depth0, pix)
        return rgb, sig, first

    # ------------------------------------------------------------------ §4
    def _composite(self, o, d, tmin, tmax, t_opaque, has_opaque, rgb, sig, exclude, depth0,
                   pix):
        layers = [k for k in self.layers if k not in exclude]
        # a layer within DEPTH_TOL (relative view depth) of the opaque surface or of another
        # layer is depth-fighting in GL (coplanar faces): its pixel gets a unique signature
        t_opaque = np.where(has_opaque, t_opaque, tmax)
        tol_o = np.where(has_opaque, DEPTH_TOL * np.abs(depth0 + t_opaque), 0.0)
        tlim = t_opaque + tol_o
        r, t, k, u, v = self.geom.intersect(o, d, tmin, tlim, layers, "all")
        if len(r) == 0:
            return rgb, sig
        ambiguous = np.zeros(len(d), dtype=bool)
        near_opaque = has_opaque[r] & (t > t_opaque[r] - tol_o[r])
        ambiguous[r[near_opaque]] = True
        behind = has_opaque[r] & (t >= t_opaque[r])
        if behind.any():
            keep = ~behind
            r, t, k, u, v = r[keep], t[keep], k[keep], u[keep], v[keep]
        if len(r) == 0:
            sig[ambiguous] = hash_combine(sig[ambiguous], _TAG_AMBIGUOUS + pix[ambiguous])
            return rgb, sig
        g = self.geom
        order = np.lexsort((k, t, r))
        r, t, k, u, v = r[order], t[order], k[order], u[order], v[order]
        # one surface hit twice through a shared edge (same item, same side, same t) counts once
        item = self._tri_item[k]
        back = np.einsum("ij,ij->i", g.gnormal[k], d[r]) > 0.0
        dup = np.zeros(len(r), dtype=bool)
        if len(r) > 1:
            step = (t[1:] - t[:-1]) * np.linalg.norm(d[r[1:]], axis=1)
            dup[1:] = ((r[1:] == r[:-1]) & (item[1:] == item[:-1]) & (back[1:] == back[:-1])
                       & (step <= 1e-9 * self.size))
        if dup.any():
            keep = ~dup
            r, t, k, u, v = r[keep], t[keep], k[keep], u[keep], v[keep]
        if len(r) > 1:
            close = (r[1:] == r[:-1]) & (t[1:] - t[:-1] <= DEPTH_TOL * np.abs(depth0[r[1:]]
                                                                            + t[1:]))
            ambiguous[r[1:][close]] = True
        dl = d[r]
        pl = o[r] + t[:, None] * dl
        cl, sl, il, al = self._surface(pl, dl, k, u, v)  # §1 only: SPEC §4's Cs (no shadows)
        start = np.r_[0, np.nonzero(r[1:] != r[:-1])[0] + 1]
        counts = np.diff(np.r_[start, len(r)])
        rank = np.arange(len(r)) - np.repeat(start, counts)
        for lv in range(int(rank.max()), -1, -1):  # back to front
            q = np.nonzero(rank == lv)[0]
            rr = r[q]
            a = al[q, None]
            rgb[rr] = a * cl[q] + (1.0 - a) * rgb[rr]
            sig[rr] = hash_combine(hash_combine(sig[rr], _TAG_LAYER), sl[q].view(np.int64))
        if ambiguous.any():
            sig[ambiguous] = hash_combine(sig[ambiguous], _TAG_AMBIGUOUS + pix[ambiguous])
        return rgb, sig


def render(frame: Frame) -> RefImage:
    """The ideal image of ``frame`` (SPEC "What an image means" §1–§4) at its camera size."""
    cam = frame.camera
    w, h = cam.size_px
    eye, dirs = primary_rays(cam)
    n = len(dirs)
    tr = _Tracer(frame)
    tmin = np.full(n, float(cam.near))
    tmax = np.full(n, float(cam.far))
    # GL keeps depth exactly at near/far: widen the open interval by a hair
    tmin *= 1.0 - 1e-12
    tmax *= 1.0 + 1e-12
    rgb, sig, first = tr.trace(eye, dirs, tmin, tmax, 0)
    return RefImage(rgb=rgb.reshape(h, w, 3), signature=sig.view(np.int64).reshape(h, w),
                    item=first.reshape(h, w), srgb=frame.physical)

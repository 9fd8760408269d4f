"""How many of a light's samples each receiver point is shadowed from (SPEC §2, "Soft shadows").

A point p of a receiver is in shadow of a sample light when its shadow ray meets a shadow
caster: towards a sample point S the ray p + t·(S − p), eps/|S − p| < t < 1 − eps/|S − p| (the
open segment); along a sample direction d the ray p + t·d̂, eps < t (d̂ = normalize(d)). These
are the rays the hard shadows have always used, tested with Möller–Trumbore
(:meth:`accel.Geometry.pair_hits`). Both stay in the slab between the receiver plane and the
sample, so geometry behind the plane or beyond the sample is never met. The caller passes only
samples that cast on the plane at all (``passes.rules.light_casts_on``).

Which (point, sample, triangle) triples are tested is decided by conservative culling, so it
changes the work, never a result: per sample, every caster triangle is projected from the
sample onto the receiver plane (a projective map while the triangle stays below the sample's
height; an affine one for a direction), rasterised row by row into a grid over the points, and
a point is tested against it only inside the projected triangle grown by :data:`MARGIN_REL` ·
scene size. A triangle reaching the sample's height projects to infinity: its caster's rays
for that sample go through the box hierarchy instead (:meth:`accel.Geometry.intersect`), and
so do all rays when the casters have many more triangles than the receiver has points.
Vectorised over points, samples and triangles, in bounded batches.
"""
from __future__ import annotations

import numpy as np

from planefx.passes import math3d
from planefx.passes.area_light import disc_basis

#: growth of every culling region, times the scene size (far above the rays' rounding)
MARGIN_REL = 1e-6
#: (sample, triangle) projections per batch
PROJECTIONS = 1 << 13
#: candidate (point, projection) pairs per batch
PAIRS = 1 << 17
#: (point, sample) pairs per batch (the blocked mask, the rays of a fallback)
POINT_SAMPLES = 1 << 20
#: more caster triangles than this per receiver point: one ray per (point, sample) through
#: the box hierarchy beats projecting every triangle for every sample (measured crossover:
#: about 3 for one sample, 12 for 16; icosphere over a floor, 96x72)
RAYS_OVER = 8.0
#: a projected triangle over more grid rows than this is clipped row by row (else: its box)
BAND_ROWS = 4


class _PointGrid:
    """Points ``q`` (P, 2) binned into a square grid of about one point a cell over their
    bounding box; :meth:`candidates` finds the points near projected triangles."""

    def __init__(self, q: np.ndarray):
        self.qx, self.qy = np.ascontiguousarray(q[:, 0]), np.ascontiguousarray(q[:, 1])
        self.lo, self.hi = q.min(axis=0), q.max(axis=0)
        self.g = g = int(np.clip(np.sqrt(len(q)), 1, 1024))
        ext = self.hi - self.lo
        self.cell = np.where(ext > 0, ext / g, 1.0)
        cid = self._cell(self.qy, 1) * g + self._cell(self.qx, 0)
        self.order = np.argsort(cid, kind="stable")
        self.start = np.searchsorted(cid[self.order], np.arange(g * g + 1))

    def _cell(self, x, axis: int) -> np.ndarray:
        """Cell column (axis 0) or row (axis 1) of coordinates ``x``, clamped to the grid."""
        c = np.floor((x - self.lo[axis]) / self.cell[axis])
        return np.clip(c, 0, self.g - 1).astype(np.int64)

    def candidates(self, tri2d: np.ndarray, tol: float):
        """Yield ``(triangle, point)`` index arrays: every point within ``tol`` of one of the
        2D triangles ``tri2d`` (R, 3, 2), found through the grid cells each row of the
        triangle covers, then its three edge tests; in batches of about :data:`PAIRS`."""
        (x0, y0), (x1, y1), (x2, y2) = (tri2d[:, i].T for i in range(3))
        xlo = np.minimum(np.minimum(x0, x1), x2) - tol
        xhi = np.maximum(np.maximum(x0, x1), x2) + tol
        ylo = np.minimum(np.minimum(y0, y1), y2) - tol
        yhi = np.maximum(np.maximum(y0, y1), y2) + tol
        keep = np.nonzero((xhi >= self.lo[0]) & (xlo <= self.hi[0]) & (yhi >= self.lo[1])
                          & (ylo <= self.hi[1]))[0]
        if len(keep) == 0:
            return
        edges = _edge_lines(tri2d[keep], tol)
        r0, r1 = self._cell(ylo[keep], 1), self._cell(yhi[keep], 1)
        nrow = r1 - r0 + 1
        ent = np.repeat(np.arange(len(keep)), nrow)  # one entry per (triangle, grid row)
        row = r0[ent] + np.arange(len(ent)) - np.repeat(np.cumsum(nrow) - nrow, nrow)
        ex0, ex1 = xlo[keep][ent], xhi[keep][ent]
        multi = np.nonzero(nrow[ent] > BAND_ROWS)[0]
        if len(multi):  # a tall triangle: its x extent within each row's band
            band0 = self.lo[1] + row[multi] * self.cell[1] - tol
            bx0, bx1 = _x_range_in_band(tri2d[keep[ent[multi]]], band0,
                                        band0 + self.cell[1] + 2.0 * tol)
            ex0[multi], ex1[multi] = bx0 - tol, bx1 + tol
        ok = ex0 <= ex1
        ent, row = ent[ok], row[ok]
        base = row * self.g
        a = self.start[base + self._cell(ex0[ok], 0)]
        n = self.start[base + self._cell(ex1[ok], 0) + 1] - a
        if len(n) == 0:
            return
        csum = np.cumsum(n)
        cuts = np.r_[0, np.searchsorted(csum, np.arange(PAIRS, csum[-1], PAIRS), side="right"),
                     len(n)]
        for i0, i1 in zip(cuts[:-1], cuts[1:]):
            nn = n[i0:i1]
            tot = int(nn.sum()) if i1 > i0 else 0
            if tot == 0:
                continue
            tri = np.repeat(ent[i0:i1], nn)
            pt = self.order[np.repeat(a[i0:i1] - (np.cumsum(nn) - nn), nn) + np.arange(tot)]
            e = edges[tri]
            qx, qy = self.qx[pt], self.qy[pt]
            inside = ((e[:, 0] * qx + e[:, 1] * qy + e[:, 2] >= -tol)
                      & (e[:, 3] * qx + e[:, 4] * qy + e[:, 5] >= -tol)
                      & (e[:, 6] * qx + e[:, 7] * qy + e[:, 8] >= -tol))
            yield keep[tri[inside]], pt[inside]


def _edge_lines(t: np.ndarray, tol: float) -> np.ndarray:
    """(R, 9): per 2D triangle (R, 3, 2), its edge lines (a, b, c) × 3, scaled so that
    a·x + b·y + c is the signed distance to the edge, positive inside for its winding. A
    triangle with a zero-length edge or no area gets lines that accept every point."""
    out = np.empty((len(t), 9))
    area2 = ((t[:, 1, 0] - t[:, 0, 0]) * (t[:, 2, 1] - t[:, 0, 1])
             - (t[:, 1, 1] - t[:, 0, 1]) * (t[:, 2, 0] - t[:, 0, 0]))
    sign = np.where(area2 < 0.0, -1.0, 1.0)
    bad = area2 == 0.0
    for i in range(3):
        p, r = t[:, i], t[:, (i + 1) % 3]
        ex, ey = r[:, 0] - p[:, 0], r[:, 1] - p[:, 1]
        ln = np.hypot(ex, ey)
        bad |= ln == 0.0
        with np.errstate(divide="ignore", invalid="ignore"):
            a, b = -sign * ey / ln, sign * ex / ln
        out[:, 3 * i], out[:, 3 * i + 1] = a, b
        out[:, 3 * i + 2] = -(a * p[:, 0] + b * p[:, 1])
    out[bad] = [0.0, 0.0, np.inf] * 3
    return out


def _x_range_in_band(t, y0, y1):
    """x extent of the triangles ``t`` (E, 3, 2) between the lines y = ``y0`` and y = ``y1``
    (E,): over the triangles' edges clipped to the band (empty: x0 > x1)."""
    x0 = np.full(len(t), np.inf)
    x1 = np.full(len(t), -np.inf)
    for i in range(3):
        p, q = t[:, i], t[:, (i + 1) % 3]
        dx, dy = q[:, 0] - p[:, 0], q[:, 1] - p[:, 1]
        flat = dy == 0.0
        with np.errstate(divide="ignore", invalid="ignore"):
            ta = (y0 - p[:, 1]) / dy
            tb = (y1 - p[:, 1]) / dy
        lo = np.where(flat, 0.0, np.maximum(0.0, np.minimum(ta, tb)))
        hi = np.where(flat, 1.0, np.minimum(1.0, np.maximum(ta, tb)))
        ok = (lo <= hi) & np.where(flat, (p[:, 1] >= y0) & (p[:, 1] <= y1), True)
        xa, xb = p[:, 0] + lo * dx, p[:, 0] + hi * dx
        x0 = np.where(ok, np.minimum(x0, np.minimum(xa, xb)), x0)
        x1 = np.where(ok, np.maximum(x1, np.maximum(xa, xb)), x1)
    return x0, x1


def _rays(points, pt, target, si, eps, directional):
    """Origins, directions and parameter ranges of the shadow rays of points ``pt`` towards
    samples ``si`` of ``target`` (sample points, or unit directions; module docstring)."""
    o = points[pt]
    if directional:
        return o, target[si], np.full(len(pt), eps), np.full(len(pt), np.inf)
    sd = target[si] - o
    ln = np.linalg.norm(sd, axis=1)
    ln = np.where(ln > 0, ln, 1.0)
    return o, sd, eps / ln, 1.0 - eps / ln


def _caster_triangles(geom, casters, n, d, basis, tol):
    """Global ids (T,), vertex heights above the plane (T, 3), vertex plane coordinates
    (T, 3, 2) and caster slot (T,) of the casters' triangles not wholly behind the plane."""
    tri = np.concatenate([np.arange(geom.blocks[c].start, geom.blocks[c].start
                                    + geom.blocks[c].count) for c in casters])
    v0 = geom.v0[tri]
    verts = np.stack([v0, v0 + geom.e1[tri], v0 + geom.e2[tri]], axis=1)
    h = verts @ n + d
    front = h.max(axis=1) >= -tol
    tri = tri[front]
    return tri, h[front], (verts @ basis)[front], np.searchsorted(casters, geom.tri_item[tri])


def _count_by_rays(geom, points, target, casters, eps, directional):
    """The counts from one ray per (point, sample) through the box hierarchy."""
    count = np.zeros(len(points), dtype=np.int64)
    step = max(1, POINT_SAMPLES // len(points))
    for s0 in range(0, len(target), step):
        m = min(step, len(target) - s0)
        pt, si = np.divmod(np.arange(len(points) * m), m)
        o, sd, t0, t1 = _rays(points, pt, target, s0 + si, eps, directional)
        count += geom.intersect(o, sd, t0, t1, casters, "any").reshape(-1, m).sum(axis=1)
    return count


def blocked_counts(geom, points, plane, samples, casters, *, eps: float) -> np.ndarray:
    """``(P,)`` int64: for each of ``points`` (P, 3) on the receiver ``plane`` (n, d), how many
    of the sample lights ``samples`` (k, 4: all points, w ≠ 0, or all directions, w = 0; each
    casting on the plane) some item of ``casters`` (indices into ``geom``) hides it from."""
    n, d = np.asarray(plane[0], dtype=np.float64), float(plane[1])
    points = np.asarray(points, dtype=np.float64)
    count = np.zeros(len(points), dtype=np.int64)
    samples = np.asarray(samples, dtype=np.float64).reshape(-1, 4)
    casters = sorted(int(c) for c in casters if geom.blocks[c].count)
    if len(points) == 0 or len(samples) == 0 or not casters:
        return count
    directional = samples[0, 3] == 0.0
    if directional:
        target = np.array([math3d.normalize(s[:3]) for s in samples])
    else:
        target = samples[:, :3] / samples[:, 3:4]
    if sum(geom.blocks[c].count for c in casters) > RAYS_OVER * len(points):
        return _count_by_rays(geom, points, target, casters, eps, directional)
    tol = MARGIN_REL * geom.scene_size
    _, u, v = disc_basis(n)
    basis = np.stack([u, v], axis=1)
    tri, h, a, owner = _caster_triangles(geom, casters, n, d, basis, tol)
    if len(tri) == 0:
        return count
    grid = _PointGrid(points @ basis)
    hmin, hmax = h.min(axis=1), h.max(axis=1)
    if directional:
        tau = (target @ basis) / (target @ n)[:, None]  # plane-coordinate drift per height
    else:
        hs, s2 = target @ n + d, target @ basis
    nt = len(tri)
    step = max(1, min(PROJECTIONS // nt, POINT_SAMPLES // len(points)))
    for s0 in range(0, len(samples), step):
        s1 = min(s0 + step, len(samples))
        blocked = np.zeros((len(points), s1 - s0), dtype=bool)
        if directional:  # parallel projection: p = x − h·tau
            proj = a[None] - h[None, :, :, None] * tau[s0:s1, None, None, :]
            use = np.ones((s1 - s0, nt), dtype=bool)
        else:  # central projection from S: p = s + h_S/(h_S − h)·(x − s)
            hs_ = hs[s0:s1, None]
            use = hmin[None] <= hs_ + tol  # not wholly beyond the sample
            whole = use & (hmax[None] >= hs_ - tol)
            for c in np.unique(owner[np.nonzero(whole)[1]]):
                # a caster reaching the sample's height: its rays through the hierarchy
                mine = np.nonzero(owner == c)[0]
                ss = np.nonzero(whole[:, mine].any(axis=1))[0]
                pt, sj = np.nonzero(~blocked[:, ss])
                o, sd, t0, t1 = _rays(points, pt, target, s0 + ss[sj], eps, False)
                hit = geom.intersect(o, sd, t0, t1, [casters[c]], "any")
                blocked[pt[hit], ss[sj[hit]]] = True
                use[np.ix_(ss, mine)] = False
            s_ = s2[s0:s1, None, None, :]
            with np.errstate(divide="ignore", invalid="ignore"):  # unused where not `use`
                lam = hs_[..., None] / (hs_[..., None] - h[None])
                proj = s_ + lam[..., None] * (a[None] - s_)
        sel = np.nonzero(use.ravel())[0]
        for r, pt in grid.candidates(proj.reshape(-1, 3, 2)[sel], tol):
            si, ti = np.divmod(sel[r], nt)
            open_ = ~blocked[pt, si]
            si, ti, pt = si[open_], ti[open_], pt[open_]
            o, sd, t0, t1 = _rays(points, pt, target, s0 + si, eps, directional)
            hit = geom.pair_hits(o, sd, tri[ti], t0, t1)
            blocked[pt[hit], si[hit]] = True
        count += blocked.sum(axis=1)
    return count


def visibility(geom, points, plane, samples, casters, factor, *, eps: float,
               texel_alpha=None) -> tuple[np.ndarray, np.ndarray]:
    """``(V, key)``, each ``(P,)`` float64, SPEC "Physical light": for each of ``points`` on the
    receiver ``plane``, V is the mean over the sample lights ``samples`` (k, 4, each casting on
    the plane) of Π ``factor[c]`` over every surface of the casters ``casters`` the point's
    shadow ray crosses (``factor``: per item of ``geom``, 0 for an opaque caster or a mirror,
    1 − alpha for a transparent one, NaN for one whose texture has texels of alpha < 1: there
    a hit lets 1 − ``texel_alpha(tri, u, v)`` through, the material's alpha times the texel's).
    ``key`` is V with every textured crossing counted as a constant of its item (and, for a
    ``nearest`` texture, of its texel: ``texel_alpha(..., key=True)``), so it changes where V
    jumps, not where a texture's alpha varies smoothly. The shadow rays are those of
    :func:`blocked_counts`; opaque casters go through it per sample, the transparent ones'
    crossings are all found along the rays the opaque ones leave open (one crossing per
    surface: a ray through an edge two triangles of an item share counts once)."""
    points = np.asarray(points, dtype=np.float64)
    samples = np.asarray(samples, dtype=np.float64).reshape(-1, 4)
    factor = np.asarray(factor, dtype=np.float64)
    k = len(samples)
    opaque = [c for c in casters if factor[c] == 0.0]
    clear = [c for c in casters if factor[c] != 0.0 and geom.blocks[c].count]
    if not clear:  # V per sample is 0 or 1: the mean is the unblocked fraction
        v = 1.0 - blocked_counts(geom, points, plane, samples, opaque, eps=eps) / k
        return v, v
    directional = samples[0, 3] == 0.0
    target = (np.array([math3d.normalize(s[:3]) for s in samples]) if directional
              else samples[:, :3] / samples[:, 3:4])
    total, total_key = np.zeros(len(points)), np.zeros(len(points))
    for s in range(k):
        open_ = blocked_counts(geom, points, plane, samples[s:s + 1], opaque, eps=eps) == 0
        pt = np.nonzero(open_)[0]
        o, sd, t0, t1 = _rays(points, pt, target, np.full(len(pt), s), eps, directional)
        r, t, tri, u, w = geom.intersect(o, sd, t0, t1, clear, "all")
        v, vk = np.ones(len(pt)), np.ones(len(pt))
        if len(r):
            item = geom.tri_item[tri]
            side = np.einsum("ij,ij->i", geom.gnormal[tri], sd[r]) > 0.0
            order = np.lexsort((side, item, t, r))
            r, t, item, side = r[order], t[order], item[order], side[order]
            tri, u, w = tri[order], u[order], w[order]
            dup = np.zeros(len(r), dtype=bool)
            step = (t[1:] - t[:-1]) * np.linalg.norm(sd[r[1:]], axis=1)
            dup[1:] = ((r[1:] == r[:-1]) & (item[1:] == item[:-1]) & (side[1:] == side[:-1])
                       & (step <= 1e-9 * geom.scene_size))
            keep = ~dup
            r, item, tri, u, w = r[keep], item[keep], tri[keep], u[keep], w[keep]
            f, fk = factor[item], factor[item]
            tex = np.nonzero(np.isnan(f))[0]
            if len(tex):
                f[tex] = 1.0 - texel_alpha(tri[tex], u[tex], w[tex])
                fk[tex] = 1.0 / (2.0 + item[tex] + 0.618 * texel_alpha(tri[tex], u[tex],
                                                                        w[tex], key=True))
            np.multiply.at(v, r, f)
            np.multiply.at(vk, r, fk)
        total[pt] += v
        total_key[pt] += vk
    return total / k, total_key / k

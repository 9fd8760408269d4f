"""Ray-casting acceleration over the triangles of a :class:`~passes.frame.Frame`.

All items' world-space triangles live in one set of arrays. Per item, triangles are sorted
along a Morton curve of their centroids and grouped into clusters of :data:`CLUSTER`
triangles with an axis-aligned box each; above the clusters an implicit tree groups
:data:`BRANCH` consecutive boxes per node (flat for small items). A batch of rays is culled
against the item box, walked down the box levels as (ray, node) pairs (vectorised slab
tests), then intersected with the triangles of the clusters it enters (Möller–Trumbore,
float64), nearest clusters first. :meth:`Geometry.intersect` serves primary, reflected and
shadow rays (modes ``nearest``, ``all`` and ``any``) in bounded-memory batches.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

CLUSTER = 16  # triangles per cluster
BRANCH = 8  # children per node of the box tree above the clusters
PAIR_BUDGET = 1_500_000  # ray-cluster or ray-triangle pairs processed at once
_TINY = 1e-300


def _spread_bits(x: np.ndarray) -> np.ndarray:
    """Spread the low 10 bits of ``x`` so that two zero bits follow each (Morton helper)."""
    x = x.astype(np.uint64) & np.uint64(0x3FF)
    x = (x | (x << np.uint64(16))) & np.uint64(0x030000FF)
    x = (x | (x << np.uint64(8))) & np.uint64(0x0300F00F)
    x = (x | (x << np.uint64(4))) & np.uint64(0x030C30C3)
    x = (x | (x << np.uint64(2))) & np.uint64(0x09249249)
    return x


def morton_order(points: np.ndarray) -> np.ndarray:
    """Indices sorting ``points`` (N, 3) along a 30-bit Morton curve of their bounding box."""
    if len(points) == 0:
        return np.zeros(0, dtype=np.int64)
    lo, hi = points.min(axis=0), points.max(axis=0)
    ext = np.where(hi - lo > 0, hi - lo, 1.0)
    q = np.clip(((points - lo) / ext * 1023.0).astype(np.int64), 0, 1023)
    code = (_spread_bits(q[:, 0]) << np.uint64(2)) | (_spread_bits(q[:, 1]) << np.uint64(1)) \
        | _spread_bits(q[:, 2])
    return np.argsort(code, kind="stable")


def smoothing_groups(positions: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Per triangle, the id of its smoothing group: triangles connected through edges whose
    two end corners have identical positions *and* normals on both sides. Shading is
    continuous inside a group and may jump between groups (a box's faces)."""
    t = len(positions) // 3
    if t == 0:
        return np.zeros(0, dtype=np.int64)
    corner = np.concatenate([positions, normals], axis=1)
    _, cid = np.unique(corner, axis=0, return_inverse=True)
    cid = cid.reshape(t, 3)
    a = cid[:, [0, 1, 2]].ravel()
    b = cid[:, [1, 2, 0]].ravel()
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    _, eid = np.unique(lo.astype(np.int64) * (cid.max() + 1) + hi, return_inverse=True)
    tri = np.repeat(np.arange(t), 3)
    ne = int(eid.max()) + 1
    # bipartite triangle-edge graph; components of its square give the groups
    g = coo_matrix((np.ones(len(tri)), (tri, eid.ravel() + t)), shape=(t + ne, t + ne))
    _, labels = connected_components(g, directed=False)
    _, group = np.unique(labels[:t], return_inverse=True)
    return group.astype(np.int64)


_GROUP_CACHE: dict[str, np.ndarray] = {}


def _groups_for(mesh) -> np.ndarray:
    g = _GROUP_CACHE.get(mesh.key)
    if g is None or len(g) != mesh.triangle_count:
        g = smoothing_groups(np.asarray(mesh.positions, np.float64),
                             np.asarray(mesh.normals, np.float64))
        if len(_GROUP_CACHE) > 256:
            _GROUP_CACHE.clear()
        _GROUP_CACHE[mesh.key] = g
    return g


@dataclass
class _ItemBlock:
    start: int  # first triangle (global index)
    count: int
    lo: np.ndarray  # item box
    hi: np.ndarray
    c_lo: np.ndarray  # (C, 3) cluster boxes
    c_hi: np.ndarray
    c_tris: np.ndarray  # (C, CLUSTER) global triangle ids, -1 padding
    levels: list = None  # [(lo, hi)] boxes of the node levels above the clusters, top last


def _node_levels(c_lo, c_hi):
    """Boxes of an implicit tree over the (Morton-ordered) clusters: each level groups
    :data:`BRANCH` consecutive nodes of the level below, up to at most ``BRANCH`` top nodes.
    Node k of a level has children ``BRANCH·k + j`` (those that exist) one level down."""
    levels = []
    lo, hi = c_lo, c_hi
    while len(lo) > BRANCH:
        n = (len(lo) + BRANCH - 1) // BRANCH
        padn = n * BRANCH - len(lo)
        lo_p = np.concatenate([lo, np.repeat(lo[-1:], padn, axis=0)])
        hi_p = np.concatenate([hi, np.repeat(hi[-1:], padn, axis=0)])
        lo = lo_p.reshape(n, BRANCH, 3).min(axis=1)
        hi = hi_p.reshape(n, BRANCH, 3).max(axis=1)
        levels.append((lo, hi))
    return levels


class Geometry:
    """World-space triangles of all items of a frame, with the cluster hierarchy."""

    def __init__(self, items, scene_size: float):
        self.scene_size = float(scene_size)
        pad = 1e-7 * self.scene_size
        v0s, e1s, e2s, n0s, n1s, n2s, tid, grp = [], [], [], [], [], [], [], []
        textured = any(getattr(it, "texture", None) is not None for it in items)
        uvs = []
        self.blocks: list[_ItemBlock] = []
        start = 0
        for k, it in enumerate(items):
            p = np.asarray(it.world_positions, dtype=np.float64)
            n = np.asarray(it.world_normals, dtype=np.float64)
            t = len(p) // 3
            groups = _groups_for(it.mesh) if t else np.zeros(0, np.int64)
            p3 = p.reshape(t, 3, 3)
            n3 = n.reshape(t, 3, 3)
            order = morton_order(p3.mean(axis=1))
            p3, n3, groups = p3[order], n3[order], groups[order]
            if textured:  # the UVs of textured items' corners (zeros for the others)
                uvs.append(it.mesh.texcoords.reshape(t, 3, 2)[order] if it.texture is not None
                           else np.zeros((t, 3, 2)))
            v0s.append(p3[:, 0]); e1s.append(p3[:, 1] - p3[:, 0]); e2s.append(p3[:, 2] - p3[:, 0])
            n0s.append(n3[:, 0]); n1s.append(n3[:, 1]); n2s.append(n3[:, 2])
            tid.append(np.full(t, k, dtype=np.int64)); grp.append(groups)
            nc = (t + CLUSTER - 1) // CLUSTER
            c_tris = np.full((nc, CLUSTER), -1, dtype=np.int64)
            c_tris.ravel()[:t] = np.arange(start, start + t)
            if t:
                tlo = p3.min(axis=1)
                thi = p3.max(axis=1)
                padn = nc * CLUSTER - t
                tlo_p = np.concatenate([tlo, np.repeat(tlo[-1:], padn, axis=0)])
                thi_p = np.concatenate([thi, np.repeat(thi[-1:], padn, axis=0)])
                c_lo = tlo_p.reshape(nc, CLUSTER, 3).min(axis=1) - pad
                c_hi = thi_p.reshape(nc, CLUSTER, 3).max(axis=1) + pad
                lo, hi = c_lo.min(axis=0), c_hi.max(axis=0)
            else:
                c_lo = c_hi = np.zeros((0, 3))
                lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
            self.blocks.append(_ItemBlock(start, t, lo, hi, c_lo, c_hi, c_tris,
                                          _node_levels(c_lo, c_hi)))
            start += t
        cat = (lambda xs, w: np.concatenate(xs) if xs else np.zeros((0, w)))
        self.v0 = cat(v0s, 3); self.e1 = cat(e1s, 3); self.e2 = cat(e2s, 3)
        self.n0 = cat(n0s, 3); self.n1 = cat(n1s, 3); self.n2 = cat(n2s, 3)
        self.tri_item = np.concatenate(tid) if tid else np.zeros(0, np.int64)
        self.tri_group = np.concatenate(grp) if grp else np.zeros(0, np.int64)
        self.gnormal = np.cross(self.e1, self.e2)  # from the CCW corner order (front side)
        #: (T, 3, 2) corner UVs when an item has a texture, else None
        self.uv = np.concatenate(uvs) if uvs else None
        # component arrays for the gathers of the inner loop
        self._v0 = [np.ascontiguousarray(self.v0[:, i]) for i in range(3)]
        self._e1 = [np.ascontiguousarray(self.e1[:, i]) for i in range(3)]
        self._e2 = [np.ascontiguousarray(self.e2[:, i]) for i in range(3)]

    # ------------------------------------------------------------------ helpers
    def point_uv(self, tri, u, v):
        """Interpolated texture coordinates (N, 2) at barycentric (u, v) of triangles ``tri``."""
        c = self.uv[tri]
        return (1.0 - u - v)[:, None] * c[:, 0] + u[:, None] * c[:, 1] + v[:, None] * c[:, 2]

    def point_normal(self, tri, u, v):
        """Interpolated, renormalised corner normal at barycentric (u, v) of triangles ``tri``."""
        w = 1.0 - u - v
        n = w[:, None] * self.n0[tri] + u[:, None] * self.n1[tri] + v[:, None] * self.n2[tri]
        ln = np.linalg.norm(n, axis=1, keepdims=True)
        bad = ln[:, 0] == 0.0
        if bad.any():  # opposite corner normals cancel: fall back to the face normal
            g = self.gnormal[tri[bad]]
            n[bad] = g
            ln[bad] = np.linalg.norm(g, axis=1, keepdims=True)
        return n / np.where(ln > 0, ln, 1.0)

    @staticmethod
    def _slab_grid(oc, ic, lo, hi):
        """Entry/exit of rays (components ``oc``/``ic`` (R,)) through boxes (B, 3): (R, B)."""
        tn = tf = None
        for a in range(3):
            o = oc[a][:, None]
            i = ic[a][:, None]
            t0 = (lo[None, :, a] - o) * i
            t1 = (hi[None, :, a] - o) * i
            n = np.minimum(t0, t1)
            f = np.maximum(t0, t1)
            tn = n if tn is None else np.maximum(tn, n)
            tf = f if tf is None else np.minimum(tf, f)
        return tn, tf

    @staticmethod
    def _slab_pairs(oc, ic, r, lo, hi, b):
        """Entry/exit of ray ids ``r`` through box ids ``b`` of (B, 3) boxes, pairwise."""
        tn = tf = None
        for a in range(3):
            o = oc[a][r]
            i = ic[a][r]
            t0 = (lo[b, a] - o) * i
            t1 = (hi[b, a] - o) * i
            n = np.minimum(t0, t1)
            f = np.maximum(t0, t1)
            tn = n if tn is None else np.maximum(tn, n)
            tf = f if tf is None else np.minimum(tf, f)
        return tn, tf

    def _cluster_pairs(self, blk, rs, oc, ic, tmin, tcur):
        """(ray, cluster, entry t) for rays ``rs`` entering clusters of ``blk``."""
        levels = blk.levels
        top_lo, top_hi = levels[-1] if levels else (blk.c_lo, blk.c_hi)
        tn, tf = self._slab_grid([x[rs] for x in oc], [x[rs] for x in ic], top_lo, top_hi)
        ok = (tn <= tf) & (tf >= tmin[rs][:, None]) & (tn <= tcur[rs][:, None])
        pr, pn = np.nonzero(ok)
        ptn = tn[pr, pn]
        pr = rs[pr]
        below = [(lo, hi) for lo, hi in levels[:-1]][::-1] + [(blk.c_lo, blk.c_hi)]
        if not levels:
            below = []
        for lo, hi in below:
            if len(pr) == 0:
                break
            child = (pn[:, None] * BRANCH + np.arange(BRANCH)).ravel()
            r = np.repeat(pr, BRANCH)
            v = child < len(lo)
            child, r = child[v], r[v]
            tn, tf = self._slab_pairs(oc, ic, r, lo, hi, child)
            ok = (tn <= tf) & (tf >= tmin[r]) & (tn <= tcur[r])
            pr, pn, ptn = r[ok], child[ok], tn[ok]
        return pr, pn, ptn

    def _triangles(self, o, d, r, k, tmin, tmax):
        """Möller–Trumbore for ray ids ``r`` against triangle ids ``k``: (mask, t, u, v)."""
        ox, oy, oz = o[0][r], o[1][r], o[2][r]
        dx, dy, dz = d[0][r], d[1][r], d[2][r]
        ax, ay, az = self._e1[0][k], self._e1[1][k], self._e1[2][k]
        bx, by, bz = self._e2[0][k], self._e2[1][k], self._e2[2][k]
        px = dy * bz - dz * by
        py = dz * bx - dx * bz
        pz = dx * by - dy * bx
        det = ax * px + ay * py + az * pz
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / det
            sx = ox - self._v0[0][k]
            sy = oy - self._v0[1][k]
            sz = oz - self._v0[2][k]
            u = (sx * px + sy * py + sz * pz) * inv
            qx = sy * az - sz * ay
            qy = sz * ax - sx * az
            qz = sx * ay - sy * ax
            v = (dx * qx + dy * qy + dz * qz) * inv
            t = (bx * qx + by * qy + bz * qz) * inv
            m = (det != 0.0) & (u >= 0.0) & (v >= 0.0) & (u + v <= 1.0) \
                & (t > tmin[r]) & (t < tmax[r])
        return m, t, u, v

    def pair_hits(self, origins, dirs, tri, t_min, t_max) -> np.ndarray:
        """Möller–Trumbore of ray i (``origins[i] + t·dirs[i]``, ``t_min[i] < t < t_max[i]``)
        against triangle ``tri[i]`` alone, (R,) bool: bit for bit the test :meth:`intersect`
        makes for that ray and triangle."""
        o = [np.ascontiguousarray(origins[:, i], dtype=np.float64) for i in range(3)]
        d = [np.ascontiguousarray(dirs[:, i], dtype=np.float64) for i in range(3)]
        r = np.arange(len(tri))
        return self._triangles(o, d, r, np.asarray(tri, dtype=np.int64),
                               np.asarray(t_min, dtype=np.float64),
                               np.asarray(t_max, dtype=np.float64))[0]

    # ------------------------------------------------------------------ intersect
    def intersect(self, origins, dirs, t_min, t_max, items, mode="nearest"):
        """Intersect rays ``origins + t·dirs`` (R, 3), ``t_min < t < t_max`` (R,) with the
        triangles of the item indices ``items``.

        - ``nearest``: ``(t, tri, u, v)`` per ray, ``tri = -1`` (t = inf) where nothing is hit;
        - ``all``: ``(ray, t, tri, u, v)`` for every hit, unordered;
        - ``any``: a bool per ray.
        """
        origins = np.asarray(origins, dtype=np.float64)
        dirs = np.asarray(dirs, dtype=np.float64)
        nr = len(origins)
        tmin = np.broadcast_to(np.asarray(t_min, dtype=np.float64), (nr,)).copy()
        tcur = np.broadcast_to(np.asarray(t_max, dtype=np.float64), (nr,)).copy()
        o = [np.ascontiguousarray(origins[:, i]) for i in range(3)]
        d = [np.ascontiguousarray(dirs[:, i]) for i in range(3)]
        with np.errstate(divide="ignore"):
            dd = np.where(dirs == 0.0, _TINY, dirs)
            invd = 1.0 / dd
        invc = [np.ascontiguousarray(invd[:, i]) for i in range(3)]
        if mode == "nearest":
            best_tri = np.full(nr, -1, dtype=np.int64)
            best_u = np.zeros(nr)
            best_v = np.zeros(nr)
        elif mode == "any":
            hit_any = np.zeros(nr, dtype=bool)
        elif mode == "all":
            out_r, out_t, out_k, out_u, out_v = [], [], [], [], []
        else:
            raise ValueError(f"unknown mode {mode!r}")
        alive = np.arange(nr)
        for item in items:
            blk = self.blocks[item]
            if blk.count == 0 or len(alive) == 0:
                continue
            if len(alive) == nr:
                tn, tf = self._slab_grid(o, invc, blk.lo[None], blk.hi[None])
            else:
                tn, tf = self._slab_grid([x[alive] for x in o], [x[alive] for x in invc],
                                         blk.lo[None], blk.hi[None])
            tn, tf = tn[:, 0], tf[:, 0]
            sel = alive[(tn <= tf) & (tf >= tmin[alive]) & (tn <= tcur[alive])]
            if len(sel) == 0:
                continue
            top = len(blk.levels[-1][0]) if blk.levels else len(blk.c_lo)
            step = max(1, min(PAIR_BUDGET // (top * BRANCH * 4), 1 << 16))
            for s in range(0, len(sel), step):
                rs = sel[s:s + step]
                pr, pc, ptn = self._cluster_pairs(blk, rs, o, invc, tmin, tcur)
                if len(pr) == 0:
                    continue
                if mode == "all":
                    rounds = [(pr, pc, None)]
                else:
                    # nearest/any: each ray's clusters in entry order, in rounds of rank
                    # [0, 1), [1, 2), [2, 4), [4, 8)...; later rounds drop clusters that start
                    # beyond the best hit so far (nearest) or rays already hit (any)
                    order = np.lexsort((ptn, pr))
                    pr, pc, ptn = pr[order], pc[order], ptn[order]
                    newray = np.empty(len(pr), dtype=bool)
                    newray[0] = True
                    np.not_equal(pr[1:], pr[:-1], out=newray[1:])
                    first_idx = np.maximum.accumulate(np.where(newray, np.arange(len(pr)), 0))
                    rank = np.arange(len(pr)) - first_idx
                    lvl = np.zeros(len(pr), dtype=np.int64)
                    nz = rank > 0
                    lvl[nz] = np.floor(np.log2(rank[nz])).astype(np.int64) + 1
                    order = np.argsort(lvl, kind="stable")
                    pr, pc, ptn, lvl = pr[order], pc[order], ptn[order], lvl[order]
                    bounds = np.searchsorted(lvl, np.arange(int(lvl[-1]) + 2))
                    rounds = [(pr[a:b], pc[a:b], ptn[a:b])
                              for a, b in zip(bounds[:-1], bounds[1:]) if b > a]
                cstep = max(1, PAIR_BUDGET // CLUSTER)
                for rr, rc, rt in rounds:
                    if mode == "nearest":
                        keep = rt <= tcur[rr]
                        rr, rc = rr[keep], rc[keep]
                    elif mode == "any":
                        keep = ~hit_any[rr]
                        rr, rc = rr[keep], rc[keep]
                    for cs in range(0, len(rr), cstep):
                        r2 = rr[cs:cs + cstep]
                        c2 = rc[cs:cs + cstep]
                        if mode == "any" and cs:
                            keep = ~hit_any[r2]
                            r2, c2 = r2[keep], c2[keep]
                        if len(r2) == 0:
                            continue
                        k = blk.c_tris[c2].ravel()
                        r = np.repeat(r2, CLUSTER)
                        valid = k >= 0
                        if not valid.all():
                            k, r = k[valid], r[valid]
                        m, t, u, v = self._triangles(o, d, r, k, tmin, tcur)
                        if not m.any():
                            continue
                        r, k, t, u, v = r[m], k[m], t[m], u[m], v[m]
                        if mode == "any":
                            hit_any[r] = True
                        elif mode == "all":
                            out_r.append(r); out_t.append(t); out_k.append(k)
                            out_u.append(u); out_v.append(v)
                        else:
                            # nearest per ray in this batch (ties: lowest triangle id)
                            order = np.lexsort((k, t, r))
                            r, k, t, u, v = r[order], k[order], t[order], u[order], v[order]
                            first = np.empty(len(r), dtype=bool)
                            first[0] = True
                            np.not_equal(r[1:], r[:-1], out=first[1:])
                            r, k, t, u, v = r[first], k[first], t[first], u[first], v[first]
                            better = t < tcur[r]
                            r, k, t, u, v = r[better], k[better], t[better], u[better], v[better]
                            tcur[r] = t
                            best_tri[r] = k
                            best_u[r] = u
                            best_v[r] = v
            if mode == "any":
                alive = alive[~hit_any[alive]]
        if mode == "any":
            return hit_any
        if mode == "all":
            if out_r:
                return (np.concatenate(out_r), np.concatenate(out_t), np.concatenate(out_k),
                        np.concatenate(out_u), np.concatenate(out_v))
            z = np.zeros(0)
            zi = np.zeros(0, dtype=np.int64)
            return zi, z, zi, z, z
        t_out = np.where(best_tri >= 0, tcur, np.inf)
        return t_out, best_tri, best_u, best_v

"""The cluster hierarchy agrees with brute-force Möller–Trumbore over every triangle."""
from __future__ import annotations

import numpy as np
import pytest

from planefx.passes.frame import DrawItem, Mesh
from planefx.reference.accel import BRANCH, CLUSTER, Geometry, smoothing_groups
from refscenes import box_mesh, quad_mesh, sphere_mesh


def soup_item(rng, n, centre, spread, name):
    c = rng.uniform(-spread, spread, (n, 1, 3)) + centre
    pos = (c + rng.normal(0, 0.15 * spread, (n, 3, 3))).reshape(-1, 3)
    nrm = rng.normal(size=pos.shape)
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    return DrawItem(name=name, mesh=Mesh(f"soup:{name}:{n}", pos, nrm),
                    world_from_local=np.eye(4), color=np.ones(3))


def brute(geom, o, d, tmin, tmax, items):
    tri = np.nonzero(np.isin(geom.tri_item, items))[0]
    v0, e1, e2 = geom.v0[tri], geom.e1[tri], geom.e2[tri]
    p = np.cross(d[:, None, :], e2[None])
    det = np.einsum("tk,rtk->rt", e1, p)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / det
        s = o[:, None, :] - v0[None]
        u = np.einsum("rtk,rtk->rt", s, p) * inv
        q = np.cross(s, e1[None])
        v = np.einsum("rk,rtk->rt", d, q) * inv
        t = np.einsum("tk,rtk->rt", e2, q) * inv
        m = ((det != 0) & (u >= 0) & (v >= 0) & (u + v <= 1)
             & (t > tmin[:, None]) & (t < tmax[:, None]))
    return np.where(m, t, np.inf), tri


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_nearest_all_any_match_brute_force(seed):
    rng = np.random.default_rng(seed)
    # sizes not multiples of CLUSTER, one item deep enough for two box levels above clusters
    n_big = CLUSTER * BRANCH * BRANCH + 7
    items = [soup_item(rng, 1, [0, 0, 0], 1.0, "one"),
             soup_item(rng, 37, [2, 0, 0], 1.0, "small"),
             soup_item(rng, n_big, [0, 1, 1], 2.0, "big")]
    geom = Geometry(items, 10.0)
    assert len(geom.blocks[2].levels) >= 2
    nr = 400
    o = rng.uniform(-4, 4, (nr, 3))
    target = rng.uniform(-2, 2, (nr, 3))
    d = target - o
    d[:20, 1:] = 0.0  # axis-parallel rays (zero direction components)
    tmin = np.full(nr, 1e-9)
    tmax = rng.uniform(0.5, 3.0, nr)
    sel = [0, 1, 2]
    tb, tri = brute(geom, o, d, tmin, tmax, sel)
    t, k, u, v = geom.intersect(o, d, tmin, tmax, sel, "nearest")
    best = tb.min(axis=1)
    np.testing.assert_array_equal(np.isfinite(t), np.isfinite(best))
    np.testing.assert_allclose(t[np.isfinite(t)], best[np.isfinite(best)], rtol=1e-12)
    hitk = k >= 0
    np.testing.assert_allclose(tb[hitk, :][np.arange(hitk.sum()),
                                           np.searchsorted(tri, k[hitk])], t[hitk], rtol=1e-12)
    assert hitk.sum() > 50
    r, ta, ka, _, _ = geom.intersect(o, d, tmin, tmax, sel, "all")
    rb, cb = np.nonzero(np.isfinite(tb))
    assert sorted(zip(r.tolist(), ka.tolist())) == sorted(zip(rb.tolist(), tri[cb].tolist()))
    anyhit = geom.intersect(o, d, tmin, tmax, sel, "any")
    np.testing.assert_array_equal(anyhit, np.isfinite(best))
    # item subsets
    t1, k1, _, _ = geom.intersect(o, d, tmin, tmax, [1], "nearest")
    tb1, _ = brute(geom, o, d, tmin, tmax, [1])
    np.testing.assert_allclose(t1, tb1.min(axis=1), rtol=1e-12)
    assert set(geom.tri_item[k1[k1 >= 0]].tolist()) <= {1}


def test_smoothing_groups():
    for mesh, groups in ((quad_mesh(2, 2), 1), (box_mesh((1, 2, 3)), 6),
                         (sphere_mesh(1.0, 2), 1)):
        g = smoothing_groups(mesh.positions, mesh.normals)
        assert len(np.unique(g)) == groups

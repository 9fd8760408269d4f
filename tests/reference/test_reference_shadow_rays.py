"""reference.shadow_rays: culled counts equal a ray per (point, sample) through the hierarchy."""
from __future__ import annotations

import math

import numpy as np
import pytest

from planefx.passes import area_light
from planefx.passes.frame import DrawItem, Mesh
from planefx.passes.rules import light_casts_on
from planefx.reference import shadow_rays
from planefx.reference.accel import Geometry
from planefx.reference.shadow_rays import blocked_counts
from test_reference_accel import soup_item

EPS_REL = 1e-7  # the tracer's eps, times the scene size


def brute_counts(geom, points, samples, casters, eps):
    """One ray per (point, sample) against all casters (accel's "any", itself checked against
    brute-force Möller–Trumbore in test_reference_accel)."""
    count = np.zeros(len(points), dtype=np.int64)
    for s in samples:
        if s[3] == 0.0:
            sd = np.broadcast_to(s[:3] / np.linalg.norm(s[:3]), points.shape)
            t0, t1 = np.full(len(points), eps), np.full(len(points), np.inf)
        else:
            sd = s[:3] / s[3] - points
            ln = np.linalg.norm(sd, axis=1)
            t0, t1 = eps / ln, 1.0 - eps / ln
        count += geom.intersect(points, sd, t0, t1, casters, "any")
    return count


def tilted_plane(rng):
    n = rng.normal(size=3)
    n[1] = abs(n[1]) + 1.0
    n /= np.linalg.norm(n)
    return n, float(rng.uniform(-0.5, 0.5))


def plane_points(rng, n, d, count, spread=4.0):
    _, u, v = area_light.disc_basis(n)
    a = rng.uniform(-spread, spread, (count, 2))
    return -d * n + a[:, :1] * u + a[:, 1:] * v


@pytest.fixture(params=["projected", "rays"])
def path(request, monkeypatch):
    """Both ways of counting: triangles projected per sample, or every ray through the box
    hierarchy (chosen by the triangles per receiver point)."""
    monkeypatch.setattr(shadow_rays, "RAYS_OVER", 1e12 if request.param == "projected" else 0.0)
    return request.param


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("kind", ["point", "directional"])
def test_culled_counts_equal_one_ray_per_sample(seed, kind, path):
    rng = np.random.default_rng(seed)
    n, d = tilted_plane(rng)
    base = -d * n
    # casters: soups floating above the plane, one straddling it, one partly above a low
    # sample (its triangles reach the sample's height), one wholly behind the plane
    items = [soup_item(rng, 40, base + 1.0 * n, 0.8, "float"),
             soup_item(rng, 30, base + 0.05 * n, 0.6, "straddle"),
             soup_item(rng, 25, base + 2.6 * n + 0.7, 0.5, "tall"),
             soup_item(rng, 20, base - 1.5 * n, 0.5, "behind")]
    geom = Geometry(items, 10.0)
    casters = [0, 1, 2, 3]
    points = plane_points(rng, n, d, 1500)
    if kind == "point":
        centre = base + 3.0 * n + rng.normal(size=3) * 0.3
        samples = np.c_[area_light.sphere_points(centre, radius=0.8, count=48), np.ones(48)]
    else:
        ell = n + rng.normal(size=3) * 0.3
        samples = np.c_[area_light.disc_directions(ell, angle_rad=math.radians(8), count=48),
                        np.zeros(48)]
    samples = np.array([s for s in samples if light_casts_on((n, d), s, 10.0)[0]])
    eps = EPS_REL * 10.0
    got = blocked_counts(geom, points, (n, d), samples, casters, eps=eps)
    want = brute_counts(geom, points, samples, casters, eps)
    np.testing.assert_array_equal(got, want)
    assert 0 < (want > 0).sum() < len(points) and (want < len(samples)).any()
    if kind == "point":  # the fallback through the hierarchy was exercised
        hs = samples[:, :3] @ n + d
        top = (geom.v0[geom.tri_item == 2] @ n + d).max()
        assert (hs < top).any()


def test_axis_aligned_caster_edge_on_to_the_samples(path):
    """A box whose side faces contain sample points and directions (Möller–Trumbore's
    det = 0 case) and a light straight above an edge: counts still agree."""
    from refscenes import box_mesh
    box = DrawItem("box", box_mesh((1.0, 1.0, 1.0)), np.eye(4), np.ones(3))
    box.world_from_local[:3, 3] = [0.0, 1.0, 0.0]
    geom = Geometry([box], 5.0)
    n, d = np.array([0.0, 1.0, 0.0]), 0.0
    xs = np.linspace(-2.0, 2.0, 41)
    points = np.array([[x, 0.0, z] for x in xs for z in xs])
    samples = np.array([[0.5, 3.0, 0.0, 1.0], [0.5, 3.0, 0.5, 1.0], [0.0, 1.5, 0.0, 1.0],
                        [1.0, 1.0, 0.0, 0.0], [0.0, 1.0, 1.0, 0.0], [0.0, 1.0, 0.0, 0.0]])
    eps = EPS_REL * 5.0
    for s in samples:
        got = blocked_counts(geom, points, (n, d), s[None], [0], eps=eps)
        np.testing.assert_array_equal(got, brute_counts(geom, points, s[None], [0], eps))


def test_nothing_to_count():
    geom = Geometry([], 1.0)
    pts = np.zeros((3, 3))
    assert blocked_counts(geom, pts, (np.array([0, 1.0, 0]), 0.0), np.array([[0, 1, 0, 1.0]]),
                          [], eps=1e-7).tolist() == [0, 0, 0]
    empty = DrawItem("e", Mesh("empty", np.zeros((0, 3)), np.zeros((0, 3))), np.eye(4),
                     np.ones(3))
    geom = Geometry([empty], 1.0)
    assert blocked_counts(geom, pts, (np.array([0, 1.0, 0]), 0.0), np.array([[0, 1, 0, 1.0]]),
                          [0], eps=1e-7).tolist() == [0, 0, 0]

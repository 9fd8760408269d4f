"""Soft shadows from area lights (SPEC "Extensions", "Soft shadows"), checked by hand.

Every receiver pixel is compared with C = a_s·f·shadow.color + (1 − a_s·f)·C_lit, f = (samples
whose segment an axis-aligned box blocks) / k, the samples written out from SPEC's formulas and
the segments tested against the box by a slab test here, independently of the renderer.
"""
from __future__ import annotations

import math

import numpy as np

from planefx import reference
from planefx.passes import math3d
from planefx.passes.frame import Light
from refscenes import (box_mesh, frame, item, pixel_ray, quad_mesh, shade, top_camera)

T = math3d.translation
UP = np.array([0.0, 1.0, 0.0])
FLOOR = np.array([0.8, 0.8, 0.8])
A_S = 0.5  # default shadow alpha, colour black


def spec_sphere(centre, r, k):
    out = []
    for i in range(k):
        phi = i * math.pi * (3 - math.sqrt(5))
        z = 1 - (2 * i + 1) / k
        rho = math.sqrt(1 - z * z)
        out.append(np.asarray(centre) + r * np.array([rho * math.cos(phi), z,
                                                      rho * math.sin(phi)]))
    return np.array(out)


def spec_disc(xyz, theta, k):
    ell = np.asarray(xyz, float) / np.linalg.norm(xyz)
    e = np.array([1.0, 0, 0]) if abs(ell[0]) < 0.9 else np.array([0, 0, 1.0])
    u = np.cross(ell, e)
    u /= np.linalg.norm(u)
    v = np.cross(ell, u)
    out = []
    for i in range(k):
        phi = i * math.pi * (3 - math.sqrt(5))
        s = math.sqrt((i + 0.5) / k)
        d = ell + math.tan(theta) * (s * math.cos(phi) * u + s * math.sin(phi) * v)
        out.append(d / np.linalg.norm(d))
    return np.array(out)


def meets_box(p, q, lo, hi, directional):
    """(N, K) bool: does the open segment from p[n] (N, 3) to q[k] (K, 3) (directional: the
    ray p[n] + t·q[k], t > 0) meet the box [lo, hi]? (slab test)"""
    p, q = np.asarray(p, float)[:, None, :], np.asarray(q, float)[None, :, :]
    d = np.broadcast_to(q if directional else q - p, np.broadcast_shapes(p.shape, q.shape))
    t0 = np.zeros(d.shape[:2])
    t1 = np.full(d.shape[:2], np.inf if directional else 1.0)
    for a in range(3):
        with np.errstate(divide="ignore", invalid="ignore"):
            ta, tb = (lo[a] - p[..., a]) / d[..., a], (hi[a] - p[..., a]) / d[..., a]
        flat = d[..., a] == 0.0
        inside = (lo[a] < p[..., a]) & (p[..., a] < hi[a])
        t0 = np.where(flat, np.where(inside, t0, np.inf), np.maximum(t0, np.minimum(ta, tb)))
        t1 = np.where(flat, t1, np.minimum(t1, np.maximum(ta, tb)))
    return t0 < t1


def counts_of(points, targets, box, directional, scene_size, margin=1e-9):
    """(N,) samples that cast on the floor (points higher than 1e-6·scene size above it,
    directions with n·d > 1e-6) and whose segment from each point the box blocks; −1 where
    growing or shrinking the box by ``margin`` changes the answer (the point then lies on a
    penumbra boundary, up to the renderer's rounding)."""
    lo, hi = box
    cast = targets[:, 1] > (1e-6 if directional else 1e-6 * scene_size)
    grown = meets_box(points, targets[cast], lo - margin, hi + margin, directional).sum(axis=1)
    shrunk = meets_box(points, targets[cast], lo + margin, hi - margin, directional).sum(axis=1)
    return np.where(grown == shrunk, grown, -1)


def floor_hits(img, cam, floor_index=0):
    """Pixels (j, i) (N, 2) that see the floor directly, and their points on y = 0 (N, 3)."""
    px = np.argwhere(img.item == floor_index)
    pts = []
    for j, i in px:
        o, d = pixel_ray(cam, i, j)
        pts.append(o + (o[1] / -d[1]) * d)
    return px, np.array(pts)


def _scene(light, box_at=(0.0, 1.0, 0.0), box_size=(0.6, 0.6, 0.6)):
    cam = top_camera((96, 72), height=8.0, fov_deg=40.0)
    box = item("box", box_mesh(box_size), T(box_at), color=(0.2, 0.3, 0.9))
    f = frame(cam, [item("floor", quad_mesh(10, 10), color=FLOOR, receiver=True), box], [light])
    lo = np.asarray(box_at) - np.asarray(box_size) / 2
    return cam, f, (lo, lo + np.asarray(box_size))


def _check_every_floor_pixel(img, cam, f, light, targets, box, directional):
    px, pts = floor_hits(img, cam)
    c = counts_of(pts, targets, box, directional, f.scene_size)
    ok = c >= 0
    assert ok.mean() > 0.97
    lit = np.array([shade(FLOOR, UP, p, [light], f.ambient) for p in pts[ok]])
    fk = (c[ok] / len(targets))[:, None]
    np.testing.assert_allclose(img.rgb[px[ok, 0], px[ok, 1]], (1 - A_S * fk) * lit, rtol=0,
                               atol=1e-12)
    return c[ok]


def test_point_area_light_umbra_penumbra_and_outside():
    k = 64
    L = Light(np.array([-2.0, 4.0, 0.0, 1.0]), radius=1.0, samples=k)
    cam, f, box = _scene(L)
    img = reference.render(f)
    counts = _check_every_floor_pixel(img, cam, f, L, spec_sphere([-2.0, 4.0, 0.0], 1.0, k),
                                      box, False)
    # the umbra (f = 1), the lit floor (f = 0) and a penumbra with every count in between
    assert (counts == k).sum() > 20 and (counts == 0).sum() > 1000
    assert len(np.unique(counts[(counts > 0) & (counts < k)])) > 20


def test_directional_area_light_and_signature_tracks_the_count():
    k, theta = 32, math.radians(8.0)
    L = Light(np.array([1.0, 2.0, 0.5, 0.0]), angle_rad=theta, samples=k)
    cam, f, box = _scene(L)
    img = reference.render(f)
    counts = _check_every_floor_pixel(img, cam, f, L, spec_disc([1.0, 2.0, 0.5], theta, k),
                                      box, True)
    assert (counts == k).sum() > 5 and (counts == 0).sum() > 1000
    assert len(np.unique(counts[(counts > 0) & (counts < k)])) > 10
    # a directional light lights the floor evenly: there the colour is f's alone, and two
    # neighbouring floor pixels share their signature exactly when they share f
    fl = img.item == 0
    for a, b in (((slice(None), slice(1, None)), (slice(None), slice(None, -1))),
                 ((slice(1, None), slice(None)), (slice(None, -1), slice(None)))):
        both = fl[a] & fl[b]
        same_rgb = (img.rgb[a] == img.rgb[b]).all(axis=2)[both]
        same_sig = (img.signature[a] == img.signature[b])[both]
        np.testing.assert_array_equal(same_rgb, same_sig)
        assert (~same_rgb).sum() > 50
    edge = fl & ~img.interior_mask()
    assert edge.sum() > 50  # where f changes between neighbours


def test_samples_on_and_behind_the_receiver_plane_cast_nothing():
    # the light's centre lies on the floor: of k = 9 samples, 0-3 are above, 4 is on the plane
    # (z_4 = 1 - 9/9 = 0) and casts nothing, 5-8 are behind; a tall wall blocks 0-3 from x > -0.8
    k = 9
    L = Light(np.array([-3.0, 0.0, 0.0, 1.0]), radius=1.0, samples=k)
    cam, f, box = _scene(L, box_at=(-1.0, 1.0, 0.0), box_size=(0.4, 2.0, 4.0))
    img = reference.render(f)
    targets = spec_sphere([-3.0, 0.0, 0.0], 1.0, k)
    assert targets[4, 1] == 0.0 and (targets[:4, 1] > 0).all() and (targets[5:, 1] < 0).all()
    counts = _check_every_floor_pixel(img, cam, f, L, targets, box, False)
    assert counts.max() == 4 and (counts == 4).sum() > 500 and (counts == 0).sum() > 500
    lit = FLOOR * f.ambient  # n·l = 0: the centre is in the floor's plane
    px, pts = floor_hits(img, cam)
    behind_wall = (0.5 < pts[:, 0]) & (pts[:, 0] < 3) & (abs(pts[:, 2]) < 0.5)
    np.testing.assert_allclose(img.rgb[px[behind_wall, 0], px[behind_wall, 1]],
                               np.broadcast_to((1 - A_S * 4 / 9) * lit, (behind_wall.sum(), 3)),
                               atol=1e-15)
    # the same light without a radius lies on the plane: no shadow at all (SPEC §2)
    cam, f0, _ = _scene(Light(L.position), box_at=(-1.0, 1.0, 0.0), box_size=(0.4, 2.0, 4.0))
    hard = reference.render(f0)
    np.testing.assert_allclose(hard.rgb[hard.item == 0], np.broadcast_to(
        lit, hard.rgb[hard.item == 0].shape), atol=1e-15)


def test_soft_shadow_seen_in_a_mirror_is_the_real_scenes():
    k, theta = 24, math.radians(6.0)
    L = Light(np.array([1.0, 2.0, 0.5, 0.0]), angle_rad=theta, samples=k)
    _, f, box = _scene(L)
    cam = type(f.camera)(eye=np.array([0.5, 2.5, 2.5]), target=np.array([0.0, 0.8, -3.0]),
                         size_px=(96, 72))
    mirror = item("mirror", quad_mesh(10, 4), T([0, 2, -3]) @ math3d.rotation_x(math.pi / 2),
                  color=(0.7, 0.8, 0.9), alpha=0.3, mirror=True)
    f.camera = cam
    f.items.append(mirror)
    img = reference.render(f)
    targets = spec_disc([1.0, 2.0, 0.5], theta, k)
    c_m = shade(np.array([0.7, 0.8, 0.9]), np.array([0, 0, 1.0]), None, [L], f.ambient)
    lit = shade(FLOOR, UP, None, [L], f.ambient)
    lo, hi = box
    px = np.argwhere(img.item == 2)
    hits, pixels = [], []
    for j, i in px:
        o, d = pixel_ray(cam, i, j)
        m = o + ((-3.0 - o[2]) / d[2]) * d  # on the mirror plane z = -3
        r = d * np.array([1, 1, -1.0])
        if r[1] >= 0:
            continue
        x = m + (m[1] / -r[1]) * r  # the reflected ray meets y = 0 here
        if abs(x[0]) > 4.9 or abs(x[2]) > 4.9 or meets_box([m], [x], lo - 1e-6, hi + 1e-6,
                                                           False)[0, 0]:
            continue  # off the floor, or the box is in the way
        hits.append(x)
        pixels.append((j, i))
    c = counts_of(np.array(hits), targets, box, True, f.scene_size)
    ok = c >= 0
    pixels = np.array(pixels)[ok]
    want = 0.3 * c_m + 0.7 * (1 - A_S * c[ok, None] / k) * lit
    np.testing.assert_allclose(img.rgb[pixels[:, 0], pixels[:, 1]], want, atol=1e-12)
    assert len(pixels) > 200 and {0, k} <= set(c[ok]) and len(set(c[ok])) > 5


def time_shadow_project(repeats=3):
    """Seconds per reference render of projects/shadow.json, its lamp given radius 0.5 and k
    samples (k = 1: the project as it is, a hard light), at 160x90 and 320x180: the fastest of
    ``repeats`` renders, as a markdown table."""
    import dataclasses
    import time
    from pathlib import Path

    from planefx.editor.build import build_frame
    from planefx.editor.project import load_project

    path = Path(__file__).resolve().parents[2] / "projects" / "shadow.json"
    project = load_project(path)
    print("| size | k | seconds (best of %d) |\n|---|---:|---:|" % repeats)
    for size in ((160, 90), (320, 180)):
        f = build_frame(project, size)
        for k in (1, 16, 64, 1024):
            lamp = f.lights[0] if k == 1 else dataclasses.replace(f.lights[0], radius=0.5,
                                                                   samples=k)
            fk = dataclasses.replace(f, lights=[lamp])
            best = math.inf
            for _ in range(repeats):
                t0 = time.perf_counter()
                reference.render(fk)
                best = min(best, time.perf_counter() - t0)
            print(f"| {size[0]}x{size[1]} | {k} | {best:.2f} |", flush=True)


if __name__ == "__main__":
    time_shadow_project()

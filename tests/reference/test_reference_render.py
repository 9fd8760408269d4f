"""Analytic checks of the CPU reference renderer (SPEC "What an image means" §1–§4)."""
from __future__ import annotations

import math
import time

import numpy as np

from planefx import reference
from planefx.passes import math3d
from planefx.editor.files import save_png
from planefx.passes.builtin import ChainSettings
from refscenes import (at, box_mesh, dir_light, frame, item, pixel_of, point_light,
                       quad_mesh, shade, showcase_like, sphere_mesh, top_camera)

T = math3d.translation
W, H = 64, 48
BG = np.array([0.1, 0.1, 0.12])


def top_ray(cam, i, j):
    """The ray of pixel (i, j) of a :func:`top_camera`, derived by hand (right +X, up −Z)."""
    w, h = cam.size_px
    x = 2 * (i + 0.5) / w - 1
    y = 1 - 2 * (j + 0.5) / h
    th = math.tan(cam.fov_y_rad / 2)
    return cam.eye, np.array([x * th * w / h, -1.0, -y * th])


def floor_point(cam, p):
    """Where the ray of the pixel nearest p (top camera) meets the plane y = 0."""
    o, d = top_ray(cam, *pixel_of(cam, p))
    return o + (o[1] / -d[1]) * d


# ---------------------------------------------------------------------------- §1
def test_lit_quad_point_light_exact_formula():
    cam = top_camera((W, H))
    L = point_light([0.7, 2.0, -0.4], color=(1.0, 0.9, 0.8), intensity=0.9)
    col = (0.6, 0.5, 0.4)
    f = frame(cam, [item("q", quad_mesh(2, 2), color=col)], [L], ambient=0.15)
    img = reference.render(f)
    assert img.rgb.shape == (H, W, 3) and img.rgb.dtype == np.float64
    assert img.signature.shape == (H, W) and img.signature.dtype == np.int64
    checked = 0
    for j in range(H):
        for i in range(W):
            o, d = top_ray(cam, i, j)
            p = o + (o[1] / -d[1]) * d
            inside = abs(p[0]) < 1 and abs(p[2]) < 1
            if not inside:
                if abs(p[0]) > 1.01 or abs(p[2]) > 1.01:
                    np.testing.assert_allclose(img.rgb[j, i], BG, atol=0)
                continue
            expect = shade(col, np.array([0, 1.0, 0]), p, [L], 0.15)
            np.testing.assert_allclose(img.rgb[j, i], expect, rtol=0, atol=1e-12)
            checked += 1
    assert checked > 500


def test_directional_light_is_uniform_point_light_is_not():
    cam = top_camera((W, H))
    col = (0.9, 0.7, 0.5)
    Ld = dir_light([1.0, 2.0, 0.5], intensity=0.7)
    img = reference.render(frame(cam, [item("q", quad_mesh(2, 2), color=col)], [Ld]))
    inside = img.item == 0
    expect = shade(col, np.array([0, 1.0, 0]), None, [Ld], 0.2)
    np.testing.assert_allclose(img.rgb[inside], np.broadcast_to(expect, img.rgb[inside].shape),
                               atol=1e-15)
    Lp = point_light([1.0, 2.0, 0.5], intensity=0.7)
    img2 = reference.render(frame(cam, [item("q", quad_mesh(2, 2), color=col)], [Lp]))
    vals = img2.rgb[img2.item == 0]
    assert np.ptp(vals[:, 0]) > 0.05  # varies across the quad


def test_back_face_uses_negated_normal():
    # camera below the quad, looking up at its back side
    cam = top_camera((W, H))
    cam_below = type(cam)(eye=np.array([0.0, -5.0, 0.0]), target=np.zeros(3),
                          up=np.array([0.0, 0.0, -1.0]), fov_y_rad=cam.fov_y_rad,
                          size_px=(W, H))
    col = (0.5, 0.6, 0.7)
    L_below = dir_light([0.0, -1.0, 0.0])
    L_above = dir_light([0.0, 1.0, 0.0])
    q = [item("q", quad_mesh(2, 2), color=col)]
    lit = reference.render(frame(cam_below, q, [L_below]))
    dark = reference.render(frame(cam_below, q, [L_above]))
    c = (lit.item == 0)
    assert c.sum() > 500
    np.testing.assert_allclose(lit.rgb[c], np.broadcast_to(np.clip(np.array(col) * 1.2, 0, 1),
                                                           lit.rgb[c].shape), atol=1e-15)
    np.testing.assert_allclose(dark.rgb[c], np.broadcast_to(np.array(col) * 0.2,
                                                            dark.rgb[c].shape), atol=1e-15)
    # front and back views differ in signature (facing is part of it)
    front = reference.render(frame(cam, q, [L_below]))
    assert front.signature[H // 2, W // 2] != lit.signature[H // 2, W // 2]


def test_near_and_far_clip_primary_hits():
    cam = top_camera((W, H), height=5.0, near=0.1, far=100.0)
    q = [item("q", quad_mesh(2, 2), color=(1, 0, 0))]
    assert (reference.render(frame(cam, q)).item == 0).any()
    # quad at view depth 5: beyond far=4, and nearer than near=6 → not seen
    for near, far in ((0.1, 4.0), (6.0, 100.0)):
        c = top_camera((W, H), height=5.0, near=near, far=far)
        img = reference.render(frame(c, q))
        assert (img.item == -1).all()
        np.testing.assert_allclose(img.rgb, np.broadcast_to(BG, img.rgb.shape))


# ---------------------------------------------------------------------------- §2
def _shadow_scene(light, caster_y=1.0, passes=None, extra=(), floor_kw=None):
    cam = top_camera((96, 72), height=8.0, fov_deg=40.0)
    floor = item("floor", quad_mesh(10, 10), color=(0.8, 0.8, 0.8), receiver=True,
                 **(floor_kw or {}))
    caster = item("box", box_mesh((0.6, 0.6, 0.6)), T([0, caster_y, 0]), color=(0.2, 0.3, 0.9))
    return cam, frame(cam, [floor, caster, *extra], [light], passes=passes)


def test_shadow_on_receiver_exact():
    L = dir_light([1.0, 1.0, 0.0])
    cam, f = _shadow_scene(L)
    img = reference.render(f)
    lit = shade((0.8, 0.8, 0.8), np.array([0, 1.0, 0]), None, [L], 0.2)
    a_s, sc = f.passes.shadow.alpha, np.asarray(f.passes.shadow.color)
    # the box at height 1 casts its shadow 1 unit towards -x
    np.testing.assert_allclose(at(img, cam, [-1.0, 0, 0]), a_s * sc + (1 - a_s) * lit,
                               atol=1e-15)
    np.testing.assert_allclose(at(img, cam, [2.5, 0, 1.5]), lit, atol=1e-15)
    # shadow boundary is a signature edge; the shadowed/unshadowed floor differ in signature
    i0, j0 = pixel_of(cam, [-1.0, 0, 0])
    i1, j1 = pixel_of(cam, [2.5, 0, 1.5])
    assert img.signature[j0, i0] != img.signature[j1, i1]
    # shadows off: nothing
    ps = ChainSettings()
    ps.shadow.enabled = False
    _, f2 = _shadow_scene(L, passes=ps)
    np.testing.assert_allclose(at(reference.render(f2), cam, [-1.0, 0, 0]), lit, atol=1e-15)


def test_shadow_color_alpha_and_overlap_once_per_light():
    L = dir_light([1.0, 1.0, 0.0])
    ps = ChainSettings()
    ps.shadow.color = np.array([0.2, 0.0, 0.1])
    ps.shadow.alpha = 0.7
    # a second caster right above the first: overlapping shadows still darken once
    extra = [item("box2", box_mesh((0.6, 0.6, 0.6)), T([0.5, 1.5, 0]), color=(1, 1, 1))]
    cam, f = _shadow_scene(L, passes=ps, extra=extra)
    img = reference.render(f)
    lit = shade((0.8, 0.8, 0.8), np.array([0, 1.0, 0]), None, [L], 0.2)
    np.testing.assert_allclose(at(img, cam, [-1.0, 0, 0]),
                               0.7 * ps.shadow.color + 0.3 * lit, atol=1e-15)


def test_two_lights_shadow_per_light_in_file_order():
    L1 = dir_light([1.0, 1.0, 0.0], intensity=0.5)
    L2 = dir_light([-1.0, 1.0, 0.0], intensity=0.5)
    cam, f = _shadow_scene(L1)
    f.lights = [L1, L2]
    img = reference.render(f)
    lit = shade((0.8, 0.8, 0.8), np.array([0, 1.0, 0]), None, [L1, L2], 0.2)
    s = 0.5 * np.zeros(3) + 0.5 * lit
    np.testing.assert_allclose(at(img, cam, [-1.0, 0, 0]), s, atol=1e-15)
    np.testing.assert_allclose(at(img, cam, [1.0, 0, 0]), s, atol=1e-15)


def test_point_light_shadow_and_nothing_beyond_the_light():
    # point light between the floor and a caster high above: the caster is beyond the light
    L = point_light([0.0, 2.0, 0.0])
    cam, f = _shadow_scene(L, caster_y=4.0)
    img = reference.render(f)
    p = floor_point(cam, [1.5, 0.0, 0.5])
    n = np.array([0, 1.0, 0])
    np.testing.assert_allclose(at(img, cam, p), shade((0.8,) * 3, n, p, [L], 0.2), atol=1e-15)
    # caster between the light and the floor: shadow right below it
    L = point_light([2.0, 4.0, 0.0])
    cam, f = _shadow_scene(L, caster_y=1.0)
    img = reference.render(f)
    p = floor_point(cam, [-0.9, 0.0, 0.0])  # the box's shadow spans x in [-1.41, -0.06]
    np.testing.assert_allclose(at(img, cam, p), 0.5 * shade((0.8,) * 3, n, p, [L], 0.2),
                               atol=1e-15)


def test_no_shadow_when_light_behind_receiver():
    L = point_light([0.0, -4.0, 0.0])
    cam, f = _shadow_scene(L, caster_y=-2.0)  # caster below the floor, between floor and light
    img = reference.render(f)
    fl = img.item == 0
    np.testing.assert_allclose(img.rgb[fl], np.broadcast_to(np.full(3, 0.8 * 0.2),
                                                            img.rgb[fl].shape), atol=1e-15)
    ok, why = reference.light_casts_on(f.items[0].plane, L, f.scene_size)
    assert not ok and why == reference.REASON_BEHIND


def test_no_shadow_from_geometry_behind_receiver_plane():
    L = point_light([0.0, 4.0, 0.0])
    cam, f = _shadow_scene(L, caster_y=-1.0)
    img = reference.render(f)
    assert len(np.unique(img.signature)) == 1  # the floor fills the view: no shadow region
    assert (img.item != 1).all()


def test_light_on_receiver_plane_casts_nothing_and_does_not_crash():
    L = point_light([0.5, 1e-9, 0.0])
    cam, f = _shadow_scene(L, caster_y=0.2)  # the box stands in the plane of the light
    ok, why = reference.light_casts_on(f.items[0].plane, L, f.scene_size)
    assert not ok and why == reference.REASON_ON_PLANE
    img = reference.render(f)
    assert np.isfinite(img.rgb).all()
    p = floor_point(cam, [-2.0, 0.0, 0.0])  # the box would shadow here if the light cast
    np.testing.assert_allclose(at(img, cam, p), shade((0.8,) * 3, np.array([0, 1.0, 0]), p,
                                                      [L], 0.2), atol=1e-12)
    # directional light parallel to the plane
    ok, why = reference.light_casts_on(f.items[0].plane, dir_light([1.0, 0.0, 0.0]), 1.0)
    assert not ok and why == reference.REASON_PARALLEL
    ok, why = reference.light_casts_on(f.items[0].plane, dir_light([1.0, 0.5, 0.0]), 1.0)
    assert ok and why == ""


# ---------------------------------------------------------------------------- §3
def _mirror_scene(eye_z=5.0, far=100.0, passes=None, mirror_alpha=0.3):
    from planefx.passes.frame import Camera
    cam = Camera(eye=np.array([0.0, 0.0, eye_z]), target=np.zeros(3), fov_y_rad=math.radians(30),
                 near=0.1, far=far, size_px=(W, H))
    mirror = item("mirror", quad_mesh(4, 4), math3d.rotation_x(math.radians(90)),
                  color=(0.7, 0.8, 0.9), alpha=mirror_alpha, mirror=True)
    # a wall behind the camera, facing the mirror (normal -Z)
    wall = item("wall", quad_mesh(20, 20), T([0, 0, 10]) @ math3d.rotation_x(math.radians(-90)),
                color=(0.9, 0.2, 0.1))
    return cam, frame(cam, [mirror, wall], [], ambient=1.0, passes=passes)


def test_mirror_shows_reflection_mixed_by_alpha():
    cam, f = _mirror_scene()
    assert np.allclose(f.items[0].plane.normal, [0, 0, 1])
    img = reference.render(f)
    c = img.rgb[H // 2, W // 2]
    np.testing.assert_allclose(c, 0.3 * np.array([0.7, 0.8, 0.9]) + 0.7 * np.array([0.9, 0.2, 0.1]),
                               atol=1e-15)
    assert img.interior_mask()[H // 2, W // 2]
    # the reflected point's view depth is 5 + 10 = 15: beyond far=12 → background reflected
    cam, f = _mirror_scene(far=12.0)
    c = reference.render(f).rgb[H // 2, W // 2]
    np.testing.assert_allclose(c, 0.3 * np.array([0.7, 0.8, 0.9]) + 0.7 * BG, atol=1e-15)


def test_reflected_silhouette_is_a_signature_edge():
    cam, f = _mirror_scene()
    w = f.items[1]
    f.items[1] = item("wall", quad_mesh(0.6, 0.6), w.world_from_local, color=w.color)
    img = reference.render(f)
    mirror = img.item == 0
    assert mirror.all()  # the mirror fills the view; the small quad shows only in it
    inner = img.interior_mask()
    c = img.rgb[H // 2, W // 2]
    np.testing.assert_allclose(c, 0.3 * np.array([0.7, 0.8, 0.9]) + 0.7 * np.array([0.9, 0.2, 0.1]),
                               atol=1e-15)
    np.testing.assert_allclose(img.rgb[2, 2], 0.3 * np.array([0.7, 0.8, 0.9]) + 0.7 * BG,
                               atol=1e-15)
    assert inner[H // 2, W // 2] and inner[2, 2]
    assert img.signature[H // 2, W // 2] != img.signature[2, 2]
    assert (~inner).sum() > 8  # the reflected quad's outline


def test_mirror_from_behind_and_disabled_show_own_color():
    cam, f = _mirror_scene(eye_z=-5.0)
    img = reference.render(f)
    np.testing.assert_allclose(img.rgb[H // 2, W // 2], [0.7, 0.8, 0.9], atol=1e-15)
    ok, why = reference.mirror_faces_eye(f.items[0].plane, cam.eye, f.scene_size)
    assert not ok and why == reference.REASON_MIRROR_BEHIND
    ps = ChainSettings()
    ps.reflection.enabled = False
    cam, f = _mirror_scene(passes=ps)
    np.testing.assert_allclose(reference.render(f).rgb[H // 2, W // 2], [0.7, 0.8, 0.9],
                               atol=1e-15)


def test_mirror_reflects_transparency_and_other_mirror_shows_its_color():
    cam, f = _mirror_scene()
    glass = item("glass", quad_mesh(20, 20), T([0, 0, 7]) @ math3d.rotation_x(math.radians(-90)),
                 color=(0.0, 1.0, 0.0), alpha=0.25)
    f.items.append(glass)
    # glass at z=7 is between mirror and wall; from the eye at z=5 it is behind the camera
    img = reference.render(f)
    cr = 0.25 * np.array([0.0, 1.0, 0.0]) + 0.75 * np.array([0.9, 0.2, 0.1])
    np.testing.assert_allclose(img.rgb[H // 2, W // 2],
                               0.3 * np.array([0.7, 0.8, 0.9]) + 0.7 * cr, atol=1e-15)
    # the wall is a mirror too: seen in the mirror, it shows its own shaded color (one bounce)
    cam, f = _mirror_scene()
    w = f.items[1]
    f.items[1] = item("wall", w.mesh, w.world_from_local, color=w.color, alpha=0.5, mirror=True)
    img = reference.render(f)
    np.testing.assert_allclose(img.rgb[H // 2, W // 2],
                               0.3 * np.array([0.7, 0.8, 0.9]) + 0.7 * np.array([0.9, 0.2, 0.1]),
                               atol=1e-15)


def test_polished_floor_mirror_then_shadow_on_top():
    L = dir_light([1.0, 1.0, 0.0])
    cam, f = _shadow_scene(L, floor_kw=dict(mirror=True, alpha=0.6))
    img = reference.render(f)
    lit = shade((0.8, 0.8, 0.8), np.array([0, 1.0, 0]), None, [L], 0.2)
    mixed = 0.6 * lit + 0.4 * BG  # reflected ray from (-1, 0, 0) goes up into the background
    np.testing.assert_allclose(at(img, cam, [-1.0, 0, 0]), 0.5 * mixed, atol=1e-15)
    np.testing.assert_allclose(at(img, cam, [3.0, 0, 2.0]), mixed, atol=1e-15)


# ---------------------------------------------------------------------------- §4
def _layers(a1, a2, z1=1.0, z2=0.5, passes=None):
    cam = top_camera((W, H))
    floor = item("floor", quad_mesh(6, 6), color=(0.2, 0.9, 0.3))
    t1 = item("t1", quad_mesh(3, 3), T([0, z1, 0]), color=(1.0, 0.0, 0.0), alpha=a1)
    t2 = item("t2", quad_mesh(3, 3), T([0, z2, 0]), color=(0.0, 0.0, 1.0), alpha=a2)
    return frame(cam, [floor, t1, t2], [], ambient=1.0, passes=passes)


def test_transparency_two_layers_back_to_front():
    floor, c1, c2 = np.array([0.2, 0.9, 0.3]), np.array([1.0, 0, 0]), np.array([0, 0, 1.0])
    img = reference.render(_layers(0.4, 0.7))
    expect = 0.4 * c1 + 0.6 * (0.7 * c2 + 0.3 * floor)  # t1 is nearer the camera
    np.testing.assert_allclose(img.rgb[H // 2, W // 2], expect, atol=1e-15)
    img = reference.render(_layers(0.4, 0.7, z1=0.5, z2=1.0))
    expect = 0.7 * c2 + 0.3 * (0.4 * c1 + 0.6 * floor)
    np.testing.assert_allclose(img.rgb[H // 2, W // 2], expect, atol=1e-15)
    # alpha 0 contributes nothing; the transparent pass off draws no transparent item
    img = reference.render(_layers(0.0, 0.7))
    np.testing.assert_allclose(img.rgb[H // 2, W // 2], 0.7 * c2 + 0.3 * floor, atol=1e-15)
    ps = ChainSettings()
    ps.transparent.enabled = False
    img = reference.render(_layers(0.4, 0.7, passes=ps))
    np.testing.assert_allclose(img.rgb[H // 2, W // 2], floor, atol=1e-15)


def test_transparent_closed_object_both_faces():
    cam = top_camera((W, H))
    floor = item("floor", quad_mesh(6, 6), color=(0.2, 0.9, 0.3))
    col = np.array([0.9, 0.8, 0.1])
    L = dir_light([0.0, 1.0, 0.0], intensity=0.5)
    box = item("glass", box_mesh((1, 1, 1)), T([0, 1, 0]), color=col, alpha=0.5)
    img = reference.render(frame(cam, [floor, box], [L], ambient=0.2))
    front = np.clip(col * 0.7, 0, 1)  # top face, normal +Y towards the light
    # bottom face seen from inside: back-facing, so its normal -Y is negated to +Y: lit too
    back = np.clip(col * 0.7, 0, 1)
    fl = np.clip(np.array([0.2, 0.9, 0.3]) * 0.7, 0, 1)
    expect = 0.5 * front + 0.5 * (0.5 * back + 0.5 * fl)
    np.testing.assert_allclose(img.rgb[H // 2, W // 2], expect, atol=1e-15)


# ---------------------------------------------------------------------------- signature, io
def test_signature_changes_at_silhouette():
    cam = top_camera((W, H))
    img = reference.render(frame(cam, [item("ball", sphere_mesh(1.0, 3), color=(1, 1, 1))],
                                 [dir_light([0, 1, 0])]))
    inner = img.interior_mask()
    ball = img.item == 0
    assert inner[H // 2, W // 2] and inner[0, 0]
    assert img.signature[H // 2, W // 2] != img.signature[0, 0]
    # every pixel next to the silhouette is an edge pixel
    edge = ball & ~np.roll(ball, 1, axis=1)
    assert edge.any() and not inner[edge].any()
    # a smooth sphere has no inner edges; a box's faces are separate smoothing groups
    assert inner[ball].mean() > 0.85


def test_box_face_creases_are_signature_edges():
    from planefx.passes.frame import Camera
    cam = Camera(eye=np.array([3.0, 2.5, 3.5]), target=np.zeros(3), size_px=(W, H))
    img = reference.render(frame(cam, [item("box", box_mesh((1, 1, 1)))], [dir_light([1, 2, 3])]))
    box = img.signature[img.item == 0]
    assert len(np.unique(box)) == 3  # three visible faces


def test_to_uint8_rounding_and_png_roundtrip(tmp_path):
    from PIL import Image
    rgb = np.array([[[0.0, 0.5, 1.0], [1 / 510, 0.999, 0.25]]])
    img = reference.RefImage(rgb=rgb, signature=np.zeros((1, 2), np.int64))
    u8 = img.to_uint8()
    assert u8.dtype == np.uint8 and u8.tolist() == [[[0, 128, 255], [1, 255, 64]]]
    f = frame(top_camera((W, H)), [item("q", quad_mesh(2, 2))], [dir_light([0, 1, 0])])
    out = tmp_path / "ref.png"
    r = reference.render(f)
    save_png(r.to_uint8(), out)
    back = np.asarray(Image.open(out))
    assert back.shape == (H, W, 3) and back.dtype == np.uint8
    assert (back == r.to_uint8()).all()


def test_empty_scene_is_background():
    img = reference.render(frame(top_camera((16, 12)), [], [point_light([0, 1, 0])]))
    np.testing.assert_allclose(img.rgb, np.broadcast_to(BG, (12, 16, 3)))
    assert len(np.unique(img.signature)) == 1


def test_performance_smoke_1000_triangles():
    f = showcase_like((160, 120), sphere_subdiv=2)
    n = sum(it.mesh.triangle_count for it in f.items)
    assert 1000 <= n <= 1500
    t0 = time.perf_counter()
    img = reference.render(f)
    dt = time.perf_counter() - t0
    assert dt < 10.0, dt
    assert np.isfinite(img.rgb).all() and (img.rgb >= 0).all() and (img.rgb <= 1).all()
    # every object appears
    assert set(np.unique(img.item)) >= {0, 2, 3, 4, 5}


def test_coplanar_transparent_layer_is_marked_ambiguous():
    cam = top_camera((W, H))
    floor = item("floor", quad_mesh(6, 6), color=(0.2, 0.9, 0.3))
    decal = item("decal", quad_mesh(1, 1), color=(1, 0, 0), alpha=0.5)  # in the floor's plane
    img = reference.render(frame(cam, [floor, decal], [], ambient=1.0))
    i, j = pixel_of(cam, [0, 0, 0])
    assert not img.interior_mask()[j - 2:j + 3, i - 2:i + 3].any()
    # lifted slightly above the depth tolerance it is an ordinary layer again
    lifted = item("decal", quad_mesh(1, 1), T([0, 1e-3, 0]), color=(1, 0, 0), alpha=0.5)
    img = reference.render(frame(cam, [floor, lifted], [], ambient=1.0))
    assert img.interior_mask()[j, i]
    np.testing.assert_allclose(img.rgb[j, i], 0.5 * np.array([1, 0, 0]) + 0.5 * np.array(
        [0.2, 0.9, 0.3]), atol=1e-15)

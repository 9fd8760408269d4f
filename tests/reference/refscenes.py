"""Hand-made Frames for the reference renderer's tests (no project loader involved)."""
from __future__ import annotations

import math

import numpy as np
import trimesh

from planefx.passes import math3d
from planefx.passes.builtin import ChainSettings
from planefx.passes.frame import Camera, DrawItem, Frame, Light, Mesh, Plane


def quad_mesh(sx=1.0, sz=1.0, key=None) -> Mesh:
    """The `plane` primitive: x in [-sx/2, sx/2], z in [-sz/2, sz/2], y = 0, CCW from +Y."""
    hx, hz = sx / 2, sz / 2
    a, b, c, d = [-hx, 0, hz], [hx, 0, hz], [hx, 0, -hz], [-hx, 0, -hz]
    pos = np.array([a, b, c, a, c, d], dtype=np.float64)
    nrm = np.tile([0.0, 1.0, 0.0], (6, 1))
    return Mesh(key or f"quad:{sx}:{sz}", pos, nrm)


def box_mesh(extents=(1, 1, 1)) -> Mesh:
    m = trimesh.creation.box(extents=extents)
    pos = m.vertices[m.faces].reshape(-1, 3).astype(np.float64)
    nrm = np.repeat(m.face_normals, 3, axis=0).astype(np.float64)
    return Mesh(f"box:{tuple(extents)}", pos, nrm)


def sphere_mesh(radius=1.0, subdivisions=3) -> Mesh:
    m = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
    pos = m.vertices[m.faces].reshape(-1, 3).astype(np.float64)
    nrm = pos / np.linalg.norm(pos, axis=1, keepdims=True)
    return Mesh(f"sphere:{radius}:{subdivisions}", pos, nrm)


def item(name, mesh, model=None, color=(0.8, 0.8, 0.8), alpha=1.0, mirror=False,
         receiver=False, casts_shadow=None) -> DrawItem:
    model = np.eye(4) if model is None else np.asarray(model, dtype=np.float64)
    plane = None
    if mirror or receiver:
        # plane primitive: local +Y through the local origin
        n, d = math3d.transform_plane(model, np.array([0.0, 1.0, 0.0]), 0.0)
        plane = Plane(n, d)
    if casts_shadow is None:
        casts_shadow = not (mirror or receiver)
    return DrawItem(name=name, mesh=mesh, world_from_local=model,
                    color=np.asarray(color, dtype=np.float64), alpha=alpha, mirror=mirror,
                    receiver=receiver, casts_shadow=casts_shadow, plane=plane)


def shade(color, n, p, lights, ambient):
    """SPEC §1 written out for one point."""
    acc = np.full(3, ambient, dtype=np.float64)
    for L in lights:
        pos = L.position
        l = pos[:3] if pos[3] == 0 else pos[:3] - p
        l = l / np.linalg.norm(l)
        acc = acc + L.intensity * L.color * max(0.0, float(np.dot(n, l)))
    return np.clip(np.asarray(color) * acc, 0.0, 1.0)


def pixel_of(cam, p):
    """(i, j) of the pixel whose centre is nearest the projection of world point p."""
    clip = cam.clip_from_view @ cam.view_from_world @ np.array([*p, 1.0])
    ndc = clip[:3] / clip[3]
    w, h = cam.size_px
    return int(round((ndc[0] + 1) / 2 * w - 0.5)), int(round((1 - ndc[1]) / 2 * h - 0.5))


def at(img, cam, p):
    i, j = pixel_of(cam, p)
    assert img.interior_mask()[j, i], "test point lies on an edge"
    return img.rgb[j, i]


def pixel_ray(cam, i, j):
    """``(eye, direction)`` of the ray through the centre of pixel (i, j) (i from the left, j
    from the top), from the camera's look-at basis (SPEC: NDC x = 2(i + ½)/W − 1,
    y = 1 − 2(j + ½)/H); the direction has unit length along the view axis."""
    w, h = cam.size_px
    f = (cam.target - cam.eye) / np.linalg.norm(cam.target - cam.eye)
    s = np.cross(f, cam.up)
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    th = math.tan(cam.fov_y_rad / 2)
    x, y = 2 * (i + 0.5) / w - 1, 1 - 2 * (j + 0.5) / h
    return cam.eye, f + x * th * w / h * s + y * th * u


def top_camera(size=(64, 48), height=5.0, fov_deg=30.0, near=0.1, far=100.0) -> Camera:
    """Looking straight down -Y at the origin (up = -Z so +X is right, -Z is the image top)."""
    return Camera(eye=np.array([0.0, height, 0.0]), target=np.zeros(3),
                  up=np.array([0.0, 0.0, -1.0]), fov_y_rad=math.radians(fov_deg),
                  near=near, far=far, size_px=tuple(size))


def frame(camera, items, lights=(), background=(0.1, 0.1, 0.12), ambient=0.2,
          passes=None) -> Frame:
    return Frame(camera=camera, items=list(items), lights=list(lights),
                 background=np.asarray(background, dtype=np.float64), ambient=ambient,
                 passes=passes or ChainSettings())


def point_light(xyz, color=(1, 1, 1), intensity=1.0) -> Light:
    return Light(position=np.array([*xyz, 1.0]), color=np.asarray(color, np.float64),
                 intensity=intensity)


def dir_light(xyz, color=(1, 1, 1), intensity=1.0) -> Light:
    return Light(position=np.array([*xyz, 0.0]), color=np.asarray(color, np.float64),
                 intensity=intensity)


def showcase_like(size=(320, 240), sphere_subdiv=3) -> Frame:
    """A scene like the SPEC's example: floor receiver, mirror, glass cylinder, sphere, box,
    torus — about 1,100 triangles at subdivisions 2, ~3,000 at 3."""
    cyl = trimesh.creation.cylinder(radius=0.5, height=2.0, sections=48)
    cyl.apply_transform(trimesh.transformations.rotation_matrix(-math.pi / 2, [1, 0, 0]))
    cpos = cyl.vertices[cyl.faces].reshape(-1, 3)
    side = np.abs(np.repeat(cyl.face_normals[:, 1], 3)) < 0.5
    cn = np.repeat(cyl.face_normals, 3, axis=0).copy()
    radial = cpos * np.array([1.0, 0.0, 1.0])
    cn[side] = radial[side] / np.linalg.norm(radial[side], axis=1, keepdims=True)
    cyl_mesh = Mesh("cyl", cpos.astype(np.float64), cn.astype(np.float64))
    tor = trimesh.creation.torus(major_radius=0.7, minor_radius=0.25, major_sections=32,
                                 minor_sections=12)
    tor.apply_transform(trimesh.transformations.rotation_matrix(-math.pi / 2, [1, 0, 0]))
    tpos = tor.vertices[tor.faces].reshape(-1, 3)
    ring = tpos * np.array([1.0, 0.0, 1.0])
    ring = 0.7 * ring / np.linalg.norm(ring, axis=1, keepdims=True)
    tn = tpos - ring
    tor_mesh = Mesh("torus", tpos.astype(np.float64),
                    (tn / np.linalg.norm(tn, axis=1, keepdims=True)).astype(np.float64))
    T = math3d.translation
    items = [
        item("floor", quad_mesh(10, 10), color=(0.8, 0.8, 0.8), receiver=True),
        item("glass", cyl_mesh, T([0, 1, 0]), color=(0.2, 0.4, 1.0), alpha=0.4),
        item("mirror", quad_mesh(4, 3), T([0, 1.5, -3]) @ math3d.rotation_x(math.radians(90)),
             color=(0.7, 0.8, 0.9), alpha=0.3, mirror=True),
        item("ball", sphere_mesh(0.6, sphere_subdiv), T([2, 0.6, 0.5]), color=(0.9, 0.3, 0.2)),
        item("crate", box_mesh((1, 1, 1)), T([-2, 0.5, 0.8]) @ math3d.rotation_y(0.5),
             color=(0.3, 0.8, 0.3)),
        item("ring", tor_mesh, T([0.5, 0.25, 2.0]), color=(0.9, 0.8, 0.2)),
        item("pane", quad_mesh(1.5, 1.5), T([-1.2, 1.0, -1.0]) @ math3d.rotation_x(1.2),
             color=(0.9, 0.2, 0.9), alpha=0.5),
    ]
    cam = Camera(eye=np.array([6.0, 4.0, 8.0]), target=np.array([0.0, 0.5, 0.0]),
                 size_px=tuple(size))
    lights = [point_light([4, 8, 3]), dir_light([-1, 2, 1], color=(0.3, 0.3, 0.4))]
    return frame(cam, items, lights, ambient=0.2)


def facing_mirrors(size=(192, 108), *, gap=4.0, eye=(0.0, 0.0, 2.0), target=(0.0, 0.0, 0.0),
                   fov_deg=40.0, sizes=(40.0, 40.0), colors=((0.2, 0.3, 0.9), (0.9, 0.6, 0.1)),
                   alphas=(0.3, 0.4), ball=(1.0, 0.0, 3.0), ball_radius=0.3,
                   ball_color=(0.9, 0.2, 0.2), far=100.0, bounces=1, floor=False, lights=(),
                   ambient=1.0, b_faces_a=True) -> Frame:
    """Two parallel square mirrors (side ``sizes``): "A" in the plane z = 0 facing +Z and "B"
    in z = ``gap`` facing −Z (``b_faces_a`` False: facing +Z too, so rays from A meet its
    back); a ball at ``ball`` (None: no ball), the camera at ``eye`` looking at ``target``.
    With ``floor``, a receiver at y = −1 between the mirrors (short of both planes)."""
    rx = math3d.rotation_x
    a = item("A", quad_mesh(sizes[0], sizes[0]), rx(math.radians(90)), color=colors[0],
             alpha=alphas[0], mirror=True)
    b_rot = rx(math.radians(-90 if b_faces_a else 90))
    b = item("B", quad_mesh(sizes[1], sizes[1]), math3d.translation([0, 0, gap]) @ b_rot,
             color=colors[1], alpha=alphas[1], mirror=True)
    items = [a, b]
    if ball is not None:
        items.append(item("ball", sphere_mesh(ball_radius, 3), math3d.translation(ball),
                          color=ball_color))
    if floor:
        items.append(item("floor", quad_mesh(6, gap * 0.9), math3d.translation([0, -1, gap / 2]),
                          color=(0.8, 0.8, 0.8), receiver=True))
    cam = Camera(eye=np.asarray(eye, np.float64), target=np.asarray(target, np.float64),
                 fov_y_rad=math.radians(fov_deg), near=0.1, far=far, size_px=tuple(size))
    ps = ChainSettings()
    ps.reflection.bounces = bounces
    return frame(cam, items, lights, ambient=ambient, passes=ps)

"""Small hand-made frames for pass tests (the geometry SPEC defines, without the project loader)."""
from __future__ import annotations

import numpy as np

from planefx.passes import math3d
from planefx.passes.frame import Camera, DrawItem, Frame, Light, Mesh, Plane

QUAD = Mesh("test:quad",
            np.array([[-1, 0, -1], [-1, 0, 1], [1, 0, 1], [-1, 0, -1], [1, 0, 1], [1, 0, -1]], float),
            np.tile([0.0, 1.0, 0.0], (6, 1)))


def quad_item(name="floor", *, size=4.0, at=(0, 0, 0), rotation_deg=(0, 0, 0), color=(0.8, 0.8, 0.8),
              alpha=1.0, mirror=False, receiver=False) -> DrawItem:
    m = math3d.model_matrix(at, np.radians(rotation_deg), (size / 2, 1, size / 2))
    n, d = math3d.transform_plane(m, np.array([0.0, 1.0, 0.0]), 0.0)
    return DrawItem(name, QUAD, m, np.array(color, float), alpha, mirror, receiver,
                    casts_shadow=not (mirror or receiver),
                    plane=Plane(n, d) if (mirror or receiver) else None)


def box_mesh() -> Mesh:
    import trimesh
    b = trimesh.creation.box(extents=(1, 1, 1))
    tri = b.vertices[b.faces].reshape(-1, 3)
    normals = np.repeat(b.face_normals, 3, axis=0)
    return Mesh("test:box", tri, normals)


def box_item(name="box", *, at=(0, 0.5, 0), scale=(1, 1, 1), rotation_deg=(0, 0, 0),
             color=(0.9, 0.4, 0.2), alpha=1.0) -> DrawItem:
    m = math3d.model_matrix(at, np.radians(rotation_deg), scale)
    return DrawItem(name, box_mesh(), m, np.array(color, float), alpha)


def frame_of(items, *, size=(96, 72), eye=(3, 3, 4), target=(0, 0.3, 0), lights=None,
             ambient=0.2, background=(0.1, 0.1, 0.12)) -> Frame:
    cam = Camera(np.array(eye, float), np.array(target, float), size_px=size)
    if lights is None:
        lights = [Light(np.array([2.0, 5.0, 3.0, 1.0])), Light(np.array([-1.0, 1.0, 0.5, 0.0]),
                                                              np.array([0.4, 0.5, 0.6]), 0.7)]
    return Frame(cam, list(items), lights, np.array(background, float), ambient)

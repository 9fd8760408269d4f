"""Project dicts for the numerical stress tests and the benchmarks (parsed by the real loader).

Every scene is a project file's JSON, so the loader, the frame builder, the GL chain and the
reference all see exactly what a user's project would give them.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from planefx.editor.build import build_frame
from planefx.editor.project import parse_project


def frame_of(doc: dict, size=None):
    """The Frame of project dict ``doc`` (validated like a file)."""
    return build_frame(parse_project(doc, "stress.json", Path(".")), size=size)


def _obj(name, mesh, t=(0, 0, 0), r=(0, 0, 0), s=(1, 1, 1), color=(0.8, 0.8, 0.8), alpha=1.0,
         **flags):
    return {"name": name, "mesh": mesh,
            "transform": {"translation": list(map(float, t)), "rotation_deg": list(map(float, r)),
                          "scale": list(map(float, s))},
            "material": {"color": list(color), "alpha": alpha}, **flags}


def showcase_like(*, offset=(0.0, 0.0, 0.0), scale=1.0, near=0.1, far=100.0, size=(128, 72),
                  mirror=True, transparent=True, light=(4.0, 8.0, 3.0, 1.0)) -> dict:
    """A floor that receives shadows, a box, a sphere, optionally a glass cylinder and a wall
    mirror: the whole scene (camera, light, near/far) scaled by ``scale`` about the origin,
    then moved by ``offset``."""
    o = np.asarray(offset, dtype=np.float64)
    s = float(scale)

    def p(v):
        return (np.asarray(v, dtype=np.float64) * s + o).tolist()

    lx = list(light)
    lpos = p(lx[:3]) + [1.0] if lx[3] == 1.0 else lx
    objects = [
        _obj("floor", {"primitive": "plane", "size": [10, 10]}, p((0, 0, 0)), s=(s, s, s),
             shadow_receiver=True),
        _obj("crate", {"primitive": "box", "extents": [1, 1, 1]}, p((-2, 0.5, 0.5)), (0, 30, 0),
             (s, s, s), color=(0.85, 0.45, 0.2)),
        _obj("ball", {"primitive": "sphere", "radius": 0.6, "subdivisions": 2},
             p((1.8, 0.6, 1.2)), s=(s, s, s), color=(0.3, 0.75, 0.35)),
    ]
    if transparent:
        objects.append(_obj("glass", {"primitive": "cylinder", "radius": 0.5, "height": 2,
                                      "sections": 24}, p((0, 1, 0)), s=(s, s, s),
                            color=(0.2, 0.4, 1.0), alpha=0.4))
    if mirror:
        objects.append(_obj("mirror", {"primitive": "plane", "size": [4, 3]}, p((0, 1.5, -3)),
                            (90, 0, 0), (s, s, s), color=(0.7, 0.8, 0.9), alpha=0.3,
                            mirror=True))
    return {
        "format": "planefx-project", "version": 1,
        "camera": {"eye": p((6.5, 4.2, 8.0)), "target": p((0, 0.8, -0.5)), "up": [0, 1, 0],
                   "fov_y": 45, "near": near * s, "far": far * s, "size": list(size)},
        "background": [0.1, 0.1, 0.12], "ambient": 0.2,
        "lights": [{"name": "key", "position": lpos, "color": [1, 1, 1], "intensity": 0.9}],
        "objects": objects,
    }


def grazing_mirror(height: float, *, size=(128, 96)) -> dict:
    """A 400 x 400 floor mirror, the eye ``height`` above it looking level at a red box and a
    green sphere 12 units ahead: the lower half of the image is the mirror, seen at grazing
    angles from the field of view's half angle down to height / 200 at the horizon."""
    return {
        "format": "planefx-project", "version": 1,
        "camera": {"eye": [0.0, height, 12.0], "target": [0.0, height, 0.0], "up": [0, 1, 0],
                   "fov_y": 40, "near": 0.05, "far": 1000, "size": list(size)},
        "background": [0.1, 0.1, 0.12], "ambient": 0.25,
        "lights": [{"name": "key", "position": [3, 8, 5, 1], "intensity": 0.8}],
        "objects": [
            _obj("floor", {"primitive": "plane", "size": [400, 400]}, color=(0.6, 0.6, 0.65),
                 alpha=0.4, mirror=True),
            _obj("crate", {"primitive": "box", "extents": [1.5, 1.5, 1.5]}, (-1.5, 0.9, -1.0),
                 (0, 25, 0), color=(0.85, 0.3, 0.2)),
            _obj("ball", {"primitive": "sphere", "radius": 1.0, "subdivisions": 3},
                 (1.6, 1.2, 0.5), color=(0.3, 0.8, 0.35)),
        ],
    }


def light_near_plane(height: float, *, size=(128, 72)) -> dict:
    """A 10 x 10 receiving floor, a box on it, a point light ``height`` above the floor plane
    (2.5 units beside the box): shadows stretch towards the horizon as height → 0."""
    return {
        "format": "planefx-project", "version": 1,
        "camera": {"eye": [0, 9, 9], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y": 50,
                   "near": 0.1, "far": 100, "size": list(size)},
        "background": [0.1, 0.1, 0.12], "ambient": 0.3,
        "lights": [{"name": "low", "position": [-3.5, float(height), 0.0, 1.0],
                    "intensity": 0.8}],
        "objects": [
            _obj("floor", {"primitive": "plane", "size": [10, 10]}, shadow_receiver=True),
            _obj("crate", {"primitive": "box", "extents": [1, 1, 1]}, (-1.0, 0.5, 0.0),
                 color=(0.85, 0.45, 0.2)),
        ],
    }


def flattened(scale_xyz, *, size=(128, 72), rotation=(20, 30, 0)) -> dict:
    """A sphere squashed by ``scale_xyz`` (near-degenerate normals under the inverse transpose)
    over a floor, lit from above at an angle."""
    return {
        "format": "planefx-project", "version": 1,
        "camera": {"eye": [0, 3, 4], "target": [0, 0.3, 0], "up": [0, 1, 0], "fov_y": 45,
                   "near": 0.05, "far": 50, "size": list(size)},
        "background": [0.1, 0.1, 0.12], "ambient": 0.2,
        "lights": [{"name": "key", "position": [2, 5, 3, 1], "intensity": 0.9}],
        "objects": [
            _obj("floor", {"primitive": "plane", "size": [6, 6]}, (0, -0.01, 0)),
            _obj("disc", {"primitive": "sphere", "radius": 1.0, "subdivisions": 3},
                 (0, 0.5, 0), rotation, scale_xyz, color=(0.9, 0.7, 0.3)),
        ],
    }


def depth_layers(near: float, far: float, gap: float, *, distance=10.0, size=(96, 72)) -> dict:
    """A floor and, ``gap`` above it, a thinner plate, seen from ``distance``: where the depth
    buffer cannot resolve ``gap`` at that distance the plate and the floor fight."""
    d = distance / math.sqrt(2)
    return {
        "format": "planefx-project", "version": 1,
        "camera": {"eye": [0, d, d], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y": 30,
                   "near": near, "far": far, "size": list(size)},
        "background": [0.1, 0.1, 0.12], "ambient": 0.3,
        "lights": [{"name": "key", "position": [0.3, 1, 0.2, 0], "intensity": 0.7}],
        "objects": [
            _obj("floor", {"primitive": "plane", "size": [4, 4]}, color=(0.2, 0.3, 0.9)),
            _obj("plate", {"primitive": "plane", "size": [2, 2]}, (0, gap, 0), (0, 10, 0),
                 color=(0.9, 0.8, 0.2)),
        ],
    }

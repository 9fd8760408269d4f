"""Two mirrors and what stands between them, for the mirrors-in-mirrors tests (real GL against
the reference). The reference tests' scene helpers (``tests/reference/refscenes.py``) make the
items."""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

_REF = Path(__file__).resolve().parents[1] / "reference"
if str(_REF) not in sys.path:
    sys.path.insert(0, str(_REF))

from planefx.passes import math3d  # noqa: E402
from planefx.passes.frame import Camera  # noqa: E402
from refscenes import (box_mesh, dir_light, facing_mirrors, frame, item, point_light,  # noqa: E402,F401
                       quad_mesh, sphere_mesh)

T, RX, RY = math3d.translation, math3d.rotation_x, math3d.rotation_y
KINDS = ("facing", "angled", "perpendicular")


def _wall(name, at, yaw_deg, *, width=5.0, height=3.0, color=(0.7, 0.8, 0.9), alpha=0.3):
    """A mirror standing on its bottom edge: the plane primitive turned up (normal +Z), then
    about Y by ``yaw_deg`` (normal (sin yaw, 0, cos yaw)), centred at ``at``."""
    return item(name, quad_mesh(width, height), T(at) @ RY(math.radians(yaw_deg)) @ RX(math.pi / 2),
                color=color, alpha=alpha, mirror=True)


def pair(kind: str, bounces: int, size=(128, 96), *, shadows=True, glass=True):
    """Mirror A in the plane z = 0 facing +Z, and mirror B: ``facing`` (z = 4, facing −Z, so
    the images recede), ``angled`` (a wedge of 60° with A, their edge at x = 2.5) or ``perpendicular`` (x = 2.5,
    facing −X: a mirrored corner). Between them a ball, a box straddling A's plane (half of
    it behind A), a transparent cylinder (``glass``) and a floor receiving the shadows of a
    point light (``shadows``), all seen through the mirrors up to ``bounces`` deep."""
    a = _wall("A", (0.0, 0.7, 0.0), 0.0, color=(0.55, 0.65, 0.9), alpha=0.3)
    if kind == "facing":
        b = _wall("B", (0.3, 0.7, 4.0), 180.0, color=(0.9, 0.75, 0.5), alpha=0.25)
        eye, target = (1.6, 0.9, 3.2), (-0.6, 0.4, 0.0)
    elif kind == "angled":  # a wedge of 60° with its edge at x = 2.5, z = 0
        b = _wall("B", (1.25, 0.7, 2.5 * math.sin(math.pi / 3)), -120.0,
                  color=(0.9, 0.75, 0.5), alpha=0.25)
        eye, target = (-1.0, 1.0, 1.3), (2.5, 0.3, 0.0)
    elif kind == "perpendicular":
        b = _wall("B", (2.5, 0.7, 2.5), -90.0, color=(0.9, 0.75, 0.5), alpha=0.25)
        eye, target = (-0.4, 1.1, 4.6), (1.3, 0.4, 0.8)
    else:
        raise ValueError(kind)
    items = [a, b,
             item("ball", sphere_mesh(0.35, 2), T([0.7, 0.1, 1.6]), color=(0.9, 0.25, 0.2)),
             item("straddler", box_mesh((0.7, 0.6, 0.8)), T([-1.1, -0.5, 0.0]) @ RY(0.4),
                  color=(0.3, 0.8, 0.35))]
    if glass:
        cyl = box_mesh((0.4, 1.0, 0.4))  # a transparent block (convex, closed)
        items.append(item("glass", cyl, T([-0.2, -0.3, 2.3]) @ RY(0.3), color=(0.2, 0.5, 1.0),
                          alpha=0.45))
    if shadows:
        items.append(item("floor", quad_mesh(4.6, 3.6), T([0.0, -1.0, 2.0]),
                          color=(0.8, 0.8, 0.75), receiver=True))
    cam = Camera(eye=np.array(eye, float), target=np.array(target, float),
                 fov_y_rad=math.radians(55.0), size_px=tuple(size))
    lights = [point_light([0.4, 2.6, 2.2], intensity=0.8),
              dir_light([-0.4, 0.8, 0.5], color=(0.5, 0.55, 0.7), intensity=0.35)]
    f = frame(cam, items, lights, ambient=0.25)
    f.passes.reflection.bounces = bounces
    return f

"""Random physical-light scenes (seeded, reproducible) for the path-tracer judge.

``scene(seed)`` → a project dict: a floor receiver (sometimes a polished one: mirror and
receiver), sometimes a wall receiver (turned and tilted a little; now and then a glass one)
and a mirror on the side (either may cast shadows too), 2–4 casters (boxes, spheres,
cylinders, sheets; opaque or glass of alpha 0.2–0.8, some glass by their texture's texels;
some floating, some sunk through the floor), 1–3 lights of random colours (point lights
near, where 1/d² matters, and far; directional; area lights of both kinds; now and then one
under the floor), reflection bounces 1 or 2, a random camera. The same seed always gives
the same project.
"""
from __future__ import annotations

import numpy as np

from physscenes import obj, project

SIZE = (128, 72)
#: a texture whose texels' alpha is 0.2–0.8 (relative to the repository root)
GLASS_TEXTURE = "projects/textures/gallery_2.png"


def _colour(rng, lo=0.15):
    return [round(float(x), 3) for x in rng.uniform(lo, 1.0, 3)]


def _caster(rng, name):
    kind = rng.choice(["box", "sphere", "cylinder", "sheet"], p=[0.35, 0.25, 0.25, 0.15])
    x, z = rng.uniform(-1.8, 1.8, 2)
    rot = [float(a) for a in rng.uniform(-40, 40, 3)] if rng.random() < 0.5 else None
    if kind == "box":
        ext = rng.uniform(0.3, 1.2, 3)
        mesh, half = {"primitive": "box", "extents": [float(e) for e in ext]}, ext[1] / 2
    elif kind == "sphere":
        r = float(rng.uniform(0.3, 0.7))
        mesh, half = {"primitive": "sphere", "radius": r, "subdivisions": 2}, r
    elif kind == "cylinder":
        r, h = float(rng.uniform(0.2, 0.5)), float(rng.uniform(0.5, 1.8))
        mesh, half = {"primitive": "cylinder", "radius": r, "height": h, "sections": 20}, h / 2
    else:
        s = rng.uniform(0.6, 1.6, 2)
        mesh, half = {"primitive": "plane", "size": [float(v) for v in s]}, 0.0
        rot = [float(a) for a in rng.uniform(-60, 60, 3)]
    placement = rng.random()
    if kind == "sheet" or placement < 0.3:
        y = half + rng.uniform(0.4, 1.6)  # floating
    elif placement < 0.5:
        y = half * rng.uniform(0.2, 0.8)  # partly sunk through the floor
    else:
        y = half
    alpha = 1.0 if rng.random() < 0.45 else round(float(rng.uniform(0.2, 0.8)), 3)
    if kind == "sheet" and alpha == 1.0 and rng.random() < 0.7:
        alpha = round(float(rng.uniform(0.2, 0.8)), 3)
    o = obj(name, mesh, (float(x), float(y), float(z)), _colour(rng), alpha=alpha, rot=rot)
    if rng.random() < 0.12:  # glass by its texels' alpha (0.2–0.8)
        o["material"].update(texture=GLASS_TEXTURE, filter=str(rng.choice(["linear", "nearest"])))
    return o


def _light(rng, name, *, samples):
    kind = rng.choice(["near", "far", "sun", "disc", "cone", "behind"],
                      p=[0.25, 0.15, 0.2, 0.15, 0.15, 0.1])
    col = [round(float(c), 3) for c in rng.uniform(0.3, 1.0, 3)]
    ang = rng.uniform(0, 2 * np.pi)
    if kind in ("near", "disc", "behind"):
        rad, h = rng.uniform(0.5, 2.5), rng.uniform(1.8, 3.2)
        pos = [rad * np.cos(ang), h, rad * np.sin(ang), 1.0]
        if kind == "behind":
            pos[1] = -rng.uniform(0.5, 2.0)  # under the floor: it casts nothing there
        inten = rng.uniform(2.0, 9.0)
    elif kind == "far":
        rad, h = rng.uniform(2.0, 6.0), rng.uniform(6.0, 10.0)
        pos = [rad * np.cos(ang), h, rad * np.sin(ang), 1.0]
        inten = (h * h + rad * rad) * rng.uniform(0.3, 0.9)
    else:
        el = rng.uniform(25, 75) * np.pi / 180
        pos = [np.cos(el) * np.cos(ang), np.sin(el), np.cos(el) * np.sin(ang), 0.0]
        inten = rng.uniform(0.3, 0.9)
    light = {"name": name, "position": [round(float(v), 4) for v in pos], "color": col,
             "intensity": round(float(inten), 3)}
    if kind == "disc":
        light.update(radius=round(float(rng.uniform(0.15, 0.6)), 3), samples=samples)
    if kind == "cone":
        light.update(angle_deg=round(float(rng.uniform(2, 9)), 2), samples=samples)
    return light


def scene(seed: int, *, size=SIZE, samples: int = 6) -> dict:
    """A random physical-light project (``samples``: per area light)."""
    rng = np.random.default_rng(seed)
    objects = []
    fl = float(rng.uniform(7, 11))
    floor = obj("floor", {"primitive": "plane", "size": [fl, fl]}, color=_colour(rng, 0.4),
                shadow_receiver=True)
    if rng.random() < 0.3:
        floor.update(mirror=True)
        floor["material"]["alpha"] = round(float(rng.uniform(0.35, 0.8)), 3)
    objects.append(floor)
    if rng.random() < 0.5:
        wall_alpha = round(float(rng.uniform(0.4, 0.9)), 3) if rng.random() < 0.15 else 1.0
        objects.append(obj("wall", {"primitive": "plane", "size": [fl, 3.5]},
                           (0, 1.75, -float(rng.uniform(2.5, 3.5))), _colour(rng, 0.4),
                           rot=(90, float(rng.uniform(-35, 35)), float(rng.uniform(-10, 10))),
                           shadow_receiver=True, alpha=wall_alpha,
                           casts_shadow=bool(rng.random() < 0.3)))
    if rng.random() < 0.35:
        side = float(rng.choice([-1.0, 1.0]))
        objects.append(obj("mirror", {"primitive": "plane", "size": [3.0, 2.2]},
                           (side * float(rng.uniform(2.6, 3.4)), 1.2, 0.0), _colour(rng, 0.5),
                           rot=(90, -side * 90, 0), mirror=True,
                           casts_shadow=bool(rng.random() < 0.5),
                           alpha=round(float(rng.uniform(0.2, 0.6)), 3)))
    for i in range(int(rng.integers(2, 5))):
        objects.append(_caster(rng, f"caster{i}"))
    lights = [_light(rng, f"light{i}", samples=samples) for i in range(int(rng.integers(1, 4)))]
    az = rng.uniform(0, 2 * np.pi)
    el, dist = rng.uniform(18, 50) * np.pi / 180, rng.uniform(4.5, 7.0)
    eye = [dist * np.cos(el) * np.cos(az), dist * np.sin(el), dist * np.cos(el) * np.sin(az)]
    if any(o["name"] == "wall" for o in objects):  # look at the wall's side
        eye[2] = abs(eye[2]) + 1.0
    passes = {"reflection": {"bounces": int(rng.integers(1, 3))}}
    return project(objects, lights, eye=tuple(round(float(v), 3) for v in eye),
                   target=(0.0, 0.6, 0.0), ambient=round(float(rng.uniform(0.05, 0.3)), 3),
                   size=size, background=[round(float(v), 3) for v in rng.uniform(0.0, 0.25, 3)],
                   passes=passes)

"""Scenes of the physical light model (SPEC "Physical light") and the image worked out by hand
for them: a floor (y = 0, normal +Y, seen from above) under axis-aligned boxes and horizontal
sheets, each shadow ray tested with a slab test, independent of the reference's code."""
from __future__ import annotations

import copy
from pathlib import Path

import numpy as np

from planefx.editor.build import build_frame
from planefx.editor.project import parse_project
from planefx.reference import primary_rays

ROOT = Path(__file__).resolve().parents[1]
SIZE = (128, 96)


def obj(name, mesh, at=(0, 0, 0), color=(0.8, 0.8, 0.8), **flags):
    o = {"name": name, "mesh": mesh, "material": {"color": list(color)},
         "transform": {"translation": list(at)}}
    alpha = flags.pop("alpha", None)
    if alpha is not None:
        o["material"]["alpha"] = alpha
    rot = flags.pop("rot", None)
    if rot is not None:
        o["transform"]["rotation_deg"] = list(rot)
    o.update(flags)
    return o


def floor(size=6.0, **flags):
    return obj("floor", {"primitive": "plane", "size": [size, size]}, color=(0.8, 0.75, 0.7),
               shadow_receiver=True, **flags)


def box(name, lo, hi, color=(0.9, 0.4, 0.2), **flags):
    """An axis-aligned box from corner ``lo`` to ``hi``."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    return obj(name, {"primitive": "box", "extents": list(hi - lo)}, (lo + hi) / 2, color,
               **flags)


def sheet(name, y, half, color=(0.3, 0.5, 0.9), **flags):
    """A horizontal square sheet at height ``y``, x and z in [−half, half]."""
    return obj(name, {"primitive": "plane", "size": [2 * half, 2 * half]}, (0, y, 0), color,
               **flags)


def project(objects, lights, *, eye=(3.5, 4.0, 4.5), target=(0, 0, 0), ambient=0.2,
            model="physical", size=SIZE, background=(0.05, 0.06, 0.08), passes=None):
    return {"format": "planefx-project", "version": 1, "light_model": model,
            "camera": {"eye": list(eye), "target": list(target), "size": list(size)},
            "background": list(background), "ambient": ambient, "lights": lights,
            "objects": objects, "passes": passes or {}}


def frame(data):
    return build_frame(parse_project(copy.deepcopy(data), "physical-test.json", ROOT))


def floor_points(frame_):
    """(H·W, 3) where each pixel's primary ray meets the plane y = 0 (NaN: it does not)."""
    eye, dirs = primary_rays(frame_.camera)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -eye[1] / dirs[:, 1]
    t = np.where(t > 0, t, np.nan)
    return eye + t[:, None] * dirs


def through_box(p, target, lo, hi, directional):
    """Does the open segment from ``p`` (P, 3) to ``target`` (a point, or along a direction)
    pass through the box [lo, hi]? (A slab test.)"""
    d = target - p if not directional else np.broadcast_to(target, p.shape)
    with np.errstate(divide="ignore", invalid="ignore"):
        t0 = (lo - p) / d
        t1 = (hi - p) / d
    near = np.nanmax(np.minimum(t0, t1), axis=1)
    far = np.nanmin(np.maximum(t0, t1), axis=1)
    end = 1.0 if not directional else np.inf
    return (near < far) & (far > 0) & (near < end)


def through_sheet(p, target, y, half, directional):
    d = target - p if not directional else np.broadcast_to(target, p.shape)
    t = (y - p[:, 1]) / d[:, 1]
    q = p + t[:, None] * d
    end = 1.0 if not directional else np.inf
    return (t > 0) & (t < end) & (np.abs(q[:, 0]) < half) & (np.abs(q[:, 2]) < half)


def expected_floor(frame_, p, casters, samples_of=None):
    """Linear colour of floor points ``p`` by SPEC "Physical light": ``casters`` is a list of
    ``("box", lo, hi, alpha)`` / ``("sheet", y, half, alpha)``; a box crossed counts twice
    (its two faces), a sheet once. ``samples_of(light)``: the light's sample points /
    directions (k, 4), default the light itself."""
    color = np.asarray(frame_.items[0].color, float)
    light = np.full((len(p), 3), frame_.ambient)
    for L in frame_.lights:
        pos = np.asarray(L.position, float)
        directional = pos[3] == 0.0
        samples = samples_of(L) if samples_of else pos[None]
        v = np.zeros(len(p))
        for s in samples:
            target = s[:3] if directional else s[:3] / s[3]
            if directional:
                target = target / np.linalg.norm(target)
            vs = np.ones(len(p))
            for kind, a, b, alpha in casters:
                hit = (through_box(p, target, np.asarray(a), np.asarray(b), directional)
                       if kind == "box" else through_sheet(p, target, a, b, directional))
                vs = np.where(hit, vs * (1 - alpha) ** (2 if kind == "box" else 1), vs)
            v += vs
        v /= len(samples)
        if directional:
            ldir = np.broadcast_to(pos[:3] / np.linalg.norm(pos[:3]), p.shape)
            fall = np.ones(len(p))
        else:
            to = pos[:3] / pos[3] - p
            d = np.linalg.norm(to, axis=1)
            ldir, fall = to / d[:, None], 1.0 / d ** 2
        ndl = np.maximum(0.0, ldir[:, 1])
        light += (v * ndl * fall)[:, None] * L.intensity * np.asarray(L.color, float)
    return np.clip(color * light, 0.0, 1.0)

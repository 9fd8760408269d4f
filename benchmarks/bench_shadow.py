"""Cost and stitching of the shadow pass (a script, not a test).

1. **Cost**: a floor receiver under a point light with 1, 16 and 64 casters (icospheres,
   320 triangles each, on a grid). Frames with the opaque pass only and with opaque + shadow
   are interleaved, ``--repeat`` of each; printed is the median shadow-pass time over the
   median opaque-only frame time of the same run.
2. **Stitching**: a floor receiver, a floating slab and three objects under a point light,
   seen from several camera distances (the field of view narrowed so the framing stays the
   same; depth precision falls with distance) at two elevations, with both depth formats.
   For the offset off and for each candidate (factor, units), printed is the fraction of the
   receiver's non-edge pixels that differ from ``reference.render`` by more than 2/255, and
   the same fraction of the pixels the reference shadows. The default in
   :class:`passes.shadow.StitchingOffset` is chosen from this table (docs/shadows.md): one
   step inside the candidates that are clean everywhere.

Usage: ``PYTHONPATH=. .venv/bin/python benchmarks/bench_shadow.py [--size 1280x720]
[--repeat 15] [--stitch-size 320x240] [--json OUT.json]``
"""
from __future__ import annotations

import argparse
import copy
import json
import math
import statistics
from pathlib import Path

import numpy as np

from planefx import reference
from planefx.editor.build import build_frame
from planefx.editor.project import parse_project
from planefx.passes.shadow import StitchingOffset
from planefx.passes.renderer import Renderer

ROOT = Path(__file__).resolve().parent.parent
OTHERS = ("reflection", "transparent")
#: the offset off, then candidates (factor, units) from the smallest
CANDIDATES = [None, (0.0, -1.0), (-1.0, 0.0), (-1.0, -1.0), (-2.0, -1.0), (-1.0, -2.0), (-2.0, -2.0),
              (-4.0, -4.0)]
DISTANCES = [2.5, 5.0, 10.0, 20.0, 40.0]
ELEVATIONS_DEG = [89.0, 60.0, 35.0, 12.0]


def _frame(data: dict, size):
    return build_frame(parse_project(copy.deepcopy(data), "bench_shadow.json", ROOT), size)


def _project(objects, light, eye, target, fov_y, size) -> dict:
    return {"format": "planefx-project", "version": 1,
            "camera": {"eye": list(eye), "target": list(target), "fov_y": fov_y,
                       "size": list(size)},
            "background": [0.1, 0.1, 0.12], "ambient": 0.25,
            "lights": [{"name": "lamp", "position": light}], "objects": objects}


def _floor(size):
    return {"name": "floor", "mesh": {"primitive": "plane", "size": [size, size]},
            "material": {"color": [0.8, 0.8, 0.78]}, "shadow_receiver": True}


def cost_scene(n: int, size) -> dict:
    """A floor and ``n`` spheres on a square grid."""
    k = math.ceil(math.sqrt(n))
    objects = [_floor(12.0)]
    for i in range(n):
        x, z = (i % k - (k - 1) / 2) * 1.1, (i // k - (k - 1) / 2) * 1.1
        objects.append({"name": f"ball{i}", "mesh": {"primitive": "sphere", "radius": 0.35,
                                                      "subdivisions": 2},
                        "transform": {"translation": [x, 0.6, z]},
                        "material": {"color": [0.3, 0.6, 0.85]}})
    return _project(objects, [-3.0, 8.0, -2.0, 1.0], (7.0, 6.0, 9.0), (0, 0, 0), 45, size)


def measure_cost(r: Renderer, n: int, size, repeat: int) -> dict:
    f = _frame(cost_scene(n, size), size)
    opaque_only, shadow_ms, with_shadow = [], [], []
    for _ in range(3):  # warm-up: every state variant compiled, caches filled
        for dis in (OTHERS + ("shadow",), OTHERS):
            r.render(f, disabled=dis)
    for _ in range(repeat):
        _, s0 = r.render(f, disabled=OTHERS + ("shadow",))
        _, s1 = r.render(f, disabled=OTHERS)
        opaque_only.append(s0.frame_ms)
        with_shadow.append(s1.frame_ms)
        shadow_ms.append(next(p.ms for p in s1.passes if p.name == "shadow"))
    base = statistics.median(opaque_only)
    return {"casters": n, "opaque_frame_ms": base, "shadow_frame_ms": statistics.median(with_shadow),
            "shadow_pass_ms": statistics.median(shadow_ms),
            "ratio": statistics.median(shadow_ms) / base}


def stitch_scene(distance: float, elevation_deg: float, size) -> dict:
    """The same framing from ``distance``: fov_y = 2·atan(tan(22.5°)·5 / distance)."""
    objects = [_floor(8.0),
               {"name": "slab", "mesh": {"primitive": "box", "extents": [1.6, 0.2, 1.6]},
                "transform": {"translation": [0.0, 1.4, 0.0], "rotation_deg": [0, 20, 0]},
                "material": {"color": [0.85, 0.45, 0.2]}},
               {"name": "ball", "mesh": {"primitive": "sphere", "radius": 0.4},
                "transform": {"translation": [-1.6, 0.5, 1.2]},
                "material": {"color": [0.3, 0.75, 0.35]}},
               {"name": "ring", "mesh": {"primitive": "torus", "major_radius": 0.5,
                                         "minor_radius": 0.15},
                "transform": {"translation": [1.5, 0.8, 1.0], "rotation_deg": [60, 20, 0]},
                "material": {"color": [0.9, 0.8, 0.25]}},
               {"name": "post", "mesh": {"primitive": "cylinder", "radius": 0.2, "height": 1.6},
                "transform": {"translation": [1.2, 0.8, -1.5]},
                "material": {"color": [0.55, 0.6, 0.85]}}]
    el = math.radians(elevation_deg)
    az = math.radians(40.0)
    eye = distance * np.array([math.cos(el) * math.sin(az), math.sin(el),
                               math.cos(el) * math.cos(az)])
    fov = math.degrees(2 * math.atan(math.tan(math.radians(22.5)) * 5.0 / distance))
    return _project(objects, [-2.0, 5.0, -1.0, 1.0], eye, (0, 0, 0), fov, size)


def _with_offset(data: dict, cand) -> dict:
    d = copy.deepcopy(data)
    so = {"enabled": False} if cand is None else {"enabled": True, "factor": cand[0],
                                                   "units": cand[1]}
    d["passes"] = {"shadow": {"stitching_offset": so}}
    return d


def measure_stitching(renderers: dict, size) -> list[dict]:
    rows = []
    for elevation in ELEVATIONS_DEG:
        for dist in DISTANCES:
            data = stitch_scene(dist, elevation, size)
            f = _frame(data, size)
            ref = reference.render(f)
            lit = copy.deepcopy(data)
            lit["passes"] = {"shadow": {"enabled": False}}
            bare = reference.render(_frame(lit, size))
            receiver = (ref.item == 0) & ref.interior_mask()
            dark = receiver & (ref.rgb < bare.rgb - 1e-9).any(axis=2)
            want = ref.to_uint8().astype(int)
            for depth, r in renderers.items():
                for cand in CANDIDATES:
                    img, _ = r.render(_frame(_with_offset(data, cand), size),
                                      disabled=OTHERS)
                    bad = (np.abs(img.astype(int) - want) > 2).any(axis=2)
                    rows.append({"elevation_deg": elevation, "distance": dist, "depth": depth,
                                 "offset": "off" if cand is None else list(cand),
                                 "receiver_px": int(receiver.sum()),
                                 "shadow_px": int(dark.sum()),
                                 "receiver_bad": float((bad & receiver).sum() / receiver.sum()),
                                 "shadow_bad": float((bad & dark).sum() / max(dark.sum(), 1))})
    return rows


def _size(text: str):
    w, _, h = text.partition("x")
    return int(w), int(h)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--size", type=_size, default=(1280, 720))
    ap.add_argument("--stitch-size", type=_size, default=(320, 240))
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()

    renderers = {"depth24": Renderer(depth="depth24")}
    renderers["depth32f"] = Renderer(ctx=renderers["depth24"].ctx, depth="depth32f")
    try:
        cost = [measure_cost(renderers["depth24"], n, args.size, args.repeat)
                for n in (1, 16, 64)]
        print(f"shadow pass cost at {args.size[0]}x{args.size[1]} (median of {args.repeat})")
        print("| casters | opaque-only frame ms | frame with shadows ms | shadow pass ms | ratio |")
        print("|---:|---:|---:|---:|---:|")
        for c in cost:
            print(f"| {c['casters']} | {c['opaque_frame_ms']:.2f} | {c['shadow_frame_ms']:.2f} "
                  f"| {c['shadow_pass_ms']:.2f} | {c['ratio']:.2f} |")

        rows = measure_stitching(renderers, args.stitch_size)
        print(f"\nstitching at {args.stitch_size[0]}x{args.stitch_size[1]}: % of receiver "
              f"pixels (of shadowed receiver pixels) off the reference by > 2/255")
        labels = ["off" if c is None else f"({c[0]:g}, {c[1]:g})" for c in CANDIDATES]
        print("| elevation | distance | depth | " + " | ".join(labels) + " |")
        print("|---:|---:|---|" + "---:|" * len(labels))
        for i in range(0, len(rows), len(CANDIDATES)):
            group = rows[i:i + len(CANDIDATES)]
            g = group[0]
            cells = [f"{100 * r['receiver_bad']:.2f} ({100 * r['shadow_bad']:.1f})"
                     for r in group]
            print(f"| {g['elevation_deg']:g}° | {g['distance']:g} | {g['depth']} | "
                  + " | ".join(cells) + " |")
        clean = [c for c in CANDIDATES[1:]
                 if all(r["receiver_bad"] == 0.0 for r in rows if r["offset"] == list(c))]
        d = StitchingOffset()
        print(f"\nclean everywhere: {clean}; current default: ({d.factor:g}, {d.units:g})")
        if args.json:
            args.json.write_text(json.dumps({"cost": cost, "stitching": rows}, indent=1))
    finally:
        renderers["depth32f"].release()
        renderers["depth24"].release()


if __name__ == "__main__":
    main()

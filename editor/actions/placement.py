"""Where a new object goes: standing on the floor, at the free spot nearest the view's target
that its footprint shares with no other object.

The floor is the top of the horizontal shadow receivers (else the bottom of the scene, else
y = 0). An object lying at or below the floor (the floor itself) is no obstacle; every other
object's bounding box, seen from above and grown by a margin of a tenth of the new object's
size, is. Candidate spots go out from the target in rings of one footprint's step on a square
grid (nearest first), up to :data:`MAX_RINGS` rings; when none is free the target is used.
The spot is rounded to the step's thousandth, the height to 9 digits (files stay readable,
the object stands exactly on the floor).
"""
from __future__ import annotations

import numpy as np

from ..build import build_frame
from ..scene import Project
from .edits import tidy

__all__ = ["MAX_RINGS", "floor_height", "free_spot"]

MAX_RINGS = 12


def floor_height(items) -> float:
    """The floor's height of a frame's ``items`` (see the module docstring)."""
    if not items:
        return 0.0
    floors = [it for it in items if it.receiver and it.plane is not None
              and abs(float(it.plane.normal[1])) > 0.99]
    if floors:
        return max(float(it.bounds[1][1]) for it in floors)
    return float(np.min([it.bounds[0][1] for it in items]))


def free_spot(project: Project, lo, hi, near) -> tuple[float, float, float]:
    """The translation that puts a mesh with local bounds ``lo``..``hi`` (unscaled, unturned)
    standing on the floor at the free spot nearest ``near`` (a world point: the view's
    target)."""
    items = build_frame(project, (16, 16)).items
    lo, hi = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
    floor = floor_height(items)
    half = (hi - lo)[[0, 2]] / 2.0
    size = max(float(np.max(hi - lo)), 1e-6)
    margin = size / 10.0
    obstacles = [(it.bounds[0][[0, 2]] - margin, it.bounds[1][[0, 2]] + margin)
                 for it in items if float(it.bounds[1][1]) > floor + 1e-6 * size]
    centre = (lo + hi)[[0, 2]] / 2.0
    step = max(float(hi[0] - lo[0]), float(hi[2] - lo[2]), size / 4.0) + margin

    def free(xz) -> bool:
        a, b = xz - half, xz + half
        return all(np.any(b <= o_lo) or np.any(a >= o_hi) for o_lo, o_hi in obstacles)

    start = np.array([near[0], near[2]], dtype=np.float64)
    spot = start
    for ring in range(MAX_RINGS + 1):
        cells = [(i, j) for i in range(-ring, ring + 1) for j in range(-ring, ring + 1)
                 if max(abs(i), abs(j)) == ring]
        cells.sort(key=lambda c: (c[0] ** 2 + c[1] ** 2, c))
        hit = next((start + step * np.array(c) for c in cells
                    if free(start + step * np.array(c))), None)
        if hit is not None:
            spot = hit
            break
    digits = max(0, 3 - int(np.floor(np.log10(step))))
    x, z = spot - centre
    return (round(float(x), digits) + 0.0, tidy(floor - float(lo[1]), max(abs(floor), size), 9),
            round(float(z), digits) + 0.0)

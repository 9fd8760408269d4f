"""Moving, turning and scaling the selected objects as a whole (the gizmo and the G/R/S keys).

A drag keeps the transforms the objects had when it started and applies the whole change so
far to them at every mouse move (no error piles up over a long drag); the drag is one undo
step (one gesture, see :mod:`.edits`). Conventions: ``translate`` is a world vector;
``rotate`` a (3, 3) world rotation about ``pivot``; ``scale`` three factors along each
object's own axes, about ``pivot``. The pivot is the centre of the selection's bounding box
(:func:`selection_centre`, where the gizmo is drawn), so a mesh whose origin lies far from
its geometry still turns about what the user sees. Positions are kept to the decimal place
of ``precision`` scene units (a fraction of a pixel of the drag) or the starting value's own,
whichever is finer (:func:`keep_places`): a change of zero gives back the very start, and a
move by a rounded distance and the same move back cancel exactly. Degrees are kept to
0.001° and scale factors to 6 significant digits, so files stay readable.
"""
from __future__ import annotations

import copy

import numpy as np

from ..build import build_item
from ..scene import TransformSpec
from ..state import AppState
from .edits import object_named, record, tidy
from .planes import euler_xyz_deg, rotation_of

__all__ = ["starting_transforms", "apply_transform", "selection_centre", "keep_places",
           "decimals"]


def decimals(x: float) -> int:
    """How many decimal places the shortest text of ``x`` has (17 for exponent forms)."""
    text = repr(float(x))
    if "e" in text or "n" in text:
        return 17
    frac = text.split(".")[1] if "." in text else ""
    return 0 if frac == "0" else len(frac)


def keep_places(v, start, precision: float) -> tuple[float, ...]:
    """Each component of ``v`` rounded to the decimal place of ``precision`` or of the same
    component of ``start``, whichever is finer."""
    places = max(0, -int(np.floor(np.log10(max(float(precision), 1e-12)))))
    return tuple(round(float(x), max(places, decimals(s))) + 0.0 for x, s in zip(v, start))


def selection_centre(state: AppState) -> np.ndarray | None:
    """The centre of the world bounding box of the selected objects (None: none selected)."""
    items = [build_item(object_named(state, n), state.project.base_dir)
             for n in state.selection.objects]
    if not items:
        return None
    lo = np.min([it.bounds[0] for it in items], axis=0)
    hi = np.max([it.bounds[1] for it in items], axis=0)
    return (lo + hi) / 2.0


def starting_transforms(state: AppState) -> dict[str, TransformSpec]:
    """Copies of the selected objects' transforms (the start of a drag)."""
    return {n: copy.deepcopy(object_named(state, n).transform) for n in state.selection.objects}


def apply_transform(state: AppState, starts: dict[str, TransformSpec], *, translate=None,
                    rotate=None, pivot=None, scale=None, precision: float = 1e-6) -> bool:
    """Set each object of ``starts`` to its starting transform changed by ``translate``,
    ``rotate`` (about ``pivot``) or ``scale`` (see the module docstring), as one step of the
    open gesture. Factors must be > 0 (ValueError). False when nothing changed."""
    if scale is not None and not all(float(f) > 0 for f in scale):
        raise ValueError(f"scale factors must be > 0, got {[float(f) for f in scale]!r}")
    new: dict[str, TransformSpec] = {}
    for name, t0 in starts.items():
        t = copy.deepcopy(t0)
        pos = np.asarray(t0.translation, dtype=np.float64)
        if translate is not None:
            pos = pos + np.asarray(translate, dtype=np.float64)
        c = np.asarray(pivot if pivot is not None else t0.translation, dtype=np.float64)
        r0 = rotation_of(t0.rotation_deg)
        if rotate is not None:
            q = np.asarray(rotate, dtype=np.float64)
            pos = c + q @ (pos - c)
            t.rotation_deg = tuple(tidy(a, 360.0, 6) for a in euler_xyz_deg(q @ r0))
        if scale is not None:
            f = np.asarray(scale, dtype=np.float64)
            pos = c + r0 @ (f * (r0.T @ (pos - c)))
            t.scale = tuple(tidy(s * float(k), s * float(k), 6) for s, k in zip(t0.scale, f))
        t.translation = keep_places(pos, t0.translation, precision)
        new[name] = t
    objs = {name: object_named(state, name) for name in new}
    if all(objs[n].transform == t for n, t in new.items()):
        return False
    what = ("move" if rotate is None and scale is None else "rotate" if scale is None
            else "scale")
    names = list(new)
    record(state, f"{what} {names[0]}" if len(names) == 1 else f"{what} {len(names)} objects",
           ("transform", what, tuple(names)))
    for n, t in new.items():
        objs[n].transform = t
    state.changed()
    return True

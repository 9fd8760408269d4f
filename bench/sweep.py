"""The bench's sweep: the dimensions that trade run time for accuracy, each a list of
settings (one change at a time from the project's own) offered only where the scene has
something it affects, and the *truth* each project's error is measured against.

A dimension is data (:class:`Dimension`): adding one to :data:`DIMENSIONS` adds its rows to
``planefx bench`` without touching the timing or the output code. A dimension may also
refine the truth frame (area lights: many samples; mirrors in mirrors: the deepest bounce),
so the ideal a project's rows are compared with can be better than the project's own
settings; the point reference (the SPEC image) stays the project's own frame.
"""
from __future__ import annotations

import copy
from dataclasses import dataclass, replace
from typing import Callable

from planefx.passes.reflection import ReflectionSettings
from planefx.passes.transparent import SORT_MODES

from .setting import LightEdit, PassEdit, Setting, offset_label

#: the passes disabled for the opaque-only baseline (plugins are disabled too)
OPAQUE_ONLY = ("reflection", "shadow", "transparent")
#: shadow polygon offsets (factor, units) tried; None = stitching offset disabled
OFFSETS = (None, (-0.5, -0.5), (-1.0, -1.0), (-2.0, -1.0), (-4.0, -4.0), (-16.0, -16.0))
MSAA_SAMPLES = (2, 4, 8)
SCALES = (0.25, 0.5, 2.0)
#: area-light sample counts tried (SPEC: 1..64)
LIGHT_SAMPLES = (1, 4, 16, 64)
#: samples per area light in the truth frame ("many samples": more than any setting uses)
TRUTH_SAMPLES = 256
#: the deepest reflection the declaration allows (SPEC: 1..4)
MAX_BOUNCES = ReflectionSettings._specs["bounces"].field.le


@dataclass(frozen=True)
class Env:
    """What a dimension may ask about the run: ``max_samples`` (GL_MAX_SAMPLES)."""

    max_samples: int = 8


@dataclass(frozen=True)
class Dimension:
    """``settings(frame, env)``: this dimension's rows for ``frame`` (empty where it affects
    nothing); ``truth(frame)``: ``(better frame, what changed)``, the truth frame refined for
    this dimension, or None to leave it; ``quick``: how many of its rows ``--quick`` runs
    keep (0: none)."""

    group: str
    settings: Callable[[object, Env], list[Setting]]
    truth: Callable[[object], object | None] | None = None
    quick: int = 0


def _resolution(frame, env):
    return [Setting("resolution", f"scale {s:g}", scale=s) for s in SCALES]


def _msaa(frame, env):
    return [Setting("msaa", f"msaa {n}x", samples=n) for n in MSAA_SAMPLES
            if n <= env.max_samples]


def _depth(frame, env):
    return [Setting("depth", "depth32f", depth="depth32f")]


def _sort(frame, env):
    if not any(it.transparent for it in frame.items):
        return []
    same = {frame.passes.transparent.sort}
    if not frame.physical and same & {"sorted", "auto"}:
        same = {"sorted", "auto"}  # auto is sorted in the seed model: the same image
    return [Setting("sort", f"sort {m}", edits=(PassEdit("transparent", "sort", m),))
            for m in SORT_MODES if m not in same]


def _mipmaps(frame, env):
    """Textures sampled through mipmaps (trilinear): faster where they are minified, no
    longer the reference's texel (the error is against the truth)."""
    if not any(it.texture is not None for it in frame.items):
        return []
    return [Setting("mipmaps", "texture mipmaps", mipmaps=True)]


def _has_shadows(frame) -> bool:
    return any(it.receiver for it in frame.items) and bool(frame.lights)


def _offset(frame, env):
    if not _has_shadows(frame):
        return []
    so = frame.passes.shadow.stitching_offset
    current = (so.factor, so.units) if so.enabled else None
    out = []
    for o in OFFSETS:
        if o == current:
            continue
        edits = ((PassEdit("shadow", "stitching_offset.enabled", False),) if o is None else
                 (PassEdit("shadow", "stitching_offset.enabled", True),
                  PassEdit("shadow", "stitching_offset.factor", o[0]),
                  PassEdit("shadow", "stitching_offset.units", o[1])))
        out.append(Setting("offset", f"offset {offset_label(o)}", edits=edits))
    return out


def _stencil(frame, env):
    out = []
    if _has_shadows(frame) and frame.passes.shadow.stencil_clip:
        out.append(Setting("stencil", "shadow clip off",
                           edits=(PassEdit("shadow", "stencil_clip", False),)))
    if any(it.mirror for it in frame.items) and frame.passes.reflection.stencil_clip:
        out.append(Setting("stencil", "reflection clip off",
                           edits=(PassEdit("reflection", "stencil_clip", False),)))
    return out


def _mirrors(frame) -> int:
    return sum(it.mirror for it in frame.items)


def _bounces(frame, env):
    """Mirrors in mirrors: B = 1..4 where the scene has two or more mirrors (a cheap stand-in
    for "a mirror visible in a mirror"; the rows are marked for review)."""
    n = _mirrors(frame)
    if n < 2:
        return []
    why = f"{n} mirrors: check that the image changes with the bounces"
    return [Setting("bounces", f"bounces {b}", edits=(PassEdit("reflection", "bounces", b),),
                    review=why)
            for b in range(1, MAX_BOUNCES + 1) if b != frame.passes.reflection.bounces]


def _bounces_truth(frame):
    if _mirrors(frame) < 2 or frame.passes.reflection.bounces == MAX_BOUNCES:
        return None
    passes = copy.deepcopy(frame.passes)
    passes.reflection.bounces = MAX_BOUNCES
    return replace(frame, passes=passes), f"bounces {MAX_BOUNCES}"


def _light_samples(frame, env):
    """Soft shadows: each area light's sample count (a light with no radius or angle has
    none to vary)."""
    out = []
    for i, li in enumerate(frame.lights):
        if not li.area:
            continue
        name = li.name or f"light {i}"
        out += [Setting("light samples", f"{name} samples {k}",
                        edits=(LightEdit(i, "samples", k),))
                for k in LIGHT_SAMPLES if k != li.samples]
    return out


def _light_samples_truth(frame):
    if not any(li.area for li in frame.lights):
        return None
    return (replace(frame, lights=[replace(li, samples=TRUTH_SAMPLES) if li.area else li
                                   for li in frame.lights]),
            f"area lights at {TRUTH_SAMPLES} samples")


def _light_model(frame, env):
    """The other light model (SPEC "Physical light"): its frame's time, and the seed's model
    measured against the physical one (:func:`bench.measure.light_model_note`)."""
    if not frame.lights:
        return []
    other = "seed" if frame.physical else "physical"
    return [Setting("light model", f"light model {other}", light_model=other)]


#: every dimension, in the order its rows appear
DIMENSIONS: list[Dimension] = [
    Dimension("resolution", _resolution),
    Dimension("msaa", _msaa, quick=1),
    Dimension("depth", _depth, quick=1),
    Dimension("mipmaps", _mipmaps, quick=1),
    Dimension("sort", _sort),
    Dimension("offset", _offset),
    Dimension("stencil", _stencil),
    Dimension("bounces", _bounces, _bounces_truth),
    Dimension("light samples", _light_samples, _light_samples_truth),
    Dimension("light model", _light_model),
    Dimension("floor", lambda frame, env: [_floor_setting()]),
]


def _floor_setting() -> Setting:
    from .floor import FLOOR  # GL code: imported when a sweep is made
    return FLOOR


def settings_for(frame, *, quick: bool = False, max_samples: int = 8,
                 dimensions: list[Dimension] | None = None) -> list[Setting]:
    """The sweep for ``frame``: the project's own settings first, then every dimension's rows
    (``quick``: only the dimensions marked for it, their first rows). MSAA counts above
    ``max_samples`` (GL_MAX_SAMPLES) are left out."""
    env = Env(max_samples=max_samples)
    out = [Setting("default", "project settings")]
    for d in DIMENSIONS if dimensions is None else dimensions:
        if quick and not d.quick:
            continue
        rows = d.settings(frame, env)
        out += rows[:d.quick] if quick else rows
    return out


def truth_frame(frame, dimensions: list[Dimension] | None = None):
    """``(truth, notes)``: the frame every row's error is measured against (``frame``
    refined by each dimension that has a better ideal) and what was refined."""
    notes = []
    for d in DIMENSIONS if dimensions is None else dimensions:
        if d.truth is None:
            continue
        better = d.truth(frame)
        if better is not None:
            frame, note = better
            notes.append(note)
    return frame, notes

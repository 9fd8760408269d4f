"""Picking: which object is under a viewport pixel, found by casting the pixel's ray through
the CPU reference renderer's ray-casting structure (:class:`reference.accel.Geometry`, the
float64 triangles the GL chain draws), and the selection that follows a click.

The nearest surface the ray meets is picked, transparent ones included (what the user sees
first), except surfaces of alpha 0. A ray that meets a mirror on its front side follows the
reflection (as many bounces as ``passes.reflection.bounces``), so clicking an object seen in a
mirror picks the real object; where the reflection shows nothing, or the mirror is opaque
(alpha 1) or seen from behind, the mirror itself is picked. The triangle structure is kept
while the objects stay as they are (clicks between edits cost the cast only).
``benchmarks/bench_pick.py`` measures this against an ID render (docs/editor.md, "Picking").
"""
from __future__ import annotations

import copy

import numpy as np

from planefx.passes import frame as fr
from planefx.passes import math3d
from planefx.reference.accel import Geometry

from ..build import camera_of
from ..scene import Project
from ..state import AppState, Selection
from .edits import select
from .passes import render_frame
from .view import viewport_camera

_built: list = []  # [(objects and settings it was built from, frame, geometry)]


def _scene(project: Project):
    """(frame, geometry) of ``project``'s objects, rebuilt only when they changed."""
    key = (project.objects, project.passes.reflection, project.base_dir)
    if not _built or _built[0][0] != key:
        frame = render_frame(project, (16, 16))
        _built[:] = [(copy.deepcopy(key), frame, Geometry(frame.items, frame.scene_size))]
    return _built[0][1], _built[0][2]

__all__ = ["pixel_ray", "pick", "click_select"]


def pixel_ray(camera: fr.Camera, pos_px) -> tuple[np.ndarray, np.ndarray]:
    """``(origin, unit direction)`` of the ray through window position ``pos_px`` (x right, y
    down from the top-left corner, in pixels: pixel (i, j)'s centre is (i + ½, j + ½)),
    world space. Origin on the near plane."""
    w, h = camera.size_px
    x = 2.0 * float(pos_px[0]) / w - 1.0
    y = 1.0 - 2.0 * float(pos_px[1]) / h
    inv = np.linalg.inv(camera.clip_from_world)
    near = inv @ np.array([x, y, -1.0, 1.0])
    far = inv @ np.array([x, y, 1.0, 1.0])
    a, b = near[:3] / near[3], far[:3] / far[3]
    d = b - a
    return a, d / np.linalg.norm(d)


def _hit(geom: Geometry, frame: fr.Frame, o, d, candidates, plane: fr.Plane | None):
    """The nearest hit ``(item index, t)`` of the ray among ``candidates`` in front of
    ``plane`` (all of them when None), or None."""
    rays, t, tri, _, _ = geom.intersect(o[None], d[None], 0.0, np.inf, candidates, mode="all")
    if len(t) == 0:
        return None
    items = geom.tri_item[tri]
    keep = np.ones(len(t), dtype=bool)
    if plane is not None:
        keep &= plane.distance(o + np.outer(t, d)) > 1e-9 * frame.scene_size
    if not keep.any():
        return None
    k = int(np.argmin(np.where(keep, t, np.inf)))
    return int(items[k]), float(t[k])


def pick(project: Project, size_px, pos_px, *, camera: fr.Camera | None = None,
         hidden=frozenset()) -> str | None:
    """The name of the object seen at ``pos_px`` in a viewport of ``size_px`` through
    ``camera`` (default the project's camera) with the objects ``hidden`` left out (None: the
    background). See the module docstring."""
    frame, geom = _scene(project)
    items = frame.items
    if not items:
        return None
    o, d = pixel_ray(camera or camera_of(project.camera, size_px), pos_px)
    candidates = [k for k, it in enumerate(items)
                  if (it.alpha > 0.0 or it.mirror) and it.name not in hidden]
    reflect = frame.passes.reflection
    bounces = int(reflect.bounces) if reflect.enabled else 0
    hit = _hit(geom, frame, o, d, candidates, None)
    picked = None if hit is None else hit[0]
    for _ in range(bounces):
        if hit is None:
            break
        k, t = hit
        it = items[k]
        p = o + t * d
        if not it.mirror or it.alpha >= 1.0 or it.plane is None or float(it.plane.normal @ d) >= 0:
            break
        n = it.plane.normal
        o, d = p, d - 2.0 * float(d @ n) * n
        hit = _hit(geom, frame, o, d, [c for c in candidates if c != k], it.plane)
        if hit is not None:
            picked = hit[0]
    return None if picked is None else items[picked].name


def click_select(state: AppState, pos_px, *, add: bool = False) -> str | None:
    """A click in the viewport at ``pos_px``: select the object there (``add``: Shift, toggle
    it in the selection); a click on the background selects nothing (with ``add``: keeps the
    selection). Returns the picked name."""
    name = pick(state.project, state.view.size_px, pos_px, camera=viewport_camera(state),
                hidden=state.view.hidden)
    if name is not None:
        select(state, "object", name, add=add)
    elif not add:
        select(state, None)
    n = len(state.selection.objects)
    state.status = (f"selected {name}" if name is not None and n == 1 else
                    f"{n} objects selected" if n else "nothing selected")
    return name


def box_select(state: AppState, box, *, add: bool = False) -> list[str]:
    """Select the objects whose world bounding box's centre is seen inside ``box`` (two
    corners in viewport pixels), hidden ones left out; ``add``: keep the selection too.
    Returns the names boxed."""
    (x0, y0), (x1, y1) = box
    lo, hi = (min(x0, x1), min(y0, y1)), (max(x0, x1), max(y0, y1))
    frame, _ = _scene(state.project)
    items = [it for it in frame.items if it.name not in state.view.hidden]
    names = []
    if items:
        centres = [(it.bounds[0] + it.bounds[1]) / 2.0 for it in items]
        cam = viewport_camera(state)
        pts, front = math3d.project_to_pixels(centres, cam.clip_from_world, cam.size_px)
        names = [it.name for it, p, ok in zip(items, pts, front)
                 if ok and lo[0] <= p[0] <= hi[0] and lo[1] <= p[1] <= hi[1]]
    keep = list(state.selection.objects) if add else []
    chosen = keep + [n for n in names if n not in keep]
    active = names[0] if names else (keep[0] if keep else None)
    state.selection = (Selection("object", active, tuple(n for n in chosen if n != active))
                       if active is not None else Selection())
    state.field_errors.clear()
    n = len(state.selection.objects)
    state.status = f"box: {n} object{'s' if n != 1 else ''} selected"
    state.changed()
    return names

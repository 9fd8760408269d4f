"""The reflection pass: planar mirrors by the reflection matrix, clipped by the stencil buffer,
mirrors in mirrors up to ``passes.reflection.bounces`` deep (SPEC §3 and "Extensions"; eq. 2 of
the seed; docs/reflection.md).

It runs first (``before = ("opaque",)``), as in the seed: the reflected scene is drawn into an
empty frame, then the mirror is blended over it, then the real scene is drawn around and in
front of it. For each mirror seen from its front side, with alpha < 1 and on screen, inside the
mirror's screen rectangle (scissor):

1. mark the mirror where it is in front of what is already there (nothing, or an earlier
   mirror): drawn flat with colour and depth writes off, depth "<", raising the stencil's
   mirror level (:data:`~passes.base.STENCIL_LEVEL_BITS`) from 0 to 1;
2. only where an earlier mirror's rectangle overlaps this one: inside the mark, colour back to
   the background and depth to far (the first mirror needs no reset: the frame was just
   cleared);
3. draw the scene again through ``view_from_world · R`` (R = :func:`math3d.reflection_matrix`
   of the mirror plane): every pass with ``in_reflections`` (opaque, shadow, transparent), the
   mirror itself excluded, only what lies on the mirror's front side (clip plane), confined to
   the mark; items that cannot show in the mirror are left out (:meth:`ReflectionPass.unseen`).
   The world is not moved, so lights stay where they are; the front face flips
   because det R = −1 (:meth:`View.confine`);
4. draw the mirror over it with its own shading and alpha, C = a·C_mirror + (1 − a)·C_reflected,
   depth func "always" inside the mark (so the mirror's depth is what the real scene is then
   tested against), lowering the level back to 0 as it goes.

The mirror is then final in this view (``rc.resolve``): the opaque pass does not draw it again
(the floor is lit once), the passes after it (shadows, fog) still see it. Mirrors the pass does
not reflect are drawn by the opaque pass with their own colour.

Mirrors in mirrors: a view of level k < bounces (seen through k mirrors) is itself a view this
pass reflects in, before step 3 draws its scene: the same four steps, through that view,
confined to its level (the stencil's level field == k), marking level k + 1. So every level
draws the reflections it holds first, then its own scene, exactly as the real view does; at
the last level mirrors show their own shaded colour. A mirror not visible inside the
reflection it would be seen in is skipped without a draw (its region, :mod:`passes.regions`,
misses the view's, it lies wholly behind the view's clip plane, or it faces away); where the
regions cannot tell and at least two more bounces would be drawn inside it, an occlusion query
on its mark skips the rest when the mark is empty (:attr:`ReflectionPass.occlusion_query`).
``--stats`` says per bounce how many views were drawn and why others were skipped.

The real view's plan and each reflection's views (with the items it cannot show) are kept by
value for the next frame (:mod:`passes.memo`): the Views of an unchanged scene are the same
objects from frame to frame, and so are their own caches (confined states, keys).

With ``passes.reflection.stencil_clip`` off, step 3 is neither confined to the mark nor
scissored, so the reflected scene spills outside the mirror (SPEC §5).
"""
from __future__ import annotations

import ctypes
from dataclasses import dataclass, field, replace

import numpy as np

from . import gl, math3d, regions
from .base import (STENCIL_LEVEL_BITS, STENCIL_LEVELS, Pass, RenderContext, View,
                   bounding_rect, intersect_rects)
from .builtin_settings import MAX_BOUNCES, ReflectionSettings
from .frame import DrawItem, Frame, Plane, box_corners
from .glstate import BLEND_ALPHA, GLState, Stencil
from .memo import Memo
from .rules import mirror_faces_eye, plane_of
from .shadow_removal import fast_path

REASON_NO_MIRRORS = "no mirrors"
REASON_OPAQUE = "mirror alpha is 1 (its own colour hides the reflection)"
REASON_OFF_SCREEN = "mirror is off screen"
REASON_OUTSIDE = "not visible inside the reflection"
REASON_HIDDEN = "hidden inside the reflection (occlusion query)"
REASON_NOTHING_INSIDE = "no mirror visible inside a reflection"

_NO_COLOR = (False,) * 4
_NOWHERE = np.zeros((0, 2))  # the region of a mirror that covers no pixel


def _flip(level: int) -> int:
    """The level field's bit that differs between ``level`` − 1 and ``level``."""
    return STENCIL_LEVELS[level - 1] ^ STENCIL_LEVELS[level]


def _field(level: int, **kw) -> Stencil:
    """Pass where the level field holds ``level`` (INVERT of the changing bit on pass)."""
    return Stencil("==", STENCIL_LEVELS[level], STENCIL_LEVEL_BITS, **kw)


#: per level k (1 … MAX_BOUNCES) of the mirror's reflection, index k:
#: 1. mark it where the field is k − 1 and the mirror is in front; only the field changes
MARK = (None, *(GLState(depth_write=False, color_write=_NO_COLOR,
                        stencil=_field(k - 1, pass_="invert", write_mask=_flip(k)))
                for k in range(1, MAX_BOUNCES + 1)))
#: 2. (over an earlier mirror only) inside the mark: colour to the background, depth to far
RESET = (None, *(GLState(depth_func="always", stencil=_field(k, write_mask=0))
                 for k in range(1, MAX_BOUNCES + 1)))
#: 4. the mirror over its reflection, its depth written, the field back to k − 1
RESOLVE = (None, *(GLState(depth_func="always", blend=BLEND_ALPHA,
                           stencil=_field(k, pass_="invert", write_mask=_flip(k)))
                   for k in range(1, MAX_BOUNCES + 1)))


#: mirror plane (its vec4's bytes) -> its reflection matrix R, R's 3x3 part and its
#: translation, for the views of every frame
_REFLECTIONS: dict[bytes, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}


def _reflection_of(plane: Plane) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`math3d.reflection_matrix` R of ``plane``, ``R[:3, :3]`` and ``R[:3, 3]`` (kept by
    value: a moving camera's frames reflect in the same mirrors; at most 256 kept)."""
    key = plane.vec4.tobytes()
    hit = _REFLECTIONS.get(key)
    if hit is None:
        if len(_REFLECTIONS) >= 256:
            _REFLECTIONS.clear()
        r = math3d.reflection_matrix(plane.point, plane.normal)
        r.flags.writeable = False
        hit = _REFLECTIONS[key] = (r, r[:3, :3], r[:3, 3])
    return hit


#: (mirror plane, items, exclusions) -> what of ReflectionPass.unseen no view changes
_BEHIND: dict[tuple, tuple] = {}


def _behind_mirror(frame: Frame, plane: Plane, exclude: frozenset):
    """``(names, indices)``: the names of the items whose world bounding boxes lie wholly
    behind ``plane``, and the indices of the others not in ``exclude``. Kept by value (a
    moving camera's reflections ask again; at most 64 kept)."""
    key = (plane.vec4.tobytes(), frame.items_key, exclude)
    hit = _BEHIND.get(key)
    if hit is None:
        behind = (box_corners(frame.items) @ plane.vec4 < 0.0).all(axis=1).tolist()
        if len(_BEHIND) >= 64:
            _BEHIND.clear()
        hit = _BEHIND[key] = (
            frozenset(it.name for it, b in zip(frame.items, behind) if b),
            [i for i, it in enumerate(frame.items) if not behind[i] and it.name not in exclude])
    return hit


def label(view: View, name: str) -> str:
    """``'B'`` for a mirror of the real view, ``'B' in 'A'`` for B seen in A's reflection."""
    return " in ".join(repr(n) for n in (name, *reversed(view.mirrors)))


@dataclass
class Bounce:
    """What one bounce (the reflections of level k) drew in the last frame: ``views`` drawn,
    and ``skipped``: (label, reason) of the mirrors it did not reflect."""

    views: int = 0
    skipped: list[tuple[str, str]] = field(default_factory=list)

    def text(self, k: int) -> str:
        """``bounce k: 2 views, 1 skipped (reason: 'A' in 'B')`` (at most 3 names a reason)."""
        by: dict[str, list[str]] = {}
        for name, why in self.skipped:
            if name not in by.setdefault(why, []):
                by[why].append(name)
        detail = "; ".join(f"{why}: {', '.join(names[:3])}" + (", …" if len(names) > 3 else "")
                           for why, names in by.items())
        if not self.views and k > 1:
            return f"bounce {k}: skipped, {REASON_NOTHING_INSIDE}" + (
                f" ({detail})" if detail else "")
        head = f"bounce {k}: {self.views} view{'s' if self.views != 1 else ''}"
        n = sum(len(v) for v in by.values())
        return head + (f", {n} skipped ({detail})" if n else "")


class ReflectionPass(Pass):
    name = "reflection"
    Settings = ReflectionSettings
    before = ("opaque",)

    #: the draw states of steps 1, 2 and 4 per level (class data: a test's variant overrides them)
    mark_states, reset_states, resolve_states = MARK, RESET, RESOLVE
    #: when a mirror's mark is counted by an occlusion query, to skip the rest if it is empty:
    #: "pays" where the regions cannot tell (the mirror's region lies inside that of a mirror
    #: resolved before it at its level, or is thinner than :attr:`thin_px` per level: only
    #: margins, maybe) and at least :attr:`query_depth` more bounces would be drawn inside
    #: it; "always", or "never". Reading the result waits for the rasterizer, which on
    #: llvmpipe costs about what an empty reflection of one level does (docs/reflection.md,
    #: "Cost")
    occlusion_query = "pays"
    query_depth = 2
    thin_px = 4.0
    #: False: mirrors not visible inside a reflection are drawn anyway (to measure the skips)
    skip_unseen = True

    def __init__(self) -> None:
        super().__init__()
        self._query = gl.GLuint(0)
        #: per bounce (index 0: bounce 1) what the last frame drew and skipped
        self.bounce_reports: list[Bounce] = []
        #: the real view's plan, and the views of each reflection, by value (an unchanged
        #: scene's frames repeat them; the Views keep their own caches)
        self._memo = Memo()

    def setup(self, rc: RenderContext) -> None:
        if not self._query.value:
            gl.glGenQueries(1, ctypes.byref(self._query))

    def release(self) -> None:
        if self._query.value:
            gl.glDeleteQueries(1, ctypes.byref(self._query))
            self._query = gl.GLuint(0)

    def plan(self, frame: Frame, view: View, region: np.ndarray | None = None):
        """``(work, notes)``: work is ``[(mirror, plane, scissor rect, region)]`` for the
        mirrors to reflect through ``view`` (the real view or a reflection), notes ``(label,
        reason)`` of the other mirrors (not the one ``view`` is seen in). In a reflection,
        ``region`` is the polygon its pixels lie in (:mod:`passes.regions`), and each mirror's
        region is its part of it; in the real view the regions are made when needed (None)."""
        work, notes = [], []
        inside = view.mirrors[-1] if view.mirrors else None
        for item in frame.items:
            if not item.mirror or item.name == inside:
                continue
            if not item.see_through:
                notes.append((label(view, item.name), REASON_OPAQUE))
                continue
            if not view.draws(item) and self.skip_unseen:
                notes.append((label(view, item.name), REASON_OUTSIDE))
                continue
            plane = item.plane if item.plane is not None else Plane(*plane_of(item))
            ok, why = mirror_faces_eye(plane, view.eye, frame.scene_size)
            if not ok:
                notes.append((label(view, item.name), why))
                continue
            if inside is None:
                rect, poly = view.item_rect(item), None
                if rect is None:
                    notes.append((label(view, item.name), REASON_OFF_SCREEN))
                    continue
            elif self.skip_unseen:
                poly = regions.seen(view, item, region)
                rect = None if poly is None else intersect_rects(
                    view.scissor, regions.rect(poly, view.size_px))
                if rect is None or not (rect[2] and rect[3]):
                    notes.append((label(view, item.name), REASON_OUTSIDE))
                    continue
            else:
                rect, poly = view.scissor or (0, 0, *view.size_px), region
            work.append((item, plane, rect, poly))
        return work, notes

    def skip_reason(self, frame: Frame) -> str | None:
        if not any(it.mirror for it in frame.items):
            self.bounce_reports = []
            return REASON_NO_MIRRORS
        view = View.of_frame(frame)
        key = ("plan", view.key, self.skip_unseen, frame.scene_size,
               *[(i, it.key) for i, it in enumerate(frame.items) if it.mirror])
        kept = self._memo.get(key)
        if kept is None:  # kept by index: no item of an old frame is held
            work, notes = self.plan(frame, view)
            index = {id(it): i for i, it in enumerate(frame.items)}
            kept = self._memo.put(key, ([(index[id(m)], *rest) for m, *rest in work], notes))
        work = [(frame.items[i], *rest) for i, *rest in kept[0]]
        notes = kept[1]
        self._planned = (frame, view, (work, notes))  # draw() comes next, for the same frame
        if work:
            return None
        self.bounce_reports = []
        return "; ".join(f"{n}: {why}" for n, why in notes)

    def draw(self, rc: RenderContext, frame: Frame, view: View) -> None:
        self._memo.start(rc)  # this frame's and the last one's plans and views
        planned, self._planned = getattr(self, "_planned", None), None
        if planned is not None and planned[0] is frame and planned[1] is view:
            work, notes = planned[2]
        else:
            work, notes = self.plan(frame, view)
        self._levels = (view.level, min(frame.passes.reflection["bounces"], MAX_BOUNCES))
        self.bounce_reports = [Bounce() for _ in range(max(0, self._levels[1] - view.level))]
        if not self.bounce_reports:
            return
        if len(self.bounce_reports) == 1:  # one bounce: the notes as they always were
            for n, why in notes:
                rc.note(f"{n}: {why}")
            self._reflect(rc, frame, view, work, notes)
            return
        start = len(rc.notes)  # the bounces first, then the notes of the passes inside
        self._reflect(rc, frame, view, work, notes)
        rc.notes[start:start] = [b.text(k) for k, b in enumerate(self.bounce_reports,
                                                                 start=view.level + 1)]

    def _reflect(self, rc: RenderContext, frame: Frame, view: View, work, notes) -> None:
        """Steps 1–4 for each mirror of ``work`` seen through ``view``, and inside each
        reflection, while it is not the last bounce, the mirrors seen there."""
        level = view.level + 1  # of the reflections drawn here
        first, last = self._levels
        tally = self.bounce_reports[level - 1 - first]
        tally.skipped += notes
        clip = frame.passes.reflection["stencil_clip"]
        query = clip and self.skip_unseen and self.occlusion_query != "never" and (
            self.occlusion_query == "always" or last - level >= self.query_depth)
        done: list[tuple[int, int, int, int]] = []  # rectangles of the mirrors resolved so far
        shown: list[np.ndarray] = []  # and their regions
        # the pass tests and sets the level field itself: not confined by the view's stencil
        free = view if view.stencil_require == (0, 0) else (
            self._memo.get(("free", view.key)) or self._memo.put(
                ("free", view.key), view.derived(stencil_require=(0, 0))))
        for mirror, plane, rect, poly in work:
            key = ("views", view.key, mirror.key, rect, clip, frame.items_key)
            views = self._memo.get(key)
            if views is None:
                sub = self.mirrored_view(view, mirror, plane, rect if clip else None)
                views = self._memo.put(key, (
                    free.derived(scissor=intersect_rects(view.scissor, rect)),
                    sub.derived(exclude=sub.exclude | self.unseen(frame, sub))))
            here, sub = views
            overlaps = [r for r in (intersect_rects(rect, d) for d in done) if r[2] and r[3]]
            region = self._region(view, mirror, poly) if query or level < last else None
            ask = query and (self.occlusion_query == "always" or self._may_be_empty(
                region, level, shown))
            rc.apply(self.mark_states[level], here)
            if ask:
                gl.glBeginQuery(gl.ANY_SAMPLES_PASSED, self._query)
            rc.painter.draw(mirror, here, flat=(0.0, 0.0, 0.0, 0.0))
            if ask:
                gl.glEndQuery(gl.ANY_SAMPLES_PASSED)
                gl.glFlush()  # the rasterizer counts while the reflection is planned
            inner = self.plan(frame, sub, region) if level < last else None
            if ask and not self._any_samples():
                tally.skipped.append((label(view, mirror.name), REASON_HIDDEN))
                rc.resolve(view, mirror.name)  # no pixel of it can show in this view
                continue
            overlap = bounding_rect(overlaps)
            if overlap is not None:
                rc.apply(self.reset_states[level], free.derived(scissor=overlap))
                rc.painter.fill((*np.asarray(frame.background, dtype=np.float64)[:3].tolist(),
                                 1.0), depth=1.0)
            tally.views += 1
            if inner is not None:
                self._reflect(rc, frame, sub, *inner)
            rc.draw_scene(frame, sub)
            if (frame.physical and mirror.receiver and "shadow" in rc.running
                    and not fast_path(frame, mirror)):
                # a polished floor: its depth and level now, its colour (with the light
                # its points receive) from the shadow pass, blended then
                rc.apply(replace(self.resolve_states[level], color_write=_NO_COLOR), here)
                rc.painter.draw(mirror, here, flat=(0.0, 0.0, 0.0, 0.0))
                rc.defer(view, mirror.name)
            else:
                rc.apply(self.resolve_states[level], here)
                rc.painter.set_lights(frame, view)
                rc.painter.draw(mirror, here)
            rc.resolve(view, mirror.name)
            done.append(rect)
            if region is not None:
                shown.append(region)

    def _may_be_empty(self, region: np.ndarray, level: int, shown: list[np.ndarray]) -> bool:
        """Can a mirror's mark be empty although its region is not: the region lies inside one
        of a mirror resolved before it (which may hide it), or it is so thin that it may be
        only its margins? (Otherwise the region holds pixels the mark covers.)"""
        if len(region) < 3 or regions.thickness(region) <= self.thin_px * level:
            return True
        return any(regions.holds(r, region) for r in shown)

    def _region(self, view: View, mirror: DrawItem, poly) -> np.ndarray:
        """The region of ``mirror``'s reflection: ``poly`` from the plan, or for a mirror of
        the real view (None) its outline on screen."""
        if poly is not None:
            return poly
        screen = regions.screen(view.size_px)
        if not self.skip_unseen:
            return screen
        poly = regions.seen(view, mirror, screen)
        return _NOWHERE if poly is None else poly

    def _any_samples(self) -> bool:
        """The result of the last occlusion query (waits for it)."""
        result = gl.GLuint(0)
        gl.glGetQueryObjectuiv(self._query, gl.QUERY_RESULT, ctypes.byref(result))
        return bool(result.value)

    @staticmethod
    def unseen(frame: Frame, sub: View) -> set[str]:
        """Names of the items ``sub`` (a mirrored view) cannot show, by their world bounding
        boxes: wholly behind the mirror plane, or (with a scissor) mirrored wholly outside the
        mirror's screen rectangle. They are not drawn in the reflection (they still cast
        shadows there: the shadow pass takes its casters from the whole frame)."""
        behind, ask = _behind_mirror(frame, sub.clip_plane, sub.exclude)
        out = set(behind)
        if sub.scissor is not None and ask:  # the others but those ``sub`` leaves out already
            # a box whose centre shows inside the scissor is seen there (no rectangle needed)
            others = [it for it in (frame.items[i] for i in ask)
                      if not sub.shows_inside(it.box_centre, sub.scissor)]
            for it, r in zip(others, sub.box_rects(others)):
                if r is None or 0 in intersect_rects(r, sub.scissor)[2:]:
                    out.add(it.name)
        return out

    @staticmethod
    def mirrored_view(view: View, mirror: DrawItem, plane: Plane, rect=None) -> View:
        """``view`` seen in ``mirror``: ``view_from_world · R``, the eye reflected, keeping only
        the mirror plane's front side (only the last mirror's plane clips: SPEC), without the
        mirror, one level deeper. With ``rect`` (x, y, w, h pixels, the mirror's screen
        rectangle) confined to it and to the mirror's stencil level; without, not confined at
        all (stencil clipping off)."""
        r, r3, t = _reflection_of(plane)
        eye = r3.dot(np.asarray(view.eye, dtype=np.float64)) + t  # (.dot: as @, cheaper)
        level = view.level + 1
        return view.derived(view_from_world=view.view_from_world.dot(r), eye=eye,
                            mirrored=not view.mirrored, clip_plane=plane,
                            stencil_require=((STENCIL_LEVELS[level], STENCIL_LEVEL_BITS)
                                             if rect is not None else (0, 0)),
                            scissor=rect, exclude=frozenset({mirror.name}),
                            mirrors=(*view.mirrors, mirror.name))

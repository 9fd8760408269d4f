"""The reflection pass: planar mirrors by the reflection matrix, clipped by the stencil buffer
(SPEC §3; eq. 2 of the seed; docs/reflection.md).

It runs first (``before = ("opaque",)``), as in the seed: the reflected scene is drawn into an
empty frame, then the mirror is blended over it, then the real scene is drawn around and in
front of it. For each mirror seen from its front side, with alpha < 1 and on screen, inside the
mirror's screen rectangle (scissor):

1. mark ``STENCIL_MIRROR_BIT`` where the mirror is in front of what is already there (nothing,
   or an earlier mirror): the mirror drawn flat with colour and depth writes off, depth "<";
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
   tested against), clearing the mark as it goes.

The mirror is then final in this view (``rc.resolve``): the opaque pass does not draw it again
(the floor is lit once), the passes after it (shadows, fog) still see it. Mirrors the pass does
not reflect are drawn by the opaque pass with their own colour. Real objects in front of a
mirror are drawn later over the reflection; where they hide it, its fill was wasted, which
costs less than drawing the real scene twice.

One bounce: this pass is not ``in_reflections``, so a mirror seen in a mirror shows its own
shaded colour. With ``passes.reflection.stencil_clip`` off, step 3 is neither confined to the
mark nor scissored, so the reflected scene spills outside the mirror (SPEC §5).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from . import math3d
from .base import (STENCIL_MIRROR_BIT, Pass, RenderContext, View, bounding_rect,
                   intersect_rects)
from .frame import DrawItem, Frame, Plane, box_corners
from .glstate import BLEND_ALPHA, GLState, Stencil
from .rules import mirror_faces_eye, plane_of
from .settings import Field, PassSettings

BIT = STENCIL_MIRROR_BIT


class ReflectionSettings(PassSettings):
    """Planar reflections (SPEC §3)."""

    stencil_clip: bool = Field(True, help="confine the reflection to the mirror's visible "
                                          "pixels (off: it spills outside, SPEC §5)")
    bounces: int = Field(1, ge=1, le=4, help="reflections a ray may take: mirrors seen in "
                                             "mirrors reflect again up to this depth")
REASON_NO_MIRRORS = "no mirrors"
REASON_OPAQUE = "mirror alpha is 1 (its own colour hides the reflection)"
REASON_OFF_SCREEN = "mirror is off screen"


class ReflectionPass(Pass):
    name = "reflection"
    Settings = ReflectionSettings
    before = ("opaque",)

    #: 1. mark the mirror where it is in front; nothing but the stencil bit is written
    mark_state = GLState(depth_write=False, color_write=(False,) * 4,
                         stencil=Stencil("always", BIT, BIT, pass_="replace", write_mask=BIT))
    #: 2. (over an earlier mirror only) inside the mark: colour to the background, depth to far
    reset_state = GLState(depth_func="always",
                          stencil=Stencil("==", BIT, BIT, write_mask=0))
    #: 4. the mirror over its reflection, its depth written, the mark cleared
    resolve_state = GLState(depth_func="always", blend=BLEND_ALPHA,
                            stencil=Stencil("==", BIT, BIT, pass_="zero", write_mask=BIT))

    def plan(self, frame: Frame, view: View):
        """``(work, notes)``: work is ``[(mirror, plane, scissor rect)]`` for the mirrors to
        reflect through ``view``, notes the reasons the other mirrors are skipped."""
        work, notes = [], []
        for item in frame.items:
            if not item.mirror:
                continue
            if item.alpha >= 1.0:
                notes.append(f"{item.name!r}: {REASON_OPAQUE}")
                continue
            plane = item.plane if item.plane is not None else Plane(*plane_of(item))
            ok, why = mirror_faces_eye(plane, view.eye, frame.scene_size)
            if not ok:
                notes.append(f"{item.name!r}: {why}")
                continue
            rect = view.screen_rect(item.world_positions)
            if rect is None:
                notes.append(f"{item.name!r}: {REASON_OFF_SCREEN}")
                continue
            work.append((item, plane, rect))
        return work, notes

    def skip_reason(self, frame: Frame) -> str | None:
        if not any(it.mirror for it in frame.items):
            return REASON_NO_MIRRORS
        view = View.of_frame(frame)
        work, notes = self.plan(frame, view)
        self._planned = (frame, view, (work, notes))  # draw() comes next, for the same frame
        return None if work else "; ".join(notes)

    def draw(self, rc: RenderContext, frame: Frame, view: View) -> None:
        planned, self._planned = getattr(self, "_planned", None), None
        if planned is not None and planned[0] is frame and planned[1] is view:
            work, notes = planned[2]
        else:
            work, notes = self.plan(frame, view)
        for n in notes:
            rc.note(n)
        clip = frame.passes.reflection.stencil_clip
        bg = (*(float(c) for c in frame.background[:3]), 1.0)
        done: list[tuple[int, int, int, int]] = []  # rectangles of the mirrors resolved so far
        for mirror, plane, rect in work:
            here = replace(view, scissor=intersect_rects(view.scissor, rect))
            rc.apply(self.mark_state, here)
            rc.painter.draw(mirror, here, flat=(0.0, 0.0, 0.0, 0.0))
            overlap = bounding_rect([r for r in (intersect_rects(rect, d) for d in done)
                                 if r[2] and r[3]])
            if overlap is not None:
                rc.apply(self.reset_state, replace(view, scissor=overlap))
                rc.painter.fill(bg, depth=1.0)
            sub = self.mirrored_view(view, mirror, plane, rect if clip else None)
            sub = replace(sub, exclude=sub.exclude | self.unseen(frame, sub))
            rc.draw_scene(frame, sub)
            rc.apply(self.resolve_state, here)
            rc.painter.set_lights(frame, view)
            rc.painter.draw(mirror, here)
            rc.resolve(view, mirror.name)
            done.append(rect)

    @staticmethod
    def unseen(frame: Frame, sub: View) -> set[str]:
        """Names of the items ``sub`` (a mirrored view) cannot show, by their world bounding
        boxes: wholly behind the mirror plane, or (with a scissor) mirrored wholly outside the
        mirror's screen rectangle. They are not drawn in the reflection (they still cast
        shadows there: the shadow pass takes its casters from the whole frame)."""
        corners = box_corners(frame.items)
        behind = (corners @ sub.clip_plane.vec4 < 0.0).all(axis=1)
        rects = sub.screen_rects(corners[..., :3]) if sub.scissor is not None else None
        out = set()
        for i, it in enumerate(frame.items):
            if behind[i]:
                out.add(it.name)
            elif rects is not None:
                r = rects[i]
                if r is None or 0 in intersect_rects(r, sub.scissor)[2:]:
                    out.add(it.name)
        return out

    @staticmethod
    def mirrored_view(view: View, mirror: DrawItem, plane: Plane, rect=None) -> View:
        """``view`` seen in ``mirror``: ``view_from_world · R``, the eye reflected, keeping only
        the mirror plane's front side, without the mirror. With ``rect`` (x, y, w, h pixels,
        the mirror's screen rectangle) confined to it and to the mirror's stencil mark;
        without, not confined at all (stencil clipping off)."""
        r = math3d.reflection_matrix(plane.point, plane.normal)
        eye = r[:3, :3] @ np.asarray(view.eye, dtype=np.float64) + r[:3, 3]
        return replace(view, view_from_world=view.view_from_world @ r, eye=eye,
                       mirrored=not view.mirrored, clip_plane=plane,
                       stencil_require=(BIT, BIT) if rect is not None else (0, 0),
                       scissor=rect, exclude=view.exclude | {mirror.name})


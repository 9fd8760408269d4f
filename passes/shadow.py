"""The shadow pass: projected planar shadows (SPEC §2, eq. 3 of the seed; docs/shadows.md).

For every receiver (an item with ``receiver``, plane n·x + d = 0, front side n·x + d > 0) and
every light in file order that casts onto it, inside the screen rectangle that holds the
shadows of its casters (scissor):

1. *mark*: redraw the receiver with colour and depth writes off and depth test "<=" (the
   painter's invariant ``gl_Position`` hits the opaque pass's depths exactly), setting
   :data:`MARK` in the stencil where it is visible; with ``stencil_clip`` off, mark every pixel
   instead (shadows then hang over the receiver's edge, still blended once);
2. *cast*: draw every shadow caster (transparent ones too, not the receiver itself) through
   ``S · world_from_local``, S = :func:`math3d.shadow_matrix`, as the flat colour
   (``shadow.color``, ``shadow.alpha``) blended with eq. 1; depth test "<" without depth
   writes, so the coplanar shadow needs the stitching polygon offset (negative: towards the
   viewer) to win against the receiver; stencil "== MARK" with op zero on pass, so each pixel
   is darkened at most once per light (no double blending where shadows overlap). Casters are
   clipped to the slab between the receiver plane and the light (``gl_ClipDistance``), so
   what lies behind the receiver or beyond the light casts nothing (no anti-shadows: the
   projected w' = n·(L − x) of a point light is negative beyond it).

An area light (SPEC "Soft shadows": a radius or an angle) goes to :mod:`passes.soft_shadow`
instead: the same mark, then all its samples' shadows counted per pixel in one draw, and one
blend with a_s·f; a light without a radius or an angle takes exactly the steps above.
In the physical light model a receiver goes to :mod:`passes.shadow_removal` (the same three
steps, the blocked light taken away) where that is exact, else to :mod:`passes.visibility`;
the stats say which and why.

After its lights, the receiver's mark is cleared (a stencil clear of :data:`MARK` inside the
rectangle of its marks): the pass leaves the stencil bits it owns
(:data:`~passes.base.STENCIL_SHADOW_BITS`) at 0. Only the stencil funcs "always" and "==" are
used, so the reflection pass can confine the whole pass to a mirror (``in_reflections``).

Skipped, with the reason in stats: no receivers, no casters, no lights, a light on a
receiver's plane (within 1e-6 of the scene size), behind it or (directional) parallel to it,
a receiver seen from behind or edge-on, a transparent receiver (not supported), a caster
wholly behind the receiver or beyond the light, a caster whose shadow falls outside the view.
"""
from __future__ import annotations

import functools

import numpy as np

from . import gl, math3d, topology
from .area_light import physical_samples, sample_lights
from .base import STENCIL_SHADOW_BITS, Pass, RenderContext, View, bounding_rect
from .builtin_settings import ShadowSettings, StitchingOffset  # noqa: F401 (re-exported)
from .frame import DrawItem, Frame, Light
from .glstate import BLEND_ALPHA, GLState, Stencil, changed
from .memo import Memo
from .rules import ON_PLANE_REL, light_casts_on, plane_of
from .shadow_geometry import (caster_boxes, extents_in, shadow_about, shadow_corners,
                              slab_planes)
from .shadow_removal import CHECK, LightRemoval, removal_factors
from .soft_shadow import SoftShadows
from .visibility import PhysicalShadows, factors


#: The stencil bit (one of STENCIL_SHADOW_BITS) marking "receiver pixel not yet darkened by
#: this light".
MARK = 0x01 & STENCIL_SHADOW_BITS
#: physical light: "a shadow reaches this receiver pixel" (:mod:`passes.visibility`)
TOUCHED = 0x02 & STENCIL_SHADOW_BITS

_NO_COLOR = (False, False, False, False)


def _cover_state(*, on_receiver: bool, op: str) -> GLState:
    """Stencil-only draw writing ``op`` into :data:`MARK`: on the receiver's visible pixels
    (depth "<=", redrawn receiver) or, with ``on_receiver`` False, on every pixel (a fill)."""
    return GLState(depth_test=on_receiver, depth_func="<=", depth_write=False,
                   color_write=_NO_COLOR,
                   stencil=Stencil("always", MARK, 0xFF, pass_=op, write_mask=MARK))


MARK_RECEIVER = _cover_state(on_receiver=True, op="replace")
MARK_ALL = _cover_state(on_receiver=False, op="replace")
#: the state of the stencil clear that takes :data:`MARK` back to 0 (its write mask, with the
#: box as scissor): only the receiver's pixels hold it, so a clear does what redrawing the
#: receiver with "zero" did, without a draw
CLEAR_MARK = _cover_state(on_receiver=False, op="zero")


@functools.lru_cache(maxsize=64)
def caster_state(offset: tuple[float, float] | None) -> GLState:
    """The blended shadow draw: only where :data:`MARK` is set, clearing it (blend once); one
    object per offset (the tracker and the views' confined states then compare by identity)."""
    return GLState(depth_func="<", depth_write=False, blend=BLEND_ALPHA,
                   stencil=Stencil("==", MARK, MARK, pass_="zero", write_mask=MARK),
                   polygon_offset=offset, clip_distances=3)


def _light_label(light: Light, index: int) -> str:
    return light.name or f"light {index}"


class ShadowPass(Pass):
    name = "shadow"
    Settings = ShadowSettings
    after = ("opaque",)  # after the surfaces it darkens (the reflection pass runs before opaque)
    in_reflections = True

    def __init__(self) -> None:
        super().__init__()
        self._soft = SoftShadows(MARK)
        self._physical = PhysicalShadows(MARK, TOUCHED)
        self._removal = LightRemoval(MARK)
        self._plans = Memo()  # ShadowPass._plan by view, receiver, light, casters; 2 frames
        self._lit = Memo()  # what of a plan no view changes (_light_plan), 2 frames
        self._skip: tuple | None = None  # (what skip_reason depends on, its answer)

    def setup(self, rc: RenderContext) -> None:
        self._soft.setup(rc.ctx)
        self._physical.setup(rc.ctx)
        self._removal.setup(rc.ctx)

    def release(self) -> None:
        self._soft.release()
        self._physical.release()
        self._removal.release()

    def skip_reason(self, frame: Frame) -> str | None:
        key = (frame.physical, frame.items_key, *[light.key for light in frame.lights])
        if self._skip is None or self._skip[0] != key:  # no view in it: a moving camera's
            self._skip = (key, self._skip_reason(frame))  # frames repeat it
        return self._skip[1]

    @staticmethod
    def _skip_reason(frame: Frame) -> str | None:
        """:meth:`skip_reason` worked out (from the items, the lights and the light model)."""
        receivers = [it for it in frame.items if it.receiver]
        if not receivers:
            return "no shadow receivers"
        if not frame.lights:
            return "no lights"
        if not any(c.casts_shadow and c is not r for r in receivers for c in frame.items):
            return "no shadow casters"
        why = []
        for r in receivers:
            for i, light in enumerate(frame.lights):
                ok, reason = light_casts_on(plane_of(r), light, frame.scene_size)
                if ok or light.area and any(light_casts_on(plane_of(r), s, frame.scene_size)[0]
                                            for s in (physical_samples(light, plane_of(r)[0])
                                                      if frame.physical
                                                      else sample_lights(light))):
                    return None
                why.append(f"{r.name}/{_light_label(light, i)}: {reason}")
        return "no light in front of a receiver (" + "; ".join(why) + ")"

    def draw(self, rc: RenderContext, frame: Frame, view: View) -> None:
        # physical light: polished floors whose colour the reflection pass left to this pass
        pending = set(rc.deferred(view)) if frame.physical else set()
        if not pending and not any(r.receiver and view.draws(r) for r in frame.items):
            return  # (a reflection in a floor that is the only receiver)
        settings = frame.passes.shadow  # by item: a Settings attribute goes through __getattr__
        clip = settings["stencil_clip"]
        so = settings["stitching_offset"]
        offset = (float(so["factor"]), float(so["units"])) if so["enabled"] else None
        cast = caster_state(offset)
        flat = (*(float(c) for c in settings["color"][:3]), float(settings["alpha"]))
        size = frame.scene_size
        self._plans.start(rc)
        self._lit.start(rc)
        for r in frame.items:
            if not r.receiver or not view.draws(r):
                continue
            if r.transparent:
                rc.note(f"{r.name}: transparent receivers get no shadows")
                continue
            n, d = plane_of(r)
            (nx, ny, nz), (ex, ey, ez) = n.tolist(), view.eye_xyz
            eye_dist = nx * ex + ny * ey + nz * ez + d  # n·eye + d in Python floats
            if eye_dist <= ON_PLANE_REL * size:
                side = "edge-on" if abs(eye_dist) <= ON_PLANE_REL * size else "from behind"
                rc.note(f"{r.name}: receiver seen {side}")
                continue
            casters = [c for c in frame.items if c.casts_shadow and c is not r]
            if not casters:
                rc.note(f"{r.name}: no shadow casters")
                continue
            if frame.physical:
                self._draw_physical(rc, frame, view, r, (n, d), casters, offset,
                                    deferred=r.name in pending)
                pending.discard(r.name)
                continue
            marked = []
            mark = MARK_RECEIVER if clip else MARK_ALL
            for i, light in enumerate(frame.lights):
                label = f"{r.name}/{_light_label(light, i)}"
                if light.area:  # marks, casts its samples and blends once, clearing the mark
                    self._soft.draw_light(
                        rc, view, r, (n, d), light, label, casters, clip=clip, offset=offset,
                        shadow=flat, scene_size=size,
                        mark=lambda box, r=r: self._cover(rc, r, view,
                                                          changed(mark, scissor=box)))
                    continue
                keys = (r.key, i, light.key, size, *[c.key for c in casters])
                key = (view.draw_key, *keys)
                hit = self._plans.get(key)
                if hit is None:  # a new view (a moving camera): the light's part is kept
                    lit = self._lit.get(keys) or self._lit.put(keys, self._light_plan(
                        (n, d), light, casters, size))
                    hit = self._plans.put(key, self._plan(view, light, label, casters,
                                                          lit))
                notes, box, casts = hit
                for note in notes:
                    rc.note(note)
                if box is None:
                    continue
                # mark, cast and clear only where the shadows can be (fill rate is the cost)
                self._cover(rc, r, view, changed(mark, scissor=box))
                marked.append(box)
                self._cast(rc, view, casters, casts, light, changed(cast, scissor=box), flat)
            if marked:
                rc.apply(changed(CLEAR_MARK, scissor=bounding_rect(marked)), view)
                gl.glClearStencil(0)
                gl.glClear(gl.STENCIL_BUFFER_BIT)
        for r in frame.items:  # deferred mirrors no shadow reaches here
            if r.name in pending:
                self._physical.draw_plain(rc, view, frame, r)

    def _draw_physical(self, rc: RenderContext, frame: Frame, view: View, r: DrawItem, plane,
                       casters: list[DrawItem], offset, deferred: bool) -> None:
        """The receiver ``r`` in the physical light model: the fast path
        (:mod:`passes.shadow_removal`) where it is exact, else :mod:`passes.visibility`; the
        stats say which ran and why."""
        size = frame.scene_size
        labels = [f"{r.name}/{_light_label(light, i)}" for i, light in enumerate(frame.lights)]
        why = CHECK.reason(frame, r)
        fast = why is None and not deferred
        through = factors(casters)
        cullable = through == 0.0
        if fast:
            through, cullable = removal_factors(casters, through)
        tag = "removal" if fast else "physical"

        def plan(light: Light, label: str):
            keys = (tag, r.key, light.key, size, *[c.key for c in casters])
            key = (view.draw_key, *keys)
            hit = self._plans.get(key)
            if hit is None:
                lit = self._lit.get(keys) or self._lit.put(keys, self._light_plan(
                    plane, light, casters, size))
                hit = self._plans.put(key, self._plan(view, light, label, casters, lit,
                                                      cullable))
            return hit

        if fast:
            rc.note(f"{r.name}: light removed in the frame's alpha (fast path)")
            self._removal.draw_receiver(rc, view, frame, r, plane, casters, through,
                                        offset=offset, labels=labels, plan=plan)
            return
        rc.note(f"{r.name}: visibility targets ({why or 'its colour was deferred'})")
        self._physical.draw_receiver(rc, view, frame, r, plane, casters, offset=offset,
                                     plan=plan, labels=labels, deferred=deferred)

    @staticmethod
    def _light_plan(plane, light: Light, casters: list[DrawItem], size: float):
        """What :meth:`_plan` works out without the view: ``(reason, planes, boxes, corners,
        about, draws)``, ``reason`` why ``light`` casts nothing onto ``plane`` (n, d), or None
        and its slab planes, the casters' bounding boxes (:func:`caster_boxes`), their
        shadows' world corners (:func:`shadow_corners`), the shadow matrix as ``(T(o), S_o,
        T(−o))`` about the boxes' centroid o (it stays the size of the scene however far that
        is from the world origin: :func:`shadow_about`), a dict for the draws of each set of
        casters (:meth:`_casts`, filled as views ask) and the corners' points as lists of
        Python floats (for :func:`extents_in`). Kept per receiver, light and casters by value:
        the frames of a moving camera repeat it."""
        n, d = plane
        ok, reason = light_casts_on((n, d), light, size)
        if not ok:
            return reason, None, None, None, None, {}, None
        planes = slab_planes(light, n, d)
        boxes = caster_boxes(casters, np.array(planes)[None])
        origin = boxes[0][..., :3].reshape(-1, 3).mean(axis=0)
        S_o = shadow_about(light, n, d, origin)  # P·L != 0: checked above
        about = (math3d.translation(origin), S_o, math3d.translation(-origin))
        corners = shadow_corners(boxes, S_o[None], origin)
        return (None, planes, boxes, corners, about, {},
                corners[0].reshape(-1, 8, 3).tolist())

    @staticmethod
    def _plan(view: View, light: Light, label: str, casters: list[DrawItem], lit,
              cullable: np.ndarray | None = None):
        """``(notes, box, casts)`` of one point or directional light on a receiver (``lit``:
        its :meth:`_light_plan`): the notes for the report, the pixel
        rectangle holding its shadows (None: nothing to draw) and the draws (:meth:`_casts`,
        by index into ``casters``). Kept per view, receiver, light and casters by value (the
        frames of an unchanged scene repeat it); it holds no item, so an old frame's items are
        not kept alive by it. ``cullable`` (physical light): the casters whose faces turned
        from the light may be left out (:meth:`_casts`)."""
        reason, planes, boxes, corners, about, draws, sets = lit
        if reason is not None:
            return [f"{label}: {reason}"], None, []
        notes, todo, rects = [], [], []
        for i, (c, (rect, why)) in enumerate(zip(casters, extents_in(view, boxes, corners,
                                                                     sets)[0])):
            if why is None:
                todo.append(i)
                rects.append(rect)
            else:
                notes.append(f"{label}: {c.name} {why}")
        if not todo:
            return notes, None, []
        casts = draws.get(tuple(todo))
        if casts is None:  # the draws of these casters, the same for every view
            m, groups = ShadowPass._casts([casters[i] for i in todo], light, planes,
                                          None if cullable is None else cullable[todo])
            to_world, S_o, from_world = about
            world = to_world @ (S_o @ (from_world @ m))
            casts = draws[tuple(todo)] = [(culled, [todo[i] for i in pick], world[pick], p)
                                          for culled, pick, p in groups]
        return notes, bounding_rect(rects), casts

    @staticmethod
    def _casts(casters: list[DrawItem], light: Light, planes: list[np.ndarray],
               cullable: np.ndarray | None = None):
        """``(m, groups)``: the model matrices (M, 4, 4) of the draws of :meth:`_cast`, and
        the draws, one per kind: ``[(culled, indices into casters, clip planes (M', P, 4))]``.
        Every caster is drawn through the shadow matrix (T(o), S_o, T(−o)) about the casters'
        centroid (:meth:`_light_plan`; applied in that order of factors, right first, to
        ``m``: see :func:`shadow_about`),
        clipped to the slab ``planes``. Closed casters (:func:`topology.closed`) are drawn
        with the faces turned away from the light culled: seen from the front side of the
        receiver, where eye and light are, those project to clockwise triangles, and a closed
        surface's light-facing faces alone cover its whole shadow (a ray from the light enters
        the solid through one of them before it can leave it). Not when the light may be
        inside. ``cullable`` (physical light): only those casters may be culled (those
        letting nothing through; a transparent one's every crossing counts, unless the fast
        path draws its two crossings as one)."""
        m = np.stack([c.world_from_local for c in casters])
        local_planes = np.einsum("kj,nji->nki", np.array(planes), m)
        point = None if light.directional else light.position[:3] / light.position[3]
        cull = np.array([topology.closed(c.mesh) and
                         (point is None or not topology.encloses(c, point)) for c in casters])
        if cullable is not None:
            cull &= cullable
        out = []
        for culled in (True, False):
            pick = np.flatnonzero(cull == culled)
            if len(pick):
                out.append((culled, pick, local_planes[pick]))
        return m, out

    @staticmethod
    def _cast(rc: RenderContext, view: View, casters: list[DrawItem], casts, light: Light,
              state: GLState, flat) -> None:
        """The draws ``casts`` of :meth:`_plan` in ``state`` (culling back faces where
        ``culled``)."""
        for culled, pick, world, planes in casts:
            rc.apply(changed(state, cull="back" if culled else None), view)
            rc.painter.draw_batch([casters[i] for i in pick], view, flat=flat, world_from_local=world,
                                  clip_planes_local=planes, faces="front" if culled else "all",
                                  toward=light.position)

    @staticmethod
    def _cover(rc: RenderContext, receiver: DrawItem, view: View, state: GLState) -> None:
        rc.apply(state, view)
        if state.depth_test:
            rc.painter.draw(receiver, view, flat=(0.0, 0.0, 0.0, 0.0))
        else:
            rc.painter.fill((0.0, 0.0, 0.0, 0.0))

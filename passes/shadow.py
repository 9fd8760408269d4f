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

After its lights, the receiver's mark is cleared: the pass leaves the stencil bits it owns
(:data:`~passes.base.STENCIL_SHADOW_BITS`) at 0. Only the stencil funcs "always" and "==" are
used, so the reflection pass can confine the whole pass to a mirror (``in_reflections``).

Skipped, with the reason in stats: no receivers, no casters, no lights, a light on a
receiver's plane (within 1e-6 of the scene size), behind it or (directional) parallel to it,
a receiver seen from behind or edge-on, a transparent receiver (not supported), a caster
wholly behind the receiver or beyond the light, a caster whose shadow falls outside the view.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from . import math3d, topology
from .base import STENCIL_SHADOW_BITS, Pass, RenderContext, View, bounding_rect
from .frame import DrawItem, Frame, Light, box_corners
from .glstate import BLEND_ALPHA, GLState, Stencil
from .rules import ON_PLANE_REL, light_casts_on, plane_of
from .settings import RGB, Field, PassSettings, Settings


class StitchingOffset(Settings):
    """glPolygonOffset(factor, units) of the shadow draw; negative pulls it towards the viewer.

    The defaults are measured (``benchmarks/bench_shadow.py``, docs/shadows.md): the smallest
    offsets clean at every tested camera distance and elevation with both depth formats were
    (-1, -2) and (-2, -2); (-2, -2) keeps a step of margin in both terms."""

    enabled: bool = Field(True, help="offset the shadow against the receiver (off: they "
                                     "z-fight, SPEC §5)")
    factor: float = Field(-2.0, help="glPolygonOffset factor: times the polygon's depth slope")
    units: float = Field(-2.0, help="glPolygonOffset units: times the depth buffer's "
                                    "smallest step")


class ShadowSettings(PassSettings):
    """Projected planar shadows (SPEC §2)."""

    stencil_clip: bool = Field(True, help="keep shadows on the receiver's visible pixels "
                                          "(off: they hang over its edge, SPEC §5)")
    color: RGB = Field((0.0, 0.0, 0.0), help="shadow colour (linear RGB)")
    alpha: float = Field(0.5, ge=0.0, le=1.0, help="shadow opacity a_s: "
                                                   "C = a_s·shadow + (1 − a_s)·C")
    stitching_offset: StitchingOffset = Field(default_factory=StitchingOffset,
                                              help="polygon offset against stitching")


#: The stencil bit (one of STENCIL_SHADOW_BITS) marking "receiver pixel not yet darkened by
#: this light".
MARK = 0x01 & STENCIL_SHADOW_BITS

_NO_COLOR = (False, False, False, False)


def _cover_state(*, on_receiver: bool, op: str) -> GLState:
    """Stencil-only draw writing ``op`` into :data:`MARK`: on the receiver's visible pixels
    (depth "<=", redrawn receiver) or, with ``on_receiver`` False, on every pixel (a fill)."""
    return GLState(depth_test=on_receiver, depth_func="<=", depth_write=False,
                   color_write=_NO_COLOR,
                   stencil=Stencil("always", MARK, 0xFF, pass_=op, write_mask=MARK))


MARK_RECEIVER = _cover_state(on_receiver=True, op="replace")
CLEAR_RECEIVER = _cover_state(on_receiver=True, op="zero")
MARK_ALL = _cover_state(on_receiver=False, op="replace")
CLEAR_ALL = _cover_state(on_receiver=False, op="zero")


def caster_state(offset: tuple[float, float] | None) -> GLState:
    """The blended shadow draw: only where :data:`MARK` is set, clearing it (blend once)."""
    return GLState(depth_func="<", depth_write=False, blend=BLEND_ALPHA,
                   stencil=Stencil("==", MARK, MARK, pass_="zero", write_mask=MARK),
                   polygon_offset=offset, clip_distances=3)


def _light_label(light: Light, index: int) -> str:
    return light.name or f"light {index}"


def slab_planes(light: Light, n: np.ndarray, d: float) -> list[np.ndarray]:
    """World planes (4,) whose front sides (≥ 0) bound what may cast onto the plane (n, d):
    the receiver's front side, and for a point light the side of the plane through the light
    parallel to the receiver that faces the receiver."""
    planes = [np.array([*n, d])]
    pos = np.asarray(light.position, dtype=np.float64)
    if pos[3] != 0.0:
        lxyz = pos[:3] / pos[3]
        planes.append(np.array([*(-n), float(n @ lxyz)]))
    return planes


def shadow_about(light: Light, n: np.ndarray, d: float, origin: np.ndarray) -> np.ndarray:
    """The shadow matrix for coordinates relative to ``origin`` (world x − origin).

    In world coordinates far from the origin the entries of S grow with the square of the
    distance (P·L ~ 1e18 at 1e9) and cancel badly once composed with the model and view
    matrices; about a nearby origin (the eye) they stay the size of the scene. The world
    shadow matrix is T(origin) · S_o · T(−origin).
    """
    pos = np.asarray(light.position, dtype=np.float64)
    shifted = np.append(pos[:3] - pos[3] * origin, pos[3])
    return math3d.shadow_matrix(shifted, n, d + float(n @ origin))


def shadow_extents(items: list[DrawItem], planes: list[np.ndarray], S_o: np.ndarray,
                   origin: np.ndarray, view: View) -> list[tuple[tuple | None, str | None]]:
    """Per item, ``(rect, None)``: a pixel rectangle (x, y, w, h from the bottom left) holding
    all of its shadow through ``view``; or ``(None, why)`` when it casts nothing visible.

    Decided from the world bounding boxes, all items at once: wholly behind the receiver,
    wholly beyond the light, or a shadow whose rectangle misses the view (``S_o``:
    :func:`shadow_about` ``origin``). The rectangle is that of the box's projected corners when
    all of them project with w' > 0 (their hull then holds the projection of the clipped box),
    else the whole view."""
    c = box_corners(items)
    behind = (c @ planes[0] <= 0.0).all(axis=1)
    beyond = (c @ planes[1] <= 0.0).all(axis=1) if len(planes) > 1 else np.zeros(len(c), bool)
    proj = (c - np.append(origin, 0.0)) @ S_o.T
    w = proj[..., 3]
    finite = (w > 1e-12 * np.abs(proj[..., :3]).max(axis=(1, 2))[:, None]).all(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        rects = view.screen_rects(np.where(finite[:, None, None],
                                           proj[..., :3] / w[..., None] + origin, 0.0))
    out = []
    for i in range(len(items)):
        if behind[i]:
            out.append((None, "is behind the receiver"))
        elif beyond[i]:
            out.append((None, "is beyond the light"))
        elif not finite[i]:
            out.append(((0, 0, *view.size_px), None))
        elif rects[i] is None:
            out.append((None, "casts its shadow outside the view"))
        else:
            out.append((rects[i], None))
    return out


class ShadowPass(Pass):
    name = "shadow"
    Settings = ShadowSettings
    after = ("opaque",)  # after the surfaces it darkens (the reflection pass runs before opaque)
    in_reflections = True

    def skip_reason(self, frame: Frame) -> str | None:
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
                if ok:
                    return None
                why.append(f"{r.name}/{_light_label(light, i)}: {reason}")
        return "no light in front of a receiver (" + "; ".join(why) + ")"

    def draw(self, rc: RenderContext, frame: Frame, view: View) -> None:
        settings = frame.passes.shadow
        clip = settings.stencil_clip
        so = settings.stitching_offset
        cast = caster_state((float(so.factor), float(so.units)) if so.enabled else None)
        flat = (*(float(c) for c in np.asarray(settings.color)[:3]), float(settings.alpha))
        size = frame.scene_size
        for r in frame.items:
            if not r.receiver or not view.draws(r):
                continue
            if r.transparent:
                rc.note(f"{r.name}: transparent receivers get no shadows")
                continue
            n, d = plane_of(r)
            eye_dist = float(n @ view.eye) + d
            if eye_dist <= ON_PLANE_REL * size:
                side = "edge-on" if abs(eye_dist) <= ON_PLANE_REL * size else "from behind"
                rc.note(f"{r.name}: receiver seen {side}")
                continue
            casters = [c for c in frame.items if c.casts_shadow and c is not r]
            if not casters:
                rc.note(f"{r.name}: no shadow casters")
                continue
            marked = []
            for i, light in enumerate(frame.lights):
                label = f"{r.name}/{_light_label(light, i)}"
                ok, reason = light_casts_on((n, d), light, size)
                if not ok:
                    rc.note(f"{label}: {reason}")
                    continue
                origin = np.asarray(view.eye, dtype=np.float64)
                S_o = shadow_about(light, n, d, origin)  # P·L != 0: checked above
                to_world, from_world = math3d.translation(origin), math3d.translation(-origin)
                planes = slab_planes(light, n, d)
                todo, rects = [], []
                for c, (rect, why) in zip(casters, shadow_extents(casters, planes, S_o, origin,
                                                                  view)):
                    if why is None:
                        todo.append(c)
                        rects.append(rect)
                    else:
                        rc.note(f"{label}: {c.name} {why}")
                if not todo:
                    continue
                # mark, cast and clear only where the shadows can be (fill rate is the cost)
                box = bounding_rect(rects)
                self._cover(rc, r, view, replace(MARK_RECEIVER if clip else MARK_ALL,
                                                 scissor=box))
                marked.append(box)
                self._cast(rc, view, todo, light, planes, (to_world, S_o, from_world),
                           replace(cast, scissor=box), flat)
            if marked:
                self._cover(rc, r, view, replace(CLEAR_RECEIVER if clip else CLEAR_ALL,
                                                 scissor=bounding_rect(marked)))

    @staticmethod
    def _cast(rc: RenderContext, view: View, casters: list[DrawItem], light: Light,
              planes: list[np.ndarray], shadow, state: GLState, flat) -> None:
        """Every caster through the shadow matrix ``shadow`` = (T(o), S_o, T(−o)) (applied in
        that order of factors, right first: see :func:`shadow_about`), clipped to the slab
        ``planes``, in one draw per mesh. Closed casters (:func:`topology.closed`) are drawn
        with the faces turned away from the light culled: seen from the front side of the
        receiver, where eye and light are, those project to clockwise triangles, and a closed
        surface's light-facing faces alone cover its whole shadow (a ray from the light enters
        the solid through one of them before it can leave it). Not when the light may be
        inside."""
        m = np.stack([c.world_from_local for c in casters])
        to_world, S_o, from_world = shadow
        world = to_world @ (S_o @ (from_world @ m))
        local_planes = np.einsum("kj,nji->nki", np.array(planes), m)
        point = None if light.directional else light.position[:3] / light.position[3]
        cull = np.array([topology.closed(c.mesh) and
                         (point is None or not topology.encloses(c, point)) for c in casters])
        for culled in (True, False):
            pick = np.flatnonzero(cull == culled)
            if len(pick):
                rc.apply(replace(state, cull="back" if culled else None), view)
                rc.painter.draw_batch([casters[i] for i in pick], view, flat=flat,
                                      world_from_local=world[pick],
                                      clip_planes_local=local_planes[pick],
                                      faces="front" if culled else "all",
                                      toward=light.position)

    @staticmethod
    def _cover(rc: RenderContext, receiver: DrawItem, view: View, state: GLState) -> None:
        rc.apply(state, view)
        if state.depth_test:
            rc.painter.draw(receiver, view, flat=(0.0, 0.0, 0.0, 0.0))
        else:
            rc.painter.fill((0.0, 0.0, 0.0, 0.0))

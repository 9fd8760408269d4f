"""Physical shadows, the fast path: the blocked light removed from the frame target itself, the
running visibility V of the current light kept in its alpha channel (docs/shadows.md,
"The fast path: the light removed in the frame's alpha").

For a receiver and each light that casts onto it, inside the rectangle that holds the light's
shadows, with the seed pass's stencil and polygon offset rules:

1. *mark*: the receiver redrawn flat, writing alpha = 1 (V = 1) and the stencil mark on its
   visible pixels (depth "<=");
2. *cast*: every caster through the light's shadow matrix, clipped to its slab, depth "<" with
   the stitching offset, where the mark is set (and kept: every crossing counts). The fragment
   at p on the receiver plane outputs (a·T(p), a), a the caster's alpha (1 for an opaque caster
   or a mirror), T(p) the receiver's linear term of this light at p (times the mirror's alpha
   for a polished floor, whose colour is blended over its reflection with it); the blend
   (reverse subtract on colour, add on alpha; DST_ALPHA, ONE, ZERO, ONE_MINUS_SRC_ALPHA) makes
   rgb − a·T·V and V·(1 − a): one factor (1 − a) per crossing, (1 − a)² through a closed glass,
   and once V is 0 nothing more is taken (overlapping opaque casters remove the light once);
3. after the receiver's last light, the marks cleared and alpha set back to 1.

No other target, no receiver redraw with the lit program, no wait for the casts: the seed's
three steps. The light is taken from a value the opaque pass (or a mirror's resolve) already
rounded to 8 bits of sRGB, and the colour a blend writes is clamped once, so the result is
within 2/255 of the reference only under conditions :func:`unsupported` checks on the CPU per
receiver (the bound: :func:`error_bound`); where one fails, the shadow pass takes
:mod:`passes.visibility`'s method and says why in its stats.
"""
from __future__ import annotations

import threading
import weakref
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from . import gl, topology
from .base import RenderContext, View, bounding_rect
from .frame import DrawItem, Frame, Light, Mesh
from .glsl import glsl_file, load_program
from .glstate import RASTER_BASELINE, Blend, GLState, Stencil, changed
from .lit import LIT_SOURCE
from .rules import plane_of
from .visibility import texel_glass

if TYPE_CHECKING:
    import moderngl

SOURCE = "#define main lit_main\n" + LIT_SOURCE + glsl_file(
    Path(__file__).with_name("shadow_removal.glsl"))
#: the largest error the fast path may make, in 8-bit sRGB levels, by :func:`error_bound`
#: (the reference's own rounding adds 0.5: 2.5 would still be within 2/255 of its bytes)
MAX_LEVELS = 2.3
#: rgb' = rgb − src.rgb · dst.a, alpha' = dst.a · (1 − src.a)
BLEND_REMOVE = Blend("dst_alpha", "one", "zero", "one_minus_src_alpha")
#: rgb' = rgb − src.rgb (V = 1 at every removal), alpha kept
BLEND_REMOVE_ONCE = Blend("one", "one", "zero", "one")
_REMOVE_RASTER = replace(RASTER_BASELINE, blend_equation=("reverse_subtract", "add"))
_ALPHA_ONLY = (False, False, False, True)
_NO_COLOR = (False, False, False, False)
#: larger meshes are not examined for convexity (a transparent one then takes the other method)
MAX_CONVEX_WORK = 20_000_000
_CROSSINGS: "weakref.WeakKeyDictionary[Mesh, int | None]" = weakref.WeakKeyDictionary()


def _slope(x: np.ndarray) -> np.ndarray:
    """An upper bound of the sRGB encoding's slope at linear ``x`` > 0: the power law's
    1.055/2.4 · x^(1/2.4 − 1), which it is above 0.0031308, with 2 % to spare for the linear
    part below (12.92, at most 1.5 % over the power law's there)."""
    return 1.02 * (1.055 / 2.4) * np.power(x, 1.0 / 2.4 - 1.0)


def crossings(mesh: Mesh) -> int | None:
    """How many times a ray may cross ``mesh`` at most: 1 for a flat mesh (every triangle in
    one plane), 2 for a closed convex one, None when not known (others, or too large to
    examine). Cached per mesh."""
    hit = _CROSSINGS.get(mesh, -1)
    if hit != -1:
        return hit
    p = np.asarray(mesh.positions, dtype=np.float64).reshape(-1, 3, 3)
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    area = np.linalg.norm(n, axis=1)
    keep = area > 1e-12 * max(float(area.max(initial=0.0)), 1e-300)
    n, p0 = n[keep] / area[keep, None], p[keep, 0]
    corners, _ = topology.weld(p.reshape(-1, 3))
    size = float(np.ptp(corners, axis=0).max(initial=0.0)) or 1.0
    out = None
    if len(n) and len(n) * len(corners) <= MAX_CONVEX_WORK:
        height = corners @ n.T - np.einsum("fi,fi->f", n, p0)  # (corners, faces)
        if np.abs(height).max() <= 1e-9 * size:
            out = 1
        elif topology.closed(mesh) and height.max() <= 1e-9 * size:
            out = 2
    _CROSSINGS[mesh] = out
    return out


def removal_factors(casters: list[DrawItem], through: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray]:
    """``(through, cullable)`` of the fast path's casts from what each caster lets through
    (:func:`passes.visibility.factors`): a closed convex glass (:func:`crossings` 2) is crossed
    exactly twice, by one face turned towards the light and one turned away, so it is drawn
    with its light-facing faces only, letting (1 − a)² through; the opaque ones are culled as
    ever, the others drawn whole."""
    through = np.asarray(through, dtype=np.float64).copy()
    cullable = through == 0.0
    for i, c in enumerate(casters):
        if not cullable[i] and crossings(c.mesh) == 2:
            through[i] *= through[i]
            cullable[i] = True
    return through, cullable


def light_bounds(plane, light: Light) -> tuple[np.ndarray, bool]:
    """``(t, casts)``: per channel an upper bound of the light's term max(0, n·l)/d² ·
    colour · intensity on the receiver ``plane`` (n, d) (1/h² for a point light h above it,
    n·l for a directional one), and whether it is in front of the plane at all."""
    n, d = plane
    pos = np.asarray(light.position, dtype=np.float64)
    rgb = np.asarray(light.color, dtype=np.float64) * float(light.intensity)
    if pos[3] == 0.0:
        g = float(n @ pos[:3]) / max(float(np.linalg.norm(pos[:3])), 1e-300)
        return rgb * max(g, 0.0), g > 0.0
    h = float(n @ (pos[:3] / pos[3])) + d
    return (rgb / (h * h) if h > 0.0 else 0.0 * rgb), h > 0.0


def error_bound(base: np.ndarray, ambient: float, terms: np.ndarray, writes: int,
                quantized: int) -> float:
    """The largest error of the fast path, in 8-bit sRGB levels, on a receiver of colour
    ``base`` (3,) with ``ambient`` and ``terms`` (lights, 3) its lights' bounds
    (:func:`light_bounds`): ``writes`` values rounded to 8 bits that a removal reads (the
    opaque pass's and each blend's that removes something), ``quantized`` visibilities
    rounded to 8 bits in alpha (each crossing after the first of a light).

    A value X rounded to 8 bits of sRGB is off by half a level, 0.5 / (255 · s(X)) in linear
    (s: the encoding's slope); taking light away leaves that error in a darker F ≤ X, where it
    weighs s(F)/s(X) ≤ (F/X)^(−0.583) levels, and F/X ≥ ambient / (ambient + Σ t) per channel.
    A visibility off by 0.5/255 makes T·0.5/255 of linear error, at most
    0.5 · t · s(ambient · base) levels. The final write adds its own half level."""
    t = terms.sum(axis=0)
    lit = (base > 0.0) & (t > 0.0)
    if not lit.any():
        return 0.5
    if ambient <= 0.0:
        return float("inf")
    amp = 1.02 * float(np.power(ambient / (ambient + t[lit]), 1.0 / 2.4 - 1.0).max())
    vis = float((t[lit] * base[lit] * _slope(ambient * base[lit])).max())
    return 0.5 + 0.5 * writes * amp + 0.5 * quantized * vis


def unsupported(frame: Frame, receiver: DrawItem, casters: list[DrawItem]) -> str | None:
    """Why the fast path cannot draw ``receiver``'s physical shadows within 2/255 (None: it
    can): an area light, a textured receiver, shading normals that are not the plane's, an
    unshadowed colour that may exceed 1 (the clamp), a caster whose texels are glass (its
    alpha varies over it: :func:`passes.visibility.texel_glass`), a transparent caster a ray
    may cross more than twice, a point light that may be inside a closed glass, or a rounding
    error over :data:`MAX_LEVELS` (:func:`error_bound`)."""
    for light in frame.lights:
        if light.area:
            return f"area light {light.name or 'light'}"
    if receiver.texture is not None:
        return "textured receiver"
    plane = plane_of(receiver)
    n = plane[0]
    if not _normals_are(receiver, n):
        return "shading normals not the plane's"
    bounds = [light_bounds(plane, light) for light in frame.lights]
    terms = np.array([t for t, _ in bounds]).reshape(-1, 3)
    base = np.asarray(receiver.color, dtype=np.float64)[:3]
    if (base * (frame.ambient + terms.sum(axis=0))).max() > 1.0:
        return "its unshadowed colour may exceed 1 (clamped)"
    glass = 0
    points = [light.position[:3] / light.position[3] for light in frame.lights
              if light.position[3] != 0.0]
    for c in casters:
        if texel_glass(c):
            return f"caster {c.name}'s texture has texels of alpha < 1"
        if c.mirror or c.alpha >= 1.0:
            continue
        k = crossings(c.mesh)
        if k is None:
            return f"transparent caster {c.name} is neither flat nor closed and convex"
        if k == 2 and any(topology.encloses(c, p) for p in points):
            # drawn whole then (the shadow pass culls no caster the light may be inside)
            return f"a light may be inside transparent caster {c.name}"
        glass += 1
    # per light and pixel: one removal from the value before it (an opaque caster's or a
    # lone glass's), or one per glass in a row, each from the last one's rounded value,
    # with V rounded in alpha between them (:class:`LightRemoval`)
    casting = sum(ok for _, ok in bounds)
    err = error_bound(base, float(frame.ambient), terms, casting * max(glass, 1),
                      casting * max(glass - 1, 0))
    if err > MAX_LEVELS:
        return f"rounding error up to {err:.1f}/255 near its umbra"
    return None


def _normals_are(item: DrawItem, n: np.ndarray) -> bool:
    """Are ``item``'s shading normals (world) all ``n``, and its triangles wound towards it?"""
    m = np.asarray(item.world_from_local, dtype=np.float64)[:3, :3]
    normals = np.asarray(item.mesh.normals, dtype=np.float64) @ np.linalg.inv(m)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    p = np.asarray(item.world_positions, dtype=np.float64).reshape(-1, 3, 3)
    wound = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]) @ n
    return bool((normals @ n).min() >= 1.0 - 1e-6 and (wound >= 0.0).all())


class FastPathCheck:
    """:func:`unsupported` per receiver, kept for the last frame each thread asked about (the
    reflection pass asks whether to leave a polished floor's colour to the shadow pass, then
    the shadow pass asks again) and by value for the frames after it."""

    def __init__(self) -> None:
        self._last = threading.local()  # .frame (a weak reference), .answers {name: reason}
        self._by_value: dict[tuple, str | None] = {}

    def reason(self, frame: Frame, receiver: DrawItem) -> str | None:
        last = self._last
        if getattr(last, "frame", None) is None or last.frame() is not frame:
            last.frame, last.answers = weakref.ref(frame), {}
        if receiver.name in last.answers:
            return last.answers[receiver.name]
        casters = [c for c in frame.items if c.casts_shadow and c is not receiver]
        key = (receiver.key, float(frame.ambient), *[light.key for light in frame.lights],
               *[(c.mesh.key, float(c.alpha), texel_glass(c) and c.texture.key)
                 for c in casters if not (c.mirror or c.alpha >= 1.0) or texel_glass(c)])
        why = self._by_value.get(key, self)
        if why is self:
            if len(self._by_value) > 256:
                self._by_value.clear()
            why = self._by_value[key] = unsupported(frame, receiver, casters)
        last.answers[receiver.name] = why
        return why


#: the one check the reflection and the shadow pass share
CHECK = FastPathCheck()


def fast_path(frame: Frame, receiver: DrawItem) -> bool:
    """Does the shadow pass draw ``receiver``'s physical shadows by the fast path (so a
    polished floor's colour is resolved with its reflection as without shadows)?"""
    return frame.physical and CHECK.reason(frame, receiver) is None


class LightRemoval:
    """The fast path's program and states (``mark``: the shadow pass's stencil bit). With at
    most one transparent caster (a closed convex glass drawn once), no pixel's shadow ray
    crosses a caster after a transparent one (the opaque casts come first and clear the mark
    where they reach), so every removal sees V = 1: the blend takes src.rgb from the colour
    and alpha is not used (the seed's stencil-only mark and clear). With more, the running V
    is kept in alpha: the mark writes alpha = 1 too."""

    def __init__(self, mark: int) -> None:
        stencil_mark = Stencil("always", mark, pass_="replace", write_mask=mark)
        self.mark_state = GLState(depth_func="<=", depth_write=False, color_write=_NO_COLOR,
                                  stencil=stencil_mark)
        self.mark_v_state = replace(self.mark_state, color_write=_ALPHA_ONLY)
        self.cast_v_state = GLState(depth_func="<", depth_write=False, blend=BLEND_REMOVE,
                                    stencil=Stencil("==", mark, mark, write_mask=0),
                                    clip_distances=3, raster=_REMOVE_RASTER)
        self.cast_state = replace(self.cast_v_state, blend=BLEND_REMOVE_ONCE)
        self.zero_stencil = Stencil("==", mark, mark, pass_="zero", write_mask=mark)
        self.clear_state = GLState(depth_func="<=", depth_write=False, color_write=_NO_COLOR,
                                   stencil=Stencil("always", 0, pass_="zero", write_mask=mark))
        self._program: moderngl.Program | None = None

    def setup(self, ctx: moderngl.Context) -> None:
        if self._program is None:
            self._program = load_program(ctx, SOURCE, fragment_defines=("FLAT_ONLY",))

    def draw_receiver(self, rc: RenderContext, view: View, frame: Frame, receiver: DrawItem,
                      plane, casters: list[DrawItem], through: np.ndarray, *, offset,
                      labels: list[str], plan) -> None:
        """Steps 1–3 for ``receiver`` (its ``plane`` = (n, d)) and every light of ``frame``;
        ``plan(light, label)`` is the pass's ``(notes, box, casts)`` of one light, ``through``
        what each caster lets through (:func:`removal_factors`)."""
        self.setup(rc.ctx)
        prog = self._program
        n, _ = plane
        normal = np.linalg.inv(view.view_from_world[:3, :3]).T @ n
        prog["u_removal_normal"].value = tuple(normal / np.linalg.norm(normal))
        weight = float(receiver.alpha) if receiver.mirror else 1.0
        base = np.asarray(receiver.color, dtype=np.float64)[:3] * weight
        alpha = np.zeros((len(casters), 4))
        alpha[:, 3] = 1.0 - np.asarray(through, dtype=np.float64)
        opaque = alpha[:, 3] >= 1.0
        tracked = int((~opaque).sum()) > 1  # V kept in alpha
        keep = changed(self.cast_v_state if tracked else self.cast_state, polygon_offset=offset)
        # an opaque caster's fragment leaves V = 0: nothing more to take there, so the mark
        # goes (later fragments fail the stencil test before they are shaded); so does a lone
        # glass's (nothing is drawn after it)
        zero = changed(keep, stencil=self.zero_stencil)
        mark = self.mark_v_state if tracked else self.mark_state
        marked = []
        for i, light in enumerate(frame.lights):
            notes, box, casts = plan(light, labels[i])
            for note in notes:
                rc.note(note)
            if box is None:
                continue
            rc.apply(changed(mark, scissor=box), view)
            rc.painter.draw(receiver, view, flat=(0.0, 0.0, 0.0, 1.0))
            marked.append(box)
            pos = np.asarray(light.position, dtype=np.float64) @ view.view_from_world.T
            prog["u_removal_light"].value = tuple(pos)
            rgb = base * np.asarray(light.color, dtype=np.float64) * float(light.intensity)
            prog["u_removal_rgb"].value = tuple(rgb)
            for solid in (True, False):  # the opaque first: the glass behind them is skipped
                for culled, pick, world, planes in casts:
                    part = opaque[pick] == solid
                    if not part.any():
                        continue
                    rc.apply(changed(zero if solid or not tracked else keep, scissor=box,
                                     cull="back" if culled else None), view)
                    rc.painter.draw_batch(
                        [casters[pick[j]] for j in np.flatnonzero(part)], view,
                        flat=alpha[np.asarray(pick)[part]], world_from_local=world[part],
                        clip_planes_local=planes[part], faces="front" if culled else "all",
                        toward=light.position, flat_program=prog)
        if marked:
            rc.apply(changed(self.clear_state, scissor=bounding_rect(marked)), view)
            rc.painter.draw(receiver, view, flat=(0.0, 0.0, 0.0, 0.0))

    def release(self) -> None:
        if self._program is not None:
            self._program.release()
            self._program = None

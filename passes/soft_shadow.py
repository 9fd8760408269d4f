"""Soft shadows of area lights in GL (SPEC "Extensions", "Soft shadows"; docs/shadows.md).

The shadow pass hands each (receiver, area light) here. The light's k sample lights
(:func:`passes.area_light.sample_lights`) each cast by the rules of a hard light (SPEC §2:
a sample on or behind the receiver plane casts nothing but counts in k; each is clipped to
its own slab, so nothing behind the receiver or beyond the sample casts). Inside the scissor
box that holds every sample's shadow on the receiver:

1. *mark* the receiver's visible pixels in the stencil (the pass's own step 1);
2. *clear* the sample-bit target: an RGBA16 unsigned-normalized texture (64 bits a pixel,
   SPEC's k ≤ 64) that shares the frame target's depth-stencil buffer, so a shadow drawn into
   it is depth-tested against the receiver (with the stitching offset) and confined to the
   mark exactly as a hard shadow is;
3. *cast*: every (sample, caster) pair that can reach the receiver, in one instanced draw
   (one instance per pair: the caster through the sample's shadow matrix, clipped to the
   sample's slab), drawing the flat colour that is bit i of sample i (channel i // 16, value
   2^(i % 16) / 65535) with the logic op OR. A pixel that one sample covers many times
   (overlapping casters, a caster's front and back faces) holds that sample's bit once, so no
   per-sample stencil pass or clear is needed;
4. *resolve*: one full-box triangle where the mark is set (``soft_shadow.glsl``) counts the
   pixel's bits, f = count / k, and blends C = a_s·f·shadow.color + (1 − a_s·f)·C (alpha
   a_s·f, so each pixel is blended once per light), clearing the mark as it goes.

Under MSAA the bit target has the frame's samples and the resolve runs per sample. Which
pairs are drawn is decided on the CPU from bounding boxes, per sample
(:func:`shadow_geometry.sample_extents`); with ``stencil_clip`` on, only pairs whose shadow
rectangle meets the receiver's are drawn. A hard light never comes here.
"""
from __future__ import annotations

import functools
import weakref
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Callable

import numpy as np

from . import gl, math3d, topology
from .area_light import sample_lights
from .base import RenderContext, View, bounding_rect, intersect_rects
from .frame import DrawItem, Light
from .glstate import BLEND_ALPHA, GLState, Stencil
from .lit import load_program
from .rules import casting_samples
from .shadow_geometry import sample_extents, shadow_about, slab_planes

if TYPE_CHECKING:
    import moderngl

    from .target import FrameTarget

SOURCE = (Path(__file__).with_name("soft_shadow.glsl")).read_text()
#: the most samples an area light may have (SPEC): the bits of one RGBA16 pixel
MAX_SAMPLES = 64
#: texture unit of the resolve's sampler (the transparent pass uses 1-3, the MSAA resolve 7)
UNIT = 4

#: the flat colour each sample draws: sample i sets bit i % 16 of channel i // 16
SAMPLE_BITS = np.zeros((MAX_SAMPLES, 4), dtype=np.float64)
SAMPLE_BITS[np.arange(MAX_SAMPLES), np.arange(MAX_SAMPLES) // 16] = \
    (1 << (np.arange(MAX_SAMPLES) % 16)) / 65535.0
_ZEROS = (gl.GLfloat * 4)(0.0, 0.0, 0.0, 0.0)


@functools.lru_cache(maxsize=16)
def cast_state(mark: int, offset: tuple[float, float] | None) -> GLState:
    """Step 3: sample bits OR-ed into the bit target where ``mark`` is set; depth "<" without
    writes (the stitching ``offset`` against the receiver), the stencil only read."""
    return GLState(depth_func="<", depth_write=False, logic_op="or",
                   stencil=Stencil("==", mark, mark, write_mask=0),
                   polygon_offset=offset, clip_distances=3)


@functools.lru_cache(maxsize=4)
def resolve_state(mark: int) -> GLState:
    """Step 4: the shadow blended once where ``mark`` is set, clearing it."""
    return GLState(depth_test=False, depth_write=False, blend=BLEND_ALPHA,
                   stencil=Stencil("==", mark, mark, pass_="zero", write_mask=mark))


#: step 2: the bit target cleared inside the scissor (glClearBuffer obeys scissor and mask)
CLEAR_STATE = GLState()


class SampleBits:
    """The bit target of one :class:`FrameTarget`: RGBA16 unorm colour with the frame's
    samples, and the frame target's own depth-stencil buffer."""

    def __init__(self, ctx: moderngl.Context, target: FrameTarget) -> None:
        self.target = weakref.ref(target)
        self.key = (target.glo, target.size_px, target.samples)
        self.texture = ctx.texture(target.size_px, 4, dtype="nu2", samples=target.samples)
        self.fbo = ctx.framebuffer(color_attachments=[self.texture])
        target.attach_depth_stencil(self.fbo.glo)
        target.bind()

    def serves(self, target: FrameTarget) -> bool:
        return self.target() is target and self.key == (target.glo, target.size_px,
                                                         target.samples)

    def release(self) -> None:
        self.fbo.release()
        self.texture.release()


class SoftShadows:
    """What the shadow pass owns for area lights: the resolve programs (single-sample and
    MSAA, compiled in :meth:`setup`) and the bit target (made for the frame target on first
    use, again when the target changes)."""

    def __init__(self, mark: int) -> None:
        self.mark = mark
        self._programs: dict[bool, tuple[moderngl.Program, moderngl.VertexArray]] = {}
        self._bits: SampleBits | None = None

    def setup(self, ctx: moderngl.Context) -> None:
        for ms in (False, True):
            self._program(ctx, ms)

    def _program(self, ctx: moderngl.Context, ms: bool):
        """The resolve program and its vertex array, single-sample or MSAA (compiled here
        when :meth:`setup` was not called: a shadow pass drawn by another pass)."""
        hit = self._programs.get(ms)
        if hit is None:
            prog = load_program(ctx, SOURCE, defines=("MULTISAMPLE",) if ms else ())
            prog["u_bits"].value = UNIT
            hit = self._programs[ms] = (prog, ctx.vertex_array(prog, []))
        return hit

    def _bits_for(self, rc: RenderContext) -> SampleBits:
        if self._bits is None or not self._bits.serves(rc.target):
            if self._bits is not None:
                self._bits.release()
            self._bits = SampleBits(rc.ctx, rc.target)
        return self._bits

    def draw_light(self, rc: RenderContext, view: View, receiver: DrawItem, plane,
                   light: Light, label: str, casters: list[DrawItem], *, clip: bool,
                   offset, shadow: tuple[float, float, float, float],
                   mark: Callable[[tuple], None], scene_size: float) -> None:
        """Steps 1–4 for ``receiver`` (its ``plane`` = (n, d)) and the area ``light``;
        ``mark(box)`` is the pass's step 1, ``shadow`` = (r, g, b, a_s). Notes why samples or
        casters cast nothing (``label``: receiver/light)."""
        n, d = plane
        samples = sample_lights(light)
        k = len(samples)
        casting, why = casting_samples(plane, light, samples, scene_size)
        if why is not None:
            rc.note(f"{label}: {why}")
        if not casting:
            return
        lights = samples[casting]
        origin = np.asarray(view.eye, dtype=np.float64)
        S_o = shadow_about(lights, n, d, origin)  # (K, 4, 4); P·L != 0: the samples cast
        planes = slab_planes(lights, n, d)  # (K, P, 4)
        limit = view.screen_rect(receiver.world_positions) if clip else None
        if clip and limit is None:
            return  # the receiver is off this view: nothing to darken
        extents = sample_extents(casters, planes, S_o, origin, view)
        pairs, rects = [], []
        for c, caster in enumerate(casters):
            why = []
            for j, row in enumerate(extents):
                rect, why_j = row[c]
                if rect is not None and limit is not None:
                    rect = intersect_rects(rect, limit)
                    if not (rect[2] and rect[3]):
                        rect, why_j = None, "casts its shadow outside the receiver"
                if rect is None:
                    why.append(why_j)
                else:
                    pairs.append((j, c))
                    rects.append(rect)
            if len(why) == len(extents):  # no sample's shadow of it can be seen
                rc.note(f"{label}: {caster.name} "
                        f"{why[0] if len(set(why)) == 1 else 'casts no visible shadow'}")
        if not pairs:
            return
        box = bounding_rect(rects)
        mark(box)
        bits = self._bits_for(rc)
        gl.glBindFramebuffer(gl.FRAMEBUFFER, bits.fbo.glo)
        rc.apply(replace(CLEAR_STATE, scissor=box), view)
        gl.glClearBufferfv(gl.COLOR, 0, _ZEROS)
        self._cast(rc, view, casters, light, np.array(pairs), S_o, planes,
                   SAMPLE_BITS[[casting[j] for j, _ in pairs]],
                   replace(cast_state(self.mark, offset), scissor=box))
        rc.target.bind()
        self._resolve(rc, view, bits, shadow, k, box)

    @staticmethod
    def _cast(rc: RenderContext, view: View, casters: list[DrawItem], light: Light,
              pairs: np.ndarray, S_o: np.ndarray, planes: np.ndarray, flat: np.ndarray,
              state: GLState) -> None:
        """Every (sample j, caster c) of ``pairs`` (N, 2) through the sample's shadow matrix
        T(o)·S_o[j]·T(−o), clipped to its slab ``planes[j]``, drawing the pair's ``flat``
        colour (N, 4), in one draw per mesh and culling group. Closed casters
        cull the faces turned from the sample (GL culling: the projected faces turned from
        the light are clockwise), as a hard shadow does; not when a sample may be inside."""
        j, c = pairs[:, 0], pairs[:, 1]
        m = np.stack([caster.world_from_local for caster in casters])
        origin = np.asarray(view.eye, dtype=np.float64)
        to_world, from_world = math3d.translation(origin), math3d.translation(-origin)
        world = to_world @ (S_o[j] @ (from_world @ m[c]))
        local_planes = planes[j] @ m[c]
        centre = None if light.directional else light.position[:3] / light.position[3]
        closed = np.array([topology.closed(x.mesh) and
                           (centre is None or not topology.encloses(x, centre, light.radius))
                           for x in casters])[c]
        for culled in (True, False):
            pick = np.flatnonzero(closed == culled)
            if len(pick):
                rc.apply(replace(state, cull="back" if culled else None), view)
                rc.painter.draw_batch([casters[i] for i in c[pick]], view, flat=flat[pick],
                                      world_from_local=world[pick],
                                      clip_planes_local=local_planes[pick])

    def _resolve(self, rc: RenderContext, view: View, bits: SampleBits, shadow, k: int,
                 box) -> None:
        prog, quad = self._program(rc.ctx, rc.target.samples > 0)
        r, g, b, a_s = shadow
        prog["u_shadow"].value = (r, g, b, a_s / k)
        rc.apply(replace(resolve_state(self.mark), scissor=box), view)
        bits.texture.use(location=UNIT)
        quad.render(vertices=3)  # triangles
        gl.glActiveTexture(gl.TEXTURE0 + UNIT)
        gl.glBindTexture(gl.TEXTURE_2D_MULTISAMPLE if rc.target.samples else gl.TEXTURE_2D, 0)
        gl.glActiveTexture(gl.TEXTURE0)

    def release(self) -> None:
        for prog, quad in self._programs.values():
            quad.release()
            prog.release()
        self._programs.clear()
        if self._bits is not None:
            self._bits.release()
            self._bits = None

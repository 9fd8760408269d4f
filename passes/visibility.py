"""Physical shadows in GL (SPEC "Physical light"; docs/shadows.md, "Physical light in GL").

In the physical light model a shadow removes the light it blocks: a receiver point seen from
its front is shaded ``color · (ambient + Σ V · term)``, V = Π (1 − alpha) over the caster
surfaces its shadow ray crosses (0 for an opaque caster or a mirror), the mean over the
samples of an area light. The shadow pass hands each such receiver that its fast path
(:mod:`passes.shadow_removal`) cannot draw exactly here, with all its lights
(the stencil method of Kilgard's and Heidmann's notes, visibility counted per light in a
colour channel instead of a stencil bit). Inside the rectangle U that holds every light's
shadows:

1. *mark*: the receiver drawn again into the visibility targets, flat 1 on every channel,
   over U, marking its visible pixels (:data:`MARK`): 16-bit textures sharing the frame
   target's depth-stencil buffer, four lights a texture (light i: channel i % 4 of texture
   i // 4), so V = 1 on the receiver and no separate clear is needed;
2. *cast*, per light and sample: every caster through the sample's shadow matrix, clipped to
   its slab, drawn as the flat colour (1 − alpha) (0: opaque or mirror; a caster whose texels
   are glass, :func:`texel_glass`, 1 − alpha · texel alpha, its texture sampled at the
   caster point's UV as the lit draws sample it) *multiplied* into the light's channel
   (blend dst·src, colour mask: that channel), depth "<" with the stitching offset, only
   where the mark is set; each pixel it reaches gets :data:`TOUCHED`. A projected triangle
   covers a pixel exactly when the pixel's shadow ray crosses that triangle inside the slab,
   so the channel ends at Π (1 − alpha), one factor per crossing: (1 − a)² through a closed
   glass (its light-facing and its far faces). Closed opaque casters draw only their
   light-facing faces (one zero is enough), transparent ones (textured ones too) every face.
   An area light's samples go four at a time into a scratch target cleared to 1, sample j of
   the four into channel j (its casters' flat colour is 1 in the other channels), in one
   draw; the four channels are then added into the light's channel times 1/k (which starts
   at m/k for the m samples that draw nothing);
3. *shade*: where the mark and :data:`TOUCHED` are set, redraw the receiver with the lit
   program reading each light's V (``lit.glsl``, ``VISIBILITY``), clearing both bits: C(V)
   replaces C(1). Then the marks left are cleared.

Receiver pixels no shadow reaches are never shaded again: they keep the opaque pass's C(1).
A polished floor (a receiver that is a mirror) is the exception: the reflection pass writes
its depth and its stencil level but leaves its colour to this pass (``rc.defer``), which
marks and shades the whole of it, C = a·C_mirror(V) + (1 − a)·C_reflected blended once over
its reflection (:meth:`PhysicalShadows.draw_plain`, C(1), where no shadow of any light can
be). So no correction is ever taken from a value already rounded to 8 bits.
Under MSAA the targets have the frame's samples and the redraws read them per sample.
"""
from __future__ import annotations

import weakref
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Callable

import numpy as np

from . import gl
from .area_light import physical_samples
from .base import RenderContext, View, bounding_rect
from .frame import DrawItem, Frame, Light
from .glstate import BLEND_ALPHA, Blend, GLState, Stencil
from .fullscreen import FullScreen
from .glsl import glsl_file, load_program
from .lit import LIT_SOURCE, MATERIAL_UNIT, VIS_UNITS, sampling_key
from .rules import casting_samples

if TYPE_CHECKING:
    import moderngl

    from .target import FrameTarget

SOURCE = glsl_file(Path(__file__).with_name("visibility.glsl"))
#: lights a visibility texture holds (its channels)
PER_TEXTURE = 4
#: the targets' format (moderngl dtype): RGBA16 unsigned normalized, V to 1/65535
FORMAT = "nu2"
#: texture unit of the scratch target (the visibility textures': ``lit.VIS_UNITS``)
SCRATCH_UNIT = 13
_NO_COLOR = (False, False, False, False)
#: dst·src on every channel: the cast multiplies the light's channel by (1 − alpha)
BLEND_PRODUCT = Blend("zero", "src_color", "zero", "src_alpha")
#: dst + src on colour, alpha kept: samples added into their light's channel
BLEND_ADD = Blend("one", "one", "zero", "one")
CLEAR_STATE = GLState()
_ONES = (gl.GLfloat * 4)(1.0, 1.0, 1.0, 1.0)


def channel(i: int) -> tuple[bool, bool, bool, bool]:
    """The colour mask of light ``i``'s channel in its texture."""
    return tuple(c == i % PER_TEXTURE for c in range(PER_TEXTURE))


def texel_glass(c: DrawItem) -> bool:
    """Does caster ``c`` let light through by its texels (not a mirror, a texture with texels
    of alpha < 1)?"""
    return not c.mirror and c.texture is not None and c.texture.has_alpha


def factors(casters: list[DrawItem]) -> np.ndarray:
    """What each caster lets through: 1 − alpha, 0 for an opaque one or a mirror, NaN for one
    whose texels are glass (:func:`texel_glass`: 1 − alpha · texel alpha, per fragment)."""
    return np.array([np.nan if texel_glass(c) else 0.0 if c.mirror or c.alpha >= 1.0
                     else 1.0 - float(c.alpha) for c in casters])


class Targets:
    """The visibility textures (16-bit unorm, a channel per light, four lights a texture)
    and the scratch target (RGBA16) of one :class:`FrameTarget`, with its samples and its
    depth-stencil buffer."""

    def __init__(self, ctx: moderngl.Context, target: FrameTarget, lights: int) -> None:
        self.target = weakref.ref(target)
        self.key = (target.glo, target.size_px, target.samples, lights)
        make = (lambda comps: ctx.texture(target.size_px, comps, dtype=FORMAT,
                                          samples=target.samples))
        # as many channels as lights (the last texture's fewer: less to write and blend)
        self.textures = [make(min(PER_TEXTURE, lights - j))
                         for j in range(0, lights, PER_TEXTURE)]
        self.scratch = make(4)
        self.fbos = [ctx.framebuffer(color_attachments=[t]) for t in self.textures]
        self.scratch_fbo = ctx.framebuffer(color_attachments=[self.scratch])
        for fbo in (*self.fbos, self.scratch_fbo):
            target.attach_depth_stencil(fbo.glo)
        target.bind()

    def serves(self, target: FrameTarget, lights: int) -> bool:
        return self.target() is target and self.key == (target.glo, target.size_px,
                                                         target.samples, lights)

    def release(self) -> None:
        for obj in (*self.fbos, self.scratch_fbo, *self.textures, self.scratch):
            obj.release()


class PhysicalShadows:
    """What the shadow pass owns for the physical light model: the sample-adding programs
    (single-sample and MSAA) and the targets (made on first use, again when the frame target
    or the number of lights' textures changes). ``mark`` and ``touched`` are the pass's
    stencil bits."""

    def __init__(self, mark: int, touched: int) -> None:
        self.mark, self.touched = mark, touched
        both = mark | touched
        #: step 1: V = 1 on the receiver's visible pixels, marked (only the first texture
        #: marks: more than four lights write their other textures' 1s with the mark kept)
        self.mark_state = GLState(depth_func="<=", depth_write=False,
                                  stencil=Stencil("always", mark, pass_="replace",
                                                  write_mask=mark))
        self.ones_state = GLState(depth_func="<=", depth_write=False)
        self.cast_state = GLState(depth_func="<", depth_write=False, blend=BLEND_PRODUCT,
                                  stencil=Stencil("==", both, mark, pass_="replace",
                                                  write_mask=touched), clip_distances=3)
        self.add_state = GLState(depth_test=False, depth_write=False, blend=BLEND_ADD,
                                 stencil=Stencil("==", mark, mark, write_mask=0))
        shade = Stencil("==", both, both, pass_="zero", write_mask=both)
        self.shade_state = GLState(depth_func="<=", depth_write=False, stencil=shade)
        #: a polished floor whose colour the reflection pass left to us (``rc.deferred``):
        #: C(V) blended over its reflection on every marked pixel
        self.over_state = GLState(depth_func="<=", depth_write=False, blend=BLEND_ALPHA,
                                  stencil=Stencil("==", mark, mark, pass_="zero",
                                                  write_mask=both))
        #: ... and, where no light's shadow can be, its colour C(1) as the reflection pass
        #: would have drawn it (with a box marked: where the mark is not set)
        self.plain_state = GLState(depth_func="<=", depth_write=False, blend=BLEND_ALPHA)
        self.unmarked_state = replace(self.plain_state,
                                      stencil=Stencil("==", 0, mark, write_mask=0))
        #: the marks no shadow reached cleared (the receiver drawn again, stencil only)
        self.clear_state = GLState(depth_func="<=", depth_write=False,
                                   color_write=_NO_COLOR,
                                   stencil=Stencil("always", 0, pass_="zero", write_mask=mark))
        self._programs: dict[bool, FullScreen] = {}
        self._texel: moderngl.Program | None = None  # casts casters whose texels are glass
        self._targets: Targets | None = None

    def setup(self, ctx: moderngl.Context) -> None:
        for ms in (False, True):
            self._program(ctx, ms)
        self._texel_program(ctx)

    def _texel_program(self, ctx: moderngl.Context) -> moderngl.Program:
        """``lit.glsl``'s flat program outputting 1 − (its flat colour) · texel alpha, the
        material's texture on :data:`~passes.lit.MATERIAL_UNIT` (compiled on first use)."""
        if self._texel is None:
            self._texel = load_program(ctx, LIT_SOURCE,
                                       fragment_defines=("FLAT_ONLY", "CAST_TEXEL_ALPHA"))
            self._texel["u_texture"].value = MATERIAL_UNIT
        return self._texel

    def _program(self, ctx: moderngl.Context, ms: bool) -> FullScreen:
        """The sample-adding stage, single-sample or MSAA (compiled on first use when
        :meth:`setup` was not called)."""
        fs = self._programs.get(ms)
        if fs is None:
            version = "#version 450 core\n" + ("#define MULTISAMPLE\n" if ms else "")
            fs = self._programs[ms] = FullScreen(ctx, version + SOURCE)
            fs["u_scratch"].value = SCRATCH_UNIT
        return fs

    def _targets_for(self, rc: RenderContext, lights: int) -> Targets:
        if self._targets is None or not self._targets.serves(rc.target, lights):
            if self._targets is not None:
                self._targets.release()
            self._targets = Targets(rc.ctx, rc.target, lights)
        return self._targets

    def draw_receiver(self, rc: RenderContext, view: View, frame: Frame, receiver: DrawItem,
                      plane, casters: list[DrawItem], *, offset, labels: list[str],
                      plan: Callable, deferred: bool = False) -> None:
        """Steps 1–3 for ``receiver`` (its ``plane`` = (n, d)) and every light of ``frame``.
        ``plan(light, label)`` is the pass's ``(notes, box, casts)`` of one hard light
        (a sample); ``deferred``: a mirror whose colour is still to be drawn over its reflection
        (:meth:`RenderContext.defer`): then it is, everywhere it is seen, with each point's
        V (no correction taken from 8-bit values afterwards)."""
        n, _ = plane
        size = frame.scene_size
        work = []  # (light index, k, samples drawing nothing, [(box, casts, sample)], box)
        for i, light in enumerate(frame.lights):
            samples = physical_samples(light, n)
            k = len(samples)
            casting, why = casting_samples(plane, light, samples, size)
            if why is not None:
                rc.note(f"{labels[i]}: {why}")
            notes, drawn = {}, []
            for s in samples[casting]:
                got, box, casts = plan(Light(position=s), labels[i])
                notes.update(dict.fromkeys(got))
                if box is not None:
                    drawn.append((box, casts, s))
            for note in notes:
                rc.note(note)
            if drawn:
                work.append((i, k, k - len(drawn), drawn,
                             bounding_rect([b for b, _, _ in drawn])))
        if not work:
            if deferred:
                self.draw_plain(rc, view, frame, receiver)
            return
        u_box = bounding_rect([w[-1] for w in work])
        targets = self._targets_for(rc, len(frame.lights))
        for j, fbo in enumerate(targets.fbos):
            gl.glBindFramebuffer(gl.FRAMEBUFFER, fbo.glo)
            rc.apply(replace(self.ones_state if j else self.mark_state, scissor=u_box), view)
            rc.painter.draw(receiver, view, flat=(1.0, 1.0, 1.0, 1.0))
        through = factors(casters)
        cast_state = replace(self.cast_state, polygon_offset=offset)
        for i, k, idle, drawn, box in work:
            fbo = targets.fbos[i // PER_TEXTURE].glo
            mask = channel(i)
            gl.glBindFramebuffer(gl.FRAMEBUFFER, fbo)
            if k == 1:
                s_box, casts, toward = drawn[0]
                self._cast(rc, view, casters, through, casts, toward,
                           replace(cast_state, color_write=mask, scissor=s_box))
                continue
            rc.apply(replace(CLEAR_STATE, color_write=mask, scissor=box), view)
            start = idle / k
            gl.glClearBufferfv(gl.COLOR, 0, (gl.GLfloat * 4)(start, start, start, start))
            add = self._program(rc.ctx, rc.target.samples > 0)
            add["u_weight"].value = 1.0 / k
            for g in range(0, len(drawn), PER_TEXTURE):
                group = drawn[g:g + PER_TEXTURE]
                gl.glBindFramebuffer(gl.FRAMEBUFFER, targets.scratch_fbo.glo)
                rc.apply(replace(CLEAR_STATE, scissor=box), view)
                gl.glClearBufferfv(gl.COLOR, 0, _ONES)
                self._cast_group(rc, view, casters, through, group,
                                 replace(cast_state, scissor=box))
                gl.glBindFramebuffer(gl.FRAMEBUFFER, fbo)
                rc.apply(replace(self.add_state, color_write=mask, scissor=box), view)
                add["u_use"].value = tuple(float(j < len(group)) for j in range(PER_TEXTURE))
                targets.scratch.use(location=SCRATCH_UNIT)
                add.draw()
                self._unbind(rc, SCRATCH_UNIT)
        rc.target.bind()
        if deferred:  # C(1) where the mark is not set, then C(V) where it is
            self.draw_plain(rc, view, frame, receiver, self.unmarked_state)
        self._shade(rc, view, frame, receiver, targets, u_box,
                    self.over_state if deferred else self.shade_state)
        if not deferred:  # (the deferred shade cleared every mark)
            rc.apply(replace(self.clear_state, scissor=u_box), view)
            rc.painter.draw(receiver, view, flat=(0.0, 0.0, 0.0, 0.0))

    def draw_plain(self, rc: RenderContext, view: View, frame: Frame, mirror: DrawItem,
                   state: GLState | None = None) -> None:
        """A deferred mirror's own colour over its reflection, C(1), where no shadow needs
        drawing on it (the reflection pass's resolve, late; in ``state``)."""
        rc.painter.set_lights(frame, view)
        rc.apply(state or self.plain_state, view)
        rc.painter.draw(mirror, view)

    def _shade(self, rc: RenderContext, view: View, frame: Frame, receiver: DrawItem,
               targets: Targets, box, state: GLState) -> None:
        """Step 3: the receiver's touched pixels (in ``state``: e.g. every marked pixel of a
        deferred mirror) shaded again with each light's V."""
        painter = rc.painter
        painter.set_lights(frame, view, visibility=len(targets.textures),
                           multisample=rc.target.samples > 0)
        units = VIS_UNITS[:len(targets.textures)]
        for unit, tex in zip(units, targets.textures):
            tex.use(location=unit)
        rc.apply(replace(state, scissor=box), view)
        painter.draw(receiver, view)
        for unit in units:
            self._unbind(rc, unit)

    def _cast(self, rc: RenderContext, view: View, casters: list[DrawItem],
              through: np.ndarray, casts, toward: np.ndarray, state: GLState) -> None:
        """The draws ``casts`` of the pass's plan for the (sample) light ``toward``, each
        caster as its flat (1 − alpha) (:meth:`_draw_casts`)."""
        for culled, pick, world, planes in casts:
            rc.apply(replace(state, cull="back" if culled else None), view)
            rows = through[pick]
            texel = np.isnan(rows)
            if texel.any():  # its alpha in every channel (the colour mask picks the light's)
                rows = np.where(texel, [casters[i].alpha for i in pick], rows)
            flat = np.repeat(rows[:, None], 4, axis=1)
            self._draw_casts(rc, view, [casters[i] for i in pick], flat, texel, world, planes,
                             faces="front" if culled else "all", toward=toward)

    def _cast_group(self, rc: RenderContext, view: View, casters: list[DrawItem],
                    through: np.ndarray, group, state: GLState) -> None:
        """Up to four samples' draws (``group``: (box, casts, sample)) at once into the
        scratch target, sample j into channel j: each caster instance's flat colour is 1 but
        (1 − alpha) in its sample's channel, so the product blend leaves the other channels
        alone (:meth:`_draw_casts`)."""
        for culled in (True, False):
            items, world, planes, flat, texels = [], [], [], [], []
            for j, (_, casts, _) in enumerate(group):
                for c, pick, w, p in casts:
                    if c == culled:
                        items += [casters[i] for i in pick]
                        world.append(w)
                        planes.append(p)
                        f = np.ones((len(pick), PER_TEXTURE))
                        f[:, j] = through[pick]
                        texel = np.isnan(f[:, j])
                        if texel.any():  # its alpha in channel j, 0 elsewhere
                            f[texel] = 0.0
                            f[texel, j] = [casters[pick[k]].alpha for k in np.flatnonzero(texel)]
                        flat.append(f)
                        texels.append(texel)
            if items:
                rc.apply(replace(state, cull="back" if culled else None), view)
                self._draw_casts(rc, view, items, np.concatenate(flat), np.concatenate(texels),
                                 np.concatenate(world), np.concatenate(planes))

    def _draw_casts(self, rc: RenderContext, view: View, items: list[DrawItem],
                    flat: np.ndarray, texel: np.ndarray, world: np.ndarray, planes: np.ndarray,
                    **faces) -> None:
        """``items`` through their shadow matrices ``world`` (N, 4, 4), clipped by
        ``planes``, as their rows of ``flat`` (N, 4): the colour a caster multiplies in, or
        for one whose texels are glass (``texel`` (N,) bool, :func:`texel_glass`; drawn per
        texture, with :meth:`_texel_program`) its alpha in the channels it casts into (0 in
        the others), so that it multiplies in 1 − alpha · texel alpha there. ``faces``:
        ``draw_batch``'s ``faces`` and ``toward``."""
        if not texel.any():
            rc.painter.draw_batch(items, view, flat=flat, world_from_local=world,
                                  clip_planes_local=planes, **faces)
            return
        groups: dict = {None: list(np.flatnonzero(~texel))}
        for k in np.flatnonzero(texel):
            groups.setdefault(sampling_key(items[k].texture), []).append(k)
        for key, rows in groups.items():
            if not rows:
                continue
            program = None
            if key is not None:
                program = self._texel_program(rc.ctx)
                rc.painter.use_material_texture(items[rows[0]].texture)
            rc.painter.draw_batch([items[k] for k in rows], view, flat=flat[rows],
                                  world_from_local=world[rows], clip_planes_local=planes[rows],
                                  flat_program=program, **faces)

    @staticmethod
    def _unbind(rc: RenderContext, unit: int) -> None:
        gl.glActiveTexture(gl.TEXTURE0 + unit)
        gl.glBindTexture(gl.TEXTURE_2D_MULTISAMPLE if rc.target.samples else gl.TEXTURE_2D, 0)
        gl.glActiveTexture(gl.TEXTURE0)

    def release(self) -> None:
        for fs in self._programs.values():
            fs.release()
        self._programs.clear()
        if self._texel is not None:
            self._texel.release()
            self._texel = None
        if self._targets is not None:
            self._targets.release()
            self._targets = None

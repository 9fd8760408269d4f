"""The one tracker that issues :class:`~passes.glstate.GLState` to the current context.

:meth:`StateTracker.apply` issues only what differs from the state it believes current. The GL
calls between two states depend on the two states alone, so they are worked out once per
pair (by value: states hash once, and :func:`~passes.glstate.changed` gives the same object
for the same arguments) and replayed (:func:`passes.gl.replayable`: without ctypes' argument
conversion per call): a frame asks for the same few transitions every time.
"""
from __future__ import annotations

from . import gl
from .glstate import (_CLIP, _EQUATIONS, _POLYGON_MODES, _PROVOKING, BASELINE, BLEND_FACTORS,
                      DEPTH_FUNCS, LOGIC_OPS, MAX_CLIP_DISTANCES, RASTER_CAPS, STENCIL_OPS,
                      GLState, RasterState, Stencil)

#: (state believed current or None, state wanted, sRGB target) -> the GL calls between them;
#: cleared at _TRANSITIONS_KEPT entries
_TRANSITIONS: dict = {}
_TRANSITIONS_KEPT = 1024
_NO_STENCIL = Stencil()


class StateTracker:
    """Issues GLState changes to the current context, only what differs from the last state.

    It assumes nobody else changes these states; call :meth:`force` after code that might.
    ``srgb`` (:meth:`set_srgb`: a frame into the physical light model's sRGB target) turns
    GL_FRAMEBUFFER_SRGB on for every state that writes colour (:func:`srgb_on`)."""

    def __init__(self) -> None:
        self.current: GLState | None = None
        self.srgb = False
        #: (id of the state believed current, id of the state wanted, sRGB) -> (those two
        #: states, the calls between them): the transitions this tracker made, found without
        #: hashing the states (checked by identity: an id may be reused once its state is gone)
        self._by_id: dict = {}

    def set_srgb(self, on: bool) -> None:
        """GL_FRAMEBUFFER_SRGB on for the states that write colour (``on``), or as the states
        say (off)."""
        if on != self.srgb or self.current is None:
            self.srgb = on
            fn, args = _cap(gl.FRAMEBUFFER_SRGB, on if self.current is None
                            else srgb_on(self.current, on))
            fn(*args)

    def force(self, state: GLState = BASELINE) -> None:
        """Issue every field of ``state``, whatever is believed current."""
        self.current = None
        self.apply(state)

    def apply(self, s: GLState) -> None:
        c = self.current
        if c is s:
            return
        hit = self._by_id.get((id(c), id(s), self.srgb))
        if hit is not None and hit[0] is c and hit[1] is s:
            calls = hit[2]
        else:
            if c is not None and hash(c) == hash(s) and c == s:
                return
            key = (c, s, self.srgb)
            calls = _TRANSITIONS.get(key)
            if calls is None:
                if len(_TRANSITIONS) >= _TRANSITIONS_KEPT:
                    _TRANSITIONS.clear()
                calls = _TRANSITIONS[key] = tuple(gl.replayable(fn, args) for fn, args
                                                      in _transition(c, s, self.srgb))
            if len(self._by_id) >= _TRANSITIONS_KEPT:
                self._by_id.clear()
            self._by_id[(id(c), id(s), self.srgb)] = (c, s, calls)
        for fn, args in calls:
            fn(*args)
        self.current = s


def srgb_on(s: GLState, srgb: bool) -> bool:
    """Is GL_FRAMEBUFFER_SRGB on in state ``s``: asked for by the state itself, or (``srgb``:
    drawing into an sRGB target) the state writes red, green or blue. A draw that writes no
    colour leaves it off, so llvmpipe does not decode and encode pixels it keeps (the
    stencil marks of mirrors and shadows: the standard physical frame takes 0.94x the time
    it takes with the switch on throughout, docs/shadows.md)."""
    return "framebuffer_srgb" in s.raster.enabled or (srgb and any(s.color_write[:3]))


def _cap(cap: int, on: bool) -> tuple:
    return (gl.glEnable if on else gl.glDisable), (cap,)


def _transition(c: GLState | None, s: GLState, srgb: bool = False) -> list[tuple]:
    """The GL calls ``(function, arguments)`` that take state ``c`` (None: unknown, every
    field issued) to ``s``; ``srgb``: into an sRGB target (GL_FRAMEBUFFER_SRGB as
    :func:`srgb_on` says)."""
    out = []
    full = c is None
    if full or c.depth_test != s.depth_test:
        out.append(_cap(gl.DEPTH_TEST, s.depth_test))
    if full or c.depth_func != s.depth_func:
        out.append((gl.glDepthFunc, (DEPTH_FUNCS[s.depth_func],)))
    if full or c.depth_write != s.depth_write:
        out.append((gl.glDepthMask, (int(s.depth_write),)))
    if full or c.color_write != s.color_write:
        out.append((gl.glColorMask, tuple(int(b) for b in s.color_write)))
    if full or c.blend != s.blend:
        if full or (c.blend is None) != (s.blend is None):
            out.append(_cap(gl.BLEND, s.blend is not None))
        if full:
            out.append((gl.glBlendEquation, (gl.FUNC_ADD,)))  # the only one GLState uses
        if s.blend is not None and (full or c.blend is None or c.blend != s.blend):
            b = s.blend
            out.append((gl.glBlendFuncSeparate, (
                BLEND_FACTORS[b.src_rgb], BLEND_FACTORS[b.dst_rgb],
                BLEND_FACTORS[b.src_alpha], BLEND_FACTORS[b.dst_alpha])))
    if full or c.logic_op != s.logic_op:
        if full or (c.logic_op is None) != (s.logic_op is None):
            out.append(_cap(gl.COLOR_LOGIC_OP, s.logic_op is not None))
        # off, the mode goes back to GL's default (a plugin enabling the cap gets COPY)
        out.append((gl.glLogicOp, (LOGIC_OPS[s.logic_op or "copy"],)))
    if full or c.cull != s.cull:
        if full or (c.cull is None) != (s.cull is None):
            out.append(_cap(gl.CULL_FACE, s.cull is not None))
        if s.cull is not None:
            out.append((gl.glCullFace, (gl.BACK if s.cull == "back" else gl.FRONT,)))
    if full or c.front_face != s.front_face:
        out.append((gl.glFrontFace, (gl.CCW if s.front_face == "ccw" else gl.CW,)))
    if full or c.stencil != s.stencil:
        if full or (c.stencil is None) != (s.stencil is None):
            out.append(_cap(gl.STENCIL_TEST, s.stencil is not None))
        st = s.stencil or _NO_STENCIL
        old = _NO_STENCIL if full else (c.stencil or _NO_STENCIL)
        if full or (old.func, old.ref, old.mask) != (st.func, st.ref, st.mask):
            out.append((gl.glStencilFunc, (DEPTH_FUNCS[st.func], st.ref, st.mask)))
        if full or (old.fail, old.depth_fail, old.pass_) != (st.fail, st.depth_fail, st.pass_):
            out.append((gl.glStencilOp, (STENCIL_OPS[st.fail], STENCIL_OPS[st.depth_fail],
                                         STENCIL_OPS[st.pass_])))
        if full or old.write_mask != st.write_mask:
            out.append((gl.glStencilMask, (st.write_mask,)))
    if full or c.polygon_offset != s.polygon_offset:
        if full or (c.polygon_offset is None) != (s.polygon_offset is None):
            out.append(_cap(gl.POLYGON_OFFSET_FILL, s.polygon_offset is not None))
        if s.polygon_offset is not None:
            out.append((gl.glPolygonOffset, tuple(s.polygon_offset)))
    if full or c.clip_distances != s.clip_distances:
        lo, hi = (0, MAX_CLIP_DISTANCES) if full else sorted((c.clip_distances,
                                                               s.clip_distances))
        for i in range(lo, hi):  # only the distances whose state changes
            out.append(_cap(gl.CLIP_DISTANCE0 + i, i < s.clip_distances))
    if full or c.scissor != s.scissor:
        if full or (c.scissor is None) != (s.scissor is None):
            out.append(_cap(gl.SCISSOR_TEST, s.scissor is not None))
        if s.scissor is not None:
            out.append((gl.glScissor, tuple(s.scissor)))
    if full or (c.raster is not s.raster and c.raster != s.raster):
        out.extend(_raster(s.raster))
    if full or srgb_on(c, srgb) != srgb_on(s, srgb):
        out.append(_cap(gl.FRAMEBUFFER_SRGB, srgb_on(s, srgb)))
    return out


def _raster(r: RasterState) -> list[tuple]:
    """The calls that issue every field of ``r`` but GL_FRAMEBUFFER_SRGB (:func:`_transition`
    sets it; the stencil's back face: the stencil block sets both faces)."""
    out = [(gl.glPolygonMode, (gl.FRONT_AND_BACK, _POLYGON_MODES[r.polygon_mode])),
           (gl.glDepthRange, tuple(r.depth_range)),
           (gl.glBlendEquationSeparate, tuple(_EQUATIONS[e] for e in r.blend_equation)),
           (gl.glBlendColor, tuple(r.blend_color)),
           (gl.glPointSize, (r.point_size,)), (gl.glLineWidth, (r.line_width,)),
           (gl.glProvokingVertex, (_PROVOKING[r.provoking_vertex],)),
           (gl.glClipControl, tuple(_CLIP[c] for c in r.clip_control))]
    out.extend(_cap(cap, name in r.enabled) for name, cap in RASTER_CAPS.items()
               if cap != gl.FRAMEBUFFER_SRGB)
    return out

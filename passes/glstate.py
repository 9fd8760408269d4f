"""GL state as frozen data, and the one tracker that issues it.

A pass declares the :class:`GLState` each of its draws needs; :class:`StateTracker.apply`
issues only what differs from what is current (cf. three.js ``WebGLState``), and the chain
returns to ``GLState()``, the baseline, after every pass. :func:`read_back` asks the driver
(glGet) what is really set, for tests.

Baseline: depth test on (LESS) with depth writes, colour writes on, no blending, no culling,
counter-clockwise front faces, stencil test off with write mask 0xFF, no polygon offset, no
clip distances, no scissor.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

from . import gl

DEPTH_FUNCS = {"never": gl.NEVER, "<": gl.LESS, "==": gl.EQUAL, "<=": gl.LEQUAL,
               ">": gl.GREATER, "!=": gl.NOTEQUAL, ">=": gl.GEQUAL, "always": gl.ALWAYS}
STENCIL_OPS = {"keep": gl.KEEP, "zero": gl.ZERO, "replace": gl.REPLACE, "incr": gl.INCR,
               "decr": gl.DECR, "invert": gl.INVERT}
BLEND_FACTORS = {"zero": gl.ZERO, "one": gl.ONE, "src_alpha": gl.SRC_ALPHA,
                 "one_minus_src_alpha": gl.ONE_MINUS_SRC_ALPHA, "dst_alpha": gl.DST_ALPHA,
                 "one_minus_dst_alpha": gl.ONE_MINUS_DST_ALPHA}
MAX_CLIP_DISTANCES = 8


@dataclass(frozen=True)
class Blend:
    """glBlendFuncSeparate factors (names of :data:`BLEND_FACTORS`), equation FUNC_ADD."""

    src_rgb: str = "src_alpha"
    dst_rgb: str = "one_minus_src_alpha"
    src_alpha: str = "one"
    dst_alpha: str = "one_minus_src_alpha"

    def __post_init__(self):
        for f in (self.src_rgb, self.dst_rgb, self.src_alpha, self.dst_alpha):
            if f not in BLEND_FACTORS:
                raise ValueError(f"unknown blend factor {f!r}; allowed: {sorted(BLEND_FACTORS)}")


#: C = a·Cfrag + (1 − a)·Cframebuffer on colour (eq. 1 of the seed); alpha accumulates coverage.
BLEND_ALPHA = Blend()


@dataclass(frozen=True)
class Stencil:
    """glStencilFunc(func, ref, mask), glStencilOp(fail, depth_fail, pass_), glStencilMask(write_mask).

    ``func`` is a :data:`DEPTH_FUNCS` name comparing ``ref & mask`` with ``stencil & mask``.
    """

    func: str = "always"
    ref: int = 0
    mask: int = 0xFF
    fail: str = "keep"
    depth_fail: str = "keep"
    pass_: str = "keep"
    write_mask: int = 0xFF

    def __post_init__(self):
        if self.func not in DEPTH_FUNCS:
            raise ValueError(f"unknown stencil func {self.func!r}; allowed: {sorted(DEPTH_FUNCS)}")
        for op in (self.fail, self.depth_fail, self.pass_):
            if op not in STENCIL_OPS:
                raise ValueError(f"unknown stencil op {op!r}; allowed: {sorted(STENCIL_OPS)}")
        for v in (self.ref, self.mask, self.write_mask):
            if not 0 <= v <= 0xFF:
                raise ValueError(f"stencil value {v!r} outside 0..255")

    def require(self, ref: int, mask: int) -> "Stencil":
        """This stencil state, passing only where ``stencil & mask == ref`` as well, and never
        writing the bits of ``mask``. Used to confine a whole sub-chain to a stencil region."""
        if self.func == "always":
            return replace(self, func="==", ref=self.ref | ref, mask=mask,
                           write_mask=self.write_mask & ~mask & 0xFF)
        if self.func != "==":
            raise ValueError(f"stencil func {self.func!r} cannot be confined to a region")
        return replace(self, ref=self.ref | ref, mask=self.mask | mask,
                       write_mask=self.write_mask & ~mask & 0xFF)


@dataclass(frozen=True)
class GLState:
    """Everything a draw may change, as data. ``GLState()`` is the baseline."""

    depth_test: bool = True
    depth_func: str = "<"
    depth_write: bool = True
    color_write: tuple[bool, bool, bool, bool] = (True, True, True, True)
    blend: Blend | None = None
    cull: str | None = None  # None | "back" | "front"
    front_face: str = "ccw"  # "ccw" | "cw"
    stencil: Stencil | None = None
    polygon_offset: tuple[float, float] | None = None  # (factor, units), FILL
    clip_distances: int = 0
    scissor: tuple[int, int, int, int] | None = None  # x, y, w, h in pixels from bottom-left

    def __post_init__(self):
        if self.depth_func not in DEPTH_FUNCS:
            raise ValueError(f"unknown depth func {self.depth_func!r}; allowed: {sorted(DEPTH_FUNCS)}")
        if self.cull not in (None, "back", "front"):
            raise ValueError(f"cull must be None, 'back' or 'front', not {self.cull!r}")
        if self.front_face not in ("ccw", "cw"):
            raise ValueError(f"front_face must be 'ccw' or 'cw', not {self.front_face!r}")
        if not 0 <= self.clip_distances <= MAX_CLIP_DISTANCES:
            raise ValueError(f"clip_distances must be 0..{MAX_CLIP_DISTANCES}")


BASELINE = GLState()


def _set_cap(cap: int, on: bool) -> None:
    (gl.glEnable if on else gl.glDisable)(cap)


class StateTracker:
    """Issues GLState changes to the current context, only what differs from the last state.

    It assumes nobody else changes these states; call :meth:`force` after code that might.
    """

    def __init__(self) -> None:
        self.current: GLState | None = None

    def force(self, state: GLState = BASELINE) -> None:
        """Issue every field of ``state``, whatever is believed current."""
        self.current = None
        self.apply(state)

    def apply(self, s: GLState) -> None:
        c = self.current
        if c is s or c == s:
            return
        full = c is None
        if full or c.depth_test != s.depth_test:
            _set_cap(gl.DEPTH_TEST, s.depth_test)
        if full or c.depth_func != s.depth_func:
            gl.glDepthFunc(DEPTH_FUNCS[s.depth_func])
        if full or c.depth_write != s.depth_write:
            gl.glDepthMask(int(s.depth_write))
        if full or c.color_write != s.color_write:
            gl.glColorMask(*(int(b) for b in s.color_write))
        if full or c.blend != s.blend:
            if full or (c.blend is None) != (s.blend is None):
                _set_cap(gl.BLEND, s.blend is not None)
            if full:
                gl.glBlendEquation(gl.FUNC_ADD)  # the only equation GLState uses
            if s.blend is not None and (full or c.blend is None or c.blend != s.blend):
                b = s.blend
                gl.glBlendFuncSeparate(BLEND_FACTORS[b.src_rgb], BLEND_FACTORS[b.dst_rgb],
                                       BLEND_FACTORS[b.src_alpha], BLEND_FACTORS[b.dst_alpha])
        if full or c.cull != s.cull:
            if full or (c.cull is None) != (s.cull is None):
                _set_cap(gl.CULL_FACE, s.cull is not None)
            if s.cull is not None:
                gl.glCullFace(gl.BACK if s.cull == "back" else gl.FRONT)
        if full or c.front_face != s.front_face:
            gl.glFrontFace(gl.CCW if s.front_face == "ccw" else gl.CW)
        if full or c.stencil != s.stencil:
            if full or (c.stencil is None) != (s.stencil is None):
                _set_cap(gl.STENCIL_TEST, s.stencil is not None)
            st = s.stencil or _NO_STENCIL
            old = _NO_STENCIL if full else (c.stencil or _NO_STENCIL)
            if full or (old.func, old.ref, old.mask) != (st.func, st.ref, st.mask):
                gl.glStencilFunc(DEPTH_FUNCS[st.func], st.ref, st.mask)
            if full or (old.fail, old.depth_fail, old.pass_) != (st.fail, st.depth_fail, st.pass_):
                gl.glStencilOp(STENCIL_OPS[st.fail], STENCIL_OPS[st.depth_fail],
                               STENCIL_OPS[st.pass_])
            if full or old.write_mask != st.write_mask:
                gl.glStencilMask(st.write_mask)
        if full or c.polygon_offset != s.polygon_offset:
            if full or (c.polygon_offset is None) != (s.polygon_offset is None):
                _set_cap(gl.POLYGON_OFFSET_FILL, s.polygon_offset is not None)
            if s.polygon_offset is not None:
                gl.glPolygonOffset(*s.polygon_offset)
        if full or c.clip_distances != s.clip_distances:
            lo, hi = (0, MAX_CLIP_DISTANCES) if full else sorted((c.clip_distances,
                                                                   s.clip_distances))
            for i in range(lo, hi):  # only the distances whose state changes
                _set_cap(gl.CLIP_DISTANCE0 + i, i < s.clip_distances)
        if full or c.scissor != s.scissor:
            if full or (c.scissor is None) != (s.scissor is None):
                _set_cap(gl.SCISSOR_TEST, s.scissor is not None)
            if s.scissor is not None:
                gl.glScissor(*s.scissor)
        self.current = s


_NO_STENCIL = Stencil()


def read_back() -> GLState:
    """The state the driver reports (glGet / glIsEnabled), as a GLState, for tests.

    Factors of disabled features (blend factors, stencil func, polygon offset values, scissor
    box) are reported only when the feature is on, except the stencil write mask, which gates
    clears and is therefore always part of the state.
    """
    inv_depth = {v: k for k, v in DEPTH_FUNCS.items()}
    inv_ops = {v: k for k, v in STENCIL_OPS.items()}
    inv_blend = {v: k for k, v in BLEND_FACTORS.items()}
    blend = None
    if gl.is_enabled(gl.BLEND):
        blend = Blend(*(inv_blend[gl.get_int(q)] for q in (
            gl.BLEND_SRC_RGB, gl.BLEND_DST_RGB, gl.BLEND_SRC_ALPHA, gl.BLEND_DST_ALPHA)))
    cull = None
    if gl.is_enabled(gl.CULL_FACE):
        cull = "back" if gl.get_int(gl.CULL_FACE_MODE) == gl.BACK else "front"
    write_mask = gl.get_int(gl.STENCIL_WRITEMASK) & 0xFF
    stencil = None
    if gl.is_enabled(gl.STENCIL_TEST):
        stencil = Stencil(inv_depth[gl.get_int(gl.STENCIL_FUNC)], gl.get_int(gl.STENCIL_REF),
                          gl.get_int(gl.STENCIL_VALUE_MASK) & 0xFF,
                          inv_ops[gl.get_int(gl.STENCIL_FAIL)],
                          inv_ops[gl.get_int(gl.STENCIL_PASS_DEPTH_FAIL)],
                          inv_ops[gl.get_int(gl.STENCIL_PASS_DEPTH_PASS)], write_mask)
    elif write_mask != 0xFF:
        stencil = Stencil(write_mask=write_mask)  # a leaked write mask shows up as a difference
    offset = None
    if gl.is_enabled(gl.POLYGON_OFFSET_FILL):
        offset = (gl.get_float(gl.POLYGON_OFFSET_FACTOR), gl.get_float(gl.POLYGON_OFFSET_UNITS))
    clips = 0
    for i in range(MAX_CLIP_DISTANCES):
        if gl.is_enabled(gl.CLIP_DISTANCE0 + i):
            clips = i + 1
    scissor = tuple(gl.get_int(gl.SCISSOR_BOX, 4)) if gl.is_enabled(gl.SCISSOR_TEST) else None
    return GLState(
        depth_test=gl.is_enabled(gl.DEPTH_TEST),
        depth_func=inv_depth[gl.get_int(gl.DEPTH_FUNC)],
        depth_write=gl.get_bools(gl.DEPTH_WRITEMASK, 1)[0],
        color_write=gl.get_bools(gl.COLOR_WRITEMASK, 4),
        blend=blend, cull=cull,
        front_face="ccw" if gl.get_int(gl.FRONT_FACE_Q) == gl.CCW else "cw",
        stencil=stencil, polygon_offset=offset, clip_distances=clips, scissor=scissor)

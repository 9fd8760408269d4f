"""GL state as frozen data, and what the driver reports of it.

A pass declares the :class:`GLState` each of its draws needs; the one tracker
(:class:`passes.tracker.StateTracker`) issues only what differs from what is current (cf.
three.js ``WebGLState``), and the chain returns to ``GLState()``, the baseline, after every
pass. :func:`read_back` asks the driver (glGet) what is really set, for tests and for the
chain's check of plugins.

:class:`RasterState` (a separate block, below) is the rest of what a draw's
pixels depend on that no pass declares: polygon mode, rasterizer discard, depth range and
clamp, blend equation and colour, clip control, the stencil's back-face state, multisample
and sample-coverage switches... Its baseline is a fresh moderngl context's;
``GLState.raster`` carries it, the tracker's ``force`` restores it, :func:`read_back`
reports it.

Baseline: depth test on (LESS) with depth writes, colour writes on, no blending, no logic op,
no culling, counter-clockwise front faces, stencil test off with write mask 0xFF, no polygon
offset, no clip distances, no scissor.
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
#: glLogicOp modes a draw may declare (``GLState.logic_op``; "copy" is GL's default mode)
LOGIC_OPS = {"copy": gl.COPY, "or": gl.OR}
MAX_CLIP_DISTANCES = 8
#: glBlendFunc factors by name: the alpha ones above and the colour ones. No constant-colour
#: factors: a fragment stage that outputs the constant gets that blend from ``src_color``
#: (and the blend colour stays raster state, below).
BLEND_FACTORS.update(src_color=gl.SRC_COLOR, one_minus_src_color=gl.ONE_MINUS_SRC_COLOR,
                     dst_color=gl.DST_COLOR, one_minus_dst_color=gl.ONE_MINUS_DST_COLOR)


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
#: C = Cfrag·Cframebuffer on colour (a vignette, a colour filter), alpha kept.
BLEND_MULTIPLY = Blend("zero", "src_color", "zero", "one")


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


# --- The rest of the rasterizer's state ------------------------------------------------------
# No pass declares these; a plugin that sets one (glPolygonMode(GL_LINE), rasterizer discard,
# glDepthRange...) changes pixels without touching the fields above, so the chain's check
# compares them too, and force() puts them back.

#: switches (glEnable caps) of RasterState.enabled, by name
RASTER_CAPS = {
    "rasterizer_discard": gl.RASTERIZER_DISCARD, "depth_clamp": gl.DEPTH_CLAMP,
    "multisample": gl.MULTISAMPLE,
    "sample_alpha_to_coverage": gl.SAMPLE_ALPHA_TO_COVERAGE,
    "sample_alpha_to_one": gl.SAMPLE_ALPHA_TO_ONE, "sample_coverage": gl.SAMPLE_COVERAGE,
    "sample_shading": gl.SAMPLE_SHADING, "sample_mask": gl.SAMPLE_MASK,
    "polygon_smooth": gl.POLYGON_SMOOTH, "dither": gl.DITHER,
    "framebuffer_srgb": gl.FRAMEBUFFER_SRGB, "primitive_restart": gl.PRIMITIVE_RESTART,
    "primitive_restart_fixed_index": gl.PRIMITIVE_RESTART_FIXED_INDEX,
    "program_point_size": gl.PROGRAM_POINT_SIZE,
}
_POLYGON_MODES = {"fill": gl.FILL, "line": gl.LINE, "point": gl.POINT}
_EQUATIONS = {"add": gl.FUNC_ADD, "subtract": 0x800A, "reverse_subtract": 0x800B,
              "min": 0x8007, "max": 0x8008}
_PROVOKING = {"first": gl.FIRST_VERTEX_CONVENTION, "last": gl.LAST_VERTEX_CONVENTION}
_CLIP = {"lower_left": gl.LOWER_LEFT, "upper_left": gl.UPPER_LEFT,
         "negative_one_to_one": gl.NEGATIVE_ONE_TO_ONE, "zero_to_one": gl.ZERO_TO_ONE}


@dataclass(frozen=True)
class RasterState:
    """The rest of the rasterizer's state, as data; ``RasterState()`` is a fresh moderngl
    context's (which switches primitive restart on). ``enabled`` names the
    :data:`RASTER_CAPS` that are on; ``stencil_back_same``: the back-face stencil state is
    the front's (the tracker sets both faces at once)."""

    polygon_mode: str = "fill"
    depth_range: tuple[float, float] = (0.0, 1.0)
    blend_equation: tuple[str, str] = ("add", "add")  # rgb, alpha
    blend_color: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    point_size: float = 1.0
    line_width: float = 1.0
    provoking_vertex: str = "last"
    clip_control: tuple[str, str] = ("lower_left", "negative_one_to_one")
    enabled: frozenset = frozenset({"multisample", "dither", "primitive_restart"})
    stencil_back_same: bool = True

    def diff(self, other: "RasterState") -> list[str]:
        """``other``'s fields that differ from these, as ``name=value`` (caps as
        ``+name`` / ``-name``)."""
        out = [f"{k}={getattr(other, k)!r}" for k in RasterState.__dataclass_fields__
               if k != "enabled" and getattr(other, k) != getattr(self, k)]
        out += [f"+{c}" for c in sorted(other.enabled - self.enabled)]
        out += [f"-{c}" for c in sorted(self.enabled - other.enabled)]
        return out


RASTER_BASELINE = RasterState()


@dataclass(frozen=True)
class GLState:
    """Everything a draw may change, as data. ``GLState()`` is the baseline."""

    depth_test: bool = True
    depth_func: str = "<"
    depth_write: bool = True
    color_write: tuple[bool, bool, bool, bool] = (True, True, True, True)
    blend: Blend | None = None
    #: a :data:`LOGIC_OPS` name: the colour written is (fragment OP framebuffer), bit by bit
    #: (unsigned normalized and integer targets; it replaces blending there), or None: off
    logic_op: str | None = None
    cull: str | None = None  # None | "back" | "front"
    front_face: str = "ccw"  # "ccw" | "cw"
    stencil: Stencil | None = None
    polygon_offset: tuple[float, float] | None = None  # (factor, units), FILL
    clip_distances: int = 0
    scissor: tuple[int, int, int, int] | None = None  # x, y, w, h in pixels from bottom-left
    raster: RasterState = RASTER_BASELINE  # what no pass declares (above)

    def __post_init__(self):
        if self.depth_func not in DEPTH_FUNCS:
            raise ValueError(f"unknown depth func {self.depth_func!r}; allowed: {sorted(DEPTH_FUNCS)}")
        if self.logic_op is not None and self.logic_op not in LOGIC_OPS:
            raise ValueError(f"unknown logic op {self.logic_op!r}; allowed: {sorted(LOGIC_OPS)}")
        if self.cull not in (None, "back", "front"):
            raise ValueError(f"cull must be None, 'back' or 'front', not {self.cull!r}")
        if self.front_face not in ("ccw", "cw"):
            raise ValueError(f"front_face must be 'ccw' or 'cw', not {self.front_face!r}")
        if not 0 <= self.clip_distances <= MAX_CLIP_DISTANCES:
            raise ValueError(f"clip_distances must be 0..{MAX_CLIP_DISTANCES}")

    def __hash__(self) -> int:
        """By value, as a frozen dataclass's, but worked out once per state (states are
        looked up and compared per draw)."""
        h = self.__dict__.get("_hash")
        if h is None:
            h = hash(tuple(getattr(self, f) for f in self.__dataclass_fields__))
            object.__setattr__(self, "_hash", h)
        return h


BASELINE = GLState()

#: (state, changes) -> the changed state, for :func:`changed`; cleared at _CHANGED_LIMIT
_CHANGED: dict = {}
_CHANGED_LIMIT = 4096


def changed(state: GLState, **fields) -> GLState:
    """``dataclasses.replace(state, **fields)``, kept by value: the same arguments give the
    same object (draws ask for the same few states every frame; the tracker then compares
    them by identity). ``fields`` must be hashable (a cull name, a scissor tuple)."""
    key = (state, *sorted(fields.items()))
    hit = _CHANGED.get(key)
    if hit is None:
        if len(_CHANGED) >= _CHANGED_LIMIT:
            _CHANGED.clear()
        hit = _CHANGED[key] = replace(state, **fields)
    return hit


def read_back() -> GLState:
    """The state the driver reports (glGet / glIsEnabled), as a GLState, for tests.

    Factors of disabled features (blend factors, stencil func, polygon offset values, scissor
    box) are reported only when the feature is on, except the stencil write mask, which gates
    clears and is therefore always part of the state.
    """
    inv_depth = {v: k for k, v in DEPTH_FUNCS.items()}
    inv_ops = {v: k for k, v in STENCIL_OPS.items()}
    blend = None
    if gl.is_enabled(gl.BLEND):
        blend = _blend_named(*(_name(BLEND_FACTORS, gl.get_int(q)) for q in (
            gl.BLEND_SRC_RGB, gl.BLEND_DST_RGB, gl.BLEND_SRC_ALPHA, gl.BLEND_DST_ALPHA)))
    logic_op = None
    if gl.is_enabled(gl.COLOR_LOGIC_OP):
        logic_op = _name(LOGIC_OPS, gl.get_int(gl.LOGIC_OP_MODE))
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
        raster=read_raster(),
        depth_test=gl.is_enabled(gl.DEPTH_TEST),
        depth_func=inv_depth[gl.get_int(gl.DEPTH_FUNC)],
        depth_write=gl.get_bools(gl.DEPTH_WRITEMASK, 1)[0],
        color_write=gl.get_bools(gl.COLOR_WRITEMASK, 4),
        blend=blend, logic_op=logic_op, cull=cull,
        front_face="ccw" if gl.get_int(gl.FRONT_FACE_Q) == gl.CCW else "cw",
        stencil=stencil, polygon_offset=offset, clip_distances=clips, scissor=scissor)


# --- The rest of the rasterizer's state: reading it back -----------------------------------


def _name(table: dict, value: int) -> str:
    return next((k for k, v in table.items() if v == value), hex(value))


def _blend_named(*factors: str):
    """The :class:`Blend` of these factor names; a factor no GLState can declare (a constant
    colour, set behind the tracker's back) makes a text saying so, reported, never raised."""
    if all(f in BLEND_FACTORS for f in factors):
        return Blend(*factors)
    return f"Blend({', '.join(factors)})"




def read_raster() -> RasterState:
    """The :class:`RasterState` the driver reports."""
    front = [gl.get_int(q) for q in (gl.STENCIL_FUNC, gl.STENCIL_REF, gl.STENCIL_VALUE_MASK,
                                     gl.STENCIL_FAIL, gl.STENCIL_PASS_DEPTH_FAIL,
                                     gl.STENCIL_PASS_DEPTH_PASS, gl.STENCIL_WRITEMASK)]
    back = [gl.get_int(q) for q in (gl.STENCIL_BACK_FUNC, gl.STENCIL_BACK_REF,
                                    gl.STENCIL_BACK_VALUE_MASK, gl.STENCIL_BACK_FAIL,
                                    gl.STENCIL_BACK_PASS_DEPTH_FAIL,
                                    gl.STENCIL_BACK_PASS_DEPTH_PASS, gl.STENCIL_BACK_WRITEMASK)]
    return RasterState(
        polygon_mode=_name(_POLYGON_MODES, gl.get_int(gl.POLYGON_MODE, 2)[0]),
        depth_range=gl.get_floats(gl.DEPTH_RANGE, 2),
        blend_equation=(_name(_EQUATIONS, gl.get_int(gl.BLEND_EQUATION_RGB)),
                        _name(_EQUATIONS, gl.get_int(gl.BLEND_EQUATION_ALPHA))),
        blend_color=gl.get_floats(gl.BLEND_COLOR, 4),
        point_size=gl.get_float(gl.POINT_SIZE), line_width=gl.get_float(gl.LINE_WIDTH),
        provoking_vertex=_name(_PROVOKING, gl.get_int(gl.PROVOKING_VERTEX)),
        clip_control=(_name(_CLIP, gl.get_int(gl.CLIP_ORIGIN)),
                      _name(_CLIP, gl.get_int(gl.CLIP_DEPTH_MODE))),
        enabled=frozenset(n for n, cap in RASTER_CAPS.items() if gl.is_enabled(cap)),
        stencil_back_same=[v & 0xFF if i in (2, 6) else v for i, v in enumerate(front)]
        == [v & 0xFF if i in (2, 6) else v for i, v in enumerate(back)])


def read_target_binding() -> tuple[tuple[int, int, int, int], int, int]:
    """``(viewport, draw framebuffer, its first draw buffer)`` as the driver reports them: a
    pass must leave them as the chain bound them."""
    return (gl.get_int(gl.VIEWPORT, 4), gl.get_int(gl.DRAW_FRAMEBUFFER_BINDING),
            gl.get_int(gl.DRAW_BUFFER0))

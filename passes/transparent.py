"""The transparent pass (SPEC §4): every transparent item blended over the opaque image with
``C = a·Cfrag + (1 − a)·Cfb`` (eq. 1 of the seed), depth test on, depth writes off.

Why depth writes are off: the depth test keeps transparent surfaces behind opaque ones out,
but a transparent surface must not hide what is drawn after it. With writes on, whatever is
drawn later behind an already drawn transparent surface fails the depth test and vanishes
(another object, or the far side of the same object).

``frame.passes.transparent.sort`` picks the method:

- ``sorted``: items back to front by the view depth of their world bounding-box centre (in
  the given View, so a mirrored view sorts in the mirror's space); each item is drawn twice,
  back faces first (cull front), then front faces (cull back). Exact for convex items that do
  not interleave along a ray. Without MSAA it blends into an RGBA32F copy of the target (its
  colour, depth and stencil blitted over) that one full-screen draw through the View copies
  back, so the 8-bit target rounds once, not once per layer (llvmpipe's 8-bit blending is
  biased by up to 1/255 per layer). With MSAA it blends straight into the target.
- ``unsorted``: file order, both faces in one draw, straight into the target (the naive
  method, to show its artefacts).
- ``depth_peel``: order independent. Layer k is the nearest transparent surface behind layer
  k − 1 and in front of the opaque depth (blitted from the target into a depth texture), found
  by a draw of every transparent item into a float target with its own DEPTH32F buffer; layers
  are accumulated front to back in RGBA32F ("under": ``C += T·a·Cs``, ``T ·= 1 − a``) and the
  sum is composited once, ``C = Cacc + T·Cfb``. Exact up to
  ``frame.passes.transparent.peel_layers`` surfaces per pixel; farther surfaces are dropped
  (as if their alpha were 0; they are the most hidden ones) and the report says so. An
  occlusion query stops peeling at the first empty layer. Peeling is per pixel: with MSAA the
  transparent surfaces are not antialiased.
- ``auto`` (the default): ``sorted`` in the seed model. In the physical model ``depth_peel``
  for a view where two transparent items may interleave along a ray (:func:`interleaving`:
  their screen rectangles and view-depth ranges overlap and no axis plane between their
  boxes puts them in the sorted order), else ``sorted``; the report says which ran and why.

Every scene draw goes through ``rc.apply(state, view)``, and so do the full-screen draws that
bring the float results back into the target, so a mirror's stencil region, scissor, clip
plane and front-face flip apply to all of them. Offscreen work is limited to the screen rectangle of the transparent items'
bounding boxes. Items with alpha 0 are not drawn at all (the report names them).
"""
from __future__ import annotations

import ctypes
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from . import gl
from .base import Pass, RenderContext, View, bounding_rect, intersect_rects
from .builtin_settings import MAX_PEEL_LAYERS, SORT_MODES, TransparentSettings
from .frame import DrawItem, Frame
from .glstate import BASELINE, BLEND_ALPHA, Blend, GLState, changed
from .glsl import glsl_file, load_program
from .lit import LIT_SOURCE, ScenePainter
from .memo import Memo
from .textures import DEPTH_TEXTURE_FORMATS, delete, framebuffer, texture, use_texture
from .transparent_order import interleaving, overlap_matrix, view_depths

if TYPE_CHECKING:
    import moderngl

_HERE = Path(__file__).parent
_PEEL_SOURCE = "#define main lit_main\n" + LIT_SOURCE + glsl_file(_HERE / "depth_peel.glsl")
_COMPOSITE_SOURCE = glsl_file(_HERE / "transparent_composite.glsl")
_UNITS = {"opaque": 1, "peeled": 2, "source": 3}  # texture units of the pass's samplers


class _Targets:
    """What the pass owns for one target size and depth format.

    ``canvas_fbo``: RGBA32F ``canvas`` + ``opaque_depth`` (the target's own depth-stencil
    format, so colour, depth and stencil can be blitted over); and only once depth peeling
    asks for them (:meth:`add_peeling`; 52 more bytes a pixel, 0.4 GB at 4096x2048):
    ``peel_fbo[i]``: RGBA32F ``layer`` + DEPTH32F ``peel_depth[i]`` (ping-pong);
    ``accum_fbo``: RGBA32F ``accum``.
    """

    def __init__(self, size_px, depth: str):
        self.key = (tuple(size_px), depth)
        internal, kind = DEPTH_TEXTURE_FORMATS[depth]
        self.opaque_depth = texture(size_px, internal, gl.DEPTH_STENCIL, kind)
        self.canvas = texture(size_px, *_F32)
        self.textures = [self.opaque_depth, self.canvas]
        self.canvas_fbo = framebuffer([(gl.COLOR_ATTACHMENT0, self.canvas),
                                        (gl.DEPTH_STENCIL_ATTACHMENT, self.opaque_depth)])
        self.fbos = [self.canvas_fbo]
        self.peel_fbo: list = []
        gl.glBindFramebuffer(gl.FRAMEBUFFER, 0)

    def add_peeling(self) -> None:
        """Allocate the peeling's layer, depth and accumulation targets (once)."""
        if self.peel_fbo:
            return
        size_px = self.key[0]
        self.peel_depth = [texture(size_px, gl.DEPTH_COMPONENT32F, gl.DEPTH_COMPONENT, gl.FLOAT)
                           for _ in range(2)]
        self.layer, self.accum = (texture(size_px, *_F32) for _ in range(2))
        self.textures += [*self.peel_depth, self.layer, self.accum]
        self.peel_fbo = [framebuffer([(gl.COLOR_ATTACHMENT0, self.layer),
                                       (gl.DEPTH_ATTACHMENT, d)]) for d in self.peel_depth]
        self.accum_fbo = framebuffer([(gl.COLOR_ATTACHMENT0, self.accum)])
        self.fbos += [*self.peel_fbo, self.accum_fbo]
        gl.glBindFramebuffer(gl.FRAMEBUFFER, 0)

    def release(self) -> None:
        delete(self.fbos, self.textures)
        self.fbos, self.textures, self.peel_fbo = [], [], []


_F32 = (gl.RGBA32F, gl.RGBA, gl.FLOAT)


def _bind(fbo: gl.GLuint, size_px) -> None:
    gl.glBindFramebuffer(gl.FRAMEBUFFER, fbo)
    gl.glViewport(0, 0, *size_px)


def _clear(bits: int) -> None:
    """Clear the bound framebuffer's colour to 0 and/or depth to 1 (inside the scissor)."""
    gl.glClearColor(0.0, 0.0, 0.0, 0.0)
    gl.glClearDepth(1.0)
    gl.glClear(bits)


def screen_rects(view: View, items: list[DrawItem]) -> list:
    """Per item, the pixel rectangle of its bounding box within the view's scissor, or None
    when it is not on screen there."""
    out = []
    for r in view.box_rects(items):
        if r is not None and view.scissor is not None:
            r = intersect_rects(r, view.scissor)
        out.append(r if r is not None and r[2] > 0 and r[3] > 0 else None)
    return out


def runs(overlaps: np.ndarray) -> list[list[int]]:
    """Split 0..M-1 into consecutive runs whose members pairwise do not overlap."""
    out: list[list[int]] = []
    cur: list[int] = []
    for k in range(len(overlaps)):
        if cur and overlaps[k, cur].any():
            out.append(cur)
            cur = []
        cur.append(k)
    if cur:
        out.append(cur)
    return out


class TransparentPass(Pass):
    """See the module docstring. The draw states are class data: a variant (e.g. the
    documentation's depth-writes-on experiment) overrides them in a subclass."""

    name = "transparent"
    Settings = TransparentSettings
    after = ("opaque",)
    in_reflections = True
    #: sorted: back faces (cull front), then front faces (cull back); or, where the painter
    #: sorts an item's triangles into back then front itself, ``both_faces`` once
    back_faces = GLState(depth_write=False, blend=BLEND_ALPHA, cull="front")
    front_faces = GLState(depth_write=False, blend=BLEND_ALPHA, cull="back")
    #: unsorted: both faces in one draw
    both_faces = GLState(depth_write=False, blend=BLEND_ALPHA)
    #: depth_peel: the nearest remaining surface per pixel (both faces, the peel depth buffer)
    peel = GLState(depth_write=True, depth_func="<")
    #: a peeled layer under the accumulator: C += (1 − A)·a·Cs, A += (1 − A)·a  (A = 1 − T)
    under = GLState(depth_test=False, depth_write=False,
                    blend=Blend("one_minus_dst_alpha", "one", "one_minus_dst_alpha", "one"))
    #: the accumulator over the frame: C = Cacc + (1 − A)·Cfb; the frame's alpha is kept
    over = GLState(depth_test=False, depth_write=False,
                   blend=Blend("one", "one_minus_src_alpha", "zero", "one"))
    #: the sorted canvas copied back as it is
    copy = GLState(depth_test=False, depth_write=False)

    def __init__(self) -> None:
        super().__init__()
        self._peel_painter: ScenePainter | None = None
        self._composite: moderngl.Program | None = None
        self._quad: moderngl.VertexArray | None = None
        self._query = gl.GLuint(0)  # ANY_SAMPLES_PASSED: did a peel find a layer?
        self._targets: _Targets | None = None
        self._shown = Memo()  # (items drawn, their rectangles) per view and items, 2 frames
        self._skip: tuple | None = None  # (what skip_reason depends on, its answer)

    # ------------------------------------------------------------------ chain interface
    def setup(self, rc: RenderContext) -> None:
        def samplers(prog: moderngl.Program) -> None:
            prog["u_opaque_depth"].value = _UNITS["opaque"]
            prog["u_peeled_depth"].value = _UNITS["peeled"]

        self._peel_painter = ScenePainter(rc.ctx, _PEEL_SOURCE, on_compile=samplers)
        self._composite = load_program(rc.ctx, _COMPOSITE_SOURCE)
        self._composite["u_source"].value = _UNITS["source"]
        self._quad = rc.ctx.vertex_array(self._composite, [])
        gl.glGenQueries(1, ctypes.byref(self._query))

    def skip_reason(self, frame: Frame) -> str | None:
        s = frame.passes.transparent
        key = (frame.physical, frame.items_key, s["sort"], type(s["peel_layers"]), s["peel_layers"])
        if self._skip is None or self._skip[0] != key:  # no view in it: a moving camera's
            self._skip = (key, self._skip_reason(frame))  # frames repeat it
        return self._skip[1]

    @staticmethod
    def _skip_reason(frame: Frame) -> str | None:
        """:meth:`skip_reason` worked out (from the items, the sort settings and the light
        model)."""
        items = [it for it in frame.items if it.transparent]
        if not items:
            return "no transparent objects"
        if all(it.alpha <= 0.0 for it in items):
            return "every transparent object has alpha 0 (invisible)"
        sort = frame.passes.transparent["sort"]
        if sort not in SORT_MODES:
            return f"unknown sort mode {sort!r}; expected one of {', '.join(SORT_MODES)}"
        layers = frame.passes.transparent["peel_layers"]
        peels = sort == "depth_peel" or (sort == "auto" and frame.physical)
        if peels and not (isinstance(layers, int) and 1 <= layers <= MAX_PEEL_LAYERS):
            return f"peel_layers must be an integer in 1..{MAX_PEEL_LAYERS}, not {layers!r}"
        return None

    def draw(self, rc: RenderContext, frame: Frame, view: View) -> None:
        items = [it for it in frame.items if it.transparent and view.draws(it)]
        invisible = [it.name for it in items if it.alpha <= 0.0]
        if invisible:
            rc.note(f"alpha 0, not drawn: {', '.join(invisible)}")
        items = [it for it in items if it.alpha > 0.0]
        if not items:
            return
        settings = frame.passes.transparent
        self._shown.start(rc)
        sort = settings["sort"]
        if sort == "auto":
            sort = "physical auto" if frame.physical else "sorted"
        key = (view.draw_key, sort, *[it.key for it in items])
        shown, rects, sort, why = self._shown.get(key) or self._shown.put(key, self._order(
            view, items, sort))
        if why is not None:
            rc.note(why)
        if not shown:
            return  # nothing transparent on screen (or inside the view's scissor)
        if sort == "depth_peel":
            self._draw_peeled(rc, frame, view, [items[i] for i in shown],
                              bounding_rect(rects), settings["peel_layers"])
            return
        self._draw_in_order(rc, frame, view, [items[i] for i in shown], rects,
                            two_pass=sort == "sorted")

    @staticmethod
    def _order(view: View, items: list[DrawItem], sort: str) -> tuple[list[int], list, str,
                                                                       str | None]:
        """The items on screen in the order they are drawn (indices), their rectangles, the
        method that draws them, and why ``auto`` chose it (``sort`` "physical auto"; else
        None)."""
        rects = screen_rects(view, items)
        shown = [i for i, r in enumerate(rects) if r is not None]
        why = None
        if sort == "physical auto":
            pair = interleaving(view, [items[i] for i in shown], [rects[i] for i in shown])
            if pair is None:
                sort, why = "sorted", "auto: sorted (no two transparent objects interleave)"
            else:
                a, b = (items[shown[k]].name for k in pair)
                sort, why = "depth_peel", (f"auto: depth_peel ({a} and {b} may interleave: "
                                           "they overlap on screen, in depth and in space)")
        if sort == "sorted" and len(shown) > 1:  # back to front; ties keep file order
            depth = view_depths(items, view)
            shown = sorted(shown, key=lambda i: -depth[i])
        return shown, [rects[i] for i in shown], sort, why

    def release(self) -> None:
        if self._targets is not None:
            self._targets.release()
            self._targets = None
        for obj in (self._quad, self._composite):
            if obj is not None:
                obj.release()
        self._quad = self._composite = None
        if self._query.value:
            gl.glDeleteQueries(1, ctypes.byref(self._query))
            self._query = gl.GLuint(0)
        if self._peel_painter is not None:
            self._peel_painter.release()
            self._peel_painter = None

    # ------------------------------------------------------------------ helpers
    def _any_samples(self) -> bool:
        """The result of the last query (waits for it)."""
        result = gl.GLuint(0)
        gl.glGetQueryObjectuiv(self._query, gl.QUERY_RESULT, ctypes.byref(result))
        return bool(result.value)

    def _own_targets(self, rc: RenderContext) -> _Targets:
        key = (tuple(rc.target.size_px), rc.target.depth)
        if self._targets is None or self._targets.key != key:
            if self._targets is not None:
                self._targets.release()
            self._targets = _Targets(*key)
        return self._targets

    def _blit_from_target(self, rc: RenderContext, t: _Targets, rect, bits: int) -> None:
        """Copy ``bits`` of the target inside ``rect`` into the canvas framebuffer."""
        x, y, w, h = rect
        rc.apply(changed(BASELINE, scissor=rect))  # full write masks, this rectangle only
        gl.glBindFramebuffer(gl.READ_FRAMEBUFFER, rc.target.glo)
        gl.glBindFramebuffer(gl.DRAW_FRAMEBUFFER, t.canvas_fbo)
        gl.glBlitFramebuffer(x, y, x + w, y + h, x, y, x + w, y + h, bits, gl.NEAREST)

    def _composite_into_target(self, rc: RenderContext, view: View, source, state: GLState,
                               rect) -> None:
        rc.target.bind()
        use_texture(_UNITS["source"], source)
        self._composite["u_premultiply"].value = False
        rc.apply(changed(state, scissor=rect), view)
        self._quad.render(gl.TRIANGLES, vertices=3)
        for unit in _UNITS.values():
            use_texture(unit, 0)
        gl.glActiveTexture(gl.TEXTURE0)

    # ------------------------------------------------------------------ sorted, unsorted
    def _draw_in_order(self, rc: RenderContext, frame: Frame, view: View,
                       items: list[DrawItem], rects: list, *, two_pass: bool) -> None:
        """Blend ``items`` in this order: per item its back faces, then its front faces
        (``two_pass``), or both at once. Consecutive items whose screen rectangles do not
        overlap share one draw per mesh (:func:`runs`): no pixel can tell their order.

        ``two_pass`` without MSAA: where two items overlap on screen, a pixel may take more
        than two blends of transparent layers, and llvmpipe's 8-bit blending is off by up to
        1.3/255 each (against 0.5 for one rounding), which four layers showed as 3/255; there
        the layers go into the float canvas, rounded to 8 bits once. Where no items overlap,
        straight 8-bit blending is within 1/255 and saves the canvas's two copies."""
        if len(items) == 1:
            overlaps, rect, groups = None, rects[0], [[0]]
        else:
            overlaps, rect = overlap_matrix(rects), bounding_rect(rects)
            groups = runs(overlaps)
        canvas = two_pass and rc.target.samples == 0 and overlaps is not None and overlaps.any()
        if canvas:
            t = self._own_targets(rc)
            self._blit_from_target(rc, t, rect, gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT
                                   | gl.STENCIL_BUFFER_BIT)
            _bind(t.canvas_fbo, rc.target.size_px)
        rc.painter.set_lights(frame, view)
        for run in groups:
            group = [items[i] for i in run]
            if not two_pass:
                states = ((self.both_faces, "all"),)
            elif rc.painter.splits_faces(group):  # both sides in one draw, sorted on the CPU
                states = ((self.both_faces, "back_then_front"),)
            else:
                states = ((self.back_faces, "back"), (self.front_faces, "front"))
            for state, faces in states:
                rc.apply(changed(state, scissor=rect), view)
                rc.painter.draw_batch(group, view, faces=faces)
        if canvas:
            self._composite_into_target(rc, view, t.canvas, self.copy, rect)

    # ------------------------------------------------------------------ depth peeling
    def _draw_peeled(self, rc: RenderContext, frame: Frame, view: View,
                     items: list[DrawItem], rect, max_layers: int) -> None:
        t = self._own_targets(rc)
        t.add_peeling()
        size = rc.target.size_px
        local = changed(BASELINE, scissor=rect)
        self._blit_from_target(rc, t, rect, gl.DEPTH_BUFFER_BIT)
        _bind(t.accum_fbo, size)
        _clear(gl.COLOR_BUFFER_BIT)
        use_texture(_UNITS["opaque"], t.opaque_depth)
        painter = self._peel_painter
        painter.exact_coverage = rc.painter.exact_coverage
        painter.mipmaps = rc.painter.mipmaps
        painter.set_lights(frame, view)
        layers = 0
        while True:
            cur = layers % 2
            _bind(t.peel_fbo[cur], size)
            rc.apply(local)
            _clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT)
            use_texture(_UNITS["peeled"], t.peel_depth[1 - cur])
            painter.uniforms["u_first_layer"] = layers == 0  # every variant (textured too)
            rc.apply(changed(self.peel, scissor=rect), view)
            gl.glBeginQuery(gl.ANY_SAMPLES_PASSED, self._query)
            painter.draw_batch(items, view)
            gl.glEndQuery(gl.ANY_SAMPLES_PASSED)
            if not self._any_samples():
                break
            if layers == max_layers:
                rc.note(f"depth_peel: more than {max_layers} transparent layers on some pixels; "
                        "the farther ones were dropped")
                break
            _bind(t.accum_fbo, size)
            use_texture(_UNITS["source"], t.layer)
            self._composite["u_premultiply"].value = True
            rc.apply(changed(self.under, scissor=rect))
            self._quad.render(gl.TRIANGLES, vertices=3)
            layers += 1
        self._composite_into_target(rc, view, t.accum, self.over, rect)

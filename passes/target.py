"""The headless context and the frame target: colour + depth-stencil, optional MSAA, readback."""
from __future__ import annotations

import ctypes
import sys

import moderngl
import numpy as np

from . import gl
from .bindings import set_pack
from .srgb import decode_srgb, encode_srgb

DEPTH_FORMATS = {"depth24": gl.DEPTH24_STENCIL8, "depth32f": gl.DEPTH32F_STENCIL8}

#: GL_SRGB8_ALPHA8: the linear target's colour format (moderngl names no sRGB format)
SRGB8_ALPHA8 = 0x8C43
_RESOLVE_UNIT = 7  # texture unit of the multisample resolve (the passes use 1-3)
_RESOLVE_VS = """#version 450 core
void main() {
    vec2 p = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1) - 1.0);
    gl_Position = vec4(p, 0.0, 1.0);
}"""
_RESOLVE_FS = """#version 450 core
uniform sampler2DMS u_samples;
out vec4 f_color;
void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    int n = textureSamples(u_samples);
    vec4 sum = vec4(0.0);
    for (int i = 0; i < n; ++i) sum += texelFetch(u_samples, px, i);
    f_color = sum / float(n);
}"""


class ContextError(RuntimeError):
    """No headless OpenGL 3.3+ context could be made (the message says why)."""


def create_context() -> moderngl.Context:
    """A standalone EGL context (Mesa llvmpipe on these machines); no display needed."""
    try:
        ctx = moderngl.create_standalone_context(backend="egl", require=330)
    except Exception as e:  # glcontext raises bare Exceptions with the EGL error text
        raise ContextError(f"cannot create a headless EGL OpenGL context: {e}") from None
    return ctx


class _DepthStencil:
    """A GL_DEPTH*_STENCIL8 renderbuffer made through raw GL (moderngl has none)."""

    def __init__(self, size, samples: int, fmt: int):
        self.glo = gl.GLuint(0)
        gl.glGenRenderbuffers(1, ctypes.byref(self.glo))
        gl.glBindRenderbuffer(gl.RENDERBUFFER, self.glo)
        gl.glRenderbufferStorageMultisample(gl.RENDERBUFFER, samples, fmt, *size)
        gl.glBindRenderbuffer(gl.RENDERBUFFER, 0)

    def attach(self, fbo_glo: int) -> None:
        gl.glBindFramebuffer(gl.FRAMEBUFFER, fbo_glo)
        gl.glFramebufferRenderbuffer(gl.FRAMEBUFFER, gl.DEPTH_STENCIL_ATTACHMENT,
                                     gl.RENDERBUFFER, self.glo)
        status = gl.glCheckFramebufferStatus(gl.FRAMEBUFFER)
        if status != gl.FRAMEBUFFER_COMPLETE:
            raise ContextError(f"frame target incomplete (status 0x{status:04x})")

    def release(self) -> None:
        if self.glo.value:
            gl.glDeleteRenderbuffers(1, ctypes.byref(self.glo))
            self.glo = gl.GLuint(0)


class FrameTarget:
    """Where passes draw: RGBA8 colour and a depth-stencil buffer, ``size_px`` = (w, h).

    With ``samples`` > 0 the draw target is multisampled and :meth:`read` resolves it into a
    single-sample framebuffer first. With ``linear`` (the physical light model) the colour is
    sRGB8_ALPHA8 and the chain turns GL_FRAMEBUFFER_SRGB on for every draw that writes
    colour (:func:`passes.tracker.srgb_on`): the passes write and blend linear values, GL
    encodes each write with the sRGB transfer function (and decodes what a blend reads),
    :meth:`clear` makes the background the reference's bytes, and :meth:`read` returns the
    encoded bytes as they are (the MSAA resolve averages linear values and encodes them into
    an sRGB buffer too). Rows of GL images start at the bottom; :meth:`read` returns the
    image top row first (the one flip).

    Readback is RGBA (about a third of the cost of RGB on llvmpipe: 0.27 against 0.89 ms at
    1280x720); the image is the RGB view of that buffer. A buffer is reused for a later frame
    only once nothing refers to the image read into it any more (:data:`POOL` buffers). The
    read sets every state it depends on itself (read framebuffer and buffer, the pack store,
    no pack buffer: :func:`passes.bindings.set_pack`), so state a plugin left cannot make it
    write past the buffer. :meth:`damage` says whether the target's GL objects are still
    there and attached (the chain asks after each plugin).
    """

    #: read buffers kept for reuse
    POOL = 3

    def __init__(self, ctx: moderngl.Context, size_px, *, samples: int = 0, depth: str = "depth24",
                 linear: bool = False):
        if depth not in DEPTH_FORMATS:
            raise ValueError(f"depth must be one of {sorted(DEPTH_FORMATS)}, not {depth!r}")
        max_samples = ctx.info.get("GL_MAX_SAMPLES", 8)
        if samples < 0 or samples > max_samples:
            raise ValueError(f"samples must be 0..{max_samples}, not {samples!r}")
        self.ctx, self.size_px, self.samples, self.depth = ctx, tuple(size_px), samples, depth
        self.linear = bool(linear)
        if self.linear:
            self._color = ctx.texture(self.size_px, 4, samples=samples,
                                      internal_format=SRGB8_ALPHA8)
        else:
            self._color = (ctx.texture(self.size_px, 4, samples=samples) if samples
                           else ctx.renderbuffer(self.size_px, 4))
        self._fbo = ctx.framebuffer(color_attachments=[self._color])
        self._ds = _DepthStencil(self.size_px, samples, DEPTH_FORMATS[depth])
        self._ds.attach(self._fbo.glo)
        if samples:
            self._resolve_color = (ctx.texture(self.size_px, 4, internal_format=SRGB8_ALPHA8)
                                   if self.linear else ctx.renderbuffer(self.size_px, 4))
            self._resolve = ctx.framebuffer(color_attachments=[self._resolve_color])
            self._resolve_prog = ctx.program(vertex_shader=_RESOLVE_VS,
                                             fragment_shader=_RESOLVE_FS)
            self._resolve_prog["u_samples"].value = _RESOLVE_UNIT
            self._resolve_quad = ctx.vertex_array(self._resolve_prog, [])
        self._pool: list[np.ndarray] = []
        self._data: dict[int, int] = {}  # id of a pool buffer -> its data pointer
        self._clearing: tuple = (None, ())  # (rgb, clear()'s GL calls for it)
        self._names = self._object_names()
        #: the GL calls of bind() and of read() before its pack store, the same every frame:
        #: replayed without ctypes' argument conversion (:func:`passes.gl.replayable`)
        self._binding = tuple(gl.replayable(fn, args) for fn, args in (
            (gl.glBindFramebuffer, (gl.FRAMEBUFFER, self._fbo.glo)),
            (gl.glDrawBuffer, (gl.COLOR_ATTACHMENT0,)), (gl.glViewport, (0, 0, *self.size_px))))
        self._reading = tuple(gl.replayable(fn, args) for fn, args in (
            (gl.glBindFramebuffer, (gl.READ_FRAMEBUFFER, (self._resolve if samples
                                                          else self._fbo).glo)),
            (gl.glReadBuffer, (gl.COLOR_ATTACHMENT0,))))

    def _object_names(self) -> dict[str, tuple]:
        """What :meth:`damage` checks: label -> (is-function name, GL name)."""
        color = "glIsTexture" if self.samples or self.linear else "glIsRenderbuffer"
        names = {"framebuffer": ("glIsFramebuffer", self._fbo.glo),
                 "colour buffer": (color, self._color.glo),
                 "depth-stencil buffer": ("glIsRenderbuffer", self._ds.glo.value)}
        if self.samples:
            names.update({"resolve framebuffer": ("glIsFramebuffer", self._resolve.glo),
                          "resolve colour buffer": (
                              "glIsTexture" if self.linear else "glIsRenderbuffer",
                              self._resolve_color.glo),
                          "resolve program": ("glIsProgram", self._resolve_prog.glo)})
        return names

    def damage(self) -> str:
        """What became of this target's GL objects since they were made ("": nothing):
        deleted, or detached from its framebuffers (code that deletes GL objects it does
        not own). A damaged target is abandoned, never released: its names may belong to
        other objects by now."""
        gone = [label for label, (test, name) in self._names.items()
                if not getattr(gl, test)(name)]
        if gone:
            return f"deleted the frame target's {', '.join(gone)}"
        n = {label: name for label, (_, name) in self._names.items()}
        fbo, ds = n["framebuffer"], n["depth-stencil buffer"]
        attached = [(fbo, gl.COLOR_ATTACHMENT0, n["colour buffer"]),
                    (fbo, gl.DEPTH_ATTACHMENT, ds), (fbo, gl.STENCIL_ATTACHMENT, ds)]
        if self.samples:
            attached.append((n["resolve framebuffer"], gl.COLOR_ATTACHMENT0,
                             n["resolve colour buffer"]))
        name = gl.GLint(0)
        for fbo, point, want in attached:
            gl.glGetNamedFramebufferAttachmentParameteriv(
                fbo, point, gl.FRAMEBUFFER_ATTACHMENT_OBJECT_NAME, name)
            if name.value != want:
                return (f"changed the frame target's attachment 0x{point:04x} of framebuffer "
                        f"{fbo} (holds {name.value}, not {want})")
        return ""

    @property
    def glo(self) -> int:
        return self._fbo.glo

    def attach_depth_stencil(self, fbo_glo: int) -> None:
        """Attach this target's depth-stencil buffer to framebuffer ``fbo_glo`` (a pass's own
        colour target of the same size and samples, drawn with this depth and stencil); leaves
        that framebuffer bound."""
        self._ds.attach(fbo_glo)

    def bind(self) -> None:
        """Make this the draw (and read) framebuffer, drawing into its colour buffer, with a
        full viewport (raw GL: fbo.use() would reset masks)."""
        for fn, args in self._binding:
            fn(*args)

    def clear(self, rgb) -> None:
        """Clear colour to ``rgb`` (alpha 1), depth to 1 and stencil to 0. Needs colour, depth and
        stencil write masks fully open and no scissor: the chain calls it at baseline state.
        A ``linear`` target is cleared with GL_FRAMEBUFFER_SRGB on (as the chain has it; on
        for the clear otherwise) to the linear value of the byte that the reference's float64
        encode gives (:func:`~passes.srgb.encode_srgb`), which GL's encode takes back to that
        very byte (each of the 256 does); GL's encode of ``rgb`` itself is a table that is a
        level off on some values (3 of 180 dark ones tried)."""
        off = self.linear and not gl.is_enabled(gl.FRAMEBUFFER_SRGB)
        key = (float(rgb[0]), float(rgb[1]), float(rgb[2]))
        if key != self._clearing[0]:  # the calls kept for the next frame's same background
            if self.linear:
                rgb = decode_srgb(encode_srgb(np.asarray(rgb[:3])) / 255.0)
            self._clearing = (key, tuple(gl.replayable(fn, args) for fn, args in (
                (gl.glClearColor, (float(rgb[0]), float(rgb[1]), float(rgb[2]), 1.0)),
                (gl.glClearDepth, (1.0,)), (gl.glClearStencil, (0,)),
                (gl.glClear, (gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT
                              | gl.STENCIL_BUFFER_BIT,)))))
        if off:
            gl.glEnable(gl.FRAMEBUFFER_SRGB)
        for fn, args in self._clearing[1]:
            fn(*args)
        if off:
            gl.glDisable(gl.FRAMEBUFFER_SRGB)

    def _free_buffer(self) -> np.ndarray:
        """A (h, w, 4) uint8 buffer no image handed out still refers to."""
        for buf in self._pool:
            if sys.getrefcount(buf) == 3:  # the pool, the loop variable, getrefcount's argument
                return buf
        w, h = self.size_px
        buf = np.empty((h, w, 4), dtype=np.uint8)
        self._pool = [buf, *self._pool[:self.POOL - 1]]  # images in use keep the others alive
        self._data = {id(b): b.ctypes.data for b in self._pool}
        return buf

    def read(self) -> np.ndarray:
        """The image as (h, w, 3) uint8, top row first: the RGB view of an RGBA buffer that is
        not written again while this image (or any view of it) is alive."""
        if self.samples:
            self._resolve_samples()
        buf = self._free_buffer()
        for fn, args in self._reading:
            fn(*args)
        set_pack(alignment=1)
        gl.glReadPixels(0, 0, *self.size_px, gl.RGBA, gl.UNSIGNED_BYTE, self._data[id(buf)])
        return buf[::-1, :, :3]

    def _resolve_samples(self) -> None:
        """Average each pixel's samples into the single-sample framebuffer: one full-screen
        triangle reading the multisample texture (on llvmpipe 0.67x the time of the
        ``glBlitFramebuffer`` resolve). Called at the chain's baseline state (no depth
        attachment, blending, stencil or scissor in the way); it leaves it so."""
        gl.glBindFramebuffer(gl.FRAMEBUFFER, self._resolve.glo)
        gl.glViewport(0, 0, *self.size_px)
        self._color.use(location=_RESOLVE_UNIT)
        self._resolve_quad.render(moderngl.TRIANGLES, vertices=3)
        gl.glActiveTexture(gl.TEXTURE0 + _RESOLVE_UNIT)
        gl.glBindTexture(gl.TEXTURE_2D_MULTISAMPLE, 0)
        gl.glActiveTexture(gl.TEXTURE0)

    def release(self) -> None:
        self._ds.release()
        for obj in (self._fbo, self._color, getattr(self, "_resolve", None),
                    getattr(self, "_resolve_color", None), getattr(self, "_resolve_quad", None),
                    getattr(self, "_resolve_prog", None)):
            if obj is not None:
                obj.release()

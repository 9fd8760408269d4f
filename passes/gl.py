"""The raw OpenGL calls moderngl 5.x lacks (stencil, front face, scissor, clip distances...).

They go through ctypes to ``libOpenGL.so.0`` (glvnd), which dispatches to whatever context is
current in the calling thread: the moderngl context the renderer made. Only ``glstate``,
``bindings`` and ``target`` call these, the scene painter for its instanced draws, the
transparent pass for its own textures, framebuffers, blits and queries, the reflection pass
for its occlusion query, the shadow pass for the stencil clear of its mark, and its soft
shadows for their own colour target (binding and clearing it); no pass sets GL state with
them. The editor's GUI thread calls a
few in Dear PyGui's own context, for the viewport's picture (``editor/ui/native.py``).

The library is opened on the first call, not at import: the enums below are plain ints, so
modules that only declare GL state (the passes' declarations, the project loader's view of
them) import without a GL library on the machine.
"""
from __future__ import annotations

import ctypes
import ctypes.util


GLenum = GLbitfield = GLuint = ctypes.c_uint
GLint = GLsizei = ctypes.c_int
GLboolean = ctypes.c_ubyte
GLfloat = ctypes.c_float
GLdouble = ctypes.c_double

# Enums (OpenGL 4.5 core).
NEVER, LESS, EQUAL, LEQUAL, GREATER, NOTEQUAL, GEQUAL, ALWAYS = range(0x0200, 0x0208)
ZERO, ONE = 0, 1
SRC_ALPHA, ONE_MINUS_SRC_ALPHA = 0x0302, 0x0303
DST_ALPHA, ONE_MINUS_DST_ALPHA = 0x0304, 0x0305
SRC_COLOR, ONE_MINUS_SRC_COLOR = 0x0300, 0x0301
DST_COLOR, ONE_MINUS_DST_COLOR = 0x0306, 0x0307
FUNC_ADD = 0x8006
COPY, OR, LOGIC_OP_MODE = 0x1503, 0x1507, 0x0BF0
KEEP, REPLACE, INCR, DECR, INVERT = 0x1E00, 0x1E01, 0x1E02, 0x1E03, 0x150A
FRONT, BACK, FRONT_AND_BACK = 0x0404, 0x0405, 0x0408
CW, CCW = 0x0900, 0x0901
CULL_FACE, DEPTH_TEST, STENCIL_TEST, BLEND = 0x0B44, 0x0B71, 0x0B90, 0x0BE2
SCISSOR_TEST, POLYGON_OFFSET_FILL, CLIP_DISTANCE0 = 0x0C11, 0x8037, 0x3000
MULTISAMPLE = 0x809D
TRIANGLES = 0x0004
DEPTH_BUFFER_BIT, STENCIL_BUFFER_BIT, COLOR_BUFFER_BIT = 0x0100, 0x0400, 0x4000
COLOR = 0x1800
FRAMEBUFFER, RENDERBUFFER = 0x8D40, 0x8D41
READ_FRAMEBUFFER, DRAW_FRAMEBUFFER, NEAREST = 0x8CA8, 0x8CA9, 0x2600
LINEAR = 0x2601
NEAREST_MIPMAP_NEAREST, LINEAR_MIPMAP_LINEAR = 0x2700, 0x2703
DEPTH_STENCIL_ATTACHMENT = 0x821A
DEPTH24_STENCIL8, DEPTH32F_STENCIL8 = 0x88F0, 0x8CAD
FRAMEBUFFER_COMPLETE = 0x8CD5
# glGet names
CULL_FACE_MODE, FRONT_FACE_Q = 0x0B45, 0x0B46
DEPTH_WRITEMASK, DEPTH_FUNC = 0x0B72, 0x0B74
STENCIL_FUNC, STENCIL_VALUE_MASK, STENCIL_FAIL = 0x0B92, 0x0B93, 0x0B94
STENCIL_PASS_DEPTH_FAIL, STENCIL_PASS_DEPTH_PASS, STENCIL_REF = 0x0B95, 0x0B96, 0x0B97
STENCIL_WRITEMASK, COLOR_WRITEMASK = 0x0B98, 0x0C23
BLEND_SRC_RGB, BLEND_DST_RGB, BLEND_SRC_ALPHA, BLEND_DST_ALPHA = 0x80C9, 0x80C8, 0x80CB, 0x80CA
POLYGON_OFFSET_FACTOR, POLYGON_OFFSET_UNITS = 0x8038, 0x2A00
SCISSOR_BOX, VIEWPORT = 0x0C10, 0x0BA2


_SIGNATURES: dict[str, tuple[tuple, object]] = {}
_lib = None


def _fn(name: str, *argtypes, restype=None) -> None:
    """Declare GL function ``name``; it is bound on first use (see :func:`__getattr__`)."""
    _SIGNATURES[name] = (argtypes, restype)


def __getattr__(name: str):
    """Bind a declared GL function on first use and keep it as a module attribute (so later
    lookups from outside are plain attribute reads: no cost on the hot path). The helpers
    below call it directly: a module's own global lookups never reach ``__getattr__``."""
    global _lib
    if name in globals():
        return globals()[name]
    sig = _SIGNATURES.get(name)
    if sig is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    if _lib is None:
        _lib = ctypes.CDLL(ctypes.util.find_library("OpenGL") or "libOpenGL.so.0")
    f = getattr(_lib, name)
    f.argtypes, f.restype = list(sig[0]), sig[1]
    globals()[name] = f
    return f


def replayable(fn, args: tuple) -> tuple:
    """``(f, a)`` for the call ``fn(*args)`` of a declared GL function made many times (the
    tracker's transitions): ``f(*a)`` is the same call without ctypes' conversion of every
    argument at every call (0.38 against 0.68 us a glEnable): ``f`` the C function with no
    argument types, ``a`` the arguments converted once to what its parameters take (floats
    and doubles as those C types, the others as plain ints)."""
    return raw(fn), tuple(t(v) if t in (GLfloat, GLdouble) else int(v)
                          for t, v in zip(fn.argtypes, args))


def raw(fn):
    """The C function of the declared GL function ``fn`` with no argument types (ctypes
    passes Python ints as C ints, None as a null pointer): for calls made many times with
    arguments that need no conversion (:func:`replayable`, the scene painter's draws)."""
    f = _RAW.get(fn.__name__)
    if f is None:
        f = _RAW[fn.__name__] = _lib[fn.__name__]  # a new pointer: no argtypes set
        f.restype = None
    return f


_RAW: dict = {}  # GL function name -> its pointer for raw()


_fn("glEnable", GLenum)
_fn("glDisable", GLenum)
_fn("glIsEnabled", GLenum, restype=GLboolean)
_fn("glGetIntegerv", GLenum, ctypes.POINTER(GLint))
_fn("glGetFloatv", GLenum, ctypes.POINTER(GLfloat))
_fn("glGetBooleanv", GLenum, ctypes.POINTER(GLboolean))
_fn("glDepthFunc", GLenum)
_fn("glDepthMask", GLboolean)
_fn("glColorMask", GLboolean, GLboolean, GLboolean, GLboolean)
_fn("glBlendFuncSeparate", GLenum, GLenum, GLenum, GLenum)
_fn("glBlendEquation", GLenum)
_fn("glLogicOp", GLenum)
_fn("glCullFace", GLenum)
_fn("glFrontFace", GLenum)
_fn("glStencilFunc", GLenum, GLint, GLuint)
_fn("glStencilOp", GLenum, GLenum, GLenum)
_fn("glStencilMask", GLuint)
_fn("glPolygonOffset", GLfloat, GLfloat)
_fn("glScissor", GLint, GLint, GLsizei, GLsizei)
_fn("glViewport", GLint, GLint, GLsizei, GLsizei)
_fn("glClear", GLbitfield)
_fn("glClearColor", GLfloat, GLfloat, GLfloat, GLfloat)
_fn("glClearDepth", GLdouble)
_fn("glClearStencil", GLint)
_fn("glClearBufferfv", GLenum, GLint, ctypes.POINTER(GLfloat))
_fn("glGenRenderbuffers", GLsizei, ctypes.POINTER(GLuint))
_fn("glDeleteRenderbuffers", GLsizei, ctypes.POINTER(GLuint))
_fn("glBindRenderbuffer", GLenum, GLuint)
_fn(
    "glRenderbufferStorageMultisample", GLenum, GLsizei, GLenum, GLsizei, GLsizei)
_fn("glBindFramebuffer", GLenum, GLuint)
_fn("glFramebufferRenderbuffer", GLenum, GLenum, GLenum, GLuint)
_fn("glCheckFramebufferStatus", GLenum, restype=GLenum)
_fn("glFinish")
_fn("glFlush")
_fn("glBlitFramebuffer", GLint, GLint, GLint, GLint, GLint, GLint, GLint,
                        GLint, GLbitfield, GLenum)
# The scene painter's instanced draws (moderngl's render() has no base instance).
_fn("glUseProgram", GLuint)
_fn("glBindVertexArray", GLuint)
_fn("glDrawArraysInstancedBaseInstance", GLenum, GLint, GLsizei, GLsizei, GLuint)
_fn("glBindBuffer", GLenum, GLuint)
_fn("glMultiDrawElementsIndirect", GLenum, GLenum, ctypes.c_void_p, GLsizei, GLsizei)
ELEMENT_ARRAY_BUFFER, DRAW_INDIRECT_BUFFER, UNSIGNED_INT = 0x8893, 0x8F3F, 0x1405


def get_int(name: int, n: int = 1):
    """glGetIntegerv of ``n`` values (an int when n == 1)."""
    buf = (GLint * n)()
    __getattr__("glGetIntegerv")(name, buf)
    return buf[0] if n == 1 else tuple(buf)


def get_float(name: int) -> float:
    buf = GLfloat()
    __getattr__("glGetFloatv")(name, ctypes.byref(buf))
    return buf.value


def get_bools(name: int, n: int):
    buf = (GLboolean * n)()
    __getattr__("glGetBooleanv")(name, buf)
    return tuple(bool(b) for b in buf)


def is_enabled(cap: int) -> bool:
    return bool(__getattr__("glIsEnabled")(cap))

# Textures, framebuffers and blits (depth peeling, the frame's copies for post effects).
TEXTURE_2D, TEXTURE0, TEXTURE_2D_MULTISAMPLE = 0x0DE1, 0x84C0, 0x9100
TEXTURE_MAG_FILTER, TEXTURE_MIN_FILTER = 0x2800, 0x2801
TEXTURE_WRAP_S, TEXTURE_WRAP_T = 0x2802, 0x2803
CLAMP_TO_EDGE = 0x812F
FLOAT, RGBA, RGBA32F = 0x1406, 0x1908, 0x8814
UNSIGNED_BYTE, RGBA8 = 0x1401, 0x8058
DEPTH_COMPONENT, DEPTH_COMPONENT24, DEPTH_COMPONENT32F = 0x1902, 0x81A6, 0x8CAC
DEPTH_STENCIL, UNSIGNED_INT_24_8, FLOAT_32_UNSIGNED_INT_24_8_REV = 0x84F9, 0x84FA, 0x8DAD
COLOR_ATTACHMENT0, DEPTH_ATTACHMENT = 0x8CE0, 0x8D00

_fn("glGenTextures", GLsizei, ctypes.POINTER(GLuint))
_fn("glDeleteTextures", GLsizei, ctypes.POINTER(GLuint))
_fn("glBindTexture", GLenum, GLuint)
_fn("glActiveTexture", GLenum)
_fn("glTexImage2D", GLenum, GLint, GLint, GLsizei, GLsizei, GLint, GLenum,
                   GLenum, ctypes.c_void_p)
_fn("glTexParameteri", GLenum, GLenum, GLint)
# The editor's viewport picture, in Dear PyGui's context (editor/ui/native.py).
TEXTURE_BINDING_2D, TEXTURE_SWIZZLE_A = 0x8069, 0x8E45
TEXTURE_WIDTH, TEXTURE_HEIGHT = 0x1000, 0x1001
_fn("glTexSubImage2D", GLenum, GLint, GLint, GLint, GLsizei, GLsizei, GLenum, GLenum,
    ctypes.c_void_p)
_fn("glGetTexImage", GLenum, GLint, GLenum, GLenum, ctypes.c_void_p)
_fn("glGetTexLevelParameteriv", GLenum, GLint, GLenum, ctypes.POINTER(GLint))
_fn("glGetError", restype=GLenum)
_fn("glCopyTexSubImage2D", GLenum, GLint, GLint, GLint, GLint, GLint, GLsizei, GLsizei)
_fn("glGenFramebuffers", GLsizei, ctypes.POINTER(GLuint))
_fn("glDeleteFramebuffers", GLsizei, ctypes.POINTER(GLuint))
_fn("glFramebufferTexture2D", GLenum, GLenum, GLenum, GLuint, GLint)
ANY_SAMPLES_PASSED, QUERY_RESULT = 0x8C2F, 0x8866

_fn("glGenQueries", GLsizei, ctypes.POINTER(GLuint))
_fn("glDeleteQueries", GLsizei, ctypes.POINTER(GLuint))
_fn("glBeginQuery", GLenum, GLuint)
_fn("glEndQuery", GLenum)
_fn("glGetQueryObjectuiv", GLuint, GLenum, ctypes.POINTER(GLuint))

# The rest of the rasterizer state (glstate's RasterState: checked after plugins, restored
# with the baseline).
POLYGON_MODE, FILL, LINE, POINT = 0x0B40, 0x1B02, 0x1B01, 0x1B00
RASTERIZER_DISCARD, DEPTH_CLAMP, DEPTH_RANGE = 0x8C89, 0x864F, 0x0B70
COLOR_LOGIC_OP, SAMPLE_ALPHA_TO_COVERAGE, SAMPLE_ALPHA_TO_ONE = 0x0BF2, 0x809E, 0x809F
SAMPLE_COVERAGE, SAMPLE_SHADING, SAMPLE_MASK = 0x80A0, 0x8C36, 0x8E51
POLYGON_SMOOTH, DITHER, FRAMEBUFFER_SRGB = 0x0B41, 0x0BD0, 0x8DB9
PRIMITIVE_RESTART, PRIMITIVE_RESTART_FIXED_INDEX, PROGRAM_POINT_SIZE = 0x8F9D, 0x8D69, 0x8642
BLEND_EQUATION_RGB, BLEND_EQUATION_ALPHA, BLEND_COLOR = 0x8009, 0x883D, 0x8005
POINT_SIZE, LINE_WIDTH, PROVOKING_VERTEX = 0x0B11, 0x0B21, 0x8E4F
FIRST_VERTEX_CONVENTION, LAST_VERTEX_CONVENTION = 0x8E4D, 0x8E4E
CLIP_ORIGIN, CLIP_DEPTH_MODE = 0x935C, 0x935D
LOWER_LEFT, UPPER_LEFT, NEGATIVE_ONE_TO_ONE, ZERO_TO_ONE = 0x8CA1, 0x8CA2, 0x935E, 0x935F
STENCIL_BACK_FUNC, STENCIL_BACK_FAIL = 0x8800, 0x8801
STENCIL_BACK_PASS_DEPTH_FAIL, STENCIL_BACK_PASS_DEPTH_PASS = 0x8802, 0x8803
STENCIL_BACK_REF, STENCIL_BACK_VALUE_MASK, STENCIL_BACK_WRITEMASK = 0x8CA3, 0x8CA4, 0x8CA5
DRAW_FRAMEBUFFER_BINDING, DRAW_BUFFER0 = 0x8CA6, 0x8825

_fn("glPolygonMode", GLenum, GLenum)
_fn("glDepthRange", GLdouble, GLdouble)
_fn("glBlendEquationSeparate", GLenum, GLenum)
_fn("glBlendColor", GLfloat, GLfloat, GLfloat, GLfloat)
_fn("glPointSize", GLfloat)
_fn("glLineWidth", GLfloat)
_fn("glProvokingVertex", GLenum)
_fn("glClipControl", GLenum, GLenum)
_fn("glStencilFuncSeparate", GLenum, GLenum, GLint, GLuint)


def get_floats(name: int, n: int) -> tuple:
    """glGetFloatv of ``n`` values."""
    buf = (GLfloat * n)()
    __getattr__("glGetFloatv")(name, buf)
    return tuple(buf)

# The state the readback, the frame's copies and the uploads depend on (passes/bindings.py)
# and the frame target's own objects (FrameTarget.damage).
PACK_SWAP_BYTES, PACK_LSB_FIRST, PACK_ROW_LENGTH = 0x0D00, 0x0D01, 0x0D02
PACK_SKIP_ROWS, PACK_SKIP_PIXELS, PACK_ALIGNMENT = 0x0D03, 0x0D04, 0x0D05
PACK_SKIP_IMAGES, PACK_IMAGE_HEIGHT = 0x806B, 0x806C
UNPACK_SWAP_BYTES, UNPACK_LSB_FIRST, UNPACK_ROW_LENGTH = 0x0CF0, 0x0CF1, 0x0CF2
UNPACK_SKIP_ROWS, UNPACK_SKIP_PIXELS, UNPACK_ALIGNMENT = 0x0CF3, 0x0CF4, 0x0CF5
UNPACK_SKIP_IMAGES, UNPACK_IMAGE_HEIGHT = 0x806D, 0x806E
PIXEL_PACK_BUFFER, PIXEL_UNPACK_BUFFER = 0x88EB, 0x88EC
PIXEL_PACK_BUFFER_BINDING, PIXEL_UNPACK_BUFFER_BINDING = 0x88ED, 0x88EF
READ_FRAMEBUFFER_BINDING, READ_BUFFER = 0x8CAA, 0x0C02
ACTIVE_TEXTURE, SAMPLER_BINDING = 0x84E0, 0x8919
SAMPLES_PASSED, ANY_SAMPLES_PASSED_CONSERVATIVE = 0x8914, 0x8D6A
PRIMITIVES_GENERATED, TIME_ELAPSED, CURRENT_QUERY = 0x8C87, 0x88BF, 0x8865
TRANSFORM_FEEDBACK_PRIMITIVES_WRITTEN = 0x8C88
TRANSFORM_FEEDBACK_BUFFER_PAUSED, TRANSFORM_FEEDBACK_BUFFER_ACTIVE = 0x8E23, 0x8E24
STENCIL_ATTACHMENT = 0x8D20
FRAMEBUFFER_ATTACHMENT_OBJECT_NAME = 0x8CD1
PRIMITIVE_RESTART_INDEX = 0x8F9E

_fn("glPixelStorei", GLenum, GLint)
_fn("glPrimitiveRestartIndex", GLuint)
_fn("glReadPixels", GLint, GLint, GLsizei, GLsizei, GLenum, GLenum, ctypes.c_void_p)
_fn("glReadBuffer", GLenum)
_fn("glDrawBuffer", GLenum)
_fn("glBindSampler", GLuint, GLuint)
_fn("glGetQueryiv", GLenum, GLenum, ctypes.POINTER(GLint))
_fn("glEndTransformFeedback")
_fn("glResumeTransformFeedback")
_fn("glIsFramebuffer", GLuint, restype=GLboolean)
_fn("glIsRenderbuffer", GLuint, restype=GLboolean)
_fn("glIsTexture", GLuint, restype=GLboolean)
_fn("glIsProgram", GLuint, restype=GLboolean)
_fn("glGetNamedFramebufferAttachmentParameteriv", GLuint, GLenum, GLenum,
    ctypes.POINTER(GLint))

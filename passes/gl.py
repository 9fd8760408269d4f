"""The raw OpenGL calls moderngl 5.x lacks (stencil, front face, scissor, clip distances...).

They go through ctypes to ``libOpenGL.so.0`` (glvnd), which dispatches to whatever context is
current in the calling thread: the moderngl context the renderer made. Only ``glstate`` and
``target`` call these, and the transparent pass for its own textures, framebuffers, blits and
queries; no pass sets GL state with them.
"""
from __future__ import annotations

import ctypes
import ctypes.util

_lib = ctypes.CDLL(ctypes.util.find_library("OpenGL") or "libOpenGL.so.0")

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
FUNC_ADD = 0x8006
KEEP, REPLACE, INCR, DECR, INVERT = 0x1E00, 0x1E01, 0x1E02, 0x1E03, 0x150A
FRONT, BACK, FRONT_AND_BACK = 0x0404, 0x0405, 0x0408
CW, CCW = 0x0900, 0x0901
CULL_FACE, DEPTH_TEST, STENCIL_TEST, BLEND = 0x0B44, 0x0B71, 0x0B90, 0x0BE2
SCISSOR_TEST, POLYGON_OFFSET_FILL, CLIP_DISTANCE0 = 0x0C11, 0x8037, 0x3000
MULTISAMPLE = 0x809D
DEPTH_BUFFER_BIT, STENCIL_BUFFER_BIT, COLOR_BUFFER_BIT = 0x0100, 0x0400, 0x4000
FRAMEBUFFER, RENDERBUFFER = 0x8D40, 0x8D41
READ_FRAMEBUFFER, DRAW_FRAMEBUFFER, NEAREST = 0x8CA8, 0x8CA9, 0x2600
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


def _fn(name: str, *argtypes, restype=None):
    f = getattr(_lib, name)
    f.argtypes = list(argtypes)
    f.restype = restype
    return f


glEnable = _fn("glEnable", GLenum)
glDisable = _fn("glDisable", GLenum)
glIsEnabled = _fn("glIsEnabled", GLenum, restype=GLboolean)
_glGetIntegerv = _fn("glGetIntegerv", GLenum, ctypes.POINTER(GLint))
_glGetFloatv = _fn("glGetFloatv", GLenum, ctypes.POINTER(GLfloat))
_glGetBooleanv = _fn("glGetBooleanv", GLenum, ctypes.POINTER(GLboolean))
glDepthFunc = _fn("glDepthFunc", GLenum)
glDepthMask = _fn("glDepthMask", GLboolean)
glColorMask = _fn("glColorMask", GLboolean, GLboolean, GLboolean, GLboolean)
glBlendFuncSeparate = _fn("glBlendFuncSeparate", GLenum, GLenum, GLenum, GLenum)
glBlendEquation = _fn("glBlendEquation", GLenum)
glCullFace = _fn("glCullFace", GLenum)
glFrontFace = _fn("glFrontFace", GLenum)
glStencilFunc = _fn("glStencilFunc", GLenum, GLint, GLuint)
glStencilOp = _fn("glStencilOp", GLenum, GLenum, GLenum)
glStencilMask = _fn("glStencilMask", GLuint)
glPolygonOffset = _fn("glPolygonOffset", GLfloat, GLfloat)
glScissor = _fn("glScissor", GLint, GLint, GLsizei, GLsizei)
glViewport = _fn("glViewport", GLint, GLint, GLsizei, GLsizei)
glClear = _fn("glClear", GLbitfield)
glClearColor = _fn("glClearColor", GLfloat, GLfloat, GLfloat, GLfloat)
glClearDepth = _fn("glClearDepth", GLdouble)
glClearStencil = _fn("glClearStencil", GLint)
glGenRenderbuffers = _fn("glGenRenderbuffers", GLsizei, ctypes.POINTER(GLuint))
glDeleteRenderbuffers = _fn("glDeleteRenderbuffers", GLsizei, ctypes.POINTER(GLuint))
glBindRenderbuffer = _fn("glBindRenderbuffer", GLenum, GLuint)
glRenderbufferStorageMultisample = _fn(
    "glRenderbufferStorageMultisample", GLenum, GLsizei, GLenum, GLsizei, GLsizei)
glBindFramebuffer = _fn("glBindFramebuffer", GLenum, GLuint)
glFramebufferRenderbuffer = _fn("glFramebufferRenderbuffer", GLenum, GLenum, GLenum, GLuint)
glCheckFramebufferStatus = _fn("glCheckFramebufferStatus", GLenum, restype=GLenum)
glFinish = _fn("glFinish")
glBlitFramebuffer = _fn("glBlitFramebuffer", GLint, GLint, GLint, GLint, GLint, GLint, GLint,
                        GLint, GLbitfield, GLenum)


def get_int(name: int, n: int = 1):
    """glGetIntegerv of ``n`` values (an int when n == 1)."""
    buf = (GLint * n)()
    _glGetIntegerv(name, buf)
    return buf[0] if n == 1 else tuple(buf)


def get_float(name: int) -> float:
    buf = GLfloat()
    _glGetFloatv(name, ctypes.byref(buf))
    return buf.value


def get_bools(name: int, n: int):
    buf = (GLboolean * n)()
    _glGetBooleanv(name, buf)
    return tuple(bool(b) for b in buf)


def is_enabled(cap: int) -> bool:
    return bool(glIsEnabled(cap))

# Textures, framebuffers and blits (the transparent pass's depth peeling).
TEXTURE_2D, TEXTURE0 = 0x0DE1, 0x84C0
TEXTURE_MAG_FILTER, TEXTURE_MIN_FILTER = 0x2800, 0x2801
TEXTURE_WRAP_S, TEXTURE_WRAP_T = 0x2802, 0x2803
NEAREST, CLAMP_TO_EDGE = 0x2600, 0x812F
FLOAT, RGBA, RGBA32F = 0x1406, 0x1908, 0x8814
DEPTH_COMPONENT, DEPTH_COMPONENT32F = 0x1902, 0x8CAC
DEPTH_STENCIL, UNSIGNED_INT_24_8, FLOAT_32_UNSIGNED_INT_24_8_REV = 0x84F9, 0x84FA, 0x8DAD
READ_FRAMEBUFFER, DRAW_FRAMEBUFFER = 0x8CA8, 0x8CA9
COLOR_ATTACHMENT0, DEPTH_ATTACHMENT = 0x8CE0, 0x8D00

glGenTextures = _fn("glGenTextures", GLsizei, ctypes.POINTER(GLuint))
glDeleteTextures = _fn("glDeleteTextures", GLsizei, ctypes.POINTER(GLuint))
glBindTexture = _fn("glBindTexture", GLenum, GLuint)
glActiveTexture = _fn("glActiveTexture", GLenum)
glTexImage2D = _fn("glTexImage2D", GLenum, GLint, GLint, GLsizei, GLsizei, GLint, GLenum,
                   GLenum, ctypes.c_void_p)
glTexParameteri = _fn("glTexParameteri", GLenum, GLenum, GLint)
glGenFramebuffers = _fn("glGenFramebuffers", GLsizei, ctypes.POINTER(GLuint))
glDeleteFramebuffers = _fn("glDeleteFramebuffers", GLsizei, ctypes.POINTER(GLuint))
glFramebufferTexture2D = _fn("glFramebufferTexture2D", GLenum, GLenum, GLenum, GLuint, GLint)
glBlitFramebuffer = _fn("glBlitFramebuffer", GLint, GLint, GLint, GLint, GLint, GLint, GLint,
                        GLint, GLbitfield, GLenum)
ANY_SAMPLES_PASSED, QUERY_RESULT = 0x8C2F, 0x8866

glGenQueries = _fn("glGenQueries", GLsizei, ctypes.POINTER(GLuint))
glDeleteQueries = _fn("glDeleteQueries", GLsizei, ctypes.POINTER(GLuint))
glBeginQuery = _fn("glBeginQuery", GLenum, GLuint)
glEndQuery = _fn("glEndQuery", GLenum)
glGetQueryObjectuiv = _fn("glGetQueryObjectuiv", GLuint, GLenum, ctypes.POINTER(GLuint))

"""Raw GL textures and framebuffers that passes own (moderngl makes no depth-stencil
textures): the transparent pass's canvases and peel layers, the frame's copies for post
effects (:mod:`passes.postread`); and the texels of material textures as the painter
uploads them (:func:`linear_half`)."""
from __future__ import annotations

import ctypes

import numpy as np

from . import gl
from .srgb import decode_srgb

__all__ = ["DEPTH_TEXTURE_FORMATS", "DEPTH_ONLY_FORMATS", "texture", "framebuffer", "use_texture",
           "delete", "linear_half"]

#: (internal format, pixel type) of a depth-stencil texture in the frame target's depth
#: format, by :data:`passes.target.DEPTH_FORMATS` name (a blit of depth needs the same format)
DEPTH_TEXTURE_FORMATS = {"depth24": (gl.DEPTH24_STENCIL8, gl.UNSIGNED_INT_24_8),
                         "depth32f": (gl.DEPTH32F_STENCIL8, gl.FLOAT_32_UNSIGNED_INT_24_8_REV)}
#: the same precision without stencil (glCopyTexSubImage2D reads depth into these)
DEPTH_ONLY_FORMATS = {"depth24": (gl.DEPTH_COMPONENT24, gl.UNSIGNED_INT),
                      "depth32f": (gl.DEPTH_COMPONENT32F, gl.FLOAT)}


def texture(size_px, internal: int, fmt: int, kind: int) -> gl.GLuint:
    """A raw GL 2D texture, nearest filtering, clamped at the edges, no mipmaps."""
    glo = gl.GLuint(0)
    gl.glGenTextures(1, ctypes.byref(glo))
    gl.glBindTexture(gl.TEXTURE_2D, glo)
    gl.glTexImage2D(gl.TEXTURE_2D, 0, internal, *size_px, 0, fmt, kind, None)
    for p, v in ((gl.TEXTURE_MIN_FILTER, gl.NEAREST), (gl.TEXTURE_MAG_FILTER, gl.NEAREST),
                 (gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE), (gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE)):
        gl.glTexParameteri(gl.TEXTURE_2D, p, v)
    gl.glBindTexture(gl.TEXTURE_2D, 0)
    return glo


def framebuffer(attachments: list[tuple[int, gl.GLuint]]) -> gl.GLuint:
    """A framebuffer of 2D textures ``[(attachment point, texture), ...]``, left bound;
    RuntimeError when it is incomplete."""
    glo = gl.GLuint(0)
    gl.glGenFramebuffers(1, ctypes.byref(glo))
    gl.glBindFramebuffer(gl.FRAMEBUFFER, glo)
    for point, tex in attachments:
        gl.glFramebufferTexture2D(gl.FRAMEBUFFER, point, gl.TEXTURE_2D, tex, 0)
    status = gl.glCheckFramebufferStatus(gl.FRAMEBUFFER)
    if status != gl.FRAMEBUFFER_COMPLETE:
        raise RuntimeError(f"framebuffer incomplete (status 0x{status:04x})")
    return glo


def use_texture(unit: int, tex) -> None:
    """Bind 2D texture ``tex`` (0: none) on texture ``unit``; that unit stays active."""
    gl.glActiveTexture(gl.TEXTURE0 + unit)
    gl.glBindTexture(gl.TEXTURE_2D, tex)


def delete(framebuffers=(), textures=()) -> None:
    """Delete raw GL framebuffers and textures."""
    for fbo in framebuffers:
        gl.glDeleteFramebuffers(1, ctypes.byref(fbo))
    for tex in textures:
        gl.glDeleteTextures(1, ctypes.byref(tex))


def linear_half(rgba: np.ndarray) -> np.ndarray:
    """(h, w, 4) uint8 texels, colour sRGB-encoded, as (h, w, 4) float16: colour decoded to
    linear (IEC 61966-2-1), alpha k/255; within 2^-12 of the exact values. Decoded here
    rather than by a GL_SRGB8_ALPHA8 texture: llvmpipe decodes sRGB texels per fetch (four
    per bilinear sample), approximately. Against it, a screen-filling quad sampling a 4²
    texture cost 1.4x its untextured frame instead of 1.6x, the benchmark's frame of eight
    2048² textures 2.9x instead of 3.5x (docs/gltf.md, "Speed"), and GL's mean difference
    from the reference fell tenfold (0.034 to 0.004 levels of 255)."""
    return _SRGB_HALF[np.arange(4), rgba]


_CODES = np.arange(256) / 255.0
#: [channel, byte] -> float16: sRGB decoded for the colour channels, linear for alpha
_SRGB_HALF = np.stack([decode_srgb(_CODES)] * 3 + [_CODES]).astype(np.float16)

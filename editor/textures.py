"""Texture images a project names (``material.texture``): PNG or JPEG files inside the
project's folder, read within the ``texture_bytes`` budget, their size checked against
``texture_pixels`` from the header before any pixel is decoded, decoded to RGBA8 (colour
stays sRGB-encoded: the renderers decode it to linear per texel, :class:`passes.frame.Texture`).
Cached by content (path, modification time, size), like meshes.
"""
from __future__ import annotations

import io
import warnings
import weakref

import numpy as np

from planefx.passes.frame import Texture
from planefx.passes.limits import DEFAULT_LIMITS, Limits
from planefx.passes.validate import quote

from .inputs import InputFileError, mesh_path, read_bounded

__all__ = ["TextureError", "load_texture", "decode_image", "TEXTURE_FORMATS"]

#: image formats read, by what the file's bytes say (not its name)
TEXTURE_FORMATS = ("PNG", "JPEG")

_cache: "weakref.WeakValueDictionary[tuple, Texture]" = weakref.WeakValueDictionary()


class TextureError(ValueError):
    """A texture cannot be used; ``reason`` says why, in words."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


def decode_image(data: bytes, shown: str, limits: Limits = DEFAULT_LIMITS) -> np.ndarray:
    """``(H, W, 4)`` uint8 RGBA of PNG or JPEG bytes; the size checked before decoding."""
    from PIL import Image
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            img = Image.open(io.BytesIO(data))
            fmt = img.format
        except Exception as e:
            raise TextureError(f"{quote(shown)} is not a PNG or JPEG image "
                               f"({type(e).__name__})") from None
        if fmt not in TEXTURE_FORMATS:
            raise TextureError(f"{quote(shown)} is a {fmt} image; textures are PNG or JPEG")
        w, h = img.size
        if w * h > limits.texture_pixels:
            raise TextureError(f"{quote(shown)}: " + limits.over(
                "texture_pixels", f"{w}x{h} texels"))
        try:
            return np.ascontiguousarray(np.asarray(img.convert("RGBA"), dtype=np.uint8))
        except Exception as e:
            raise TextureError(f"{quote(shown)} cannot be decoded ({type(e).__name__})"
                               ) from None


def file_key(file: str, base_dir) -> tuple | None:
    """``(path, modification time in ns, size in bytes)`` of image ``file`` as
    :func:`load_texture` caches it, or None when it cannot be read (load_texture says why)."""
    try:
        path = mesh_path(file, base_dir, allow_outside=True)
        st = path.stat()
    except (InputFileError, OSError):
        return None
    return str(path), st.st_mtime_ns, st.st_size


def load_texture(file: str, base_dir, *, wrap: str = "repeat", filter: str = "linear",
                 limits: Limits = DEFAULT_LIMITS, allow_outside: bool = True) -> Texture:
    """The :class:`~passes.frame.Texture` of image ``file`` (relative to ``base_dir``);
    :class:`TextureError` when it is missing, outside the folder (unless
    ``allow_outside``), over budget or not a PNG/JPEG image."""
    try:
        path = mesh_path(file, base_dir, allow_outside=allow_outside)
        st = path.stat()
    except InputFileError as e:
        raise TextureError(f"{quote(file)} {e.reason}") from None
    except OSError as e:
        raise TextureError(f"cannot read {quote(file)} ({e.strerror})") from None
    key = (str(path), st.st_mtime_ns, st.st_size, wrap, filter)
    tex = _cache.get(key)
    if tex is None:
        try:
            data = read_bounded(path, "texture_bytes", limits)
        except InputFileError as e:
            raise TextureError(f"{quote(file)}: {e.reason}") from None
        rgba = decode_image(data, file, limits)
        rgba.flags.writeable = False
        tex = _cache[key] = Texture(f"file:{path}:{st.st_mtime_ns}:{st.st_size}", rgba, wrap,
                                    filter)
    return tex


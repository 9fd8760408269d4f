"""What the editor needs from Dear PyGui's own GLFW and GL context that Dear PyGui 2.3 has no
call for (the GUI thread only: Dear PyGui's GL context is current there between its frames):

- :func:`glfw_wake` (``glfwPostEmptyEvent``, any thread): makes a loop waiting for input run;
  :func:`glfw_wait` (``glfwWaitEvents``): the wait itself, done by the loop before a GUI frame
  rather than by Dear PyGui inside it, so that a picture delivered meanwhile is uploaded
  before the frame that shows it;
- :class:`PictureTexture`: a texture uploaded once per picture, as uint8 RGBA. Dear PyGui
  re-uploads a raw texture on every GUI frame, through a pixel buffer that puts a new
  picture on screen one GUI frame late, and takes float pixels only; a static texture it
  uploads once, when it makes it, and never touches again until the item is deleted (then
  it deletes the GL texture). So the editor makes a small static texture holding a marker
  pattern, finds its GL name (:meth:`PictureTexture.adopt`: the 2D texture of the marker's
  size holding the marker's texels), and from then on defines that texture's storage
  itself;
- :func:`clear_backgrounds`: the window's background drawn once, by the viewport's clear,
  instead of a blended quad per window and panel (on llvmpipe each full-window quad costs
  about as much as the rest of an idle GUI frame).
"""
from __future__ import annotations

import ctypes
import functools

import dearpygui._dearpygui as core
import dearpygui.dearpygui as dpg
import numpy as np

from planefx.passes import gl

__all__ = ["PictureTexture", "clear_backgrounds", "glfw_wait", "glfw_wake", "BACKGROUND"]

#: Dear PyGui's default window and child-window background
BACKGROUND = (37, 37, 38, 255)
_MARK_PX = (7, 3)  # (width, height) of the marker texture
_MARK = (np.arange(_MARK_PX[0] * _MARK_PX[1] * 4, dtype=np.uint8).reshape(
    _MARK_PX[1], _MARK_PX[0], 4) * 7 + 3)
_NAMES = 4096  # GL texture names searched for the marker


@functools.cache
def _glfw(name: str):
    fn = getattr(ctypes.CDLL(core.__file__), name)
    fn.argtypes, fn.restype = [], None
    return fn


def glfw_wake() -> None:
    """Make a thread blocked in :func:`glfw_wait` (or in Dear PyGui's own wait) return."""
    _glfw("glfwPostEmptyEvent")()


def glfw_wait() -> None:
    """Block until there is input or a :func:`glfw_wake` (the events go to Dear PyGui's
    handlers in its next frame). The GIL is released meanwhile."""
    _glfw("glfwWaitEvents")()


def clear_backgrounds(window, panels) -> None:
    """Draw ``window``'s background (a primary window) and its child windows ``panels``'
    (same colour) with the viewport's clear: the same pixels, one fill instead of several
    blended quads."""
    dpg.configure_item(window, no_background=True)
    dpg.set_viewport_clear_color(list(BACKGROUND))
    with dpg.theme() as theme:
        with dpg.theme_component(dpg.mvChildWindow):
            dpg.add_theme_color(dpg.mvThemeCol_ChildBg, (0, 0, 0, 0))
    for panel in panels:
        dpg.bind_item_theme(panel, theme)


class PictureTexture:
    """A Dear PyGui static texture (item :attr:`tag`, in texture registry ``parent``) whose
    GL storage the editor defines: RGBA8, rows bottom first as the chain reads them back (so
    it is drawn with its v coordinates flipped), alpha read as 1 whatever the rows hold."""

    def __init__(self, parent) -> None:
        self.tag = dpg.add_static_texture(*_MARK_PX, (_MARK / 255.0).ravel().tolist(),
                                          parent=parent)
        self.name: int | None = None
        self.size_px: tuple[int, int] | None = None  # of the storage defined here
        self.smooth = True  # bilinear (as Dear PyGui made it), else nearest

    def adopt(self) -> bool:
        """Find the texture's GL name (Dear PyGui makes the texture in the first frame after
        the item; True once found)."""
        if self.name is not None:
            return True
        _drain_errors()
        bound = gl.get_int(gl.TEXTURE_BINDING_2D)
        try:
            for name in (bound, *range(1, _NAMES)):
                if _holds_marker(name):
                    self.name = name
                    gl.glTexParameteri(gl.TEXTURE_2D, gl.TEXTURE_SWIZZLE_A, gl.ONE)
                    break
        finally:
            gl.glBindTexture(gl.TEXTURE_2D, bound)
            _drain_errors()
        return self.name is not None

    def upload(self, rows: np.ndarray, *, smooth: bool = True) -> None:
        """Put ``rows`` ((h, w, 4) uint8, C-contiguous, bottom row first) into the texture
        (its storage made again when the size changes), sampled bilinearly when ``smooth``
        (for a picture drawn larger than it is), else the nearest texel (the same pixels at
        1:1, and on llvmpipe about 0.6x the cost of drawing it). Needs :meth:`adopt` first.
        It leaves the texture bound on the active unit (ImGui binds its own for each draw
        and restores the binding after its frame): few GL calls, each of which gives up the
        GIL."""
        h, w = rows.shape[:2]
        gl.glBindBuffer(gl.PIXEL_UNPACK_BUFFER, 0)  # Dear PyGui's raw textures bind theirs
        gl.glPixelStorei(gl.UNPACK_ALIGNMENT, 4)  # ImGui's font uploads set theirs
        gl.glPixelStorei(gl.UNPACK_ROW_LENGTH, 0)
        gl.glBindTexture(gl.TEXTURE_2D, self.name)
        if smooth != self.smooth:
            f = gl.LINEAR if smooth else gl.NEAREST
            gl.glTexParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, f)
            gl.glTexParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, f)
            self.smooth = smooth
        if (w, h) != self.size_px:
            gl.glTexImage2D(gl.TEXTURE_2D, 0, gl.RGBA8, w, h, 0, gl.RGBA, gl.UNSIGNED_BYTE,
                            rows.ctypes.data)
            self.size_px = (w, h)
        else:
            gl.glTexSubImage2D(gl.TEXTURE_2D, 0, 0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE,
                               rows.ctypes.data)

    def read(self) -> np.ndarray:
        """The texture's texels as (h, w, 4) uint8, bottom row first (for tests)."""
        w, h = self.size_px
        out = np.empty((h, w, 4), dtype=np.uint8)
        gl.glBindBuffer(gl.PIXEL_PACK_BUFFER, 0)
        gl.glPixelStorei(gl.PACK_ALIGNMENT, 4)
        gl.glPixelStorei(gl.PACK_ROW_LENGTH, 0)
        with _bound(self.name):
            gl.glGetTexImage(gl.TEXTURE_2D, 0, gl.RGBA, gl.UNSIGNED_BYTE, out.ctypes.data)
        return out


class _bound:
    """``with _bound(name):`` texture ``name`` on unit 0's 2D target, the previous one after."""

    def __init__(self, name: int) -> None:
        self.name = name

    def __enter__(self) -> None:
        self.active = gl.get_int(gl.ACTIVE_TEXTURE)
        gl.glActiveTexture(gl.TEXTURE0)
        self.before = gl.get_int(gl.TEXTURE_BINDING_2D)
        gl.glBindTexture(gl.TEXTURE_2D, self.name)

    def __exit__(self, *exc) -> None:
        gl.glBindTexture(gl.TEXTURE_2D, self.before)
        gl.glActiveTexture(self.active)


def _drain_errors() -> None:
    while gl.glGetError():
        pass


def _holds_marker(name: int) -> bool:
    """Texture ``name`` (bound to unit 0's 2D target by this call) is the marker's size and
    holds its texels."""
    if not name or not gl.glIsTexture(name):
        return False
    gl.glActiveTexture(gl.TEXTURE0)
    gl.glBindTexture(gl.TEXTURE_2D, name)
    if gl.glGetError():  # a texture of another target
        return False
    size = gl.GLint(0), gl.GLint(0)
    gl.glGetTexLevelParameteriv(gl.TEXTURE_2D, 0, gl.TEXTURE_WIDTH, size[0])
    gl.glGetTexLevelParameteriv(gl.TEXTURE_2D, 0, gl.TEXTURE_HEIGHT, size[1])
    if (size[0].value, size[1].value) != _MARK_PX:
        return False
    texels = np.zeros_like(_MARK)
    gl.glBindBuffer(gl.PIXEL_PACK_BUFFER, 0)
    gl.glPixelStorei(gl.PACK_ALIGNMENT, 4)
    gl.glPixelStorei(gl.PACK_ROW_LENGTH, 0)
    gl.glGetTexImage(gl.TEXTURE_2D, 0, gl.RGBA, gl.UNSIGNED_BYTE, texels.ctypes.data)
    return bool(np.array_equal(texels, _MARK))

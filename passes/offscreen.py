"""Off-screen colour targets of a pass's own, for multi-pass effects (a bloom blurs the bright
parts of the frame into a texture of its own, then composites that back onto the frame).

:class:`OffscreenTarget` is one RGBA texture with its framebuffer, sized as the view it
draws for (times ``scale``), reallocated when the view's size changes:

- :meth:`OffscreenTarget.drawing` (a context manager) makes it the draw framebuffer with a
  viewport covering it, optionally cleared, and binds the frame target again at the end: the
  chain checks after every plugin draw that the frame target is bound with its full viewport;
- :meth:`OffscreenTarget.sampled` binds its texture on a texture unit for the next draws
  (linear filtering, clamped at the edges) and unbinds it at the end.

It has no depth or stencil buffer: draw into it with the depth test off
(:data:`passes.fullscreen.FULLSCREEN_STATE`). Texture units: planefx uses 1-3 (the
transparent pass), 4 (soft shadows), 5 and 6 (the frame's copies for a pass that reads them:
:data:`passes.postread.COLOR_UNIT`, ``DEPTH_UNIT``) and 7 (the MSAA resolve); a plugin's own
textures take :data:`PLUGIN_UNITS` (8 up), which planefx never binds. Make targets in
``setup`` and free them in ``release``.
"""
from __future__ import annotations

import math
from contextlib import contextmanager
from typing import TYPE_CHECKING, Iterator

from . import gl

if TYPE_CHECKING:
    import moderngl

    from .base import RenderContext, View

__all__ = ["OffscreenTarget", "PLUGIN_UNITS"]

#: texture units planefx never binds: a plugin's own textures go there
PLUGIN_UNITS = range(8, 16)
#: component type of the texture: 8-bit unsigned normalized, or half float (values above 1)
DTYPES = ("f1", "f2")


class OffscreenTarget:
    """An RGBA colour texture and its framebuffer, ``scale`` times the size of the view it is
    drawn for (at least 1 x 1); ``dtype`` "f1" (RGBA8) or "f2" (RGBA16F). ``size_px`` is its
    (width, height) once allocated, ``texture`` the moderngl texture."""

    def __init__(self, ctx: "moderngl.Context", *, scale: float = 1.0, dtype: str = "f1"):
        if not 0 < scale <= 1:
            raise ValueError(f"scale must be in (0, 1], got {scale!r}")
        if dtype not in DTYPES:
            raise ValueError(f"dtype must be one of {', '.join(DTYPES)}, got {dtype!r}")
        self.ctx, self.scale, self.dtype = ctx, scale, dtype
        self.size_px: tuple[int, int] | None = None
        self.texture = None
        self._fbo = None

    def size_for(self, view_size_px) -> tuple[int, int]:
        """The size this target takes for a view of ``view_size_px``."""
        return tuple(max(1, math.ceil(v * self.scale)) for v in view_size_px)

    def resize(self, view_size_px) -> None:
        """Allocate for a view of ``view_size_px`` (width, height), when not already."""
        size = self.size_for(view_size_px)
        if size == self.size_px:
            return
        self.release()
        self.texture = self.ctx.texture(size, 4, dtype=self.dtype)
        self.texture.filter = (self.ctx.LINEAR, self.ctx.LINEAR)
        self.texture.repeat_x = self.texture.repeat_y = False  # clamped at the edges
        self._fbo = self.ctx.framebuffer(color_attachments=[self.texture])
        self.size_px = size

    @contextmanager
    def drawing(self, rc: "RenderContext", view: "View", *, clear=None) -> Iterator[None]:
        """Draw into this target (sized for ``view``, cleared to the RGBA ``clear`` when
        given) inside the block; the frame target is bound again afterwards."""
        self.resize(view.size_px)
        gl.glBindFramebuffer(gl.FRAMEBUFFER, self._fbo.glo)
        gl.glViewport(0, 0, *self.size_px)
        try:
            if clear is not None:
                self._fbo.clear(*clear)
            yield
        finally:
            rc.target.bind()

    @contextmanager
    def sampled(self, unit: int) -> Iterator[None]:
        """This target's texture bound on texture ``unit`` (one of :data:`PLUGIN_UNITS`) for
        the draws inside the block; unbound afterwards."""
        if unit not in PLUGIN_UNITS:
            raise ValueError(f"unit must be one of {PLUGIN_UNITS.start}..{PLUGIN_UNITS.stop - 1} "
                             f"(planefx uses the others), got {unit!r}")
        if self.texture is None:
            raise RuntimeError("nothing drawn into this target yet (draw into it first)")
        self.texture.use(location=unit)
        try:
            yield
        finally:
            gl.glActiveTexture(gl.TEXTURE0 + unit)
            gl.glBindTexture(gl.TEXTURE_2D, 0)
            gl.glActiveTexture(gl.TEXTURE0)

    def release(self) -> None:
        """Free the texture and framebuffer (a later :meth:`resize` allocates again)."""
        for obj in (self._fbo, self.texture):
            if obj is not None:
                obj.release()
        self._fbo = self.texture = self.size_px = None

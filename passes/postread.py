"""The frame drawn so far, as textures, for the passes that sample it (post effects).

A pass declares ``reads = ("color",)``, ``("depth",)`` or both (:class:`passes.base.Pass`).
Before such a pass draws, the chain (:class:`FrameReads`) copies the target's colour and/or
depth into textures of its own, binds them on :data:`COLOR_UNIT` / :data:`DEPTH_UNIT` and
hands them to the pass as ``rc.color_texture`` / ``rc.depth_texture`` (:class:`FrameTexture`);
after the pass it unbinds them. A buffer is copied only for a pass that reads it, and only if
a pass that ran since its last copy declares that it ``writes`` it (by default a pass writes
everything): a frame with no reading pass copies nothing.

- colour: RGBA8, what the target holds (linear RGB, no gamma; its alpha is scratch space of
  the passes). With MSAA it is resolved: the average of each pixel's samples, as the image read
  back.
- depth: the target's depth precision (24-bit, or 32-bit float), window depth z in [0, 1]
  as the depth test compares it (1: nothing drawn there). View depth (scene units in front of
  the eye, the camera's perspective ``P = view.clip_from_view``):
  ``d = P[2][3] / (2 z − 1 + P[2][2])`` (GLSL, column-major:
  ``P[3][2] / (2.0 * z - 1.0 + P[2][2])``). With MSAA, one sample per
  pixel (a blit's resolve of depth: the driver picks which), so at that sample's position,
  not at the pixel centre.

Both are sampled with nearest filtering and clamped at the edges; ``texelFetch(u_color,
ivec2(gl_FragCoord.xy), 0)`` reads a pixel's own texel. A pass that reads is a post effect of
the finished frame: it is never redrawn inside a mirror (``in_reflections`` True with
``reads`` is refused, :func:`check_declaration`).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from . import gl
from .textures import (DEPTH_ONLY_FORMATS, DEPTH_TEXTURE_FORMATS, delete, framebuffer, texture,
                       use_texture)

if TYPE_CHECKING:
    from .base import Pass, RenderContext

__all__ = ["COLOR_UNIT", "DEPTH_UNIT", "READABLE", "WRITABLE", "FrameTexture", "FrameReads",
           "check_declaration"]

#: texture units of the copies while a reading pass draws (the transparent pass uses 1-3, the
#: multisample resolve 7; a plugin's own textures may use 0, 4 and 8 up)
COLOR_UNIT, DEPTH_UNIT = 5, 6
#: what a pass may read as a texture, and what it may write
READABLE = ("color", "depth")
WRITABLE = ("color", "depth", "stencil")


@dataclass(frozen=True)
class FrameTexture:
    """A copy of one of the frame's buffers: the GL texture ``glo``, bound on texture ``unit``
    while the pass that reads it draws; ``size_px`` (width, height), the target's."""

    unit: int
    glo: int
    size_px: tuple[int, int]


def check_declaration(cls) -> None:
    """TypeError or ValueError when the ``reads`` / ``writes`` of pass ``cls`` (a class or
    an instance) are not tuples of :data:`READABLE` / :data:`WRITABLE` names, or when it
    reads and is redrawn inside mirrors (``in_reflections``)."""
    for attr, allowed in (("reads", READABLE), ("writes", WRITABLE)):
        names = getattr(cls, attr)
        if not (isinstance(names, tuple) and all(isinstance(n, str) for n in names)):
            raise TypeError(f"{attr} must be a tuple of names, not {names!r}")
        unknown = [n for n in names if n not in allowed]
        if unknown:
            raise ValueError(f"{attr} names {unknown[0]!r}; allowed: {', '.join(allowed)}")
    if cls.reads and cls.in_reflections:
        raise ValueError(f"a pass that reads {' and '.join(cls.reads)} is a post effect and "
                         f"cannot be redrawn inside mirrors (in_reflections must be False)")


class FrameReads:
    """The chain's copies of the frame for the passes that read it (see the module
    docstring). Per frame: :meth:`start`, then :meth:`before` and :meth:`after` around every
    pass that runs. ``copies`` lists ``(pass, buffer)`` copied in the current frame."""

    def __init__(self) -> None:
        self._key = None  # (size, depth format, samples) of the target the textures are for
        self._textures: dict[str, gl.GLuint] = {}  # buffer name -> texture
        self._fbos: dict[str, gl.GLuint] = {}  # buffer name -> its texture's framebuffer (blits)
        self._stale = set(READABLE)
        self._bound = False
        self.copies: list[tuple[str, str]] = []

    def start(self) -> None:
        """A new frame: nothing copied from it yet."""
        self._stale = set(READABLE)
        self.copies = []

    def before(self, p: "Pass", rc: "RenderContext") -> None:
        """Before ``p`` draws (at the baseline state, the target bound): copy what it reads
        and is stale, bind the copies, give them to ``rc``."""
        rc.color_texture = rc.depth_texture = None
        if not p.reads:
            return
        target = rc.target
        key = (tuple(target.size_px), target.depth, target.samples)
        if key != self._key:
            self.release()
            self._key = key
        stale = [b for b in p.reads if b in self._stale or b not in self._textures]
        for buffer in stale:
            self._copy(rc, buffer)
            self._stale.discard(buffer)
            self.copies.append((p.name, buffer))
        if stale:
            gl.glBindFramebuffer(gl.FRAMEBUFFER, target.glo)
        for buffer in p.reads:
            unit = COLOR_UNIT if buffer == "color" else DEPTH_UNIT
            tex = FrameTexture(unit, self._textures[buffer].value, key[0])
            use_texture(unit, tex.glo)
            setattr(rc, f"{buffer}_texture", tex)
        gl.glActiveTexture(gl.TEXTURE0)
        self._bound = True

    def after(self, p: "Pass") -> None:
        """``p`` has drawn: unbind the copies; what it writes is stale from now on."""
        if self._bound:
            for unit in (COLOR_UNIT, DEPTH_UNIT):
                use_texture(unit, 0)
            gl.glActiveTexture(gl.TEXTURE0)
            self._bound = False
        self._stale.update(b for b in p.writes if b in READABLE)

    def _copy(self, rc: "RenderContext", buffer: str) -> None:
        """Copy ``buffer`` of the target into its texture, the fastest way measured on
        llvmpipe at 1280x720: colour by a blit (with 4x MSAA, in the chain, 0.77x the time
        of the target's resolve draw: 22.4 against 29.2 ms); depth by glCopyTexSubImage2D
        into a depth-only texture (0.05x a blit into a depth-stencil texture), or with MSAA,
        where only a blit resolves, into the target's own format."""
        size, depth, samples = self._key
        target = rc.target
        if buffer not in self._textures:
            if buffer == "color":
                tex = texture(size, gl.RGBA8, gl.RGBA, gl.UNSIGNED_BYTE)
                self._fbos[buffer] = framebuffer([(gl.COLOR_ATTACHMENT0, tex)])
            elif samples:
                internal, kind = DEPTH_TEXTURE_FORMATS[depth]
                tex = texture(size, internal, gl.DEPTH_STENCIL, kind)
                self._fbos[buffer] = framebuffer([(gl.DEPTH_STENCIL_ATTACHMENT, tex)])
            else:
                internal, kind = DEPTH_ONLY_FORMATS[depth]
                tex = texture(size, internal, gl.DEPTH_COMPONENT, kind)
            self._textures[buffer] = tex
        if buffer == "depth" and not samples:
            gl.glBindFramebuffer(gl.READ_FRAMEBUFFER, target.glo)
            use_texture(DEPTH_UNIT, self._textures[buffer])  # where it is bound next anyway
            gl.glCopyTexSubImage2D(gl.TEXTURE_2D, 0, 0, 0, 0, 0, *size)
        else:
            bit = gl.COLOR_BUFFER_BIT if buffer == "color" else gl.DEPTH_BUFFER_BIT
            gl.glBindFramebuffer(gl.READ_FRAMEBUFFER, target.glo)
            gl.glBindFramebuffer(gl.DRAW_FRAMEBUFFER, self._fbos[buffer])
            gl.glBlitFramebuffer(0, 0, *size, 0, 0, *size, bit, gl.NEAREST)

    @property
    def allocated(self) -> list[str]:
        """The buffers that have a texture (none until a pass first reads)."""
        return list(self._textures)

    def release(self) -> None:
        delete(self._fbos.values(), self._textures.values())
        self._fbos, self._textures, self._key = {}, {}, None

"""What the bench times and compares: a *case* renders one setting of one project.

A case has ``run()`` (one frame at the timed size, returning when the frame is read back:
the zero-argument callable :mod:`.timing` times), ``image(size_px)`` (the (H, W, 3) uint8
image at another size, for the error; None when the case has no image to compare),
``samples_gl`` (MSAA samples the driver allocated), ``passes`` and ``notes`` (what ran and
the reasons passes gave) and ``release()``. :class:`ChainCase` draws with the chain; a
setting with its own ``case`` factory (e.g. the floor benchmark's bare draw) supplies another
object with the same members.
"""
from __future__ import annotations

from planefx.passes import gl
from planefx.passes.renderer import Renderer

_GL_SAMPLES = 0x80A9


def scaled(size, scale: float) -> tuple[int, int]:
    """``size`` (W, H) times ``scale``, rounded, at least 1x1."""
    return max(1, round(size[0] * scale)), max(1, round(size[1] * scale))


def probe_samples(ctx, counts) -> dict[int, int]:
    """{requested MSAA count: the count the driver allocates} (llvmpipe rounds 2 up to 4)."""
    from planefx.passes.target import FrameTarget
    out = {0: 0}
    for n in counts:
        t = FrameTarget(ctx, (4, 4), samples=n)
        t.bind()
        out[n] = int(gl.get_int(_GL_SAMPLES))
        t.release()
    gl.glBindFramebuffer(gl.FRAMEBUFFER, 0)
    return out


class Renderers:
    """Chain renderers on one context, one per (samples, depth), each with fresh plugin
    instances from ``make_plugins()``; programs are compiled once per configuration. Cases of
    other sizes share one and reallocate its target when they take their turn: the first
    frame of a block pays for that, and :mod:`.timing` counts a block's fastest frame."""

    def __init__(self, ctx, make_plugins):
        self.ctx, self.make_plugins, self._r = ctx, make_plugins, {}

    def get(self, samples: int, depth: str, mipmaps: bool = False) -> Renderer:
        key = (samples, depth, mipmaps)
        if key not in self._r:
            self._r[key] = Renderer(ctx=self.ctx, extra_passes=self.make_plugins(),
                                    samples=samples, depth=depth, mipmaps=mipmaps)
        return self._r[key]

    def release(self) -> None:
        for r in self._r.values():
            r.release()
        self._r.clear()


class ChainCase:
    """``frame`` (the setting applied, at the project's size) drawn by the chain at
    ``scale`` times its size with ``samples`` and ``depth``; ``disabled``: passes to skip
    (the opaque-only baseline)."""

    def __init__(self, renderers: Renderers, frame, *, scale: float = 1.0, samples: int = 0,
                 depth: str = "depth24", mipmaps: bool = False, disabled=()):
        self.frame, self.scale, self.disabled = frame, scale, tuple(disabled)
        self.timed = frame.with_size(scaled(frame.camera.size_px, scale))
        self._r = renderers.get(samples, depth, mipmaps)
        self.stats = None

    def run(self):
        _, self.stats = self._r.render(self.timed, disabled=self.disabled)

    def image(self, size_px):
        """The image at ``size_px`` times the scale (by the timing's renderer)."""
        img, _ = self._r.render(self.frame.with_size(scaled(size_px, self.scale)),
                                disabled=self.disabled)
        return img

    @property
    def size_px(self) -> tuple[int, int]:
        return self.timed.camera.size_px

    @property
    def samples_gl(self) -> int:
        if self.stats is None:
            self.run()
        self._r.target.bind()
        return int(gl.get_int(_GL_SAMPLES))

    @property
    def passes(self) -> str:
        if self.stats is None:
            self.run()
        return "+".join(p.name for p in self.stats.passes if p.ran)

    @property
    def notes(self) -> str:
        if self.stats is None:
            self.run()
        return "; ".join(f"{p.name}: {p.reason}" for p in self.stats.passes if p.reason)

    def release(self) -> None:
        """The renderers belong to the pool; nothing of its own to free."""

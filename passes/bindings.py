"""The GL state beyond :mod:`glstate`'s that the chain's readback, its copies of the frame
and its uploads depend on, as data: the pixel store (pack and unpack: alignment, row length,
skip rows, skip pixels, image height, skip images, swap bytes, lsb first), the buffers bound
to the pixel pack and unpack targets (a bound pack buffer makes ``glReadPixels`` write into it
instead of the image), the read framebuffer and its read buffer, the active texture unit, the
sampler objects on units 0-7 (a sampler overrides the chain's textures' filtering), and the
queries and transform feedback running (an open ANY_SAMPLES_PASSED query makes the
reflection pass's own fail).

A ``glReadPixels`` with a row length or skip rows set writes past the end of the image's
buffer (a crash, not a wrong pixel), so the readback does not trust this state: it sets the
pack store itself before every read (:func:`set_pack`). The chain also sets the whole
:data:`BINDINGS_BASELINE` before each plugin draw (:func:`force`) and reads it back after
(:func:`read_bindings`): a plugin that leaves any of it changed is disabled, like one that
leaks rasterizer state, except for :data:`TOLERATED`: moderngl itself sets the pack and
unpack alignment and the active texture unit in its own calls (``ctx.texture``,
``texture.use``), so a plugin using moderngl leaves them changed by design; the chain puts
them back (:func:`reset_tolerated`) and blames no one.
"""
from __future__ import annotations

from dataclasses import dataclass

from . import gl

__all__ = ["Bindings", "BINDINGS_BASELINE", "TOLERATED", "read_bindings", "force",
           "reset_tolerated", "set_pack"]

#: (name, pack enum, unpack enum, GL's default) of each pixel-store parameter
_STORE = (("alignment", gl.PACK_ALIGNMENT, gl.UNPACK_ALIGNMENT, 4),
          ("row_length", gl.PACK_ROW_LENGTH, gl.UNPACK_ROW_LENGTH, 0),
          ("skip_rows", gl.PACK_SKIP_ROWS, gl.UNPACK_SKIP_ROWS, 0),
          ("skip_pixels", gl.PACK_SKIP_PIXELS, gl.UNPACK_SKIP_PIXELS, 0),
          ("image_height", gl.PACK_IMAGE_HEIGHT, gl.UNPACK_IMAGE_HEIGHT, 0),
          ("skip_images", gl.PACK_SKIP_IMAGES, gl.UNPACK_SKIP_IMAGES, 0),
          ("swap_bytes", gl.PACK_SWAP_BYTES, gl.UNPACK_SWAP_BYTES, 0),
          ("lsb_first", gl.PACK_LSB_FIRST, gl.UNPACK_LSB_FIRST, 0))
_DEFAULT_STORE = tuple(default for *_, default in _STORE)
SAMPLER_UNITS = 8
_QUERIES = {"samples_passed": gl.SAMPLES_PASSED, "any_samples_passed": gl.ANY_SAMPLES_PASSED,
            "any_samples_passed_conservative": gl.ANY_SAMPLES_PASSED_CONSERVATIVE,
            "primitives_generated": gl.PRIMITIVES_GENERATED,
            "transform_feedback_primitives_written": gl.TRANSFORM_FEEDBACK_PRIMITIVES_WRITTEN,
            "time_elapsed": gl.TIME_ELAPSED}


@dataclass(frozen=True)
class Bindings:
    """The state of the module docstring; ``Bindings()`` with ``read_framebuffer`` the frame
    target's is the baseline. ``pack``/``unpack``: the pixel store in :data:`_STORE` order;
    ``samplers``: the sampler bound on units 0..7; ``queries``: the query targets with a
    query running."""

    pack: tuple = _DEFAULT_STORE
    unpack: tuple = _DEFAULT_STORE
    pack_buffer: int = 0
    unpack_buffer: int = 0
    read_framebuffer: int = 0
    read_buffer: int = gl.COLOR_ATTACHMENT0
    active_texture: int = gl.TEXTURE0
    samplers: tuple = (0,) * SAMPLER_UNITS
    restart_index: int = -1  # 0xFFFFFFFF as glGetIntegerv reports it
    queries: frozenset = frozenset()
    transform_feedback: bool = False

    def diff(self, other: "Bindings") -> list[str]:
        """``other``'s fields that differ from these, as ``name=value`` (the pixel store
        per parameter: ``pack_row_length=7``), but :data:`TOLERATED`."""
        out = []
        for which in ("pack", "unpack"):
            mine, theirs = getattr(self, which), getattr(other, which)
            out += [f"{which}_{name}={b}" for (name, *_), a, b in zip(_STORE, mine, theirs)
                    if a != b and name not in TOLERATED]
        for k in ("pack_buffer", "unpack_buffer", "read_framebuffer", "read_buffer",
                  "active_texture", "samplers", "restart_index", "transform_feedback"):
            if k in TOLERATED:
                continue
            if getattr(self, k) != getattr(other, k):
                v = getattr(other, k)
                out.append(f"{k}={v:#06x}" if k in ("read_buffer", "active_texture")
                           else f"{k}={v!r}")
        out += [f"+query {q}" for q in sorted(other.queries - self.queries)]
        return out


BINDINGS_BASELINE = Bindings()
#: what moderngl's own calls change (so :meth:`Bindings.diff` leaves it out)
TOLERATED = ("alignment", "active_texture")


def read_bindings() -> Bindings:
    """The :class:`Bindings` the driver reports (glGet)."""
    active = gl.get_int(gl.ACTIVE_TEXTURE)
    samplers = []
    for unit in range(SAMPLER_UNITS):
        gl.glActiveTexture(gl.TEXTURE0 + unit)
        samplers.append(gl.get_int(gl.SAMPLER_BINDING))
    gl.glActiveTexture(active)
    return Bindings(
        pack=tuple(gl.get_int(pack) for _, pack, _, _ in _STORE),
        unpack=tuple(gl.get_int(unpack) for _, _, unpack, _ in _STORE),
        pack_buffer=gl.get_int(gl.PIXEL_PACK_BUFFER_BINDING),
        unpack_buffer=gl.get_int(gl.PIXEL_UNPACK_BUFFER_BINDING),
        read_framebuffer=gl.get_int(gl.READ_FRAMEBUFFER_BINDING),
        read_buffer=gl.get_int(gl.READ_BUFFER), active_texture=active,
        samplers=tuple(samplers), restart_index=gl.get_int(gl.PRIMITIVE_RESTART_INDEX),
        queries=frozenset(_running_queries()),
        transform_feedback=bool(gl.get_int(gl.TRANSFORM_FEEDBACK_BUFFER_ACTIVE)))


def _running_queries():
    current = gl.GLint(0)
    for name, target in _QUERIES.items():
        gl.glGetQueryiv(target, gl.CURRENT_QUERY, current)
        if current.value:
            yield name


def force(read_framebuffer: int) -> None:
    """Set :data:`BINDINGS_BASELINE`, reading from framebuffer ``read_framebuffer``: the
    pixel store to GL's defaults, no pixel buffers, unit 0 active, no samplers, restart
    index 0xFFFFFFFF, running queries and transform feedback ended."""
    for (_, pack, unpack, default) in _STORE:
        gl.glPixelStorei(pack, default)
        gl.glPixelStorei(unpack, default)
    gl.glBindBuffer(gl.PIXEL_PACK_BUFFER, 0)
    gl.glBindBuffer(gl.PIXEL_UNPACK_BUFFER, 0)
    gl.glBindFramebuffer(gl.READ_FRAMEBUFFER, read_framebuffer)
    gl.glReadBuffer(gl.COLOR_ATTACHMENT0)
    for unit in range(SAMPLER_UNITS):
        gl.glBindSampler(unit, 0)
    gl.glActiveTexture(gl.TEXTURE0)
    gl.glPrimitiveRestartIndex(0xFFFFFFFF)
    for name in list(_running_queries()):
        gl.glEndQuery(_QUERIES[name])
    if gl.get_int(gl.TRANSFORM_FEEDBACK_BUFFER_ACTIVE):
        if gl.get_int(gl.TRANSFORM_FEEDBACK_BUFFER_PAUSED):
            gl.glResumeTransformFeedback()
        gl.glEndTransformFeedback()


def reset_tolerated() -> None:
    """:data:`TOLERATED` back to the baseline: alignments 4, texture unit 0 active."""
    gl.glPixelStorei(gl.PACK_ALIGNMENT, 4)
    gl.glPixelStorei(gl.UNPACK_ALIGNMENT, 4)
    gl.glActiveTexture(gl.TEXTURE0)


def set_pack(alignment: int = 1) -> None:
    """The pack store GL's defaults but ``alignment``, and no pixel pack buffer: what a
    ``glReadPixels`` into a tightly packed array of the image's size needs (the calls made
    once per alignment and replayed: :func:`passes.gl.replayable`)."""
    calls = _PACKS.get(alignment)
    if calls is None:
        calls = _PACKS[alignment] = tuple(gl.replayable(fn, args) for fn, args in (
            *((gl.glPixelStorei, (pack, alignment if name == "alignment" else default))
              for (name, pack, _, default) in _STORE),
            (gl.glBindBuffer, (gl.PIXEL_PACK_BUFFER, 0))))
    for fn, args in calls:
        fn(*args)


_PACKS: dict = {}  # alignment -> set_pack's GL calls

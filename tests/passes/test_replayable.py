"""gl.replayable: a call replayed without ctypes' argument conversion sets what the declared
call sets (ints, floats and doubles), read back from the driver."""
from __future__ import annotations

from planefx.passes import gl
from planefx.passes.glstate import BASELINE
from planefx.passes.target import FrameTarget
from planefx.passes.tracker import StateTracker


def _replay(fn, *args):
    raw, ready = gl.replayable(fn, args)
    raw(*ready)


def test_replayed_calls_set_what_the_declared_calls_set(gl_ctx):
    target = FrameTarget(gl_ctx, (8, 8))  # with stencil bits: the reference is not clamped
    target.bind()
    try:
        _replay(gl.glStencilFunc, gl.EQUAL, 0x80, 0xC8)
        assert (gl.get_int(gl.STENCIL_FUNC), gl.get_int(gl.STENCIL_REF),
                gl.get_int(gl.STENCIL_VALUE_MASK) & 0xFF) == (gl.EQUAL, 0x80, 0xC8)
        _replay(gl.glPolygonOffset, -2.0, -3.5)  # GLfloat
        assert (gl.get_float(gl.POLYGON_OFFSET_FACTOR),
                gl.get_float(gl.POLYGON_OFFSET_UNITS)) == (-2.0, -3.5)
        _replay(gl.glDepthRange, 0.25, 0.75)  # GLdouble
        assert gl.get_floats(gl.DEPTH_RANGE, 2) == (0.25, 0.75)
        _replay(gl.glColorMask, True, False, True, False)  # GLboolean
        assert gl.get_bools(gl.COLOR_WRITEMASK, 4) == (True, False, True, False)
        _replay(gl.glScissor, 1, 2, 3, 4)
        assert tuple(gl.get_int(gl.SCISSOR_BOX, 4)) == (1, 2, 3, 4)
    finally:
        StateTracker().force(BASELINE)
        target.release()

"""Full-screen passes: a fragment stage run once for every pixel of the view.

:class:`FullScreen` compiles a fragment stage (a ``.glsl`` file of one stage, no
``VERTEX_SHADER`` / ``FRAGMENT_SHADER`` sections) with planefx's vertex stage: one triangle
from ``gl_VertexID`` (no vertex data) that covers the viewport, on the far plane (window
depth 1, where nothing was drawn). It hands the fragment stage ``in vec2 v_uv``: (0, 0) at the
bottom-left corner of the view, (1, 1) at the top-right, ``(i + ½) / w`` at pixel centres
(declare it to use it); ``gl_FragCoord.xy`` is the pixel (from the bottom left, centres at
``.5``). :meth:`FullScreen.draw` draws in the current GL state, so a pass calls
``rc.apply(state, view)`` first: the view's stencil region and scissor confine the triangle
as any draw; its clip distances are 1 (a mirrored view's clip plane keeps it whole). The
usual state is :data:`FULLSCREEN_STATE`.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

from . import gl
from .glsl import GlslSource, compile_program
from .glstate import GLState

if TYPE_CHECKING:
    import moderngl

__all__ = ["FullScreen", "FULLSCREEN_STATE", "VERTEX_STAGE"]

#: depth test and writes off: the triangle covers every pixel, whatever was drawn there
FULLSCREEN_STATE = GLState(depth_test=False, depth_write=False)

VERTEX_STAGE = GlslSource("""#version 330 core
// planefx's full-screen triangle (passes/fullscreen.py): vertices (-1, -1), (3, -1), (-1, 3).
out vec2 v_uv;
out float gl_ClipDistance[3];
void main() {
    vec2 p = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1) - 1.0);
    v_uv = p * 0.5 + 0.5;
    gl_Position = vec4(p, 1.0, 1.0);
    for (int i = 0; i < 3; ++i) gl_ClipDistance[i] = 1.0;
}
""", name="planefx full-screen vertex stage")


class FullScreen:
    """A fragment stage (``source``, GLSL text: a :class:`~passes.glsl.GlslSource` names
    its file in compile errors) drawn over the whole view. ``fs["u_name"]`` is the program's
    uniform, as for a moderngl program; :meth:`release` frees it."""

    def __init__(self, ctx: "moderngl.Context", source: str):
        self.program = compile_program(ctx, VERTEX_STAGE, source)
        self._vao = ctx.vertex_array(self.program, [])

    def __getitem__(self, name: str):
        return self.program[name]

    def __contains__(self, name: str) -> bool:
        return name in self.program

    def draw(self) -> None:
        """One triangle covering the viewport, in the current GL state."""
        self._vao.render(gl.TRIANGLES, vertices=3)

    def release(self) -> None:
        self._vao.release()
        self.program.release()

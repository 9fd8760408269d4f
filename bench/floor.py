"""The physical limit a frame is measured against: the *floor*, a bare moderngl draw of the
same objects, what a new user would write for them: clear, one Lambert draw per object
(per-pixel diffuse from the first light plus ambient, a depth test), then ``fbo.read()``
(RGB bytes). No shadows, reflections or transparency: its error against the reference shows
what the effects are worth, its time what they cost. ``planefx bench`` gives every project a
row for it (:data:`FLOOR`), and ``benchmarks/bench_floor.py`` measures the standard scene's
chain against it.
"""
from __future__ import annotations

import moderngl
import numpy as np

from planefx.passes import math3d

from .setting import Setting

__all__ = ["Floor", "FloorCase", "FLOOR"]

_LAMBERT = """#if defined VERTEX_SHADER
uniform mat4 u_clip_from_local;
uniform mat4 u_world_from_local;
uniform mat3 u_normal_world;
in vec3 in_position;
in vec3 in_normal;
out vec3 v_pos;
out vec3 v_normal;
void main() {
    v_pos = (u_world_from_local * vec4(in_position, 1.0)).xyz;
    v_normal = u_normal_world * in_normal;
    gl_Position = u_clip_from_local * vec4(in_position, 1.0);
}
#else
uniform vec4 u_light;   // homogeneous: w = 0 a direction towards the light
uniform vec3 u_color;
uniform float u_ambient;
in vec3 v_pos;
in vec3 v_normal;
out vec4 f_color;
void main() {
    vec3 n = normalize(v_normal);
    vec3 l = u_light.w == 0.0 ? normalize(u_light.xyz) : normalize(u_light.xyz - v_pos);
    f_color = vec4(clamp(u_color * (u_ambient + max(0.0, dot(n, l))), 0.0, 1.0), 1.0);
}
#endif
"""


class Floor:
    """The bare moderngl frame of ``frame``'s objects at its camera size."""

    def __init__(self, ctx, frame):
        self.ctx = ctx
        # moderngl's current framebuffer, given back by release(): its record (None on a
        # standalone context) and the framebuffer to bind for it
        self._found = (ctx.fbo, ctx.fbo or ctx.detect_framebuffer(0))
        self.prog = ctx.program(
            vertex_shader="#version 330 core\n#define VERTEX_SHADER\n" + _LAMBERT,
            fragment_shader="#version 330 core\n" + _LAMBERT)
        cam = frame.camera
        clip_from_world = cam.clip_from_view @ cam.view_from_world
        self.draws = []
        for it in frame.items:
            data = np.hstack([it.mesh.positions, it.mesh.normals]).astype(np.float32)
            vbo = ctx.buffer(data.tobytes())
            vao = ctx.vertex_array(self.prog, [(vbo, "3f 3f", "in_position", "in_normal")])
            m = it.world_from_local
            self.draws.append((vbo, vao, math3d.gl_bytes(clip_from_world @ m), math3d.gl_bytes(m),
                               math3d.gl_bytes(math3d.normal_matrix(m)),
                               tuple(float(c) for c in it.color)))
        light = frame.lights[0].position if frame.lights else (0.0, 1.0, 0.0, 0.0)
        self.prog["u_light"].value = tuple(float(c) for c in light)
        self.prog["u_ambient"].value = float(frame.ambient)
        self.size_px = tuple(cam.size_px)
        self.color = ctx.renderbuffer(self.size_px, 4)
        self.depth = ctx.depth_renderbuffer(self.size_px)
        self.fbo = ctx.framebuffer([self.color], self.depth)
        self.background = tuple(float(c) for c in frame.background)

    def render(self) -> bytes:
        ctx, prog = self.ctx, self.prog
        self.fbo.use()
        ctx.enable_only(ctx.DEPTH_TEST)  # as the chain's baseline has it: it is left so
        self.fbo.clear(*self.background, 1.0, depth=1.0)
        for _, vao, mvp, model, normal, color in self.draws:
            prog["u_clip_from_local"].write(mvp)
            prog["u_world_from_local"].write(model)
            prog["u_normal_world"].write(normal)
            prog["u_color"].value = color
            vao.render()
        return self.fbo.read()

    def image(self) -> np.ndarray:
        """The frame as (H, W, 3) uint8, top row first."""
        w, h = self.size_px
        return np.frombuffer(self.render(), np.uint8).reshape(h, w, 3)[::-1].copy()

    def release(self) -> None:
        """Free the floor's objects, leaving moderngl's current framebuffer as the floor found
        it: moderngl binds its current framebuffer again after each framebuffer it makes,
        clears or reads, so this floor's (current since :meth:`render`), once deleted, would
        make those calls fail with GL_INVALID_OPERATION, or bind whichever framebuffer takes
        its name next."""
        if self.ctx.fbo is self.fbo:
            record, fbo = self._found
            if isinstance(fbo.mglo, moderngl.InvalidObject):  # released since: the default one
                record = fbo = self.ctx.detect_framebuffer(0)
            fbo.use()
            self.ctx.fbo = record
        for vbo, vao, *_ in self.draws:
            vao.release()
            vbo.release()
        for o in (self.fbo, self.color, self.depth, self.prog):
            o.release()


class FloorCase:
    """The floor as a bench case (:mod:`.cases`): ``run()`` one frame, ``image(size)``."""

    samples_gl = 0
    passes = "bare moderngl draw"
    notes = "the physical limit: one Lambert draw per object and a readback, no effects"

    def __init__(self, ctx, frame, setting=None):
        self.ctx, self.frame = ctx, frame
        self.floor = Floor(ctx, frame)
        self.size_px = self.floor.size_px

    def run(self):
        self.floor.render()

    def image(self, size_px):
        f = Floor(self.ctx, self.frame.with_size(size_px))
        try:
            return f.image()
        finally:
            f.release()

    def release(self) -> None:
        self.floor.release()


#: every project's floor row
FLOOR = Setting("floor", "floor (bare draw)", case=FloorCase)

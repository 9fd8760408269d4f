"""Depth precision, measured: the smallest gap between two parallel surfaces the depth test
still orders correctly, for the standard OpenGL depth mapping (what planefx uses) with a
24-bit and a 32-bit float depth buffer, and for reversed Z (near -> 1, far -> 0 with
glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE), depth test GREATER, cleared to 0).

A plate (yellow) lies ``gap`` above a floor (blue), both facing a camera ``distance`` away
along the diagonal; a pixel of the plate that shows the floor's colour is a depth-test
failure. Prints, per near plane and depth mode, the smallest gap that (with every larger one) has no
failure, a tie counting as one, and the
prediction z²/(near·2²⁴) of the standard mapping. A script, not a test:

    PYTHONPATH=. .venv/bin/python benchmarks/depth_precision.py
"""
from __future__ import annotations

import math

import moderngl
import numpy as np

from planefx.passes import gl, math3d
from planefx.passes.target import FrameTarget, create_context

GAPS = (1e-1, 3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6)
NEARS = (1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6)
SIZE = (96, 72)
DISTANCE = 10.0
gl._fn("glClipControl", gl.GLenum, gl.GLenum)  # declared here, bound on first use
LOWER_LEFT, NEGATIVE_ONE_TO_ONE, ZERO_TO_ONE = 0x8CA1, 0x935E, 0x935F

VS = """#version 330 core
uniform mat4 u_clip_from_local;
in vec3 in_position;
void main() { gl_Position = u_clip_from_local * vec4(in_position, 1.0); }"""
FS = """#version 330 core
uniform vec3 u_color;
out vec4 f_color;
void main() { f_color = vec4(u_color, 1.0); }"""


def reversed_infinite(fov_y_rad, aspect, near):
    """clip_from_view with depth near -> 1, infinitely far -> 0 (for GL_ZERO_TO_ONE)."""
    f = 1.0 / math.tan(fov_y_rad / 2)
    m = np.zeros((4, 4))
    m[0, 0], m[1, 1], m[2, 3], m[3, 2] = f / aspect, f, near, -1.0
    return m


def _draw(prog, vao, target, near, gap, mode, layers) -> np.ndarray:
    d = DISTANCE / math.sqrt(2)
    view = math3d.look_at([0, d, d], [0, 0, 0], [0, 1, 0])
    fov, aspect = math.radians(30), SIZE[0] / SIZE[1]
    rev = mode == "reversed32f"
    proj = (reversed_infinite(fov, aspect, near) if rev
            else math3d.perspective(fov, aspect, near, 1000.0))
    target.bind()
    gl.glClipControl(LOWER_LEFT, ZERO_TO_ONE if rev else NEGATIVE_ONE_TO_ONE)
    gl.glClearColor(0, 0, 0, 1)
    gl.glClearDepth(0.0 if rev else 1.0)
    gl.glClear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT)
    gl.glEnable(gl.DEPTH_TEST)
    gl.glDepthFunc(gl.GREATER if rev else gl.LESS)
    for y, scale, color in layers:
        model = math3d.translation([0, y, 0]) @ math3d.scaling([scale, 1, scale])
        prog["u_clip_from_local"].write(math3d.gl_bytes(proj @ view @ model))
        prog["u_color"].value = color
        vao.render(moderngl.TRIANGLES)
    img = target.read().copy()
    gl.glClipControl(LOWER_LEFT, NEGATIVE_ONE_TO_ONE)
    gl.glDepthFunc(gl.LESS)
    gl.glClearDepth(1.0)
    return img


def failures(prog, vao, target, near, gap, mode) -> float:
    """Fraction of the plate's pixels where it does not pass the depth test over the floor
    below it (the floor is drawn first, so a tie counts as a failure too)."""
    plate = (gap, 1.0, (1, 1, 0))
    alone = _draw(prog, vao, target, near, gap, mode, [plate])[..., 0] > 0
    both = _draw(prog, vao, target, near, gap, mode, [(0.0, 2.0, (0, 0, 1)), plate])
    return float((both[alone][:, 2] > 0).mean())


def main() -> None:
    ctx = create_context()
    prog = ctx.program(vertex_shader=VS, fragment_shader=FS)
    quad = np.array([[-1, 0, 1], [1, 0, 1], [1, 0, -1], [-1, 0, 1], [1, 0, -1], [-1, 0, -1]],
                    dtype="f4")
    vbo = ctx.buffer(quad.tobytes())
    vao = ctx.vertex_array(prog, [(vbo, "3f", "in_position")])
    targets = {"depth24": FrameTarget(ctx, SIZE, depth="depth24"),
               "depth32f": FrameTarget(ctx, SIZE, depth="depth32f"),
               "reversed32f": FrameTarget(ctx, SIZE, depth="depth32f")}
    print(f"smallest gap ordered correctly at distance {DISTANCE:g} (far 1000; reversed: far at infinity)")
    print("| near | depth24 | depth32f | reversed Z + depth32f | z^2/(near 2^24) |")
    print("|---|---|---|---|---|")
    for near in NEARS:
        cells = []
        for mode, target in targets.items():
            smallest = None  # the smallest gap that passes, with every larger one
            for g in GAPS:
                if failures(prog, vao, target, near, g, mode) > 0.0:
                    break
                smallest = g
            cells.append(f"{smallest:g}" if smallest else f"> {GAPS[0]:g}")
        print(f"| {near:g} | " + " | ".join(cells) + f" | {DISTANCE ** 2 / (near * 2 ** 24):.2g} |")
    for t in targets.values():
        t.release()
    vao.release()
    vbo.release()
    prog.release()
    ctx.release()


if __name__ == "__main__":
    main()

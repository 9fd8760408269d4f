"""Scaling: frame time for 1, 16, 64 and 256 objects and for one ~1.3M-triangle mesh, every
effect on, against a floor measured in the same run.

The scene: a floor that is both a mirror (alpha 0.5) and the shadow receiver, one point light,
one transparent cylinder, and N opaque objects (small spheres and boxes on a grid) casting
shadows; the last case replaces the N objects by one icosphere of subdivision 8 (1,310,720
triangles, beyond the `sphere` primitive's limit of 7, so it goes through a PLY mesh file). The floor is one bare draw of the same triangles plus readback: a minimal moderngl
program (position only, one matrix, flat colour) drawing every triangle of the frame once into
a target of the same size (colour + depth24/stencil8), then reading it back. Both are timed as
glFinish-bounded wall time around render + readback, interleaved frame by frame, medians over
``--frames`` frames after warm-up. A second reference, the "lit floor", draws the same triangles
once with the scene painter's SPEC shading: on llvmpipe per-pixel shading, not per-object
work, is what separates the frame from the bare floor. Prints a Markdown table, and with ``--profile`` the Python
functions taking the most time in the 256-object frame. A script, not a test:

    PYTHONPATH=. .venv/bin/python benchmarks/bench_scaling.py [--size WxH] [--frames N]
"""
from __future__ import annotations

import argparse
import cProfile
import io
import math
import pstats
import statistics
import sys
import tempfile
import time
from pathlib import Path

import moderngl
import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from planefx.passes import gl, math3d  # noqa: E402
from planefx.passes.base import View  # noqa: E402
from planefx.passes.frame import DrawItem, Mesh  # noqa: E402
from planefx.passes.glstate import BASELINE  # noqa: E402
from planefx.passes.tracker import StateTracker  # noqa: E402
from planefx.passes.lit import ScenePainter  # noqa: E402
from planefx.passes.renderer import Renderer  # noqa: E402
from planefx.passes.target import FrameTarget, create_context  # noqa: E402
from tests.stress.scenes import frame_of  # noqa: E402

COUNTS = (1, 16, 64, 256)
BIG_SUBDIVISIONS = 8
AIM = 3.0

_FLOOR_VS = """#version 330 core
uniform mat4 u_clip_from_world;
in vec3 in_position;
void main() { gl_Position = u_clip_from_world * vec4(in_position, 1.0); }"""
_FLOOR_FS = """#version 330 core
out vec4 f_color;
void main() { f_color = vec4(0.8, 0.8, 0.8, 1.0); }"""


def big_mesh_file(directory: Path) -> Path:
    """An icosphere of subdivision :data:`BIG_SUBDIVISIONS` (radius 1.5) as a PLY file."""
    import trimesh
    path = directory / f"icosphere{BIG_SUBDIVISIONS}.ply"
    if not path.exists():
        trimesh.creation.icosphere(subdivisions=BIG_SUBDIVISIONS, radius=1.5).export(path)
    return path


def scene(n: int | None, size, big: Path | None = None) -> dict:
    """The project dict: ``n`` small objects on a grid, or (None) the mesh file ``big``."""
    objects = [
        {"name": "floor", "mesh": {"primitive": "plane", "size": [40, 40]},
         "material": {"color": [0.7, 0.7, 0.75], "alpha": 0.5},
         "mirror": True, "shadow_receiver": True},
        {"name": "glass", "mesh": {"primitive": "cylinder", "radius": 0.6, "height": 2.0,
                                   "sections": 32},
         "transform": {"translation": [0.0, 1.0, 3.0]},
         "material": {"color": [0.2, 0.4, 1.0], "alpha": 0.4}},
    ]
    if n is None:
        objects.append({"name": "big", "mesh": {"file": str(big)},
                        "transform": {"translation": [0.0, 1.6, -1.0]},
                        "material": {"color": [0.85, 0.5, 0.3]}})
    else:
        side = math.ceil(math.sqrt(n))
        pitch = 12.0 / side
        for i in range(n):
            x = (i % side - (side - 1) / 2) * pitch
            z = (i // side - (side - 1) / 2) * pitch - 2.0
            r = 0.3 * pitch
            mesh = ({"primitive": "sphere", "radius": r, "subdivisions": 2} if i % 2 else
                    {"primitive": "box", "extents": [1.4 * r, 1.4 * r, 1.4 * r]})
            objects.append({"name": f"o{i}", "mesh": mesh,
                            "transform": {"translation": [x, r, z], "rotation_deg": [0, 17 * i, 0]},
                            "material": {"color": [0.3 + 0.6 * (i % 3) / 2, 0.5, 0.8 - 0.2 * (i % 4)]}})
    return {"format": "planefx-project", "version": 1,
            "camera": {"eye": [0, 9, 16], "target": [0, 0.5, -1], "fov_y": 45, "near": 0.1,
                       "far": 100, "size": list(size)},
            "background": [0.1, 0.1, 0.12], "ambient": 0.2,
            "lights": [{"name": "key", "position": [4, 12, 6, 1], "intensity": 0.9}],
            "objects": objects}


class Floor:
    """One bare draw of every triangle of ``frame`` (world space, one buffer) plus readback;
    :meth:`lit_ms` does the same with the scene painter's SPEC shading (one draw, the frame's
    lights), to separate the per-pixel cost of shading from the rest."""

    def __init__(self, ctx, frame):
        pos = np.concatenate([it.world_positions for it in frame.items])
        nrm = np.concatenate([it.world_normals for it in frame.items])
        self.triangles = len(pos) // 3
        self.prog = ctx.program(vertex_shader=_FLOOR_VS, fragment_shader=_FLOOR_FS)
        self.vbo = ctx.buffer(pos.astype(np.float32).tobytes())
        self.vao = ctx.vertex_array(self.prog, [(self.vbo, "3f", "in_position")])
        cam = frame.camera
        self.prog["u_clip_from_world"].write(math3d.gl_bytes(cam.clip_from_view @ cam.view_from_world))
        self.target = FrameTarget(ctx, cam.size_px)
        self.frame = frame
        self.painter = ScenePainter(ctx)
        self.item = DrawItem("all", Mesh("bench:all", pos, nrm), np.eye(4), np.full(3, 0.8))
        self.view = View.of_frame(frame)
        self.tracker = StateTracker()

    def _timed(self, draw) -> float:
        t0 = time.perf_counter()
        self.tracker.force(BASELINE)
        self.target.bind()
        self.target.clear((0.1, 0.1, 0.12))
        draw()
        self.target.read()
        gl.glFinish()
        return (time.perf_counter() - t0) * 1e3

    def frame_ms(self) -> float:
        return self._timed(lambda: self.vao.render(moderngl.TRIANGLES))

    def lit_ms(self) -> float:
        def draw():
            self.painter.set_lights(self.frame, self.view)
            self.painter.draw(self.item, self.view)
        return self._timed(draw)

    def release(self):
        for o in (self.vao, self.vbo, self.prog):
            o.release()
        self.painter.release()
        self.target.release()


def measure(ctx, n, size, frames: int, warmup: int = 5, profile: bool = False, big=None):
    frame = frame_of(scene(n, size, big))
    r = Renderer(ctx=ctx)
    floor = Floor(ctx, frame)
    prof_text = None
    try:
        for _ in range(warmup):
            r.render(frame)
            floor.frame_ms()
            floor.lit_ms()
        full, bare, lit, per_pass = [], [], [], []
        for _ in range(frames):
            _, st = r.render(frame)
            full.append(st.frame_ms)
            per_pass.append({p.name: p.ms for p in st.passes})
            bare.append(floor.frame_ms())
            lit.append(floor.lit_ms())
        if profile:
            pr = cProfile.Profile()
            pr.enable()
            for _ in range(3):
                r.render(frame)
            pr.disable()
            buf = io.StringIO()
            pstats.Stats(pr, stream=buf).sort_stats("tottime").print_stats(12)
            prof_text = buf.getvalue()
        passes = {k: statistics.median(p[k] for p in per_pass) for k in per_pass[0]}
        notes = [f"{p.name}: {p.reason}" for p in st.passes if p.reason]
        ratios = sorted(a / b for a, b in zip(full, bare))
        lit_ratios = sorted(a / b for a, b in zip(full, lit))
        return {"objects": len(frame.items), "label": "1 mesh, 1.3M tris" if n is None else f"{n}",
                "triangles": floor.triangles, "frame_ms": statistics.median(full),
                "floor_ms": statistics.median(bare), "ratio": statistics.median(ratios),
                "lit_floor_ms": statistics.median(lit), "lit_ratio": statistics.median(lit_ratios),
                "passes": passes, "notes": notes, "profile": prof_text}
    finally:
        floor.release()
        r.release()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", default="1280x720")
    ap.add_argument("--frames", type=int, default=9)
    ap.add_argument("--profile", action="store_true", help="cProfile the largest-count frame")
    ap.add_argument("--counts", type=int, nargs="+", default=list(COUNTS))
    args = ap.parse_args(argv)
    size = tuple(int(v) for v in args.size.split("x"))
    ctx = create_context()
    rows = []
    tmp = tempfile.TemporaryDirectory()
    big = big_mesh_file(Path(tmp.name))
    try:
        for n in (*args.counts, None):
            row = measure(ctx, n, size, args.frames, profile=args.profile and n == args.counts[-1],
                          big=big)
            rows.append(row)
            print(f"  measured {row['label']}: {row['frame_ms']:.1f} ms, floor "
                  f"{row['floor_ms']:.1f} ms", file=sys.stderr)
    finally:
        ctx.release()
        tmp.cleanup()
    print(f"every effect on, {size[0]}x{size[1]}, medians of {args.frames} interleaved frames")
    print("| objects (N + floor + glass) | triangles | frame ms | floor ms | ratio | "
          "lit floor ms | ratio to lit | opaque | reflection | shadow | transparent |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        p = r["passes"]
        print(f"| {r['label']} ({r['objects']}) | {r['triangles']:,} | {r['frame_ms']:.1f} | "
              f"{r['floor_ms']:.1f} | {r['ratio']:.2f} | {r['lit_floor_ms']:.1f} | "
              f"{r['lit_ratio']:.2f} | {p['opaque']:.1f} | "
              f"{p['reflection']:.1f} | {p['shadow']:.1f} | {p['transparent']:.1f} |")
    worst = max(r["ratio"] for r in rows)
    print(f"worst ratio {worst:.2f} (aim <= {AIM})")
    for r in rows:
        if r["notes"]:
            print(f"notes ({r['label']}): " + " | ".join(r["notes"])[:400])
        if r["profile"]:
            print(r["profile"])
    return 0


if __name__ == "__main__":
    sys.exit(main())

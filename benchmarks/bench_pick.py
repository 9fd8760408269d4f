"""Picking, measured (a script, not a test): what a click in the viewport costs at 960x540,
by a ray cast through the reference renderer's triangle structure (what the editor does,
:func:`editor.actions.pick`) against an ID render (every object drawn in a flat colour that
encodes its index through the same ``ScenePainter`` the chain draws with, then one pixel read
back), in one process, in rotated blocks of picks at the same random pixels.

Variants:

- ``ray``: the editor's pick of the first click after an edit: the frame built from the
  project, the triangle structure built, the ray cast (mirror bounces included);
- ``ray_again``: a click while nothing changed (the editor keeps the structure);
- ``ray_cast_only``: the one primary ray's cast alone;
- ``id_full``: the ID render of the whole 960x540 frame, glFinish, one pixel read;
- ``id_scissor``: the same draws scissored to the one pixel under the cursor.

Both ways pick the same object on every pixel where the ID render can tell (it sees no
reflections: on a mirror it picks the mirror); the script counts the agreements.

    PYTHONPATH=. .venv/bin/python benchmarks/bench_pick.py [--picks 60] [--block 5]
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from planefx.editor import actions  # noqa: E402
pick_module = sys.modules["planefx.editor.actions.pick"]  # (the name is also the function)
from planefx.editor.project import load_project  # noqa: E402
from planefx.passes import gl  # noqa: E402
from planefx.passes.base import View  # noqa: E402
from planefx.passes.glstate import BASELINE, GLState  # noqa: E402
from planefx.passes.tracker import StateTracker  # noqa: E402
from planefx.passes.lit import ScenePainter  # noqa: E402
from planefx.passes.target import FrameTarget, create_context  # noqa: E402
from planefx.reference.accel import Geometry  # noqa: E402

SIZE = (960, 540)


class IdPicker:
    """An ID render on its own EGL context: item k drawn in flat colour (k + 1) / 255."""

    def __init__(self, frame):
        self.ctx = create_context()
        self.target = FrameTarget(self.ctx, SIZE)
        self.painter = ScenePainter(self.ctx)
        self.tracker = StateTracker()
        self.frame, self.view = frame, View.of_frame(frame)

    def pick(self, pos_px, *, scissor: bool) -> str | None:
        x, y = int(pos_px[0]), SIZE[1] - 1 - int(pos_px[1])  # GL rows start at the bottom
        self.tracker.force(BASELINE)
        self.target.bind()
        self.target.clear((0.0, 0.0, 0.0))
        self.tracker.apply(GLState(scissor=(x, y, 1, 1)) if scissor else BASELINE)
        for k, it in enumerate(self.frame.items):
            self.painter.draw(it, self.view, flat=((k + 1) / 255.0, 0.0, 0.0, 1.0))
        self.tracker.apply(BASELINE)
        gl.glFinish()
        px = np.frombuffer(self.target._fbo.read(viewport=(x, y, 1, 1), components=4),
                           dtype=np.uint8)
        k = int(px[0]) - 1
        return self.frame.items[k].name if k >= 0 else None

    def release(self) -> None:
        self.painter.release()
        self.target.release()
        self.ctx.release()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--project", default=str(ROOT / "projects" / "showcase.json"))
    ap.add_argument("--picks", type=int, default=60)
    ap.add_argument("--block", type=int, default=5, help="picks per variant per turn")
    args = ap.parse_args(argv)
    project = load_project(Path(args.project))
    frame = actions.render_frame(project, SIZE)
    geom = Geometry(frame.items, frame.scene_size)
    idp = IdPicker(frame)
    rng = np.random.default_rng(1)
    pixels = [(float(rng.integers(0, SIZE[0])) + 0.5, float(rng.integers(0, SIZE[1])) + 0.5)
              for _ in range(args.picks)]

    def cast_only(pos):
        o, d = actions.pixel_ray(frame.camera, pos)
        _, tri, _, _ = geom.intersect(o[None], d[None], 0.0, np.inf, range(len(frame.items)))
        return tri

    def cold(pos):
        pick_module._built.clear()  # as after an edit
        return actions.pick(project, SIZE, pos)

    variants = {"ray": cold,
                "ray_again": lambda p: actions.pick(project, SIZE, p),
                "ray_cast_only": cast_only,
                "id_full": lambda p: idp.pick(p, scissor=False),
                "id_scissor": lambda p: idp.pick(p, scissor=True)}
    for f in variants.values():  # warm-up: compile, upload, caches
        f(pixels[0])
    times = {k: [] for k in variants}
    names = list(variants)
    load0 = os.getloadavg()
    for turn, b in enumerate(range(0, len(pixels), args.block)):
        block = pixels[b:b + args.block]
        order = names[turn % len(names):] + names[:turn % len(names)]  # rotated blocks
        for name in order:
            for p in block:
                t0 = time.perf_counter()
                variants[name](p)
                times[name].append((time.perf_counter() - t0) * 1e3)
    agree = total = 0
    for p in pixels:
        a, b = actions.pick(project, SIZE, p), idp.pick(p, scissor=True)
        if b != "mirror":
            total += 1
            agree += a == b
    idp.release()
    med = {k: statistics.median(v) for k, v in times.items()}
    print(f"picking at {SIZE[0]}x{SIZE[1]}, {len(pixels)} picks per variant, "
          f"{len(frame.items)} objects, {sum(it.mesh.triangle_count for it in frame.items)} "
          f"triangles; load average {load0[0]:.1f} (2 cores)")
    for k, v in med.items():
        q = statistics.quantiles(times[k], n=4)
        print(f"  {k:14s} median {v:7.2f} ms  (IQR {q[0]:.2f}-{q[2]:.2f})  "
              f"ratio to ray {v / med['ray']:.2f}")
    print(f"  same object picked on {agree}/{total} pixels off the mirror")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""The frame against the physical limit: every effect on, as a ratio to a bare moderngl draw of
the same objects, measured in one process in rotated blocks of frames.

The standard scene: a 10 x 10 ground that is both a mirror (alpha 0.7) and a shadow receiver,
an opaque box and cylinder and a transparent sphere (alpha 0.4), one point light, 1280x720,
no MSAA. With N copies, the three objects are laid out on a ceil(sqrt N) grid over the ground,
each copy scaled by 1 / ceil(sqrt N) to fit its cell.

*Floor* (:class:`planefx.bench.floor.Floor`): what a new user would write with moderngl for
the same objects: clear, one Lambert draw per object (per-pixel diffuse from the one light
plus ambient, a depth test), then ``fbo.read()`` (RGB bytes). *Chain*: ``Renderer.render`` (every pass, readback and the copy of
the image). Each case runs for a block of ``frames`` frames, the cases one after the other,
and the order of the cases rotates from one round to the next; a case's time in a round is the
median of its block, its ratio the median over the rounds of chain / floor of the same round
(single alternating frames would distort the short 16x9 frame). The 16x9 row is the chain's
16x9 frame of the N = 1 scene over the 1280x720 floor of N = 1: nearly all of it is fixed CPU
cost. ``planefx bench`` has a floor row of its own for every project (``bench/floor.py``); as
a script this prints the table:

    PYTHONPATH=. .venv/bin/python benchmarks/bench_floor.py [--rounds 9] [--frames 5]
        [--against GIT_REV] [--moving]

The ratio is on the wall clock; "CPU ratio" is the same on the process's CPU clock (all
threads, llvmpipe's rasterizers too): on a busy machine a frame waiting for a core costs wall
time, not CPU time, so it moves less with other load (though the floor, rasterized on both
cores, weighs more on it than in wall time).

``--against REV`` also measures the chain of that revision of ``passes/`` (exported with
``git archive`` and imported as a package of its own, fed the same frames) in the same
rounds: the before/after table of one run.

``--moving``: the chain's camera eye moves a little every frame and never comes back (an
editor orbit: nothing a frame keeps for the next one is asked again), with an extra 480x270
row of N = 1 (over the 1280x720 floor of N = 1, like the 16x9 row) and a "16x9 API" row: the
public ``planefx.Renderer.render(project)`` with a new camera each call. The floor's camera
stays.
"""
from __future__ import annotations

import argparse
import copy
import importlib
import io
import math
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np


ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from planefx.editor.build import build_frame  # noqa: E402
from planefx.editor.project import parse_project  # noqa: E402
from planefx.bench.floor import Floor  # noqa: E402

COUNTS = (1, 16, 64)
SIZE = (1280, 720)
TINY = (16, 9)
MID = (480, 270)
#: --moving: how far the eye moves per frame (scene units; the scene is 10 across)
STEP = (1e-3, 5e-4, -7e-4)
#: the goals of issue 11: chain / floor at N = 1, 16, 64, and the 16x9 frame over the floor
GOALS = {1: 3.0, 16: 3.5, 64: 4.0, "16x9": 0.35}

def standard_scene(n: int = 1, size=SIZE) -> dict:
    """The project dict of the standard scene with ``n`` copies of the three objects."""
    side = math.ceil(math.sqrt(n))
    s = 1.0 / side
    cell = 10.0 / side
    objects = [{"name": "ground", "mesh": {"primitive": "plane", "size": [10, 10]},
                "material": {"color": [0.75, 0.75, 0.8], "alpha": 0.7},
                "mirror": True, "shadow_receiver": True}]
    for i in range(n):
        cx = (i % side - (side - 1) / 2) * cell
        cz = (i // side - (side - 1) / 2) * cell

        def at(x, y, z):
            return [cx + s * x, s * y, cz + s * z]

        objects += [
            {"name": f"box{i}", "mesh": {"primitive": "box", "extents": [1, 1, 1]},
             "transform": {"translation": at(-2.0, 0.5, 0.5), "rotation_deg": [0, 30, 0],
                           "scale": [s, s, s]},
             "material": {"color": [0.85, 0.45, 0.2]}},
            {"name": f"cylinder{i}", "mesh": {"primitive": "cylinder", "radius": 0.5,
                                              "height": 2.0},
             "transform": {"translation": at(0.0, 1.0, -1.0), "scale": [s, s, s]},
             "material": {"color": [0.3, 0.75, 0.35]}},
            {"name": f"sphere{i}", "mesh": {"primitive": "sphere", "radius": 0.6},
             "transform": {"translation": at(1.8, 0.6, 1.2), "scale": [s, s, s]},
             "material": {"color": [0.2, 0.4, 1.0], "alpha": 0.4}},
        ]
    return {"format": "planefx-project", "version": 1,
            "camera": {"eye": [6.5, 4.2, 8.0], "target": [0, 0.8, -0.5], "fov_y": 45,
                       "near": 0.1, "far": 100, "size": list(size)},
            "background": [0.1, 0.1, 0.12], "ambient": 0.2,
            "lights": [{"name": "key", "position": [4, 8, 3, 1], "intensity": 0.9}],
            "objects": objects}


def standard_frame(n: int = 1, size=SIZE):
    return build_frame(parse_project(standard_scene(n, size), "standard.json", ROOT), size=size)


def moving(frame):
    """A function returning ``frame`` with the camera eye moved one :data:`STEP` further
    each call (never the same camera twice)."""
    k = 0

    def next_frame():
        nonlocal k
        k += 1
        eye = frame.camera.eye + k * np.asarray(STEP)
        return replace(frame, camera=replace(frame.camera, eye=eye))
    return next_frame


def moving_project(n: int = 1, size=TINY):
    """A function returning the :class:`~editor.scene.Project` of the standard scene with the
    camera eye moved one :data:`STEP` further each call (:func:`moving` for the public API)."""
    project = parse_project(standard_scene(n, size), "standard.json", ROOT)
    k = 0

    def next_project():
        nonlocal k
        k += 1
        cam = project.camera
        eye = tuple(float(e + k * s) for e, s in zip(cam.eye, STEP))
        return replace(project, camera=replace(cam, eye=eye))
    return next_project


def renderer_of_revision(rev: str, directory: Path):
    """The ``Renderer`` class of ``passes/`` at git revision ``rev`` of this repository,
    exported into ``directory`` and imported as package ``planefx_rev_<rev>`` (its modules
    import each other relatively, so it does not touch the current ``planefx.passes``)."""
    name = "planefx_rev_" + "".join(c if c.isalnum() else "_" for c in rev)
    data = subprocess.run(["git", "-C", str(ROOT), "archive", rev, "passes"], check=True,
                          capture_output=True).stdout
    with tarfile.open(fileobj=io.BytesIO(data)) as tar:
        tar.extractall(directory / name)
    (directory / name / "__init__.py").write_text("")
    if str(directory) not in sys.path:
        sys.path.insert(0, str(directory))
    renderer = importlib.import_module(f"{name}.passes.renderer").Renderer
    if "auto" in importlib.import_module(f"{name}.passes.builtin_settings").SORT_MODES:
        return renderer
    return type("Renderer", (renderer,), {"render": lambda self, frame, **kw: renderer.render(
        self, before_auto(frame), **kw), "__module__": renderer.__module__})


_BEFORE_AUTO: dict[int, tuple] = {}  # id(frame.passes) -> (those passes, their copy)


def before_auto(frame):
    """``frame`` as a revision without transparency's ``sort`` "auto" reads it: "sorted",
    what "auto" means in the seed model (the model revisions are compared in). The copy of
    the frame's settings is kept per settings object, so a moving camera costs no copy."""
    if frame.passes.transparent.sort != "auto":
        return frame
    hit = _BEFORE_AUTO.get(id(frame.passes))
    if hit is None or hit[0] is not frame.passes:
        passes = copy.deepcopy(frame.passes)
        passes.transparent.sort = "sorted"
        hit = _BEFORE_AUTO[id(frame.passes)] = (frame.passes, passes)
    return replace(frame, passes=hit[1])


def _block_ms(fn, frames: int) -> tuple[float, float]:
    """The median wall and process-CPU (all threads: llvmpipe's too) ms of ``frames`` calls."""
    wall, cpu = [], []
    for _ in range(frames):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall.append((time.perf_counter() - t0) * 1e3)
        cpu.append((time.process_time() - c0) * 1e3)
    return statistics.median(wall), statistics.median(cpu)


def measure(ctx=None, *, counts=COUNTS, rounds: int = 9, frames: int = 5, warmup: int = 12,
            renderer_factory=None, chains=None, move: bool = False) -> list[dict]:
    """Rows ``{"case", "chain", "objects", "triangles", "frame_ms", "floor_ms", "ratio",
    "ratio_iqr", "cpu_ratio", "goal"}``: one per N of ``counts`` and one "16x9" row (the chain's 16x9 frame
    of N = 1 over the 1280x720 floor of N = 1), per chain. ``ctx`` is a moderngl context
    (None: a headless one, released after); ``renderer_factory(ctx)`` makes the chain's
    Renderer (default: every built-in pass, no MSAA); ``chains`` = ``[(label, factory)]``
    measures several chains in the same rounds (default: ``[("chain", renderer_factory)]``).
    ``move``: each chain renders a frame whose camera moved (:func:`moving`), and a 480x270
    row of N = 1 is added, and a "16x9 API" row: ``planefx.Renderer.render(project)`` of this
    checkout with a project whose camera moved (:func:`moving_project`), the way a script
    orbits through the public API (chain "API")."""
    from planefx.api import Renderer as ApiRenderer
    from planefx.passes.renderer import Renderer
    from planefx.passes.target import create_context
    own = ctx is None
    ctx = ctx or create_context()
    chains = chains or [("chain", renderer_factory or (lambda c: Renderer(ctx=c)))]
    labels = [label for label, _ in chains]
    cases, owned = [], []
    try:
        small = [("480x270", 1, MID)] if move else []
        sizes = [(n, n, SIZE) for n in counts] + (
            [*small, ("16x9", 1, TINY)] if 1 in counts else [])
        floors = {}
        for key, n, size in sizes:
            frame = standard_frame(n, size)
            if n not in floors:
                floors[n] = Floor(ctx, frame if size == SIZE else standard_frame(n))
                owned.append(floors[n])
            fns = {"floor": floors[n].render}
            for label, make in chains:
                r = make(ctx)
                owned.append(r)
                if move:
                    fns[label] = lambda r=r, nxt=moving(frame): r.render(nxt())
                else:
                    fns[label] = lambda r=r, f=frame: r.render(f)
            cases.append((key, frame, fns))
        if move and 1 in counts:
            api = ApiRenderer(ctx=ctx)
            owned.append(api)
            cases.append(("16x9 API", standard_frame(1, TINY), {
                "floor": floors[1].render,
                "API": lambda nxt=moving_project(1, TINY): api.render(nxt())}))
        runners = [(key, what, fn) for key, _, fns in cases for what, fn in fns.items()]
        for _, _, fn in runners:
            for _ in range(warmup):
                fn()
        times: dict = {(k, what): [] for k, what, _ in runners}
        for r in range(rounds):
            for i in range(len(runners)):
                key, what, fn = runners[(i + r) % len(runners)]
                times[(key, what)].append(_block_ms(fn, frames))
        rows = []
        for key, frame, fns in cases:
            for label in (label for label in labels + ["API"] if label in fns):
                chain, floor = times[(key, label)], times[(key, "floor")]
                ratios = sorted(c[0] / f[0] for c, f in zip(chain, floor))
                q = statistics.quantiles(ratios, n=4) if len(ratios) > 1 else [ratios[0]] * 3
                rows.append({"case": f"N={key}" if isinstance(key, int) else key, "chain": label,
                             "objects": len(frame.items),
                             "triangles": sum(it.mesh.triangle_count for it in frame.items),
                             "frame_ms": statistics.median(c[0] for c in chain),
                             "floor_ms": statistics.median(f[0] for f in floor),
                             "ratio": statistics.median(ratios), "ratio_iqr": q[2] - q[0],
                             "cpu_ratio": statistics.median(c[1] / f[1]
                                                            for c, f in zip(chain, floor)),
                             "goal": GOALS.get(key.split()[0] if isinstance(key, str)
                                               else key)})
        return rows
    finally:
        for o in owned:
            o.release()
        if own:
            ctx.release()


def table(rows: list[dict]) -> str:
    out = ["| case | chain | objects | triangles | chain ms | floor ms | ratio (IQR) | CPU ratio "
           "| goal | met |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        goal = r["goal"]
        met = "" if goal is None else ("yes" if r["ratio"] <= goal else "no")
        out.append(f"| {r['case']} | {r['chain']} | {r['objects']} | {r['triangles']:,} | "
                   f"{r['frame_ms']:.2f} | {r['floor_ms']:.2f} | "
                   f"{r['ratio']:.2f} ({r['ratio_iqr']:.2f}) | {r['cpu_ratio']:.2f} | "
                   f"{'' if goal is None else f'<= {goal}'} | {met} |")
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=9)
    ap.add_argument("--frames", type=int, default=5, help="frames per block")
    ap.add_argument("--counts", type=int, nargs="+", default=list(COUNTS))
    ap.add_argument("--against", metavar="GIT_REV",
                    help="also measure the chain of this revision (e.g. main), same rounds")
    ap.add_argument("--moving", action="store_true",
                    help="move the chain's camera every frame (and add a 480x270 row)")
    args = ap.parse_args(argv)
    from planefx.passes.renderer import Renderer
    chains = [("this", lambda c: Renderer(ctx=c))]
    tmp = tempfile.TemporaryDirectory()
    if args.against:
        old = renderer_of_revision(args.against, Path(tmp.name))
        chains.insert(0, (args.against, lambda c: old(ctx=c)))
    try:
        rows = measure(counts=tuple(args.counts), rounds=args.rounds, frames=args.frames,
                       chains=chains, move=args.moving)
    finally:
        tmp.cleanup()
    with open("/proc/loadavg") as f:
        load = f.read().split()[:3]
    print(f"standard scene at {SIZE[0]}x{SIZE[1]}, no MSAA; {args.rounds} rounds of blocks of "
          f"{args.frames} frames, rotated{'; camera moving' if args.moving else ''}; load average {' '.join(load)}")
    print(table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())

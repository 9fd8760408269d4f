"""What the defaults let a project cost: the whole ``planefx render`` command (interpreter
start included) timed and its peak RSS taken, for project shapes at the edge of the budgets
(docs/limits.md, "What the budgets cost"). Each shape is a generated project; the command
runs in a process of its own under ``/usr/bin/time -v`` (peak RSS from its report), one run
each (the machine is shared: the load average is printed, and the CPU time, user + system,
which a loaded machine stretches less than the wall time). A script, not a test:

    PYTHONPATH=. .venv/bin/python benchmarks/bench_budgets.py [--size WxH] [SHAPE ...]

``--list`` names the shapes; ``--keep DIR`` leaves the projects there. A shape over a budget is
reported as refused (exit 2) with its line.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PLANEFX = ROOT / ".venv" / "bin" / "planefx"
#: a command still running after this is stopped and reported as a timeout
TIMEOUT_S = 60


def grid(n: int, spacing: float = 0.15):
    """``n`` translations on a square grid in the XZ plane, centred."""
    side = max(1, int(n ** 0.5 + 0.999))
    for i in range(n):
        yield [(i % side - side / 2) * spacing, 0.1, (i // side - side / 2) * spacing]


def project(objects, *, lights=None, passes=None, size=(1280, 720), **top) -> dict:
    """A project looking down at the grid of ``objects``."""
    return {"format": "planefx-project", "version": 1,
            "camera": {"eye": [0, 8, 9], "target": [0, 0, 0], "size": list(size)},
            "lights": lights or [{"position": [2, 6, 3, 1]}],
            "objects": objects, "passes": passes or {}, **top}


def objs(n, mesh, **extra):
    """``n`` objects of ``mesh`` (a dict, or a function of the index) on the grid."""
    return [{"name": f"o{i}", "mesh": mesh(i) if callable(mesh) else mesh,
             "transform": {"translation": t}, **extra} for i, t in enumerate(grid(n))]


def floor(**extra):
    return {"name": "floor", "mesh": {"primitive": "plane", "size": [20, 20]}, **extra}


TORUS = {"primitive": "torus", "major_sections": 20, "minor_sections": 5,
         "major_radius": 0.05, "minor_radius": 0.02}


def torus(i):
    return {**TORUS, "major_radius": 0.05 + i * 1e-6}


def receivers(n):
    """``n`` small receivers that also cast (each receiver draws every caster)."""
    return objs(n, {"primitive": "plane", "size": [0.1, 0.1]}, shadow_receiver=True)


def _recv(n, casters, lights):
    ob = objs(n, {"primitive": "plane", "size": [0.1, 0.1]}, shadow_receiver=True)
    ob += objs(casters, {"primitive": "box", "extents": [0.05, 0.05, 0.05]})
    for o in ob[n:]:
        o["name"] = "c" + o["name"]
        o["transform"]["translation"][1] = 0.5
    return project(ob, lights=lights)


def point_lights(k):
    return [{"position": [2 + 0.1 * i, 6, 3, 1], "intensity": 1 / k} for i in range(k)]


def area_lights(k, samples=64):
    return [{"position": [2 + 0.1 * i, 6, 3, 1], "intensity": 1 / k, "radius": 0.5,
             "samples": samples} for i in range(k)]


def mirrors(m, n, bounces):
    """``m`` mirrors facing each other in a ring around ``n`` spheres."""
    ob = []
    for i in range(m):
        import math
        a = 2 * math.pi * i / m
        ob.append({"name": f"m{i}", "mesh": {"primitive": "plane", "size": [3, 3]},
                   "mirror": True, "transform": {
                       "translation": [4 * math.sin(a), 1.5, 4 * math.cos(a)],
                       "rotation_deg": [90, math.degrees(a) + 180, 0]}})
    ob += objs(n, {"primitive": "sphere", "subdivisions": 1, "radius": 0.05})
    return project(ob, passes={"reflection": {"bounces": bounces}})


def room(n, bounces, mesh=None):
    """Four mirror walls facing each other (a hall of mirrors) around ``n`` objects."""
    ob = []
    for i, (t, r) in enumerate([([0, 1, -3], [90, 0, 0]), ([0, 1, 3], [-90, 0, 0]),
                                ([-3, 1, 0], [0, 0, -90]), ([3, 1, 0], [0, 0, 90])]):
        ob.append({"name": f"m{i}", "mesh": {"primitive": "plane", "size": [6, 6]},
                   "mirror": True, "transform": {"translation": t, "rotation_deg": r}})
    ob += objs(n, mesh or {"primitive": "sphere", "subdivisions": 1, "radius": 0.05})
    doc = project(ob, passes={"reflection": {"bounces": bounces}})
    doc["camera"] = {"eye": [0.5, 1.5, 2.5], "target": [0, 0.5, -3], "size": [1280, 720]}
    return doc


def caster_floor(casters, lights, **top):
    """One floor receiving the shadows of ``casters`` boxes."""
    ob = [floor(shadow_receiver=True)] + objs(casters, {"primitive": "box",
                                                       "extents": [0.05, 0.05, 0.05]})
    for o in ob[1:]:
        o["transform"]["translation"][1] = 0.5
    return project(ob, lights=lights, **top)


def casting(n):
    """``n`` small planes, each a shadow receiver and a caster."""
    return project(objs(n, {"primitive": "plane", "size": [0.1, 0.1]}, shadow_receiver=True,
                        casts_shadow=True))


def peel(n, layers=64):
    """``n`` transparent spheres under ``depth_peel`` with ``layers`` layers."""
    return project(objs(n, {"primitive": "sphere", "subdivisions": 1, "radius": 0.05},
                        material={"alpha": 0.5}),
                   passes={"transparent": {"sort": "depth_peel", "peel_layers": layers}})


def png(width: int, height: int, shade: int) -> bytes:
    """A one-colour PNG (small however large its dimensions)."""
    import io

    from PIL import Image
    out = io.BytesIO()
    Image.new("RGBA", (width, height), (shade, 128, 255 - shade, 255)).save(out, "PNG")
    return out.getvalue()


def textured(count: int, side: int):
    """``count`` planes, each with its own ``side`` x ``side`` texture (``_files``: the PNGs
    :func:`measure` writes beside the project)."""
    ob = objs(count, lambda i: {"primitive": "plane", "size": [0.1, 0.1]})
    for i, o in enumerate(ob):
        o["material"] = {"texture": f"t{i}.png"}
    doc = project(ob)
    doc["_files"] = {f"t{i}.png": png(side, side, i * 255 // max(count - 1, 1))
                     for i in range(count)}
    return doc


def big_mesh(subdivisions=7, count=3):
    """``count`` spheres of ``subdivisions`` (327,680 triangles each at 7)."""
    return project([{"name": f"s{i}", "mesh": {"primitive": "sphere",
                                                "subdivisions": subdivisions,
                                                "radius": 0.9 - 0.1 * i}}
                    for i in range(count)])


PHYSICAL = {"light_model": "physical"}
SHAPES = {
    # at the edge of the defaults (each within every budget)
    "planes_2000": lambda: project(objs(2000, {"primitive": "plane", "size": [0.1, 0.1]})),
    "tori_2000": lambda: project(objs(2000, TORUS)),
    "spheres_2000": lambda: project(objs(2000, {"primitive": "sphere", "subdivisions": 1,
                                                "radius": 0.05})),
    "tori_1750": lambda: project(objs(1750, TORUS)),
    "transparent_1750_sorted": lambda: project(objs(1750, TORUS, material={"alpha": 0.5})),
    "transparent_800_sorted": lambda: project(objs(800, TORUS, material={"alpha": 0.5})),
    "distinct_tori_200": lambda: project(objs(200, torus) + objs(1750, TORUS)[200:]),
    "casting_receivers_135": lambda: casting(135),
    "floor_1100x_16lights": lambda: caster_floor(1100, point_lights(16)),
    "floor_300x_area64": lambda: caster_floor(300, area_lights(1)),
    "physical_floor_300x_area64": lambda: caster_floor(300, area_lights(1), **PHYSICAL),
    "peel_300x64_spheres": lambda: peel(300),
    "room_350_b3": lambda: room(350, 3),
    "sphere_327680": lambda: big_mesh(7, 1),
    "textures_2x2048": lambda: textured(2, 2048),
    "texture_1x2896": lambda: textured(1, 2896),
    "textures_250x128": lambda: textured(250, 128),
    # over the defaults now (the shapes of the issue and of the hunt)
    "minimal_sphere": lambda: project(objs(1, {"primitive": "sphere"})),
    "minimal_plane": lambda: project(objs(1, {"primitive": "plane"})),
    "textures_8x2048": lambda: textured(8, 2048),
    "texture_1x5792": lambda: textured(1, 5792),
    "textures_500x256": lambda: textured(500, 256),
    "spheres_3x327680": lambda: big_mesh(),
    "planes_5000": lambda: project(objs(5000, {"primitive": "plane", "size": [0.1, 0.1]})),
    "tori_5000": lambda: project(objs(5000, TORUS)),
    "spheres_5000": lambda: project(objs(5000, {"primitive": "sphere", "subdivisions": 1,
                                                "radius": 0.05})),
    "boxes_5000": lambda: project(objs(5000, {"primitive": "box",
                                              "extents": [0.1, 0.1, 0.1]})),
    "distinct_tori_5000": lambda: project(objs(5000, torus)),
    "distinct_tori_500": lambda: project(objs(500, torus)),
    "distinct_tori_1000": lambda: project(objs(1000, torus)),
    "receivers_5000": lambda: project(receivers(5000)),
    "casting_receivers_5000": lambda: casting(5000),
    "casting_receivers_220": lambda: casting(220),
    "recv_50x1000": lambda: _recv(50, 1000, None),
    "floor_780x_area64": lambda: caster_floor(780, area_lights(1)),
    "floor_3000x_16lights": lambda: caster_floor(3000, point_lights(16)),
    "floor_3100x_16lights": lambda: caster_floor(3100, point_lights(16)),
    "physical_floor_780x_area64": lambda: caster_floor(780, area_lights(1), **PHYSICAL),
    "floor_2900x_16lights": lambda: caster_floor(2900, point_lights(16)),
    "floor_760x_area64": lambda: caster_floor(760, area_lights(1)),
    "physical_floor_760x_area64": lambda: caster_floor(760, area_lights(1), **PHYSICAL),
    "peel_780x64_spheres": lambda: peel(780),
    "spheres_500k_triangles": lambda: project(
        [{"name": f"s{i}", "mesh": {"primitive": "sphere", "subdivisions": s, "radius": r}}
         for i, (s, r) in enumerate([(7, 0.9), (6, 0.6), (6, 0.4)])]),
    "room_900_b3": lambda: room(900, 3),
    "room_40_b4": lambda: room(40, 4),
    "room_tori_900_b3": lambda: room(900, 3, TORUS),
    "receivers_100": lambda: project(receivers(100)),
    "receivers_300": lambda: project(receivers(300)),
    "recv_1000x1000_1light": lambda: _recv(1000, 1000, None),
    "recv_100x100_16lights": lambda: _recv(100, 100, point_lights(16)),
    "recv_100x100_16area64": lambda: _recv(100, 100, area_lights(16)),
    "floor_5000casters_16area64": lambda: project(
        [floor(shadow_receiver=True)] + objs(4999, TORUS), lights=area_lights(16)),
    "mirrors_8_b4": lambda: mirrors(8, 100, 4),
    "mirrors_16_b4": lambda: mirrors(16, 100, 4),
    "mirrors_4_b4_5000": lambda: mirrors(4, 4996, 4),
    "transparent_5000_peel64": lambda: project(
        objs(5000, TORUS, material={"alpha": 0.5}),
        passes={"transparent": {"sort": "depth_peel", "peel_layers": 64}}),
    "transparent_5000_sorted": lambda: project(objs(5000, TORUS, material={"alpha": 0.5})),
    "physical_floor_5000_16area64": lambda: project(
        [floor(shadow_receiver=True)] + objs(4999, TORUS), lights=area_lights(16),
        light_model="physical"),
    "physical_recv_100x100_16area": lambda: {**_recv(100, 100, area_lights(16)),
                                             "light_model": "physical"},
}


def measure(doc: dict, folder: Path, name: str, args: list[str],
            planefx: Path = PLANEFX) -> tuple[str, float, float, float, str]:
    """(outcome, seconds, CPU seconds (user + system), peak MB, the last stderr line) of
    ``planefx render`` on ``doc``."""
    p = folder / f"{name}.json"
    for file, data in doc.pop("_files", {}).items():
        (folder / file).write_bytes(data)
    p.write_text(json.dumps(doc))
    cmd = ["/usr/bin/time", "-v", str(planefx), "render", str(p), "-o",
           str(folder / f"{name}.png"), *args]
    t0 = time.monotonic()
    try:
        env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}  # its own checkout
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT_S, env=env)
    except subprocess.TimeoutExpired:
        return "timeout", time.monotonic() - t0, float("nan"), float("nan"), ""
    dt = time.monotonic() - t0
    m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", r.stderr)
    cpu = sum(float(x) for x in re.findall(r"(?:User|System) time \(seconds\): ([\d.]+)",
                                           r.stderr))
    lines = [ln for ln in r.stderr.splitlines() if ln.strip() and not ln.startswith("\t")
             and "Command exited" not in ln]
    kind = {0: "rendered", 2: "refused"}.get(r.returncode, f"exit {r.returncode}")
    return kind, dt, cpu, int(m.group(1)) / 1024 if m else float("nan"), (lines or [""])[-1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("shapes", nargs="*")
    ap.add_argument("--size", default=None, help="--size for the render (default: the "
                                                 "project's camera.size, 1280x720)")
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--keep", type=Path)
    ap.add_argument("--planefx", type=Path, default=PLANEFX,
                    help="the command to measure (another checkout's, for before/after)")
    ap.add_argument("--extra", action="append", default=[], help="more render arguments")
    a = ap.parse_args(argv)
    if a.list:
        print("\n".join(SHAPES))
        return 0
    folder = a.keep or Path(tempfile.mkdtemp(prefix="budgets-"))
    folder.mkdir(parents=True, exist_ok=True)
    args = (["--size", a.size] if a.size else []) + [x for e in a.extra for x in e.split()]
    print(f"load: {os.getloadavg()[0]:.1f}; render args {args}")
    print("| shape | outcome | time (s) | CPU (s) | peak (MB) | line |\n"
          "|---|---|---|---|---|---|")
    for name in a.shapes or SHAPES:
        kind, dt, cpu, mb, line = measure(SHAPES[name](), folder, name, args, a.planefx)
        print(f"| {name} | {kind} | {dt:.2f} | {cpu:.2f} | {mb:.0f} | {line[:150]} |",
              flush=True)
    print(f"load: {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

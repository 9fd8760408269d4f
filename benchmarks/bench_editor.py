"""Editor benchmark (a script, not a test): viewport frames per second while orbiting the
showcase at 960x540 with MSAA 4, end to end (frame built, rendered in the render thread, read
back, uploaded into the DPG texture, GUI frame drawn), and the process's CPU use while
nothing changes.

The orbit is driven through the same :class:`editor.ui.navigation.Navigator` the mouse
handlers call, by a simulated mouse that moves 240 px/s and reports at 60 Hz (the GUI loop
is woken at 60 Hz, as mouse events would). Measured with the editor's default reduced
resolution while dragging (``nav_scale``) and with full-resolution frames only, each in two
set-ups, in rotated blocks in one run: ``bare`` (no overlays, nothing selected: the editor
before the viewport overlays) and ``editor`` (as shipped: grid, orientation axes, an object
selected with its outline and gizmo), and at full resolution a third, ``editor_msaa``: the
editor with MSAA kept while the camera moves (the render thread draws a moving camera's frames
without MSAA and the resting one with it; this set-up turns that off, so one run compares
both). The ratio editor/bare is the overlays' cost; the chain's
own times of the grid and selection passes are given too, and the render thread's side alone
(the same orbit's frames through one renderer, without and with the overlays, in rotated
blocks of 8 frames: far less disturbed by other load than frame rates). Each orbit set-up
also gives the process's CPU time (all its threads: GUI, render, llvmpipe) and the GUI
frames drawn per frame shown: on a machine shared with other work they tell a change's
effect better than the frame rate does.

Aims (:data:`AIMS`): the overlays cost the render thread at most a third more per frame at
the resolution frames are dragged at (480x270: the render-thread-only ratio, which other load
disturbs far less than frame rates do), and an idle editor renders nothing and uses under 2 %
of one core. The frame rates are printed beside them.

Idle CPU: the real loop (``wait_for_input``) runs for a few seconds with no input; CPU time
of the whole process (all threads: GUI, render, llvmpipe) from ``resource.getrusage``.

    PYTHONPATH=. .venv/bin/python benchmarks/bench_editor.py [--seconds 1.5] [--rounds 6] [--json out.json]

Starts its own Xvfb (1920x1080) unless $DISPLAY answers.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "gui"))

from xserver import Xvfb, usable_display  # noqa: E402

VIEW = (960, 540)


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def _settle(app, timeout=60.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        app.wake()
        app.step()
        res = app.last_result
        if (app.thread.idle and res is not None and res.tag == app._seq
                and res.image.shape[1::-1] == tuple(app.render_size())):
            break
    for _ in range(3):
        app.wake()
        app.step()


def _fit_view(app):
    """Resize the window until the viewport area is exactly VIEW."""
    import dearpygui.dearpygui as dpg
    for _ in range(10):
        _settle(app)
        w, h = app.image.display_px
        if (w, h) == VIEW:
            return
        dpg.set_viewport_width(dpg.get_viewport_width() + VIEW[0] - w)
        dpg.set_viewport_height(dpg.get_viewport_height() + VIEW[1] - h)
    raise RuntimeError(f"could not make the viewport {VIEW}, got {app.image.display_px}")


def _setup(app, variant: str) -> None:
    """``bare``: no overlays, nothing selected; ``editor``: every overlay, the crate selected;
    ``editor_msaa``: the editor with its MSAA kept while the camera moves (the render thread's
    ``moving_samples`` = its ``samples``: the editor before moving frames dropped it)."""
    from planefx.editor import actions
    st = app.state
    shipped = variant.startswith("editor")
    for which in ("grid", "axes", "outline", "gizmo"):
        setattr(st.view, f"show_{which}", shipped)
    actions.select(st, *(("object", "crate") if shipped else (None,)))
    app.thread.moving_samples = app.thread.samples if variant == "editor_msaa" else 0


def _press_point(app):
    """Where the simulated drag starts: the viewport's middle, or nearby off the gizmo."""
    from planefx.editor.ui import gizmo, navigation
    st = app.state
    w, h = st.view.size_px
    hs = navigation.gizmo_handles(st, st.view.size_px)
    for dy in (0.5, 0.8, 0.2, 0.9):
        if gizmo.hit(hs, (w / 4, h * dy)) is None:
            return w / 4, h * dy
    return w / 4, h / 2


def orbit_block(app, seconds: float, nav_scale: float, variant: str):
    """(frames shown, seconds, render ms of each, the passes' times, GUI frames drawn, CPU
    seconds of the process) while a simulated mouse drags."""
    st = app.state
    st.view.nav_scale = nav_scale
    _setup(app, variant)
    _settle(app)
    stop = threading.Event()

    def mouse():  # 60 Hz input events
        while not stop.wait(1 / 60):
            app.wake()

    ticker = threading.Thread(target=mouse, daemon=True)
    x0, y0 = _press_point(app)
    app.nav.press("left", (x0, y0))
    shown0 = app.frames_shown
    ms = []
    n0 = app.thread.frames_rendered
    steps = 0
    cpu0, t0 = _cpu(), time.perf_counter()
    ticker.start()
    try:
        while (now := time.perf_counter()) - t0 < seconds:
            app.nav.move((x0 + 240.0 * (now - t0), y0))
            before = app.frames_shown
            app.step()
            steps += 1
            if app.frames_shown > before:
                ms.append(app.last_result.wall_ms)
    finally:
        stop.set()
        ticker.join()
    elapsed, cpu = time.perf_counter() - t0, _cpu() - cpu0
    passes = [times for n, times in app.thread.history() if n > n0]
    app.nav.release()
    _settle(app)
    return app.frames_shown - shown0, elapsed, ms, passes, steps, cpu


def orbit_fps(app, seconds: float, rounds: int, nav_scale: float,
              names=("bare", "editor")) -> dict:
    """Frame rates of the set-ups ``names`` (:func:`_setup`) in rotated blocks of
    ``seconds``, ``rounds`` each."""
    names = list(names)
    acc = {n: [0, 0.0, [], [], 0, 0.0] for n in names}
    for r in range(rounds):
        for name in names[r % len(names):] + names[:r % len(names)]:
            for k, v in enumerate(orbit_block(app, seconds, nav_scale, name)):
                acc[name][k] += v
    out = {"nav_scale": nav_scale,
           "render_size_while_dragging": [max(16, round(VIEW[0] * nav_scale)),
                                          max(16, round(VIEW[1] * nav_scale))]}
    for name, (shown, elapsed, ms, passes, steps, cpu) in acc.items():
        out[name] = {"fps": round(shown / elapsed, 2), "frames_shown": shown,
                     "seconds": round(elapsed, 2),
                     "render_ms_median": round(sorted(ms)[len(ms) // 2], 1) if ms else None,
                     # other load changes these far less than frame rates
                     "gui_frames_per_frame_shown": round(steps / max(shown, 1), 2),
                     "cpu_ms_per_frame_shown": round(1e3 * cpu / max(shown, 1), 1)}
        # the chain's own times of the overlay passes, and of the whole chain
        for key in ("grid", "selection"):
            vals = sorted(p.get(key, 0.0) for p in passes)
            out[name][f"{key}_ms_median"] = round(vals[len(vals) // 2], 2) if vals else None
        chain = sorted(sum(p.values()) for p in passes)
        out[name]["passes_ms_median"] = round(chain[len(chain) // 2], 1) if chain else None
    out["ratio_editor_to_bare"] = round(out["editor"]["fps"] / max(out["bare"]["fps"], 1e-9), 3)
    if "editor_msaa" in out:
        out["ratio_editor_to_editor_msaa"] = round(
            out["editor"]["fps"] / max(out["editor_msaa"]["fps"], 1e-9), 3)
    return out


def render_cost(project: Path, rounds: int, block: int = 8) -> dict:
    """The overlays' cost on the render thread's side alone (no GUI): the frames of an orbit
    around the showcase at 960x540 and 480x270 with 4x MSAA, rendered by one renderer (the
    editor's passes: plugins and overlays) without and with the overlay settings of an
    editor with the crate selected, in rotated blocks of ``block`` frames. Runs in a thread of
    its own (an EGL context must not be current in the GUI's thread)."""
    out = {}

    def work():
        import statistics
        from planefx.editor import actions
        from planefx.editor.project import load_project
        from planefx.editor.state import AppState
        from planefx.editor.viewport import OVERLAY_PASSES, overlay_passes, overlay_settings
        from planefx.passes.renderer import Renderer
        st = AppState(project=load_project(project))
        actions.select(st, "object", "crate")
        reg = actions.plugin_registry()
        plugins, _ = reg.instantiate({n: {"enabled": False} for n in reg.names()})
        renderer = Renderer(extra_passes=[*plugins, *overlay_passes()], samples=4)
        renderer.chain.trusted.update(OVERLAY_PASSES)  # as the editor's render thread does
        try:
            for size in (VIEW, (VIEW[0] // 2, VIEW[1] // 2)):
                st.view.size_px = size
                frames = {"bare": [], "editor": []}
                for k in range(block):
                    actions.orbit(st, 12.0, 0.0)
                    for name in frames:
                        f = actions.viewport_frame(st, size)  # the view camera orbits
                        if name == "editor":
                            f.passes.plugins.update(overlay_settings(st))
                        frames[name].append(f)
                ms = {"bare": [], "editor": []}
                for f in frames["bare"][:2] + frames["editor"][:2]:  # warm-up
                    renderer.render(f)
                for r in range(rounds):
                    for name in (["bare", "editor"] if r % 2 == 0 else ["editor", "bare"]):
                        for f in frames[name]:
                            ms[name].append(renderer.render(f)[1].frame_ms)
                med = {k: statistics.median(v) for k, v in ms.items()}
                out[f"{size[0]}x{size[1]}"] = {
                    "bare_ms": round(med["bare"], 2), "editor_ms": round(med["editor"], 2),
                    "ratio_editor_to_bare": round(med["editor"] / med["bare"], 3)}
        finally:
            renderer.release()

    t = threading.Thread(target=work, name="bench-render-cost")
    t.start()
    t.join()
    return out


def idle_cpu(app, seconds: float) -> dict:
    """CPU use of the process while the real loop waits for input that never comes."""
    _settle(app)
    rendered = app.thread.frames_rendered
    done = threading.Event()
    threading.Timer(seconds, lambda: (done.set(), app.wake())).start()
    steps = 0
    cpu0, t0 = _cpu(), time.perf_counter()
    while not done.is_set():
        app.step()
        steps += 1
    elapsed = time.perf_counter() - t0
    cpu = _cpu() - cpu0
    return {"seconds": round(elapsed, 2), "cpu_seconds": round(cpu, 4),
            "cpu_percent_of_one_core": round(100 * cpu / elapsed, 2), "gui_frames": steps,
            "frames_rendered": app.thread.frames_rendered - rendered}


AIMS = {"overlay_render_ratio_max": 1.33, "idle_cpu_percent_max": 2.0, "idle_frames_max": 0}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=1.5, help="length of one block")
    ap.add_argument("--rounds", type=int, default=6, help="blocks of each set-up")
    ap.add_argument("--project", default=str(ROOT / "projects" / "showcase.json"))
    ap.add_argument("--json", help="write the results here")
    args = ap.parse_args(argv)

    server = None
    if not usable_display(os.environ.get("DISPLAY")):
        server = Xvfb("1920x1080x24")
        os.environ["DISPLAY"] = server.display
    from planefx.editor.app import EditorApp, make_state
    from planefx.editor.state import RecentFiles
    load0 = os.getloadavg()
    cost = render_cost(Path(args.project), args.rounds)
    try:
        state = make_state(Path(args.project), RecentFiles(path=None))
        app = EditorApp(state, size=(1602, 605), samples=4).setup()
        try:
            _fit_view(app)
            out = {"project": args.project, "viewport": list(VIEW), "msaa": 4,
                   "cpus": os.cpu_count(), "renderer": "llvmpipe (Mesa)",
                   "load_average_before": [round(x, 2) for x in load0],
                   "orbit_default": orbit_fps(app, args.seconds, args.rounds,
                                              state.view.nav_scale),
                   "orbit_full_resolution": orbit_fps(app, args.seconds, args.rounds, 1.0,
                                                      ("bare", "editor", "editor_msaa")),
                   "render_thread_only": cost}
            _setup(app, "editor")
            out["idle"] = idle_cpu(app, max(3.0, 2 * args.seconds))
        finally:
            app.close()
    finally:
        if server is not None:
            server.stop()
    out["load_average_after"] = [round(x, 2) for x in os.getloadavg()]
    out["aims"] = AIMS
    drag = f"{VIEW[0] // 2}x{VIEW[1] // 2}"
    out["aims_met"] = (out["render_thread_only"][drag]["ratio_editor_to_bare"]
                       <= AIMS["overlay_render_ratio_max"]
                       and out["idle"]["cpu_percent_of_one_core"] <= AIMS["idle_cpu_percent_max"]
                       and out["idle"]["frames_rendered"] <= AIMS["idle_frames_max"])
    text = json.dumps(out, indent=2)
    print(text)
    if args.json:
        Path(args.json).write_text(text + "\n")
    return 0 if out["aims_met"] else 1


if __name__ == "__main__":
    raise SystemExit(main())

"""Editor benchmark (a script, not a test): viewport frames per second while orbiting the
showcase at 960x540 with MSAA 4, end to end (frame built, rendered in the render thread, read
back, uploaded into the DPG texture, GUI frame drawn), and the process's CPU use while
nothing changes.

The orbit is driven through the same :class:`editor.ui.navigation.Navigator` the mouse
handlers call, by a simulated mouse that moves 240 px/s and reports at 60 Hz (the GUI loop
is woken at 60 Hz, as mouse events would). Measured twice: with the editor's default
reduced resolution while dragging (``nav_scale``), and with full-resolution frames only.

Idle CPU: the real loop (``wait_for_input``) runs for a few seconds with no input; CPU time
of the whole process (all threads: GUI, render, llvmpipe) from ``resource.getrusage``.

    PYTHONPATH=. .venv/bin/python benchmarks/bench_editor.py [--seconds 5] [--json out.json]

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


def orbit_fps(app, seconds: float, nav_scale: float) -> dict:
    """Frames shown per second while a simulated mouse drags across the viewport."""
    st = app.state
    st.view.nav_scale = nav_scale
    _settle(app)
    stop = threading.Event()

    def mouse():  # 60 Hz input events
        while not stop.wait(1 / 60):
            app.wake()

    ticker = threading.Thread(target=mouse, daemon=True)
    w, h = st.view.size_px
    app.nav.press("left", (w / 2, h / 2))
    shown0, rendered0 = app.frames_shown, app.thread.frames_rendered
    ms = []
    t0 = time.perf_counter()
    ticker.start()
    try:
        while (now := time.perf_counter()) - t0 < seconds:
            app.nav.move((w / 2 + 240.0 * (now - t0), h / 2))
            before = app.frames_shown
            app.step()
            if app.frames_shown > before:
                ms.append(app.last_result.wall_ms)
    finally:
        stop.set()
        ticker.join()
    elapsed = time.perf_counter() - t0
    app.nav.release()
    _settle(app)
    shown = app.frames_shown - shown0
    sizes = app.render_size()
    return {"nav_scale": nav_scale, "seconds": round(elapsed, 2), "frames_shown": shown,
            "fps": round(shown / elapsed, 2),
            "frames_rendered": app.thread.frames_rendered - rendered0,
            "render_ms_median": round(sorted(ms)[len(ms) // 2], 1) if ms else None,
            "render_size_while_dragging": [max(16, round(VIEW[0] * nav_scale)),
                                           max(16, round(VIEW[1] * nav_scale))],
            "full_size": list(sizes)}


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


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--project", default=str(ROOT / "projects" / "showcase.json"))
    ap.add_argument("--json", help="write the results here")
    args = ap.parse_args(argv)

    server = None
    if not usable_display(os.environ.get("DISPLAY")):
        server = Xvfb("1920x1080x24")
        os.environ["DISPLAY"] = server.display
    from planefx.editor.app import EditorApp, make_state
    from planefx.editor.state import RecentFiles
    try:
        state = make_state(Path(args.project), RecentFiles(path=None))
        app = EditorApp(state, size=(1602, 605), samples=4).setup()
        try:
            _fit_view(app)
            out = {"project": args.project, "viewport": list(VIEW), "msaa": 4,
                   "cpus": os.cpu_count(),
                   "renderer": "llvmpipe (Mesa)",
                   "orbit_default": orbit_fps(app, args.seconds, state.view.nav_scale),
                   "orbit_full_resolution": orbit_fps(app, args.seconds, 1.0),
                   "idle": idle_cpu(app, max(3.0, args.seconds))}
        finally:
            app.close()
    finally:
        if server is not None:
            server.stop()
    text = json.dumps(out, indent=2)
    print(text)
    if args.json:
        Path(args.json).write_text(text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""GUI test fixtures: a display (the one in $DISPLAY when it answers, else a private Xvfb
started with -displayfd and killed afterwards), one editor window for the module, and helpers
to let the loop settle and to screenshot the viewport. Screenshots go to artifacts/gui/.

Dear PyGui's GLX context cannot be made current in a thread where an EGL context is current
(X error BadAccess), and the shared ``gl_ctx`` fixture makes one current in the main thread
for the rest of the session. So the GUI tests run first (:func:`pytest_collection_modifyitems`)
and the window fixture refuses, with that reason, to start after an EGL context."""
from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from xserver import Xvfb, screenshot, usable_display

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
ARTIFACTS = ROOT / "artifacts" / "gui"


def pytest_collection_modifyitems(session, config, items):
    """Run the GUI tests before every other test (see the module docstring)."""
    gui = [item for item in items if HERE in Path(str(item.path)).resolve().parents]
    if gui:
        rest = [item for item in items if item not in gui]
        items[:] = gui + rest


def _egl_context_current() -> bool:
    import ctypes
    try:
        egl = ctypes.CDLL("libEGL.so.1")
    except OSError:
        return False
    egl.eglGetCurrentContext.restype = ctypes.c_void_p
    return bool(egl.eglGetCurrentContext())


@pytest.fixture(scope="session")
def display():
    current = os.environ.get("DISPLAY")
    if usable_display(current):
        yield current
        return
    server = Xvfb()
    os.environ["DISPLAY"] = server.display
    try:
        yield server.display
    finally:
        server.stop()
        if current is None:
            os.environ.pop("DISPLAY", None)
        else:
            os.environ["DISPLAY"] = current


class Driver:
    """Drives an :class:`editor.app.EditorApp` like a user would, and looks at the screen."""

    def __init__(self, app, display: str):
        self.app, self.display = app, display

    def settle(self, timeout: float = 60.0, steps_after: int = 3) -> None:
        """Step until the frame for the current state is on screen."""
        import time
        app = self.app
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            app.wake()
            app.step()
            res = app.last_result
            if (app.thread.idle and app._requested is not None and res is not None
                    and res.tag == app._seq
                    and res.image.shape[1::-1] == tuple(app.render_size())):
                break
        else:
            raise AssertionError("the viewport did not settle")
        for _ in range(steps_after):
            app.wake()
            app.step()

    def viewport_rect(self) -> tuple[int, int, int, int]:
        import dearpygui.dearpygui as dpg
        from planefx.editor.ui import tags
        x, y = (int(v) for v in dpg.get_item_rect_min(tags.VIEWPORT_DRAWLIST))
        w, h = self.app.image.display_px
        return x, y, w, h

    def shot(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """(whole screen, viewport part) now; keeps ``artifacts/gui/<name>.xwd`` and ``.png``."""
        from PIL import Image
        screen = screenshot(self.display, ARTIFACTS / f"{name}.xwd")
        Image.fromarray(screen).save(ARTIFACTS / f"{name}.png")
        x, y, w, h = self.viewport_rect()
        return screen, screen[y:y + h, x:x + w]

    def click(self, item, app_data=None) -> None:
        """Drive ``item``'s registered callback as DPG would after a user edit: the widget's
        value is set first, then its callback gets (sender, app_data, user_data), then (the
        field left) its deactivated-after-edit handler runs, which applies a typed value."""
        import dearpygui.dearpygui as dpg
        from planefx.editor.ui import fields
        if app_data is not None:
            dpg.set_value(item, app_data)
        cb = dpg.get_item_callback(item)
        assert cb is not None, f"item {item!r} has no callback"
        self.app.run_jobs([[cb, item, app_data, dpg.get_item_user_data(item)]])
        if item in fields.active_tags():
            self.app.run_jobs([[lambda s, a: fields.committed(a), None, item]])

    def xdo(self, *args, steps: int = 4) -> None:
        """Real X input (xdotool) on the editor's display, then a few turns of the loop."""
        import subprocess
        subprocess.run(["xdotool", *args], env={**os.environ, "DISPLAY": self.display},
                       check=True)
        for _ in range(steps):
            self.app.wake()
            self.app.step()

    def until(self, condition, timeout: float = 30.0, what: str = "the condition") -> None:
        """Step the loop until ``condition()`` holds (X events reach Dear PyGui over several
        frames: it takes typed characters a few per frame)."""
        import time
        deadline = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > deadline:
                raise AssertionError(f"timed out waiting for {what}")
            self.app.wake()
            self.app.step()

    def type_into(self, tag, text: str) -> None:
        """Click field ``tag`` and type ``text`` with real key events, until it holds it."""
        import dearpygui.dearpygui as dpg
        self.xdo("mousemove", *map(str, self.item_xy(tag)), "click", "1")
        self.until(lambda: dpg.is_item_active(tag), what=f"{tag} to be active")
        self.xdo("type", "--delay", "20", text)
        self.until(lambda: str(dpg.get_value(tag)).endswith(text),
                   what=f"{text!r} in {tag}")

    def resize(self, width: int, height: int) -> tuple[int, int]:
        """Make the window ``width`` x ``height``; the viewport's new size once settled."""
        import dearpygui.dearpygui as dpg
        before = self.app.image.display_px
        dpg.set_viewport_width(width)
        dpg.set_viewport_height(height)
        self.until(lambda: self.app.image.display_px != before, what="the resize")
        self.settle()
        self.settle()
        return self.app.image.display_px

    def typing_mode(self, tag, dx: float = 0.5) -> None:
        """Ctrl+click number field ``tag`` at ``dx`` of its width: it takes typed text."""
        import dearpygui.dearpygui as dpg
        x, y = self.item_xy(tag, dx)
        self.xdo("mousemove", str(x), str(y))
        self.xdo("keydown", "ctrl")
        self.xdo("click", "1")
        self.xdo("keyup", "ctrl")
        self.until(lambda: dpg.is_item_active(tag), what=f"{tag} in typing mode")

    def screen_xy(self, pos_px) -> tuple[int, int]:
        """The screen pixel of viewport-render pixel ``pos_px``."""
        x, y, w, h = self.viewport_rect()
        rw, rh = self.app.state.view.size_px
        return int(round(x + pos_px[0] * w / rw)), int(round(y + pos_px[1] * h / rh))

    def item_xy(self, tag, dx: float = 0.5, dy: float = 0.5) -> tuple[int, int]:
        """The screen pixel at (dx, dy) of item ``tag``'s rectangle (fractions)."""
        import dearpygui.dearpygui as dpg
        state = dpg.get_item_state(tag)
        if "rect_min" not in state:  # a menu of the menu bar: its label's position
            x, y = state["pos"]
            return int(x + 12), int(y + 9)
        x, y = state["rect_min"]
        w, h = dpg.get_item_rect_size(tag)
        return int(x + dx * w), int(y + dy * h)


#: overlays the ``editor`` fixture switches off (the light handles stay: tests allow for them)
OVERLAYS_OFF = ("grid", "axes", "outline", "gizmo")


_shared: list = []  # the one window (a Driver), while it is open


def _close_window() -> None:
    while _shared:
        _shared.pop().app.close()


def pytest_runtest_teardown(item, nextitem):
    """Close the shared window after the last GUI test, before the window-less builder tests
    make Dear PyGui contexts of their own (a fixture of this folder would live to the end of
    the session: the folder is no package). This hook runs before the last test's own
    fixtures are torn down, so a fixture must not step the GUI loop in its teardown (the
    window is gone then: Dear PyGui segfaults); reset state there instead."""
    if nextitem is None or HERE not in Path(str(nextitem.path)).resolve().parents:
        _close_window()


@pytest.fixture(scope="session")
def _window(display, tmp_path_factory):
    """One editor window for all the GUI tests (Dear PyGui does not survive a second context
    in one process reliably: a new one crashed in its first frames now and then)."""
    from planefx.editor.app import EditorApp, make_state
    from planefx.editor.state import RecentFiles
    if _egl_context_current():
        pytest.fail("an EGL context is current in this thread, so Dear PyGui's GLX context "
                    "cannot be: run the GUI tests before GL tests (tests/gui/conftest.py "
                    "orders them first) or in their own pytest process")
    work = tmp_path_factory.mktemp("gui-start")
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    state = make_state(ROOT / "projects" / "showcase.json",
                       RecentFiles(path=work / "recent.json"))
    app = EditorApp(state, size=(1280, 800)).setup()
    _shared.append(Driver(app, display))
    try:
        yield _shared[0]
    finally:
        _close_window()


def _open_editor(drv, tmp_path_factory, overlays_off=()):
    """The window on a fresh copy of the showcase (so saving never touches the repository),
    nothing selected, no history, the given overlays switched off, settled."""
    from planefx.editor import actions
    from planefx.editor.state import ViewState
    work = tmp_path_factory.mktemp("gui")
    project = work / "showcase.json"
    shutil.copy(ROOT / "projects" / "showcase.json", project)
    st = drv.app.state
    assert actions.open_project(st, project)
    st.messages.clear()
    fresh = ViewState()
    for which in ("light_handles", "grid", "axes", "outline", "gizmo"):
        setattr(st.view, f"show_{which}", which not in overlays_off)
    st.view.gizmo_mode, st.view.nav_scale = fresh.gizmo_mode, fresh.nav_scale
    drv.work = work
    drv.settle()
    return drv


@pytest.fixture(scope="module")
def editor(_window, tmp_path_factory):
    """The editor with the overlays that the reference renderer does not draw switched off
    (:data:`OVERLAYS_OFF`: its pixels are compared with the reference's)."""
    return _open_editor(_window, tmp_path_factory, OVERLAYS_OFF)


@pytest.fixture(scope="module")
def live_editor(_window, tmp_path_factory):
    """The editor as a user gets it: every overlay on (grid, axes, outline, gizmo)."""
    return _open_editor(_window, tmp_path_factory)

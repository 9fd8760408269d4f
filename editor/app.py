"""The desktop editor: Dear PyGui around the live pass chain.

``run(project_path)`` opens a window on a project (``projects/showcase.json`` by default) and
returns the exit code. :class:`EditorApp` is the main loop, also driven step by step by the
GUI tests and the editor benchmark.

The loop, one :meth:`EditorApp.step`: wait until there is input, or until the render thread
wakes the loop with an empty GLFW event (:func:`ui.native.glfw_wait`; not when a finished
frame already waits); upload the frame the render thread delivered (the only upload, see
:mod:`editor.viewport`), so the GUI frame drawn next shows it: one GUI frame per picture;
draw that GUI frame; run the queued callbacks (``manual_callback_management``: in this
thread, each one line calling an action; a ValueError becomes a message, never a crash);
follow the window's size (the side panels give way to the viewport in a small window,
:func:`panel_widths`); request a new frame only when the project, the pass switches, the
viewport size, the overlays or the navigation state differ from what was last requested;
refresh the panels when the state moved. When nothing changes, nothing is rendered and the
process sleeps in that wait.
"""
from __future__ import annotations

import copy
import inspect
import sys
import time
import traceback
from collections import deque
from pathlib import Path

import dearpygui.dearpygui as dpg

from planefx.bundled import showcase
from planefx.passes.limits import DEFAULT_LIMITS, Limits

from . import actions
from .render_thread import RenderThread
from .state import AppState, RecentFiles
from .ui import dialogs, events, inspector, menus, native, navigation, outliner, passes, tags
from .viewport import (OVERLAY_PASSES, ViewportImage, available_size, draw_overlay,
                       overlay_passes, overlay_settings)

LEFT_W, RIGHT_W, STATUS_H = 290, 320, 26
#: the viewport keeps at least this share of the window's width (and MIN_VIEW_PX)
MIN_VIEW_SHARE, MIN_VIEW_PX, MIN_PANEL_PX = 0.5, 320, 120


def panel_widths(window_w: int) -> tuple[int, int]:
    """(left, right) panel widths for a window ``window_w`` pixels wide: their full widths
    when the viewport still gets MIN_VIEW_SHARE of the window (and MIN_VIEW_PX); else the
    pass panel goes first, then the outliner narrows (0: hidden)."""
    room = max(0, window_w - 32)
    side = max(0, room - max(int(room * MIN_VIEW_SHARE), min(room, MIN_VIEW_PX)))
    if side >= LEFT_W + RIGHT_W:
        return LEFT_W, RIGHT_W
    left = min(LEFT_W, side)
    right = side - left
    return (left if left >= MIN_PANEL_PX else 0), (right if right >= MIN_PANEL_PX else 0)


class EditorApp:
    """The editor window over ``state``. ``wait_for_input``: block between GUI frames until
    something happens (the real editor); tests and benchmarks may drive :meth:`step` with it
    on too, the render thread and :meth:`wake` keep the loop moving. ``size`` is the window
    (width, height) in pixels."""

    def __init__(self, state: AppState, *, wait_for_input: bool = True,
                 size: tuple[int, int] = (1280, 800), samples: int = 4):
        self.state = state
        self.state.view.samples = samples
        self.wait_for_input = wait_for_input
        self.size = size
        self.nav = navigation.Navigator(state)
        self.events: events.Events | None = None
        self.thread: RenderThread | None = None
        self.image: ViewportImage | None = None
        self.panels = (LEFT_W, RIGHT_W)
        self.frames_shown = 0
        self.shown_times: deque[float] = deque(maxlen=120)
        self.last_result = None
        self._arity: dict[object, int] = {}
        self._requested = None  # (disabled, size, overlays, view) last requested
        self._built = None  # (project, its render_frame) the last frame built
        self._seq = 0
        self._synced_version = -1
        self._keys = {"outliner": None, "inspector": None, "passes": None, "recent": None}
        self._awake = 0
        self._wake = None
        self._title = None
        self._offset = (0, 0)  # the drawlist's place in the viewport window (letterbox)

    # -- set-up

    def setup(self) -> "EditorApp":
        dpg.create_context()
        # the loop waits for input itself (step), Dear PyGui only polls
        dpg.configure_app(manual_callback_management=True, wait_for_input=False)
        dpg.add_texture_registry(tag=tags.TEXTURE_REGISTRY)
        self._build()
        dpg.create_viewport(title=self.state.title, width=self.size[0], height=self.size[1],
                            x_pos=0, y_pos=0, disable_close=True)
        dpg.set_exit_callback(lambda: actions.guarded(self.state, "quit"))
        dpg.setup_dearpygui()
        dpg.show_viewport()
        dpg.set_primary_window(tags.MAIN_WINDOW, True)
        native.clear_backgrounds(tags.MAIN_WINDOW, (tags.LEFT_PANEL, tags.RIGHT_PANEL,
                                                    tags.VIEWPORT_WINDOW))
        self._wake = native.glfw_wake
        self.thread = RenderThread(samples=self.state.view.samples, make_passes=self._plugins,
                                   wake=self._wake, trusted=OVERLAY_PASSES).start()
        self.state.pass_names = [n for n in self.thread.pass_names if n not in OVERLAY_PASSES]
        self.state.pass_problems = [str(p) for p in
                                    (*actions.plugin_registry().problems, *self.thread.problems)]
        actions.passes.on_reload(self.thread.reload_passes)  # File > Reload Plugins
        return self

    def _plugins(self):
        """Every discovered plugin pass, built in the render thread, and the viewport's own
        overlay passes (:func:`viewport.overlay_passes`). They are made switched off; each
        frame then carries the project's settings (:func:`actions.frame_plugins`) and the
        overlays' (:func:`viewport.overlay_settings`)."""
        reg = actions.plugin_registry()
        settings = {name: {"enabled": False} for name in reg.names()}
        try:
            found, problems = reg.instantiate(settings)
        except ValueError as e:
            found, problems = [], [str(e)]
        return [*found, *overlay_passes()], problems

    def _build(self) -> None:
        st = self.state
        with dpg.window(tag=tags.MAIN_WINDOW, no_scrollbar=True):
            menus.build(st)
            with dpg.group(horizontal=True):
                with dpg.child_window(tag=tags.LEFT_PANEL, width=LEFT_W, height=-STATUS_H):
                    dpg.add_text("Outliner", color=(150, 190, 255))
                    outliner.build_toolbar(st, tags.LEFT_PANEL)
                    dpg.add_child_window(tag=tags.OUTLINER, height=210)
                    dpg.add_group(tag=tags.INSPECTOR)
                with dpg.child_window(tag=tags.VIEWPORT_WINDOW, width=-RIGHT_W - 8,
                                      height=-STATUS_H, no_scrollbar=True, border=False):
                    dpg.add_spacer(tag=tags.VIEWPORT_TOP_BAR, show=False)  # letterbox bars
                    with dpg.group(horizontal=True, horizontal_spacing=0):
                        dpg.add_spacer(tag=tags.VIEWPORT_SIDE_BAR, show=False)
                        with dpg.drawlist(width=16, height=16, tag=tags.VIEWPORT_DRAWLIST):
                            dpg.add_draw_layer(tag=tags.VIEWPORT_IMAGE_LAYER)
                            dpg.add_draw_layer(tag=tags.VIEWPORT_OVERLAY)
                with dpg.child_window(tag=tags.RIGHT_PANEL, width=RIGHT_W, height=-STATUS_H):
                    dpg.add_group(tag=tags.PASS_PANEL)
            with dpg.group(horizontal=True, tag=tags.STATUS_BAR):
                dpg.add_text("", tag=tags.FPS_TEXT, color=(150, 220, 150))
                dpg.add_text("", tag=tags.STATUS_TEXT)
        self.image = ViewportImage()
        dialogs.build(st)
        menus.build_add_popup(st)
        self.events = events.Events(st, self.nav, self.image)
        self.events.register()

    # -- the loop

    def wake(self) -> None:
        """Make the next :meth:`step` return without waiting for input."""
        if self._wake is not None:
            self._wake()

    def step(self) -> None:
        """One turn of the loop (see the module docstring)."""
        if self._awake > 0:
            self._awake -= 1
        elif self.wait_for_input and not self.thread.has_results:
            native.glfw_wait()
        active = self._deliver()  # a picture goes up before the frame that shows it
        dpg.render_dearpygui_frame()
        active |= self._run_callbacks()
        self.events.frame_done()
        active |= self._follow_size()
        self._request()
        if self.state.version != self._synced_version or active:
            if self.nav.moving_view:  # the frame on its way wakes the loop
                self._refresh_view()
            else:
                self._refresh()
                self._awake = max(self._awake, 2)

    def _run_callbacks(self) -> bool:
        return self.run_jobs(dpg.get_callback_queue() or [])

    def run_jobs(self, jobs) -> bool:
        """Run DPG callback jobs ``[callback, sender, app_data, user_data]``, each with as
        many arguments as it takes; a ValueError, TypeError or KeyError becomes a message."""
        for job in jobs:
            cb = job[0]
            if cb is None:
                continue
            n = self._arity.get(cb)
            if n is None:
                n = self._arity[cb] = len(inspect.signature(cb).parameters)
            try:
                cb(*job[1:1 + n])
            except (ValueError, TypeError, KeyError) as e:
                self.state.tell(str(e))
            except Exception as e:  # a bug must not take the user's work with it
                traceback.print_exc()
                self.state.tell(f"internal error: {type(e).__name__}: {e}")
        return bool(jobs)

    def _follow_size(self) -> bool:
        client_w = dpg.get_viewport_client_width()
        panels = panel_widths(client_w) if client_w > 0 else self.panels
        if panels != self.panels:
            self.panels = left, right = panels
            dpg.configure_item(tags.LEFT_PANEL, width=max(left, 1), show=left > 0)
            dpg.configure_item(tags.RIGHT_PANEL, width=max(right, 1), show=right > 0)
            dpg.configure_item(tags.VIEWPORT_WINDOW, width=-right - 8 if right else -1)
            # no room for the pass chain on the right: it goes under the inspector (the left
            # panel scrolls), so every panel stays reachable
            home = tags.RIGHT_PANEL if right > 0 or left == 0 else tags.LEFT_PANEL
            if dpg.get_item_parent(tags.PASS_PANEL) not in (home, dpg.get_alias_id(home)):
                dpg.move_item(tags.PASS_PANEL, parent=home)
            return True
        w, h = dpg.get_item_rect_size(tags.VIEWPORT_WINDOW)
        if w <= 0 or h <= 0:
            return False
        display, offset = available_size((w, h - 4)), (0, 0)
        if self.state.view.through_camera:  # letterboxed to the render's aspect
            offset, display = actions.letterbox(display, self.state.project.camera.size)
        if (display, offset) == (self.image.display_px, self._offset):
            return False
        self.image.fit(display)
        self._offset = offset
        dpg.configure_item(tags.VIEWPORT_SIDE_BAR, width=offset[0], show=offset[0] > 0)
        # the spacer's height plus the item spacing (4 px) is the bar
        dpg.configure_item(tags.VIEWPORT_TOP_BAR, height=max(1, offset[1] - 4),
                           show=offset[1] > 4)
        self.state.view.size_px = display
        self.state.changed()
        return True

    def render_size(self) -> tuple[int, int]:
        """The size frames are rendered at now (reduced while navigating)."""
        w, h = self.state.view.size_px
        if self.state.view.navigating and self.state.view.nav_scale < 1.0:
            s = self.state.view.nav_scale
            return max(16, round(w * s)), max(16, round(h * s))
        return w, h

    def _request(self) -> None:
        st = self.state
        for req in st.exports:
            try:
                frame = actions.render_frame(st.project, req.size_px)
            except Exception as e:
                st.tell(f"{req.path}: cannot export ({e})")
                continue
            self.thread.export(frame, req.path, samples=req.samples)
            st.status = f"exporting {req.path.name} at {req.size_px[0]}x{req.size_px[1]}..."
        st.exports.clear()
        size = self.render_size()
        key = (frozenset(st.disabled_passes), size, overlay_settings(st),
               (actions.view_spec(st), st.view.hidden))
        base = self._built
        if base is None or base[0] != st.project:
            # an edit: the project's frame is built again, once (at any size: its camera goes)
            try:
                built = actions.render_frame(st.project)
            except Exception as e:  # e.g. a mesh file deleted behind our back
                st.tell(f"cannot build the frame: {e}")
                built = None
            self._built = base = (copy.deepcopy(st.project), built)
        elif key == self._requested:
            return
        self._requested = copy.deepcopy(key)
        if base[1] is None:
            return
        # only the view, the size, the overlays or the pass switches moved: the same items
        frame = actions.viewport_frame(st, size, base[1])
        frame.passes.plugins.update(key[2])
        self._seq += 1
        # while the view moves, passes are timed on one frame in 16 (a glFinish per pass
        # costs); otherwise every frame, so the pass table's times are the frame shown's
        self.thread.request(frame, disabled=st.disabled_passes, tag=self._seq,
                            timing_every=16 if st.view.navigating else 1)

    def _deliver(self) -> bool:
        active = False
        for done in self.thread.take_exports():
            self.state.status = (f"exported {done.path} ({done.size_px[0]}x{done.size_px[1]})"
                                 if done.error is None else "")
            if done.error is not None:
                self.state.tell(f"{done.path}: export failed: {done.error}")
            active = True
        for note in self.thread.take_notes():
            self.state.tell(note)
            active = True
        res = self.thread.take()
        if res is None:
            return active
        if res.error is not None:
            self.state.tell(f"rendering failed: {res.error}")
            return True
        self._awake = max(self._awake, self.image.show(res.image))
        self.last_result = res
        self.frames_shown += 1
        self.shown_times.append(time.perf_counter())
        self.state.stats = res.stats
        self.state.frame_history = self.thread.history()
        return True

    @property
    def fps(self) -> float:
        """Frames shown per second over the last second (0 when idle)."""
        now = time.perf_counter()
        recent = [t for t in self.shown_times if now - t <= 1.0]
        if len(recent) < 2:
            return 0.0
        return (len(recent) - 1) / max(recent[-1] - recent[0], 1e-9)

    def _refresh(self) -> None:
        st = self.state
        keys = {"outliner": outliner.key(st), "inspector": (st.selection, _inspector_key(st)),
                "passes": passes.key(st), "recent": tuple(st.recent.files)}
        if keys["outliner"] != self._keys["outliner"]:
            outliner.build(st)
        outliner.sync(st)
        if keys["inspector"] != self._keys["inspector"]:
            inspector.build(st)
        else:
            inspector.sync(st)
        if keys["passes"] != self._keys["passes"]:
            passes.build(st)
        else:
            passes.sync(st)
        if keys["recent"] != self._keys["recent"]:
            menus.build_recent(st)
        self._keys = keys
        menus.sync(st)
        self._refresh_view()

    def _refresh_view(self) -> None:
        """What an orbit or pan step changes: the overlays, the status line, the title, any
        message (the panels stay; the pass panel's times catch up when the drag ends)."""
        st = self.state
        dialogs.present(st)
        lights = (navigation.light_handles(st, st.view.size_px)
                  if st.view.show_light_handles else [])
        draw_overlay(st, lights, navigation.gizmo_handles(st, st.view.size_px), self.nav,
                     self.image.display_px, st.view.size_px)
        s = st.stats
        frame = f"{s.frame_ms:.0f} ms/frame at {s.width}x{s.height}" if s is not None else ""
        dpg.set_value(tags.FPS_TEXT, frame)
        dpg.set_value(tags.STATUS_TEXT, st.status)
        if st.title != self._title:
            self._title = st.title
            dpg.set_viewport_title(st.title)
        self._synced_version = st.version

    @property
    def running(self) -> bool:
        return dpg.is_dearpygui_running() and not self.state.quit_requested

    def close(self) -> None:
        if self.thread is not None:
            self.thread.stop()
            self.thread = None
        dpg.destroy_context()

    def run(self) -> int:
        try:
            while self.running:
                self.step()
        finally:
            self.close()
        return 0


def _inspector_key(state: AppState) -> tuple:
    """What rebuilds the inspector (beyond the selection): the selected object's flags and
    mesh kind, which change its set of widgets."""
    obj = state.selected_object
    if obj is None:
        return ()
    return (obj.name, obj.mirror, obj.shadow_receiver, obj.mesh.primitive, obj.mesh.file)


def make_state(project_path: Path | None, recent: RecentFiles | None = None, *,
               limits: Limits = DEFAULT_LIMITS, allow_outside_meshes: bool = False) -> AppState:
    """The state the editor starts with: ``project_path`` opened (the showcase by default); a
    file that does not load gives a new project and the loader's message. ``limits`` and
    ``allow_outside_meshes`` (``planefx edit --limit``, ``--allow-outside-meshes``) hold for
    every project opened in the session."""
    state = AppState(project=actions.starter_project(),
                     recent=recent if recent is not None else RecentFiles.load(), limits=limits)
    state.view.allow_outside_meshes = allow_outside_meshes
    state.saved = copy.deepcopy(state.project)
    path = Path(project_path) if project_path is not None else showcase()
    actions.open_project(state, path)
    state.view.samples = 4
    return state


def run(project_path: Path | None = None, *, limits: Limits = DEFAULT_LIMITS,
        allow_outside_meshes: bool = False) -> int:
    """Open the editor on ``project_path`` (None: the bundled showcase); returns the exit
    code when the window closes. A project that does not load opens a new project with the
    loader's one line in a message, and the line is printed on stderr too (the terminal that
    started the editor)."""
    state = make_state(project_path, limits=limits, allow_outside_meshes=allow_outside_meshes)
    for message in state.messages:
        print(message, file=sys.stderr)
    app = EditorApp(state)
    try:
        app.setup()
    except Exception as e:
        print(f"planefx: cannot open the editor: {e}", file=sys.stderr)
        dpg.destroy_context()
        return 1
    return app.run()

"""The viewport's picture on screen, in a real window (Xvfb when there is no display): each
picture is uploaded once, into a texture of Dear PyGui's own GL context (no texture Dear
PyGui re-uploads on every GUI frame), and is on screen in the GUI frame drawn right after it
arrives; once an orbit (drawn at half resolution, without MSAA) stops, the texture and the
screen hold the full-resolution 4x MSAA render of the view; the way through a raw texture
(when the direct texture cannot be had) shows the same pixels. Screenshots: artifacts/gui/."""
from __future__ import annotations

import threading
import time

import dearpygui.dearpygui as dpg
import numpy as np

from planefx.editor import actions
from planefx.editor.ui import tags
from planefx.editor.viewport import overlay_settings

HANDLES = 0.002  # share of the viewport the light handles (drawn over the picture) may cover


def _changed(a, b, tol=0):
    return np.abs(a.astype(int) - b.astype(int)).max(axis=2) > tol


def _texture_kinds() -> set[str]:
    return {dpg.get_item_info(t)["type"].split("::")[-1]
            for t in dpg.get_item_children(tags.TEXTURE_REGISTRY, 1)}


def _picture_waiting(app, timeout: float = 60.0) -> None:
    """Wait (without stepping the loop) until the render thread has a result for it (a
    picture: nothing else was asked for)."""
    deadline = time.monotonic() + timeout
    while not app.thread.has_results:
        assert time.monotonic() < deadline, "no picture came"
        time.sleep(0.005)


def _render(app, samples: int) -> np.ndarray:
    """The viewport's current frame rendered by a renderer of its own with the editor's passes
    and ``samples`` MSAA (in a thread: no EGL context may be current in the GUI's)."""
    out = {}

    def work():
        from planefx.passes.renderer import Renderer
        extra, _ = app._plugins()
        renderer = Renderer(extra_passes=extra, samples=samples)
        try:
            st = app.state
            frame = actions.viewport_frame(st, st.view.size_px)
            frame.passes.plugins.update(overlay_settings(st))
            out["image"] = renderer.render(frame, disabled=st.disabled_passes)[0]
        finally:
            renderer.release()

    t = threading.Thread(target=work)
    t.start()
    t.join()
    return out["image"]


def test_a_picture_is_uploaded_once_and_on_screen_in_the_next_gui_frame(editor):
    app = editor.app
    assert app.image.is_direct
    assert _texture_kinds() == {"mvStaticTexture"}  # nothing re-uploaded on every GUI frame
    _, before = editor.shot("picture_1_before")
    actions.orbit(app.state, 30.0, 0.0)
    app.wake()
    app.step()  # asks for the new view
    _picture_waiting(app)
    uploads = app.image.uploads
    app.step()  # one GUI frame
    assert app.image.uploads == uploads + 1
    _, after = editor.shot("picture_2_after_one_gui_frame")
    image = app.last_result.image
    assert _changed(after, image).mean() < HANDLES
    assert _changed(before, after, 2).mean() > 0.05  # it is another picture
    assert np.array_equal(app.image.pixels(), image)  # the GL texture holds it
    editor.settle()
    uploads = app.image.uploads
    for _ in range(5):  # GUI frames without a new picture upload nothing
        app.wake()
        app.step()
    assert app.image.uploads == uploads


def test_the_picture_after_an_orbit_stops_is_the_full_resolution_msaa_render(editor):
    app, st = editor.app, editor.app.state
    w, h = st.view.size_px
    assert st.view.nav_scale == 0.5 and app.thread.moving_samples == 0
    x0, y0 = w / 4, h / 2
    app.nav.press("left", (x0, y0))
    sizes = set()
    for k in range(1, 9):
        app.nav.move((x0 + 12.0 * k, y0))
        app.wake()
        app.step()
        if app.last_result is not None:
            sizes.add(app.last_result.image.shape[1::-1])
    app.nav.release()
    editor.settle()
    assert (round(w / 2), round(h / 2)) in sizes  # the drag was drawn at half resolution
    expected = _render(app, samples=4)
    assert expected.shape[1::-1] == (w, h)
    assert np.array_equal(app.image.pixels(), expected)
    assert not np.array_equal(expected, _render(app, samples=0))  # MSAA made a difference
    _, view = editor.shot("picture_3_orbit_stopped")
    assert _changed(view, expected).mean() < HANDLES


def test_through_a_raw_texture_the_screen_shows_the_same_picture(editor):
    app = editor.app
    app.image.choose(False)
    try:
        actions.orbit(app.state, -30.0, 0.0)
        editor.settle()
        assert "mvRawTexture" in _texture_kinds()
        image = app.last_result.image
        assert np.array_equal(app.image.pixels(), image)
        _, view = editor.shot("picture_4_raw_texture")
        assert _changed(view, image).mean() < HANDLES
    finally:
        app.image.choose(True)
        actions.orbit(app.state, 30.0, 0.0)
        editor.settle()
    assert _texture_kinds() == {"mvStaticTexture"}
    _, view = editor.shot("picture_5_direct_again")
    assert _changed(view, app.last_result.image).mean() < HANDLES

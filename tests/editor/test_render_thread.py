"""The editor's render thread, headless (its own EGL context, no window): on-demand frames,
latest-request-wins, exports through the `planefx render` path, errors that do not kill it."""
from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from planefx.editor import actions
from planefx.editor.project import load_project
from planefx.editor.render_thread import RenderThread
from planefx.passes.frame import Light

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def thread():
    wakes = []
    t = RenderThread(samples=4, wake=lambda: wakes.append(1)).start()
    t.wakes = wakes
    yield t
    t.stop()


@pytest.fixture(scope="module")
def project():
    return load_project(ROOT / "projects" / "showcase.json")


def _cpu_seconds(thread: RenderThread) -> float:
    return time.clock_gettime(time.pthread_getcpuclockid(thread._thread.ident))


def test_a_request_gives_the_renderer_s_image_and_stats(thread, project, make_renderer):
    frame = actions.render_frame(project, (96, 64))
    thread.request(frame, tag="a")
    res = thread.wait()
    assert res is not None and res.error is None and res.tag == "a"
    assert res.image.shape == (64, 96, 3) and res.image.dtype == np.uint8
    assert [r.name for r in res.stats.passes][:3] == ["reflection", "opaque", "shadow"]
    assert thread.wakes  # the GUI was woken
    direct, _ = make_renderer(samples=4).render(frame)
    assert np.array_equal(res.image, direct)


def test_latest_request_wins_and_nothing_renders_without_requests(thread, project):
    frames = [actions.render_frame(project, (80, 48 + i)) for i in range(6)]
    for i, f in enumerate(frames):
        thread.request(f, tag=i)
    assert thread.wait_idle()
    assert thread.has_results
    res = thread.take()
    assert res.tag == 5 and res.image.shape[0] == 53 and not thread.has_results
    assert thread.frames_rendered <= 3  # the first may have started; the rest were replaced
    done = thread.frames_rendered
    cpu = _cpu_seconds(thread)
    thread._thread.join(timeout=0.3)  # nothing asked for: it must block, not spin
    assert thread.frames_rendered == done and thread.idle
    assert _cpu_seconds(thread) - cpu < 0.02


def test_export_writes_the_planefx_render_image(thread, project, tmp_path, make_renderer):
    frame = actions.render_frame(project, (120, 80))
    thread.export(frame, tmp_path / "out.png", samples=0)
    assert thread.wait_idle()
    assert thread.has_results  # the GUI loop looks before it waits (its wake may be gone)
    [done] = thread.take_exports()
    assert not thread.has_results
    assert done.error is None and done.size_px == (120, 80)
    png = np.asarray(Image.open(tmp_path / "out.png").convert("RGB"))
    direct, _ = make_renderer(samples=0).render(frame)
    assert np.array_equal(png, direct)
    assert thread.samples == 4  # the viewport keeps its MSAA
    thread.export(frame, tmp_path / "missing" / "out.png")
    assert thread.wait_idle()
    [failed] = thread.take_exports()
    assert "no such directory" in failed.error and not (tmp_path / "missing").exists()


def test_a_frame_that_fails_is_reported_and_the_thread_lives_on(thread, project):
    frame = actions.render_frame(project, (64, 48))
    lights = [Light(position=np.array([0.0, 5.0, float(i), 1.0])) for i in range(40)]
    thread.request(dataclasses.replace(frame, lights=lights))
    bad = thread.wait()
    assert bad.image is None and "at most 16 lights" in bad.error
    thread.request(frame)
    good = thread.wait()
    assert good.error is None and good.image.shape == (48, 64, 3)


@pytest.fixture
def resting_thread():
    """A render thread whose camera must rest 2 s (long enough on a busy machine)."""
    t = RenderThread(samples=4, settle=2.0).start()
    yield t
    t.stop()


def test_a_moving_camera_is_drawn_without_msaa_until_it_rests(resting_thread, project,
                                                               make_renderer):
    """Frames whose camera alone moved are drawn with ``moving_samples`` (0); once no request
    has come for ``settle`` seconds the last one is drawn again with the viewport's MSAA, same
    tag, and only then is the thread idle. An edit (not a move) keeps its MSAA."""
    thread = resting_thread
    first = actions.render_frame(project, (96, 64))
    thread.request(first, tag=0)
    assert thread.wait_idle()
    thread.take()
    cam = first.camera
    moved = dataclasses.replace(first, camera=dataclasses.replace(
        cam, eye=cam.eye + np.array([0.3, 0.1, 0.0])))
    thread.request(moved, tag=1)
    fast = thread.wait()
    assert fast.tag == 1 and not thread.idle  # its MSAA frame is still to come
    assert np.array_equal(fast.image, make_renderer(samples=0).render(moved)[0])
    assert thread.wait_idle()
    rested = thread.take()
    assert rested.tag == 1
    assert np.array_equal(rested.image, make_renderer(samples=4).render(moved)[0])
    edited = dataclasses.replace(moved, ambient=moved.ambient + 0.1)
    thread.request(edited, tag=2)
    assert thread.wait_idle()
    done = thread.take()
    assert done.tag == 2 and np.array_equal(done.image,
                                            make_renderer(samples=4).render(edited)[0])


def test_the_editor_s_own_passes_run_as_built_ins_do_plugins_contained(project):
    """``trusted`` names passes that are the editor's own (its overlays): they see the frame
    itself, while a plugin sees its read-only view (containment), also after Reload Plugins."""
    from planefx.passes.plugin import PluginPass
    seen = {}

    class Probe(PluginPass):
        def draw(self, rc, frame, view):
            seen[self.name] = type(frame).__name__

    def passes():
        return [type("Mine", (Probe,), {"name": "mine"})(),
                type("Theirs", (Probe,), {"name": "theirs"})()], []

    t = RenderThread(samples=0, make_passes=passes, trusted=("mine",)).start()
    try:
        for _ in range(2):
            seen.clear()
            t.request(actions.render_frame(project, (32, 24)))
            assert t.wait() is not None and t.wait_idle()
            assert seen == {"mine": "Frame", "theirs": "ReadOnlyFrame"}
            t.reload_passes()
            assert t.wait() is not None  # the last frame drawn again with the new passes
    finally:
        t.stop()

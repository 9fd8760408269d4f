"""The editor under hostile input (issue 13): mesh edits keep memory and GL objects flat, a
plugin stuck in draw costs a render thread, not the editor, and saving never raises."""
from __future__ import annotations

import os
import time

from planefx.editor import actions, meshes
from planefx.editor.render_thread import RenderThread
from planefx.editor.scene import MeshSpec, ObjectSpec, Project, LightSpec
from planefx.editor.state import AppState
from planefx.passes.plugin import PluginPass


def rss_mib() -> float:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def sphere_project(subdivisions: int) -> Project:
    return Project(lights=[LightSpec(name="key")], objects=[ObjectSpec(
        name="ball", mesh=MeshSpec.of("sphere", radius=0.5, subdivisions=subdivisions))])


def test_a_thousand_mesh_edits_keep_rss_and_gl_objects_flat(tmp_path):
    state = AppState(project=sphere_project(4))  # 5120 triangles, 0.7 MB a mesh
    thread = RenderThread(samples=0).start()
    try:
        rss, gl_objects = {}, set()
        for i in range(1000):
            actions.set_mesh_param(state, "ball", "radius", 0.5 + i * 1e-4)  # a new mesh each
            thread.request(actions.render_frame(state.project, (32, 24)))
            res = thread.wait(timeout=60)
            assert res is not None and res.error is None
            if i >= 200:
                gl_objects.add(res.gl_objects)
            if i in (200, 999):
                rss[i] = rss_mib()
        # one mesh: the arena, the draw's buffers and vertex arrays (rebuilt after compaction)
        assert max(gl_objects) <= 6 and max(gl_objects) - min(gl_objects) <= 1, gl_objects
        # unbounded, 800 more meshes would be 560 MB on the CPU side alone
        assert rss[999] - rss[200] < 40, rss
        assert sum(m.triangle_count for m in meshes._recent.values()) <= \
            meshes.RECENT_TRIANGLES + 5120
    finally:
        thread.stop()


class Sleeper(PluginPass):
    """Stuck outside Python's reach in the render thread: a blocking sleep."""

    name = "sleeper"

    def draw(self, rc, frame, view):
        time.sleep(3600)


def test_a_plugin_stuck_in_draw_costs_a_thread_not_the_editor():
    from planefx.passes.limits import Limits
    state = AppState(project=sphere_project(2))
    thread = RenderThread(samples=0, limits=Limits(plugin_seconds=1),
                          make_passes=lambda: ([Sleeper()], [])).start()
    try:
        t0 = time.monotonic()
        thread.request(actions.render_frame(state.project, (32, 24)), tag="first")
        res = thread.wait(timeout=60)
        assert res is not None and res.tag == "first" and res.error is None
        assert time.monotonic() - t0 < 30
        reasons = {p.name: p.reason for p in res.stats.passes}
        assert reasons["sleeper"].startswith("disabled: stuck in draw"), reasons
        assert len(thread.abandoned) == 1
        assert any("pass 'sleeper' was disabled: stuck in draw" in n for n in thread.take_notes())
        thread.request(actions.render_frame(state.project, (40, 24)), tag="second")
        res = thread.wait(timeout=60)  # the new thread keeps rendering
        assert res is not None and res.tag == "second" and res.image.shape == (24, 40, 3)
    finally:
        t0 = time.monotonic()
        thread.stop()
        assert time.monotonic() - t0 < 5  # closing does not wait for the stuck thread


def test_stop_does_not_wait_for_a_plugin_that_overran(tmp_path):
    from planefx.passes.limits import Limits
    state = AppState(project=sphere_project(1))
    thread = RenderThread(samples=0, limits=Limits(plugin_seconds=1),
                          make_passes=lambda: ([Sleeper()], [])).start()
    thread.request(actions.render_frame(state.project, (16, 16)))
    time.sleep(1.3)  # the plugin has overrun its budget, not yet given up on
    t0 = time.monotonic()
    thread.stop()
    assert time.monotonic() - t0 < 3


def test_saving_a_project_the_writer_cannot_write_tells_the_user(tmp_path):
    state = AppState(project=sphere_project(1))
    deep = inner = {}
    for _ in range(3000):
        inner["a"] = {}
        inner = inner["a"]
    state.project.passes.plugins["deep"] = {"enabled": True, "x": deep}
    assert actions.save_as(state, tmp_path / "p.json") is False
    assert state.messages and "p.json: cannot save (RecursionError" in state.messages[-1]
    state.project.passes.plugins["deep"] = {"enabled": True, "x": float("nan")}
    assert actions.save_as(state, tmp_path / "p.json") is False
    assert "cannot save (ValueError" in state.messages[-1]
    assert not (tmp_path / "p.json").exists() and list(tmp_path.iterdir()) == []


def test_opening_a_project_deeper_than_the_budget_is_refused_with_its_line(tmp_path):
    (tmp_path / "p.json").write_text(
        '{"format": "planefx-project", "version": 1, "camera": {"eye": [1, 1, 1], "target": '
        '[0, 0, 0]}, "objects": [], "passes": {"x": ' + '{"a": ' * 400 + "{}" + "}" * 400 + "}}")
    state = AppState()
    assert actions.open_project(state, tmp_path / "p.json") is False
    assert "json_depth budget" in state.messages[-1]


def test_the_editor_setting_lets_outside_meshes_in(tmp_path):
    (tmp_path / "m.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    (tmp_path / "proj").mkdir()
    (tmp_path / "proj" / "p.json").write_text(
        '{"format": "planefx-project", "version": 1, "camera": {"eye": [1, 1, 1], "target": '
        '[0, 0, 0]}, "objects": [{"name": "m", "mesh": {"file": "../m.obj"}}]}')
    state = AppState()
    assert actions.open_project(state, tmp_path / "proj" / "p.json") is False
    assert "outside the project's folder" in state.messages[-1]
    state.view.allow_outside_meshes = True
    assert actions.open_project(state, tmp_path / "proj" / "p.json") is True


def test_the_painter_frees_what_a_frame_does_not_use(make_renderer):
    from planefx.editor.build import build_frame
    r = make_renderer()
    frames = []
    for radius in (0.2, 0.3, 0.4, 0.5):
        p = sphere_project(1)
        p.objects[0].mesh = MeshSpec.of("sphere", radius=radius, subdivisions=1)
        frames.append(build_frame(p, (16, 16)))
        r.render(frames[-1])
    painter = r.chain.painter
    before = painter.gl_object_count
    assert painter.mesh_count >= 4
    assert painter.evict([frames[-1].items[0].mesh.key]) == 3
    assert painter.mesh_count <= 2  # the frame's mesh (and the painter's screen quad)
    assert painter.gl_object_count < before
    r.render(frames[-1])  # what is kept still draws

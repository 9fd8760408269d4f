"""Editing a plugin without restarting the editor: discovery imports plugin files as they are
now (no stale bytecode), ``discover(reload=True)`` imports package modules again, and the
editor's Reload Plugins rebuilds the render thread's chain and redraws the viewport with
the new code (window-less: the render thread and the actions, no GUI)."""
from __future__ import annotations

import importlib
import sys
import textwrap

import pytest

import planefx.plugins
from planefx.editor import actions
from planefx.editor.actions import passes as pass_actions
from planefx.editor.project import load_project
from planefx.editor.render_thread import RenderThread
from planefx.editor.state import AppState
from planefx.passes.discovery import PLUGIN_PATH_ENV, discover, reimport

PAINT = textwrap.dedent('''
    from planefx.passes.plugin import FULLSCREEN_STATE, FullScreen, PluginPass

    class Paint(PluginPass):
        """Paints the whole view one colour."""
        name = "paint"

        def setup(self, rc):
            self.fs = FullScreen(rc.ctx, "out vec4 c; void main() { c = vec4(RGB, 1.0); }")

        def draw(self, rc, frame, view):
            rc.apply(FULLSCREEN_STATE, view)
            self.fs.draw()

        def release(self):
            self.fs.release()
''')
RED, GREEN = "1.0, 0.0, 0.0", "0.0, 1.0, 0.0"  # same length: same file size


def _paint(color: str) -> str:
    return PAINT.replace("RGB", color)


def test_a_folder_plugin_is_imported_as_it_is_now(tmp_path):
    path = tmp_path / "paint.py"
    path.write_text(_paint(RED))
    first = discover([tmp_path], entry_points=False)["paint"].cls
    path.write_text(_paint(GREEN))  # same size, within the same second: no stale .pyc
    second = discover([tmp_path], entry_points=False)["paint"].cls
    assert first is not second
    assert any(GREEN in str(c) for c in second.setup.__code__.co_consts)
    assert not (tmp_path / "__pycache__").exists()  # nothing written into the plugin folder


def test_reimport_replaces_a_module_and_keeps_it_when_the_new_source_fails(tmp_path,
                                                                           monkeypatch):
    pkg = tmp_path / "reload_pkg_for_test"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "mod.py").write_text("VALUE = 1\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, "reload_pkg_for_test", raising=False)
    monkeypatch.delitem(sys.modules, "reload_pkg_for_test.mod", raising=False)
    old = importlib.import_module("reload_pkg_for_test.mod")
    (pkg / "mod.py").write_text("VALUE = 2\n")  # same size, same second
    new = reimport("reload_pkg_for_test.mod")
    assert new is not old and new.VALUE == 2
    assert sys.modules["reload_pkg_for_test.mod"] is new
    assert sys.modules["reload_pkg_for_test"].mod is new
    (pkg / "mod.py").write_text("VALUE = (\n")
    with pytest.raises(SyntaxError) as e:
        reimport("reload_pkg_for_test.mod")
    assert (e.value.filename, e.value.lineno) == (str(pkg / "mod.py"), 1)
    assert sys.modules["reload_pkg_for_test.mod"] is new  # the last good one stays


def test_discover_with_reload_imports_the_bundled_modules_again(monkeypatch):
    names = [f"planefx.plugins.{n}" for n in ("fog", "outline", "tonemap")]
    for name in names:  # put the modules back as they were after the test
        importlib.import_module(name)
        monkeypatch.setitem(sys.modules, name, sys.modules[name])
        monkeypatch.setattr(planefx.plugins, name.rpartition(".")[2], sys.modules[name])
    before = discover(entry_points=False)
    again = discover(entry_points=False)
    assert again["fog"].cls is before["fog"].cls  # once per process
    reloaded = discover(entry_points=False, reload=True)
    assert reloaded.names() == before.names() and reloaded.problems == []
    assert all(reloaded[n].cls is not before[n].cls for n in before.names())


@pytest.fixture
def editor(tmp_path, monkeypatch, projects_dir):
    """A window-less editor: its state, its render thread made as the app makes it (every
    plugin switched off, each frame carrying the project's settings), Reload Plugins wired
    to the thread as the app wires it; a plugin folder on PLANEFX_PLUGIN_PATH."""
    monkeypatch.setenv(PLUGIN_PATH_ENV, str(tmp_path))
    monkeypatch.setattr(pass_actions, "_found", [])  # found afresh, forgotten after the test
    monkeypatch.setattr(pass_actions, "_on_reload", [])
    (tmp_path / "paint.py").write_text(_paint(RED))
    state = AppState(project=load_project(projects_dir / "opaque.json"))
    state.project.passes.plugins["paint"] = {"enabled": True}
    thread = RenderThread(samples=0, make_passes=lambda: pass_actions.all_plugins_off(
        actions.plugin_registry())).start()
    pass_actions.on_reload(thread.reload_passes)
    yield state, thread, tmp_path
    thread.stop()


def _view(state, thread):
    thread.request(actions.render_frame(state.project, (64, 40)))
    return thread.wait()


def test_reload_plugins_redraws_with_the_edited_plugin(editor):
    state, thread, folder = editor
    res = _view(state, thread)
    assert res.error is None and (res.image == [255, 0, 0]).all()
    assert "paint" in thread.pass_names
    (folder / "paint.py").write_text(_paint(GREEN))
    actions.passes.reload_plugins(state)
    assert "paint" in state.pass_names and state.status == "plugins reloaded: 4 found"
    res = thread.wait()  # the last viewport frame, drawn again without a request
    assert res is not None and (res.image == [0, 255, 0]).all()
    # a plugin that no longer imports: reported, and the frame is drawn without it
    (folder / "paint.py").write_text(_paint(GREEN).replace("def draw(self, rc, frame, view):",
                                                           "def draw(self, rc, frame, view)"))
    actions.passes.reload_plugins(state)
    assert "paint" not in state.pass_names
    problem = next(p for p in state.pass_problems if "paint.py" in p)
    assert f"SyntaxError: expected ':' (at {folder / 'paint.py'}:" in problem
    res = thread.wait()
    assert res is not None and not (res.image == [0, 255, 0]).all(axis=2).any()
    assert {r.name: r.reason for r in res.stats.passes}.get("paint") is None  # not in chain
    assert "paint" not in thread.pass_names


def test_reload_gives_a_plugin_disabled_for_misbehaving_another_chance(editor):
    state, thread, folder = editor
    assert (_view(state, thread).image == [255, 0, 0]).all()
    (folder / "paint.py").write_text(_paint(RED).replace("self.fs.draw()",
                                                         "raise RuntimeError('typo')"))
    actions.passes.reload_plugins(state)
    res = thread.wait()
    reason = {r.name: r.reason for r in res.stats.passes}["paint"]
    assert reason.startswith("disabled: raised RuntimeError: typo")
    (folder / "paint.py").write_text(_paint(GREEN))
    actions.passes.reload_plugins(state)
    res = thread.wait()
    assert (res.image == [0, 255, 0]).all()
    assert {r.name: r.ran for r in res.stats.passes}["paint"]


def test_the_file_menu_s_reload_plugins_item_calls_the_action(editor):
    """The menu item, built under ``dpg.create_context()`` with no viewport: its callback is
    the action (which rebuilds the thread's passes and redraws, tested above)."""
    import dearpygui.dearpygui as dpg

    from planefx.editor.ui import menus, tags
    state, thread, _ = editor
    dpg.create_context()
    try:
        with dpg.window(tag=tags.MAIN_WINDOW):
            menus.build(state)
        item = next(i for i in dpg.get_all_items()
                    if dpg.get_item_label(i) == "Reload Plugins")
        dpg.get_item_callback(item)()
    finally:
        dpg.destroy_context()
    assert state.status.startswith("plugins reloaded") and "paint" in state.pass_names

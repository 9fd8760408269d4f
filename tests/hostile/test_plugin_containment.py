"""Misbehaving plugins are contained (issue 13): a hang, an exit, a raising release, state
the old check missed, a frame emptied: the plugin is disabled with its reason and the image
is the image without it. What could end the process runs in a subprocess."""
from __future__ import annotations

import textwrap
import time

import numpy as np
import pytest
from PIL import Image

from planefx.passes import gl
from planefx.passes.glstate import GLState
from planefx.passes.plugin import PluginPass

from hostile_cases import minimal, run_sub, scene_frame, write_project

HEAD = '''
import os, sys, time
from planefx.passes.plugin import PluginPass
from planefx.passes.glstate import GLState


class P(PluginPass):
    name = "{name}"

    def draw(self, rc, frame, view):
        rc.apply(GLState(depth_test=False), view)
        rc.painter.fill((1.0, 0.0, 0.0, 1.0))  # must not survive
'''


def plugin_folder(tmp_path, name, body, where="draw"):
    """A plugin folder with plugin ``name`` whose ``where`` runs ``body``."""
    folder = tmp_path / "plugins"
    folder.mkdir(exist_ok=True)
    src = HEAD.format(name=name)
    if where == "draw":
        src += f"        {body}\n"
    else:
        src += f"\n    def {where}(self, *args):\n        {body}\n"
    (folder / f"{name}.py").write_text(src)
    return folder


def run_with_plugin(tmp_path, name, body, where="draw", *more):
    folder = plugin_folder(tmp_path, name, body, where)
    p = write_project(tmp_path, minimal(passes={name: {}}))
    t0 = time.monotonic()
    o = run_sub("render", p, "-o", tmp_path / "o.png", "--stats", tmp_path / "s.json",
                "--limit", "plugin_seconds=1", *more, env={"PLANEFX_PLUGIN_PATH": str(folder)},
                timeout=120)
    return o, time.monotonic() - t0


@pytest.fixture(scope="module")
def clean(tmp_path_factory):
    """The image of the minimal project without any plugin."""
    d = tmp_path_factory.mktemp("clean")
    p = write_project(d, minimal())
    o = run_sub("render", p, "-o", d / "o.png")
    assert o.code == 0, o.stderr
    return np.asarray(Image.open(d / "o.png"))


@pytest.mark.parametrize("where, body, reason", [
    ("draw", "while True: pass", "did not return from draw within 1 s (interrupted)"),
    ("draw", "time.sleep(3600)", "did not return from draw within 1 s (interrupted)"),
    ("setup", "time.sleep(3600)", "setup failed: did not return from setup within 1 s"),
    ("draw", "os._exit(0)", "tried to end the process (os._exit(0)) in draw (at "),
    ("draw", "sys.exit(0)", "tried to end the process (SystemExit(0)) in draw (at "),
    ("draw", "raise KeyError('x')", "raised KeyError: 'x' (at "),
    ("skip_reason", "os.abort()", "tried to end the process (os.abort()) in skip_reason"),
])
def test_a_misbehaving_plugin_is_disabled_and_the_render_completes(tmp_path, clean, where,
                                                                   body, reason):
    o, seconds = run_with_plugin(tmp_path, "bad", body, where)
    assert o.code == 0, o.stderr
    assert "Traceback" not in o.stderr
    assert f"plugin pass 'bad' disabled: {reason}" in o.stderr, o.stderr
    assert np.array_equal(np.asarray(Image.open(tmp_path / "o.png")), clean)
    assert seconds < 60


def test_strict_fails_on_a_plugin_disabled_for_misbehaving(tmp_path):
    o, _ = run_with_plugin(tmp_path, "bad", "sys.exit(0)", "draw", "--strict")
    assert o.code == 1 and (tmp_path / "o.png").is_file()
    assert "planefx: --strict: plugin pass 'bad': disabled: tried to end the process" in o.stderr


def test_release_raising_keeps_the_finished_image(tmp_path, clean):
    folder = tmp_path / "plugins"
    folder.mkdir()
    (folder / "leaky.py").write_text(textwrap.dedent('''
        from planefx.passes.plugin import PluginPass
        class Leaky(PluginPass):
            name = "leaky"
            def draw(self, rc, frame, view):
                pass
            def release(self):
                raise RuntimeError("cannot free")
    '''))
    p = write_project(tmp_path, minimal(passes={"leaky": {}}))
    o = run_sub("render", p, "-o", tmp_path / "o.png", env={"PLANEFX_PLUGIN_PATH": str(folder)})
    assert o.code == 0, o.stderr
    assert "plugin pass 'leaky' disabled: release failed: raised RuntimeError: cannot free" \
        in o.stderr
    assert np.array_equal(np.asarray(Image.open(tmp_path / "o.png")), clean)


# --- in this process: the GL-state check, the read-only frame --------------------------------

def leaker(name, calls):
    def draw(self, rc, frame, view):
        rc.apply(GLState(depth_test=False), view)
        calls()
    return type(name.title(), (PluginPass,), {"name": name, "draw": draw})


LEAKS = [
    ("polygon_mode", lambda: gl.glPolygonMode(gl.FRONT_AND_BACK, gl.LINE),
     "polygon_mode='line'"),
    ("discard", lambda: gl.glEnable(gl.RASTERIZER_DISCARD), "+rasterizer_discard"),
    ("depth_range", lambda: gl.glDepthRange(0.5, 1.0), "depth_range=(0.5, 1.0)"),
    ("depth_clamp", lambda: gl.glEnable(gl.DEPTH_CLAMP), "+depth_clamp"),
    ("equation", lambda: gl.glBlendEquationSeparate(0x8008, 0x8008),
     "blend_equation=('max', 'max')"),
    ("logic_op", lambda: gl.glEnable(gl.COLOR_LOGIC_OP), "logic_op='copy'"),
    ("alpha_to_coverage", lambda: gl.glEnable(gl.SAMPLE_ALPHA_TO_COVERAGE),
     "+sample_alpha_to_coverage"),
    ("no_multisample", lambda: gl.glDisable(gl.MULTISAMPLE), "-multisample"),
    ("clip_control", lambda: gl.glClipControl(gl.UPPER_LEFT, gl.ZERO_TO_ONE),
     "clip_control=('upper_left', 'zero_to_one')"),
    ("provoking", lambda: gl.glProvokingVertex(gl.FIRST_VERTEX_CONVENTION),
     "provoking_vertex='first'"),
    ("back_stencil", lambda: gl.glStencilFuncSeparate(gl.BACK, gl.NEVER, 3, 0xFF),
     "stencil_back_same=False"),
    ("viewport", lambda: gl.glViewport(0, 0, 5, 5), "viewport=(0, 0, 5, 5)"),
    ("framebuffer", lambda: gl.glBindFramebuffer(gl.FRAMEBUFFER, 0),
     "draw framebuffer=0 (not the frame target's)"),
]


@pytest.mark.parametrize("name, calls, reason", LEAKS, ids=[n for n, _, _ in LEAKS])
def test_state_the_old_check_missed_disables_the_plugin(make_renderer, name, calls, reason):
    fr = scene_frame()
    clean, _ = make_renderer().render(fr)
    cls = leaker(name, calls)
    r = make_renderer(extra_passes=[cls()])
    img, stats = r.render(fr)
    rep = {p.name: p for p in stats.passes}[name]
    assert not rep.ran and rep.reason.startswith("disabled: left GL state changed:"), rep
    assert reason in rep.reason, rep.reason
    assert np.array_equal(img, clean)
    img2, _ = r.render(fr)  # the next frame is clean too: the state was put back
    assert np.array_equal(img2, clean)


MUTATIONS = [
    ("clear_items", lambda frame: frame.items.clear(), "AttributeError"),
    ("assign_items", lambda frame: setattr(frame, "items", []), "FrozenInstanceError"),
    ("assign_alpha", lambda frame: setattr(frame.items[0], "alpha", 0.0),
     "FrozenInstanceError"),
    ("write_color", lambda frame: frame.items[0].color.__setitem__(0, 0.0), "ValueError"),
    ("write_matrix", lambda frame: frame.items[0].world_from_local.fill(0.0), "ValueError"),
    ("move_camera", lambda frame: frame.camera.eye.__setitem__(0, 99.0), "ValueError"),
    ("clear_lights", lambda frame: setattr(frame, "lights", ()), "FrozenInstanceError"),
]


@pytest.mark.parametrize("name, mutate, error", MUTATIONS, ids=[n for n, _, _ in MUTATIONS])
def test_the_frame_a_plugin_sees_is_read_only(make_renderer, name, mutate, error):
    fr = scene_frame()
    clean, _ = make_renderer().render(fr)
    cls = type(name.title(), (PluginPass,), {
        "name": name, "draw": lambda self, rc, frame, view: mutate(frame)})
    img, stats = make_renderer(extra_passes=[cls()]).render(fr)
    rep = {p.name: p for p in stats.passes}[name]
    assert rep.reason.startswith(f"disabled: raised {error}"), rep.reason
    assert np.array_equal(img, clean)
    assert len(fr.items) == 3 and fr.items[0].alpha == 1.0


def test_settings_a_plugin_changes_change_nothing(make_renderer):
    fr = scene_frame(2)
    clean, _ = make_renderer().render(fr)

    class Meddler(PluginPass):
        name = "meddler"
        before = ("shadow",)

        def draw(self, rc, frame, view):
            frame.passes.shadow.alpha = 1.0
            frame.passes.plugins["x"] = {"enabled": True}

    img, stats = make_renderer(extra_passes=[Meddler()]).render(fr)
    assert {p.name: p.ran for p in stats.passes}["meddler"]
    assert np.array_equal(img, clean) and fr.passes.shadow.alpha == 0.5


def test_a_plugin_may_copy_the_frame_and_change_its_copy(make_renderer):
    import dataclasses

    fr = scene_frame(2)
    seen = []

    class Copier(PluginPass):
        name = "copier"

        def draw(self, rc, frame, view):
            mine = dataclasses.replace(frame, items=list(frame.items))
            mine.items.clear()
            seen.append((type(mine).__name__, len(frame.items), frame.scene_size > 0))

    make_renderer(extra_passes=[Copier()]).render(fr)
    assert seen == [("Frame", 2, True)]


EDITOR_EXIT = '''
import sys
sys.path.insert(0, {root!r})
from planefx.editor import actions
from planefx.editor.render_thread import RenderThread
from planefx.editor.scene import LightSpec, MeshSpec, ObjectSpec, Project
from planefx.passes.plugin import PluginPass

class Exiter(PluginPass):
    name = "exiter"
    def draw(self, rc, frame, view):
        import os
        os.{call}

project = Project(lights=[LightSpec()], objects=[ObjectSpec("b", MeshSpec.of("box"))])
thread = RenderThread(samples=0, make_passes=lambda: ([Exiter()], [])).start()
for tag in ("one", "two"):
    thread.request(actions.render_frame(project, (16, 16)), tag=tag)
    res = thread.wait(timeout=60)
    print(tag, res.image.shape, {{p.name: p.reason for p in res.stats.passes}}["exiter"])
thread.stop()
print("still here")
'''


@pytest.mark.parametrize("call", ["_exit(0)", "abort()"])
def test_an_exit_in_the_editor_s_render_thread_does_not_end_the_editor(tmp_path, call):
    import subprocess
    import sys
    from hostile_cases import ROOT
    script = tmp_path / "editor_exit.py"
    script.write_text(EDITOR_EXIT.format(root=str(ROOT), call=call))
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0 and r.stdout.endswith("still here\n"), (r.stdout, r.stderr)
    assert f"one (16, 16, 3) disabled: tried to end the process (os.{call}) in draw" in r.stdout
    assert "two (16, 16, 3) disabled:" in r.stdout

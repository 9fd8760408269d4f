"""Process exits (issue 27): every route to exit 0 writes the image or says why not. A
plugin's ``posix._exit`` or ``os.execv`` is stopped at its boundary like ``os._exit``; an
exit from a thread a plugin started is one line and exit 1; Ctrl-C, a real SIGINT or a
``KeyboardInterrupt`` a plugin raises, is one line and exit 130 in every command. What
could end the process runs in a subprocess."""
from __future__ import annotations

import subprocess
import sys

import pytest

from planefx import process

from hostile_cases import ROOT, minimal, run_sub, write_project

PLUGIN = '''
import os, posix, threading
from planefx.passes.plugin import PluginPass
class P(PluginPass):
    name = "{name}"
    def draw(self, rc, frame, view):
        {body}
'''


def _render_with(tmp_path, body, name="bad"):
    folder = tmp_path / "plugins"
    folder.mkdir(exist_ok=True)
    (folder / f"{name}.py").write_text(PLUGIN.format(name=name, body=body))
    p = write_project(tmp_path, minimal(passes={name: {}}))
    return run_sub("render", p, "-o", tmp_path / "o.png",
                   env={"PLANEFX_PLUGIN_PATH": str(folder)})


@pytest.mark.parametrize("body, call", [
    ("posix._exit(0)", "os._exit(0)"),
    ("os.execv('/bin/true', ['true'])", "os.execv()"),
    ("posix.abort()", "os.abort()"),
])
def test_exits_in_a_plugin_call_are_stopped_at_its_boundary(tmp_path, body, call):
    o = _render_with(tmp_path, body)
    assert o.code == 0 and (tmp_path / "o.png").is_file(), o.stderr
    assert f"plugin pass 'bad' disabled: tried to end the process ({call}) in draw" in o.stderr


@pytest.mark.parametrize("body, call", [
    ("t = threading.Thread(target=os._exit, args=(0,)); t.start(); t.join()", "os._exit(0)"),
    ("t = threading.Thread(target=posix._exit, args=(0,)); t.start(); t.join()",
     "os._exit(0)"),
])
def test_an_exit_from_a_plugin_s_thread_is_exit_1_and_one_line(tmp_path, body, call):
    o = _render_with(tmp_path, body)
    assert o.code == 1, (o.code, o.stderr)
    assert len(o.lines) == 1 and o.lines[0].startswith(f"planefx: {call} from thread "), o.stderr
    assert "outside any plugin call, ended the command before it finished" in o.lines[0]
    assert not (tmp_path / "o.png").exists()


def test_a_failing_plugin_thread_is_one_line_not_a_traceback(tmp_path):
    o = _render_with(tmp_path, "t = threading.Thread(target=lambda: 1 / 0); t.start(); "
                               "t.join()")
    assert o.code == 0 and "Traceback" not in o.stderr, o.stderr
    assert "failed: ZeroDivisionError: division by zero (at " in o.stderr


def test_a_keyboard_interrupt_from_a_plugin_is_exit_130(tmp_path):
    o = _render_with(tmp_path, "raise KeyboardInterrupt")
    assert o.code == 130 and o.lines == [
        "planefx: interrupted (Ctrl-C); outputs not yet written are not written"], o.stderr
    assert not (tmp_path / "o.png").exists()


#: sends this process a real SIGINT as it opens the project file (an audit hook), then runs
#: the command line
SIGINT_AT_OPEN = '''
import os, signal, sys
sys.path.insert(0, {root!r})
sent = []
def hook(event, args):
    if event == "open" and not sent and str(args[0]).endswith("p.json"):
        sent.append(1)
        os.kill(os.getpid(), signal.SIGINT)
sys.addaudithook(hook)
from planefx.cli import main
sys.exit(main(sys.argv[1:]))
'''


@pytest.mark.parametrize("command", ["render", "reference", "bench", "batch", "edit"])
def test_ctrl_c_is_exit_130_and_one_line_in_every_command(tmp_path, command):
    p = write_project(tmp_path, minimal())
    script = tmp_path / "sigint.py"
    script.write_text(SIGINT_AT_OPEN.format(root=str(ROOT)))
    args = {"render": ["-o", tmp_path / "o.png"], "reference": ["-o", tmp_path / "o.png"],
            "bench": ["--quick", "--out", tmp_path / "b"], "batch": ["--out", tmp_path / "b"],
            "edit": []}[command]
    env = {k: v for k, v in __import__("os").environ.items()
           if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    r = subprocess.run([sys.executable, str(script), command, str(p), *map(str, args)],
                       cwd=tmp_path, capture_output=True, text=True, timeout=120, env=env)
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert r.returncode == 130, (r.returncode, r.stderr)
    assert len(lines) == 1 and lines[0].startswith("planefx: interrupted"), r.stderr
    assert not (tmp_path / "o.png").exists()


def test_run_command_turns_every_way_out_into_an_exit_code():
    said = []
    assert process.run_command(lambda: 0, said.append) == 0
    assert process.run_command(lambda: sys.exit(0), said.append) == 1
    assert said[-1].startswith("failed: SystemExit(0) raised outside a plugin's contained")

    def interrupted():
        raise KeyboardInterrupt

    assert process.run_command(interrupted, said.append) == 130
    assert said[-1].startswith("interrupted (Ctrl-C)") and len(said) == 2


def test_an_exception_in_a_finalizer_is_one_line(tmp_path):
    o = _render_with(tmp_path, "type('D', (), {'__del__': lambda s: 1 / 0})()")
    assert o.code == 0 and "Traceback" not in o.stderr, o.stderr
    assert "planefx: ignored: ZeroDivisionError: division by zero" in o.stderr


SIGINT_IGNORED = '''
import os, signal
from planefx.passes.plugin import PluginPass
class P(PluginPass):
    name = "deaf"
    def setup(self, rc):
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    def draw(self, rc, frame, view):
        os.kill(os.getpid(), signal.SIGINT)
'''


def test_ctrl_c_still_works_after_a_plugin_ignored_it(tmp_path):
    (tmp_path / "plugins").mkdir()
    (tmp_path / "plugins" / "deaf.py").write_text(SIGINT_IGNORED)
    p = write_project(tmp_path, minimal(passes={"deaf": {}}))
    o = run_sub("render", p, "-o", tmp_path / "o.png",
                env={"PLANEFX_PLUGIN_PATH": str(tmp_path / "plugins")})
    assert o.code == 130 and len(o.lines) == 1, (o.code, o.stderr)

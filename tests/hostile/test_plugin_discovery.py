"""Plugin discovery for hostile plugin folders (issue 13) and its reports (issue 19): only the
plugins a project names are imported, contained; refused, could not be loaded and not
installed are told apart; a misspelling gets a "did you mean"; ``--strict``."""
from __future__ import annotations

import json
import textwrap
import time

import pytest

from planefx.api import strict_problems
from planefx.passes.chain import FrameStats, PassReport
from planefx.passes.discovery import PLUGIN_PATH_ENV, declared_names, discover

from hostile_cases import minimal, rendered, run_cli, run_sub, write_project

GOOD = '''
from planefx.passes.plugin import PluginPass

class Glow(PluginPass):
    name = "glow"

    def draw(self, rc, frame, view):
        pass
'''


def folder_with(tmp_path, **files):
    folder = tmp_path / "plugins"
    folder.mkdir(exist_ok=True)
    for stem, text in files.items():
        (folder / f"{stem}.py").write_text(textwrap.dedent(text))
    return folder


HOSTILE = {"bomb": "import os\nos._exit(3)\n", "sleepy": "import time\ntime.sleep(3600)\n",
           "quitter": "raise SystemExit(4)\n", "glow": GOOD}


def test_a_project_naming_no_plugin_imports_none(tmp_path):
    folder = folder_with(tmp_path, **HOSTILE)
    p = write_project(tmp_path, minimal())
    t0 = time.monotonic()
    o = run_sub("render", p, "-o", tmp_path / "o.png", env={PLUGIN_PATH_ENV: str(folder)})
    rendered(o, tmp_path / "o.png")
    assert o.stderr == "" and time.monotonic() - t0 < 60


def test_a_project_imports_only_the_plugins_it_names(tmp_path):
    folder = folder_with(tmp_path, **HOSTILE)
    p = write_project(tmp_path, minimal(passes={"glow": {}}))
    o = run_sub("render", p, "-o", tmp_path / "o.png", "--stats", tmp_path / "s.json",
                env={PLUGIN_PATH_ENV: str(folder)})
    rendered(o, tmp_path / "o.png")
    assert o.stderr == ""
    ran = {q["name"]: q["ran"] for q in json.loads((tmp_path / "s.json").read_text())["passes"]}
    assert ran["glow"]


@pytest.mark.parametrize("name, why", [
    ("bomb", "import failed: tried to end the process (os._exit(3)) in import"),
    ("sleepy", "import failed: did not return from import within 1 s"),
    ("quitter", "import failed: tried to end the process (SystemExit(4)) in import"),
])
def test_a_named_plugin_that_exits_or_hangs_at_import_could_not_be_loaded(tmp_path, name, why):
    folder = folder_with(tmp_path, **HOSTILE)
    p = write_project(tmp_path, minimal(passes={name: {}}))
    o = run_sub("render", p, "-o", tmp_path / "o.png", "--stats", tmp_path / "s.json",
                "--limit", "plugin_seconds=1", env={PLUGIN_PATH_ENV: str(folder)})
    rendered(o, tmp_path / "o.png")
    assert f"plugin pass {name!r} could not be loaded (project renders without it)" in o.stderr
    assert why in o.stderr, o.stderr
    assert "not installed" not in o.stderr
    rep = {q["name"]: q for q in json.loads((tmp_path / "s.json").read_text())["passes"]}
    assert rep[name]["reason"].startswith("could not be loaded: ")


def test_a_relative_plugin_path_entry_is_ignored_with_a_problem(tmp_path):
    folder_with(tmp_path, bomb=HOSTILE["bomb"])
    p = write_project(tmp_path, minimal(passes={"bomb": {}}))
    o = run_sub("render", p, "-o", tmp_path / "o.png", cwd=tmp_path,
                env={PLUGIN_PATH_ENV: "plugins"})
    rendered(o, tmp_path / "o.png")
    assert "PLANEFX_PLUGIN_PATH entry 'plugins' is relative (ignored" in o.stderr
    assert "plugin pass 'bomb' is not installed" in o.stderr


def test_declared_names_are_read_without_running_the_file(tmp_path):
    folder = folder_with(tmp_path, effects='''
        import os
        os._exit(9)
        class A:
            name = "alpha"
        class B:
            name: str = "beta"
            other = "gamma"
    ''', broken="def (:\n")
    assert declared_names(folder / "effects.py") == {"effects", "alpha", "beta"}
    assert declared_names(folder / "broken.py") == {"broken"}


# --- issue 19: what a named plugin that does not run is -------------------------------------

REFUSED = {
    "noname": '''
        from planefx.passes.plugin import PluginPass
        class NoName(PluginPass):
            name = ""
        PASSES = [NoName]
    ''',
    "baddefault": '''
        from planefx.passes.plugin import PluginPass
        class Bad(PluginPass):
            name = "baddefault"
            settings_schema = {"n": (int, "three")}
    ''',
    "stringafter": '''
        from planefx.passes.plugin import PluginPass
        class S(PluginPass):
            name = "stringafter"
            after = "transparent"
    ''',
}


@pytest.mark.parametrize("name", sorted(REFUSED))
def test_a_refused_plugin_is_not_also_not_installed(tmp_path, monkeypatch, name):
    folder = folder_with(tmp_path, **{name: REFUSED[name]})
    monkeypatch.setenv(PLUGIN_PATH_ENV, str(folder))
    p = write_project(tmp_path, minimal(passes={name: {}}))
    o = run_cli("render", p, "-o", tmp_path / "o.png", "--stats", tmp_path / "s.json")
    rendered(o, tmp_path / "o.png")
    assert f"plugin pass {name!r} was refused when it registered" in o.stderr, o.stderr
    assert "not installed" not in o.stderr
    stats = json.loads((tmp_path / "s.json").read_text())
    rep = {q["name"]: q for q in stats["passes"]}[name]
    assert rep["reason"].startswith("refused: ") and not rep["ran"]
    assert strict_problems(stats) == [f"plugin pass {name!r}: {rep['reason']}"]
    o = run_cli("render", p, "-o", tmp_path / "o.png", "--strict")
    assert o.code == 1 and f"--strict: plugin pass {name!r}: refused" in o.stderr


def test_could_not_be_loaded_and_not_installed_are_told_apart(tmp_path):
    folder = folder_with(tmp_path, broken="import nonexistent_module_xyz\n", glow=GOOD)
    reg = discover([folder], entry_points=False, names={"broken", "glw", "zzz"})
    _, problems = reg.instantiate({"broken": {}, "glw": {}, "zzz": {}})
    by = {p.name: p for p in problems}
    assert by["broken"].kind == "unloadable"
    assert by["broken"].reason.startswith("could not be loaded: ") and \
        "ModuleNotFoundError" in by["broken"].reason
    assert by["glw"] == ("plugin pass 'glw' is not installed (did you mean 'glow'?) "
                         "(project renders without it)")
    assert by["glw"].kind == "missing" and by["glw"].reason == \
        "not installed (did you mean 'glow'?)"
    assert by["zzz"].reason == "not installed"
    assert "glow" not in reg.plugins  # only named plugins are imported...
    assert "glow" in reg.available    # ...but every one is known for the hint


def test_a_misspelled_bundled_plugin_gets_a_did_you_mean(tmp_path):
    p = write_project(tmp_path, minimal(passes={"fgo": {"density": 0.2}}))
    o = run_cli("render", p, "-o", tmp_path / "o.png")
    rendered(o, tmp_path / "o.png")
    assert "plugin pass 'fgo' is not installed (did you mean 'fog'?)" in o.stderr


def test_strict_exits_1_for_a_missing_plugin_and_0_when_all_run(tmp_path):
    p = write_project(tmp_path, minimal(passes={"nosuch": {}}))
    o = run_cli("render", p, "-o", tmp_path / "o.png", "--strict")
    assert o.code == 1 and (tmp_path / "o.png").is_file()
    assert "planefx: --strict: plugin pass 'nosuch': not installed" in o.stderr
    p = write_project(tmp_path, minimal(passes={"fog": {"density": 0.1}, "outline": {
        "enabled": False}}))
    assert run_cli("render", p, "-o", tmp_path / "o.png", "--strict").code == 0


def test_strict_problems_reads_stats_and_their_json():
    stats = FrameStats(8, 8, 1.0, [
        PassReport("opaque", True), PassReport("fog", False, 0.0, "disabled in the project"),
        PassReport("glow", False, 0.0, "disabled: raised RuntimeError: x"),
        PassReport("tint", False, 0.0, "not installed (did you mean 'tilt'?)"),
        PassReport("shadow", False, 0.0, "disabled on the command line"),
        PassReport("haze", False, 0.0, "could not be loaded: boom")])
    want = ["plugin pass 'glow': disabled: raised RuntimeError: x",
            "plugin pass 'tint': not installed (did you mean 'tilt'?)",
            "plugin pass 'haze': could not be loaded: boom"]
    assert strict_problems(stats) == want
    assert strict_problems(stats.as_json()) == want


def test_the_editor_s_full_discovery_survives_hostile_imports(tmp_path):
    """The editor imports every plugin (its pass panel lists them): each hostile import is a
    problem, none ends or hangs the process."""
    folder = folder_with(tmp_path, **HOSTILE)
    t0 = time.monotonic()
    reg = discover([folder], entry_points=False, plugin_seconds=1)
    assert time.monotonic() - t0 < 20
    assert reg.names() == ["glow"]
    text = "\n".join(reg.problems)
    assert "bomb.py: import failed: tried to end the process (os._exit(3)) in import" in text
    assert "sleepy.py: import failed: did not return from import within 1 s" in text
    assert "quitter.py: import failed: tried to end the process (SystemExit(4))" in text

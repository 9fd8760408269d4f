"""What a project hears of its plugin passes: a refused or unloadable one said once (on stderr
and in ``problems``), one disabled at set-up or draw listed in ``stats.problems`` (the API's
and ``--stats``'), a pass without ``draw()`` named with its file, a missing ``.glsl`` file
named with where it was looked for."""
from __future__ import annotations

import json

import pytest

import planefx
from planefx.cli import main
from planefx.passes.discovery import PLUGIN_PATH_ENV
from plugscenes import BOX, FLOOR, project_dict

PLUGINS = '''
from planefx.passes.plugin import PluginPass


class ReadsInMirrors(PluginPass):
    name = "reflected_post"
    reads = ("color",)
    in_reflections = True

    def draw(self, rc, frame, view):
        pass


class NoDraw(PluginPass):
    name = "nodraw"


class NoGlsl(PluginPass):
    name = "noglsl"

    def setup(self, rc):
        self.fs = self.load_fullscreen(rc.ctx, "missing.glsl")

    def draw(self, rc, frame, view):
        pass
'''
NAMES = ("reflected_post", "nodraw", "noglsl", "broken")


@pytest.fixture
def project(tmp_path, monkeypatch):
    folder = tmp_path / "plugins"
    folder.mkdir()
    (folder / "several.py").write_text(PLUGINS)
    (folder / "broken.py").write_text("raise RuntimeError('no import for you')\n")
    monkeypatch.setenv(PLUGIN_PATH_ENV, str(folder))
    path = tmp_path / "p.json"
    path.write_text(json.dumps(project_dict([FLOOR, BOX], plugins={n: {} for n in NAMES})))
    return path


def _check(problems: list[str], folder):
    assert len(problems) == len(NAMES), problems  # one line each, none restated
    by_name = {n: [p for p in problems if f"'{n}'" in p] for n in NAMES}
    assert all(len(lines) == 1 for lines in by_name.values()), by_name
    assert "was refused" in by_name["reflected_post"][0] and "in_reflections" in by_name[
        "reflected_post"][0]
    assert "could not be loaded" in by_name["broken"][0] and "no import for you" in by_name[
        "broken"][0]
    assert by_name["nodraw"][0].startswith("plugin pass 'nodraw' disabled: raised "
                                           "NotImplementedError: NoDraw (")
    assert f"{folder / 'several.py'}) defines no draw(self, rc, frame, view) method" in by_name[
        "nodraw"][0]
    assert by_name["noglsl"][0].startswith("plugin pass 'noglsl' disabled: setup failed: "
                                           "raised GlslError: ")
    assert f"{folder / 'missing.glsl'}: no such GLSL file next to NoGlsl's module" in by_name[
        "noglsl"][0]


def test_the_cli_says_each_once_and_lists_them_in_stats(project, tmp_path, capsys):
    code = main(["render", str(project), "-o", str(tmp_path / "o.png"), "--stats",
                 str(tmp_path / "s.json")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 0
    stats = json.loads((tmp_path / "s.json").read_text())
    _check(stats["problems"], tmp_path / "plugins")
    _check([line.removeprefix("planefx: ") for line in err], tmp_path / "plugins")
    reasons = {p["name"]: p["reason"] for p in stats["passes"] if not p["ran"]}
    assert reasons["noglsl"].startswith("disabled: setup failed")
    assert reasons["reflected_post"].startswith("refused: ")


def test_the_api_lists_them_in_stats_problems(project):
    with planefx.Renderer() as r:
        _, stats = r.render(project)
        _check(stats.problems, project.parent / "plugins")
        _, again = r.render(project, repeat=2)  # a disabled pass stays listed, medians too
        _check(again.problems, project.parent / "plugins")

"""Discovery (plugin folders, entry points), registration rules, ordering and settings."""
from __future__ import annotations

import json
import textwrap
from typing import Annotated, Literal

import pytest

from planefx.passes.base import Pass
from planefx.passes.chain import ChainError, order_passes
from planefx.passes.discovery import ENTRY_POINT_GROUP, PLUGIN_PATH_ENV, discover
from planefx.passes.plugin import RGB, PluginPass, Range, validate_settings
from planefx.passes.registry import PluginRegistry, reports
from planefx.passes.settings import SettingsError as PluginSettingsError
from planefx.passes.settings import describe_setting
from planefx.passes.builtin import builtin_passes

GOOD = '''
from planefx.passes.plugin import PluginPass

class {cls}(PluginPass):
    name = "{name}"
    settings_schema = {{"strength": (float, 0.5)}}

    def draw(self, rc, frame, view):
        pass
'''


def write(folder, stem, text):
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{stem}.py").write_text(textwrap.dedent(text))


def test_bundled_plugins_are_found_in_the_checkout_folder():
    reg = discover(entry_points=False)
    assert reg.names() == ["fog", "outline", "tonemap"]
    assert reg.problems == []
    assert reg["outline"].source.endswith("plugins/outline.py")


def test_folder_scan_and_its_problems(tmp_path):
    write(tmp_path, "glow", GOOD.format(cls="Glow", name="glow"))
    write(tmp_path, "_helper", "raise RuntimeError('never imported')")
    write(tmp_path, "broken", "import nonexistent_module_xyz\n")
    write(tmp_path, "syntax", "def oops(:\n")
    write(tmp_path, "dup", GOOD.format(cls="Glow2", name="glow"))
    write(tmp_path, "builtin", GOOD.format(cls="Shadowy", name="shadow"))
    write(tmp_path, "notpass", "class Thing: name = 'thing'\nPASSES = [Thing]\n")
    write(tmp_path, "empty", "X = 1\n")
    write(tmp_path, "badschema", '''
        from planefx.passes.plugin import PluginPass
        class Bad(PluginPass):
            name = "bad"
            settings_schema = {"n": (int, "three"), "s": (set, set())}
    ''')
    reg = discover([tmp_path], entry_points=False)
    assert reg.names() == ["glow"]
    text = "\n".join(reg.problems)
    assert f"{tmp_path / 'broken.py'}: import failed: ModuleNotFoundError" in text
    assert f"{tmp_path / 'syntax.py'}: import failed: SyntaxError" in text
    assert f"(at {tmp_path / 'syntax.py'}:1)" in text  # the file's line, not importlib's
    assert "duplicate plugin pass name 'glow', already registered from" in text
    assert "is named 'shadow', a built-in pass (ignored)" in text
    assert "is not a Pass subclass (ignored)" in text
    assert f"{tmp_path / 'empty.py'}: defines no plugin pass" in text
    assert "settings_schema['n']: default must be an integer" in text
    assert "never imported" not in text
    assert len(reg.problems) == 7


def test_env_path_adds_folders(tmp_path, monkeypatch):
    write(tmp_path / "a", "glow", GOOD.format(cls="Glow", name="glow"))
    write(tmp_path / "b", "haze", GOOD.format(cls="Haze", name="haze"))
    monkeypatch.setenv(PLUGIN_PATH_ENV, f"{tmp_path / 'a'}:{tmp_path / 'nowhere'}:{tmp_path / 'b'}")
    reg = discover(entry_points=False)
    assert reg.names() == ["fog", "outline", "tonemap", "glow", "haze"]


def test_entry_points(tmp_path, monkeypatch):
    pkg = tmp_path / "planefx_glow"
    pkg.mkdir()
    (pkg / "__init__.py").write_text(GOOD.format(cls="Glow", name="glow")
                                     + GOOD.format(cls="Haze", name="haze"))
    dist = tmp_path / "planefx_glow-1.0.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: planefx-glow\nVersion: 1.0\n")
    (dist / "entry_points.txt").write_text(
        f"[{ENTRY_POINT_GROUP}]\nglow = planefx_glow:Glow\nhaze = planefx_glow\n"
        "fizz = planefx_glow_missing:Fizz\nnum = json:dumps\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    reg = discover([])
    assert reg.names() == ["glow", "haze"]  # the module entry point adds haze; glow once
    assert reg["glow"].source == "entry point glow = planefx_glow:Glow (planefx-glow)"
    text = "\n".join(reg.problems)
    assert ("entry point fizz = planefx_glow_missing:Fizz (planefx-glow): import failed: "
            "ModuleNotFoundError") in text
    assert "entry point num = json:dumps (planefx-glow): <function dumps" in text
    passes, problems = reg.instantiate({"fizz": {}})
    assert passes == [] and problems[0].startswith("plugin pass 'fizz' could not be loaded")


def test_instantiate_in_project_order_with_settings():
    reg = discover(entry_points=False)
    passes, problems = reg.instantiate({
        "outline": {"enabled": True, "objects": ["a"], "width_px": 5.0},
        "fog": {"enabled": False},
        "opaque": {"enabled": True},
        "smoke": {"enabled": True, "x": 1},
    })
    assert [p.name for p in passes] == ["outline", "fog"]
    assert passes[0].settings == {"enabled": True, "objects": ["a"], "color": (1.0, 0.6, 0.0),
                                  "alpha": 1.0, "width_px": 5}
    assert problems == ["plugin pass 'smoke' is not installed (project renders without it)"]
    [rep] = reports(problems)
    assert rep.as_json() == {"name": "smoke", "ran": False, "ms": 0.0, "reason": "not installed"}
    with pytest.raises(PluginSettingsError, match=r"^\$\.passes\.opaque\.sort: unknown field"):
        reg.instantiate({"opaque": {"sort": "x"}})


@pytest.mark.parametrize("raw, path, reason", [  # the project file's wording (one toolkit)
    ({"width_px": "3"}, "$.passes.outline.width_px", "must be an integer, got a string (\"3\")"),
    ({"width_px": 2.5}, "$.passes.outline.width_px", "must be an integer, got 2.5"),
    ({"colour": [1, 1, 1]}, "$.passes.outline.colour",
     "unknown field of passes.outline (did you mean 'color'?)"),
    ({"color": [1, 1]}, "$.passes.outline.color", "must have 3 elements, got 2"),
    ({"alpha": True}, "$.passes.outline.alpha", "must be a number, got a boolean (true)"),
    ({"enabled": "yes"}, "$.passes.outline.enabled",
     "must be true or false, got a string (\"yes\")"),
    ({"objects": "sphere"}, "$.passes.outline.objects",
     "must be an array, got a string (\"sphere\")"),
])
def test_settings_errors_name_the_json_path(raw, path, reason):
    reg = discover(entry_points=False)
    with pytest.raises(PluginSettingsError) as e:
        reg.instantiate({"outline": raw})
    assert (e.value.json_path, e.value.reason) == (path, reason)
    assert str(e.value) == f"{path}: {reason}"


def test_describe_setting_for_inspectors():
    from planefx.plugins.fog import FogSettings
    assert describe_setting(bool) == {"kind": "bool"}
    assert describe_setting(Annotated[int, Range(1, 16)]) == {"kind": "int", "min": 1, "max": 16}
    assert describe_setting(RGB) == {"kind": "rgb", "min": 0.0, "max": 1.0}
    assert describe_setting(Literal["exp", "linear"]) == {"kind": "choice",
                                                         "choices": ["exp", "linear"]}
    assert describe_setting(tuple[float, float]) == {"kind": "vector", "length": 2, "item": "float"}
    assert describe_setting(list[str]) == {"kind": "list", "item": "str"}
    rows = discover(entry_points=False).settings_for_editor("fog")
    assert [r["key"] for r in rows] == ["mode", "density", "start", "end",
                                        "color_from_background", "color"]
    assert rows[0] == {"key": "mode", "default": "exp", "kind": "choice",
                       "choices": ["exp", "linear"], "help": FogSettings._specs["mode"].field.help}


def test_nan_and_infinity_are_refused():
    from planefx.plugins.fog import FogPass
    for bad in (float("nan"), float("inf")):
        with pytest.raises(PluginSettingsError, match=r"\$\.passes\.fog\.density: must be a finite"):
            validate_settings(FogPass, {"density": bad})


# --- ordering -------------------------------------------------------------------------------

def plugin(name, after=(), before=()):
    return type(name.title(), (PluginPass,), {"name": name, "after": tuple(after),
                                              "before": tuple(before),
                                              "draw": lambda self, rc, frame, view: None})


def test_order_follows_after_and_before():
    reg = PluginRegistry()
    for cls in (plugin("late"), plugin("early", after=("opaque",), before=("shadow",)),
                plugin("mid", after=("early",), before=("transparent",))):
        assert reg.register(cls, "test")
    passes, problems = reg.instantiate({"late": {}, "early": {}, "mid": {}})
    assert problems == []
    chain = [p.name for p in order_passes([*builtin_passes(), *passes])]
    assert chain == ["reflection", "opaque", "early", "shadow", "mid", "transparent", "late"]


def test_order_errors_in_the_chain_and_in_a_project():
    early = plugin("early", after=("fog",))
    with pytest.raises(ChainError, match="ordered against unknown pass 'fog'"):
        order_passes([*builtin_passes(), early()])
    a, b = plugin("a", after=("b",)), plugin("b", after=("a",))
    with pytest.raises(ChainError, match="cyclic pass order"):
        order_passes([*builtin_passes(), a(), b()])
    loop = plugin("loop", after=("transparent",), before=("opaque",))
    with pytest.raises(ChainError, match="cyclic"):
        order_passes([*builtin_passes(), loop()])

    reg = PluginRegistry()
    for cls in (early, a, b, loop):
        reg.register(cls, "test")
    passes, problems = reg.instantiate({"early": {}, "a": {}, "b": {}, "loop": {}})
    assert [p.name for p in passes] == ["early", "a"]
    assert passes[0].after == () and type(passes[0]).after == ("fog",)
    assert passes[1].after == ()  # b could not join: a's constraint on it is dropped
    assert problems[0].startswith("plugin pass 'b' cannot be placed in the chain: cyclic")
    assert problems[1].startswith("plugin pass 'loop' cannot be placed in the chain")
    assert problems[2:] == [
        "plugin pass 'early' is ordered after 'fog', not in this chain (that constraint is ignored)",
        "plugin pass 'a' is ordered after 'b', not in this chain (that constraint is ignored)"]
    assert [r.name for r in reports(problems)] == ["b", "loop"]


# --- settings round trip --------------------------------------------------------------------

def test_settings_round_trip_through_a_project_file(tmp_path, projects_dir):
    from planefx.editor.project import load_project, save_project
    reg = discover(entry_points=False)
    project = load_project(projects_dir / "plugins.json")
    first = {p.name: p.settings for p in reg.instantiate(project.passes.plugins)[0]}
    assert set(first) == {"fog", "outline"}
    # what an editor does: change settings, write them back in the file's form, save, load
    first["outline"].width_px = 5
    first["outline"].enabled = False
    project.passes.plugins["outline"] = first["outline"].to_json()
    save_project(project, tmp_path / "p.json")
    again = load_project(tmp_path / "p.json")
    assert list(again.passes.plugins) == ["fog", "outline"]
    assert again.passes.plugins["outline"]["enabled"] is False
    second = {p.name: p.settings for p in reg.instantiate(again.passes.plugins)[0]}
    assert second == first
    data = json.loads((tmp_path / "p.json").read_text())
    assert data["passes"]["outline"]["width_px"] == 5


def test_plain_pass_subclasses_are_plugins_too():
    class Plain(Pass):
        name = "plain"

    reg = PluginRegistry()
    assert reg.register(Plain, "test")
    from plugscenes import frame
    assert not Plain().enabled(frame([], plugins={"plain": {"enabled": False}}))
    assert Plain().enabled(frame([], plugins={"plain": {}}))
    assert Plain().enabled(frame([]))

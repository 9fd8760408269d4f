"""``Range`` and ``ge``/``le`` bound int settings as they bound floats: in a project file, in
the rows the editor's inspector is drawn from, and in the editor's edit action."""
from __future__ import annotations

import textwrap

import pytest

from planefx.editor import actions
from planefx.editor.actions import passes as pass_actions
from planefx.editor.project import load_project
from planefx.editor.state import AppState
from planefx.passes.discovery import discover
from planefx.passes.plugin import validate_settings
from planefx.passes.settings import SettingsError

PLUGIN = textwrap.dedent('''
    from typing import Annotated
    from planefx.passes.plugin import Field, PassSettings, PluginPass, Range

    class Blur(PluginPass):
        name = "blur"
        settings_schema = {"taps": (Annotated[int, Range(1, 9)], 3)}

    class StepsSettings(PassSettings):
        steps: int = Field(4, ge=2, le=32, unit="steps", help="how many")

    class Steps(PluginPass):
        name = "steps"
        Settings = StepsSettings
''')


@pytest.fixture
def registry(tmp_path, monkeypatch):
    (tmp_path / "ranged.py").write_text(PLUGIN)
    reg = discover([tmp_path], entry_points=False)
    assert reg.names() == ["blur", "steps"] and reg.problems == []
    monkeypatch.setattr(pass_actions, "_found", [reg])  # the editor's registry, for this test
    return reg


@pytest.mark.parametrize("name, key, lo, hi", [("blur", "taps", 1, 9), ("steps", "steps", 2, 32)])
def test_int_bounds_everywhere(registry, projects_dir, name, key, lo, hi):
    cls = registry[name].cls
    row = next(r for r in registry.settings_for_editor(name) if r["key"] == key)
    assert (row["kind"], row["min"], row["max"]) == ("int", lo, hi)  # the inspector's bounds
    for bad in (lo - 1, hi + 1):
        with pytest.raises(SettingsError, match=rf"\$\.passes\.{name}\.{key}: must be in "
                                                rf"\[{lo}, {hi}\], got {bad}"):
            validate_settings(cls, {key: bad})
    with pytest.raises(SettingsError, match="must be an integer"):
        validate_settings(cls, {key: 2.5})
    state = AppState(project=load_project(projects_dir / "opaque.json"))
    with pytest.raises(ValueError, match=rf"{key} must be in \[{lo}, {hi}\], got {hi + 1}"):
        actions.set_setting(state, name, key, hi + 1)
    assert actions.set_setting(state, name, key, hi)
    assert state.project.passes.plugins[name][key] == hi

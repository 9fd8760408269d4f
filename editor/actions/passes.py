"""Pass switches and settings: one action for every setting of every pass, built-in or
plugin, checked against the pass's own declaration (:mod:`passes.settings`)."""
from __future__ import annotations

import copy
import functools

from planefx.passes.builtin import BUILTIN_PASS_NAMES, ChainSettings
from planefx.passes.plugin import validate_settings
from planefx.passes.settings import PassSettings, Settings, settings_class
from planefx.passes.validate import InputError

from ..build import build_frame
from ..scene import Project
from ..state import AppState
from .edits import flag as boolean
from .edits import record

__all__ = ["plugin_registry", "settings_class_of", "pass_settings", "set_setting",
           "set_pass_enabled", "pass_enabled", "frame_plugins", "render_frame"]


@functools.lru_cache(maxsize=1)
def plugin_registry():
    """The plugin passes found on this machine (:func:`passes.discovery.discover`, once)."""
    from planefx.passes.discovery import discover
    return discover()


def settings_class_of(name: str) -> type[PassSettings]:
    """The declared settings of pass ``name`` (a built-in with settings, or an installed
    plugin); ValueError for any other."""
    declared = ChainSettings.declared()
    if name in declared:
        return declared[name]
    reg = plugin_registry()
    if name not in reg:
        raise ValueError(f"no pass named {name!r} has settings")
    return settings_class(reg[name].cls)


def pass_settings(state: AppState, name: str) -> PassSettings:
    """Pass ``name``'s settings as it will render with them (defaults filled in)."""
    p = state.project.passes
    if name in ChainSettings.declared():
        return getattr(p, name)
    return validate_settings(plugin_registry()[name].cls, p.plugins.get(name, {}), name=name)


def _leaf(cls: type[Settings], key: str) -> tuple[type[Settings], list[str]]:
    """The settings class holding dotted ``key`` (e.g. ``stitching_offset.factor``)."""
    parts = key.split(".")
    for part in parts[:-1]:
        spec = cls._specs.get(part)
        if spec is None or spec.kind != "group":
            break
        cls = spec.group
    return cls, parts


def set_setting(state: AppState, name: str, key: str, value) -> bool:
    """Set setting ``key`` (dotted into groups: ``stitching_offset.factor``) of pass
    ``name`` to ``value``, checked as a project file's value is (a choice may be given as its
    text). One undo step per setting; a drag of one setting is one step until sealed."""
    cls, parts = _leaf(settings_class_of(name), key)
    spec = cls._specs.get(parts[-1])
    if spec is None:
        raise ValueError(f"pass {name!r} has no setting {key!r}")
    if spec.kind == "choice":
        value = next((c for c in spec.choices if str(c) == str(value)), value)
    try:
        new_value = cls.checked(parts[-1], value, path=key.rpartition(".")[0] or "$")
    except InputError as e:
        raise (TypeError if isinstance(e, TypeError) else ValueError)(
            f"{key} {e.reason}") from None
    current = pass_settings(state, name)
    target = current
    for part in parts[:-1]:
        target = target[part]
    if target[parts[-1]] == new_value:
        return False
    label = (f"{'enable' if new_value else 'disable'} {name}" if key == "enabled"
             else f"{name} {key}")
    if name in ChainSettings.declared():
        record(state, label, ("setting", name, key))
        target[parts[-1]] = new_value
    else:
        raw = copy.deepcopy(state.project.passes.plugins.get(name, {"enabled": True}))
        raw[key] = _jsonable(new_value)
        try:
            validate_settings(plugin_registry()[name].cls, raw, name=name)
        except InputError as e:  # a rule across settings (e.g. fog's end > start)
            raise ValueError(f"{e.json_path.rpartition('.')[2]} {e.reason}") from None
        record(state, label, ("setting", name, key))
        state.project.passes.plugins[name] = raw
    if key != "enabled":
        state.status = f"{label} = {_jsonable(new_value)}"
    state.changed()
    return True


def _jsonable(v):
    return [_jsonable(x) for x in v] if isinstance(v, (list, tuple)) else v


def set_pass_enabled(state: AppState, name: str, enabled) -> bool:
    """Switch a pass on or off. The project stores it for passes with settings (effects and
    plugins); a pass the file has no entry for (``opaque``) is switched for this session."""
    enabled = boolean(enabled, "enabled")
    if name in BUILTIN_PASS_NAMES and name not in ChainSettings.declared():
        if (name not in state.disabled_passes) == enabled:
            return False
        record(state, f"{'enable' if enabled else 'disable'} {name}")
        (state.disabled_passes.discard if enabled else state.disabled_passes.add)(name)
        state.changed()
        return True
    plugins = state.project.passes.plugins
    if name not in ChainSettings.declared() and name not in plugins:
        record(state, f"{'enable' if enabled else 'disable'} {name}")
        plugins[name] = {"enabled": enabled}
        state.changed()
        return True
    return set_setting(state, name, "enabled", enabled)


def pass_enabled(state: AppState, name: str) -> bool:
    """Is pass ``name`` switched on (in the project, or for this session)?"""
    s = state.project.passes.of(name)
    if s is not None:
        return bool(s.get("enabled", True))
    if name in BUILTIN_PASS_NAMES:
        return name not in state.disabled_passes
    return False  # a plugin the project does not name is off (see frame_plugins)


def frame_plugins(project: Project) -> dict[str, dict]:
    """The plugin settings to render ``project`` with: its own, and every other discovered
    plugin switched off (so an installed plugin the project does not name stays out of the
    picture, as in ``planefx render``)."""
    out = {name: {"enabled": False} for name in plugin_registry().names()}
    out.update(copy.deepcopy(project.passes.plugins))
    return out


def render_frame(project: Project, size_px=None):
    """The :class:`passes.frame.Frame` the editor renders ``project`` with (at ``size_px``,
    default the camera's size): :func:`editor.build.build_frame` with :func:`frame_plugins`.
    Used for the viewport and for PNG export alike."""
    frame = build_frame(project, size_px)
    frame.passes.plugins = frame_plugins(project)
    return frame

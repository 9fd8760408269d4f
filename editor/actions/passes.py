"""Pass switches and settings: one action for every setting of every pass, built-in or
plugin, checked against the pass's own declaration (:mod:`passes.settings`); the installed
plugins (found once, again on Reload Plugins)."""
from __future__ import annotations

import copy
import threading
import weakref

from planefx.passes.builtin import (BUILTIN_PASS_NAMES, BUILTIN_PASSES, ChainSettings,
                                    builtin_passes)
from planefx.passes.chain import order_passes
from planefx.passes.plugin import validate_settings
from planefx.passes.settings import PassSettings, Settings, settings_class
from planefx.passes.validate import InputError

from ..build import build_frame
from ..scene import Project
from ..state import AppState
from .edits import flag as boolean
from .edits import record, say

__all__ = ["plugin_registry", "settings_class_of", "pass_settings", "set_setting",
           "set_pass_enabled", "pass_enabled", "frame_plugins", "render_frame",
           "reload_plugins", "on_reload", "all_plugins_off"]

_found: list = []  # [the registry of the plugins found], once found
_found_lock = threading.Lock()
_on_reload: list[weakref.WeakMethod] = []


def plugin_registry():
    """The plugin passes found on this machine (:func:`passes.discovery.discover`, once per
    process, then again at each :func:`reload_plugins`)."""
    with _found_lock:
        if not _found:
            from planefx.passes.discovery import discover
            _found.append(discover())
        return _found[0]


def all_plugins_off(reg) -> tuple[list, list[str]]:
    """One instance of every plugin of ``reg``, switched off (each frame then carries the
    project's settings, :func:`frame_plugins`), and the problems instantiating them."""
    try:
        return reg.instantiate({name: {"enabled": False} for name in reg.names()})
    except ValueError as e:
        return [], [str(e)]


def on_reload(method) -> None:
    """Call bound ``method()`` after each :func:`reload_plugins` (e.g. the render thread's
    :meth:`~editor.render_thread.RenderThread.reload_passes`); held weakly."""
    _on_reload.append(weakref.WeakMethod(method))


def reload_plugins(state: AppState) -> None:
    """Reload Plugins: find the plugins again, importing their modules again from their
    files (:func:`passes.discovery.discover` with ``reload``), so an edited plugin runs as
    it is now without restarting the editor; then the pass panel lists the new chain, and
    whoever renders (:func:`on_reload`) rebuilds its passes. A plugin that no longer imports
    is reported like at start-up."""
    from planefx.passes.discovery import discover
    reg = discover(reload=True)
    with _found_lock:
        _found[:] = [reg]
    placed, problems = all_plugins_off(reg)
    for project in (p for p in (state.project, state.saved) if p is not None):
        try:
            project.passes.plugins = reg.validated(project.passes.plugins)
        except InputError as e:  # the plugin's declaration changed under the project
            problems.append(str(e))
    state.pass_names = [p.name for p in order_passes([*builtin_passes(), *placed])]
    state.pass_problems = [str(p) for p in (*reg.problems, *problems)]
    for ref in list(_on_reload):
        method = ref()
        if method is None:
            _on_reload.remove(ref)
        else:
            method()
    n = len(reg.names())
    state.status = (f"plugins reloaded: {n} found" + (f", {len(state.pass_problems)} "
                    f"problem{'s' if len(state.pass_problems) != 1 else ''}"
                    if state.pass_problems else ""))
    state.changed()


def _pass_class(name: str):
    """The class of pass ``name``: a built-in's or an installed plugin's; ValueError for any
    other."""
    classes = {**{p.name: p for p in BUILTIN_PASSES},
               **{n: plugin_registry()[n].cls for n in plugin_registry().names()}}
    if name not in classes:
        raise ValueError(f"no pass named {name!r} has settings")
    return classes[name]


def settings_class_of(name: str) -> type[PassSettings]:
    """The declared settings of pass ``name`` (a built-in or an installed plugin);
    ValueError for any other."""
    return settings_class(_pass_class(name))


def pass_settings(state: AppState, name: str) -> PassSettings:
    """Pass ``name``'s settings as it will render with them (defaults filled in): the
    project's validated settings object, or the declared defaults when the project does not
    name the pass."""
    return validate_settings(_pass_class(name), state.project.passes.of(name) or {}, name=name)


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
    text), then the whole settings as the pass checks them (rules across settings, e.g.
    fog's end > start). One undo step per setting; a drag of one setting is one step until
    sealed."""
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
    new = copy.deepcopy(pass_settings(state, name))
    target = new
    for part in parts[:-1]:
        target = target[part]
    named = state.project.passes.of(name) is not None  # switching on an unnamed plugin names it
    if target[parts[-1]] == new_value and (named or key != "enabled"):
        return False
    target[parts[-1]] = new_value
    try:
        new = validate_settings(_pass_class(name), new.to_json(), name=name)
    except InputError as e:
        raise ValueError(f"{e.json_path.rpartition('.')[2]} {e.reason}") from None
    label = (f"{'enable' if new_value else 'disable'} {name}" if key == "enabled"
             else setting_words(name, key))
    record(state, label, ("setting", name, key))
    state.project.passes.put(name, new)
    if key != "enabled":
        state.status = f"{label} {say(new_value)}"  # the undo step's name has no value
    state.changed()
    return True


def setting_words(name: str, key: str) -> str:
    """A setting as people say it: ``Shadow: stitching offset`` (``shadow``,
    ``stitching_offset.enabled``), ``Transparent: peel layers``."""
    parts = key.split(".")
    if parts[-1] == "enabled" and len(parts) > 1:
        parts = parts[:-1]
    return f"{name.capitalize()}: " + " ".join(p.replace("_", " ") for p in parts)


def set_pass_enabled(state: AppState, name: str, enabled) -> bool:
    """Switch a pass on or off. The project stores it for passes with settings (effects and
    plugins); a pass that has none (``opaque``) is switched for this session."""
    enabled = boolean(enabled, "enabled")
    if name in BUILTIN_PASS_NAMES and name not in ChainSettings.declared():
        if (name not in state.disabled_passes) == enabled:
            return False
        record(state, f"{'enable' if enabled else 'disable'} {name}")
        (state.disabled_passes.discard if enabled else state.disabled_passes.add)(name)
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

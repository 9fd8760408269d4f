"""Finding plugin passes: installed packages' entry points (group ``planefx.passes``), the
example plugins bundled with planefx (the ``planefx.plugins`` package), and plugin folders
(``$PLANEFX_PLUGIN_PATH``, ``os.pathsep`` separated, or the folders given to :func:`discover`):
every ``*.py`` file there whose name does not start with ``_``.

An entry point may load to a Pass subclass, a list/tuple of them, or a module. A module's
passes are its ``PASSES`` list when it has one, else every Pass subclass defined in it with
a non-empty ``name``. A failed import (naming its file or entry point) becomes a problem of
the registry, never an exception.
"""
from __future__ import annotations

import hashlib
import importlib
import importlib.metadata
import importlib.util
import os
import pkgutil
import sys
import types
from pathlib import Path

from .failures import describe
from .registry import PluginRegistry

__all__ = ["ENTRY_POINT_GROUP", "PLUGIN_PATH_ENV", "BUNDLED_PACKAGE", "discover",
           "plugin_folders", "load_file"]

ENTRY_POINT_GROUP = "planefx.passes"
PLUGIN_PATH_ENV = "PLANEFX_PLUGIN_PATH"
BUNDLED_PACKAGE = "planefx.plugins"


def plugin_folders(folders=None) -> list[Path]:
    """The folders scanned: ``folders`` if given, else those of ``$PLANEFX_PLUGIN_PATH``;
    duplicates and missing folders dropped."""
    if folders is None:
        folders = [f for f in os.environ.get(PLUGIN_PATH_ENV, "").split(os.pathsep) if f]
    out: list[Path] = []
    for f in folders:
        p = Path(f).expanduser().resolve()
        if p.is_dir() and p not in out:
            out.append(p)
    return out


def load_file(path: Path) -> types.ModuleType:
    """Import the plugin module at ``path`` under a private unique module name."""
    digest = hashlib.sha1(str(path.parent).encode()).hexdigest()[:10]
    mod_name = f"_planefx_plugin_{digest}_{path.stem}"
    spec = importlib.util.spec_from_file_location(mod_name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[mod_name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        sys.modules.pop(mod_name, None)
        raise
    return module


def _scan_folder(reg: PluginRegistry, folder: Path) -> None:
    for path in sorted(folder.glob("*.py")):
        if path.name.startswith("_"):
            continue
        try:
            module = load_file(path)
        except Exception as e:  # a plugin's bug: SyntaxError, ImportError, anything it raises
            why = f"{path}: import failed: {describe(e, prefer=str(path))}"
            reg.failed.setdefault(path.stem, why)
            reg._problem(why, path.stem)
            continue
        reg.register_module(module, str(path))


def _scan_entry_points(reg: PluginRegistry) -> None:
    for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
        dist = getattr(ep, "dist", None)
        source = f"entry point {ep.name} = {ep.value}" + (f" ({dist.name})" if dist else "")
        try:
            obj = ep.load()
        except Exception as e:
            why = f"{source}: import failed: {describe(e)}"
            reg.failed.setdefault(ep.name, why)
            reg._problem(why, ep.name)
            continue
        if isinstance(obj, types.ModuleType):
            reg.register_module(obj, source)
        elif isinstance(obj, (list, tuple)):
            for cls in obj:
                reg.register(cls, source)
        else:
            reg.register(obj, source)


def _scan_bundled(reg: PluginRegistry) -> None:
    package = importlib.import_module(BUNDLED_PACKAGE)
    for info in pkgutil.iter_modules(package.__path__):
        if info.name.startswith("_"):
            continue
        source = f"{BUNDLED_PACKAGE}.{info.name}"
        try:
            module = importlib.import_module(source)
        except Exception as e:
            why = f"{source}: import failed: {describe(e)}"
            reg.failed.setdefault(info.name, why)
            reg._problem(why, info.name)
            continue
        reg.register_module(module, getattr(module, "__file__", None) or source)


def discover(folders=None, *, entry_points: bool = True, bundled: bool = True
             ) -> PluginRegistry:
    """Find plugin passes: entry points of group ``planefx.passes`` (unless ``entry_points`` is
    False), the bundled examples (unless ``bundled`` is False; with explicit ``folders`` they
    are left out), then the plugin folders (:func:`plugin_folders`). Never raises for a
    plugin's fault."""
    reg = PluginRegistry()
    if entry_points:
        _scan_entry_points(reg)
    if bundled and folders is None:
        _scan_bundled(reg)
    for folder in plugin_folders(folders):
        _scan_folder(reg, folder)
    return reg

"""Finding plugin passes: installed packages' entry points (group ``planefx.passes``), the
example plugins bundled with planefx (the ``planefx.plugins`` package), and plugin folders
(``$PLANEFX_PLUGIN_PATH``, ``os.pathsep`` separated, or the folders given to :func:`discover`):
every ``*.py`` file there whose name does not start with ``_``.

An entry point may load to a Pass subclass, a list/tuple of them, or a module. A module's
passes are its ``PASSES`` list when it has one, else every Pass subclass defined in it with
a non-empty ``name``.

``discover(names=...)`` (what ``planefx render`` does) imports only what may provide those
passes: a plugin file whose name is one of them or that assigns one of them as a string
literal to a class's ``name`` (read from its source without running it), an entry point of
that name; the other entry points only when a named pass is still missing then. Every import
is contained (:mod:`passes.containment`: a time budget, exits and any exception stopped), so
a broken plugin the project does not name costs nothing, and one it names is a problem of the
registry, never an exception.

A relative entry of ``$PLANEFX_PLUGIN_PATH`` is ignored, with a problem: it would depend on
the current directory (a render started in a shared folder would import its files).
"""
from __future__ import annotations

import ast
import hashlib
import importlib
import importlib.metadata
import importlib.util
import os
import pkgutil
import sys
import types
from pathlib import Path

from .builtin import BUILTIN_PASS_NAMES
from .containment import Containment, PluginFailure
from .registry import PluginRegistry

__all__ = ["ENTRY_POINT_GROUP", "PLUGIN_PATH_ENV", "BUNDLED_PACKAGE", "discover",
           "plugin_folders", "load_file", "reimport", "declared_names"]

ENTRY_POINT_GROUP = "planefx.passes"
PLUGIN_PATH_ENV = "PLANEFX_PLUGIN_PATH"
BUNDLED_PACKAGE = "planefx.plugins"
_MAX_SOURCE_BYTES = 1 << 20  # larger plugin files are matched by their file name only


def plugin_folders(folders=None, problems: list | None = None) -> list[Path]:
    """The folders scanned: ``folders`` if given, else those of ``$PLANEFX_PLUGIN_PATH``
    (``~`` expanded; a relative entry is ignored and said in ``problems``); duplicates and
    missing folders dropped."""
    if folders is None:
        folders = []
        for entry in os.environ.get(PLUGIN_PATH_ENV, "").split(os.pathsep):
            if not entry:
                continue
            if not Path(entry).expanduser().is_absolute():
                if problems is not None:
                    problems.append(f"{PLUGIN_PATH_ENV} entry {entry[:80]!r} is relative "
                                    f"(ignored: give an absolute path, or ~/...)")
                continue
            folders.append(entry)
    out: list[Path] = []
    for f in folders:
        p = Path(f).expanduser().resolve()
        if p.is_dir() and p not in out:
            out.append(p)
    return out


def _execute(module: types.ModuleType, path: Path) -> None:
    """Run the source of ``path`` as ``module`` (which is in ``sys.modules`` meanwhile),
    compiled now: never a cached ``.pyc``, which a file saved twice in one second with the
    same size would still match, and none is written into the plugin's folder."""
    exec(compile(path.read_bytes(), str(path), "exec", dont_inherit=True), module.__dict__)


def load_file(path: Path) -> types.ModuleType:
    """Import the plugin module at ``path`` under a private unique module name (afresh at
    every call: its source as it is now)."""
    digest = hashlib.sha1(str(path.parent).encode()).hexdigest()[:10]
    mod_name = f"_planefx_plugin_{digest}_{path.stem}"
    spec = importlib.util.spec_from_file_location(mod_name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[mod_name] = module
    try:
        _execute(module, path)
    except BaseException:
        sys.modules.pop(mod_name, None)
        raise
    return module


def reimport(name: str) -> types.ModuleType:
    """Module ``name`` imported again from its source file: a fresh module object (nothing of
    the old version lingers in it) that replaces the old one in ``sys.modules`` and in its
    package; if the new source fails, the old one stays there and the error is raised. A
    module not imported yet, or not from a ``.py`` file, is simply imported."""
    old = sys.modules.get(name)
    file = getattr(old, "__file__", None)
    if old is None or getattr(old, "__spec__", None) is None or not str(file).endswith(".py"):
        return importlib.import_module(name)
    fresh = importlib.util.module_from_spec(old.__spec__)
    sys.modules[name] = fresh
    try:
        _execute(fresh, Path(file))
    except BaseException:
        sys.modules[name] = old
        raise
    parent, _, child = name.rpartition(".")
    if parent in sys.modules:
        setattr(sys.modules[parent], child, fresh)
    return fresh


def _load_entry_point(ep, reload: bool):
    """What entry point ``ep`` names; with ``reload``, from its module imported again."""
    if not reload:
        return ep.load()
    obj = reimport(ep.module)
    for part in filter(None, (ep.attr or "").split(".")):
        obj = getattr(obj, part)
    return obj


def declared_names(path: Path) -> set[str]:
    """The pass names plugin file ``path`` may define, read without running it: its stem and
    every string literal assigned to ``name`` in a class body (empty set when the file cannot
    be read or parsed: it is then imported only when named by its stem)."""
    names = {path.stem}
    try:
        if path.stat().st_size > _MAX_SOURCE_BYTES:
            return names
        tree = ast.parse(path.read_bytes(), filename=str(path))
    except (OSError, SyntaxError, ValueError):
        return names
    for node in ast.walk(tree):
        if not isinstance(node, ast.ClassDef):
            continue
        for stmt in node.body:
            targets = (stmt.targets if isinstance(stmt, ast.Assign)
                       else [stmt.target] if isinstance(stmt, ast.AnnAssign) else [])
            value = getattr(stmt, "value", None)
            if (isinstance(value, ast.Constant) and isinstance(value.value, str)
                    and any(isinstance(t, ast.Name) and t.id == "name" for t in targets)):
                names.add(value.value)
    return names


class _Scan:
    """One discovery: what to import, the containment of imports, the registry filled."""

    def __init__(self, reg: PluginRegistry, names, seconds: float, reload: bool = False):
        self.reg = reg
        self.wanted = None if names is None else set(names) - set(BUILTIN_PASS_NAMES)
        self.guard = Containment(seconds=seconds)
        self.reload = reload

    def wants(self, candidates: set[str]) -> bool:
        self.reg.available.update(candidates)
        return self.wanted is None or bool(self.wanted & candidates)

    def missing(self) -> set[str]:
        r = self.reg
        return {n for n in self.wanted or () if n not in r.plugins and n not in r.failed
                and n not in r.refused}

    def load(self, source: str, candidates: set[str], importer, *args, place: str | None = None):
        """Import through ``importer(*args)``, contained; the module (or None, a problem)."""
        try:
            return self.guard.call(source, "import", importer, *args, prefer=place)
        except PluginFailure as e:
            why = f"{source}: import failed: {e.reason.removeprefix('raised ')}"
            for name in candidates:
                self.reg.failed.setdefault(name, why)
            self.reg._problem(why, None, kind="unloadable")
            return None

    def register_module(self, module, source: str, candidates: set[str]) -> None:
        """Register ``module``'s passes; a candidate name it was imported for that did not
        register is *refused* (with the module's problems), not missing."""
        first = len(self.reg.problems)
        self.reg.register_module(module, source)
        said = "; ".join(self.reg.problems[first:])
        for name in candidates:
            if said and name not in self.reg.plugins:
                self.reg.refused.setdefault(name, said)

    def folder(self, folder: Path) -> None:
        for path in sorted(folder.glob("*.py")):
            if path.name.startswith("_"):
                continue
            names = declared_names(path)
            if not self.wants(names):
                continue
            module = self.load(str(path), names, load_file, path, place=str(path))
            if module is not None:
                self.register_module(module, str(path), names)

    def bundled(self) -> None:
        package = importlib.import_module(BUNDLED_PACKAGE)
        for info in pkgutil.iter_modules(package.__path__):
            if info.name.startswith("_"):
                continue
            source = f"{BUNDLED_PACKAGE}.{info.name}"
            file = Path(info.module_finder.path) / f"{info.name}.py"
            names = declared_names(file) if file.is_file() else {info.name}
            if not self.wants(names):
                continue
            importer = reimport if self.reload else importlib.import_module
            module = self.load(source, names, importer, source, place=str(file))
            if module is not None:
                self.register_module(module, getattr(module, "__file__", None) or source,
                                     names)

    def entry_points(self, *, rest: bool) -> None:
        """The entry points named like a wanted pass (all of them when not lazy); with
        ``rest``, those left, if a wanted pass is still missing."""
        eps = list(importlib.metadata.entry_points(group=ENTRY_POINT_GROUP))
        self.reg.available.update(ep.name for ep in eps)
        if rest and not self.missing():
            return
        for ep in eps:
            first_round = self.wanted is None or ep.name in self.wanted
            if first_round == rest:
                continue
            dist = getattr(ep, "dist", None)
            source = f"entry point {ep.name} = {ep.value}" + (f" ({dist.name})" if dist else "")
            obj = self.load(source, {ep.name}, _load_entry_point, ep, self.reload)
            if obj is None:
                continue
            if isinstance(obj, types.ModuleType):
                self.register_module(obj, source, {ep.name})
            elif isinstance(obj, (list, tuple)):
                for cls in obj:
                    self.reg.register(cls, source)
            else:
                self.reg.register(obj, source)


def discover(folders=None, *, entry_points: bool = True, bundled: bool = True,
             names=None, plugin_seconds: float = 10.0, reload: bool = False) -> PluginRegistry:
    """Find plugin passes: entry points of group ``planefx.passes`` (unless ``entry_points`` is
    False), the bundled examples (unless ``bundled`` is False; with explicit ``folders`` they
    are left out), then the plugin folders (:func:`plugin_folders`). With ``names``, only what
    may provide those passes is imported (see the module docstring). Each import may take
    ``plugin_seconds``. Never raises for a plugin's fault.

    Plugin folders' files are imported afresh at every discovery; the modules of the bundled
    package and of entry points once per process, unless ``reload`` (the editor's Reload
    Plugins) imports them again from their source (:func:`reimport`)."""
    reg = PluginRegistry()
    scan = _Scan(reg, names, plugin_seconds, reload)
    if scan.wanted is not None and not scan.wanted:
        return reg  # the project names no plugin: nothing is imported
    if entry_points:
        scan.entry_points(rest=False)
    if bundled and folders is None:
        scan.bundled()
    notes: list[str] = []
    for folder in plugin_folders(folders, notes):
        scan.folder(folder)
    for note in notes:
        reg._problem(note, None, kind="path")
    if entry_points and scan.wanted is not None:
        scan.entry_points(rest=True)
    return reg

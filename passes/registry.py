"""Plugin passes: discovery, registration, settings validation and instantiation.

A plugin is a :class:`~passes.base.Pass` subclass with a ``name`` (usually a
:class:`PluginPass`). It is found in two places:

- installed packages: entry points of the group ``planefx.passes``. An entry point may load to
  a Pass subclass, a list/tuple of them, or a module (read as below);
- plugin folders: every ``*.py`` file whose name does not start with ``_`` in the checkout's
  ``plugins/`` folder, then in each folder of ``$PLANEFX_PLUGIN_PATH`` (``os.pathsep``
  separated), or in the folders given to :func:`discover`.

A module's passes are its ``PASSES`` list when it has one, else every Pass subclass defined in
that module with a non-empty ``name``. Nothing a plugin does wrong stops discovery: a failed
import (naming its file or entry point), a non-pass, a duplicate name, a built-in pass name or
a bad settings schema each become a line of :attr:`PluginRegistry.problems`.

Settings: ``settings_schema`` maps each key to ``(type, default)``. Types are ``bool``,
``int``, ``float``, ``str``, ``Literal[...]`` (a choice), ``tuple[float, float, float]`` (fixed
length, also ``tuple[float, ...]``), ``list[str]`` (any length), and those wrapped in
``Annotated[T, Range(lo, hi)]``; :data:`RGB` is a colour (three floats in [0, 1]). In a project
file they live under ``"passes": {"<name>": {"enabled": true, "<key>": value, ...}}``; the
``enabled`` key is every plugin's own and not part of its schema. Values are kept JSON-native
(tuples and lists as lists, numbers as int/float).
"""
from __future__ import annotations

import copy
import hashlib
import importlib.metadata
import importlib.util
import inspect
import json
import math
import os
import sys
import traceback
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np

from planefx.bundled import bundled_dir

from .base import Pass
from .chain import ChainError, PassReport, order_passes
from .frame import Frame
from .jsonpath import child as _child
from .renderer import BUILTIN_PASS_NAMES

ENTRY_POINT_GROUP = "planefx.passes"
PLUGIN_PATH_ENV = "PLANEFX_PLUGIN_PATH"
DEFAULT_PLUGIN_DIR = bundled_dir("plugins")

__all__ = ["ENTRY_POINT_GROUP", "PLUGIN_PATH_ENV", "DEFAULT_PLUGIN_DIR", "RGB", "Range",
           "PluginPass", "PluginMeshes", "PluginInfo", "PluginProblem", "PluginRegistry", "PluginSettingsError",
           "discover", "plugin_folders", "validate_settings", "settings_to_json",
           "describe_setting", "check_schema"]


# --- settings types ---------------------------------------------------------------------------

@dataclass(frozen=True)
class Range:
    """``Annotated[int | float, Range(lo, hi)]``: inclusive bounds (None: unbounded)."""

    lo: float | None = None
    hi: float | None = None


#: A linear RGB colour: three floats in [0, 1] (the editor draws a colour picker).
RGB = Annotated[tuple[float, float, float], Range(0.0, 1.0), "rgb"]


class PluginSettingsError(ValueError):
    """A plugin setting in a project is wrong. ``json_path`` is like ``$.passes.outline.width``;
    ``str(e)`` is ``JSON_PATH: REASON`` (the CLI puts the file name in front)."""

    def __init__(self, json_path: str, reason: str):
        self.json_path = json_path
        self.reason = reason
        super().__init__(f"{json_path}: {reason}")




def _show(v: Any) -> str:
    s = json.dumps(v) if isinstance(v, (bool, int, float, str, list, dict, type(None))) else repr(v)
    return s if len(s) <= 40 else s[:37] + "..."


def _unwrap(tp) -> tuple[Any, Range | None, bool]:
    """(inner type, range, is_rgb) of a possibly ``Annotated`` type."""
    if typing.get_origin(tp) is Annotated:
        inner, *meta = typing.get_args(tp)
        rng = next((m for m in meta if isinstance(m, Range)), None)
        return inner, rng, "rgb" in meta
    return tp, None, False


def _type_name(tp) -> str:
    inner, rng, rgb = _unwrap(tp)
    if rgb:
        return "an RGB colour (3 numbers in [0, 1])"
    origin, args = typing.get_origin(inner), typing.get_args(inner)
    if origin is Literal:
        return "one of " + ", ".join(json.dumps(a) for a in args)
    if origin is tuple and not (len(args) == 2 and args[1] is Ellipsis):
        return f"an array of {len(args)} {_plural(args[0])}"
    if origin in (tuple, list):
        return f"an array of {_plural(args[0])}"
    return {bool: "a boolean", int: "an integer", float: "a number", str: "a string"}.get(
        inner, getattr(inner, "__name__", repr(inner)))


def _plural(tp) -> str:
    inner = _unwrap(tp)[0]
    return {bool: "booleans", int: "integers", float: "numbers", str: "strings"}.get(inner, "values")


def _check(tp, value: Any, path: str) -> Any:
    """``value`` as type ``tp`` wants it (JSON-native), or PluginSettingsError at ``path``."""
    inner, rng, _ = _unwrap(tp)
    origin, args = typing.get_origin(inner), typing.get_args(inner)

    def fail(why: str | None = None):
        raise PluginSettingsError(path, why or f"must be {_type_name(tp)}, got {_show(value)}")

    if origin is Literal:
        if value not in args or isinstance(value, bool) != any(isinstance(a, bool) for a in args):
            fail()
        return value
    if origin in (tuple, list):
        if not isinstance(value, (list, tuple)):
            fail()
        if origin is tuple and not (len(args) == 2 and args[1] is Ellipsis):
            if len(value) != len(args):
                fail(f"must be {_type_name(tp)}, got {len(value)} values")
            out = [_check(a, v, _child(path, i)) for i, (a, v) in enumerate(zip(args, value))]
        else:
            out = [_check(args[0], v, _child(path, i)) for i, v in enumerate(value)]
        if rng is not None:
            for i, v in enumerate(out):
                _check_range(rng, v, _child(path, i))
        return out
    if inner is bool:
        if not isinstance(value, bool):
            fail()
        return value
    if inner is int:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            fail()
        if isinstance(value, float) and not (math.isfinite(value) and value.is_integer()):
            fail()
        out = int(value)
    elif inner is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            fail()
        if not math.isfinite(value):
            fail(f"must be a finite number, got {value!r}")
        out = float(value) if isinstance(value, float) else value
    elif inner is str:
        if not isinstance(value, str):
            fail()
        out = value
    else:
        raise TypeError(f"unsupported settings type {tp!r}")
    if rng is not None:
        _check_range(rng, out, path)
    return out


def _check_range(rng: Range, v, path: str) -> None:
    if rng.lo is not None and v < rng.lo or rng.hi is not None and v > rng.hi:
        lo = "-inf" if rng.lo is None else f"{rng.lo:g}"
        hi = "inf" if rng.hi is None else f"{rng.hi:g}"
        raise PluginSettingsError(path, f"must be in [{lo}, {hi}], got {_show(v)}")


def describe_setting(tp) -> dict:
    """What an inspector needs to draw a widget for schema type ``tp``: ``{"kind": ...}`` with
    kind one of bool, int, float, str, choice (+ ``choices``), rgb, vector (+ ``length``,
    ``item``), list (+ ``item``); ``min``/``max`` when a :class:`Range` bounds it."""
    inner, rng, rgb = _unwrap(tp)
    origin, args = typing.get_origin(inner), typing.get_args(inner)
    d: dict[str, Any]
    if rgb:
        d = {"kind": "rgb"}
    elif origin is Literal:
        d = {"kind": "choice", "choices": list(args)}
    elif origin is tuple and not (len(args) == 2 and args[1] is Ellipsis):
        d = {"kind": "vector", "length": len(args), "item": describe_setting(args[0])["kind"]}
    elif origin in (tuple, list):
        d = {"kind": "list", "item": describe_setting(args[0])["kind"]}
    else:
        d = {"kind": {bool: "bool", int: "int", float: "float", str: "str"}[inner]}
    if rng is not None:
        if rng.lo is not None:
            d["min"] = rng.lo
        if rng.hi is not None:
            d["max"] = rng.hi
    return d


def check_schema(cls: type[Pass]) -> None:
    """Raise TypeError/ValueError unless ``cls.settings_schema`` is well formed: str keys other
    than ``enabled``, supported types, defaults of those types."""
    schema = cls.settings_schema
    if not isinstance(schema, dict):
        raise TypeError(f"settings_schema must be a dict, not {type(schema).__name__}")
    for key, spec in schema.items():
        if not isinstance(key, str) or not key or key == "enabled":
            raise ValueError(f"settings_schema key {key!r} is not allowed "
                             f"(non-empty strings other than 'enabled')")
        if not (isinstance(spec, tuple) and len(spec) == 2):
            raise TypeError(f"settings_schema[{key!r}] must be (type, default), got {spec!r}")
        tp, default = spec
        try:
            describe_setting(tp)
        except (KeyError, TypeError, IndexError):
            raise TypeError(f"settings_schema[{key!r}]: unsupported type {tp!r}") from None
        try:
            _check(tp, default, key)
        except PluginSettingsError as e:
            raise ValueError(f"settings_schema[{key!r}]: default {e.reason}") from None


def validate_settings(cls: type[Pass], raw: dict, *, name: str | None = None) -> dict:
    """The settings of ``cls`` from a project's ``raw`` dict (``enabled`` ignored): defaults
    filled in, values JSON-native. Unknown keys, wrong types and values that the pass's
    ``check_settings`` refuses raise :class:`PluginSettingsError` at ``$.passes.<name>.<key>``."""
    name = name or cls.name
    base = _child("$.passes", name)
    if not isinstance(raw, dict):
        raise PluginSettingsError(base, f"must be an object, got {_show(raw)}")
    schema = cls.settings_schema
    out = {}
    for key, value in raw.items():
        if key == "enabled":
            _check(bool, value, _child(base, key))
            continue
        if key not in schema:
            known = ", ".join(["enabled", *schema]) or "enabled"
            raise PluginSettingsError(_child(base, key),
                                      f"unknown setting of plugin pass {name!r}; known: {known}")
        out[key] = _check(schema[key][0], value, _child(base, key))
    settings = {k: copy.deepcopy(out[k]) if k in out else copy.deepcopy(_json_native(d))
                for k, (_, d) in schema.items()}
    check = getattr(cls, "check_settings", None)
    if check is not None:
        for key, reason in check(settings).items():
            raise PluginSettingsError(_child(base, key), reason)
    return settings


def _json_native(v: Any) -> Any:
    if isinstance(v, (list, tuple)):
        return [_json_native(x) for x in v]
    return v


def settings_to_json(settings: dict, *, enabled: bool = True) -> dict:
    """A plugin's entry for a project file's ``passes``: ``{"enabled": ..., **settings}``
    (a deep copy; validate it back with :func:`validate_settings`)."""
    return {"enabled": bool(enabled), **{k: _json_native(copy.deepcopy(v))
                                         for k, v in settings.items()}}


# --- the plugin base --------------------------------------------------------------------------

class PluginPass(Pass):
    """A convenient base for plugin passes.

    :meth:`Pass.enabled` already reads ``frame.passes.plugins[name]["enabled"]`` (default
    True). :meth:`settings_in` gives the settings to draw with: the frame's (so an editor's
    changes apply at once), else ``self.settings``. Override :meth:`check_settings` for
    checks the schema cannot express.
    """

    @classmethod
    def check_settings(cls, settings: dict) -> dict[str, str]:
        """{key: what is wrong} for settings that pass the schema but make no sense."""
        return {}

    def settings_in(self, frame: Frame) -> dict:
        raw = frame.passes.plugins.get(self.name)
        return self.settings if raw is None else validate_settings(type(self), raw)

    @classmethod
    def load_program(cls, ctx, glsl_file: str | Path):
        """A program from a ``.glsl`` file next to the plugin's module (both stages in one file,
        behind VERTEX_SHADER / FRAGMENT_SHADER, as ``passes/lit.glsl``)."""
        from .lit import load_program
        path = Path(inspect.getfile(cls)).with_name(str(glsl_file))
        return load_program(ctx, path.read_text())


class PluginMeshes:
    """Vertex arrays of scene meshes for a plugin's own ``program``: ``in_position`` (and
    ``in_normal`` when the program declares it) from :class:`~passes.frame.Mesh` data, uploaded
    once per mesh key as float32. :meth:`release` frees them."""

    def __init__(self, ctx, program) -> None:
        self.ctx, self.program = ctx, program
        self._normals = "in_normal" in program
        self._cache: dict[str, tuple[Any, Any]] = {}

    def vao(self, mesh):
        hit = self._cache.get(mesh.key)
        if hit is None:
            vbo = self.ctx.buffer(np.hstack([mesh.positions, mesh.normals]).astype(np.float32))
            layout = ((vbo, "3f 3f", "in_position", "in_normal") if self._normals
                      else (vbo, "3f 3x4", "in_position"))
            hit = self._cache[mesh.key] = (vbo, self.ctx.vertex_array(self.program, [layout]))
        return hit[1]

    def release(self) -> None:
        for vbo, vao in self._cache.values():
            vao.release()
            vbo.release()
        self._cache.clear()


# --- the registry -----------------------------------------------------------------------------

@dataclass(frozen=True)
class PluginInfo:
    """A registered plugin pass: its class and where it came from (file or entry point)."""

    name: str
    cls: type[Pass]
    source: str


class PluginProblem(str):
    """A problem message (a str) that also knows the pass ``name`` it concerns (or None) and,
    when it stops that pass from running at all, a short ``reason`` for ``--stats``."""

    name: str | None
    reason: str | None

    def __new__(cls, message: str, name: str | None = None, reason: str | None = None):
        s = super().__new__(cls, message)
        s.name, s.reason = name, reason
        return s

    def report(self) -> PassReport:
        """The pass's line in ``--stats``: not run, with the reason."""
        return PassReport(self.name or "?", False, 0.0, self.reason)


@dataclass
class PluginRegistry:
    """Plugin passes by name (discovery order), and what went wrong finding them."""

    plugins: dict[str, PluginInfo] = field(default_factory=dict)
    problems: list[str] = field(default_factory=list)
    #: source-derived names (entry point name, file stem) of plugins that failed to load
    failed: dict[str, str] = field(default_factory=dict)

    def names(self) -> list[str]:
        return list(self.plugins)

    def __contains__(self, name: str) -> bool:
        return name in self.plugins

    def __getitem__(self, name: str) -> PluginInfo:
        return self.plugins[name]

    def _problem(self, message: str, name: str | None = None) -> None:
        self.problems.append(PluginProblem(message, name))

    def register(self, obj: Any, source: str) -> bool:
        """Register pass class ``obj`` found in ``source``; False (and a problem) if refused."""
        if not (inspect.isclass(obj) and issubclass(obj, Pass)):
            self._problem(f"{source}: {obj!r} is not a Pass subclass (ignored)")
            return False
        name = obj.name
        what = f"{source}: plugin pass {obj.__qualname__}"
        if not isinstance(name, str) or not name.strip() or name != name.strip():
            self._problem(f"{what} has no usable name ({name!r}; ignored)")
            return False
        if name in BUILTIN_PASS_NAMES:
            self._problem(f"{what} is named {name!r}, a built-in pass (ignored)", name)
            return False
        prior = self.plugins.get(name)
        if prior is not None:
            if prior.cls is obj:
                return True
            self._problem(f"{what}: duplicate plugin pass name {name!r}, already registered "
                          f"from {prior.source} (ignored)", name)
            return False
        try:
            for attr in ("after", "before"):
                order = getattr(obj, attr)
                if not (isinstance(order, tuple) and all(isinstance(o, str) for o in order)):
                    raise TypeError(f"{attr} must be a tuple of pass names, not {order!r}")
            if not isinstance(obj.in_reflections, bool):
                raise TypeError(f"in_reflections must be a bool, not {obj.in_reflections!r}")
            check_schema(obj)
        except (TypeError, ValueError) as e:
            self._problem(f"{what} ({name!r}): {e} (ignored)", name)
            return False
        self.plugins[name] = PluginInfo(name, obj, source)
        return True

    def register_module(self, module: types.ModuleType, source: str) -> None:
        """Register the passes of ``module``: its ``PASSES``, else its own named Pass subclasses."""
        found = getattr(module, "PASSES", None)
        if found is None:
            found = [v for v in vars(module).values()
                     if inspect.isclass(v) and issubclass(v, Pass) and v.__module__ == module.__name__
                     and v.name]
            if not found:
                self._problem(f"{source}: defines no plugin pass (a Pass subclass with a name, "
                              f"or a PASSES list)")
        elif not isinstance(found, (list, tuple)):
            self._problem(f"{source}: PASSES must be a list of Pass subclasses, "
                          f"not {type(found).__name__}")
            return
        for cls in found:
            self.register(cls, source)

    # -- projects

    def instantiate(self, plugin_settings: dict[str, dict]) -> tuple[list[Pass], list[str]]:
        """One pass per plugin the project names (``frame.passes.plugins``), in file order,
        with validated settings.

        Returns ``(passes, problems)``; problems are :class:`PluginProblem` strings (a plugin
        not installed, one that failed to load or to construct, one whose ``after``/``before``
        names a pass not in the chain (that constraint is dropped) or that cannot be ordered):
        the project renders without those. Bad settings raise :class:`PluginSettingsError`.
        """
        from .renderer import builtin_passes
        passes: list[Pass] = []
        problems: list[str] = []
        builtins = builtin_passes()
        for name, raw in plugin_settings.items():
            if name in BUILTIN_PASS_NAMES:
                for key in raw:
                    if key != "enabled":
                        raise PluginSettingsError(_child(_child("$.passes", name), key),
                                                  f"unknown setting of the {name} pass")
                continue
            info = self.plugins.get(name)
            if info is None:
                if name in self.failed:
                    problems.append(PluginProblem(
                        f"plugin pass {name!r} could not be loaded (project renders without it): "
                        f"{self.failed[name]}", name, "could not be loaded"))
                else:
                    problems.append(PluginProblem(
                        f"plugin pass {name!r} is not installed (project renders without it)",
                        name, "not installed"))
                continue
            settings = validate_settings(info.cls, raw, name=name)
            try:
                p = info.cls()
            except Exception as e:
                problems.append(PluginProblem(
                    f"plugin pass {name!r} ({info.source}) failed to construct: "
                    f"{type(e).__name__}: {e} (project renders without it)", name,
                    f"construction failed: {type(e).__name__}: {e}"))
                continue
            p.settings = settings
            passes.append(p)
        placed: list[Pass] = []
        for p in passes:  # keep each plugin that can join those before it (in project order)
            trial = [*placed, p]
            try:
                order_passes([*builtins, *_without_unknown(trial, {q.name for q in trial})])
            except ChainError as e:
                problems.append(PluginProblem(
                    f"plugin pass {p.name!r} cannot be placed in the chain: {e} "
                    f"(project renders without it)", p.name, f"cannot be ordered: {e}"))
                continue
            placed.append(p)
        chain = set(BUILTIN_PASS_NAMES) | {p.name for p in placed}
        for p in placed:
            for attr in ("after", "before"):
                missing = [o for o in getattr(p, attr) if o not in chain]
                if missing:
                    setattr(p, attr, tuple(o for o in getattr(p, attr) if o in chain))
                    problems.append(PluginProblem(
                        f"plugin pass {p.name!r} is ordered {attr} "
                        f"{', '.join(map(repr, missing))}, not in this chain "
                        f"(that constraint is ignored)", p.name))
        return placed, problems

    def settings_for_editor(self, name: str) -> list[dict]:
        """The inspector of plugin ``name``: ``[{"key", "default", **describe_setting}]``."""
        return [{"key": k, "default": copy.deepcopy(_json_native(d)), **describe_setting(tp)}
                for k, (tp, d) in self.plugins[name].cls.settings_schema.items()]


def _without_unknown(passes: list[Pass], names: set[str]) -> list[Pass]:
    """Stand-ins for ``passes`` whose order constraints name only built-ins and ``names``."""
    keep = set(BUILTIN_PASS_NAMES) | names
    out = []
    for p in passes:
        stub = Pass()
        stub.name = p.name
        stub.after = tuple(o for o in p.after if o in keep)
        stub.before = tuple(o for o in p.before if o in keep)
        out.append(stub)
    return out


def reports(problems: list[str]) -> list[PassReport]:
    """``--stats`` lines (``ran: false`` with the reason) for problems that stop a named
    plugin from running at all (not installed, not loadable, not constructible, unorderable)."""
    out, seen = [], set()
    for p in problems:
        if isinstance(p, PluginProblem) and p.name and p.reason and p.name not in seen:
            seen.add(p.name)
            out.append(p.report())
    return out


# --- discovery --------------------------------------------------------------------------------

def plugin_folders(folders=None) -> list[Path]:
    """The folders scanned: ``folders`` if given, else the checkout's ``plugins/`` and those of
    ``$PLANEFX_PLUGIN_PATH``; duplicates and missing folders dropped."""
    if folders is None:
        folders = [DEFAULT_PLUGIN_DIR]
        folders += [f for f in os.environ.get(PLUGIN_PATH_ENV, "").split(os.pathsep) if f]
    out: list[Path] = []
    for f in folders:
        p = Path(f).expanduser().resolve()
        if p.is_dir() and p not in out:
            out.append(p)
    return out


def _describe_failure(e: BaseException, path: str | None = None) -> str:
    """``Type: message (at file:line)``, the line being the deepest one in ``path`` if given."""
    frames = traceback.extract_tb(e.__traceback__)
    mine = [f for f in frames if path is not None and f.filename == path] or frames[-1:]
    where = f" (at {mine[-1].filename}:{mine[-1].lineno})" if mine else ""
    return f"{type(e).__name__}: {e}{where}"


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
            why = f"{path}: import failed: {_describe_failure(e, str(path))}"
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
            why = f"{source}: import failed: {_describe_failure(e)}"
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


def discover(folders=None, *, entry_points: bool = True) -> PluginRegistry:
    """Find plugin passes: entry points of group ``planefx.passes`` (unless ``entry_points`` is
    False), then the plugin folders (:func:`plugin_folders`). Never raises for a plugin's fault."""
    reg = PluginRegistry()
    if entry_points:
        _scan_entry_points(reg)
    for folder in plugin_folders(folders):
        _scan_folder(reg, folder)
    return reg

"""The plugin registry: plugin passes by name, the problems found registering them, and
their instantiation for a project (:meth:`PluginRegistry.instantiate`). Finding them is
:mod:`passes.discovery`'s job.

Nothing a plugin does wrong stops the registry: a non-pass, a duplicate name, a built-in
pass name or a bad settings declaration each become a line of
:attr:`PluginRegistry.problems`; a project naming a plugin that is missing, broken or
unorderable renders without it (:func:`reports` gives its ``--stats`` line).

A named plugin that does not run is one of: *not installed* (nothing provides that name; a
"did you mean" when one is close), *refused* (found, but its registration was refused: no
usable name, a bad settings declaration, ``after`` not a tuple...), *could not be loaded*
(its import failed), *construction failed*, *cannot be ordered*. Their ``--stats`` reasons
start with those words (:data:`FAILED_REASONS`), as does ``disabled:`` for a pass the chain
disabled for misbehaving: ``planefx render --strict`` fails on any of them
(:func:`planefx.api.strict_problems`).
"""
from __future__ import annotations

import difflib
import inspect
import types
from dataclasses import dataclass, field
from typing import Any

from .base import Pass
from .builtin import BUILTIN_PASS_NAMES, builtin_passes
from .chain import ChainError, PassReport, order_passes
from .plugin import validate_settings
from .postread import check_declaration
from .settings import settings_class

__all__ = ["PluginInfo", "PluginProblem", "PluginRegistry", "reports", "FAILED_REASONS"]

#: How the ``--stats`` reason of a named plugin pass that did not run as asked begins.
FAILED_REASONS = ("not installed", "refused", "could not be loaded", "construction failed",
                  "cannot be ordered", "disabled: ")


@dataclass(frozen=True)
class PluginInfo:
    """A registered plugin pass: its class and where it came from (file or entry point)."""

    name: str
    cls: type[Pass]
    source: str


class PluginProblem(str):
    """A problem message (a str) that also knows the pass ``name`` it concerns (or None),
    when it stops that pass from running at all a short ``reason`` for ``--stats``, and its
    ``kind``: "missing", "refused", "unloadable", "unconstructible", "unorderable" (the
    named pass does not run), "constraint" (an order constraint dropped), "registration",
    "import", "path" (found while discovering)."""

    name: str | None
    reason: str | None
    kind: str | None

    def __new__(cls, message: str, name: str | None = None, reason: str | None = None,
                kind: str | None = None):
        s = super().__new__(cls, message)
        s.name, s.reason, s.kind = name, reason, kind
        return s

    def report(self) -> PassReport:
        """The pass's line in ``--stats``: not run, with the reason."""
        return PassReport(self.name or "?", False, 0.0, self.reason)


@dataclass
class PluginRegistry:
    """Plugin passes by name (discovery order), and what went wrong finding them."""

    plugins: dict[str, PluginInfo] = field(default_factory=dict)
    problems: list[str] = field(default_factory=list)
    #: names (entry point name, file stem, names its source declares) of plugins whose
    #: import failed -> why
    failed: dict[str, str] = field(default_factory=dict)
    #: names of plugins found but refused at registration -> why
    refused: dict[str, str] = field(default_factory=dict)
    #: every pass name discovery saw, imported or not (for "did you mean")
    available: set[str] = field(default_factory=set)

    def names(self) -> list[str]:
        return list(self.plugins)

    def __contains__(self, name: str) -> bool:
        return name in self.plugins

    def __getitem__(self, name: str) -> PluginInfo:
        return self.plugins[name]

    def _problem(self, message: str, name: str | None = None, *,
                 kind: str = "registration") -> None:
        self.problems.append(PluginProblem(message, name, kind=kind))

    def _refuse(self, message: str, name: str | None) -> bool:
        self._problem(message, name)
        if name:
            self.refused.setdefault(name, message)
        return False

    def register(self, obj: Any, source: str) -> bool:
        """Register pass class ``obj`` found in ``source``; False (and a problem) if refused."""
        if not (inspect.isclass(obj) and issubclass(obj, Pass)):
            self._problem(f"{source}: {_short(repr(obj))} is not a Pass subclass (ignored)")
            return False
        name = obj.name
        what = f"{source}: plugin pass {obj.__qualname__}"
        if not isinstance(name, str) or not name.strip() or name != name.strip():
            self._problem(f"{what} has no usable name ({_short(repr(name))}; ignored)")
            return False
        if name in BUILTIN_PASS_NAMES:
            return self._refuse(f"{what} is named {name!r}, a built-in pass (ignored)", None)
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
            check_declaration(obj)
            settings_class(obj)
        except (TypeError, ValueError) as e:
            return self._refuse(f"{what} ({name!r}): {e} (ignored)", name)
        self.plugins[name] = PluginInfo(name, obj, source)
        self.available.add(name)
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
        the project renders without those. Bad settings raise :class:`~passes.settings.SettingsError`.
        """
        passes: list[Pass] = []
        problems: list[str] = []
        builtins = builtin_passes()
        for name, raw in plugin_settings.items():
            if name in BUILTIN_PASS_NAMES:  # a built-in the file has no entry for: enabled only
                validate_settings(Pass, raw, name=name)
                continue
            info = self.plugins.get(name)
            if info is None:
                problems.append(self._not_running(name))
                continue
            settings = validate_settings(info.cls, raw, name=name)
            try:
                p = info.cls()
            except Exception as e:
                problems.append(PluginProblem(
                    f"plugin pass {name!r} ({info.source}) failed to construct: "
                    f"{type(e).__name__}: {_short(str(e))} (project renders without it)",
                    name, f"construction failed: {type(e).__name__}: {_short(str(e))}",
                    kind="unconstructible"))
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
                    f"(project renders without it)", p.name, f"cannot be ordered: {e}",
                    kind="unorderable"))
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
                        f"(that constraint is ignored)", p.name, kind="constraint"))
        return placed, problems

    def _not_running(self, name: str) -> PluginProblem:
        """Why plugin ``name``, which the project names and nothing registered, does not
        run: refused, could not be loaded, or not installed (with a "did you mean")."""
        shown = _short(repr(name))
        if name in self.refused:
            return PluginProblem(f"plugin pass {shown} was refused when it registered "
                                 f"(project renders without it): {self.refused[name]}", name,
                                 f"refused: {_short(self.refused[name], 200)}", kind="refused")
        if name in self.failed:
            return PluginProblem(f"plugin pass {shown} could not be loaded (project renders "
                                 f"without it): {self.failed[name]}", name,
                                 f"could not be loaded: {_short(self.failed[name], 200)}",
                                 kind="unloadable")
        close = difflib.get_close_matches(name[:100], sorted(self.available - {name}), n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        return PluginProblem(f"plugin pass {shown} is not installed{hint} (project renders "
                             f"without it)", name, f"not installed{hint}", kind="missing")

    def validated(self, plugin_settings: dict) -> dict:
        """``plugin_settings`` (``ChainSettings.plugins``) with each registered plugin's
        settings as its validated settings object (a plugin not registered keeps what the file
        gave); bad settings raise :class:`~passes.settings.SettingsError`."""
        return {name: (validate_settings(self.plugins[name].cls, raw, name=name)
                       if name in self.plugins else raw)
                for name, raw in plugin_settings.items()}

    def problems_with(self, named: list[str]) -> list[str]:
        """This registry's problems, then ``named`` (:meth:`instantiate`'s), each said once:
        a registration or import problem that a named pass's "was refused" or "could not be
        loaded" line restates is left out."""
        restating = [p for p in named if getattr(p, "kind", None) in ("refused", "unloadable")]
        return [*(q for q in self.problems if not any(q in p for p in restating)), *named]

    def settings_for_editor(self, name: str) -> list[dict]:
        """The inspector rows of plugin ``name`` (:meth:`Settings.describe`, ``enabled``
        left out: the pass panel has its switch)."""
        return [r for r in settings_class(self.plugins[name].cls).describe()
                if r["key"] != "enabled"]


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


def _short(text: str, n: int = 120) -> str:
    return text if len(text) <= n else text[:n] + "..."


def reports(problems: list[str]) -> list[PassReport]:
    """``--stats`` lines (``ran: false`` with the reason) for problems that stop a named
    plugin from running at all (not installed, not loadable, not constructible, unorderable)."""
    out, seen = [], set()
    for p in problems:
        if isinstance(p, PluginProblem) and p.name and p.reason and p.name not in seen:
            seen.add(p.name)
            out.append(p.report())
    return out



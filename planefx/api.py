"""The public Python API: load a project, render it to a numpy array, keep a renderer for
many frames. ``import planefx`` exposes :func:`load_project`, :func:`render` and
:class:`Renderer`; the CLI, the bench and the batch renderer are built on the same calls.

Images are (H, W, 3) uint8 numpy arrays, top row first; stats are
:class:`planefx.passes.chain.FrameStats` (``as_json()`` gives ``--stats``'s document).
"""
from __future__ import annotations

from os import PathLike
from pathlib import Path
from typing import Callable, Iterable

from planefx.editor.build import build_frame
from planefx.editor.project import Project, ProjectError, load_project
from planefx.passes.validate import InputError

__all__ = ["load_project", "load_frame", "plugin_passes", "Renderer", "render",
           "ProjectError", "strict_problems"]


def load_frame(project: Project | str | PathLike, size: tuple[int, int] | None = None):
    """``(project, frame)``: the project (a path is loaded) and its frame at ``size``
    (width, height; default the camera's). ProjectError for bad input."""
    if not isinstance(project, Project):
        project = load_project(Path(project))
    return project, build_frame(project, size=size)


def plugin_passes(frame, project_path=None) -> tuple[list, list[str]]:
    """``(passes, problems)``: the plugin passes ``frame``'s project names, with its settings,
    and the problems finding them (plugins missing, unloadable...); bad plugin settings are a
    ProjectError of ``project_path``."""
    from planefx.passes.discovery import discover
    registry = discover()
    try:
        passes, problems = registry.instantiate(frame.passes.plugins)
    except InputError as e:
        raise ProjectError.of(e, project_path or "<project>") from None
    return passes, [*registry.problems, *problems]


#: report reasons of a plugin pass the project names that did not run because it could not
#: (passes.registry's problems) or was disabled for failing (passes.chain: "disabled: why")
_STOPPED = ("not installed", "could not be loaded", "construction failed", "cannot be ordered",
            "disabled: ")


def strict_problems(stats) -> list[str]:
    """What ``--strict`` fails on in ``stats`` (a FrameStats of :meth:`Renderer.render`): one
    line per plugin pass the project names that is missing, could not be loaded, constructed
    or ordered, or was disabled for failing. Passes disabled on purpose do not count."""
    from planefx.passes.builtin import BUILTIN_PASS_NAMES
    return [f"plugin pass {p.name!r}: {p.reason}" for p in stats.passes
            if not p.ran and p.name not in BUILTIN_PASS_NAMES and p.reason
            and p.reason.startswith(_STOPPED)]


class Renderer:
    """A headless renderer (its own GL context and compiled programs) for many frames; a
    context manager that releases it::

        with planefx.Renderer(samples=4) as r:
            image, stats = r.render("projects/showcase.json", size=(640, 360))

    ``on_disable(name, why)`` hears of a plugin pass disabled for misbehaving. Not
    thread-safe: make it, use it and release it in one thread.
    """

    def __init__(self, *, samples: int = 0, depth: str = "depth24",
                 on_disable: Callable[[str, str], None] | None = None):
        from planefx.passes.target import create_context
        self.samples, self.depth, self.on_disable = samples, depth, on_disable
        self._ctx = create_context()
        self._chains: dict[tuple[str, ...], object] = {}  # plugin names -> passes.Renderer

    def _renderer_for(self, plugins: list):
        from planefx.passes.renderer import Renderer as ChainRenderer
        key = tuple(p.name for p in plugins)
        r = self._chains.get(key)
        if r is None:  # one chain per set of plugins; each frame carries their settings
            r = self._chains[key] = ChainRenderer(ctx=self._ctx, extra_passes=plugins,
                                                  samples=self.samples, depth=self.depth,
                                                  on_disable=self.on_disable)
        return r

    def render_frame(self, frame, plugins: list = (), *, disable: Iterable[str] = (),
                     repeat: int = 1):
        """Render a :class:`planefx.passes.frame.Frame` with ``plugins`` (from
        :func:`plugin_passes`): ``(image, stats)``, stats the median over ``repeat``."""
        return self._renderer_for(list(plugins)).render(frame, disabled=disable,
                                                        repeat=repeat)

    def render(self, project, *, size=None, disable: Iterable[str] = (), repeat: int = 1):
        """Load (a path) and render ``project``: ``(image, stats)``; the plugins it names are
        found as ``planefx render`` finds them, their problems listed in
        ``stats.problems``."""
        from planefx.passes.registry import reports
        path = None if isinstance(project, Project) else project
        project, frame = load_frame(project, size)
        plugins, problems = plugin_passes(frame, path)
        image, stats = self.render_frame(frame, plugins, disable=disable, repeat=repeat)
        stats.passes.extend(reports(problems))
        stats.problems.extend(str(p) for p in problems)
        return image, stats

    def release(self) -> None:
        for r in self._chains.values():
            r.release()
        self._chains.clear()
        if self._ctx is not None:
            self._ctx.release()
            self._ctx = None

    def __enter__(self) -> "Renderer":
        return self

    def __exit__(self, *exc) -> None:
        self.release()


def render(project, *, size: tuple[int, int] | None = None, samples: int = 0,
           disable: Iterable[str] = ()):
    """Render ``project`` (a path or a :class:`Project`) once, headless:
    ``(image, stats)``, image (H, W, 3) uint8 top row first."""
    with Renderer(samples=samples) as r:
        return r.render(project, size=size, disable=disable)

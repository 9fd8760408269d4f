"""The public Python API: load a project, render it to a numpy array, keep a renderer for
many frames. ``import planefx`` exposes :func:`load_project`, :func:`render` and
:class:`Renderer`; the CLI, the bench and the batch renderer are built on the same calls.

Images are (H, W, 3) uint8 numpy arrays, top row first; stats are
:class:`planefx.passes.chain.FrameStats` (``as_json()`` gives ``--stats``'s document).

Input from someone else is checked against :class:`planefx.passes.limits.Limits` (SPEC
"Limits and trust"): :func:`load_frame` and :func:`check_image` refuse what goes over a
budget before anything is allocated; :func:`check_outputs` (from :mod:`editor.files`) refuses
outputs that cannot or must not be written before a render starts; :func:`strict_problems`
says what ``--strict`` fails on. ``planefx render`` and ``planefx batch`` share them.
"""
from __future__ import annotations

from os import PathLike
from pathlib import Path
from typing import Callable, Iterable

from planefx.editor.build import build_frame
from planefx.editor.files import OutputPathError, check_outputs
from planefx.editor.project import Project, ProjectError, load_project
from planefx.passes.limits import DEFAULT_LIMITS, Limits
from planefx.passes.validate import InputError

__all__ = ["load_project", "load_frame", "plugin_passes", "Renderer", "render",
           "ProjectError", "BudgetError", "Limits", "DEFAULT_LIMITS", "check_image",
           "check_outputs", "OutputPathError", "input_files", "strict_problems"]


class BudgetError(ValueError):
    """A render request over a budget of :class:`Limits`; ``str(e)`` says which and how to
    raise it."""


def load_frame(project: Project | str | PathLike, size: tuple[int, int] | None = None, *,
               limits: Limits = DEFAULT_LIMITS, allow_outside_meshes: bool = False):
    """``(project, frame)``: the project (a path is loaded within ``limits``; mesh files
    outside its folder refused unless ``allow_outside_meshes``) and its frame at ``size``
    (width, height; default the camera's). ProjectError for bad input."""
    from planefx.editor import meshes
    with meshes.held():  # each mesh built once, by the loader's checks
        if not isinstance(project, Project):
            project = load_project(Path(project), limits=limits,
                                   allow_outside_meshes=allow_outside_meshes)
        return project, build_frame(project, size=size, limits=limits)


def check_image(size_px, samples: int, limits: Limits = DEFAULT_LIMITS) -> None:
    """:class:`BudgetError` when an image of ``size_px`` (width, height) with ``samples`` MSAA
    samples goes over the ``pixels`` budget, ValueError for a sample count that is not 0 or
    a power of two."""
    w, h = (int(v) for v in size_px)
    if samples < 0 or (samples & (samples - 1)):
        raise ValueError(f"must be 0 or a power of two (1, 2, 4, ...), got {samples}")
    n = w * h * max(1, samples)
    if n > limits.pixels:
        raise BudgetError(limits.over("pixels", f"{w}x{h} x {max(1, samples)} sample(s) = "
                                                f"{n} pixels"))


def input_files(project: Project) -> list[Path]:
    """The files a render of ``project`` reads: the project file and its mesh files."""
    files = [project.path] if project.path is not None else []
    files += [project.base_dir / o.mesh.file for o in project.objects if o.mesh.file]
    return files


def strict_problems(stats) -> list[str]:
    """What ``--strict`` fails on in a render's stats (a :class:`FrameStats` or its
    ``as_json()`` document): one line per plugin pass the project names that did not run as
    asked (not installed, refused, could not be loaded or built or ordered, or disabled for
    misbehaving); empty when there is none."""
    from planefx.passes.registry import FAILED_REASONS
    passes = stats["passes"] if isinstance(stats, dict) else [p.as_json() for p in stats.passes]
    return [f"plugin pass {p['name']!r}: {p['reason']}" for p in passes
            if not p["ran"] and (p["reason"] or "").startswith(FAILED_REASONS)]


def plugin_passes(frame, project_path=None, *, limits: Limits = DEFAULT_LIMITS
                  ) -> tuple[list, list[str]]:
    """``(passes, problems)``: the plugin passes ``frame``'s project names, with its settings,
    and the problems finding them (plugins missing, unloadable...); bad plugin settings are a
    ProjectError of ``project_path``. Only the plugins the project names are imported."""
    from planefx.passes.discovery import discover
    registry = discover(names=frame.passes.plugins, plugin_seconds=limits.plugin_seconds)
    try:
        passes, problems = registry.instantiate(frame.passes.plugins)
    except InputError as e:
        raise ProjectError.of(e, project_path or "<project>") from None
    return passes, [*registry.problems, *problems]


class Renderer:
    """A headless renderer (its own GL context and compiled programs) for many frames; a
    context manager that releases it::

        with planefx.Renderer(samples=4) as r:
            image, stats = r.render("projects/showcase.json", size=(640, 360))

    ``on_disable(name, why)`` hears of a plugin pass disabled for misbehaving, ``on_stuck(name,
    what)`` of a plugin call that could not be interrupted (:mod:`passes.containment`).
    Renders are checked against ``limits``. Not thread-safe: make it, use it and release it
    in one thread.
    """

    def __init__(self, *, samples: int = 0, depth: str = "depth24",
                 on_disable: Callable[[str, str], None] | None = None,
                 limits: Limits = DEFAULT_LIMITS,
                 on_stuck: Callable[[str, str], None] | None = None):
        from planefx.passes.target import create_context
        self.samples, self.depth, self.on_disable = samples, depth, on_disable
        self.limits, self.on_stuck = limits, on_stuck
        check_image((1, 1), samples, limits)
        self._ctx = create_context()
        most = self._ctx.info.get("GL_MAX_SAMPLES", 0)
        if samples > most:
            self.release()
            raise ValueError(f"must be 0 or a power of two up to {most} (GL_MAX_SAMPLES of "
                             f"this GL driver), got {samples}")
        self._chains: dict[tuple[str, ...], object] = {}  # plugin names -> passes.Renderer

    def _renderer_for(self, plugins: list):
        from planefx.passes.renderer import Renderer as ChainRenderer
        key = tuple(p.name for p in plugins)
        r = self._chains.get(key)
        if r is None:  # one chain per set of plugins; each frame carries their settings
            r = self._chains[key] = ChainRenderer(
                ctx=self._ctx, extra_passes=plugins, samples=self.samples, depth=self.depth,
                on_disable=self.on_disable, plugin_seconds=self.limits.plugin_seconds,
                on_stuck=self.on_stuck)
        return r

    def render_frame(self, frame, plugins: list = (), *, disable: Iterable[str] = (),
                     repeat: int = 1):
        """Render a :class:`planefx.passes.frame.Frame` with ``plugins`` (from
        :func:`plugin_passes`): ``(image, stats)``, stats the median over ``repeat``.
        :class:`BudgetError` for an image or a ``repeat`` over the limits. GPU buffers of
        meshes the frame does not use are freed afterwards (one renderer, many projects)."""
        check_image(frame.camera.size_px, self.samples, self.limits)
        if not 1 <= repeat <= self.limits.repeat:
            raise BudgetError(f"repeat must be >= 1, got {repeat}" if repeat < 1 else
                              self.limits.over("repeat", f"{repeat} frames"))
        renderer = self._renderer_for(list(plugins))
        out = renderer.render(frame, disabled=disable, repeat=repeat)
        renderer.chain.painter.evict(it.mesh.key for it in frame.items)
        return out

    def render(self, project, *, size=None, disable: Iterable[str] = (), repeat: int = 1,
               allow_outside_meshes: bool = False):
        """Load (a path) and render ``project``: ``(image, stats)``; the plugins it names are
        found as ``planefx render`` finds them, their problems listed in
        ``stats.problems``."""
        from planefx.passes.registry import reports
        path = None if isinstance(project, Project) else project
        project, frame = load_frame(project, size, limits=self.limits,
                                    allow_outside_meshes=allow_outside_meshes)
        plugins, problems = plugin_passes(frame, path, limits=self.limits)
        image, stats = self.render_frame(frame, plugins, disable=disable, repeat=repeat)
        stats.passes.extend(reports(problems))
        stats.problems.extend(str(p) for p in problems)
        return image, stats

    def release(self) -> None:
        for r in getattr(self, "_chains", {}).values():
            r.release()
        self._chains = {}
        if self._ctx is not None:
            self._ctx.release()
            self._ctx = None

    def __enter__(self) -> "Renderer":
        return self

    def __exit__(self, *exc) -> None:
        self.release()


def render(project, *, size: tuple[int, int] | None = None, samples: int = 0,
           disable: Iterable[str] = (), limits: Limits = DEFAULT_LIMITS,
           allow_outside_meshes: bool = False):
    """Render ``project`` (a path or a :class:`Project`) once, headless:
    ``(image, stats)``, image (H, W, 3) uint8 top row first."""
    with Renderer(samples=samples, limits=limits) as r:
        return r.render(project, size=size, disable=disable,
                        allow_outside_meshes=allow_outside_meshes)

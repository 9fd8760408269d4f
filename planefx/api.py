"""The public Python API (docs/python.md): load a project, render it to a numpy array, keep a
renderer for many frames. ``import planefx`` exposes :func:`render`, :class:`Renderer`,
:class:`BudgetError` and the model (``planefx.Project``...); the CLI, the bench and the batch
renderer are built on the same calls.

Images are (H, W, 3) uint8 numpy arrays, top row first; stats are
:class:`planefx.passes.chain.FrameStats` (``as_json()`` gives ``--stats``'s document).
Every argument is checked, a bad one named in the message (TypeError for a wrong type,
ValueError for a wrong value); an in-memory :class:`Project` is validated as a file would
be, a :class:`ProjectError` naming ``<memory>``, the JSON path and the reason.

Input from someone else is checked against :class:`planefx.passes.limits.Limits`
(docs/limits.md): :func:`load_frame` and :func:`check_image` refuse what goes over a
budget before anything is allocated; :func:`check_outputs` (from :mod:`editor.files`) refuses
outputs that cannot or must not be written before a render starts; :func:`strict_problems`
says what ``--strict`` fails on. ``planefx render`` and ``planefx batch`` share them.
"""
from __future__ import annotations

from os import PathLike
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Iterable

import numpy as np

from planefx.editor.build import build_frame
from planefx.editor.files import OutputPathError, check_outputs
from planefx.editor import project as _model
from planefx.editor.project import Project, ProjectError, check_project
from planefx.kept import Kept, frame_of
from planefx.passes.builtin_settings import may_peel as _peels
from planefx.passes.limits import DEFAULT_LIMITS, Limits
from planefx.passes.validate import InputError

if TYPE_CHECKING:
    from planefx.passes.chain import FrameStats
    from planefx.passes.frame import Frame

__all__ = ["load_project", "save_project", "load_frame", "plugin_passes", "Renderer", "render",
           "ProjectError", "BudgetError", "Limits", "DEFAULT_LIMITS", "check_image",
           "check_size", "check_samples", "check_disable", "check_outputs", "OutputPathError",
           "input_files", "strict_problems"]


Image = np.ndarray  # (H, W, 3) uint8, top row first

#: the largest width or height of an image
MAX_SIZE_PX = 16384


class BudgetError(ValueError):
    """A render request over a budget of :class:`Limits`; ``str(e)`` says which and how to
    raise it (``limits=planefx.Limits(NAME=N)``; the CLI's limits say ``--limit NAME=N``)."""


def _is_int(v) -> bool:
    return isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_))


def _want(name: str, ok: bool, value, what: str) -> None:
    """TypeError ``name: must be WHAT, got ...`` unless ``ok``."""
    if not ok:
        raise TypeError(f"{name}: must be {what}, got {type(value).__name__} "
                        f"({_shown(value)})")


def _shown(value) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:40] + "..."


def check_size(size, name: str = "size") -> tuple[int, int] | None:
    """``size`` as ``(width, height)`` in pixels, each 1..16384 (None: the camera's)."""
    if size is None:
        return None
    _want(name, isinstance(size, (tuple, list)) and len(size) == 2 and all(map(_is_int, size)),
          size, "(width, height), two integers")
    w, h = (int(v) for v in size)
    if not (1 <= w <= MAX_SIZE_PX and 1 <= h <= MAX_SIZE_PX):
        raise ValueError(f"{name}: width and height must be 1..{MAX_SIZE_PX}, got ({w}, {h})")
    return w, h


def check_samples(samples, name: str = "samples") -> int:
    """``samples``: 0 (no MSAA) or a power of two."""
    _want(name, _is_int(samples), samples, "an integer")
    if samples < 0 or (samples & (samples - 1)):
        raise ValueError(f"{name}: must be 0 or a power of two (1, 2, 4, ...), got {samples}")
    return int(samples)


def check_disable(disable, known: Callable[[tuple[str, ...]], list[str]] | None = None,
                  name: str = "disable") -> tuple[str, ...]:
    """``disable``: pass names (one name may be given as a str); with ``known`` (names ->
    the pass names known when they are asked for), each must be one of them."""
    names = (disable,) if isinstance(disable, str) else disable
    _want(name, isinstance(names, (list, tuple, set, frozenset)), disable,
          "a pass name or a list of them")
    for n in names:
        _want(name, isinstance(n, str), n, "pass names (str)")
    names = tuple(names)
    known_names = known(names) if known is not None and names else None
    for n in names if known_names is not None else ():
        if n not in known_names:
            raise ValueError(f"{name}: unknown pass {n[:80]!r} (known: {', '.join(known_names)})")
    return names


def _known_passes(frame: "Frame", plugins: list, names: tuple[str, ...]) -> list[str]:
    """The passes ``names`` may disable: the built-ins, the frame's plugins and, for a name
    not among them, every plugin pass discovery finds that may be it (a batch disables
    plugins some of its projects do not name)."""
    from planefx.passes.builtin import BUILTIN_PASS_NAMES
    known = list(dict.fromkeys([*BUILTIN_PASS_NAMES, *(p.name for p in plugins),
                                *frame.passes.plugins]))
    missing = [n for n in names if n not in known]
    if missing:
        from planefx.passes.discovery import discover
        known += sorted(discover(names=missing).available - set(known))
    return known


def _check_options(limits, allow_outside_meshes) -> None:
    _want("limits", isinstance(limits, Limits), limits, "a planefx.Limits")
    _want("allow_outside_meshes", isinstance(allow_outside_meshes, bool), allow_outside_meshes,
          "True or False")


def load_project(path: str | PathLike, *, limits: Limits = DEFAULT_LIMITS,
                 allow_outside_meshes: bool = False) -> Project:
    """Read and check the project file at ``path`` within ``limits`` (mesh files outside its
    folder refused unless ``allow_outside_meshes``): a :class:`Project`, every default filled
    in; :class:`ProjectError` (file, JSON path, reason) for bad input."""
    _want("path", isinstance(path, (str, PathLike)), path, "a path")
    _check_options(limits, allow_outside_meshes)
    return _model.load_project(path, limits=limits, allow_outside_meshes=allow_outside_meshes)


def save_project(project: Project, path: str | PathLike) -> None:
    """Check ``project`` as :func:`load_frame` does (a :class:`ProjectError` naming
    ``<memory>``, nothing written), then write it to ``path`` atomically (the old file kept
    on any failure); relative mesh paths are rewritten for the new folder; ``project.path``
    becomes ``path``."""
    _want("project", isinstance(project, Project), project, "a planefx.Project")
    _want("path", isinstance(path, (str, PathLike)), path, "a path")
    check_project(project, file=_in_memory(project))
    _model.save_project(project, path)


def _in_memory(project: Project) -> str:
    """How errors name an in-memory project: ``<memory>``, or ``PATH (in memory)``."""
    return "<memory>" if project.path is None else f"{project.path} (in memory)"


def load_frame(project: Project | str | PathLike, size: tuple[int, int] | None = None, *,
               limits: Limits = DEFAULT_LIMITS, allow_outside_meshes: bool = False
               ) -> tuple[Project, "Frame"]:
    """``(project, frame)``: the project and its frame at ``size`` (width, height; default
    the camera's). A path is loaded within ``limits`` (mesh files outside its folder refused
    unless ``allow_outside_meshes``); a :class:`Project` is checked as a file would be
    (:func:`check_project`: errors name ``<memory>``, or ``PATH (in memory)`` for a project
    loaded from PATH; its meshes may lie anywhere). ProjectError for bad input."""
    from planefx.editor import meshes
    _want("project", isinstance(project, (Project, str, PathLike)), project,
          "a planefx.Project or a path")
    size = check_size(size)
    with meshes.held():  # each mesh built once, by the loader's checks
        if isinstance(project, Project):
            project = check_project(project, limits=limits, file=_in_memory(project))
        else:
            project = load_project(Path(project), limits=limits,
                                   allow_outside_meshes=allow_outside_meshes)
        return project, build_frame(project, size=size, limits=limits)


def check_image(size_px, samples: int, limits: Limits = DEFAULT_LIMITS, *,
                peels: bool = False) -> None:
    """:class:`BudgetError` when an image of ``size_px`` (width, height) with ``samples`` MSAA
    samples goes over the ``pixels`` budget, ValueError for a sample count that is not 0 or
    a power of two. A frame that ``peels`` (:func:`may_peel`) keeps three float images and
    two depth images of the image's size besides (about 52 bytes a pixel): its width x
    height counts twice, so depth peeling is refused from 4096x2048 (0.7 GB) on by default."""
    w, h = (int(v) for v in size_px)
    check_samples(samples)
    n = w * h * max(1, samples)
    if n > limits.pixels:
        raise BudgetError(limits.over("pixels", f"{w}x{h} x {max(1, samples)} sample(s) = "
                                                f"{n} pixels"))
    if peels and 2 * w * h > limits.pixels:
        raise BudgetError(limits.over("pixels", f"{w}x{h} depth-peeled counts twice = "
                                                f"{2 * w * h} pixels"))


def may_peel(frame: "Frame") -> bool:
    """Whether ``frame``'s transparent pass may peel
    (:func:`passes.builtin_settings.may_peel` of its visible transparent items)."""
    glass = sum(1 for it in frame.items if it.transparent and it.alpha > 0.0)
    return _peels(frame.passes.transparent.sort, frame.physical, glass)


def input_files(project: Project) -> list[Path]:
    """The files a render of ``project`` reads: the project file, its mesh and texture
    files."""
    files = [project.path] if project.path is not None else []
    files += [project.base_dir / o.mesh.file for o in project.objects if o.mesh.file]
    files += [project.base_dir / o.material.texture for o in project.objects
              if o.material.texture]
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
    if not frame.passes.plugins:
        return [], []  # the project names no plugin: nothing to find
    registry = discover(names=frame.passes.plugins, plugin_seconds=limits.plugin_seconds)
    try:
        passes, problems = registry.instantiate(frame.passes.plugins)
    except InputError as e:
        raise ProjectError.of(e, project_path or "<project>") from None
    return passes, registry.problems_with(problems)


class Renderer:
    """A headless renderer (its own GL context and compiled programs) for many frames; a
    context manager that releases it (a released renderer refuses to render)::

        with planefx.Renderer(samples=4) as r:
            image, stats = r.render(planefx.bundled_project("showcase"), size=(640, 360))

    ``on_disable(name, why)`` hears of a plugin pass disabled for misbehaving, ``on_stuck(name,
    what)`` of a plugin call that could not be interrupted (:mod:`passes.containment`).
    Renders are checked against ``limits``. ``mipmaps`` samples material textures through
    mipmaps (faster where they are minified, no longer the reference's texel). ``ctx``: a
    moderngl context to render in instead of one of its own (the caller's: not released
    here). Not thread-safe: make it, use it and release it in one thread.

    A project that differs from the one rendered before only by its camera (an orbit) reuses
    that frame's items, lights and settings (compared by value), so the chain's caches for
    them hold.
    """

    def __init__(self, *, samples: int = 0, depth: str = "depth24",
                 on_disable: Callable[[str, str], None] | None = None,
                 limits: Limits = DEFAULT_LIMITS,
                 on_stuck: Callable[[str, str], None] | None = None, mipmaps: bool = False,
                 ctx=None):
        from planefx.passes.target import DEPTH_FORMATS, create_context
        self._ctx = None
        check_samples(samples)
        _want("depth", isinstance(depth, str), depth, "a str")
        if depth not in DEPTH_FORMATS:
            raise ValueError(f"depth: must be one of {', '.join(DEPTH_FORMATS)}, got {depth!r}")
        _check_options(limits, False)
        for name, fn in (("on_disable", on_disable), ("on_stuck", on_stuck)):
            _want(name, fn is None or callable(fn), fn, "None or a function (name, why)")
        _want("mipmaps", isinstance(mipmaps, bool), mipmaps, "a bool")
        self.samples, self.depth, self.on_disable = int(samples), depth, on_disable
        self.mipmaps = mipmaps
        self.limits, self.on_stuck = limits, on_stuck
        check_image((1, 1), samples, limits)
        self._own_ctx = ctx is None
        self._ctx = create_context() if ctx is None else ctx
        most = self._ctx.info.get("GL_MAX_SAMPLES", 0)
        if samples > most:
            self.release()
            raise ValueError(f"samples: must be 0 or a power of two up to {most} "
                             f"(GL_MAX_SAMPLES of this GL driver), got {samples}")
        self._chains: dict[tuple[str, ...], object] = {}  # plugin names -> passes.Renderer
        self._last: Kept | None = None  # what was kept of the last project rendered

    def _renderer_for(self, plugins: list):
        from planefx.passes.renderer import Renderer as ChainRenderer
        key = tuple(p.name for p in plugins) if plugins else ()
        r = self._chains.get(key)
        if r is None:  # one chain per set of plugins; each frame carries their settings
            r = self._chains[key] = ChainRenderer(
                ctx=self._ctx, extra_passes=plugins, samples=self.samples, depth=self.depth,
                on_disable=self.on_disable, plugin_seconds=self.limits.plugin_seconds,
                on_stuck=self.on_stuck, mipmaps=self.mipmaps)
        return r

    def _live(self) -> None:
        if self._ctx is None:
            raise RuntimeError("this planefx.Renderer was released (its with block ended or "
                               "release() was called): make a new one to render")

    def render_frame(self, frame: "Frame", plugins: list = (), *,
                     disable: str | Iterable[str] = (), repeat: int = 1
                     ) -> tuple[Image, "FrameStats"]:
        """Render a :class:`planefx.passes.frame.Frame` with ``plugins`` (from
        :func:`plugin_passes`): ``(image, stats)``, stats the median over ``repeat``.
        :class:`BudgetError` for an image or a ``repeat`` over the limits. GPU buffers of
        meshes the frame does not use are freed afterwards (one renderer, many projects)."""
        self._live()
        plugins = list(plugins)
        if type(disable) is not tuple or disable:  # () (the default) is a valid nothing
            disable = check_disable(disable, lambda names: _known_passes(frame, plugins, names))
        _want("repeat", _is_int(repeat), repeat, "an integer")
        kept = self._last  # the frame kept peels as the frame it was made from
        if kept is None or kept.frame is not frame:
            peels = may_peel(frame)
        elif (peels := kept.peels) is None:
            peels = kept.peels = may_peel(frame)
        check_image(frame.camera.size_px, self.samples, self.limits, peels=peels)
        if not 1 <= repeat <= self.limits.repeat:
            raise BudgetError(f"repeat must be >= 1, got {repeat}" if repeat < 1 else
                              self.limits.over("repeat", f"{repeat} frames"))
        renderer = self._renderer_for(plugins)
        out = renderer.render(frame, disabled=disable, repeat=int(repeat))
        renderer.chain.painter.evict(it.mesh.key for it in frame.items)
        return out

    def render(self, project: Project | str | PathLike, *, size: tuple[int, int] | None = None,
               disable: str | Iterable[str] = (), repeat: int = 1,
               allow_outside_meshes: bool = False) -> tuple[Image, "FrameStats"]:
        """Load (a path) or check (a :class:`Project`) and render ``project``: ``(image,
        stats)``, image (H, W, 3) uint8 top row first, at ``size`` (width, height; default
        the camera's). ``disable`` names passes to skip; stats are the median over
        ``repeat`` frames. The plugins it names are found as ``planefx render`` finds them,
        their problems listed in ``stats.problems``."""
        self._live()
        _check_options(self.limits, allow_outside_meshes)
        path = "<memory>" if isinstance(project, Project) else project
        if isinstance(project, Project):
            frame = self._frame_of(project, size)
        else:
            project, frame = load_frame(project, size, limits=self.limits,
                                        allow_outside_meshes=allow_outside_meshes)
        plugins, problems = (plugin_passes(frame, path, limits=self.limits)
                             if frame.passes.plugins else ([], []))
        image, stats = self.render_frame(frame, plugins, disable=disable, repeat=repeat)
        if problems:
            from planefx.passes.registry import reports
            stats.passes.extend(reports(problems))
            stats.problems[:0] = [str(p) for p in problems]  # found first, then disabled
        return image, stats

    def _frame_of(self, project: Project, size):
        """The frame of ``project`` at ``size``, from the last project's when only the camera
        changed (:func:`planefx.kept.frame_of`)."""
        last, self._last = self._last, None
        frame, self._last = frame_of(last, project, size, self.limits, load_frame, _in_memory)
        return frame

    def release(self) -> None:
        """Free the GL context and everything made in it; rendering afterwards is refused."""
        self._last = None
        for r in getattr(self, "_chains", {}).values():
            r.release()
        self._chains = {}
        if self._ctx is not None:
            if self._own_ctx:
                self._ctx.release()
            self._ctx = None

    def __enter__(self) -> "Renderer":
        return self

    def __exit__(self, *exc) -> None:
        self.release()


def render(project: Project | str | PathLike, *, size: tuple[int, int] | None = None,
           samples: int = 0, disable: str | Iterable[str] = (),
           limits: Limits = DEFAULT_LIMITS, allow_outside_meshes: bool = False
           ) -> tuple[Image, "FrameStats"]:
    """Render ``project`` (a path or a :class:`Project`) once, headless:
    ``(image, stats)``, image (H, W, 3) uint8 top row first (see :meth:`Renderer.render`)."""
    _want("project", isinstance(project, (Project, str, PathLike)), project,
          "a planefx.Project or a path")
    check_size(size)
    with Renderer(samples=samples, limits=limits) as r:
        return r.render(project, size=size, disable=disable,
                        allow_outside_meshes=allow_outside_meshes)

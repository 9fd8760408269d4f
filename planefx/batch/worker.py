"""One batch task, run in a worker process (a local pool's or a Dask worker's): render a
project with the process's kept renderer, write its PNG, check it against a golden image.

The renderer (one GL context and its compiled programs) is made on the first task of each
thread, in that thread, and kept for the next tasks (:func:`kept_renderer`): nothing GL is
ever pickled. A task that disabled a plugin pass, or failed inside the renderer, drops it, so
the next project starts from a fresh one and an image never depends on what the worker
rendered before. Plugin code can reach and change anything of its process (make a cached
mesh's arrays writeable and change them): after a project that ran a plugin pass, the
renderer is dropped and the mesh cache emptied, so the next project is built afresh.
Library warnings are silenced in the task (the manifest and the batch's lines report). The image goes through the very calls ``planefx render`` makes
(:meth:`planefx.api.Renderer.render`, :func:`planefx.editor.files.save_png`), so the two
write the same bytes.
"""
from __future__ import annotations

import glob
import hashlib
import os
import socket
import threading
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

from planefx.api import BudgetError, ProjectError, Renderer, strict_problems
from planefx.editor import meshes
from planefx.editor.files import save_png
from planefx.passes.builtin import BUILTIN_PASS_NAMES
from planefx.passes.failures import describe
from planefx.passes.limits import DEFAULT_LIMITS, Limits

from .check import check_image

__all__ = ["Task", "render_task", "failure", "kept_renderer", "drop_renderer", "file_sha256",
           "worker_name", "remove_temporaries"]


@dataclass(frozen=True)
class Task:
    """What a worker needs for one project (plain data: it crosses process boundaries).

    ``size`` (width, height) or None for the project's own; ``golden`` the golden PNG to
    compare with (None: no check); ``tolerance`` the fraction of non-edge pixels allowed to
    differ, ``max_mean`` their largest mean difference in 1/255 (None: not checked);
    ``strict``: a plugin pass the project names that is missing or was disabled makes the
    project fail.
    """

    name: str
    project: str
    output: str
    size: tuple[int, int] | None = None
    samples: int = 0
    disable: tuple[str, ...] = ()
    golden: str | None = None
    tolerance: float = 0.0
    max_mean: float | None = None
    strict: bool = False
    limits: Limits = DEFAULT_LIMITS
    allow_outside_meshes: bool = False


_local = threading.local()


def kept_renderer(samples: int, limits: Limits = DEFAULT_LIMITS) -> Renderer:
    """This thread's renderer for ``samples`` and ``limits`` (made, in this thread, on first
    use)."""
    r = getattr(_local, "renderer", None)
    if r is not None and (r.samples, r.limits) != (samples, limits):
        drop_renderer()
        r = None
    if r is None:
        _local.disabled = []
        r = _local.renderer = Renderer(samples=samples, limits=limits,
                                       on_disable=lambda n, why: _local.disabled.append(n))
    return r


def drop_renderer(*, meshes_too: bool = False) -> None:
    """Release this thread's kept renderer, if any (and with ``meshes_too`` empty the
    process's mesh cache)."""
    r = getattr(_local, "renderer", None)
    _local.renderer = None
    if r is not None:
        r.release()
    if meshes_too:
        meshes.clear_cache()


def file_sha256(path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def remove_temporaries(output: Path) -> None:
    """Remove the temporary files a write of ``output`` that was killed left beside it
    (:func:`planefx.editor.files.atomic_write` names them ``.NAME.*.tmp``)."""
    for tmp in output.parent.glob(f".{glob.escape(output.name)}.*.tmp"):
        tmp.unlink(missing_ok=True)


def worker_name(pid: int | None = None) -> str:
    """``host:pid`` of process ``pid`` of this machine (default: this process): the
    manifest's ``worker``, who rendered a project."""
    return f"{socket.gethostname()}:{os.getpid() if pid is None else pid}"


def failure(error: str | None, worker: str | None = None, attempts: int = 1) -> dict:
    """The worker's fields of a project that was not rendered: ``error`` says why;
    ``attempts`` the workers that tried it (more than one: Dask gave it to another after
    one died)."""
    return {"output_sha256": None, "frame_ms": None, "passes": None, "problems": [],
            "error": error, "worker": worker, "attempts": attempts}


def render_task(task: Task) -> dict:
    """Render ``task``'s project to ``task.output``; the manifest fields the worker knows:
    ``output_sha256``, ``frame_ms``, ``passes``, ``problems``, ``error`` (None or one line),
    ``worker``, ``warm`` (the worker's renderer was already made: no context creation),
    ``wall_ms`` (load + render + write), and with a golden image the check's fields
    (:func:`planefx.batch.check.check_image`)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return _render_task(task)


def _render_task(task: Task) -> dict:
    t0 = time.perf_counter()
    line = failure(None, worker_name())
    try:
        kept = getattr(_local, "renderer", None)
        line["warm"] = kept is not None and (kept.samples, kept.limits) == (task.samples,
                                                                             task.limits)
        renderer = kept_renderer(task.samples, task.limits)
        try:
            image, stats = renderer.render(Path(task.project), size=task.size,
                                           disable=task.disable,
                                           allow_outside_meshes=task.allow_outside_meshes)
        except Exception as e:
            if not isinstance(e, (ProjectError, BudgetError)):
                drop_renderer(meshes_too=True)  # the context may be unusable, or a plugin
            raise                               # may have changed what it reached
        doc = stats.as_json()
        ran_plugin = any(p["name"] not in BUILTIN_PASS_NAMES for p in doc["passes"])
        if _local.disabled or ran_plugin:
            drop_renderer(meshes_too=ran_plugin)
        line.update(frame_ms=doc["frame_ms"], passes=doc["passes"], problems=doc["problems"])
        save_png(image, Path(task.output))
        line["output_sha256"] = file_sha256(task.output)
        if task.golden is not None:
            line.update(check_image(image, Path(task.golden), task.tolerance, task.max_mean))
        strict = strict_problems(stats) if task.strict else []
        if strict:
            line["error"] = f"{task.project}: --strict: {'; '.join(strict)}"
    except ProjectError as e:
        line["error"] = str(e)
    except BudgetError as e:  # bad input as much as a bad file: said the same way
        line["error"] = f"{task.project}: {e}"
    except OSError as e:
        line["error"] = f"{e.filename or task.output}: cannot write ({e.strerror or e})"
    except Exception as e:  # a failure of the renderer itself: reported, the batch goes on
        line["error"] = f"{task.project}: render failed: {describe(e)}"
    line["wall_ms"] = round((time.perf_counter() - t0) * 1e3, 3)
    return line

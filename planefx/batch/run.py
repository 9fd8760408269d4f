"""``planefx batch``: check the options, skip the projects the manifest says are current,
render the others on the chosen engine, record each result as it comes, report.

Exit status (SPEC): 0 when every project rendered (or was current) and every check passed,
1 otherwise, 2 for bad command-line input (:class:`BadBatchInput`, raised before anything is
written), 130 when interrupted (what finished is in the manifest, and no image of a project
that was being rendered is left without its line: run again to resume).

Errors name files as the command line did, on every engine: a cluster at ``--address`` is
sent absolute paths, and its messages are given back in the command's own terms.
"""
from __future__ import annotations

import math
import os
import sys
import time
from dataclasses import dataclass, fields
from datetime import datetime, timezone
from pathlib import Path

from planefx.passes.limits import DEFAULT_LIMITS, LIMIT_HELP, Limits

from .check import TOLERANCE, check_image, read_png
from .jobs import BadBatchInput, Job, collect, input_sha256
from .manifest import CHECK_FIELDS, MANIFEST, Manifest
from .worker import Task, file_sha256, remove_temporaries

__all__ = ["BatchOptions", "run_batch", "ENGINES"]

ENGINES = ("local", "dask")
#: seconds a project may take before its worker is killed (``--timeout``); the heaviest input
#: the default budgets accept renders in about 25 s
DEFAULT_TIMEOUT_S = 300.0


@dataclass
class BatchOptions:
    """``planefx batch``'s command line, parsed (``size`` already (w, h) or None)."""

    inputs: list[str]
    out: Path
    size: tuple[int, int] | None = None
    samples: int = 0
    disable: tuple[str, ...] = ()
    workers: int | None = None
    engine: str = "local"
    address: str | None = None
    check: Path | None = None
    tolerance: float | None = None
    max_mean: float | None = None
    timeout: float = DEFAULT_TIMEOUT_S
    strict: bool = False
    limits: Limits = DEFAULT_LIMITS
    allow_outside_meshes: bool = False

    def validate(self) -> None:
        """BadBatchInput for options that contradict or are out of range (the image's
        samples and pixels as ``planefx render`` checks them, before any worker starts)."""
        from planefx.api import BudgetError, check_image as check_pixels, check_samples
        try:
            check_samples(self.samples, "--samples")
            check_pixels(self.size or (1, 1), self.samples, self.limits)
        except BudgetError as e:
            raise BadBatchInput(f"--size {self.size[0]}x{self.size[1]}: {e}") from None
        except ValueError as e:
            raise BadBatchInput(str(e)) from None
        if not (isinstance(self.timeout, (int, float)) and 0 < self.timeout < math.inf):
            raise BadBatchInput(f"--timeout: seconds > 0, got {self.timeout}")
        if self.workers is not None and self.workers < 1:
            raise BadBatchInput(f"--workers: must be >= 1, got {self.workers}")
        if self.engine not in ENGINES:
            raise BadBatchInput(f"--engine: must be one of {', '.join(ENGINES)}, "
                                f"got {self.engine!r}")
        if self.address is not None and self.engine != "dask":
            raise BadBatchInput("--address: only with --engine dask")
        if self.address is not None and self.workers is not None:
            raise BadBatchInput("--workers: not with --address (the cluster has its workers)")
        if self.tolerance is not None:
            if self.check is None:
                raise BadBatchInput("--tolerance: only with --check")
            if not 0 <= self.tolerance <= 1:
                raise BadBatchInput(f"--tolerance: a fraction in [0, 1], got {self.tolerance}")
        if self.max_mean is not None:
            if self.check is None:
                raise BadBatchInput("--max-mean: only with --check")
            if not 0 <= self.max_mean <= 255:
                raise BadBatchInput(f"--max-mean: in 1/255, from 0 to 255, got {self.max_mean}")
        if self.check is not None and not self.check.is_dir():
            raise BadBatchInput(f"--check: {self.check}: no such folder")
        if self.out.exists() and not self.out.is_dir():
            raise BadBatchInput(f"--out: {self.out}: not a folder")
        known = known_passes()
        for name in self.disable:
            if name not in known:
                raise BadBatchInput(f"--disable: unknown pass {name!r} "
                                    f"(known: {', '.join(known)})")

    @property
    def arguments(self) -> dict:
        """The options as the manifest's first line records them (budgets: those raised)."""
        out = {f.name: getattr(self, f.name) for f in fields(self)
               if f.name not in ("limits", "out")}
        out.update(out=str(self.out), check=None if self.check is None else str(self.check),
                   size=list(self.size) if self.size else None, disable=list(self.disable),
                   limits={name: getattr(self.limits, name) for name in LIMIT_HELP
                           if getattr(self.limits, name) != getattr(DEFAULT_LIMITS, name)})
        return out

    @property
    def render_options(self) -> dict:
        """What, besides the inputs, the image depends on (a skip needs the same)."""
        return {"size": list(self.size) if self.size else None, "samples": self.samples,
                "disable": sorted(self.disable)}


def known_passes() -> list[str]:
    """The built-in passes and every plugin pass found."""
    from planefx.passes.builtin import BUILTIN_PASS_NAMES
    from planefx.passes.discovery import discover
    return [*BUILTIN_PASS_NAMES, *discover().names()]


def planefx_version() -> str:
    """``planefx.__version__``, or the installed distribution's version."""
    import planefx
    version = getattr(planefx, "__version__", None)
    if version is None:
        from importlib.metadata import PackageNotFoundError, version as dist_version
        try:
            version = dist_version("planefx")
        except PackageNotFoundError:
            version = "unknown"
    return str(version)


def run_header(opts: "BatchOptions") -> dict:
    """The manifest's first line for this run: planefx's version, when, the options, the
    golden folder and the check's tolerances."""
    checked = opts.check is not None
    return {"version": planefx_version(),
            "started": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "arguments": opts.arguments, "golden": str(opts.check) if checked else None,
            "tolerance": (opts.tolerance or 0.0) if checked else None,
            "max_mean": opts.max_mean}


def max_image_bytes(opts: "BatchOptions") -> int:
    """More than the largest PNG a render within the pixel budget writes: its raw RGB bytes
    and a margin for the rows' filter bytes and the chunks (a PNG is never much larger)."""
    return opts.limits.pixels * 3 + (1 << 20)


def default_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


class Reporter:
    """The progress bar (on a terminal only) and the lines on stderr."""

    def __init__(self, total: int, stream=None):
        from tqdm import tqdm
        self.stream = stream if stream is not None else sys.stderr
        self.bar = tqdm(total=total, unit="project", file=self.stream, leave=False,
                        disable=not _isatty(self.stream), dynamic_ncols=True)
        self._said: set[str] = set()

    def say(self, text: str) -> None:
        if text in self._said:
            return
        self._said.add(text)
        if self.bar.disable:
            print(text, file=self.stream, flush=True)
        else:
            self.bar.write(text, file=self.stream)

    def step(self, label: str) -> None:
        self.bar.set_postfix_str(label, refresh=False)
        self.bar.update(1)

    def close(self) -> None:
        self.bar.close()


def _isatty(stream) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False


def run_batch(opts: BatchOptions, *, stdout=None, stderr=None) -> int:
    """Run the batch ``opts`` describes; the exit status. BadBatchInput (nothing written)
    for bad command-line input."""
    opts.validate()
    if opts.samples > 1 and opts.address is None:
        _check_samples_here(opts)
    jobs = collect(opts.inputs)
    _refuse_outputs(opts, jobs)
    if opts.engine == "dask":
        from .engine_dask import require_dask
        require_dask()
    try:
        manifest = Manifest.load(opts.out)
    except OSError as e:
        raise BadBatchInput(f"{opts.out / MANIFEST}: cannot read ({e.strerror or e})") from None
    manifest.header = run_header(opts)
    batch = Batch(opts, manifest, Reporter(len(jobs), stderr))
    if manifest.dropped:
        batch.report.say(f"planefx: {manifest.path}: {manifest.dropped} line(s) dropped (not "
                         f"a project's line: invalid JSON, NaN or infinity, nested too deep); "
                         f"their projects are rendered again")
    t0, engine = time.perf_counter(), None
    try:
        todo: dict[str, tuple[Job, str | None]] = {}
        for job in jobs:
            sha = input_sha256(job.project, opts.limits, opts.allow_outside_meshes)
            if batch.manifest.is_current(job.output_name, sha, opts.render_options,
                                         max_image_bytes(opts)):
                batch.current(job)
            else:
                todo[job.name] = (job, sha)
        if todo:
            with _engine(opts, len(todo)) as engine:  # may refuse --address: nothing written
                opts.out.mkdir(parents=True, exist_ok=True)
                for task, result in engine.results(_task(opts, job) for job, _ in todo.values()):
                    batch.rendered(*todo[task.name], result, task)
    except KeyboardInterrupt:
        batch.report.close()
        if engine is not None:  # stopped by now: what it was rendering has no line
            batch.forget(engine.in_flight())
        print(f"planefx: interrupted ({sum(batch.counts.values())} of {len(jobs)} projects "
              f"done, in {batch.manifest.path}; run again to resume)", file=batch.report.stream)
        return 130
    finally:
        batch.report.close()
    c, dt = batch.counts, time.perf_counter() - t0
    print(f"batch: {c['rendered']} rendered, {c['current']} current, {c['failed']} failed"
          + (f", {batch.check_failed} failed the check" if opts.check is not None else "")
          + f" -> {batch.manifest.path} ({dt:.1f} s, {c['rendered'] / dt:.2f} projects/s)",
          file=stdout if stdout is not None else sys.stdout)
    return 1 if c["failed"] or batch.check_failed else 0


def _refuse_outputs(opts: BatchOptions, jobs: list[Job]) -> None:
    """BadBatchInput, before anything is read or rendered, for an output (the manifest, a
    ``NAME.png``) that exists and is not a regular file (a FIFO, a device, a folder)."""
    from planefx.editor.files import not_regular
    for path in (opts.out / MANIFEST, *(opts.out / job.output_name for job in jobs)):
        kind = not_regular(path)
        if kind is not None:
            raise BadBatchInput(f"--out: {path}: is {kind}, not a regular file (only "
                                f"regular files are written)")


def _check_samples_here(opts: BatchOptions) -> None:
    """``--samples`` against GL_MAX_SAMPLES of this machine's driver, the one the workers
    started here use (a context made and released; none available: the workers say so)."""
    from planefx.api import Renderer
    from planefx.passes.target import ContextError
    try:
        Renderer(samples=opts.samples, limits=opts.limits).release()
    except ValueError as e:
        raise BadBatchInput(f"--samples: {str(e).removeprefix('samples: ')}") from None
    except ContextError:
        pass


def _engine(opts: BatchOptions, n_tasks: int):
    workers = min(opts.workers or default_workers(), n_tasks)
    if opts.engine == "dask":
        from .engine_dask import DaskEngine
        return DaskEngine(workers=None if opts.address else workers, address=opts.address,
                          timeout=opts.timeout)
    from .engine_local import LocalPool
    return LocalPool(workers, opts.timeout)


def _task(opts: BatchOptions, job: Job) -> Task:
    """``job``'s task; its paths absolute for a cluster at ``--address`` (whose workers run
    in folders of their own), as named for workers started here (in this folder)."""
    place = Path.absolute if opts.address else (lambda p: p)
    golden = _golden(opts, job)
    return Task(name=job.name, project=str(place(job.project)),
                output=str(place(opts.out / job.output_name)), size=opts.size,
                samples=opts.samples, disable=tuple(opts.disable),
                golden=None if golden is None else str(place(Path(golden))),
                tolerance=opts.tolerance or 0.0, max_mean=opts.max_mean, strict=opts.strict,
                limits=opts.limits, allow_outside_meshes=opts.allow_outside_meshes)


def _as_named(result: dict, task: Task, opts: BatchOptions, job: Job) -> dict:
    """``result`` with the paths ``task`` sent (absolute for ``--address``) written back as
    the command line named them, in its error, check error and problems."""
    names = [(task.project, str(job.project)),
             (task.output, str(opts.out / job.output_name))]
    if task.golden is not None:
        names.append((task.golden, _golden(opts, job)))
    names = [(a, b) for a, b in names if a != b]
    if not names:
        return result

    def back(text):
        if not isinstance(text, str):
            return text
        for sent, named in names:
            text = text.replace(sent, named)
        return text
    out = dict(result, error=back(result.get("error")))
    if "check_error" in out:
        out["check_error"] = back(out["check_error"])
    if isinstance(out.get("problems"), list):
        out["problems"] = [back(p) for p in out["problems"]]
    return out


def _golden(opts: BatchOptions, job: Job) -> str | None:
    return None if opts.check is None else str(opts.check / job.output_name)


class Batch:
    """One run's bookkeeping: each project's line into the manifest, what went wrong onto
    stderr, the counts (``rendered``, ``current``, ``failed``; ``check_failed``)."""

    def __init__(self, opts: BatchOptions, manifest: Manifest, report: Reporter):
        self.opts, self.manifest, self.report = opts, manifest, report
        self.counts = {"rendered": 0, "current": 0, "failed": 0}
        self.check_failed = 0

    def current(self, job: Job) -> None:
        """``job`` is current: kept, its image checked again with ``--check`` (its old
        check's fields dropped without)."""
        opts = self.opts
        line = {k: v for k, v in self.manifest.get(job.output_name).items()
                if k not in CHECK_FIELDS}
        if opts.check is not None:
            image = read_png(opts.out / job.output_name)
            line.update(check_image(image, Path(_golden(opts, job)), opts.tolerance or 0.0,
                                    opts.max_mean))
        self.counts["current"] += 1
        self._record(job, line)
        self.report.step(f"{job.name} (current)")

    def rendered(self, job: Job, sha: str | None, result: dict, task: Task) -> None:
        """``result`` (a worker's fields) came back for ``job`` (sent as ``task``), whose
        inputs hash to ``sha``."""
        result = _as_named(result, task, self.opts, job)
        line = {"project": str(job.project), "output": job.output_name, "input_sha256": sha,
                **result, "options": self.opts.render_options}
        self.counts["rendered" if line["error"] is None else "failed"] += 1
        for problem in line.get("problems") or []:
            self.report.say(f"planefx: {problem}")
        attempts = line.get("attempts") or 1
        if attempts > 1 and line["error"] is None:
            self.report.say(f"planefx: {job.project}: {attempts - 1} worker(s) died rendering "
                            f"it; rendered on attempt {attempts} by {line.get('worker')}")
        if line["error"] is not None:
            self.report.say(line["error"])
        self._record(job, line)
        self.report.step(job.name)

    def forget(self, tasks) -> None:
        """The runs of ``tasks`` were stopped: remove an image one of them may have written
        that its manifest line does not name (none, or an older one)."""
        for task in tasks:
            image = self.opts.out / f"{task.name}.png"
            remove_temporaries(image)
            line = self.manifest.get(image.name) or {}
            try:
                if image.is_file() and file_sha256(image) != line.get("output_sha256"):
                    image.unlink()
            except OSError:
                pass

    def _record(self, job: Job, line: dict) -> None:
        self.manifest.record(line)
        opts = self.opts
        if opts.check is None or line["output_sha256"] is None or line.get("ok"):
            return
        self.check_failed += 1
        mean = line.get("mean_diff")
        self.report.say(f"planefx: {opts.out / job.output_name}: " + (
            line["check_error"] or
            f"{line['mismatch_fraction']:.4%} of {line['compared_pixels']} non-edge pixels "
            f"differ from {_golden(opts, job)} by more than {TOLERANCE}/255 "
            f"(tolerance {opts.tolerance or 0.0:.4%})"
            + ("" if opts.max_mean is None or mean is None else
               f", their mean difference {mean:.3f}/255 (--max-mean {opts.max_mean:g})")))

"""The ``planefx`` command line (also ``python -m planefx``): edit, render, reference, bench,
batch.

Bad input exits with code 2 and one line on stderr naming the file, the JSON path and the
reason; nothing is written then. Input is checked against budgets a user can raise
(``--limit NAME=N``, :mod:`passes.limits`) before anything is allocated, and outputs before
anything is rendered (:func:`editor.files.check_outputs`). Outputs are written atomically
(:mod:`editor.files`), to paths made absolute when the command starts. No traceback reaches
the terminal: library warnings are silenced, and an unexpected failure is one line and exit
code 1 (``PLANEFX_TRACEBACK=1`` shows it whole); Ctrl-C is one line and exit code 130, and
every other way out of a command is one line too (:mod:`planefx.process`).
Nothing imports this module: it sits on top of :mod:`planefx.api`.
"""
from __future__ import annotations

import argparse
import logging
import os
import sys
import warnings
from pathlib import Path

from planefx.bundled import showcase

EXIT_FAILED = 1
EXIT_BAD_INPUT = 2


class UsageError(Exception):
    """Bad command-line input; the message is the one line to print."""


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line (SPEC: bad input is one line, exit 2)."""

    def error(self, message: str):
        where = self.prog.removeprefix("planefx").strip()  # "render", or "" for planefx itself
        raise UsageError(f"{where + ': ' if where else ''}{message[:300]} "
                         f"(see {self.prog} --help)")


def parse_size(text: str) -> tuple[int, int]:
    """``"WxH"`` -> (W, H), both positive integers."""
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise UsageError(f"--size: must be WxH with positive integers, got {text[:40]!r}") from None
    if w <= 0 or h <= 0 or w > 16384 or h > 16384:
        raise UsageError(f"--size: width and height must be 1..16384, got {text[:40]!r}")
    return w, h


def parse_limits(args):
    """The :class:`Limits` of ``--limit NAME=N ...`` (UsageError for a bad one); their
    messages say ``--limit`` to raise a budget."""
    from dataclasses import replace

    from planefx.passes.limits import DEFAULT_LIMITS, RAISE_ON_COMMAND_LINE
    try:
        return replace(DEFAULT_LIMITS, raise_with=RAISE_ON_COMMAND_LINE).with_overrides(
            getattr(args, "limit", None) or ())
    except ValueError as e:
        raise UsageError(str(e)) from None


def _load(args, size, limits):
    """``(project, frame)`` of ``args.project``, its image checked against the budget."""
    from planefx.api import BudgetError, check_image, load_frame, may_peel
    from planefx.editor.project import ProjectError
    project, frame = load_frame(Path(args.project), size, limits=limits,
                                allow_outside_meshes=args.allow_outside_meshes)
    try:
        check_image(frame.camera.size_px, getattr(args, "samples", 0), limits,
                    peels=may_peel(frame))
    except BudgetError as e:
        if size is not None:
            raise UsageError(f"--size {args.size}: {e}") from None
        raise ProjectError(str(args.project), "$.camera.size", str(e)) from None
    return project, frame


def _check_outputs(args, project) -> dict[str, Path]:
    """``-o`` and ``--stats`` checked, as absolute paths (write those: a plugin's
    ``os.chdir`` moves nothing)."""
    from planefx.api import OutputPathError, check_outputs, input_files
    try:
        return check_outputs({"-o": args.output, "--stats": getattr(args, "stats", None)},
                             inputs=[Path(args.project), *input_files(project)])
    except OutputPathError as e:
        raise UsageError(str(e)) from None


def _say(line: str) -> None:
    print(f"planefx: {line}", file=sys.stderr)


def _stuck(name: str, what: str) -> None:
    """A plugin call that could not be interrupted: give up, saying why (the watchdog's
    thread; the render thread is stuck, so nothing is written)."""
    _say(f"plugin pass {name!r} is stuck in {what} (it did not stop when interrupted); "
         f"giving up, nothing written")
    sys.stderr.flush()
    from planefx.passes.containment import hard_exit
    hard_exit(EXIT_FAILED)


def cmd_render(args) -> int:
    from planefx.api import Renderer, plugin_passes, strict_problems
    from planefx.editor.files import save_png, write_json
    from planefx.passes.builtin import BUILTIN_PASS_NAMES
    from planefx.passes.registry import reports
    limits = parse_limits(args)
    size = parse_size(args.size) if args.size else None
    if args.samples < 0 or args.samples & (args.samples - 1):
        raise UsageError(f"--samples: must be 0 or a power of two (1, 2, 4, ...), "
                         f"got {args.samples}")
    if args.repeat < 1:
        raise UsageError(f"--repeat: must be >= 1, got {args.repeat}")
    if args.repeat > limits.repeat:
        raise UsageError(f"--repeat: {limits.over('repeat', f'{args.repeat} frames')}")
    project, frame = _load(args, size, limits)
    outputs = _check_outputs(args, project)
    plugins, problems = plugin_passes(frame, Path(args.project), limits=limits)
    known = [*BUILTIN_PASS_NAMES, *(p.name for p in plugins)]
    for name in args.disable:
        if name not in known:
            raise UsageError(f"--disable: unknown pass {name[:80]!r} (known: {', '.join(known)})")
    for line in problems:
        _say(line)
    try:
        renderer = Renderer(samples=args.samples, limits=limits, on_stuck=_stuck,
                            on_disable=lambda n, why: _say(f"plugin pass {n!r} disabled: {why}"))
    except ValueError as e:  # the sample count this GL driver cannot do
        raise UsageError(f"--samples: {str(e).removeprefix('samples: ')}") from None
    with renderer:
        image, stats = renderer.render_frame(frame, plugins, disable=args.disable,
                                             repeat=args.repeat)
    stats.passes.extend(reports(problems))
    stats.problems[:0] = [str(p) for p in problems]  # found first, then disabled
    save_png(image, outputs["-o"])
    if "--stats" in outputs:
        write_json(outputs["--stats"], stats.as_json())
    print(f"rendered {args.project} -> {args.output} ({stats.width}x{stats.height}; "
          f"{frame_times(stats, args.repeat)})")
    failed = strict_problems(stats) if args.strict else []
    for line in failed:
        _say(f"--strict: {line}")
    return EXIT_FAILED if failed else 0


def frame_times(stats, repeat: int) -> str:
    """``first frame 1152.1 ms incl. shader compile; warm frame 9.3 ms (median of 9)``: a
    new renderer's first frame compiles its shaders, so it is said apart from the others."""
    first = stats.first_ms if stats.first_ms is not None else stats.frame_ms
    text = f"first frame {first:.1f} ms incl. shader compile"
    if stats.warm_ms is not None:
        text += f"; warm frame {stats.warm_ms:.1f} ms (median of {repeat - 1})"
    return text


def cmd_reference(args) -> int:
    from planefx import reference
    from planefx.editor.files import save_png
    limits = parse_limits(args)
    size = parse_size(args.size) if args.size else None
    project, frame = _load(args, size, limits)
    outputs = _check_outputs(args, project)
    image = reference.render(frame).to_uint8()
    save_png(image, outputs["-o"])
    print(f"reference {args.project} -> {args.output} ({image.shape[1]}x{image.shape[0]})")
    return 0


def has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def cmd_edit(args) -> int:
    project = Path(args.project) if args.project else showcase()
    limits = parse_limits(args)
    if not has_display():
        from planefx.editor.project import load_project  # validate before saying anything
        load_project(project, limits=limits, allow_outside_meshes=args.allow_outside_meshes)
        out = Path("out").resolve()
        out.mkdir(exist_ok=True)
        png = out / f"{project.stem}.png"
        print(f"no display: rendering {project} headless instead of opening the editor")
        ns = argparse.Namespace(project=str(project), output=str(png), size=None, samples=4,
                                stats=None, disable=[], repeat=1, limit=args.limit,
                                strict=False, allow_outside_meshes=args.allow_outside_meshes)
        cmd_render(ns)
        print(f"the image went to {png}")
        return 0
    from planefx.editor.app import run
    return run(project, limits=limits, allow_outside_meshes=args.allow_outside_meshes)


def cmd_bench(args) -> int:
    from planefx.bench.run import BenchError, run_bench
    try:
        return run_bench([Path(p) for p in args.projects], Path(args.out), quick=args.quick,
                         rounds=args.rounds, clock=args.clock)
    except BenchError as e:
        raise UsageError(str(e)) from None


def _trust_options(p: argparse.ArgumentParser) -> None:
    """``--limit NAME=N`` and ``--allow-outside-meshes`` (SPEC "Limits and trust")."""
    from planefx.passes.limits import DEFAULT_LIMITS, LIMIT_HELP
    p.add_argument("--limit", action="append", default=[], metavar="NAME=N",
                   help="raise a budget: " + "; ".join(
                       f"{k} ({v}, default {getattr(DEFAULT_LIMITS, k)})"
                       for k, v in LIMIT_HELP.items()))
    p.add_argument("--allow-outside-meshes", action="store_true",
                   help="let the project read mesh files outside its folder")


def cmd_batch(args) -> int:
    from planefx.batch import BadBatchInput, BatchOptions, run_batch
    try:
        return run_batch(BatchOptions(
            inputs=args.inputs, out=Path(args.out), size=parse_size(args.size) if args.size
            else None, samples=args.samples, disable=tuple(args.disable), workers=args.workers,
            engine=args.engine, address=args.address, strict=args.strict,
            check=Path(args.check) if args.check else None, tolerance=args.tolerance,
            max_mean=args.max_mean, timeout=args.timeout, limits=parse_limits(args),
            allow_outside_meshes=args.allow_outside_meshes))
    except BadBatchInput as e:
        raise UsageError(str(e)) from None


def cmd_import(args) -> int:
    from planefx.api import OutputPathError
    from planefx.scenes import import_scene
    try:
        summary = import_scene(args.scene, args.output, limits=parse_limits(args),
                               mirrors_from_planes=args.mirrors_from_planes)
    except OutputPathError as e:
        raise UsageError(str(e)) from None
    print(f"planefx: imported {args.scene} into {args.output}")
    for line in summary:
        print(f"  {line}")
    return 0


def cmd_export(args) -> int:
    from planefx.api import OutputPathError
    from planefx.scenes import export_scene
    try:
        size, summary = export_scene(args.project, args.output, limits=parse_limits(args),
                                     allow_outside_meshes=args.allow_outside_meshes)
    except OutputPathError as e:
        raise UsageError(str(e)) from None
    print(f"planefx: exported {args.project} to {args.output} ({size} bytes)")
    for line in summary:
        print(f"  {line}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="planefx", description="planefx: edit and render scenes of pluggable "
                "effect passes (transparency, planar reflections, projected planar shadows)",
                epilog="planefx COMMAND --help says more; the commands in detail: docs/cli.md")
    p.add_argument("--version", action="version", version=f"planefx {_version()}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    e = sub.add_parser("edit", help="open the desktop editor")
    e.add_argument("project", nargs="?", help="project file (default: the bundled showcase)")
    _trust_options(e)
    e.set_defaults(func=cmd_edit)

    r = sub.add_parser("render", help="render a project headless (EGL)")
    r.add_argument("project")
    r.add_argument("-o", "--output", required=True, metavar="OUT.png")
    r.add_argument("--size", metavar="WxH", help="default: the project's camera.size")
    r.add_argument("--samples", type=int, default=0, help="MSAA samples (default 0: exact)")
    r.add_argument("--stats", metavar="STATS.json", help="write per-pass timings and skips")
    r.add_argument("--disable", nargs="+", default=[], metavar="PASS", help="passes to skip")
    r.add_argument("--repeat", type=int, default=1, metavar="N",
                   help="render N frames; stats are medians")
    r.add_argument("--strict", action="store_true",
                   help="exit 1 when a plugin the project names is missing, refused or "
                        "disabled for misbehaving")
    _trust_options(r)
    r.set_defaults(func=cmd_render)

    f = sub.add_parser("reference", help="render a project with the CPU reference renderer")
    f.add_argument("project")
    f.add_argument("-o", "--output", required=True, metavar="OUT.png")
    f.add_argument("--size", metavar="WxH")
    _trust_options(f)
    f.set_defaults(func=cmd_reference)

    b = sub.add_parser("bench", help="run time against error: CSV, JSON and a plot")
    b.add_argument("projects", nargs="*", help="default: every bundled project")
    b.add_argument("--out", default="bench-out", metavar="DIR")
    b.add_argument("--quick", action="store_true", help="a short run (fewer settings, small size)")
    b.add_argument("--rounds", type=int, metavar="N",
                   help="timing rounds (default 8, up to twice as many while intervals are "
                        "wide; more rounds, narrower intervals)")
    b.add_argument("--clock", choices=("auto", "wall", "cpu"), default="auto",
                   help="the time the front and the plot use (both are always measured; "
                        "auto: cpu with llvmpipe, else wall)")
    b.set_defaults(func=cmd_bench)
    i = sub.add_parser("import", help="make a project of a glTF 2.0 scene (.glb, .gltf)")
    i.add_argument("scene", metavar="SCENE.glb")
    i.add_argument("-o", "--output", required=True, metavar="PROJECT.json",
                   help="the project; its meshes and textures go into meshes/ and textures/ "
                        "beside it")
    i.add_argument("--mirrors-from-planes", action="store_true",
                   help="flat, smooth (roughness <= 0.1), metallic (>= 0.9) primitives become "
                        "mirrors, large flat ones facing up shadow receivers")
    i.add_argument("--limit", action="append", metavar="NAME=N",
                   help="raise a budget (see planefx render --help)")
    i.set_defaults(func=cmd_import)
    x = sub.add_parser("export", help="write a project as a glTF 2.0 binary (.glb)")
    x.add_argument("project")
    x.add_argument("-o", "--output", required=True, metavar="SCENE.glb")
    _trust_options(x)
    x.set_defaults(func=cmd_export)
    a = sub.add_parser("batch", help="render many projects (a process pool or a Dask cluster)")
    a.add_argument("inputs", nargs="+", metavar="PROJECT_OR_FOLDER",
                   help="project files, and folders whose *.json are rendered")
    a.add_argument("--out", required=True, metavar="DIR", help="DIR/NAME.png, DIR/manifest.jsonl")
    a.add_argument("--size", metavar="WxH", help="default: each project's camera.size")
    a.add_argument("--samples", type=int, default=0, help="MSAA samples (default 0: exact)")
    a.add_argument("--disable", nargs="+", default=[], metavar="PASS", help="passes to skip")
    a.add_argument("--workers", type=int, metavar="N", help="worker processes (default: CPUs)")
    a.add_argument("--engine", choices=("local", "dask"), default="local")
    a.add_argument("--address", metavar="ADDR", help="a Dask scheduler (--engine dask)")
    a.add_argument("--check", metavar="GOLDEN_DIR", help="compare with GOLDEN_DIR/NAME.png")
    a.add_argument("--tolerance", type=float, metavar="FRACTION",
                   help="non-edge pixels allowed to differ (default 0)")
    a.add_argument("--max-mean", type=float, metavar="LEVELS",
                   help="with --check: the largest mean difference over non-edge pixels, in "
                        "1/255 (default: not checked)")
    a.add_argument("--timeout", type=float, default=300.0, metavar="SECONDS",
                   help="a project's time before its worker is killed (default 300)")
    a.add_argument("--strict", action="store_true",
                   help="a named plugin pass missing or disabled fails the project")
    _trust_options(a)
    a.set_defaults(func=cmd_batch)
    a.error = lambda message: a.exit(EXIT_BAD_INPUT, f"planefx batch: {message}\n")  # one line
    return p


def _version() -> str:
    import planefx
    return planefx.__version__


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if not argv:  # no command: what the commands are, on stderr
        build_parser().print_help(sys.stderr)
        return EXIT_BAD_INPUT
    warnings.simplefilter("ignore")  # numpy's and trimesh's: the one line says what is wrong
    root = logging.getLogger()
    if not any(isinstance(h, logging.NullHandler) for h in root.handlers):
        root.addHandler(logging.NullHandler())  # (trimesh logs; no "last resort" printing)
    try:
        args = build_parser().parse_args(argv)
    except UsageError as e:
        _say(str(e))
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        _say("interrupted (Ctrl-C)")
        return 130
    from planefx.process import run_command
    return run_command(lambda: _run(args), _say)


def _run(args) -> int:
    """The command ``args`` names; its exit code, every failure one line."""
    from planefx.editor.project import ProjectError
    from planefx.passes.target import ContextError
    try:
        return args.func(args)
    except (ProjectError, UsageError) as e:
        print(str(e) if isinstance(e, ProjectError) else f"planefx: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as e:
        if not e.filename:  # not an output's: a failure like any other
            return _failed(e)
        _say(f"{e.filename}: cannot write ({e.strerror or e})")  # after all (a full disk...)
        return EXIT_BAD_INPUT
    except ContextError as e:
        _say(str(e))
        return EXIT_FAILED
    except MemoryError:
        _say("out of memory (lower the size, the samples or the scene; see --limit)")
        return EXIT_FAILED
    except Exception as e:  # a bug, or a GL driver failing: one line, never a traceback
        if os.environ.get("PLANEFX_TRACEBACK"):
            raise
        return _failed(e)


def _failed(e: BaseException) -> int:
    from planefx.passes.failures import describe
    _say(f"failed: {describe(e)[:300]} (PLANEFX_TRACEBACK=1 shows the traceback)")
    return EXIT_FAILED


if __name__ == "__main__":
    sys.exit(main())

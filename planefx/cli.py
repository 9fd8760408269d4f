"""The ``planefx`` command line (also ``python -m planefx``): edit, render, reference, bench.

Bad input exits with code 2 and one line on stderr naming the file, the JSON path and the
reason; nothing is written then. Outputs are written atomically (:mod:`editor.files`).
Nothing imports this module: it sits on top of :mod:`planefx.api`.
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from planefx.bundled import showcase

EXIT_BAD_INPUT = 2


class UsageError(Exception):
    """Bad command-line input; the message is the one line to print."""


def parse_size(text: str) -> tuple[int, int]:
    """``"WxH"`` -> (W, H), both positive integers."""
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise UsageError(f"--size: must be WxH with positive integers, got {text!r}") from None
    if w <= 0 or h <= 0 or w > 16384 or h > 16384:
        raise UsageError(f"--size: width and height must be 1..16384, got {text!r}")
    return w, h




def cmd_render(args) -> int:
    from planefx.api import Renderer, load_frame, plugin_passes
    from planefx.editor.files import save_png, write_json
    from planefx.passes.builtin import BUILTIN_PASS_NAMES
    from planefx.passes.registry import reports
    size = parse_size(args.size) if args.size else None
    if args.samples < 0:
        raise UsageError(f"--samples: must be >= 0, got {args.samples}")
    if args.repeat < 1:
        raise UsageError(f"--repeat: must be >= 1, got {args.repeat}")
    for out in filter(None, (args.output, args.stats)):
        if not Path(out).resolve().parent.is_dir():
            raise UsageError(f"{out}: cannot write (no such directory)")
    _, frame = load_frame(Path(args.project), size)
    plugins, problems = plugin_passes(frame, Path(args.project))
    known = [*BUILTIN_PASS_NAMES, *(p.name for p in plugins)]
    for name in args.disable:
        if name not in known:
            raise UsageError(f"--disable: unknown pass {name!r} (known: {', '.join(known)})")
    for line in problems:
        print(f"planefx: {line}", file=sys.stderr)
    with Renderer(samples=args.samples,
                  on_disable=lambda n, why: print(f"planefx: plugin pass {n!r} disabled: "
                                                  f"{why}", file=sys.stderr)) as renderer:
        image, stats = renderer.render_frame(frame, plugins, disable=args.disable,
                                             repeat=args.repeat)
    stats.passes.extend(reports(problems))
    stats.problems.extend(str(p) for p in problems)
    save_png(image, Path(args.output))
    if args.stats:
        write_json(Path(args.stats), stats.as_json())
    print(f"rendered {args.project} -> {args.output} ({stats.width}x{stats.height}, "
          f"{stats.frame_ms:.1f} ms/frame)")
    return 0


def cmd_reference(args) -> int:
    from planefx import reference
    from planefx.api import load_frame
    from planefx.editor.files import save_png
    size = parse_size(args.size) if args.size else None
    _, frame = load_frame(Path(args.project), size)
    image = reference.render(frame).to_uint8()
    save_png(image, Path(args.output))
    print(f"reference {args.project} -> {args.output} ({image.shape[1]}x{image.shape[0]})")
    return 0


def has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def cmd_edit(args) -> int:
    project = Path(args.project) if args.project else showcase()
    if not has_display():
        from planefx.editor.project import load_project  # validate before saying anything
        load_project(project)
        out = Path("out").resolve()
        out.mkdir(exist_ok=True)
        png = out / f"{project.stem}.png"
        print(f"no display: rendering {project} headless instead of opening the editor")
        ns = argparse.Namespace(project=str(project), output=str(png), size=None, samples=4,
                                stats=None, disable=[], repeat=1)
        cmd_render(ns)
        print(f"the image went to {png}")
        return 0
    from planefx.editor.app import run
    return run(project)


def cmd_bench(args) -> int:
    from planefx.bench.run import BenchError, run_bench
    try:
        return run_bench([Path(p) for p in args.projects], Path(args.out), quick=args.quick,
                         rounds=args.rounds, clock=args.clock)
    except BenchError as e:
        raise UsageError(str(e)) from None


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="planefx", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)

    e = sub.add_parser("edit", help="open the desktop editor")
    e.add_argument("project", nargs="?", help="project file (default: the bundled showcase)")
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
    r.set_defaults(func=cmd_render)

    f = sub.add_parser("reference", help="render a project with the CPU reference renderer")
    f.add_argument("project")
    f.add_argument("-o", "--output", required=True, metavar="OUT.png")
    f.add_argument("--size", metavar="WxH")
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
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    from planefx.editor.project import ProjectError
    from planefx.passes.target import ContextError
    try:
        return args.func(args)
    except (ProjectError, UsageError) as e:
        print(str(e) if isinstance(e, ProjectError) else f"planefx: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as e:  # an output that cannot be written (a folder, no permission...)
        print(f"planefx: {e.filename or ''}: cannot write ({e.strerror or e})", file=sys.stderr)
        return EXIT_BAD_INPUT
    except ContextError as e:
        print(f"planefx: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())

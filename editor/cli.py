"""The ``planefx`` command line (also ``python -m editor``): edit, render, reference, bench.

Bad input exits with code 2 and one line on stderr naming the file, the JSON path and the
reason; nothing is written then. Outputs are written to a temporary file and renamed.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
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


def atomic_write(path: Path, write) -> None:
    """Call ``write(tmp_path)`` on a temporary file beside ``path``, then rename it to ``path``."""
    path = Path(path)
    if not path.parent.is_dir():
        raise UsageError(f"{path}: cannot write (no such directory {str(path.parent)!r})")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        write(Path(tmp))
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def save_png(image, path: Path) -> None:
    """Write (h, w, 3) uint8 ``image`` (top row first) as an 8-bit RGB PNG, atomically."""
    from PIL import Image
    atomic_write(path, lambda tmp: Image.fromarray(image, "RGB").save(tmp, format="PNG"))


def load_frame(project_path: Path, size):
    """Project file -> (Project, Frame) or ProjectError."""
    from planefx.editor.build import build_frame
    from planefx.editor.project import load_project
    project = load_project(project_path)
    return project, build_frame(project, size=size)


def make_plugins(frame, project_path: Path):
    """Plugin passes the project names, and the problems found (plugins missing, unloadable...)."""
    from planefx.editor.project import ProjectError
    from planefx.passes.registry import PluginSettingsError, discover
    registry = discover()
    try:
        plugin_passes, problems = registry.instantiate(frame.passes.plugins)
    except PluginSettingsError as e:
        raise ProjectError(str(project_path), e.json_path, e.reason) from None
    return plugin_passes, [*registry.problems, *problems]


def cmd_render(args) -> int:
    from planefx.passes.registry import reports
    from planefx.passes.renderer import BUILTIN_PASS_NAMES, Renderer
    size = parse_size(args.size) if args.size else None
    if args.samples < 0:
        raise UsageError(f"--samples: must be >= 0, got {args.samples}")
    if args.repeat < 1:
        raise UsageError(f"--repeat: must be >= 1, got {args.repeat}")
    for out in filter(None, (args.output, args.stats)):
        if not Path(out).resolve().parent.is_dir():
            raise UsageError(f"{out}: cannot write (no such directory)")
    project, frame = load_frame(Path(args.project), size)
    plugin_passes, problems = make_plugins(frame, Path(args.project))
    known = [*BUILTIN_PASS_NAMES, *(p.name for p in plugin_passes)]
    for name in args.disable:
        if name not in known:
            raise UsageError(f"--disable: unknown pass {name!r} (known: {', '.join(known)})")
    for line in problems:
        print(f"planefx: {line}", file=sys.stderr)
    renderer = Renderer(extra_passes=plugin_passes, samples=args.samples,
                        on_disable=lambda n, why: print(f"planefx: plugin pass {n!r} disabled: "
                                                        f"{why}", file=sys.stderr))
    try:
        image, stats = renderer.render(frame, disabled=args.disable, repeat=args.repeat)
    finally:
        renderer.release()
    stats.passes.extend(reports(problems))
    save_png(image, Path(args.output))
    if args.stats:
        doc = stats.as_json()
        doc["problems"] = [str(p) for p in problems]
        atomic_write(Path(args.stats),
                     lambda tmp: tmp.write_text(json.dumps(doc, indent=2) + "\n"))
    print(f"rendered {args.project} -> {args.output} ({stats.width}x{stats.height}, "
          f"{stats.frame_ms:.1f} ms/frame)")
    return 0


def cmd_reference(args) -> int:
    from planefx import reference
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
    from planefx.editor.bench import run_bench
    return run_bench([Path(p) for p in args.projects], Path(args.out), quick=args.quick)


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
    except ContextError as e:
        print(f"planefx: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())

"""A seeded mutator over the bundled projects, run against ``planefx render`` in-process, and
the judge of its outcome classes (:mod:`hostile_cases`: *rendered* or *refused*; anything
else is a bug). ``test_fuzz.py`` runs a few hundred cases in about a minute; for the
numbers of the issue's closing note run it alone::

    .venv/bin/python tests/hostile/fuzz.py --cases 2400 --seed 13

which prints the counts (tried / refused cleanly / rendered / bugs), the most common
refusals, and writes the heaviest accepted case to ``--keep DIR`` for an RSS measurement in
a process of its own (``/usr/bin/time -v planefx render ...``).

A case is a mutated project (values, keys, types, structure, mesh files, plugins, the text
itself) plus mutated arguments (size, samples, repeat, outputs). Mesh files and plugins the
mutations point at live in a workspace made once: hostile meshes (NaN, degenerate, huge,
a zip, a FIFO, a device, a symlink loop, links outside the folder, a "secret" file outside)
and plugins that raise, exit, leak GL state, touch the readback's pack state or the frame
target (row length, skip rows, a bound pack buffer, the target deleted or released) or
change the working directory. Outputs may be a FIFO, a socket, ``/dev/null``, a symlink to
it or a folder: those must be refused, and left what they were.

The exit family (:func:`run_exit_cases`, ``--exits``) runs in subprocesses, since its cases
end processes: plugins that call ``posix._exit``, ``os.execv``, ``os._exit`` from a thread of
their own, raise ``KeyboardInterrupt``, close stdout, or ``os.chdir`` before a relative
``-o``. Its judge: exit 0 only with the PNG where the command line named it, any other exit
(1, 2, 130) with exactly one line and no PNG.
"""
from __future__ import annotations

import copy
import json
import os
import random
import resource
import shutil
import sys
import time
import zipfile
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from hostile_cases import MAX_LINE, ROOT, run_cli  # noqa: E402

SECRET = "SECRET-5d41402abc"
TRI = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
QUAD = "v -1 0 -1\nv -1 0 1\nv 1 0 1\nv 1 0 -1\nf 1 2 3\nf 1 3 4\n"

PLUGINS = {
    "raiser": "raise RuntimeError('boom')",
    "exiter": "sys.exit(0)",
    "hardexit": "os._exit(0)",
    "emptier": "frame.items.clear()",
    "wireframe": "gl.glPolygonMode(gl.FRONT_AND_BACK, gl.LINE)",
    "discard": "gl.glEnable(gl.RASTERIZER_DISCARD)",
    "quiet": "pass",
    # the readback's pack state and the frame target (issue 27): the chain must notice
    "rowlength": "gl.glPixelStorei(gl.PACK_ROW_LENGTH, 1 << 16)",
    "skiprows": "gl.glPixelStorei(gl.PACK_SKIP_ROWS, 4096)",
    "packbuffer": "gl.glBindBuffer(gl.PIXEL_PACK_BUFFER, rc.ctx.buffer(reserve=64).glo)",
    "readfbo": "gl.glBindFramebuffer(gl.READ_FRAMEBUFFER, 0)",
    "deletefbo": "gl.glDeleteFramebuffers(1, ctypes.byref(gl.GLuint(rc.target.glo)))",
    "release": "rc.target.release()",
    "chdir": "os.chdir('/')",
    "umask": "os.umask(0o777)",
}
#: the plugins above that must be disabled whenever they draw
TOUCHING = ("wireframe", "discard", "rowlength", "skiprows", "packbuffer", "readfbo",
            "deletefbo", "release")
PLUGIN_SRC = '''
import ctypes, os, sys
from planefx.passes import gl
from planefx.passes.plugin import PluginPass


class P(PluginPass):
    name = "{name}"

    def draw(self, rc, frame, view):
        {body}
'''

MESH_FILES = ["ok.obj", "quad.obj", "tri.stl", "nan.obj", "inf.obj", "degen.obj", "huge.obj",
              "tiny.obj", "zero.obj", "nofaces.obj", "big.zip", "fifo.obj", "dev.obj",
              "dir.obj", "loop.obj", "link_out.obj", "secret.obj", "secret.xyz", "missing.obj",
              "../outside/real.obj", "../../etc/passwd", "/etc/passwd", "a\0b.obj",
              "\ud800.obj", "", "x" * 5000 + ".obj", "junk.ply", "text.stl"]
VALUES = [-1, 0, 1, -0.0, 1e300, -1e300, 5e-324, 1e-300, 1e16, 2 ** 64, 3.5, 1000000, "",
          "x" * 100_000, "sorted", [], {}, None, True, False, [1e300, 0, 0], [0, 0, 0],
          [1, 2], [[1]], {"a": {}}, [0.5, 0.5, 0.5], [1, 1, 1, 1], 7, 1024, 4096, 65]
TEXT_VALUES = ["NaN", "Infinity", "-Infinity", "1" * 5000, '"\\ud800"', '"\\u0000"',
               '{"a": ' * 700 + "{}" + "}" * 700, "[" * 40 + "]" * 40]
KEYS = ["colour", "x", "file", "primitive", "enabled", "name", "", "k" * 50_000, "__proto__",
        "radius", "passes", "fog", "outline", "fgo", *PLUGINS]
SIZES = ["24x16"] * 60 + ["1x1", "64x48", "0x0", "99999x2", "16384x16384", "abc", "3x",
                          "-4x4", "8192x4096", "200x200"]
SAMPLES = [0] * 50 + [1, 2, 3, 4, 64, -1]
REPEATS = [1] * 50 + [0, 2, 100_000, -5]
LIMITS = ["mesh_triangles=100", "scene_triangles=2000", "pixels=100", "json_depth=3",
          "project_bytes=100", "mesh_bytes=10", "repeat=1", "bogus=1", "pixels=-1",
          "json_depth=999999", "meshes=3", "views=2", "draws=40", "drawn_triangles=2000",
          "transparent=2", "file_triangles=3"]
#: what a frame multiplies (issue 27's budgets on one frame's work: meshes, views, draws,
#: drawn_triangles): each a way to make one frame draw much more than the file is long
WORK = ("receivers", "mirrors", "area_lights", "peel", "distinct")


def make_workspace(root: Path) -> Path:
    """The project folder every case is written into, with its hostile meshes and plugins."""
    proj = root / "proj"
    (root / "outside").mkdir(parents=True, exist_ok=True)
    proj.mkdir(parents=True, exist_ok=True)
    (root / "outside" / "real.obj").write_text(TRI)
    (root / "outside" / "secret.txt").write_text(f"{SECRET} 1 2\n{SECRET} 3 4\n")
    files = {"ok.obj": TRI, "quad.obj": QUAD, "nan.obj": TRI + "v nan 0 0\nf 1 2 4\n",
             "inf.obj": TRI + "v 0 inf 0\nf 1 2 4\n",
             "degen.obj": "v 0 0 0\nv 0 0 0\nv 0 0 0\nf 1 2 3\n",
             "huge.obj": "v 0 0 0\nv 1e300 0 0\nv 0 1e300 0\nf 1 2 3\n",
             "tiny.obj": "v 0 0 0\nv 1e-300 0 0\nv 0 1e-300 0\nf 1 2 3\n",
             "zero.obj": "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 0 0\n", "nofaces.obj": "v 0 0 0\n",
             "junk.ply": "ply\nformat nonsense\n", "text.stl": f"solid {SECRET}\n"}
    for name, text in files.items():
        (proj / name).write_text(text)
    import trimesh
    trimesh.creation.box().export(proj / "tri.stl")
    with zipfile.ZipFile(proj / "big.zip", "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("big.obj", TRI * 100_000)
    links = {"dev.obj": "/dev/zero", "loop.obj": str(proj / "loop.obj"),
             "link_out.obj": str(root / "outside" / "real.obj"),
             "secret.obj": str(root / "outside" / "secret.txt"),
             "secret.xyz": str(root / "outside" / "secret.txt")}
    for name, target in links.items():
        if not os.path.lexists(proj / name):
            os.symlink(target, proj / name)
    if not (proj / "fifo.obj").exists():
        os.mkfifo(proj / "fifo.obj")
    (proj / "dir.obj").mkdir(exist_ok=True)
    plugins = root / "plugins"
    plugins.mkdir(exist_ok=True)
    for name, body in PLUGINS.items():
        (plugins / f"{name}.py").write_text(PLUGIN_SRC.format(name=name, body=body))
    return proj


@dataclass
class Case:
    index: int
    text: str  # the project file
    args: list = field(default_factory=list)  # after "render PROJECT"
    what: list = field(default_factory=list)  # the mutations, in words


def _nodes(doc, path=()):
    """Every (path, value) of ``doc``, containers included."""
    yield path, doc
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield from _nodes(v, path + (k,))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            yield from _nodes(v, path + (i,))


def _set(doc, path, value):
    if not path:
        return value
    node = doc
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    return doc


def _mutate_doc(rng: random.Random, doc, what: list, markers: dict):
    op = rng.choice(["tweak", "tweak", "tweak", "leaf", "leaf", "delete", "add", "grow", "mesh",
                     "mesh", "prim", "plugin", "plugin", "text_value", "work", "work"])
    nodes = list(_nodes(doc))
    path, value = rng.choice(nodes)
    if op == "tweak":  # a plausible edit: a number scaled, a flag flipped
        numbers = [(p, v) for p, v in nodes if isinstance(v, (int, float))]
        p, v = rng.choice(numbers)
        new = (not v) if isinstance(v, bool) else type(v)(v * rng.choice([0.5, 0.9, 1.1, 2]))
        what.append(f"{'/'.join(map(str, p))} ~ {new}")
        return _set(doc, p, new)
    if op == "leaf":
        new = copy.deepcopy(rng.choice(VALUES))
        what.append(f"{'/'.join(map(str, path))} = {str(new)[:30]}")
        return _set(doc, path, new)
    if op == "text_value":
        marker = f"@@{len(markers)}@@"
        markers[marker] = rng.choice(TEXT_VALUES)
        what.append(f"{'/'.join(map(str, path))} = {markers[marker][:20]}")
        return _set(doc, path, marker)
    if op == "delete":
        dicts = [(p, v) for p, v in nodes if isinstance(v, dict) and v]
        if dicts:
            p, d = rng.choice(dicts)
            k = rng.choice(list(d))
            del d[k]
            what.append(f"delete {'/'.join(map(str, p + (k,)))}")
        return doc
    if op == "add":
        dicts = [(p, v) for p, v in nodes if isinstance(v, dict)]
        p, d = rng.choice(dicts)
        k = rng.choice(KEYS)
        d[k] = copy.deepcopy(rng.choice(VALUES))
        what.append(f"add {'/'.join(map(str, p))}/{k[:20]}")
        return doc
    objects = doc.get("objects") if isinstance(doc, dict) else None
    if not isinstance(objects, list) or not objects or not isinstance(objects[0], dict):
        return doc
    if op == "grow":
        n = rng.choice([2, 50, 400, 3000, 12000])
        base = objects[rng.randrange(len(objects))]
        for i in range(n):
            o = copy.deepcopy(base)
            o["name"] = f"copy{i}"
            o["mesh"] = {"primitive": "sphere", "radius": 0.1 + i * 1e-5,
                         "subdivisions": rng.choice([1, 3, 5])}
            objects.append(o)
        what.append(f"{n} more spheres")
    elif op == "mesh":
        o = rng.choice(objects)
        if isinstance(o, dict):
            o["mesh"] = {"file": rng.choice(MESH_FILES)}
            o.pop("mirror", None)
            o.pop("shadow_receiver", None)
            what.append(f"mesh file {o['mesh']['file'][:30]!r}")
    elif op == "prim":
        o = rng.choice(objects)
        if isinstance(o, dict):
            o["mesh"] = rng.choice([
                {"primitive": "sphere", "subdivisions": rng.choice([5, 6, 7, 8])},
                {"primitive": "torus", "major_sections": 1024, "minor_sections": 1024},
                {"primitive": "cylinder", "sections": 4096},
                {"primitive": "sphere", "radius": 1e-300},
                {"primitive": "torus", "minor_radius": 1e-46},
                {"primitive": "box", "extents": [1e15, 1e15, 1e15]},
                {"primitive": "x" * rng.choice([5, 10_000_000])}])
            what.append(f"primitive {str(o['mesh'])[:40]}")
    elif op == "work":
        _multiply(rng, doc, objects, what)
    elif op == "plugin":
        passes = doc.setdefault("passes", {})
        if isinstance(passes, dict):
            name = rng.choice([*PLUGINS, "fog", "outline", "fgo", "missing"])
            passes[name] = rng.choice([{}, {"enabled": False}, {"density": -1},
                                       {"objects": ["box"]}, {"x": 1}])
            what.append(f"plugin {name}")
    return doc


def _multiply(rng: random.Random, doc: dict, objects: list, what: list) -> None:
    """One of :data:`WORK`: a shape whose frame multiplies its draws (receivers that cast x
    casters, mirrors in mirrors x bounces, area lights x samples, transparent objects x peel
    layers) or its different meshes; ``n`` from a few (rendered) to hundreds (refused by the
    defaults, from the counts alone)."""
    kind, n = rng.choice(WORK), rng.choice([2, 3, 8, 40, 400])
    tile = {"primitive": "plane", "size": [0.2, 0.2]}
    if kind == "receivers":
        objects.extend({"name": f"r{i}", "mesh": tile, "shadow_receiver": True,
                        "casts_shadow": True, "transform": {"translation": [i * 0.3, 0.01 * i, 0]}}
                       for i in range(n))
    elif kind == "mirrors":
        objects.extend({"name": f"m{i}", "mesh": tile, "mirror": True, "transform": {
            "translation": [(-1) ** i * (1 + i * 0.1), 1, 0],
            "rotation_deg": [0, 0, 90 if i % 2 else -90]}} for i in range(min(n, 40)))
        doc.setdefault("passes", {}).setdefault("reflection", {})["bounces"] = rng.choice([2, 4])
    elif kind == "area_lights":
        doc["lights"] = [{"position": [i * 0.2, 4, 2, 1], "radius": 0.3, "samples": 64}
                         for i in range(min(n, 16))]
        objects.append({"name": "floor", "mesh": {"primitive": "plane", "size": [9, 9]},
                        "shadow_receiver": True})
    elif kind == "peel":
        objects.extend({"name": f"g{i}", "mesh": {"primitive": "sphere", "radius": 0.2},
                        "material": {"alpha": 0.5}} for i in range(n))
        doc.setdefault("passes", {})["transparent"] = {"sort": "depth_peel", "peel_layers": 64}
    else:
        objects.extend({"name": f"d{i}", "mesh": {"primitive": "torus",
                                                  "major_radius": 0.4 + i * 1e-4}}
                       for i in range(n))
    what.append(f"work {kind} x{n}")


def generate(index: int, seed: int = 13) -> Case:
    """Case ``index`` of the mutation stream ``seed`` (the same every run)."""
    rng = random.Random(seed * 1_000_003 + index)
    sources = sorted((ROOT / "projects").glob("*.json"))
    source = sources[index % len(sources)]
    doc = json.loads(source.read_text())
    what = [source.name]
    if rng.random() < 0.08:  # a plugin that touches GL or process state, in a sound project
        name = rng.choice([*TOUCHING, "chdir", "umask"])
        doc.setdefault("passes", {})[name] = {}
        return Case(index, json.dumps(doc), ["--size", "24x16", "--samples",
                                             rng.choice(["0", "4"]), "out:normal"],
                    [*what, f"plugin {name} alone"])
    markers: dict[str, str] = {}
    for _ in range(rng.choice([0, 1, 1, 1, 2, 3])):
        doc = _mutate_doc(rng, doc, what, markers)
    text = json.dumps(doc)
    for marker, raw in markers.items():
        text = text.replace(json.dumps(marker), raw)
    roll = rng.random()
    if roll < 0.05:
        cut = rng.randrange(len(text) + 1)
        text = text[:cut]
        what.append(f"truncated at {cut}")
    elif roll < 0.10:
        chars = list(text)
        for _ in range(rng.randint(1, 5)):
            chars[rng.randrange(len(chars))] = rng.choice(["\0", "{", "]", '"', "\ufffd", "é"])
        text = "".join(chars)
        what.append("bytes flipped")
    elif roll < 0.12:
        text = "\ufeff" + text
    args = ["--size", rng.choice(SIZES), "--samples", str(rng.choice(SAMPLES)),
            "--repeat", str(rng.choice(REPEATS))]
    if rng.random() < 0.2:
        args += ["--limit", rng.choice(LIMITS)]
    if rng.random() < 0.1:
        args += ["--disable", rng.choice(["shadow", "fog", "nosuch", "x" * 1000])]
    if rng.random() < 0.1:
        args.append("--allow-outside-meshes")
    out = rng.random()
    args.append(("out:project" if out < 0.03 else "out:dir" if out < 0.06 else
                 "out:same" if out < 0.09 else "out:proc" if out < 0.11 else
                 rng.choice(SPECIAL) if out < 0.21 else "out:normal"))
    return Case(index, text, args, what)


#: outputs that are not regular files: (which option, what it is)
SPECIAL = [("-o", "fifo"), ("-o", "socket"), ("-o", "device"), ("-o", "devlink"),
           ("-o", "dir"), ("--stats", "fifo"), ("--stats", "devlink")]


def special_output(folder: Path, kind: str):
    """A path of ``kind`` in ``folder`` (and a socket object keeping it, or None)."""
    import socket
    path, keep = folder / f"{kind}.out", None
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "socket":
        keep = socket.socket(socket.AF_UNIX)
        keep.bind(str(path))
    elif kind == "devlink":
        os.symlink("/dev/null", path)
    elif kind == "device":
        path = Path("/dev/null")
    elif kind == "dir":
        path.mkdir()
    return path, keep


def _file_type(path: Path) -> int:
    import stat
    return stat.S_IFMT(os.stat(path).st_mode)


@dataclass
class Result:
    case: Case
    kind: str  # "rendered", "refused" or "bug"
    detail: str
    seconds: float
    peak_kib: int


def run_case(case: Case, proj: Path, scratch: Path) -> Result:
    """Run ``case`` and judge it."""
    project = proj / f"case{case.index}.json"
    project.write_bytes(case.text.encode("utf-8", "surrogatepass"))
    out_dir = scratch / f"out{case.index}"
    out_dir.mkdir()
    png, stats = out_dir / "o.png", out_dir / "s.json"
    *args, out = case.args
    special = keep = None
    if isinstance(out, tuple):  # an output that is not a regular file
        (scratch / f"special{case.index}").mkdir()
        special, keep = special_output(scratch / f"special{case.index}", out[1])
        kind_before = _file_type(special)
    target = {"out:project": project, "out:dir": out_dir, "out:proc": Path("/proc/o.png")
              }.get(out, png)
    args = [*args, "-o", special if special is not None and out[0] == "-o" else target,
            "--stats", png if out == "out:same" else
            special if special is not None and out[0] == "--stats" else stats]
    t0, cwd, umask = time.monotonic(), os.getcwd(), os.umask(0o022)
    os.umask(umask)
    o = run_cli("render", project, *args)
    seconds = time.monotonic() - t0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    kind, detail = _judge(o, project, case, png, stats, out_dir)
    if os.getcwd() != cwd:
        kind, detail = "bug", f"the working directory was left at {os.getcwd()}"
        os.chdir(cwd)
    if os.umask(umask) != umask:
        kind, detail = "bug", "the umask was left changed"
    if special is not None:
        if o.code == 0:
            kind, detail = "bug", f"{out[0]} {out[1]} accepted: {o.stderr[:200]}"
        elif _file_type(special) != kind_before:
            kind, detail = "bug", f"{out[0]} {out[1]} replaced"
        if keep is not None:
            keep.close()
        shutil.rmtree(scratch / f"special{case.index}", ignore_errors=True)
    project.unlink(missing_ok=True)
    shutil.rmtree(out_dir, ignore_errors=True)
    return Result(case, kind, detail, seconds, peak)


def _judge(o, project: Path, case: Case, png: Path, stats: Path, out_dir: Path):
    if o.crash is not None:
        return "bug", "exception escaped: " + o.crash.strip().splitlines()[-1][:200]
    if "Traceback" in o.stderr or "Warning" in o.stderr or SECRET in o.stderr:
        return "bug", "stderr: " + o.stderr[:300]
    if project.read_bytes() != case.text.encode("utf-8", "surrogatepass"):
        return "bug", "the project file was changed"
    if o.code == 2:
        if len(o.lines) != 1 or len(o.lines[0]) > MAX_LINE:
            return "bug", f"refused with {len(o.lines)} lines: {o.stderr[:300]}"
        if list(out_dir.iterdir()):
            return "bug", f"refused but wrote {[p.name for p in out_dir.iterdir()]}"
        return "refused", o.lines[0]
    if o.code == 0:
        if not png.is_file():
            return "bug", "exit 0 without the PNG"
        if any(not ln.startswith("planefx: ") for ln in o.lines):
            return "bug", "unexpected stderr: " + o.stderr[:300]
        ran = [p["name"] for p in json.loads(stats.read_text())["passes"]
               if p["name"] in TOUCHING and p["ran"]] if stats.is_file() else []
        if ran:
            return "bug", f"plugin {ran[0]!r} changed GL state and stayed enabled"
        return "rendered", o.stdout.strip()[:200]
    return "bug", f"exit {o.code}: {o.stderr[:300]}"


def run(n: int, seed: int, root: Path, *, budget_s: float | None = None) -> list[Result]:
    """Cases 0..n-1 (stopping early, with ``budget_s``, when the time is up)."""
    proj = make_workspace(root)
    scratch = root / "scratch"
    scratch.mkdir(exist_ok=True)
    old = os.environ.get("PLANEFX_PLUGIN_PATH")
    os.environ["PLANEFX_PLUGIN_PATH"] = str(root / "plugins")
    results, t0 = [], time.monotonic()
    try:
        for i in range(n):
            results.append(run_case(generate(i, seed), proj, scratch))
            if budget_s is not None and time.monotonic() - t0 > budget_s:
                break
    finally:
        if old is None:
            os.environ.pop("PLANEFX_PLUGIN_PATH", None)
        else:
            os.environ["PLANEFX_PLUGIN_PATH"] = old
    return results


# --- the exit family: in subprocesses ---------------------------------------------------------

#: name -> what the plugin's draw does
EXITS = {
    "posix_exit": "posix._exit(0)",
    "execv": "os.execv('/bin/true', ['true'])",
    "thread_exit": "t = threading.Thread(target=os._exit, args=(0,)); t.start(); t.join()",
    "thread_posix_exit": "t = threading.Thread(target=posix._exit, args=(0,)); t.start(); "
                         "t.join()",
    "thread_sys_exit": "t = threading.Thread(target=sys.exit); t.start(); t.join()",
    "keyboard": "raise KeyboardInterrupt",
    "close_stdout": "os.close(1)",
    "close_stderr": "os.close(2)",
    "sigint": "import signal; os.kill(os.getpid(), signal.SIGINT)",
    "atexit_exit": "import atexit; atexit.register(os._exit, 0)",
    "chdir": "os.chdir({elsewhere!r})",
}
EXIT_SRC = PLUGIN_SRC.replace("import ctypes, os, sys", "import ctypes, os, posix, sys, threading")


def run_exit_cases(root: Path, names, *, parallel: int = 4) -> list[tuple[str, str, str]]:
    """Each exit case of ``names`` rendered by ``planefx render`` in a process of its own
    (``parallel`` at a time), from its own working directory with a relative ``-o``;
    ``(name, "ok" | "bug", detail)`` each."""
    import subprocess
    procs, results = [], []
    for name in names:
        work, elsewhere, plugins = (root / name / d for d in ("work", "elsewhere", "plugins"))
        for d in (work, elsewhere, plugins):
            d.mkdir(parents=True, exist_ok=True)
        (plugins / f"{name}.py").write_text(EXIT_SRC.format(
            name=name, body=EXITS[name].format(elsewhere=str(elsewhere))))
        doc = json.loads((ROOT / "projects" / "showcase.json").read_text())
        doc["passes"] = {name: {}}
        (work / "p.json").write_text(json.dumps(doc))
        env = {**os.environ, "PYTHONPATH": str(ROOT), "PLANEFX_PLUGIN_PATH": str(plugins)}
        while len([p for p in procs if p[1].poll() is None]) >= parallel:
            time.sleep(0.05)
        procs.append((name, subprocess.Popen(
            [sys.executable, "-m", "planefx", "render", "p.json", "-o", "o.png", "--size",
             "24x16"], cwd=work, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
            text=True), work, elsewhere))
    for name, proc, work, elsewhere in procs:
        out, err = proc.communicate(timeout=120)
        results.append((name, *_judge_exit(proc.returncode, err, work, elsewhere)))
    return results


def _judge_exit(code: int, stderr: str, work: Path, elsewhere: Path) -> tuple[str, str]:
    lines = [ln for ln in stderr.splitlines() if ln.strip()]
    if "Traceback" in stderr or "cannot write" in stderr:
        return "bug", f"exit {code}: {stderr[:300]}"
    if list(elsewhere.iterdir()):
        return "bug", f"wrote into the plugin's directory: {sorted(elsewhere.iterdir())}"
    if code == 0:
        if not (work / "o.png").is_file():
            return "bug", "exit 0 without the PNG"
        return "ok", "rendered"
    if code in (1, 2, 130):
        if len(lines) != 1 or not lines[0].startswith("planefx: "):
            return "bug", f"exit {code} with {len(lines)} lines: {stderr[:300]}"
        if (work / "o.png").exists():
            return "bug", f"exit {code} but the PNG was written"
        return "ok", lines[0]
    return "bug", f"exit {code}: {stderr[:300]}"


def main(argv=None) -> int:
    import argparse
    import tempfile
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=2400)
    ap.add_argument("--seed", type=int, default=13)
    ap.add_argument("--keep", type=Path, help="write the heaviest accepted case here")
    ap.add_argument("--exits", action="store_true", help="run the exit family only")
    a = ap.parse_args(argv)
    if a.exits:
        with tempfile.TemporaryDirectory() as tmp:
            results = run_exit_cases(Path(tmp), EXITS)
        for name, kind, detail in results:
            print(f"  {kind:3s} {name}: {detail}")
        return 1 if any(kind == "bug" for _, kind, _ in results) else 0
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.monotonic()
        results = run(a.cases, a.seed, Path(tmp))
        took = time.monotonic() - t0
        kinds = Counter(r.kind for r in results)
        print(f"tried {len(results)}: refused cleanly {kinds['refused']}, rendered "
              f"{kinds['rendered']}, bugs {kinds['bug']} ({took:.0f} s)")
        for r in results:
            if r.kind == "bug":
                print(f"  BUG case {r.case.index} {r.case.what} {r.case.args}: {r.detail}")
        reasons = Counter(r.detail.split(": ", 2)[-1][:70] for r in results
                          if r.kind == "refused")
        for reason, count in reasons.most_common(12):
            print(f"  {count:5d}  {reason}")
        accepted = [r for r in results if r.kind == "rendered"]
        if accepted:
            heavy = max(accepted, key=lambda r: r.seconds)
            print(f"slowest accepted: case {heavy.case.index} ({heavy.seconds:.2f} s) "
                  f"{heavy.case.what} {heavy.case.args}")
            print(f"peak RSS of this process: {max(r.peak_kib for r in results) / 1024:.0f} MiB")
            if a.keep:
                a.keep.mkdir(parents=True, exist_ok=True)
                make_workspace(a.keep)
                (a.keep / "proj" / "heaviest.json").write_bytes(
                    heavy.case.text.encode("utf-8", "surrogatepass"))
                (a.keep / "heaviest.args").write_text(json.dumps(heavy.case.args))
    return 1 if kinds["bug"] else 0


if __name__ == "__main__":
    sys.exit(main())

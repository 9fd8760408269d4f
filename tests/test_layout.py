"""The layout docs/architecture.md describes, checked: which package may import which, the
scene model free of GL and GUI, nothing importing the CLI, and no module over ~400 lines
without a reason in its opening docstring."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
#: folder -> the planefx package it is
FOLDERS = {"planefx": "planefx", "passes": "planefx.passes", "reference": "planefx.reference",
           "plugins": "planefx.plugins", "editor": "planefx.editor", "bench": "planefx.bench"}
#: layer -> the layers it may import (docs/architecture.md, "Packages")
ALLOWED = {
    "passes": {"passes"},
    "reference": {"reference", "passes"},
    "plugins": {"plugins", "passes"},
    "model": {"model", "passes"},
    "gui": {"gui", "model", "passes", "reference"},  # reference: picking by ray casting
    "api": {"api", "model", "passes"},
    "bench": {"bench", "api", "model", "passes", "reference", "bundled"},
    "bundled": {"bundled"},
    "cli": {"cli", "api", "bench", "gui", "model", "passes", "reference", "bundled"},
}
GUI = ("app", "render_thread", "render_results", "state", "viewport", "actions", "ui")
MAX_LINES = 420


def layer(module: str) -> str:
    parts = module.split(".")
    if parts[-1] == "__main__":
        return "cli"
    if parts[:2] == ["planefx", "editor"]:
        if len(parts) > 2 and parts[2] in GUI:
            return "gui"
        return "model"
    if len(parts) > 1 and parts[1] in ("passes", "reference", "plugins", "bench"):
        return parts[1]
    if parts == ["planefx"]:
        return "api"
    return {"cli": "cli", "bundled": "bundled"}.get(parts[1], "api")


def modules():
    for folder, package in FOLDERS.items():
        for path in sorted((ROOT / folder).rglob("*.py")):
            rel = path.relative_to(ROOT / folder).with_suffix("")
            parts = [p for p in rel.parts if p != "__init__"]
            yield path, ".".join([package, *parts]), path.name == "__init__.py"


def imports(path: Path, module: str, is_package: bool):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    base = module.split(".") if is_package else module.split(".")[:-1]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield node.lineno, a.name
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                target = ".".join(base[:len(base) - node.level + 1] + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            yield node.lineno, target
            for a in node.names:  # "from planefx import api" imports planefx.api
                if target.startswith("planefx"):
                    yield node.lineno, f"{target}.{a.name}"


ALL = list(modules())


@pytest.mark.parametrize("path, module, is_package", ALL, ids=[m for _, m, _ in ALL])
def test_imports_follow_the_arrows(path, module, is_package):
    own = layer(module)
    bad = []
    for line, target in imports(path, module, is_package):
        top = target.split(".")[0]
        if top in ("passes", "editor", "reference", "plugins", "bench"):
            bad.append(f"line {line}: {target} (import planefx.{target})")
            continue
        if top != "planefx" or target in ("planefx",):
            if own in ("passes", "model", "reference") and top in ("dearpygui",):
                bad.append(f"line {line}: {target} (no GUI below the editor's GUI)")
            continue
        if any(target == f"planefx.{m}" or target.startswith(f"planefx.{m}.") for m in
               ("editor.app", "editor.ui")) and own not in ("gui", "cli"):
            bad.append(f"line {line}: {target}")
            continue
        other = layer(target)
        if other == "cli" and own != "cli":
            bad.append(f"line {line}: {target} (nothing imports the CLI)")
        elif other not in ALLOWED[own] and other != "bundled":  # bundled: a leaf for all
            bad.append(f"line {line}: {target} ({own} may not import {other})")
    assert not bad, f"{module} ({own}):\n" + "\n".join(bad)


def test_the_scene_model_loads_without_gl_or_gui():
    import subprocess
    import sys
    code = ("import sys; import planefx.editor.project, planefx.editor.build; "
            "bad = [m for m in ('moderngl', 'dearpygui', 'OpenGL') if m in sys.modules]; "
            "from planefx.passes import gl; assert gl._lib is None, 'libOpenGL opened'; "
            "print(bad)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


@pytest.mark.parametrize("path, module, is_package", ALL, ids=[m for _, m, _ in ALL])
def test_modules_are_small_or_say_why(path, module, is_package):
    n = len(path.read_text(encoding="utf-8").splitlines())
    doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""
    assert n <= MAX_LINES or "long because" in doc, f"{module}: {n} lines"


# --- import cycles ---------------------------------------------------------------------------

MODULES = {module: (path, is_package) for path, module, is_package in ALL}


def _targets(node, module: str, is_package: bool):
    """The planefx modules an import statement loads (``from x import name``: the module
    ``x.name`` when there is one, else ``x``)."""
    base = module.split(".") if is_package else module.split(".")[:-1]
    if isinstance(node, ast.Import):
        return [a.name for a in node.names if a.name in MODULES]
    target = (".".join(base[:len(base) - node.level + 1] + ([node.module] if node.module else []))
              if node.level else node.module or "")
    out = [f"{target}.{a.name}" for a in node.names if f"{target}.{a.name}" in MODULES]
    if target in MODULES and len(out) < len(node.names):
        out.append(target)
    return out


def _import_graph():
    """(module -> the planefx modules it imports when it is imported, [(module, line,
    target)] imported inside a function instead). A module's own packages are left out (its
    package is being imported already), and so are imports under ``if TYPE_CHECKING:`` (for
    annotations only: they never run)."""
    graph, deferred = {}, []
    for module, (path, is_package) in MODULES.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        top = graph[module] = set()
        funcs = [n for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef,
                                                            ast.AsyncFunctionDef))]
        inside = {id(x) for f in funcs for x in ast.walk(f)}
        typing_only = {id(x) for n in ast.walk(tree) if isinstance(n, ast.If)
                       and getattr(n.test, "id", getattr(n.test, "attr", "")) == "TYPE_CHECKING"
                       for x in ast.walk(n)}
        for node in ast.walk(tree):
            if not isinstance(node, (ast.Import, ast.ImportFrom)):
                continue
            for target in _targets(node, module, is_package):
                if module == target or module.startswith(target + ".") or id(node) in typing_only:
                    continue
                if id(node) in inside:
                    deferred.append((module, node.lineno, target))
                else:
                    top.add(target)
    return graph, deferred


def _reaches(graph, start: str, goal: str) -> bool:
    seen, todo = set(), [start]
    while todo:
        m = todo.pop()
        if m == goal:
            return True
        if m not in seen:
            seen.add(m)
            todo.extend(graph.get(m, ()))
    return False


def test_no_import_cycle_at_module_level():
    graph, _ = _import_graph()
    cycles = [f"{m} -> {t}" for m, ts in graph.items() for t in ts if _reaches(graph, t, m)]
    assert not cycles, "import cycles:\n" + "\n".join(sorted(cycles))


def test_no_deferred_import_dodges_a_cycle():
    """An import inside a function is fine for a heavy or optional library (GL, trimesh,
    plugins found on demand), never to break a cycle: one that the imported module's own
    imports would lead back from is counted, and there must be none."""
    graph, deferred = _import_graph()
    dodges = [f"{m}:{line} imports {t} (which imports {m} back)" for m, line, t in deferred
              if _reaches(graph, t, m)]
    assert not dodges, f"{len(dodges)} deferred imports dodge cycles:\n" + "\n".join(dodges)

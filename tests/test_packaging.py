"""planefx installs one top-level name, and the README's "Install" and "From Python" work as
written, from a wheel in a fresh virtualenv and from another folder.

The wheel is built once (:func:`wheel`) and installed once into a fresh virtualenv
(:func:`venv`) with the README's command, ``pip install dist/planefx-*.whl``; the
dependencies it needs are this environment's (a ``.pth`` file in the new virtualenv
names a folder of links to them, planefx itself left out), so pip resolves them without
downloading anything and the install takes seconds.
"""
from __future__ import annotations

import os
import re
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text(encoding="utf-8")


def _readme_python() -> str:
    return re.search(r"## From Python\n\n```python\n(.*?)```", README, flags=re.S).group(1)


def _run(*cmd, timeout: int = 120, **kw) -> subprocess.CompletedProcess:
    proc = subprocess.run([str(c) for c in cmd], capture_output=True, text=True,
                          timeout=timeout, **kw)
    assert proc.returncode == 0, f"{cmd}: {proc.stderr[-2000:]}"
    return proc


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """The README's wheel build: ``pip wheel --no-deps -w dist .``."""
    assert "pip wheel --no-deps -w dist ." in README
    dist = tmp_path_factory.mktemp("dist")
    _run(sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", dist, ROOT, timeout=300)
    [whl] = dist.glob("planefx-*.whl")
    return whl


def _dependencies_without_planefx(folder: Path) -> Path:
    """A folder of links to this environment's installed packages, planefx's own files
    (its editable install) left out."""
    folder.mkdir()
    for entry in Path(sysconfig.get_paths()["purelib"]).iterdir():
        if "planefx" in entry.name.lower() or entry.suffix == ".pth":
            continue
        (folder / entry.name).symlink_to(entry)
    return folder


@pytest.fixture(scope="module")
def venv(tmp_path_factory, wheel) -> Path:
    """A fresh virtualenv with the wheel installed as the README says, with its Dask extra."""
    assert "pip install dist/planefx-*.whl" in README
    assert 'pip install "$(ls dist/planefx-*.whl)[dask]"' in README
    home = tmp_path_factory.mktemp("venv")
    env_dir = home / "venv"
    _run(sys.executable, "-m", "venv", "--without-pip", env_dir)
    site = Path(_run(env_dir / "bin" / "python", "-c",
                     "import sysconfig; print(sysconfig.get_paths()['purelib'])").stdout.strip())
    (site / "_dependencies.pth").write_text(f"{_dependencies_without_planefx(home / 'deps')}\n")
    pip = [sys.executable, "-m", "pip", "--python", env_dir / "bin" / "python", "install",
           "-q", "--no-index"]  # everything it needs is there: nothing is downloaded
    _run(*pip, wheel, timeout=300)
    _run(*pip, f"{wheel}[dask]", timeout=300)
    return env_dir


@pytest.fixture(scope="module")
def elsewhere(tmp_path_factory) -> Path:
    """A folder outside the checkout with a stray ``editor.py`` (a notebook's) in it."""
    folder = tmp_path_factory.mktemp("elsewhere")
    (folder / "editor.py").write_text("raise SystemExit('wrong editor')\n")
    return folder


def test_the_readme_example_runs_from_the_checkout():
    _run(sys.executable, "-c", _readme_python(), cwd=ROOT, timeout=300)


def test_the_wheel_holds_only_planefx_with_its_data_and_type_marker(wheel):
    names = zipfile.ZipFile(wheel).namelist()
    tops = {name.split("/")[0] for name in names}
    assert tops == {"planefx", f"{wheel.name.split('-')[0]}-{wheel.name.split('-')[1]}.dist-info"}
    for shipped in ("planefx/py.typed", "planefx/passes/lit.glsl", "planefx/passes/cull.c",
                    "planefx/plugins/fog.glsl",
                    "planefx/projects/showcase.json"):
        assert shipped in names


def test_the_readme_runs_from_a_wheel_in_a_fresh_virtualenv(venv, elsewhere, tmp_path):
    python, planefx = venv / "bin" / "python", venv / "bin" / "planefx"
    where = _run(python, "-c", "import planefx; print(planefx.__file__, planefx.__version__)",
                 cwd=elsewhere).stdout.split()
    assert where[0].startswith(str(venv)) and where[1] == "0.1.0"
    assert _run(planefx, "--version", cwd=elsewhere).stdout.strip() == "planefx 0.1.0"
    assert Path(where[0]).with_name("py.typed").is_file()
    _run(python, "-c", _readme_python(), cwd=elsewhere, timeout=300)
    [render] = [line for line in README.splitlines() if line.startswith("planefx render ")]
    out = _run("bash", "-c", f"{render} --size 96x54", cwd=elsewhere,
               env={**os.environ, "PATH": f"{venv / 'bin'}{os.pathsep}{os.environ['PATH']}"})
    assert f"{venv}" in out.stdout and (elsewhere / "showcase.png").stat().st_size > 0
    _run(python, "-c", "import distributed, planefx.batch.engine_dask", cwd=elsewhere)
    kernel = _run(python, "-c", "from planefx.passes import cullkernel; "
                  "print(cullkernel.status())", cwd=elsewhere).stdout.strip()
    assert kernel.startswith("compiled ("), kernel  # the wheel ships the culling's source


def test_discovery_from_the_wheel_finds_the_bundled_plugins(venv, elsewhere):
    code = "from planefx.passes.discovery import discover; print(discover().names())"
    out = _run(venv / "bin" / "python", "-c", code, cwd=elsewhere,
               env={**os.environ, "PLANEFX_PLUGIN_PATH": ""})
    assert out.stdout.strip() == "['fog', 'outline', 'tonemap']"


PLUGINS_DOC = (ROOT / "docs" / "plugins.md").read_text(encoding="utf-8")


def _doc_blocks(lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", PLUGINS_DOC, flags=re.S)


def _vignette_package(folder: Path, *, with_glsl_data: bool = True) -> Path:
    """docs/plugins.md's "Packaging a plugin": its layout, pyproject.toml and section 4's
    plugin file and shader (without the package-data lines: the wheel the recipe warns of)."""
    [toml] = [b for b in _doc_blocks("toml") if "[build-system]" in b]
    if not with_glsl_data:
        toml = toml.split("[tool.setuptools.package-data]")[0]
    pkg = folder / "planefx-vignette"
    (pkg / "planefx_vignette").mkdir(parents=True)
    (pkg / "pyproject.toml").write_text(toml)
    (pkg / "planefx_vignette" / "__init__.py").write_text(_doc_blocks("python")[2])
    (pkg / "planefx_vignette" / "vignette.glsl").write_text(_doc_blocks("glsl")[0])
    return pkg


def _vignette_project(folder: Path) -> Path:
    import json
    data = json.loads((ROOT / "projects" / "opaque.json").read_text())
    data["camera"]["size"] = [64, 48]
    data["passes"] = {**data.get("passes", {}), "vignette": {"strength": 0.9}}
    (folder / "vignetted.json").write_text(json.dumps(data))
    return folder / "vignetted.json"


def test_a_plugin_wheel_built_by_the_docs_recipe_renders_its_glsl(venv, tmp_path):
    import json

    import numpy as np
    from PIL import Image
    assert "pip wheel --no-deps -w dist planefx-vignette/" in PLUGINS_DOC
    pkg = _vignette_package(tmp_path)
    _run(sys.executable, "-m", "pip", "wheel", "--no-deps", "-q",
         "-w", tmp_path / "dist", pkg, cwd=tmp_path, timeout=300)
    [whl] = (tmp_path / "dist").glob("planefx_vignette-1.0-*.whl")
    assert "planefx_vignette/vignette.glsl" in zipfile.ZipFile(whl).namelist()
    _run(sys.executable, "-m", "pip", "--python", venv / "bin" / "python", "install", "-q",
         "--no-index", whl, timeout=300)
    project = _vignette_project(tmp_path)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    planefx = venv / "bin" / "planefx"
    env = {**os.environ, "PLANEFX_PLUGIN_PATH": ""}
    _run(planefx, "render", project, "-o", "on.png", "--stats", "on.json", "--strict",
         cwd=elsewhere, env=env)
    _run(planefx, "render", project, "-o", "off.png", "--disable", "vignette", cwd=elsewhere,
         env=env)
    stats = json.loads((elsewhere / "on.json").read_text())
    assert stats["problems"] == []
    assert {p["name"]: p["ran"] for p in stats["passes"]}["vignette"]
    on, off = (np.asarray(Image.open(elsewhere / f), dtype=int) for f in ("on.png", "off.png"))
    h, w = on.shape[:2]
    for row, col in ((0, 0), (h - 1, w - 1), (h // 2, 3), (h // 2, w // 2)):
        d = 2 * np.array([(col + 0.5) / w, 1 - (row + 0.5) / h]) - 1  # vignette.glsl's d
        want = off[row, col] * (1 - 0.9 * d.dot(d) / 2)
        assert np.abs(on[row, col] - want).max() <= 1.5, (row, col)
    assert (on[0, 0] < off[0, 0] / 2).all()


def test_a_plugin_wheel_without_its_glsl_is_a_reported_problem(tmp_path):
    """The wheel the recipe warns of (no package data): the pass fails its setup, and says so
    in ``problems``; ``--strict`` fails (installed with ``--target``, not into the venv)."""
    import json
    pkg = _vignette_package(tmp_path, with_glsl_data=False)
    _run(sys.executable, "-m", "pip", "wheel", "--no-deps", "-q",
         "-w", tmp_path / "dist", pkg, cwd=tmp_path, timeout=300)
    [whl] = (tmp_path / "dist").glob("planefx_vignette-1.0-*.whl")
    assert not any(n.endswith(".glsl") for n in zipfile.ZipFile(whl).namelist())
    _run(sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target",
         tmp_path / "site", whl)
    env = {**os.environ, "PLANEFX_PLUGIN_PATH": "",
           "PYTHONPATH": os.pathsep.join([str(tmp_path / "site"), str(ROOT)])}
    project = _vignette_project(tmp_path)
    proc = subprocess.run([sys.executable, "-m", "planefx", "render", project, "-o",
                           tmp_path / "o.png", "--stats", tmp_path / "s.json", "--strict"],
                          capture_output=True, text=True, timeout=120, env=env, cwd=tmp_path)
    assert proc.returncode == 1, proc.stderr
    [problem] = json.loads((tmp_path / "s.json").read_text())["problems"]
    assert problem.startswith("plugin pass 'vignette' disabled: setup failed: raised GlslError: ")
    assert "vignette.glsl: no such GLSL file" in problem
    assert proc.stderr.count("no such GLSL file") == 2  # disabled, then --strict's line

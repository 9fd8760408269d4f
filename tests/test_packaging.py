"""planefx installs one top-level name, and the public API works as the README shows it, from
any folder and from a wheel."""
from __future__ import annotations

import os
import re
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _readme_python() -> str:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    return re.search(r"## From Python\n\n```python\n(.*?)```", text, flags=re.S).group(1)


def test_the_readme_example_runs_from_the_checkout():
    proc = subprocess.run([sys.executable, "-c", _readme_python()], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr


def test_a_wheel_installs_only_planefx_and_renders_from_another_folder(tmp_path):
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps",
                            "-q", "-w", str(tmp_path / "dist"), str(ROOT)],
                           capture_output=True, text=True, timeout=300)
    assert build.returncode == 0, build.stderr
    [wheel] = (tmp_path / "dist").glob("planefx-*.whl")
    tops = {name.split("/")[0] for name in zipfile.ZipFile(wheel).namelist()}
    assert tops == {"planefx", f"{wheel.name.split('-')[0]}-{wheel.name.split('-')[1]}.dist-info"}
    target = tmp_path / "site"
    inst = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps",
                           "--target", str(target), str(wheel)],
                          capture_output=True, text=True, timeout=300)
    assert inst.returncode == 0, inst.stderr
    # the wheel's planefx first, this environment's dependencies after it; a folder with a
    # stray editor.py (a notebook's) must not matter
    (tmp_path / "elsewhere").mkdir()
    (tmp_path / "elsewhere" / "editor.py").write_text("raise SystemExit('wrong editor')\n")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(target),
                                                         sysconfig.get_paths()["purelib"]])}
    code = ("import planefx, sys; "
            f"img, st = planefx.render({str(ROOT / 'projects' / 'showcase.json')!r}, size=(64, 36)); "
            "assert img.shape == (36, 64, 3), img.shape; "
            "assert planefx.__file__.startswith(sys.argv[1]), planefx.__file__; "
            "from planefx.passes.discovery import discover; print(discover().names())")
    run = subprocess.run([sys.executable, "-S", "-c", code, str(target)],
                         cwd=tmp_path / "elsewhere", env=env, capture_output=True, text=True,
                         timeout=300)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "['fog', 'outline', 'tonemap']"

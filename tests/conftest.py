"""Shared fixtures: one real headless EGL context for the whole run (no mocks of GL).

With no context the run fails and says why: CI must render for real, never skip it.
"""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from planefx.passes import gl  # noqa: E402
from planefx.passes.glstate import BASELINE, read_back  # noqa: E402
from planefx.passes.target import create_context  # noqa: E402


@pytest.fixture(scope="session")
def gl_ctx():
    ctx = create_context()  # raises ContextError with the EGL reason: a failure, not a skip
    yield ctx
    ctx.release()


@pytest.fixture
def make_renderer(gl_ctx):
    """``make_renderer(**kw)`` -> a Renderer on the shared context; released after the test,
    which also checks that no GL error is pending and the state is back at the baseline."""
    from planefx.passes.renderer import Renderer
    made = []

    def make(**kw):
        r = Renderer(ctx=gl_ctx, **kw)
        made.append(r)
        return r

    _ = gl_ctx.error  # reset the error flag
    yield make
    try:
        assert gl_ctx.error == "GL_NO_ERROR"
        if made:
            assert read_back() == BASELINE
    finally:
        for r in made:
            r.release()
        gl.glBindFramebuffer(gl.FRAMEBUFFER, 0)


@pytest.fixture
def projects_dir() -> Path:
    return ROOT / "projects"


@pytest.fixture(scope="session")
def quick_bench(tmp_path_factory) -> Path:
    """The ``bench.json`` of a real ``planefx bench --quick projects/mirror.json`` (run in a
    subprocess: no GL context in this process, so the GUI tests may use it too)."""
    import subprocess
    out = tmp_path_factory.mktemp("quick-bench") / "bench-out"
    done = subprocess.run([sys.executable, "-m", "planefx", "bench", "--quick", "--out",
                           str(out), str(ROOT / "projects" / "mirror.json")],
                          capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert done.returncode == 0, done.stderr
    return out / "bench.json"

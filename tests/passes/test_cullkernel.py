"""The culling's compiled kernel (passes/cull.c, built by passes/cullkernel.py): built and in
use here, its multi-draws byte for byte numpy's, and without a compiler (or turned off) the
same image through numpy, said in one line."""
from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from planefx import reference
from planefx.passes import cullkernel, drawbuffers

from cullpath import culling_by
from pixels import compare

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))
import bench_floor as bf  # noqa: E402


def test_the_kernel_is_built_and_in_use():
    assert cullkernel.status().startswith("compiled ("), cullkernel.status()
    assert cullkernel.cover() is not None and cullkernel.draws() is not None


@settings(max_examples=200, deadline=None)
@given(st.integers(1, 4), st.sampled_from([1, 2]), st.integers(1, 300), st.integers(0, 10_000),
       st.integers(0, 10_000), st.integers(0, 50), st.floats(0.0, 1.0), st.integers(0, 2**32 - 1))
def test_the_kernels_multi_draws_are_numpys(count, sides, t, at, base, start, density, seed):
    """A keep mask's commands and corner indices, by the kernel and by numpy: the same bytes
    (empty items and sides too)."""
    rng = np.random.default_rng(seed)
    keep = rng.random((count, sides, t) if sides == 2 else (count, t)) < density
    numpy_side = drawbuffers.DrawBuffers.__new__(drawbuffers.DrawBuffers)
    numpy_side._masks, numpy_side._mask_bytes = {}, 0
    with culling_by("numpy"):
        want = numpy_side._culled(keep, count, at, base, start)
    got = cullkernel.drawn(cullkernel.draws(), keep, count, at, base, start)
    assert got == want


def _render_16x9(env: dict) -> dict:
    """Status line and image bytes' hash of the standard scene's 16x9 frame, rendered in a
    fresh process with ``env`` added."""
    code = (
        "import hashlib, json, sys; sys.path.insert(0, 'benchmarks')\n"
        "import bench_floor as bf\n"
        "from planefx.passes import cullkernel\n"
        "from planefx.passes.renderer import Renderer\n"
        "r = Renderer(); n = bf.moving(bf.standard_frame(1, bf.TINY))\n"
        "images = [r.render(n())[0].tobytes() for _ in range(8)]\n"
        "print(json.dumps({'status': cullkernel.status(),"
        " 'image': hashlib.sha256(b''.join(images)).hexdigest()}))\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                         text=True, timeout=120, env={**os.environ, **env})
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_without_a_compiler_numpy_draws_the_same_frames(tmp_path, make_renderer):
    """No compiler (and an empty cache): the culling says so and uses numpy, and the frames
    of a moving camera are the very bytes the kernel's are, which are the reference
    renderer's; PLANEFX_CULL_KERNEL=0 the same. A build leaves its library and no partial
    file."""
    built = _render_16x9({"XDG_CACHE_HOME": str(tmp_path / "built")})
    assert built["status"].startswith("compiled (" + str(tmp_path / "built"))
    assert [p.suffix for p in (tmp_path / "built" / "planefx").iterdir()] == [".so"]
    none = _render_16x9({"XDG_CACHE_HOME": str(tmp_path / "none"), "CC": str(tmp_path / "no-cc")})
    assert none["status"].startswith("numpy (no kernel: "), none["status"]
    assert list((tmp_path / "none" / "planefx").iterdir()) == []
    off = _render_16x9({"PLANEFX_CULL_KERNEL": "0"})
    assert off["status"] == "numpy (PLANEFX_CULL_KERNEL=0)"
    assert built["image"] == none["image"] == off["image"]
    r, moving = make_renderer(), bf.moving(bf.standard_frame(1, bf.TINY))
    frames = [moving() for _ in range(8)]
    images = [r.render(f)[0].copy() for f in frames]
    assert hashlib.sha256(b"".join(i.tobytes() for i in images)).hexdigest() == built["image"]
    for image, frame in zip(images, frames):
        assert compare(image, reference.render(frame)).mismatch_fraction == 0.0


def test_a_damaged_library_in_the_cache_is_built_again(tmp_path):
    """A cached library that does not load (truncated, say) is replaced by a new build; the
    library others sharing the cache load is readable by them."""
    built = _render_16x9({"XDG_CACHE_HOME": str(tmp_path)})
    [lib] = (tmp_path / "planefx").iterdir()
    assert lib.stat().st_mode & 0o777 == 0o755
    lib.write_bytes(b"not a library")
    again = _render_16x9({"XDG_CACHE_HOME": str(tmp_path)})
    assert again["status"] == built["status"] and again["image"] == built["image"]
    assert lib.read_bytes()[:4] == b"\x7fELF"

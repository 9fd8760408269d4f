"""The culling's compiled kernel (passes/cull.c) against numpy's path on hard input, called as
:class:`~passes.triangles.Culling` calls it: degenerate and welded meshes, corners at or
behind the eye, NaN and infinite corners, huge coordinates, windows of one pixel and offset
scissors (int8, int16 and int64 bounds), many items, no items; the multi-draws of masks that
are not C-contiguous or not owned; a point to face of another length; and the build's
compiler with arguments, a relative cache home, no home."""
from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planefx.editor import primitives
from planefx.passes import cullkernel, drawbuffers, drawplan, math3d, triangles
from planefx.passes.base import View
from planefx.passes.frame import Mesh

from cullpath import culling_by

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.skipif(cullkernel.cover() is None, reason=cullkernel.status())

#: exact in binary, so the kernel's sums and numpy's (BLAS, fused or not) round alike
NICE = [0.0, -0.0, 0.5, -0.5, 1.0, -1.0, 2.0, -3.0, 0.25, 7.0, -16.0, 1e6, -1e6, 2.0 ** 40]
WILD = [math.nan, math.inf, -math.inf, 1e30, -1e30, 1e300, -1e300, 5e-324, 1e-300]


def _mesh(positions: np.ndarray, tag: str) -> Mesh:
    return Mesh(f"test:cullkernel-hard-{tag}-{positions.tobytes().hex()[:32]}", positions,
                np.zeros_like(positions))


@st.composite
def meshes(draw):
    """Triangle soups of 1-40 triangles from a few corner values: repeated corners, welded
    corners, zero-area and collinear triangles."""
    t = draw(st.integers(1, 40))
    values = st.sampled_from([0.0, 1.0, -1.0, 0.5, 2.0])
    p = np.array(draw(st.lists(st.tuples(values, values, values), min_size=3 * t,
                               max_size=3 * t)), dtype=np.float64)
    return _mesh(p, "soup")


@st.composite
def windows(draw):
    """A viewport size and a window in it: one pixel, offset scissors; int8, int16, int64."""
    w = draw(st.sampled_from([1, 2, 3, 16, 61, 62, 200, 16381, 16382, 40_000]))
    h = draw(st.sampled_from([1, 2, 9, 34, 35, 1000]))
    window = (0, 0, w, h)
    if draw(st.booleans()):
        x0, y0 = draw(st.integers(0, w - 1)), draw(st.integers(0, h - 1))
        window = (x0, y0, draw(st.integers(1, w - x0)), draw(st.integers(1, h - y0)))
    return (w, h), window


def _numbers(draw, shape, wild: bool):
    pool = NICE + (WILD if wild else [])
    n = int(np.prod(shape))
    if draw(st.booleans()):
        v = draw(st.lists(st.sampled_from(pool), min_size=n, max_size=n))
    else:
        v = draw(st.lists(st.floats(-1e3, 1e3) | st.sampled_from(pool), min_size=n, max_size=n))
    return np.array(v, dtype=np.float64).reshape(shape)


def _both(data, mesh, left, corners, planes, count, window, faces, toward=None):
    """(kernel's answer, numpy's): :meth:`Culling.visible` by either path from the same world
    corners and planes (its draw's kept ones) and view rows (the view's kept ones)."""
    size_px = (window[0] + window[2], window[1] + window[3])
    v = View(np.eye(4), np.eye(4), np.zeros(3), size_px,
             scissor=None if window[:2] == (0, 0) else window)
    m = np.broadcast_to(np.eye(4), (count, 4, 4))
    split = faces == "back_then_front"
    got = {}
    for path in ("kernel", "numpy"):
        free = drawplan.FreePart(m, m, np.zeros((count, drawplan.INSTANCE_FLOATS), np.float32),
                                 None, False)
        free.kept[(0, count, split)] = (data, corners, planes, corners.ctypes.data,
                                        None if planes is None else planes.ctypes.data,
                                        False)  # (not too far: the coverage test asked)
        cull = triangles.Culling(v, free, faces, toward, coverage=True)
        cull.SMALL_PX, cull.MIN_TRIANGLES = 1e30, 1
        triangles._VIEW_ROWS[id(v)] = (v, left, left.ctypes.data)
        try:
            with culling_by(path):
                got[path] = cull.visible(mesh, None, slice(0, count))
        finally:
            triangles._VIEW_ROWS.pop(id(v), None)
    return got["kernel"], got["numpy"]


@settings(max_examples=400, deadline=None)
@given(meshes(), windows(), st.integers(1, 6),
       st.sampled_from(["all", "front", "back", "back_then_front"]), st.booleans(), st.data())
def test_the_kernel_is_numpy_on_hard_input(mesh, sizes, count, faces, wild, data_):
    """Any corners, planes and eye (finite or not, exact or not): the same answer."""
    draw = data_.draw
    split = faces == "back_then_front"
    size_px, window = sizes
    data = triangles.mesh_data(mesh)
    u, t = data.corners.shape[1], data.tri.shape[1]
    left = np.empty((6, 4))
    rows = triangles.window_rows(size_px)
    rows[:4, 3] -= triangles._window_bounds(window).bias
    clip = _numbers(draw, (4, 4), wild)
    with np.errstate(all="ignore"):
        left[:5] = rows @ clip
        corners = _numbers(draw, (4, count * u), wild)
        planes = _numbers(draw, (4, count * t), wild) if split else None
        left[5] = _numbers(draw, (4,), wild)
        got, want = _both(data, mesh, left, corners, planes, count, window,
                          faces)
    assert got.shape == want.shape and got.dtype == want.dtype
    assert np.array_equal(got, want)


def test_no_items_and_no_corners_are_answered():
    """A group of no items (K U = 0): an empty answer, nothing read or written."""
    data = triangles.mesh_data(_mesh(np.eye(3), "one"))
    corners = np.empty((4, 0))
    left = np.zeros((6, 4))
    for point, planes in ((None, None), (np.ones(4), np.empty((4, 0)))):
        world = (data, corners, planes, corners.ctypes.data,
                 None if planes is None else planes.ctypes.data)
        got = cullkernel.covered(cullkernel.cover(), data, left.ctypes.data, world, 0,
                                 triangles._window_bounds((0, 0, 1, 1)), point)
        assert got.shape == ((0, 1) if point is None else (0, 2, 1))


@settings(max_examples=200, deadline=None)
@given(st.integers(1, 5), st.sampled_from([1, 2]), st.integers(1, 60),
       st.sampled_from(["sliced", "transposed", "readonly", "int8"]), st.integers(0, 2**32 - 1))
def test_the_kernels_multi_draws_of_any_mask_layout_are_numpys(count, sides, t, layout, seed):
    """Masks that are views (every other triangle), transposed copies, read-only, or of
    another one-byte type: the kernel's commands and indices are numpy's."""
    rng = np.random.default_rng(seed)
    shape = (count, sides, t) if sides == 2 else (count, t)
    keep = rng.random(shape) < 0.5
    if layout == "sliced":
        keep = (rng.random(shape[:-1] + (2 * t,)) < 0.5)[..., ::2]
    elif layout == "transposed":
        keep = np.ascontiguousarray(keep.T).T
    elif layout == "readonly":
        keep.flags.writeable = False
    else:
        keep = keep.view(np.int8)
    numpy_side = drawbuffers.DrawBuffers.__new__(drawbuffers.DrawBuffers)
    numpy_side._masks, numpy_side._mask_bytes = {}, 0
    with culling_by("numpy"):
        want = numpy_side._culled(keep, count, 5, 7, 3)
    assert cullkernel.drawn(cullkernel.draws(), keep, count, 5, 7, 3) == want


#: an item, and an eye in the world plane of its triangle 174 (about: within rounding)
EDGE_ON_ITEM = np.array([
    [0.6766706814551514, 1.5846936690291917, -0.2997185740189043, -0.46864796440858036],
    [0.49288859493184506, -0.9815198742982106, -0.6041787189765153, 0.2630956288650208],
    [-1.5797851861209333, 0.3725416584163794, -0.3168807860766163, 1.9430785407856765],
    [0.0, 0.0, 0.0, 1.0]])
EDGE_ON_EYE = np.array([-1.033561682261024, 2.959996218099906, -0.6863997813209828])


def test_an_edge_on_triangles_side_is_numpys():
    """The transparent pass's split of a triangle edge-on to the eye (its plane at the eye
    within rounding: the side goes by the sign of a sum that cancels): the kernel's side is
    numpy's (numpy's BLAS fuses multiply-adds, the kernel does not)."""
    v, f = primitives.icosphere(2, 1.0)
    p = v[f].reshape(-1, 3)
    sphere = Mesh("test:cullkernel-hard-edge-on", p, p / np.linalg.norm(p, axis=1)[:, None])
    view = View(math3d.look_at(EDGE_ON_EYE, np.zeros(3), [0, 1, 0]),
                math3d.perspective(math.radians(60), 16 / 9, 0.05, 100.0), EDGE_ON_EYE,
                (160, 90))
    m = EDGE_ON_ITEM[None]
    got = {}
    for path in ("kernel", "numpy"):
        free = drawplan.FreePart(m, m, np.zeros((1, drawplan.INSTANCE_FLOATS), np.float32),
                                 None, False)
        cull = triangles.Culling(view, free, "back_then_front", None, coverage=True)
        cull.SMALL_PX = 1e30
        with culling_by(path):
            got[path] = cull.visible(sphere, None, slice(0, 1))
    assert np.array_equal(got["kernel"][0, :, 174], got["numpy"][0, :, 174])
    assert np.array_equal(got["kernel"], got["numpy"])


@pytest.mark.parametrize("path", ["kernel", "numpy"])
@pytest.mark.parametrize("toward", [(0.0, 1.0, 0.0), (0.0, 1.0, 0.0, 1.0, 0.0)])
def test_a_point_to_face_of_another_length_is_refused(path, toward, monkeypatch):
    """``draw_batch(toward=...)`` (a pass's, a plugin's) of other than 4 numbers: a
    ValueError by either path (the kernel read 4 numbers whatever the length: one past a
    3-vector's end)."""
    if path == "numpy":
        monkeypatch.setattr(cullkernel, "_functions", lambda: None)
    v, f = primitives.icosphere(2, 1.0)  # enough triangles for the coverage test
    p = v[f].reshape(-1, 3)
    mesh = Mesh("test:cullkernel-hard-toward", p, p / np.linalg.norm(p, axis=1)[:, None])
    eye = np.array([0.3, 1.0, 4.0])
    view = View(math3d.look_at(eye, np.zeros(3), [0, 1, 0]),
                math3d.perspective(math.radians(60), 16 / 9, 0.05, 100.0), eye, (48, 27))
    m = np.eye(4)[None]
    free = drawplan.FreePart(m, m, np.zeros((1, drawplan.INSTANCE_FLOATS), np.float32), None,
                             False)
    with pytest.raises(ValueError):
        cull = triangles.Culling(view, free, "back_then_front", np.array(toward),
                                 coverage=True)
        cull.SMALL_PX = 1e30
        cull.visible(mesh, None, slice(0, 1))


def _status(tmp_path, env: dict, prelude: str = "") -> str:
    """The kernel's status line in a fresh process run in ``tmp_path/cwd`` with ``env``
    (None values: unset), after ``prelude``; asking for the kernel raises nothing."""
    cwd = tmp_path / "cwd"
    cwd.mkdir(exist_ok=True)
    code = (prelude + "from planefx.passes import cullkernel\n"
            "cullkernel.cover(), cullkernel.draws()\nprint(cullkernel.status())\n")
    full = {**os.environ, **{k: v for k, v in env.items() if v is not None}}
    for k in [k for k, v in env.items() if v is None]:
        full.pop(k, None)
    out = subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True, text=True,
                         timeout=120, env={**full, "PYTHONPATH": str(ROOT)})
    assert out.returncode == 0, out.stderr
    return out.stdout.strip().splitlines()[-1]


def test_the_build_takes_a_compiler_with_arguments(tmp_path):
    """``CC="cc -w"`` (as make takes it, e.g. ``ccache cc``): the kernel is built."""
    status = _status(tmp_path, {"XDG_CACHE_HOME": str(tmp_path / "c"), "CC": "cc -w"})
    assert status.startswith(f"compiled ({tmp_path / 'c'}"), status


def test_a_relative_cache_home_is_ignored(tmp_path):
    """A relative ``$XDG_CACHE_HOME`` is invalid (the XDG spec: ignored): the library goes
    into ``~/.cache``, nothing into the working directory."""
    status = _status(tmp_path, {"XDG_CACHE_HOME": "rel", "HOME": str(tmp_path / "home")})
    assert status.startswith(f"compiled ({tmp_path / 'home' / '.cache' / 'planefx'}"), status
    assert list((tmp_path / "cwd").iterdir()) == []


def test_no_home_is_numpy_not_an_error(tmp_path):
    """No ``$HOME`` and a user with no passwd entry (a container's arbitrary user): numpy,
    said why (pathlib's home() raised a RuntimeError out of every culled draw)."""
    prelude = ("import pwd\n"
               "def nobody(uid):\n    raise KeyError(uid)\n"
               "pwd.getpwuid = nobody\n")
    status = _status(tmp_path, {"HOME": None, "XDG_CACHE_HOME": None}, prelude)
    assert status.startswith("numpy (no kernel: "), status
    assert list((tmp_path / "cwd").iterdir()) == []


@pytest.mark.parametrize("faces", ["all", "front", "back_then_front"])
def test_many_items_far_and_near_are_numpys(faces):
    """2000 items of an icosphere at 1e-3 to 1e6 from the eye, some around it (corners
    behind the eye), in a 1920x1080 window with a scissor: the kernel's answer is numpy's."""
    rng = np.random.default_rng(7)
    v, f = primitives.icosphere(1, 1.0)
    p = v[f].reshape(-1, 3)
    mesh = Mesh("test:cullkernel-hard-many", p, p / np.linalg.norm(p, axis=1)[:, None])
    data = triangles.mesh_data(mesh)
    n = 2000
    m = math3d.model_matrices(
        [tuple(x) for x in rng.normal(size=(n, 3)) * 10.0 ** rng.uniform(-3, 6, (n, 1))],
        [tuple(x) for x in rng.uniform(-3, 3, (n, 3))],
        [tuple(x) for x in 10.0 ** rng.uniform(-3, 3, (n, 3))])
    corners = np.ascontiguousarray((m @ data.corners).transpose(1, 0, 2).reshape(4, -1))
    planes = None
    if faces == "back_then_front":
        inv = np.linalg.inv(m)
        planes = np.ascontiguousarray((inv.transpose(0, 2, 1) @ data.planes[:4])
                                      .transpose(1, 0, 2).reshape(4, -1))
    window = (100, 50, 1700, 1000)
    eye = np.array([0.5, 0.2, 3.0])
    cfw = math3d.perspective(math.radians(70), 16 / 9, 1e-3, 1e7) @ math3d.look_at(
        eye, np.zeros(3), [0, 1, 0])
    left = np.empty((6, 4))
    rows = triangles.window_rows((1920, 1080))
    rows[:4, 3] -= triangles._window_bounds(window).bias
    left[:5] = rows @ cfw
    left[5, :3], left[5, 3] = eye, 1.0
    got, want = _both(data, mesh, left, corners, planes, n, window, faces)
    assert 0 < want.sum() < want.size
    assert np.array_equal(got, want)


@pytest.mark.parametrize("cpuinfo", ["readable", "missing"])
def test_a_native_build_only_where_the_processor_is_named(cpuinfo, tmp_path, monkeypatch):
    """``-march=native`` only where /proc/cpuinfo names the processor in the library's name:
    without it (macOS, a chroot without /proc) a cached library built for one processor
    would be loaded on another (a home copied to a new machine), and crash it."""
    log = tmp_path / "args"
    cc = tmp_path / "cc"
    cc.write_text(f'#!/bin/sh\necho "$@" >> {log}\nexec cc "$@"\n')
    cc.chmod(0o755)
    monkeypatch.setenv("CC", str(cc))
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    if cpuinfo == "missing":
        monkeypatch.setattr(cullkernel, "CPUINFO", tmp_path / "no-cpuinfo", raising=False)
    path = cullkernel._built()
    assert path.exists()
    native = "-march=native" in log.read_text().split()
    assert native == (cpuinfo == "readable" and cullkernel.platform.machine()
                      in ("x86_64", "aarch64"))


def test_the_status_of_a_kernel_just_decided_has_its_reason(monkeypatch):
    """Another thread asking :func:`cullkernel.status` the moment the first one has decided
    (here: from inside the store of that decision) gets the reason too, never a KeyError."""
    seen = []

    class Watched(dict):
        def __setitem__(self, key, value):
            super().__setitem__(key, value)
            if key == "fns":  # what another thread may do right then
                seen.append(cullkernel.status())

    monkeypatch.setattr(cullkernel, "_state", Watched())
    monkeypatch.setenv("PLANEFX_CULL_KERNEL", "0")
    assert cullkernel.status() == "numpy (PLANEFX_CULL_KERNEL=0)"
    assert seen == ["numpy (PLANEFX_CULL_KERNEL=0)"]

"""The CPU culling's compiled kernel: ``cull.c`` beside this file, built on first use with the
machine's C compiler and kept in the user's cache; without one, numpy decides the same.

The kernel does one culled draw's coverage test (and facing split) in one call instead of about
fifteen numpy calls on arrays of a few hundred corners, each of which costs more in numpy's
per-call overhead than in arithmetic: about 10 us instead of 60 here. Its answer is numpy's:
IEEE products and sums of four terms left to right (no contraction into fused multiply-adds),
IEEE division, the same clamps and integer minima. numpy's BLAS fuses multiply-adds, so a
corner's window rows may differ from it by an ulp, far inside the culling's 1/32-pixel
margin; each plane at the eye (the facing split, whose sign decides an edge-on triangle's
side) numpy sums term by term as the kernel does.

Built with ``$CC`` (a program and its arguments; default ``cc``) for this machine's processor
(``-march=native`` where the compiler takes it and /proc/cpuinfo names the processor) into
``$XDG_CACHE_HOME/planefx`` (an absolute one; default ``~/.cache/planefx``), named by a hash
of the source, the flags and the processor, written to a temporary name and renamed (two
processes building at once both succeed). ``PLANEFX_CULL_KERNEL=0`` turns it off; any
failure (no compiler, a read-only cache, no home) turns it off for the process, and
:func:`status` says why.
"""
from __future__ import annotations

import ctypes
import hashlib
import os
import platform
import shlex
import subprocess
import tempfile
import threading
from pathlib import Path

import numpy as np

SOURCE = Path(__file__).with_name("cull.c")
#: no -ffast-math: NaN corners and IEEE division must behave as in numpy
FLAGS = ("-O3", "-std=c99", "-ffp-contract=off", "-fPIC", "-shared")
#: seconds a build may take
BUILD_TIMEOUT = 60.0
#: names this processor (a library for it only where it does: ``-march=native``)
CPUINFO = Path("/proc/cpuinfo")

_P, _I = ctypes.c_void_p, ctypes.c_int64
_SIGNATURES = {"planefx_cover": [_P, _P, _I, _I, _P, _I, _P, _P, _I, _P, _P, _P],
               "planefx_draws": [_P, _I, _I, _I, _I, _I, _I, _P, _P]}
_lock = threading.Lock()
_state: dict = {}  # "fns": {name: ctypes function} or None, "why": why None, "path"


def cover():
    """The kernel's ``planefx_cover`` (see ``cull.c``) as a ctypes function, or None when
    there is no kernel (then :func:`status` says why)."""
    fns = _functions()
    return fns and fns["planefx_cover"]


def draws():
    """The kernel's ``planefx_draws`` (see ``cull.c``), or None when there is no kernel."""
    fns = _functions()
    return fns and fns["planefx_draws"]


def status() -> str:
    """One line: the kernel's library in use, or why the culling uses numpy."""
    return (f"compiled ({_state['path']})" if _functions() is not None
            else f"numpy ({_state['why']})")


def covered(fn, data, rows_at: int, world, count: int, bounds, point) -> np.ndarray:
    """:func:`triangles.decide`'s answer by ``fn`` (:func:`cover`) for a group of ``count``
    items of the mesh of ``data`` (its :class:`~passes.triangles.MeshData`): from the view's
    rows at address ``rows_at`` (``triangles._view_rows``), the group's ``world``
    (``Culling._world``: its corners and planes and their addresses) and the window's
    ``bounds`` (:class:`~passes.triangles.Bounds`): (K, T), or with ``point`` (4,) the
    "back_then_front" split (K, 2, T) by the group's world triangle planes."""
    t = data.tri.shape[1]
    if point is None:
        out = np.empty((count, t), dtype=bool)
        point_at = planes_at = None
    else:
        out = np.empty((count, 2, t), dtype=bool)
        point = np.ascontiguousarray(point, dtype=np.float64)
        point_at, planes_at = point.ctypes.data, world[4]
    if fn(rows_at, world[3], count, data.corners.shape[1], data.tri_at, t, *bounds.at,
          bounds.limit, point_at, planes_at, out.ctypes.data) < 0:
        raise MemoryError("the culling kernel's corner buffer")
    return out


def drawn(fn, keep: np.ndarray, count: int, at: int, base: int, start: int):
    """``DrawBuffers._culled``'s answer by ``fn`` (:func:`draws`): ``(n, commands, corner
    indices)``. Its return packs the indices written (high 32 bits) and the commands (low)."""
    keep = np.ascontiguousarray(keep)
    sides = keep.shape[1] if keep.ndim == 3 else 1
    t = keep.shape[-1]
    cmd = np.empty((count * sides, 5), dtype=np.uint32)
    idx = np.empty(3 * keep.size, dtype=np.uint32)  # room for every triangle of every side
    packed = fn(keep.ctypes.data, count, sides, t, at, base, start, cmd.ctypes.data,
                idx.ctypes.data)
    n, written = packed & 0xFFFFFFFF, packed >> 32
    return n, cmd[:n].tobytes(), idx[:written].tobytes()


def _functions():
    fns = _state.get("fns", _state)
    if fns is _state:
        with _lock:
            if "fns" not in _state:  # (the reason first: "fns" is read without the lock)
                fns, _state["why"] = _load()
                _state["fns"] = fns
            fns = _state["fns"]
    return fns


def _load():
    if os.environ.get("PLANEFX_CULL_KERNEL", "1") == "0":
        return None, "PLANEFX_CULL_KERNEL=0"
    try:
        path = _built()
        try:
            lib = ctypes.CDLL(str(path))
        except OSError:  # a damaged library in the cache: built again, once
            path.unlink(missing_ok=True)
            path = _built()
            lib = ctypes.CDLL(str(path))
        fns = {name: getattr(lib, name) for name in _SIGNATURES}
    except (OSError, AttributeError, ValueError, subprocess.SubprocessError) as e:
        return None, f"no kernel: {str(e).splitlines()[0] if str(e) else type(e).__name__}"
    for name, fn in fns.items():
        fn.argtypes, fn.restype = _SIGNATURES[name], _I
    _state["path"] = path
    return fns, None


def _built() -> Path:
    """The kernel's library for this source, flags and processor, built when missing."""
    cc = shlex.split(os.environ.get("CC") or "cc")  # a program and its arguments, as make's
    source = SOURCE.read_bytes()
    cpu = _cpu()
    native = cpu is not None and platform.machine() in ("x86_64", "AMD64", "aarch64", "arm64")
    flags = FLAGS + (("-march=native",) if native else ())
    key = hashlib.sha256(source + repr((cc, flags, platform.machine(), cpu)).encode())
    cache = _cache()
    path = cache / f"cull-{key.hexdigest()[:16]}.so"
    if path.exists():
        return path
    cache.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.stem + ".", suffix=".so.part", dir=cache)
    os.close(fd)
    try:
        run = subprocess.run([*cc, *flags, "-o", tmp, str(SOURCE)], capture_output=True,
                             text=True, timeout=BUILD_TIMEOUT)
        if run.returncode != 0 and native:  # a compiler without -march=native
            run = subprocess.run([*cc, *FLAGS, "-o", tmp, str(SOURCE)], capture_output=True,
                                 text=True, timeout=BUILD_TIMEOUT)
        if run.returncode != 0:
            raise OSError(f"{' '.join(cc)} failed: {run.stderr.strip() or run.returncode}")
        os.chmod(tmp, 0o755)  # (mkstemp's 0600: others sharing the cache may load it too)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


def _cache() -> Path:
    """``$XDG_CACHE_HOME/planefx``, or ``~/.cache/planefx`` (a relative ``$XDG_CACHE_HOME`` is
    ignored, as the XDG spec says); OSError when there is no home."""
    xdg = os.environ.get("XDG_CACHE_HOME", "")
    if os.path.isabs(xdg):
        return Path(xdg) / "planefx"
    home = os.path.expanduser("~")
    if not os.path.isabs(home):
        raise OSError("no cache directory: no $XDG_CACHE_HOME and no home")
    return Path(home) / ".cache" / "planefx"


def _cpu() -> str | None:
    """What names this processor for ``-march=native`` (its model and feature flags), or None
    where :data:`CPUINFO` cannot be read (no native build then: the library's name could not
    tell one processor's from another's)."""
    try:
        text = CPUINFO.read_text()
    except OSError:
        return None
    lines = [ln for ln in text.splitlines() if ln.startswith(("model name", "flags", "Features"))]
    return "\n".join(sorted(set(lines)))

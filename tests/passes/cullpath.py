"""The CPU culling's two paths, for tests that compare them: the compiled kernel and numpy."""
from __future__ import annotations

import contextlib

from planefx.passes import cullkernel


@contextlib.contextmanager
def culling_by(path: str):
    """Inside the block the culling goes by ``path``: "kernel" (as it does where it is built)
    or "numpy" (as without a compiler)."""
    if path == "kernel":
        yield
        return
    real = cullkernel._functions
    cullkernel._functions = lambda: None
    try:
        yield
    finally:
        cullkernel._functions = real

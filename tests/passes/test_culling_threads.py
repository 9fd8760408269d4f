"""The culling's window rows are shared by every renderer of the process (one per thread: the
batch's kept renderers, an editor's abandoned render thread that resumes): a thread that asks
for the rows of a new view while another one makes the same window's rows gets them whole,
never the window rows before the window's bias is taken off (with those every ends' sum is
above the limit: each culled group of that view draws no triangle). And the compiled kernel,
which reads kept arrays by address, culls the same in two threads while they are cleared."""
from __future__ import annotations

import math
import sys
import threading
import time

import numpy as np

from planefx.editor import primitives
from planefx.passes import drawplan, math3d, triangles
from planefx.passes.base import View
from planefx.passes.frame import Mesh
from stress import scenes

SIZE = (48, 27)
WINDOW = (0, 0, *SIZE)


def test_rows_of_new_views_in_two_threads_are_the_rows_of_one():
    base = View.of_frame(scenes.frame_of(scenes.showcase_like(size=SIZE)))
    triangles._VIEW_ROWS.clear()
    triangles._WINDOW_ROWS.clear()
    expected = triangles._view_rows(base, WINDOW)[0].copy()
    wrong: list[tuple[int, int]] = []
    deadline = time.monotonic() + 4.0

    def ask(tid: int) -> None:
        n = 0
        while time.monotonic() < deadline and not wrong:
            view = base.derived(eye=base.eye + 0.0)  # a new view: the same numbers
            if tid == 0:  # as _view_rows does when its 64 views are reached
                triangles._WINDOW_ROWS.clear()
            if not np.array_equal(triangles._view_rows(view, WINDOW)[0], expected):
                wrong.append((tid, n))
            n += 1

    try:
        _in_two_threads(ask)
    finally:
        triangles._VIEW_ROWS.clear()
        triangles._WINDOW_ROWS.clear()
    assert not wrong, f"rows without the window's bias: (thread, call) {wrong[:3]}"


def _in_two_threads(run) -> None:
    """``run(0)`` and ``run(1)`` at once, switching threads as often as Python can."""
    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    try:
        threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    finally:
        sys.setswitchinterval(interval)


def test_two_threads_culling_while_the_kept_rows_and_bounds_are_cleared():
    """Two renderers' threads (the editor's, a batch's) cull new views through the kernel
    while the process's kept view rows and window bounds are cleared under them: each answer
    is the one thread's (the addresses the kernel reads stay their arrays', alive)."""
    v, f = primitives.icosphere(2, 1.0)
    p = v[f].reshape(-1, 3)
    sphere = Mesh("test:culling-threads-icosphere", p, p / np.linalg.norm(p, axis=1)[:, None])
    m = np.stack([math3d.model_matrices([(x, 0.0, 0.0)], [(0.0, 0.0, 0.0)],
                                        [(0.5, 0.5, 0.5)])[0] for x in (-1.0, 0.0, 1.0)])
    eye = np.array([0.3, 1.0, 4.0])
    base = View(math3d.look_at(eye, np.zeros(3), [0, 1, 0]),
                math3d.perspective(math.radians(60), 16 / 9, 0.05, 100.0), eye, (48, 27),
                scissor=(5, 3, 30, 20))

    def answer(view, faces):
        free = drawplan.FreePart(m, m, np.zeros((3, drawplan.INSTANCE_FLOATS), np.float32),
                                 None, False)
        cull = triangles.Culling(view, free, faces, None, coverage=True)
        cull.SMALL_PX = 1e30
        return cull.visible(sphere, None, slice(0, 3))

    expected = {faces: answer(base, faces) for faces in ("all", "back_then_front")}
    wrong: list = []
    deadline = time.monotonic() + 3.0

    def run(tid: int) -> None:
        n = 0
        while time.monotonic() < deadline and not wrong:
            faces = ("all", "back_then_front")[n % 2]
            if tid == 0:
                triangles._BOUNDS.clear()
                triangles._VIEW_ROWS.clear()
            if not np.array_equal(answer(base.derived(eye=base.eye + 0.0), faces),
                                  expected[faces]):
                wrong.append((tid, n))
            n += 1

    _in_two_threads(run)
    assert not wrong, wrong[:3]

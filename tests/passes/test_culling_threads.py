"""The culling's window rows are shared by every renderer of the process (one per thread: the
batch's kept renderers, an editor's abandoned render thread that resumes): a thread that asks
for the rows of a new view while another one makes the same window's rows gets them whole,
never the window rows before the window's bias is taken off (with those every ends' sum is
above the limit: each culled group of that view draws no triangle)."""
from __future__ import annotations

import sys
import threading
import time

import numpy as np

from planefx.passes import triangles
from planefx.passes.base import View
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

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    try:
        threads = [threading.Thread(target=ask, args=(i,)) for i in range(2)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    finally:
        sys.setswitchinterval(interval)
        triangles._VIEW_ROWS.clear()
        triangles._WINDOW_ROWS.clear()
    assert not wrong, f"rows without the window's bias: (thread, call) {wrong[:3]}"

"""The plot's labels never overlap; the progress shows a bar only on a terminal."""
from __future__ import annotations

import io

from hypothesis import given
from matplotlib.text import Text
from hypothesis import strategies as st

from planefx.bench import pareto, plot
from planefx.bench.progress import Progress


@given(st.lists(st.tuples(st.floats(0, 500), st.floats(5, 40)), min_size=1, max_size=30))
def test_spread_labels_keep_their_order_and_never_overlap(items):
    targets, heights = [t for t, _ in items], [h for _, h in items]
    placed = plot.spread(targets, heights, 0.0, 2000.0)
    order = sorted(range(len(items)), key=lambda i: (placed[i], targets[i]))
    for a, b in zip(order, order[1:]):
        assert placed[b] - placed[a] >= (heights[a] + heights[b]) / 2 - 1e-6
        assert targets[a] <= targets[b] + 1e-9  # no two labels swap places
    assert min(p - h / 2 for p, h in zip(placed, heights)) >= -1e-6


def test_spread_leaves_free_labels_where_they_are():
    assert plot.spread([10.0, 100.0, 50.0], [10.0, 10.0, 10.0], 0, 200) == [10.0, 100.0, 50.0]
    assert plot.spread([50.0, 50.0], [10.0, 10.0], 0, 200) == [45.0, 55.0]


def _rows(n_clustered=12):
    """A project whose settings crowd one spot (like polygon offsets at one error)."""
    rows = []
    for i in range(n_clustered):
        t = 2.5 + 0.01 * i
        rows.append({"project": "p", "setting": f"offset {i}", "group": "offset",
                     "time_ratio": t, "ratio_lo": t - 0.1, "ratio_hi": t + 0.1,
                     "mae_ss": (0.7 + 0.001 * i) / 255, "image": f"img{i % 5}"})
    rows.append({"project": "p", "setting": "scale 0.25", "group": "resolution",
                 "time_ratio": 1.0, "ratio_lo": 0.9, "ratio_hi": 1.1, "mae_ss": 3 / 255,
                 "image": "small"})
    pareto.mark_front(rows)
    return rows


def test_the_figure_has_one_label_per_point_and_none_overlap():
    rows = _rows()
    summary = {"project": "p", "size": [1280, 720], "truth": [], "baseline_ms": 10.0}
    fig = plot.figure(rows, [summary, dict(summary, project="q")])
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    axes = fig.axes[0]
    labels = [t for t in axes.texts]
    assert len(labels) == len(pareto.points(rows)) == 6
    boxes = [Text.get_window_extent(t, renderer) for t in labels]  # the text, not the leader
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            assert not a.overlaps(b), "labels overlap"
    assert axes.get_yscale() == "log"
    text = " ".join(t.get_text() for t in labels).replace("\n", " ")
    assert "offset 0 2.50 · offset 5 2.55 · offset 10 2.60 (same image)" in text
    assert fig.axes[1].texts[0].get_text() == "no settings with an image"  # project q


def test_progress_off_a_terminal_is_lines_only():
    buf = io.StringIO()
    p = Progress(10, stream=buf)
    p.phase("x")
    p.step(3)
    p.line("bench: p: done")
    p.close()
    assert buf.getvalue() == "bench: p: done\n"


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_progress_on_a_terminal_draws_a_bar():
    buf = _Terminal()
    p = Progress(4, stream=buf)
    p.phase("mirror: timing")
    p.step(2)
    p.line("bench: mirror: done")
    p.close()
    text = buf.getvalue()
    assert "\r" in text and "mirror: timing" in text and "bench: mirror: done" in text

"""The Pareto front with intervals, ties and identical-image points, on synthetic rows."""
from __future__ import annotations

from planefx.bench import output, pareto


def row(name, t, lo, hi, err, image=None, group="g"):
    return {"setting": name, "group": group, "time_ratio": t, "ratio_lo": lo, "ratio_hi": hi,
            "mae_ss": err, "image": image or name, "off_interior": 0.0}


def front(rows):
    pareto.mark_front(rows)
    return {r["setting"]: (r["pareto"], r["tie"]) for r in rows}


def test_clearly_faster_and_as_accurate_takes_the_place():
    rows = [row("fast", 1.0, 0.9, 1.1, 0.5), row("slow", 2.0, 1.8, 2.2, 0.5),
            row("slow worse", 2.0, 1.8, 2.2, 0.6), row("slow better", 2.0, 1.8, 2.2, 0.4)]
    assert front(rows) == {"fast": (True, ""), "slow": (False, ""),
                           "slow worse": (False, ""), "slow better": (True, "")}


def test_overlapping_intervals_are_a_tie_not_a_defeat():
    rows = [row("a", 1.0, 0.9, 1.3, 0.5), row("b", 1.2, 1.05, 1.4, 0.6),
            row("c", 1.25, 1.1, 1.5, 0.4)]
    f = front(rows)
    assert f["a"] == (True, "")
    assert f["b"] == (True, "a")       # a beats it on both medians, within the intervals
    assert f["c"] == (True, "")        # more accurate than both: never beaten
    # intervals that do not overlap: b goes
    rows[0].update(ratio_hi=1.02)
    assert front(rows)["b"] == (False, "")


def test_more_accurate_but_slower_within_the_interval_keeps_both():
    rows = [row("a", 1.0, 0.8, 1.2, 0.5), row("b", 1.1, 0.9, 1.3, 0.2)]
    assert front(rows) == {"a": (True, ""), "b": (True, "")}


def test_identical_images_are_one_point_with_every_name():
    rows = [row("project settings", 3.0, 2.8, 3.2, 0.3, "same", "default"),
            row("offset -1,-1", 2.9, 2.7, 3.1, 0.3, "same", "offset"),
            row("offset -16,-16", 3.1, 2.9, 3.3, 0.3, "same", "offset"),
            row("depth32f", 4.0, 3.8, 4.2, 0.3, "same", "depth"),
            row("scale 0.5", 1.5, 1.4, 1.6, 0.9)]
    groups = pareto.mark_front(rows)
    assert [[m["setting"] for m in g] for g in groups] == [
        ["project settings", "offset -1,-1", "offset -16,-16", "depth32f"], ["scale 0.5"]]
    assert {r["point"] for r in rows[:4]} == {1} and rows[4]["point"] == 2
    assert rows[0]["same_image"] == "offset -1,-1; offset -16,-16; depth32f"
    # the point's time is its fastest member's; the members within the interval share its
    # place, one slower beyond the interval (depth32f) is off the front
    assert [r["pareto"] for r in rows] == [True, True, True, False, True]
    assert "same image as 'offset -1,-1', slower beyond the interval" in rows[3]["notes"]
    assert "offset -16,-16 · depth32f (slower) |" in output.points_table(rows)


def test_ties_name_the_point_by_its_first_setting():
    rows = [row("project settings", 3.0, 2.5, 3.5, 0.3, "same", "default"),
            row("offset -2,-1", 2.8, 2.3, 3.3, 0.3, "same", "offset"),
            row("sort unsorted", 2.9, 2.4, 3.4, 0.31)]
    assert front(rows)["sort unsorted"] == (True, "project settings")


def test_rows_without_an_error_are_never_on_the_front():
    rows = [row("a", 1.0, 0.9, 1.1, None), row("b", 2.0, 1.9, 2.1, 0.5)]
    assert front(rows) == {"a": (False, ""), "b": (True, "")}


def test_the_points_table_puts_the_times_of_one_image_side_by_side():
    rows = [row("project settings", 3.0, 2.8, 3.2, 0.3 / 255, "same", "default"),
            row("offset -1,-1", 2.9, 2.7, 3.1, 0.3 / 255, "same", "offset"),
            row("scale 0.5", 1.5, 1.4, 1.6, 0.9 / 255)]
    pareto.mark_front(rows)
    lines = output.points_table(rows).splitlines()
    assert lines[2].startswith("| 2 | scale 0.5 | 1.50 [1.40, 1.60] | 0.9 |")
    assert lines[3].startswith("| 1 | project settings · offset -1,-1 | "
                               "3.00 [2.80, 3.20] · 2.90 [2.70, 3.10] | 0.3 |")
    assert lines[3].endswith("| yes |")


def test_the_cpu_clock_has_its_own_axes():
    rows = [dict(row("a", 1.0, 0.9, 1.1, 0.5), cpu_ratio=2.0, cpu_lo=1.9, cpu_hi=2.1),
            dict(row("b", 2.0, 1.9, 2.1, 0.5), cpu_ratio=1.0, cpu_lo=0.9, cpu_hi=1.1)]
    pareto.mark_front(rows, pareto.CPU)
    assert [r["pareto"] for r in rows] == [False, True]

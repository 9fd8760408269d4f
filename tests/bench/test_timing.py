"""Rotated-block timing (bench/timing.py) on an injected clock: no sleeping, no GL."""
from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from planefx.bench import timing


class FakeClock:
    """A clock that only the cases advance; ``extra(name, call)`` adds disturbance."""

    def __init__(self):
        self.t = 0.0
        self.calls: list[str] = []

    def __call__(self) -> float:
        return self.t

    def case(self, name: str, ms: float, extra=lambda name, i: 0.0):
        def run():
            self.t += (ms + extra(name, len(self.calls))) / 1e3
            self.calls.append(name)
        return run


def _cases(clock, costs, extra=lambda name, i: 0.0):
    return {n: clock.case(n, ms, extra) for n, ms in costs.items()}


PLAN = timing.Plan(rounds=5, block_ms=10.0, min_frames=2, baseline_every=2, warmup=1)


def test_ratios_of_steady_cases_are_exact():
    clock = FakeClock()
    res = timing.measure(_cases(clock, {"base": 2.0, "a": 6.0, "b": 3.0}), "base", PLAN,
                         clocks={"wall": clock})
    assert res["a"]["wall"].median == pytest.approx(3.0)
    assert (res["a"]["wall"].lo, res["a"]["wall"].hi) == pytest.approx((3.0, 3.0))
    assert res["b"]["wall"].median == pytest.approx(1.5)
    assert res["base"]["wall"].median == 1.0
    assert (res["a"]["wall"].ms, res["a"]["wall"].baseline_ms) == pytest.approx((6.0, 2.0))
    assert len(res["a"]["wall"].per_round) == PLAN.rounds
    assert res["a"].frames == 2 and res["base"].frames == 5  # blocks of >= 10 ms


def test_steady_cases_run_the_planned_rounds_noisy_ones_more():
    clock = FakeClock()
    plan = timing.Plan(rounds=4, max_rounds=9, width=0.05, block_ms=1.0, min_frames=1,
                       baseline_every=4, warmup=1)
    steady = timing.measure(_cases(clock, {"base": 2.0, "a": 4.0}), "base", plan,
                            clocks={"wall": clock})
    assert len(steady["a"]["wall"].per_round) == 4
    calls = {"a": 0}

    def noisy(name, i):  # every other block of "a" twice as slow: the interval stays wide
        if name != "a":
            return 0.0
        calls["a"] += 1
        return 4.0 * (calls["a"] % 2)

    res = timing.measure(_cases(clock, {"base": 2.0, "a": 4.0}, noisy), "base", plan,
                         clocks={"wall": clock})
    assert len(res["a"]["wall"].per_round) == 9
    # narrow enough once a single outlier round is outvoted
    calls["a"] = 0

    def once(name, i):
        if name != "a":
            return 0.0
        calls["a"] += 1
        return 8.0 if calls["a"] == 2 else 0.0  # the first measured round is slow

    res = timing.measure(_cases(clock, {"base": 2.0, "a": 4.0}, once), "base", plan,
                         clocks={"wall": clock})
    assert 4 < len(res["a"]["wall"].per_round) < 9
    assert res["a"]["wall"].median == pytest.approx(2.0)


def test_blocks_rotate_and_the_baseline_runs_between_them():
    names = ["base", "a", "b", "c"]
    assert timing.round_order(names, "base", 0, 2) == ["base", "a", "b", "base", "c", "base"]
    assert timing.round_order(names, "base", 1, 2) == ["base", "b", "c", "base", "a", "base"]
    assert timing.blocks_per_round(4, timing.Plan(baseline_every=2)) == 6


def test_the_fastest_frame_of_a_block_ignores_a_slow_first_frame_and_spikes():
    clock = FakeClock()

    def extra(name, i):  # every block's first frame pays 5 ms; frame 40 a 50 ms spike
        first = i == 0 or clock.calls[-1] != name
        return (5.0 if first else 0.0) + (50.0 if i == 40 else 0.0)

    res = timing.measure(_cases(clock, {"base": 2.0, "a": 4.0}, extra), "base", PLAN,
                         clocks={"wall": clock})
    assert res["a"]["wall"].median == pytest.approx(2.0)


def test_a_disturbed_baseline_block_does_not_move_its_round():
    clock = FakeClock()
    base_calls = []

    def extra(name, i):  # one frame per block; the first baseline block of each round 3x slow
        if name != "base":
            return 0.0
        base_calls.append(i)
        n = len(base_calls) - 1  # 0: warm-up, then three baseline blocks per round
        return 4.0 if n >= 1 and (n - 1) % 3 == 0 else 0.0

    plan = timing.Plan(rounds=5, block_ms=1.0, min_frames=1, baseline_every=1, warmup=1)
    res = timing.measure(_cases(clock, {"base": 2.0, "a": 4.0, "b": 4.0}, extra), "base", plan,
                         clocks={"wall": clock})
    assert res["a"]["wall"].median == pytest.approx(2.0)
    assert res["b"]["wall"].median == pytest.approx(2.0)


def test_every_clock_gets_its_own_ratios():
    wall, cpu = FakeClock(), FakeClock()

    def both(ms_wall, ms_cpu):
        def run():
            wall.t += ms_wall / 1e3
            cpu.t += ms_cpu / 1e3
        return run

    res = timing.measure({"base": both(2, 4), "a": both(4, 12)}, "base", PLAN,
                         clocks={"wall": wall, "cpu": cpu})
    assert res["a"]["wall"].median == pytest.approx(2.0)
    assert res["a"]["cpu"].median == pytest.approx(3.0)


def test_the_estimate_is_what_the_rounds_take():
    clock = FakeClock()
    cases = _cases(clock, {"base": 2.0, "a": 7.0, "b": 30.0})
    warm = timing.warm_up(cases, PLAN, clocks={"wall": clock})
    assert warm == pytest.approx({"base": 2.0, "a": 7.0, "b": 30.0})
    t0 = clock.t
    timing.measure(cases, "base", PLAN, clocks={"wall": clock}, warm=warm)
    assert timing.estimate_seconds(warm, "base", PLAN) == pytest.approx(clock.t - t0)


def test_bad_arguments():
    clock = FakeClock()
    with pytest.raises(ValueError, match="baseline 'x'"):
        timing.measure(_cases(clock, {"a": 1.0}), "x", PLAN, clocks={"wall": clock})
    with pytest.raises(ValueError, match="rounds must be >= 1"):
        timing.measure(_cases(clock, {"a": 1.0}), "a", timing.Plan(rounds=0),
                       clocks={"wall": clock})


@given(st.lists(st.floats(0.1, 10.0), min_size=1, max_size=15))
def test_the_bootstrap_interval_holds_the_median_and_is_reproducible(values):
    import statistics
    lo, hi = timing.bootstrap_interval(values)
    assert min(values) <= lo <= statistics.median(values) <= hi <= max(values)
    assert timing.bootstrap_interval(values) == (lo, hi)

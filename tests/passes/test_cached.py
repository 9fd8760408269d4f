"""passes.cached: computed once per object, kept in its __dict__ (frozen dataclasses too)."""
from __future__ import annotations

from dataclasses import dataclass

from planefx.passes.cached import cached


@dataclass(frozen=True)
class _Point:
    x: float
    calls: list

    @cached
    def double(self) -> float:
        """Twice x."""
        self.calls.append(1)
        return 2 * self.x


def test_computed_once_and_kept_in_the_instance():
    p = _Point(1.5, [])
    assert p.double == 3.0 and p.double == 3.0
    assert p.calls == [1] and p.__dict__["double"] == 3.0
    q = _Point(2.0, [])
    assert q.double == 4.0 and q.calls == [1]  # per object


def test_the_class_sees_the_descriptor_with_its_doc():
    assert isinstance(_Point.double, cached) and _Point.double.__doc__ == "Twice x."

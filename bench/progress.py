"""A plain-text progress bar for the bench."""
from __future__ import annotations

import sys
import time

class Progress:
    """A plain-text progress bar on ``stream`` (stderr), redrawn in place with ``\\r``."""

    def __init__(self, total: int, stream=None, width: int = 30):
        self.total, self.done, self.width = max(total, 1), 0, width
        self.stream = stream if stream is not None else sys.stderr
        self.t0 = time.perf_counter()
        self._last = 0

    def step(self, label: str, n: int = 1) -> None:
        self.done = min(self.done + n, self.total)
        self.show(label)

    def show(self, label: str) -> None:
        filled = int(self.width * self.done / self.total)
        bar = "#" * filled + "." * (self.width - filled)
        line = (f"\rbench [{bar}] {self.done}/{self.total} "
                f"{time.perf_counter() - self.t0:5.0f}s {label}")[:100]
        pad = max(0, self._last - len(line))
        self.stream.write(line + " " * pad)
        self.stream.flush()
        self._last = len(line)

    def close(self) -> None:
        self.stream.write("\n")
        self.stream.flush()

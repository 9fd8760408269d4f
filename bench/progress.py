"""The bench's progress: a tqdm bar on a terminal; on anything else (a log, a pipe) no bar and
no carriage returns, only the lines the run prints (one per project)."""
from __future__ import annotations

import sys


class Progress:
    """A bar of ``total`` units (the bench counts estimated seconds, so the time left is
    right from the start) on ``stream`` (default stderr): :meth:`step` advances it (a terminal
    only), :meth:`line` prints a line above it or, off a terminal, plainly."""

    def __init__(self, total: float, stream=None):
        self.stream = stream if stream is not None else sys.stderr
        isatty = getattr(self.stream, "isatty", None)
        self.bar = None
        if isatty is not None and isatty():
            from tqdm import tqdm
            self.bar = tqdm(total=max(1e-3, total), file=self.stream, unit="s",
                            dynamic_ncols=True, leave=False,
                            bar_format="bench {desc} {bar} {percentage:3.0f}% "
                                       "[{elapsed} elapsed, {remaining} left]")

    def phase(self, text: str) -> None:
        """What the run is doing now (the bar's description)."""
        if self.bar is not None:
            self.bar.set_description_str(text[:40])

    def step(self, n: float = 1.0) -> None:
        if self.bar is not None:
            if self.bar.n + n > self.bar.total:  # more than planned (extra rounds)
                self.bar.total = self.bar.n + n
            self.bar.update(n)

    def reach(self, n: float) -> None:
        """Set the bar to ``n`` units done (after a project: its planned share, whatever the
        steps added up to)."""
        if self.bar is not None:
            self.bar.update(n - self.bar.n)

    def line(self, text: str) -> None:
        if self.bar is not None:
            self.bar.write(text, file=self.stream)
        else:
            self.stream.write(text + "\n")
            self.stream.flush()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None

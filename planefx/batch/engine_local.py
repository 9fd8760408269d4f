"""``--engine local``: a pool of worker processes on this machine, each keeping one renderer
(GL context and compiled programs) for all the projects it is given.

Our own pool rather than ``concurrent.futures``: a ProcessPoolExecutor whose worker dies
breaks as a whole and cannot say which project killed it. Here each worker has its own pipe
and runs one task at a time, so the parent always knows what a worker was rendering: when
its process ends without an answer, or gives none within ``--timeout``, that project is
reported as having crashed the worker (or timed out, the worker killed), a new worker takes
its place, and the batch goes on. Workers are *spawned* (a
fresh interpreter: no GL or thread state inherited from the parent) and ignore SIGINT, so
Ctrl-C reaches the parent, which stops them.
"""
from __future__ import annotations

import logging
import math
import multiprocessing
import signal
import time
import warnings
from collections import deque
from multiprocessing.connection import wait
from pathlib import Path
from typing import Iterable, Iterator

from .worker import Task, drop_renderer, failure, remove_temporaries, render_task, worker_name

__all__ = ["LocalPool", "serve"]

#: seconds a worker told to stop (SIGTERM) has before it is killed
TERM_GRACE_S = 2.0
#: seconds a new worker may take to start (its imports) before --timeout counts
STARTUP_S = 60.0
#: what a worker says when it takes a task (then --timeout counts)
STARTED = "started"


def serve(conn) -> None:
    """A worker process's loop: a Task in, :data:`STARTED` and its result out, until None
    (or the pipe closes)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _exit_on_term)  # unwinds: a half-written temp file goes
    warnings.simplefilter("ignore")  # libraries' warnings: the batch reports what went wrong
    logging.getLogger().addHandler(logging.NullHandler())
    try:
        while True:
            try:
                task = conn.recv()
            except EOFError:
                break
            if task is None:
                break
            conn.send(STARTED)
            conn.send(render_task(task))
    finally:
        drop_renderer()
        conn.close()


def _exit_on_term(signum, frame):
    raise SystemExit(128 + signum)


def how_it_ended(exitcode: int | None) -> str:
    if exitcode is not None and exitcode < 0:
        try:
            return f"killed by {signal.Signals(-exitcode).name}"
        except ValueError:
            return f"killed by signal {-exitcode}"
    return f"exit code {exitcode}"


class _Worker:
    def __init__(self, mp):
        self.conn, child = mp.Pipe()
        self.process = mp.Process(target=serve, args=(child,), daemon=True,
                                  name="planefx-batch-worker")
        self.process.start()
        child.close()

    def answer(self) -> dict | str | None:
        """What it sent (:data:`STARTED`, or a result), or None when it died without a
        word or has nothing to say."""
        try:
            if self.conn.poll():
                return self.conn.recv()
        except (EOFError, OSError):
            pass
        return None

    def stop(self, timeout: float = 5.0) -> None:
        try:
            self.conn.send(None)
        except (OSError, ValueError):
            pass
        self.process.join(timeout)
        if self.process.is_alive():
            self.process.terminate()  # unwinds, unless it holds the GIL: then killed
            self.process.join(TERM_GRACE_S)
        if self.process.is_alive():
            self.process.kill()
            self.process.join()
        self.conn.close()


class LocalPool:
    """Up to ``workers`` spawned worker processes; a context manager that stops them. A
    worker that gives no answer within ``timeout`` seconds of being given a project is
    killed (SIGKILL: a plugin that swallows the watchdog's exception, or holds the GIL,
    cannot stop that), the project reported, and a new worker takes its place."""

    def __init__(self, workers: int, timeout: float | None = None):
        if workers < 1:
            raise ValueError(f"workers must be >= 1, got {workers!r}")
        self.size, self.timeout = workers, timeout
        self._mp = multiprocessing.get_context("spawn")
        self._workers: list[_Worker] = []
        self._busy: dict[_Worker, tuple[Task, float]] = {}  # the task, its deadline

    def in_flight(self) -> list[Task]:
        """The tasks given to a worker whose result has not been yielded."""
        return [t for t, _ in self._busy.values()]

    def results(self, tasks: Iterable[Task]) -> Iterator[tuple[Task, dict]]:
        """``(task, result)`` as each task finishes (:func:`render_task`'s dict, or a
        failure naming the crash or the timeout when its worker died or was killed)."""
        pending = deque(tasks)
        idle: list[_Worker] = []
        busy = self._busy
        while pending or busy:
            while pending and (idle or len(self._workers) < self.size):
                fresh = not idle
                w = idle.pop() if idle else self._start()
                try:
                    w.conn.send(pending[0])
                except OSError as e:  # it died: an idle one is replaced, the task waits
                    self._discard(w)
                    if fresh:
                        task = pending.popleft()
                        yield task, failure(f"{task.project}: no worker process could take "
                                            f"it ({e})")
                    continue
                busy[w] = (pending.popleft(), self._deadline(STARTUP_S))
            first = min(deadline for _, deadline in busy.values())
            left = None if first == math.inf else max(0.0, first - time.monotonic())
            ready = set(wait([w.conn for w in busy] + [w.process.sentinel for w in busy],
                             timeout=left))
            now = time.monotonic()
            for w in list(busy):
                said = w.conn in ready or w.process.sentinel in ready
                if not said and busy[w][1] > now:
                    continue
                result = w.answer() if said else None
                while result == STARTED:  # the time counts from here
                    busy[w] = (busy[w][0], self._deadline())
                    result = w.answer()
                if result is None and said and w.process.is_alive():
                    continue  # it took the task and works on it
                task, _ = busy.pop(w)
                if result is None:
                    late = not said
                    if late:
                        w.process.kill()
                    w.process.join()
                    how = (f"gave no answer within --timeout {self.timeout:g} s (its worker "
                           f"was killed)" if late else
                           f"the worker rendering it crashed "
                           f"({how_it_ended(w.process.exitcode)})")
                    result = failure(f"{task.project}: {how}; not rendered",
                                     worker_name(w.process.pid))
                    self._discard(w)  # the next task starts a new worker in its place
                    remove_temporaries(Path(task.output))
                else:
                    idle.append(w)
                yield task, result

    def _deadline(self, extra: float = 0.0) -> float:
        return math.inf if self.timeout is None else time.monotonic() + self.timeout + extra

    def _start(self) -> _Worker:
        w = _Worker(self._mp)
        self._workers.append(w)
        return w

    def _discard(self, w: _Worker) -> None:
        self._workers.remove(w)
        w.stop(timeout=0)

    def close(self, timeout: float = 5.0) -> None:
        """Stop the workers: each finishes its task (up to ``timeout`` s), then is ended."""
        for w in self._workers:
            w.stop(timeout)
        self._workers.clear()

    def __enter__(self) -> "LocalPool":
        return self

    def __exit__(self, exc_type, *exc) -> None:
        self.close(5.0 if exc_type is None else 0.0)  # interrupted: no waiting

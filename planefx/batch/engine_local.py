"""``--engine local``: a pool of worker processes on this machine, each keeping one renderer
(GL context and compiled programs) for all the projects it is given.

Our own pool rather than ``concurrent.futures``: a ProcessPoolExecutor whose worker dies
breaks as a whole and cannot say which project killed it. Here each worker has its own pipe
and runs one task at a time, so the parent always knows what a worker was rendering: when
its process ends without an answer, that project is reported as having crashed the worker,
a new worker takes the dead one's place, and the batch goes on. Workers are *spawned* (a
fresh interpreter: no GL or thread state inherited from the parent) and ignore SIGINT, so
Ctrl-C reaches the parent, which stops them.
"""
from __future__ import annotations

import multiprocessing
import signal
from collections import deque
from multiprocessing.connection import wait
from typing import Iterable, Iterator

from .worker import Task, drop_renderer, failure, render_task, worker_name

__all__ = ["LocalPool", "serve"]


def serve(conn) -> None:
    """A worker process's loop: a Task in, its result out, until None (or the pipe closes)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _exit_on_term)  # unwinds: a half-written temp file goes
    try:
        while True:
            try:
                task = conn.recv()
            except EOFError:
                break
            if task is None:
                break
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

    def answer(self) -> dict | None:
        """The result it sent, or None when it died without one."""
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
            self.process.terminate()
            self.process.join()
        self.conn.close()


class LocalPool:
    """Up to ``workers`` spawned worker processes; a context manager that stops them."""

    def __init__(self, workers: int):
        if workers < 1:
            raise ValueError(f"workers must be >= 1, got {workers!r}")
        self.size = workers
        self._mp = multiprocessing.get_context("spawn")
        self._workers: list[_Worker] = []

    def results(self, tasks: Iterable[Task]) -> Iterator[tuple[Task, dict]]:
        """``(task, result)`` as each task finishes (:func:`render_task`'s dict, or a
        failure naming the crash when its worker died)."""
        pending = deque(tasks)
        idle: list[_Worker] = []
        busy: dict[_Worker, Task] = {}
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
                busy[w] = pending.popleft()
            ready = set(wait([w.conn for w in busy] + [w.process.sentinel for w in busy]))
            for w in [w for w in busy if w.conn in ready or w.process.sentinel in ready]:
                task, result = busy.pop(w), w.answer()
                if result is None:
                    w.process.join()
                    result = failure(f"{task.project}: the worker rendering it crashed "
                                     f"({how_it_ended(w.process.exitcode)}); not rendered",
                                     worker_name(w.process.pid))
                    self._discard(w)  # the next task starts a new worker in its place
                else:
                    idle.append(w)
                yield task, result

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

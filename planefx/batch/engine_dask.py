"""``--engine dask``: the batch's tasks on a Dask distributed cluster — an existing scheduler
(``--address``), or a local cluster of worker processes started for the run.

Each task is :func:`planefx.batch.worker.render_task`, sent by reference (the workers import
planefx); a worker keeps its renderer between tasks in the worker thread that made it, so a
worker with one thread makes one GL context for all its projects. The client keeps no more
tasks on the cluster than it has worker threads. Workers read the projects and write the
images at the paths the client names: on other machines, those must be on a shared
filesystem. Dask runs the task of a worker that died again on another worker (the result's
``attempts`` counts them, from the scheduler); a task that killed
``distributed.scheduler.allowed-failures`` + 1 workers is reported as having crashed them. A
task without a result within ``--timeout`` has its worker restarted by its nanny. Dask's log messages and warnings are kept off the terminal: the batch reports
failures itself.
"""
from __future__ import annotations

import logging
import math
import time
import uuid
import warnings
from collections import deque
from contextlib import ExitStack
from typing import Iterable, Iterator

from planefx.passes.failures import describe

from .jobs import BadBatchInput
from .worker import Task, failure, render_task

__all__ = ["DaskEngine", "require_dask", "CONNECT_TIMEOUT_S"]

INSTALL_HINT = "pip install 'planefx[dask]'"
CONNECT_TIMEOUT_S = 10


def require_dask() -> None:
    """BadBatchInput (with the install command) when Dask distributed is not installed."""
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise BadBatchInput(f"--engine dask needs Dask distributed: {INSTALL_HINT}") from None


class DaskEngine:
    """A Dask client for one batch: connected to ``address``, or to a local cluster of
    ``workers`` single-threaded worker processes (made here, closed on exit)."""

    def __init__(self, *, workers: int | None = None, address: str | None = None,
                 timeout: float | None = None):
        self.workers, self.address, self.timeout = workers, address, timeout
        self.client = None
        self._stack = ExitStack()
        self._running: dict = {}  # future -> (task, deadline)

    def __enter__(self) -> "DaskEngine":
        from distributed import Client, LocalCluster
        stack = self._stack
        for name in ("distributed", "tornado", "asyncio"):
            log = logging.getLogger(name)
            stack.callback(log.setLevel, log.level)
            log.setLevel(logging.CRITICAL + 1)
        stack.enter_context(warnings.catch_warnings())
        warnings.simplefilter("ignore")
        try:
            if self.address is not None:
                try:
                    self.client = Client(self.address, timeout=CONNECT_TIMEOUT_S)
                except (OSError, ValueError, TypeError) as e:
                    raise BadBatchInput(f"--address {self.address}: cannot connect to a Dask "
                                        f"scheduler ({type(e).__name__}: {e})") from None
            else:
                cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1,
                                       processes=True, dashboard_address=None,
                                       silence_logs=logging.CRITICAL + 1,
                                       env={"PYTHONWARNINGS": "ignore"})
                stack.callback(cluster.close)
                self.client = Client(cluster)
            stack.callback(self.client.close)
        except BaseException:
            stack.close()
            raise
        return self

    def in_flight(self) -> list[Task]:
        """The tasks on the cluster whose result has not been yielded."""
        return [t for t, _ in self._running.values()]

    def results(self, tasks: Iterable[Task]) -> Iterator[tuple[Task, dict]]:
        """``(task, result)`` as each task finishes, in completion order, with ``attempts``
        (1 + the workers that died while it ran on them).

        No more tasks are on the cluster than it has worker threads (counted again as each
        one finishes): none waits in a worker's queue behind a long render, and a worker that
        dies takes only the project it was rendering with it. A task without a result
        ``timeout`` seconds after it was submitted has its worker restarted (by its nanny)
        and is reported.
        """
        from distributed import wait
        run = uuid.uuid4().hex[:12]
        waiting = deque(enumerate(tasks))
        running = self._running
        limit = math.inf if self.timeout is None else self.timeout

        def submit() -> None:
            slots = max(1, sum(self.client.nthreads().values()))
            while waiting and len(running) < slots:
                i, t = waiting.popleft()
                fut = self.client.submit(render_task, t, key=f"planefx-batch-{run}-{i}",
                                         pure=False)
                running[fut] = (t, time.monotonic() + limit)

        try:
            submit()
            while running:
                first = min(deadline for _, deadline in running.values())
                left = None if first == math.inf else max(0.01, first - time.monotonic())
                try:
                    done = wait(list(running), timeout=left, return_when="FIRST_COMPLETED").done
                except TimeoutError:
                    done = set()
                now = time.monotonic()
                for fut in [f for f in running if f in done or running[f][1] <= now]:
                    task, _ = running.pop(fut)
                    yield task, (self._result(fut, task) if fut.done() else
                                 self._timed_out(fut, task))
                submit()
        finally:
            self.client.cancel(list(running))

    def _result(self, fut, task: Task) -> dict:
        from distributed import KilledWorker
        try:
            result = dict(fut.result())
            result["attempts"] = 1 + self._deaths(fut.key)
        except KilledWorker as e:
            tries = e.allowed_failures + 1
            who = ("the Dask worker rendering it" if tries == 1 else
                   f"each of the {tries} Dask workers that tried it")
            result = failure(f"{task.project}: {who} crashed; not rendered",
                             getattr(e.last_worker, "address", None), tries)
        except Exception as e:
            result = failure(f"{task.project}: render failed on a Dask worker: {describe(e)}")
        return result

    def _deaths(self, key: str) -> int:
        """How many workers died while running task ``key`` (the scheduler's count)."""
        def suspicious(dask_scheduler=None):
            ts = dask_scheduler.tasks.get(key)
            return 0 if ts is None else ts.suspicious
        try:
            return int(self.client.run_on_scheduler(suspicious))
        except Exception:  # an old scheduler, a lost connection: not known
            return 0

    def _timed_out(self, fut, task: Task) -> dict:
        """Restart the worker running ``fut`` (the only way to stop a stuck task) and say so."""
        where = [w for w, keys in self.client.processing().items() if fut.key in keys]
        self.client.cancel([fut])
        try:
            self.client.restart_workers(where, timeout=CONNECT_TIMEOUT_S)
            what = f"its Dask worker {', '.join(where)} was restarted"
        except Exception as e:
            what = f"its Dask worker {', '.join(where)} could not be restarted: {describe(e)}"
        return failure(f"{task.project}: gave no answer within --timeout {self.timeout:g} s "
                       f"({what}); not rendered", where[0] if where else None)

    def __exit__(self, *exc) -> None:
        self._stack.close()

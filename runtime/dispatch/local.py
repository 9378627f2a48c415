"""The local backend: jobs in this process (one worker) or in a pool of spawned worker processes."""

from __future__ import annotations

import multiprocessing
import os
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import TypeVar

J = TypeVar("J")
R = TypeVar("R")

PARENT_POLL_S = 1.0


class LocalPool:
    """``workers`` spawned processes on this machine (``workers == 1``: jobs run in this process).

    A worker that dies takes the pool with it (``concurrent.futures`` cannot tell which job it ran):
    every job then in flight is reported lost, and the jobs not yet started go on in a new pool.
    """

    name = "local"

    def __init__(self, workers: int) -> None:
        if workers < 1:
            raise ValueError(f"workers must be at least 1, not {workers}")
        self.workers = workers
        self._in_flight = 0

    @property
    def running(self) -> int:
        """Jobs handed to a worker and not finished yet, at most one per worker."""
        return min(self._in_flight, self.workers)

    def map_unordered(
        self, fn: Callable[[J], R], jobs: Sequence[J], lost: Callable[[J, str], R]
    ) -> Iterator[R]:
        """Run ``fn`` on every job; yield each result (``lost(job, why)`` for a job whose worker died)."""
        if self.workers == 1:
            for job in jobs:
                self._in_flight = 1
                try:
                    yield fn(job)
                finally:
                    self._in_flight = 0
            return
        queue = list(reversed(jobs))
        while queue:
            yield from self._pool_run(fn, queue, lost)

    def _pool_run(self, fn: Callable[[J], R], queue: list[J], lost: Callable[[J, str], R]) -> Iterator[R]:
        """Run jobs from ``queue`` (popped from its end) in one pool until it is empty or the pool breaks."""
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(
            max_workers=self.workers, mp_context=ctx, initializer=watch_parent, initargs=(os.getpid(),)
        ) as pool:
            pending: dict[Future[R], J] = {}
            try:
                while queue or pending:
                    while queue and len(pending) < self.workers * 2:
                        job = queue.pop()
                        pending[pool.submit(fn, job)] = job
                    self._in_flight = len(pending)
                    finished, _ = wait(pending, return_when=FIRST_COMPLETED)
                    for fut in finished:
                        job = pending.pop(fut)
                        try:
                            result = fut.result()
                        except BrokenProcessPool as e:
                            result = lost(job, f"a worker process died: {e}")
                        self._in_flight = len(pending)
                        yield result
                    if any(isinstance(f.exception(), BrokenProcessPool) for f in finished):
                        for job in pending.values():
                            yield lost(job, "a worker process died while this job was in flight")
                        pending.clear()
                        return
            finally:
                for fut in pending:
                    fut.cancel()
                self._in_flight = 0

    def close(self) -> None:
        """Nothing to release: each run's pool is shut down when the run ends."""


def watch_parent(parent_pid: int) -> None:
    """Worker initializer: end this worker within :data:`PARENT_POLL_S` once the process that
    started it is gone. A bench killed on its own (``kill PID``) cannot shut its pool down, and its
    workers would otherwise run on, holding a simulator each."""

    def watch() -> None:
        while os.getppid() == parent_pid:
            time.sleep(PARENT_POLL_S)
        os._exit(1)

    threading.Thread(target=watch, name="watch-parent", daemon=True).start()

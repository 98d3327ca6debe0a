"""The local executor: a pool of spawned worker processes (the default)."""

from __future__ import annotations

import logging
import multiprocessing
import os
import pickle
from collections.abc import Callable, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from typing import TypeVar

from airis.core.executor.base import (
    Executor,
    ItemCounter,
    check_positive_int,
    run_chunk,
    tune_malloc,
)
from airis.core.executor.inprocess import run_in_process
from airis.errors import AirisError

logger = logging.getLogger(__name__)

T = TypeVar("T")
R = TypeVar("R")


class LocalExecutor(Executor):
    """A pool of local worker processes (:class:`concurrent.futures.ProcessPoolExecutor`).

    Workers are started with the ``"spawn"`` multiprocessing context: each one is a fresh
    interpreter that imports what it needs. ``"fork"`` is unsafe here because the
    parent typically already holds threads and locks (BLAS/OpenMP thread pools of numpy,
    Pinocchio/coal, a rich progress-bar thread, Ray) that a forked child inherits in an
    undefined state. Between the two fork-free contexts, ``"spawn"`` was chosen over
    ``"forkserver"`` because it is available and behaves the same on Linux, macOS and
    Windows, and needs no server process whose preloaded modules would be a second,
    hidden source of state. Its cost, each worker importing numpy/Pinocchio (a fraction
    of a second to a few seconds), is paid once per executor because the pool is created
    on the first :meth:`map` and kept until :meth:`close`; this also keeps every
    :func:`worker_cache` warm across sweeps.

    As with any ``"spawn"`` pool, the script that creates the executor must guard its
    entry point with ``if __name__ == "__main__":``, and ``fn`` must be importable by
    the workers (defined at module top level, not a lambda or closure).

    With ``workers == 1`` no pool is started: items run in the calling process (``fn``
    is still checked for picklability so that code behaves the same with more workers).

    Args:
        workers: number of worker processes; defaults to ``os.cpu_count()``.

    Raises:
        AirisError: if ``workers`` is not a positive integer.
    """

    def __init__(self, workers: int | None = None):
        super().__init__()
        if workers is None:
            workers = os.cpu_count() or 1
        self._workers = check_positive_int(workers, "workers")
        self._pool: ProcessPoolExecutor | None = None

    @property
    def workers(self) -> int:
        """Number of worker processes."""
        return self._workers

    def _get_pool(self) -> ProcessPoolExecutor:
        if self._pool is None:
            logger.debug("starting a spawn process pool with %d workers", self._workers)
            self._pool = ProcessPoolExecutor(
                max_workers=self._workers,
                mp_context=multiprocessing.get_context("spawn"),
                initializer=tune_malloc,
            )
        return self._pool

    def _map_chunks(
        self, fn: Callable[[T], R], chunks: list[Sequence[T]], progress: ItemCounter
    ) -> list[list[R]]:
        try:
            pickle.dumps(fn)
        except Exception as err:
            raise AirisError(
                f"cannot send {fn!r} to worker processes: it must be a picklable top-level "
                f"function, not a lambda or closure ({err})"
            ) from err
        if self._workers == 1:
            return run_in_process(fn, chunks, progress)

        pool = self._get_pool()
        futures: dict[Future[list[R]], int] = {}
        out: list[list[R]] = [[] for _ in chunks]
        try:
            for index, chunk in enumerate(chunks):
                futures[pool.submit(run_chunk, fn, chunk)] = index
            for future in as_completed(futures):
                index = futures[future]
                out[index] = future.result()
                progress.advance(len(chunks[index]))
        except BrokenProcessPool:
            # A worker died (segfault, OOM kill): the pool is unusable, start afresh next time.
            logger.debug("process pool broken; it will be restarted on the next map")
            self._discard_pool()
            raise
        except BaseException:
            for future in futures:
                future.cancel()
            raise
        return out

    def _discard_pool(self) -> None:
        pool, self._pool = self._pool, None
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)

    def _shutdown(self) -> None:
        self._discard_pool()

    def __repr__(self) -> str:
        return f"LocalExecutor(workers={self._workers})"

"""The in-process executor: a plain loop in the calling process."""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from typing import TypeVar

from airis.core.executor.base import (
    Executor,
    ItemCounter,
)

logger = logging.getLogger(__name__)

T = TypeVar("T")
R = TypeVar("R")


def run_in_process(
    fn: Callable[[T], R], chunks: list[Sequence[T]], progress: ItemCounter
) -> list[list[R]]:
    out: list[list[R]] = []
    for chunk in chunks:
        results: list[R] = []
        for item in chunk:
            results.append(fn(item))
            progress.advance(1)
        out.append(results)
    return out


class InProcessExecutor(Executor):
    """Runs every item in the calling process, one after the other.

    Useful for debugging (breakpoints, plain tracebacks) and for jobs too small to pay
    for worker start-up. ``fn`` need not be picklable. :func:`worker_cache` stores its
    state in the calling process.
    """

    @property
    def workers(self) -> int:
        """Always 1."""
        return 1

    def _map_chunks(
        self, fn: Callable[[T], R], chunks: list[Sequence[T]], progress: ItemCounter
    ) -> list[list[R]]:
        return run_in_process(fn, chunks, progress)

    def __repr__(self) -> str:
        return "InProcessExecutor()"

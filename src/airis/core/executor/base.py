"""The executor interface shared by every back end, the per-process worker cache and
the chunking helpers (see :mod:`airis.core.executor`)."""

from __future__ import annotations

import logging
import math
import os
import threading
from abc import ABC, abstractmethod
from collections.abc import Callable, Hashable, Iterable, Sequence
from types import TracebackType
from typing import Any, Self, TypeVar

from airis.errors import InputError

logger = logging.getLogger(__name__)

T = TypeVar("T")
R = TypeVar("R")

ProgressCallback = Callable[[int, int], None]
"""``on_progress(done, total)``: ``done`` items of ``total`` have finished."""


CHUNKS_PER_WORKER = 4
"""Automatic chunking aims at this many chunks per worker (load balance vs. overhead)."""


# --------------------------------------------------------------------------------------
# Per-process cache for heavy worker state
# --------------------------------------------------------------------------------------

_WORKER_CACHE: dict[Hashable, Any] = {}
_WORKER_CACHE_LOCK = threading.RLock()


#: glibc malloc thresholds set by :func:`tune_malloc` [bytes].
MALLOC_THRESHOLD = 256 * 1024 * 1024


def tune_malloc() -> bool:
    """Keep freed memory in the process instead of returning it to the OS at once.

    Sweeps allocate and free many mid-sized numpy temporaries (one candidate: a few
    hundred kB each); glibc's default thresholds mmap/munmap and trim them every time,
    which costs ~20 % of a placement evaluation. This raises ``M_TRIM_THRESHOLD`` and
    ``M_MMAP_THRESHOLD`` to :data:`MALLOC_THRESHOLD` via ``mallopt``. It is run in every
    :class:`LocalExecutor` worker; a no-op (returns False) where glibc is not present.
    """
    import ctypes
    import ctypes.util

    name = ctypes.util.find_library("c")
    if not name or not hasattr(os, "uname") or os.uname().sysname != "Linux":
        return False
    try:
        libc = ctypes.CDLL(name)
        m_trim_threshold, m_mmap_threshold = -1, -3  # from glibc's malloc.h
        ok = libc.mallopt(m_trim_threshold, MALLOC_THRESHOLD)
        ok &= libc.mallopt(m_mmap_threshold, MALLOC_THRESHOLD)
    except (OSError, AttributeError):
        return False
    return bool(ok)


def worker_cache(key: Hashable, factory: Callable[[], T]) -> T:
    """Return the per-process value stored under ``key``, building it on first use.

    Call this inside the function given to :meth:`Executor.map` so that each worker
    process builds its heavy state (a Pinocchio model, a collision world, ...) once and
    reuses it for every later item, chunk and sweep that runs in that process. The cache
    is a plain module-level dictionary: each worker process has its own, and
    :class:`InProcessExecutor` uses the caller's.

    ``key`` must identify the state completely, because two calls with equal keys get the
    same object even if their factories differ. A good key is a frozen spec dataclass or
    a hash of one, e.g. ``("robot-model", spec)`` or ``("robot-model", spec_digest)``; a
    bare name such as ``"model"`` is a bug waiting to happen once two robots are swept.
    The cached object is shared by all later users in the process: treat it as read-only
    or reset any mutable scratch data before use.

    Args:
        key: a hashable identity of the state.
        factory: builds the state; called at most once per key and process (unless
            :func:`clear_worker_cache` is called). If it raises, nothing is stored.

    Returns:
        The cached (or freshly built) value.
    """
    with _WORKER_CACHE_LOCK:
        try:
            return _WORKER_CACHE[key]
        except KeyError:
            pass
        value = factory()
        _WORKER_CACHE[key] = value
        logger.debug("worker_cache: built %r in process %d", key, os.getpid())
        return value


def clear_worker_cache() -> None:
    """Forget every value stored by :func:`worker_cache` in this process."""
    with _WORKER_CACHE_LOCK:
        _WORKER_CACHE.clear()


# --------------------------------------------------------------------------------------
# Helpers
# --------------------------------------------------------------------------------------


def run_chunk(fn: Callable[[T], R], chunk: Sequence[T]) -> list[R]:
    """Apply ``fn`` to every item of one chunk (runs in the worker)."""
    return [fn(item) for item in chunk]


def check_positive_int(value: object, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise InputError(f"{name} must be a positive integer, got {value!r}")
    return value


def auto_chunksize(total: int, workers: int) -> int:
    """About :data:`CHUNKS_PER_WORKER` chunks per worker, at least one item each."""
    return max(1, math.ceil(total / (CHUNKS_PER_WORKER * max(1, workers))))


def split_chunks(items: Sequence[T], size: int) -> list[Sequence[T]]:
    return [items[start : start + size] for start in range(0, len(items), size)]


class ItemCounter:
    """Counts finished items and forwards them to the user's callback."""

    def __init__(self, total: int, callback: ProgressCallback | None):
        self.total = total
        self.done = 0
        self._callback = callback

    def advance(self, count: int) -> None:
        self.done += count
        if self._callback is not None:
            self._callback(self.done, self.total)


# --------------------------------------------------------------------------------------


class Executor(ABC):
    """Applies a function to many independent items, possibly in parallel.

    Executors are context managers; :meth:`close` releases the workers. An executor is
    meant to be used from one thread at a time.
    """

    def __init__(self) -> None:
        self._closed = False

    @property
    @abstractmethod
    def workers(self) -> int:
        """How many items can be processed at the same time."""

    def map(
        self,
        fn: Callable[[T], R],
        items: Iterable[T],
        *,
        chunksize: int | None = None,
        on_progress: ProgressCallback | None = None,
    ) -> list[R]:
        """Apply ``fn`` to every item and return the results in input order.

        Args:
            fn: a picklable callable, i.e. a function defined at module top level (or a
                ``functools.partial`` of one) in a module the workers can import. It
                should be deterministic per item; build heavy per-worker state with
                :func:`worker_cache`.
            items: the inputs; consumed into a list up front. Each item must be picklable.
            chunksize: items per task. ``None`` picks about :data:`CHUNKS_PER_WORKER`
                chunks per worker (at least one item per chunk).
            on_progress: called in the calling process as ``on_progress(done, total)``
                whenever results arrive (per item in process, per chunk otherwise);
                the last call has ``done == total``. Not called for an empty input.

        Returns:
            ``[fn(item) for item in items]``.

        Raises:
            AirisError: for a bad ``chunksize`` or an unpicklable ``fn``.
            Exception: whatever ``fn`` raised for the first failing chunk, with its
                original type; the remaining chunks are cancelled where possible.
            RuntimeError: if the executor is closed.
        """
        if self._closed:
            raise RuntimeError(f"{type(self).__name__} is closed")
        if chunksize is not None:
            check_positive_int(chunksize, "chunksize")
        item_list = list(items)
        total = len(item_list)
        if total == 0:
            return []
        size = chunksize if chunksize is not None else auto_chunksize(total, self.workers)
        chunks = split_chunks(item_list, size)
        logger.debug(
            "%s: %d items in %d chunks of <= %d", type(self).__name__, total, len(chunks), size
        )
        progress = ItemCounter(total, on_progress)
        per_chunk = self._map_chunks(fn, chunks, progress)
        return [result for chunk_results in per_chunk for result in chunk_results]

    @abstractmethod
    def _map_chunks(
        self, fn: Callable[[T], R], chunks: list[Sequence[T]], progress: ItemCounter
    ) -> list[list[R]]:
        """Run every chunk; return the per-chunk results in chunk order."""

    def close(self) -> None:
        """Release the workers. Idempotent; the executor cannot be used afterwards."""
        if self._closed:
            return
        self._closed = True
        self._shutdown()

    def _shutdown(self) -> None:  # noqa: B027 - optional hook, nothing to do by default
        """Back-end specific clean-up, called once by :meth:`close`."""

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

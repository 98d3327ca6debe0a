"""Executors for embarrassingly parallel sweeps.

A sweep applies one function to many independent items, for example scoring thousands
of candidate robot base positions at 1-10 ms each. Three interchangeable back ends
share the :class:`Executor` interface:

* :class:`InProcessExecutor`: a plain loop in the calling process (debugging, tiny jobs).
* :class:`LocalExecutor`: a pool of local worker processes (the default).
* :class:`RayExecutor`: tasks on a local or remote Ray cluster (``pip install 'airis[ray]'``).

Items travel to the workers in chunks so that the per-task overhead (pickling, IPC,
scheduling) is paid once per chunk rather than once per item. Workers that need heavy
state (a Pinocchio model, a collision world) build it once per process through
:func:`worker_cache`; the pools are kept alive across :meth:`Executor.map` calls so that
the cache is reused by later sweeps of the same executor.

Example:
    >>> with make_executor("inprocess") as ex:
    ...     ex.map(abs, [-2, -1, 0, 1])
    [2, 1, 0, 1]
"""

from __future__ import annotations

import logging
from typing import Literal, get_args

from airis.core.executor.base import (
    CHUNKS_PER_WORKER,
    MALLOC_THRESHOLD,
    Executor,
    ProgressCallback,
    clear_worker_cache,
    tune_malloc,
    worker_cache,
)
from airis.core.executor.inprocess import InProcessExecutor
from airis.core.executor.local import LocalExecutor
from airis.core.executor.ray import RAY_INSTALL_HINT, RayExecutor
from airis.errors import InputError

logger = logging.getLogger(__name__)

ExecutorKind = Literal["inprocess", "local", "ray"]
EXECUTOR_KINDS: tuple[str, ...] = get_args(ExecutorKind)


def make_executor(
    kind: ExecutorKind = "local",
    *,
    workers: int | None = None,
    address: str | None = None,
) -> Executor:
    """Create an executor by name (for CLI options and configuration files).

    Args:
        kind: ``"inprocess"``, ``"local"`` (default) or ``"ray"``.
        workers: worker processes for ``"local"``; CPUs of a locally started Ray
            instance for ``"ray"``; ignored (with a log message) for ``"inprocess"``.
        address: the Ray cluster, see :class:`RayExecutor`; only valid for ``"ray"``.

    Returns:
        A new executor; close it (or use it as a context manager) when done.

    Raises:
        AirisError: for an unknown ``kind`` (the message lists the valid ones) or an
            option that the chosen kind does not take.
    """
    if kind not in EXECUTOR_KINDS:
        choices = ", ".join(repr(k) for k in EXECUTOR_KINDS)
        raise InputError(f"unknown executor {kind!r}: choose one of {choices}")
    if address is not None and kind != "ray":
        raise InputError(f"address is only used by the 'ray' executor, not {kind!r}")
    if kind == "inprocess":
        if workers not in (None, 1):
            logger.info("the inprocess executor runs one item at a time; workers ignored")
        return InProcessExecutor()
    if kind == "local":
        return LocalExecutor(workers)
    if workers is not None and address not in (None, "local"):
        raise InputError(
            "workers only sizes a locally started ray instance; a ray cluster at "
            f"{address!r} brings its own CPUs"
        )
    return RayExecutor(address=address, num_cpus=workers)


__all__ = [
    "CHUNKS_PER_WORKER",
    "EXECUTOR_KINDS",
    "MALLOC_THRESHOLD",
    "RAY_INSTALL_HINT",
    "Executor",
    "ExecutorKind",
    "InProcessExecutor",
    "LocalExecutor",
    "ProgressCallback",
    "RayExecutor",
    "clear_worker_cache",
    "make_executor",
    "tune_malloc",
    "worker_cache",
]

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
import math
import multiprocessing
import os
import pickle
import socket
import threading
from abc import ABC, abstractmethod
from collections.abc import Callable, Hashable, Iterable, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from types import TracebackType
from typing import Any, Literal, Self, TypeVar, get_args

from airis.errors import AirisError, InputError

logger = logging.getLogger(__name__)

T = TypeVar("T")
R = TypeVar("R")

ProgressCallback = Callable[[int, int], None]
"""``on_progress(done, total)``: ``done`` items of ``total`` have finished."""

ExecutorKind = Literal["inprocess", "local", "ray"]
EXECUTOR_KINDS: tuple[str, ...] = get_args(ExecutorKind)

CHUNKS_PER_WORKER = 4
"""Automatic chunking aims at this many chunks per worker (load balance vs. overhead)."""

RAY_INSTALL_HINT = "pip install 'airis[ray]'"
_RAY_CLIENT_DEFAULT_PORT = 10001
_LOOPBACK_HOSTS = frozenset({"localhost", "127.0.0.1", "::1"})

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


def _run_chunk(fn: Callable[[T], R], chunk: Sequence[T]) -> list[R]:
    """Apply ``fn`` to every item of one chunk (runs in the worker)."""
    return [fn(item) for item in chunk]


def _check_positive_int(value: object, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise InputError(f"{name} must be a positive integer, got {value!r}")
    return value


def _auto_chunksize(total: int, workers: int) -> int:
    """About :data:`CHUNKS_PER_WORKER` chunks per worker, at least one item each."""
    return max(1, math.ceil(total / (CHUNKS_PER_WORKER * max(1, workers))))


def _split_chunks(items: Sequence[T], size: int) -> list[Sequence[T]]:
    return [items[start : start + size] for start in range(0, len(items), size)]


class _Progress:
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
# Executors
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
            _check_positive_int(chunksize, "chunksize")
        item_list = list(items)
        total = len(item_list)
        if total == 0:
            return []
        size = chunksize if chunksize is not None else _auto_chunksize(total, self.workers)
        chunks = _split_chunks(item_list, size)
        logger.debug(
            "%s: %d items in %d chunks of <= %d", type(self).__name__, total, len(chunks), size
        )
        progress = _Progress(total, on_progress)
        per_chunk = self._map_chunks(fn, chunks, progress)
        return [result for chunk_results in per_chunk for result in chunk_results]

    @abstractmethod
    def _map_chunks(
        self, fn: Callable[[T], R], chunks: list[Sequence[T]], progress: _Progress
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


def _run_in_process(
    fn: Callable[[T], R], chunks: list[Sequence[T]], progress: _Progress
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
        self, fn: Callable[[T], R], chunks: list[Sequence[T]], progress: _Progress
    ) -> list[list[R]]:
        return _run_in_process(fn, chunks, progress)

    def __repr__(self) -> str:
        return "InProcessExecutor()"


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
        self._workers = _check_positive_int(workers, "workers")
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
        self, fn: Callable[[T], R], chunks: list[Sequence[T]], progress: _Progress
    ) -> list[list[R]]:
        try:
            pickle.dumps(fn)
        except Exception as err:
            raise AirisError(
                f"cannot send {fn!r} to worker processes: it must be a picklable top-level "
                f"function, not a lambda or closure ({err})"
            ) from err
        if self._workers == 1:
            return _run_in_process(fn, chunks, progress)

        pool = self._get_pool()
        futures: dict[Future[list[R]], int] = {}
        out: list[list[R]] = [[] for _ in chunks]
        try:
            for index, chunk in enumerate(chunks):
                futures[pool.submit(_run_chunk, fn, chunk)] = index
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


def _import_ray() -> Any:
    try:
        import ray
    except ImportError as err:
        raise AirisError(f"ray is not installed: {RAY_INSTALL_HINT}") from err
    return ray


_RAY_AUTH_LOGGER = "ray._private.authentication.authentication_token_setup"


def _drop_token_auth_notice(record: logging.LogRecord) -> bool:
    """Logging filter: drop Ray's "token authentication is enabled" notice only."""
    return not record.getMessage().startswith("Token authentication is enabled")


def _parse_host_port(address: str) -> tuple[str, int | None]:
    """Split ``host:port``, ``[v6]:port``, ``host`` into host and port (or ``None``)."""
    if address.startswith("["):
        host, sep, rest = address[1:].partition("]")
        if not sep or (rest and not rest.startswith(":")):
            raise InputError(f"invalid ray address {address!r}: expected [host]:port")
        port_text = rest[1:] or None
    elif address.count(":") == 1:
        host, port_text = address.split(":")
    else:
        host, port_text = address, None
    if not host:
        raise InputError(f"invalid ray address {address!r}: missing host")
    if port_text is None:
        return host, None
    if not port_text.isdigit() or not 0 < int(port_text) < 65536:
        raise InputError(f"invalid ray address {address!r}: bad port {port_text!r}")
    return host, int(port_text)


class RayExecutor(Executor):
    """Runs chunks as Ray tasks on a local or remote Ray cluster.

    ``ray`` is imported when the executor is created. If Ray is already initialised in
    this process (e.g. by the caller), that connection is used as is and left open on
    :meth:`close`; otherwise this executor initialises Ray and shuts it down on
    :meth:`close`.

    * ``address=None`` (or ``"local"``) starts a private local Ray instance
      (``num_cpus`` CPUs, no dashboard, worker output not forwarded, usage statistics
      off, token authentication on without Ray's warning about it).
    * ``address="auto"`` connects to the running cluster found via ``RAY_ADDRESS`` or
      the latest local ``ray start``.
    * ``address="host:port"`` (GCS address) or ``"ray://host:port"`` (Ray Client,
      requires ``ray[client]``) connects to that cluster. The address is first probed
      with a TCP connection bounded by ``connect_timeout_s`` so that an unreachable
      cluster fails fast instead of Ray retrying for minutes. A port that accepts TCP
      but is not a Ray cluster may still make Ray block.

    Cluster nodes must be able to import ``airis`` and the module that defines ``fn``
    (functions are sent by reference); workers started on this machine for a local
    instance see the driver's current directory on ``sys.path``. Ray worker processes
    are reused between tasks, so :func:`worker_cache` state survives across chunks and
    sweeps. Exceptions raised by ``fn`` are re-raised in the caller with their original
    type (unwrapped from ``RayTaskError``, which is kept as ``__cause__``).

    Args:
        address: the cluster to use, see above.
        num_cpus: CPUs of the local instance (default: all). Only with ``address=None``.
        connect_timeout_s: bound of the TCP probe of an explicit ``host:port`` address.

    Raises:
        AirisError: if ray is not installed, the arguments are inconsistent, or the
            cluster cannot be started or reached.
    """

    def __init__(
        self,
        address: str | None = None,
        num_cpus: int | None = None,
        *,
        connect_timeout_s: float = 10.0,
    ):
        super().__init__()
        if address == "local":
            address = None
        if num_cpus is not None:
            _check_positive_int(num_cpus, "num_cpus")
            if address is not None:
                raise AirisError(
                    "num_cpus can only be set for a local ray instance (address=None), "
                    f"not when connecting to {address!r}"
                )
        if not connect_timeout_s > 0:
            raise AirisError(f"connect_timeout_s must be positive, got {connect_timeout_s!r}")
        ray = _import_ray()
        self._ray = ray
        self._address = address
        self._num_cpus = num_cpus
        self._owns_ray = False
        if ray.is_initialized():
            logger.debug("ray is already initialised; reusing it (address/num_cpus ignored)")
        elif address is None:
            self._start_local(num_cpus)
        else:
            self._connect(address, connect_timeout_s)
        self._remote_chunk = ray.remote(num_cpus=1)(_run_chunk)

    def _start_local(self, num_cpus: int | None) -> None:
        # Quiet and offline: no usage-statistics upload, no dashboard, no worker output.
        os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
        logger.debug("starting a local ray instance (num_cpus=%s)", num_cpus)
        # Ray enables token authentication for a new local instance and warns that it
        # did; that is the secure default we want, so only its notice is dropped.
        # (Setting RAY_AUTH_MODE ourselves does not work once ray has read its config.)
        auth_logger = logging.getLogger(_RAY_AUTH_LOGGER)
        auth_logger.addFilter(_drop_token_auth_notice)
        try:
            self._ray.init(
                address="local",
                num_cpus=num_cpus,
                include_dashboard=False,
                log_to_driver=False,
                logging_level=logging.WARNING,
            )
        except (ConnectionError, RuntimeError, ValueError, OSError) as err:
            raise AirisError(f"cannot start a local ray instance: {err}") from err
        finally:
            auth_logger.removeFilter(_drop_token_auth_notice)
        self._owns_ray = True

    def _connect(self, address: str, timeout_s: float) -> None:
        os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
        self._probe(address, timeout_s)
        logger.debug("connecting to the ray cluster at %s", address)
        try:
            self._ray.init(address=address, log_to_driver=False, logging_level=logging.WARNING)
        except (ConnectionError, RuntimeError, ValueError, OSError) as err:
            raise AirisError(f"cannot connect to the ray cluster at {address!r}: {err}") from err
        self._owns_ray = True

    def _probe(self, address: str, timeout_s: float) -> None:
        """Fail fast if an explicit ``host:port`` or ``ray://host:port`` is unreachable."""
        if address == "auto":
            return
        if address.startswith("ray://"):
            host, port = _parse_host_port(address.removeprefix("ray://").rstrip("/"))
            port = _RAY_CLIENT_DEFAULT_PORT if port is None else port
        elif "://" in address:
            return  # another protocol: leave it to ray
        else:
            host, port = _parse_host_port(address)
            if port is None:
                return  # ray reports the missing port itself
        hosts = [host]
        if host in _LOOPBACK_HOSTS:
            # ray replaces loopback by the node address, where the GCS actually listens.
            try:
                hosts.append(self._ray.util.get_node_ip_address())
            except Exception:  # best effort only
                pass
        errors = []
        for candidate in hosts:
            try:
                with socket.create_connection((candidate, port), timeout=timeout_s):
                    return
            except OSError as err:
                errors.append(f"{candidate}:{port}: {err}")
        raise AirisError(f"cannot reach the ray cluster at {address!r} ({'; '.join(errors)})")

    @property
    def workers(self) -> int:
        """The cluster's CPU count (at the time of the call)."""
        if self._owns_ray and self._num_cpus is not None:
            return self._num_cpus
        try:
            return max(1, int(self._ray.cluster_resources().get("CPU", 1)))
        except Exception:  # cluster not reachable right now: fall back to one
            return 1

    def _map_chunks(
        self, fn: Callable[[T], R], chunks: list[Sequence[T]], progress: _Progress
    ) -> list[list[R]]:
        ray = self._ray
        if not ray.is_initialized():
            raise RuntimeError("ray was shut down outside of this RayExecutor")
        fn_ref = ray.put(fn)
        index_of = {self._remote_chunk.remote(fn_ref, chunk): i for i, chunk in enumerate(chunks)}
        pending = list(index_of)
        out: list[list[R]] = [[] for _ in chunks]
        try:
            while pending:
                ready, pending = ray.wait(pending, num_returns=1)
                for ref in ready:
                    index = index_of[ref]
                    out[index] = ray.get(ref)
                    progress.advance(len(chunks[index]))
        except ray.exceptions.RayTaskError as err:
            self._cancel(pending)
            cause = getattr(err, "cause", None)
            if isinstance(cause, BaseException):
                raise cause from err
            raise
        except BaseException:
            self._cancel(pending)
            raise
        return out

    def _cancel(self, refs: list[Any]) -> None:
        for ref in refs:
            try:
                self._ray.cancel(ref)
            except Exception:  # already finished or cluster gone: nothing to cancel
                pass

    def _shutdown(self) -> None:
        if self._owns_ray and self._ray.is_initialized():
            logger.debug("shutting down the ray instance started by this executor")
            self._ray.shutdown()
        self._owns_ray = False

    def __repr__(self) -> str:
        return f"RayExecutor(address={self._address!r}, num_cpus={self._num_cpus!r})"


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
    "Executor",
    "ExecutorKind",
    "InProcessExecutor",
    "LocalExecutor",
    "ProgressCallback",
    "RayExecutor",
    "clear_worker_cache",
    "make_executor",
    "worker_cache",
]

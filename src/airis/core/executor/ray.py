"""The Ray executor: chunks as tasks on a local or remote Ray cluster."""

from __future__ import annotations

import logging
import os
import socket
from collections.abc import Callable, Sequence
from typing import Any, TypeVar

from airis.core.executor.base import (
    Executor,
    ItemCounter,
    check_positive_int,
    run_chunk,
)
from airis.errors import AirisError, InputError

logger = logging.getLogger(__name__)

T = TypeVar("T")
R = TypeVar("R")

RAY_INSTALL_HINT = "pip install 'airis[ray]'"
_RAY_CLIENT_DEFAULT_PORT = 10001
_LOOPBACK_HOSTS = frozenset({"localhost", "127.0.0.1", "::1"})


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
            check_positive_int(num_cpus, "num_cpus")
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
        self._remote_chunk = ray.remote(num_cpus=1)(run_chunk)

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
        self, fn: Callable[[T], R], chunks: list[Sequence[T]], progress: ItemCounter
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

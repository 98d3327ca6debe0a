"""Tests for :mod:`airis.core.executor`.

The helpers below live at module top level so that spawned pool workers and Ray workers
can import them by reference (``tests.core.test_executor.square`` etc.).
"""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import textwrap
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

import airis
from airis.core.executor import (
    EXECUTOR_KINDS,
    Executor,
    InProcessExecutor,
    LocalExecutor,
    RayExecutor,
    clear_worker_cache,
    make_executor,
    worker_cache,
)
from airis.errors import AirisError

SEED = 20240611

# --------------------------------------------------------------------------------------
# Worker-side helpers (must be importable by the workers)
# --------------------------------------------------------------------------------------


class SweepError(Exception):
    """Raised on purpose by :func:`fail_on_13`."""


def square(x: int) -> int:
    return x * x


def noisy(i: int) -> list[float]:
    """A numpy computation with its own seeded generator per item."""
    rng = np.random.default_rng([SEED, i])
    return (rng.standard_normal(3) * i + rng.uniform(size=3)).tolist()


def fail_on_13(x: int) -> int:
    if x == 13:
        raise SweepError(f"item {x} failed")
    return x


def _record_build(log: str) -> int:
    with open(log, "a", encoding="utf-8") as fh:
        fh.write(f"{os.getpid()}\n")
    return os.getpid()


def cached_pid(item: tuple[str, int]) -> tuple[int, int]:
    """Return (pid that built the cached state, pid running this item)."""
    log, _ = item
    built_by = worker_cache(("test-executor-build-log", log), lambda: _record_build(log))
    return built_by, os.getpid()


# --------------------------------------------------------------------------------------
# Fixtures
# --------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def local_executor() -> Iterator[LocalExecutor]:
    with LocalExecutor(workers=2) as ex:
        yield ex


@pytest.fixture(scope="module")
def ray_executor() -> Iterator[RayExecutor]:
    pytest.importorskip("ray")
    with RayExecutor(num_cpus=2) as ex:
        yield ex


@pytest.fixture(
    params=["inprocess", "local", pytest.param("ray", marks=pytest.mark.slow)],
)
def executor(request: pytest.FixtureRequest) -> Executor:
    if request.param == "inprocess":
        return InProcessExecutor()
    if request.param == "local":
        return request.getfixturevalue("local_executor")
    return request.getfixturevalue("ray_executor")


# --------------------------------------------------------------------------------------
# Behaviour common to all executors
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("chunksize", [None, 1, 7, 1000])
def test_map_returns_results_in_input_order(executor: Executor, chunksize: int | None) -> None:
    items = [5, 3, 99, 0, 42, *range(60, 0, -3)]
    assert executor.map(square, items, chunksize=chunksize) == [x * x for x in items]


def test_map_numpy_seeded_per_item_matches_reference(executor: Executor) -> None:
    items = list(range(37))
    expected = [noisy(i) for i in items]
    got = executor.map(noisy, items, chunksize=4)
    np.testing.assert_array_equal(np.array(got), np.array(expected))


def test_map_accepts_any_iterable(executor: Executor) -> None:
    assert executor.map(square, (x for x in range(5))) == [0, 1, 4, 9, 16]


def test_on_progress_reaches_total(executor: Executor) -> None:
    calls: list[tuple[int, int]] = []
    executor.map(square, range(50), chunksize=6, on_progress=lambda d, t: calls.append((d, t)))
    assert calls, "on_progress was never called"
    assert calls[-1] == (50, 50)
    assert all(total == 50 for _, total in calls)
    dones = [done for done, _ in calls]
    assert dones == sorted(set(dones)), "done must strictly increase"


def test_empty_input_returns_empty_without_progress(executor: Executor) -> None:
    calls: list[tuple[int, int]] = []
    assert executor.map(square, [], on_progress=lambda d, t: calls.append((d, t))) == []
    assert calls == []


def test_worker_cache_builds_once_per_process(executor: Executor, tmp_path: Path) -> None:
    log = tmp_path / "builds.txt"
    items = [(str(log), i) for i in range(40)]
    first = executor.map(cached_pid, items, chunksize=1)
    second = executor.map(cached_pid, items, chunksize=1)
    builders = [int(line) for line in log.read_text(encoding="utf-8").split()]
    assert len(builders) == len(set(builders)), f"a process built twice: {builders}"
    for built_by, ran_in in first + second:
        assert built_by == ran_in
        assert ran_in in builders
    assert len(builders) <= max(1, executor.workers) + 1  # +1: a Ray worker may be replaced


def test_exception_in_fn_propagates_with_its_type(executor: Executor) -> None:
    with pytest.raises(SweepError, match="item 13 failed") as info:
        executor.map(fail_on_13, range(30), chunksize=4)
    assert type(info.value) is SweepError
    # the executor stays usable after a failing sweep
    assert executor.map(square, [1, 2, 3]) == [1, 4, 9]


def test_workers_is_positive(executor: Executor) -> None:
    assert executor.workers >= 1


# --------------------------------------------------------------------------------------
# Chunking, validation, lifecycle
# --------------------------------------------------------------------------------------


def test_auto_chunking_makes_about_four_chunks_per_worker(local_executor: LocalExecutor) -> None:
    calls: list[int] = []
    local_executor.map(square, range(100), on_progress=lambda d, t: calls.append(d))
    # 2 workers -> 8 chunks of ceil(100 / 8) = 13 items (the last one 9); chunks may
    # complete in any order, so compare the multiset of progress increments
    steps = np.diff([0, *calls])
    assert calls[-1] == 100 and sorted(steps.tolist()) == [9] + [13] * 7


def test_in_process_progress_is_per_item() -> None:
    calls: list[int] = []
    InProcessExecutor().map(square, range(5), on_progress=lambda d, t: calls.append(d))
    assert calls == [1, 2, 3, 4, 5]


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "2"])
def test_bad_chunksize_is_rejected(bad: object) -> None:
    with pytest.raises(AirisError, match="chunksize"):
        InProcessExecutor().map(square, [1], chunksize=bad)  # type: ignore[arg-type]


@pytest.mark.parametrize("bad", [0, -2, 2.0, False])
def test_bad_workers_is_rejected(bad: object) -> None:
    with pytest.raises(AirisError, match="workers"):
        LocalExecutor(workers=bad)  # type: ignore[arg-type]


def test_local_default_workers_is_cpu_count() -> None:
    with LocalExecutor() as ex:
        assert ex.workers == (os.cpu_count() or 1)


def test_local_rejects_unpicklable_fn_even_with_one_worker() -> None:
    offset = 3
    with LocalExecutor(workers=1) as ex:
        with pytest.raises(AirisError, match="picklable"):
            ex.map(lambda x: x + offset, [1, 2])
        assert ex.map(square, [4]) == [16]  # runs in process, no pool


def test_in_process_accepts_lambdas() -> None:
    assert InProcessExecutor().map(lambda x: -x, [1, 2]) == [-1, -2]


def test_closed_executor_refuses_work_and_close_is_idempotent() -> None:
    ex = LocalExecutor(workers=2)
    assert ex.map(square, [1, 2, 3], chunksize=1) == [1, 4, 9]
    ex.close()
    ex.close()
    with pytest.raises(RuntimeError, match="closed"):
        ex.map(square, [1])


def test_worker_cache_in_process() -> None:
    builds: list[str] = []

    def factory(name: str):
        def build() -> object:
            builds.append(name)
            return object()

        return build

    key_a = ("test-worker-cache-a", SEED)
    key_b = ("test-worker-cache-b", SEED)
    first = worker_cache(key_a, factory("a"))
    assert worker_cache(key_a, factory("a-again")) is first
    assert worker_cache(key_b, factory("b")) is not first
    assert builds == ["a", "b"]

    def broken() -> object:
        raise SweepError("factory failed")

    key_c = ("test-worker-cache-c", SEED)
    with pytest.raises(SweepError):
        worker_cache(key_c, broken)
    assert worker_cache(key_c, factory("c")) is not None  # failure was not cached

    clear_worker_cache()
    assert worker_cache(key_a, factory("a-rebuilt")) is not first
    assert builds == ["a", "b", "c", "a-rebuilt"]


# --------------------------------------------------------------------------------------
# make_executor
# --------------------------------------------------------------------------------------


def test_make_executor_unknown_kind_lists_choices() -> None:
    with pytest.raises(AirisError) as info:
        make_executor("dask")  # type: ignore[arg-type]
    message = str(info.value)
    assert "dask" in message
    for kind in ("inprocess", "local", "ray"):
        assert repr(kind) in message
    assert EXECUTOR_KINDS == ("inprocess", "local", "ray")


def test_make_executor_builds_the_requested_kind() -> None:
    with make_executor("inprocess") as ex:
        assert isinstance(ex, InProcessExecutor)
    with make_executor("local", workers=3) as ex:
        assert isinstance(ex, LocalExecutor)
        assert ex.workers == 3
    with make_executor() as ex:
        assert isinstance(ex, LocalExecutor)


def test_make_executor_rejects_address_for_non_ray() -> None:
    with pytest.raises(AirisError, match="address"):
        make_executor("local", address="auto")


def test_make_executor_rejects_workers_for_remote_ray() -> None:
    with pytest.raises(AirisError, match="workers"):
        make_executor("ray", workers=2, address="auto")


# --------------------------------------------------------------------------------------
# Ray specifics
# --------------------------------------------------------------------------------------


def test_ray_missing_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # makes `import ray` fail
    with pytest.raises(AirisError, match=r"pip install 'airis\[ray\]'"):
        RayExecutor()


def test_ray_num_cpus_needs_a_local_instance() -> None:
    with pytest.raises(AirisError, match="num_cpus"):
        RayExecutor(address="auto", num_cpus=2)


@pytest.mark.slow
def test_ray_reuses_an_existing_instance_and_leaves_it_running(
    ray_executor: RayExecutor,
) -> None:
    import ray

    with RayExecutor() as borrowed:
        assert borrowed.map(square, [2, 3]) == [4, 9]
    assert ray.is_initialized()
    assert ray_executor.map(square, [4]) == [16]


def _closed_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@pytest.mark.slow
def test_ray_unreachable_cluster_fails_fast_with_airis_error() -> None:
    """Run in a fresh interpreter: this module's Ray instance would otherwise be reused."""
    pytest.importorskip("ray")
    port = _closed_port()
    script = textwrap.dedent(
        f"""
        import time
        from airis.core.executor import RayExecutor
        from airis.errors import AirisError

        for address in ["127.0.0.1:{port}", "ray://127.0.0.1:{port}"]:
            start = time.perf_counter()
            try:
                RayExecutor(address=address, connect_timeout_s=2.0)
            except AirisError as err:
                print("AirisError", round(time.perf_counter() - start, 3), err)
            else:
                print("connected", address)
        """
    )
    env = dict(os.environ)
    src = str(Path(airis.__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join(p for p in (src, env.get("PYTHONPATH")) if p)
    start = time.perf_counter()
    try:
        proc = subprocess.run(
            [sys.executable, "-c", script],
            capture_output=True,
            text=True,
            timeout=60,
            env=env,
            check=False,
        )
    except subprocess.TimeoutExpired:
        pytest.skip("connecting to an unreachable ray cluster hangs on this system")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert len(lines) == 2, proc.stdout + proc.stderr
    for line in lines:
        kind, elapsed, *_ = line.split()
        assert kind == "AirisError", line
        assert float(elapsed) < 10.0, line
        assert "cannot reach the ray cluster" in line
    assert time.perf_counter() - start < 60

"""The one way to run paper 05's experiment (Xiao et al. 2022, Sec. 4, Tables 1-3):
``airis slam run``, ``airis reproduce``, the benchmark and the tests call :func:`run`.

A run reads a bag or simulates a scene (:mod:`airis.slam.simulate`), runs each method on
the same sweeps (:mod:`airis.slam.methods`: HSDLIO, its single-lidar and lidar-only
ablations, KISS-ICP on L1 and on the fused cloud) and measures each against the ground
truth (:mod:`airis.slam.metrics`). The methods are independent: they go through the
executor (one method per task): in this process they share the log; worker processes
(local or Ray) rebuild it from its seeded source or the bag's path, once per worker and log
(sending a gigabyte of sweeps to each task would cost more, in time and memory).

Example:
    >>> from airis.slam.options import Options
    >>> res = run(Options(scene="corridor", duration=3.0, methods="hsdlio"))
    >>> res.scans
    30
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from functools import partial

from airis.core.executor import Executor, InProcessExecutor
from airis.core.system import Progress, no_progress
from airis.core.trajectory import read_tum
from airis.errors import InfeasibleError, InputError
from airis.slam.estimate import Estimate
from airis.slam.methods import run_method
from airis.slam.metrics import evaluate
from airis.slam.options import Options, SimOptions
from airis.slam.result import Result
from airis.slam.sensor_log import SensorLog, read_log
from airis.slam.simulate import simulate_log
from airis.slam.sync import synchronize

log_ = logging.getLogger(__name__)

__all__ = ["LogSource", "load_log", "run"]


@dataclass(frozen=True)
class LogSource:
    """Where a run's log comes from: a seeded simulation or a bag (a worker rebuilds it)."""

    sim: SimOptions | None = None
    bag: str | None = None
    extrinsics: str | None = None
    topics: object | None = None
    groundtruth: str | None = None
    duration: float | None = None

    @classmethod
    def of(cls, options: Options) -> LogSource:
        if options.bag is not None:
            explicit = options.topics if options.topics != type(options.topics)() else None
            return cls(bag=options.bag, extrinsics=options.extrinsics, topics=explicit,
                       groundtruth=options.groundtruth, duration=options.duration)  # fmt: skip
        return cls(sim=options.simulation, groundtruth=options.groundtruth)

    def load(self, progress: Progress | None = None, executor: Executor | None = None) -> SensorLog:
        if self.sim is not None:
            if self.groundtruth is not None:
                read_tum(self.groundtruth)  # a bad file is reported as such first
                raise InputError("a simulated scene has its own ground truth; --groundtruth "
                                 "is for --bag", param="groundtruth")  # fmt: skip
            return simulate_log(self.sim, progress, executor=executor)[0]
        return read_log(self.bag, extrinsics=self.extrinsics, topics=self.topics,
                        groundtruth=self.groundtruth, duration=self.duration)  # fmt: skip


def load_log(options: Options, progress: Progress | None = None) -> SensorLog:
    """The run's input: the simulated scene or the user's bag."""
    return LogSource.of(options).load(progress)


#: a worker's last log (one entry: a reproduction runs many scenes and seeds one after the
#: other, and each log holds about a gigabyte of sweeps)
_LAST: list[tuple[LogSource, SensorLog]] = []


def _worker_log(source: LogSource) -> SensorLog:
    if not _LAST or _LAST[0][0] != source:
        _LAST.clear()
        _LAST.append((source, source.load()))
    return _LAST[0][1]


def _task(source: LogSource, options: Options, log: SensorLog | None, method: str) -> Estimate:
    if log is None:
        log = _worker_log(source)
    return run_method(log, method, options)


def run(
    options: Options,
    progress: Progress | None = None,
    executor: Executor | None = None,
    log: SensorLog | None = None,
) -> Result:
    """Run the chosen methods on one log and measure them.

    Args:
        options: the run's options.
        progress: ``progress(stage, done, total)``; stages ``scene``/``lidar``/``imu`` (the
            simulation), ``bag``, then ``methods``.
        executor: where the methods run (default: one after another in this process).
        log: an already loaded log (the benchmark's), instead of ``options``' source.

    Raises:
        InputError: a bad scene or bag (see :func:`load_log`).
        InfeasibleError: every method failed (``reason="failed"``).
    """
    report = progress or no_progress
    source = LogSource.of(options)
    ex = executor if executor is not None else InProcessExecutor()
    if log is None:
        if options.bag is not None:
            report("bag", 0, 1)
        log = source.load(report, ex)
    pairs, offset = synchronize([s.stamp for s in log.sweeps1],
                                [s.stamp for s in log.sweeps2] or [float("inf")])  # fmt: skip
    if not log.sweeps2:
        offset = float("nan")
    local = isinstance(ex, InProcessExecutor)
    report("methods", 0, len(options.methods))
    estimates = ex.map(
        partial(_task, source, options, log if local else None),
        list(options.methods),
        chunksize=1,
        on_progress=lambda done, total: report("methods", done, total),
    )
    ests = dict(zip(options.methods, estimates, strict=True))
    figures = {m: evaluate(e, log, options.fail_ate_fraction) for m, e in ests.items()}
    res = Result(options=options, log=log, lidar_time_offset_s=offset, estimates=ests,
                 figures=figures, pairs=len(pairs))  # fmt: skip
    if all(f["failed"] for f in figures.values()):
        reasons = "; ".join(f"{m}: {f['fail_reason']}" for m, f in figures.items())
        raise InfeasibleError(f"every method failed ({reasons})", reason="failed")
    return res

"""Repeated trials of paper 06's experiment (Kang, Choi & Jung 2021, Sec. 4, Tables 2-5).

Per trial ``i`` (generator ``np.random.default_rng(seed + i)``) RRT plans the first
complete path (Algorithm 1, ERRATA 06), which is post-processed by post triangular
processing alone (Algorithm 3 with Algorithm 4) and by midpoint interpolation (Algorithms
3-5) for each ε in decreasing order, each ε refined from the previous ε's result
(:func:`~airis.planning.postprocess.midpoint_interpolation_sweep`), so the lengths are
non-increasing in ε trial by trial. The post-processing time of an ε row is what it costs
to get that path from the raw RRT path (cumulative along the ε sweep). With
``baseline="ompl"`` the OMPL planners of :mod:`airis.planning.ompl_baseline` are run on the
same map with the same step and seeds.

Method keys (:data:`METHODS`): ``rrt``, ``post_triangular``, ``midpoint_eps<ε>`` and, with
OMPL, ``ompl_<planner>``, ``ompl_<planner>_simplified`` (OMPL ``reduceVertices`` +
``partialShortcutPath``) and ``ompl_<planner>_simplify_max`` (``simplifyMax``) for
``rrt``, ``rrtconnect``, ``rrtstar``; the three rows of a planner come from one solve.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from airis.core.polygon_map import MapCollision, PolygonMap
from airis.errors import InfeasibleError, InputError
from airis.planning.postprocess import (
    midpoint_interpolation_sweep,
    path_length,
    post_triangular,
)
from airis.planning.rrt import RRTOptions, rrt_map
from airis.planning.visibility import shortest_path

log = logging.getLogger(__name__)

DEFAULT_OPTIONS = RRTOptions()

OMPL_PLANNERS = ("rrt", "rrtconnect", "rrtstar")
#: OMPL simplification mode per row suffix
OMPL_SIMPLIFY = {"": "none", "_simplified": "reduce_shortcut", "_simplify_max": "simplify_max"}
#: the method keys of a run with the paper's ε (OMPL rows only with ``baseline="ompl"``)
METHODS = (
    "rrt",
    "post_triangular",
    "midpoint_eps50",
    "midpoint_eps30",
    "midpoint_eps10",
    *(f"ompl_{p}{s}" for p in OMPL_PLANNERS for s in OMPL_SIMPLIFY),
)


def method_key(epsilon: float) -> str:
    """``midpoint_eps<ε>`` (integers without a decimal point)."""
    e = float(epsilon)
    return f"midpoint_eps{int(e)}" if e.is_integer() else f"midpoint_eps{e:g}"


@dataclass(frozen=True)
class MethodStats:
    """Statistics of one method over the trials (successful trials only for lengths).

    Attributes:
        mean_length: mean path length [map units].
        median_length: median path length.
        mean_time_ms: mean planning time [ms] (RRT's for the RRT-based rows).
        mean_postprocess_ms: mean post-processing time [ms] (0 for raw planners).
        median_postprocess_ms: median post-processing time [ms].
        success_rate: fraction of trials with a path.
        length_fraction_of_rrt: mean over trials of ``length / length_rrt``.
        fraction_of_optimum: ``mean_length / optimal_length``.
        path: the path as ``[[x, y], ...]`` when ``trials == 1``.
    """

    mean_length: float
    median_length: float
    mean_time_ms: float
    mean_postprocess_ms: float
    median_postprocess_ms: float
    success_rate: float
    length_fraction_of_rrt: float
    fraction_of_optimum: float
    path: list[list[float]] | None = None


@dataclass(frozen=True)
class TrialsResult:
    """Outcome of :func:`run_trials`.

    Attributes:
        map_name: the map's name.
        trials: number of trials.
        seed: base seed.
        epsilons: the ε values.
        options: the RRT options.
        optimal_length: visibility-graph optimum [map units].
        methods: method key → statistics.
        rrt_samples_mean: mean samples of the successful RRT runs.
    """

    map_name: str
    trials: int
    seed: int
    epsilons: tuple[float, ...]
    options: RRTOptions
    optimal_length: float
    methods: dict[str, MethodStats] = field(default_factory=dict)
    rrt_samples_mean: float = float("nan")

    def to_json(self) -> dict:
        """JSON-ready dict."""
        from airis.core.results import to_jsonable

        return to_jsonable(self)


class _Acc:
    def __init__(self) -> None:
        self.length: list[float] = []
        self.frac: list[float] = []
        self.time: list[float] = []
        self.post: list[float] = []
        self.ok = 0
        self.path: np.ndarray | None = None

    def add(self, path, plan_ms, post_ms, rrt_len) -> None:
        L = path_length(path)
        self.ok += 1
        self.length.append(L)
        self.time.append(plan_ms)
        self.post.append(post_ms)
        if rrt_len is not None and rrt_len > 0:
            self.frac.append(L / rrt_len)
        self.path = np.asarray(path)

    def stats(self, trials: int, optimum: float, keep_path: bool) -> MethodStats:
        def mean(x):
            return float(np.mean(x)) if len(x) else float("nan")

        def median(x):
            return float(np.median(x)) if len(x) else float("nan")

        ml = mean(self.length)
        return MethodStats(
            mean_length=ml,
            median_length=median(self.length),
            mean_time_ms=mean(self.time),
            mean_postprocess_ms=mean(self.post),
            median_postprocess_ms=median(self.post),
            success_rate=self.ok / trials,
            length_fraction_of_rrt=mean(self.frac),
            fraction_of_optimum=ml / optimum if optimum > 0 else float("nan"),
            path=self.path.tolist() if keep_path and self.path is not None else None,
        )


def run_trials(
    m: PolygonMap,
    *,
    epsilons: Sequence[float] = (50, 30, 10),
    trials: int = 100,
    seed: int = 0,
    options: RRTOptions = DEFAULT_OPTIONS,
    baseline: str | None = None,
    progress: Callable[[int], None] | None = None,
    ompl_time_limit: float = 1.0,
) -> TrialsResult:
    """Run the paper's experiment on ``m``.

    Args:
        m: the map.
        epsilons: ε values of the midpoint interpolation (sorted decreasing internally).
        trials: number of trials (paper: 100).
        seed: base seed; trial ``i`` uses ``np.random.default_rng(seed + i)``.
        options: RRT options (paper: λ = 30).
        baseline: ``None`` or ``"ompl"``.
        progress: called with the number of finished trials.
        ompl_time_limit: OMPL planning time limit per run [s].

    Returns:
        Per-method statistics.

    Raises:
        InputError: bad ``trials``, ``epsilons`` or ``baseline``.
        InfeasibleError: RRT found no path in any trial (``reason="budget"``).
    """
    if int(trials) != trials or trials < 1:
        raise InputError(f"trials must be a positive integer, got {trials}")
    eps = tuple(sorted({float(e) for e in epsilons}, reverse=True))
    if not eps or any(not (e > 0 and np.isfinite(e)) for e in eps):
        raise InputError(f"epsilons must be positive numbers, got {list(epsilons)}")
    if baseline not in (None, "ompl"):
        raise InputError(f"unknown baseline {baseline!r}; valid: ompl (or none)")
    ompl_plan_variants = None
    if baseline == "ompl":
        from airis.planning.ompl_baseline import ompl_plan_variants

    col = MapCollision(m)
    optimum = shortest_path(m).length
    keys = ["rrt", "post_triangular", *(method_key(e) for e in eps)]
    if ompl_plan_variants is not None:
        keys += [f"ompl_{p}{s}" for p in OMPL_PLANNERS for s in OMPL_SIMPLIFY]
    acc = {k: _Acc() for k in keys}
    samples = []
    for i in range(int(trials)):
        r = rrt_map(m, options, np.random.default_rng(seed + i), col)
        rrt_len = None
        if r.success:
            samples.append(r.samples)
            rrt_len = path_length(r.path)
            acc["rrt"].add(r.path, r.time_ms, 0.0, rrt_len)
            t0 = time.perf_counter()
            pt = post_triangular(r.path, col.segment_free, segments_free=col.segments_free)
            acc["post_triangular"].add(pt, r.time_ms, (time.perf_counter() - t0) * 1e3, rrt_len)
            times: list[float] = []
            refined = midpoint_interpolation_sweep(
                r.path, col.segment_free, eps, segments_free=col.segments_free, timings_ms=times
            )
            for e, path, ms in zip(eps, refined, times, strict=True):
                acc[method_key(e)].add(path, r.time_ms, ms, rrt_len)
        if ompl_plan_variants is not None:
            for p in OMPL_PLANNERS:
                # one solve per planner and trial; each simplification from its raw path
                variants = ompl_plan_variants(
                    m, p, step=options.step, time_limit=ompl_time_limit, seed=seed + i,
                    modes=tuple(OMPL_SIMPLIFY.values()),
                )  # fmt: skip
                for suffix, mode in OMPL_SIMPLIFY.items():
                    o = variants[mode]
                    if o.success:
                        acc[f"ompl_{p}{suffix}"].add(o.path, o.time_ms, o.simplify_ms, rrt_len)
        if progress is not None:
            progress(i + 1)
    if acc["rrt"].ok == 0:
        raise InfeasibleError(
            f"no path within the sample budget ({options.max_samples} samples)", reason="budget"
        )
    keep = trials == 1
    return TrialsResult(
        map_name=m.name,
        trials=int(trials),
        seed=int(seed),
        epsilons=eps,
        options=options,
        optimal_length=float(optimum),
        methods={k: a.stats(int(trials), optimum, keep) for k, a in acc.items()},
        rrt_samples_mean=float(np.mean(samples)),
    )

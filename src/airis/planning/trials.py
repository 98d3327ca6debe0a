"""One trial of paper 06's experiment and the statistics over trials (Kang, Choi & Jung 2021,
Sec. 4, Tables 2-5).

Trial ``i`` (generator ``np.random.default_rng(seed + i)``) plans the first complete RRT
path (Algorithm 1, ERRATA 06) and post-processes it by post triangular processing alone
(Algorithm 3 with Algorithm 4) and by midpoint interpolation (Algorithms 3-5) for each ε in
decreasing order, each ε refined from the previous ε's result
(:func:`~airis.planning.postprocess.midpoint_interpolation_sweep`), so the lengths are
non-increasing in ε trial by trial. The post-processing time of an ε row is what it costs
to get that path from the raw RRT path (cumulative along the ε sweep). With the OMPL
baseline the planners of :mod:`airis.planning.ompl_baseline` run on the same map with the
same step and seed. Trials are independent: :func:`run_trial` is what an executor maps
over the trial indices, and the statistics do not depend on where a trial ran.

Method keys (:data:`METHODS`): ``rrt``, ``post_triangular``, ``midpoint_eps<ε>`` and, with
OMPL, ``ompl_<planner>``, ``ompl_<planner>_simplified`` (OMPL ``reduceVertices`` +
``partialShortcutPath``) and ``ompl_<planner>_simplify_max`` (``simplifyMax``) for
``rrt``, ``rrtconnect``, ``rrtstar``; the three rows of a planner come from one solve.
"""

from __future__ import annotations

import hashlib
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from airis.core.executor import worker_cache
from airis.planning.collision import MapCollision
from airis.planning.polygon_map import PolygonMap
from airis.planning.postprocess import midpoint_interpolation_sweep, path_length, post_triangular
from airis.planning.rrt import RRTOptions, Tree, rrt_map

OMPL_PLANNERS = ("rrt", "rrtconnect", "rrtstar")
#: OMPL simplification mode per row suffix
OMPL_SIMPLIFY = {"": "none", "_simplified": "reduce_shortcut", "_simplify_max": "simplify_max"}
#: the method keys of a run with the paper's ε (OMPL rows only with the OMPL baseline)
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


def map_digest(m: PolygonMap) -> str:
    """A content hash of ``m`` (the key of its collision checker in a worker's cache)."""
    h = hashlib.sha1(np.asarray(m.bounds, dtype=float).tobytes())
    for a in (m.start, m.goal, *m.obstacles):
        h.update(np.ascontiguousarray(a, dtype=float).tobytes())
        h.update(b"|")
    return h.hexdigest()


def map_collision(m: PolygonMap) -> MapCollision:
    """The collision checker of ``m``, built once per process."""
    return worker_cache(("planning.MapCollision", map_digest(m)), lambda: MapCollision(m))


@dataclass(frozen=True)
class TrialSpec:
    """What every trial of one run shares.

    Attributes:
        map: the map.
        rrt: the RRT options (λ, budget, goal bias, rewiring).
        epsilons: the ε values, decreasing.
        seed: base seed; trial ``i`` uses ``seed + i``.
        ompl_trials: trials ``i < ompl_trials`` also run the OMPL planners (0: none).
        ompl_time: OMPL planning time limit per solve [s].
    """

    map: PolygonMap
    rrt: RRTOptions
    epsilons: tuple[float, ...]
    seed: int = 0
    ompl_trials: int = 0
    ompl_time: float = 0.5

    def keys(self) -> list[str]:
        """The method keys of this run, in table order."""
        keys = ["rrt", "post_triangular", *(method_key(e) for e in self.epsilons)]
        if self.ompl_trials:
            keys += [f"ompl_{p}{s}" for p in OMPL_PLANNERS for s in OMPL_SIMPLIFY]
        return keys


@dataclass(frozen=True)
class MethodRun:
    """One method's path in one trial: its length and times [ms]."""

    length: float
    plan_ms: float
    post_ms: float


@dataclass(frozen=True)
class TrialOutcome:
    """What one trial returns.

    Attributes:
        index: the trial index ``i``.
        runs: method key → its run (methods that found a path).
        attempted: the method keys that ran in this trial.
        samples: RRT samples used (``None`` when RRT failed).
        rrt_length: length of the raw RRT path (``None`` when RRT failed).
        paths: trial 0 only: method key → ``(k, 2)`` path (the figure, single-trial paths).
        tree: trial 0 only: the RRT tree.
    """

    index: int
    runs: dict[str, MethodRun]
    attempted: tuple[str, ...]
    samples: int | None = None
    rrt_length: float | None = None
    paths: dict[str, np.ndarray] | None = field(default=None, repr=False)
    tree: Tree | None = field(default=None, repr=False)


def run_trial(spec: TrialSpec, i: int) -> TrialOutcome:
    """Trial ``i``: RRT, post triangular processing, the ε sweep and (if asked) OMPL."""
    m = spec.map
    col = map_collision(m)
    keep = i == 0
    runs: dict[str, MethodRun] = {}
    paths: dict[str, np.ndarray] = {}
    attempted = ["rrt", "post_triangular", *(method_key(e) for e in spec.epsilons)]

    def add(key: str, path: np.ndarray, plan_ms: float, post_ms: float) -> None:
        runs[key] = MethodRun(float(path_length(path)), float(plan_ms), float(post_ms))
        if keep:
            paths[key] = np.asarray(path)

    # Algorithm 1: the first complete RRT path
    r = rrt_map(m, spec.rrt, np.random.default_rng(spec.seed + i), col)
    rrt_len = None
    if r.success:
        rrt_len = float(path_length(r.path))
        add("rrt", r.path, r.time_ms, 0.0)
        # Algorithms 3 + 4: post triangular processing alone
        t0 = time.perf_counter()
        pt = post_triangular(r.path, col.segment_free, segments_free=col.segments_free)
        add("post_triangular", pt, r.time_ms, (time.perf_counter() - t0) * 1e3)
        # Algorithms 3-5: midpoint interpolation, each ε refined from the previous one
        times: list[float] = []
        refined = midpoint_interpolation_sweep(
            r.path, col.segment_free, spec.epsilons, segments_free=col.segments_free,
            timings_ms=times,
        )  # fmt: skip
        for e, path, ms in zip(spec.epsilons, refined, times, strict=True):
            add(method_key(e), path, r.time_ms, ms)
    if i < spec.ompl_trials:
        from airis.planning.ompl_baseline import ompl_plan_variants

        for p in OMPL_PLANNERS:
            # one solve per planner and trial; each simplification from its raw path
            variants = ompl_plan_variants(
                m, p, step=spec.rrt.step, time_limit=spec.ompl_time, seed=spec.seed + i,
                modes=tuple(OMPL_SIMPLIFY.values()),
            )  # fmt: skip
            for suffix, mode in OMPL_SIMPLIFY.items():
                key = f"ompl_{p}{suffix}"
                attempted.append(key)
                o = variants[mode]
                if o.success:
                    add(key, o.path, o.time_ms, o.simplify_ms)
    return TrialOutcome(
        index=i,
        runs=runs,
        attempted=tuple(attempted),
        samples=r.samples if r.success else None,
        rrt_length=rrt_len,
        paths=paths if keep else None,
        tree=r.tree if keep and r.success else None,
    )


@dataclass(frozen=True)
class MethodStats:
    """Statistics of one method over the trials (successful trials only for lengths).

    Attributes:
        mean_length: mean path length [map units].
        median_length: median path length.
        mean_time_ms: mean planning time [ms] (RRT's for the RRT-based rows).
        mean_postprocess_ms: mean post-processing time [ms] (0 for raw planners).
        median_postprocess_ms: median post-processing time [ms].
        success_rate: fraction of the trials it ran in with a path.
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


def _mean(x: Sequence[float]) -> float:
    return float(np.mean(x)) if len(x) else float("nan")


def _median(x: Sequence[float]) -> float:
    return float(np.median(x)) if len(x) else float("nan")


def method_stats(
    outcomes: Sequence[TrialOutcome], keys: Sequence[str], optimum: float
) -> dict[str, MethodStats]:
    """Per-method statistics over the trials, in trial order (the same for any executor)."""
    single = len(outcomes) == 1
    out = {}
    for key in keys:
        runs = [(o.runs[key], o.rrt_length) for o in outcomes if key in o.runs]
        ran = sum(key in o.attempted for o in outcomes)
        lengths = [r.length for r, _ in runs]
        ml = _mean(lengths)
        path = None
        if single and runs and outcomes[0].paths is not None:
            path = outcomes[0].paths[key].tolist()
        out[key] = MethodStats(
            mean_length=ml,
            median_length=_median(lengths),
            mean_time_ms=_mean([r.plan_ms for r, _ in runs]),
            mean_postprocess_ms=_mean([r.post_ms for r, _ in runs]),
            median_postprocess_ms=_median([r.post_ms for r, _ in runs]),
            success_rate=len(runs) / ran if ran else 0.0,
            length_fraction_of_rrt=_mean(
                [r.length / L for r, L in runs if L is not None and L > 0]
            ),
            fraction_of_optimum=ml / optimum if optimum > 0 else float("nan"),
            path=path,
        )
    return out

"""Searches over base locations: the paper's exhaustive grid and a CMA-ES alternative.

Grid (paper Sec. 2.2): points k·s (k integer, s = 0.03 m by default) on a 3-D lattice
anchored at the world origin. By default the lattice is bounded by the box of the
path's wrist points grown by the reach bound, and only points whose distance to every
wrist point is within the bound are candidates (a point outside cannot follow the
path). Lattice points inside an obstacle (e.g. under the table top) are not candidates;
they are counted as ``excluded``.

CMA-ES (the paper's Discussion suggests PSO): a continuous search over the same box.
Invalid locations get the penalty 1 + (1 − reach fraction), so the search is pulled
towards reachable space; it is seeded from the best point of a coarse lattice (4·s) and
restarts from the next-best coarse points while the evaluation budget lasts.
"""

from __future__ import annotations

import logging
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from airis.core.checks import parse_floats, require_finite, require_size
from airis.core.executor import Executor, InProcessExecutor
from airis.errors import AirisError, InfeasibleError, InputError
from airis.placement.evaluate import (
    REASON_TEXT,
    CandidateResult,
    PlacementProblem,
    Reason,
    evaluate_bases,
    evaluator_for,
)
from airis.placement.options import MAX_GRID_POINTS, grid_size
from airis.placement.wear import improvement

logger = logging.getLogger(__name__)

#: ``on_progress(done, total)``: candidates evaluated so far
OnProgress = Callable[[int, int], None]


@dataclass(frozen=True)
class Region:
    """An axis-aligned box of base positions [m] (world frame)."""

    lo: np.ndarray
    hi: np.ndarray

    def __post_init__(self) -> None:
        lo = np.asarray(self.lo, dtype=float)
        hi = np.asarray(self.hi, dtype=float)
        if (
            lo.shape != (3,)
            or hi.shape != (3,)
            or not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)))
            or np.any(hi < lo)
        ):
            raise InputError(
                f"must be finite xmin,xmax,ymin,ymax,zmin,zmax with min <= max, "
                f"got lo={lo.tolist()} hi={hi.tolist()}",
                param="region",
            )
        object.__setattr__(self, "lo", lo)
        object.__setattr__(self, "hi", hi)

    @classmethod
    def parse(cls, text: str) -> Region:
        """Parse ``xmin,xmax,ymin,ymax,zmin,zmax`` [m]."""
        v = parse_floats("region", text, size=6)
        return cls(np.array(v[0::2]), np.array(v[1::2]))


@dataclass
class PlacementResult:
    """The outcome of a search (JSON-serialisable through :meth:`to_dict`).

    Attributes:
        method: ``"grid"`` or ``"cmaes"``.
        candidates: number of locations evaluated.
        results: every evaluated CandidateResult.
        excluded: lattice points skipped because they lie inside an obstacle.
        elapsed_s: wall time of the search [s].
        step: grid spacing [m].
    """

    method: str
    candidates: int
    results: list[CandidateResult]
    excluded: int = 0
    elapsed_s: float = 0.0
    step: float = 0.03
    extra: dict = field(default_factory=dict)

    @property
    def valid(self) -> list[CandidateResult]:
        return [r for r in self.results if r.valid]

    @property
    def best(self) -> CandidateResult:
        return min(self.valid, key=lambda r: r.f_f)

    @property
    def worst(self) -> CandidateResult:
        return max(self.valid, key=lambda r: r.f_f)

    @property
    def average_f_f(self) -> float:
        return float(np.mean([r.f_f for r in self.valid]))

    @property
    def reasons(self) -> dict[str, int]:
        c = Counter(r.reason.value for r in self.results if r.reason is not None)
        return {k.value: c.get(k.value, 0) for k in Reason}

    def to_dict(self) -> dict:
        best, worst = self.best, self.worst
        return {
            "method": self.method,
            "candidates": self.candidates,
            "valid": len(self.valid),
            "excluded": self.excluded,
            "step": self.step,
            "best": {
                "base": best.base.tolist(),
                "f_f": best.f_f,
                "A": best.A,
                "sigma": best.sigma,
                "q_start": best.q_start.tolist(),
                "wear": best.wear.tolist(),
                "work": best.work.tolist(),
                "max_velocity_ratio": best.max_velocity_ratio,
                "max_torque_ratio": best.max_torque_ratio,
            },
            "worst": {"base": worst.base.tolist(), "f_f": worst.f_f, "wear": worst.wear.tolist()},
            "average_f_f": self.average_f_f,
            "imp_W_B": improvement(best.f_f, worst.f_f),
            "imp_A_B": improvement(best.f_f, self.average_f_f),
            "invalid_reasons": self.reasons,
            "elapsed_s": self.elapsed_s,
            **(
                {
                    "statistics_note": "worst, average_f_f, imp_W_B and imp_A_B are over the "
                    "locations CMA-ES evaluated (clustered near the best), not over all "
                    "valid locations: compare them with a grid's only with care"
                }
                if self.method == "cmaes"
                else {}
            ),
            **self.extra,
        }


def infeasible(problem: PlacementProblem, results: list[CandidateResult]) -> InfeasibleError:
    """The error for a search that found no valid location, naming the tightest reason."""
    if not results:
        return InfeasibleError(
            "no valid base location: no candidate location is within reach of the whole "
            "path (tightest reason: reach)",
            "reach",
        )
    order = list(Reason)
    tight = max(results, key=lambda r: order.index(r.reason))  # type: ignore[arg-type]
    counts = Counter(r.reason for r in results)
    summary = ", ".join(f"{REASON_TEXT[k]} {counts[k]}" for k in order if counts[k])
    return InfeasibleError(
        f"no valid base location among {len(results)} candidates for "
        f"{problem.trajectory.name or 'the trajectory'}: tightest reason "
        f"{REASON_TEXT[tight.reason]} ({tight.detail}); rejected by {summary}",  # type: ignore[index]
        reason=tight.reason.value,  # type: ignore[union-attr]
    )


def default_region(problem: PlacementProblem, step: float) -> Region:
    """The wrist points' bounding box grown by the reach bound (and one step)."""
    ev = evaluator_for(problem)
    o5 = ev.o5_world
    shoulder = ev.o1_base
    r = ev.reach + step
    return Region(o5.min(axis=0) - shoulder - r, o5.max(axis=0) - shoulder + r)


def grid_points(
    problem: PlacementProblem, step: float = 0.03, region: Region | None = None
) -> tuple[np.ndarray, int]:
    """Lattice candidates k·step within the region; returns (points (M, 3), excluded).

    Without a region, only points within reach of the whole path are kept.
    """
    require_finite("step", step, lo=0.0, lo_open=True)
    use_reach = region is None
    region = region or default_region(problem, step)
    # the lattice's size is bounded before anything is allocated
    n = grid_size(tuple(region.lo), tuple(region.hi), step)
    require_size("region" if not use_reach else "step", n, limit=MAX_GRID_POINTS,
                 what="grid points (use a larger --step or a smaller --region)")  # fmt: skip
    # a zero-width axis (e.g. zmin = zmax: a plane) keeps its one value even off the lattice
    axes = [
        np.array([lo])
        if hi - lo < 1e-12
        else np.arange(np.ceil(lo / step - 1e-9), np.floor(hi / step + 1e-9) + 1) * step
        for lo, hi in zip(region.lo, region.hi, strict=True)
    ]
    pts = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    pts = np.round(pts, 12)
    ev = evaluator_for(problem)
    if use_reach:
        pts = pts[ev.within_reach_bound(pts)]
    inside = np.zeros(len(pts), dtype=bool)
    for obs in problem.cell.obstacles:
        inside |= obs.contains(pts)
    return pts[~inside], int(inside.sum())


def _evaluate_many(
    problem: PlacementProblem,
    pts: np.ndarray,
    executor: Executor,
    on_progress: OnProgress | None,
) -> list[CandidateResult]:
    chunk = 16
    chunks = [pts[i : i + chunk] for i in range(0, len(pts), chunk)]
    done = [0]

    def progress(k: int, total: int) -> None:
        if on_progress is not None:
            on_progress(min(k * chunk, len(pts)), len(pts))

    import functools

    fn = functools.partial(evaluate_bases, problem)
    out = executor.map(fn, chunks, chunksize=1, on_progress=progress)
    del done
    return [r for part in out for r in part]


def grid_search(
    problem: PlacementProblem,
    *,
    step: float = 0.03,
    region: Region | None = None,
    executor: Executor | None = None,
    on_progress: OnProgress | None = None,
) -> PlacementResult:
    """The paper's exhaustive grid search. Raises InfeasibleError when nothing is valid."""
    executor = executor or InProcessExecutor()
    t0 = time.perf_counter()
    pts, excluded = grid_points(problem, step, region)
    logger.info("grid: %d candidates (%d inside obstacles)", len(pts), excluded)
    results = _evaluate_many(problem, pts, executor, on_progress)
    out = PlacementResult("grid", len(pts), results, excluded, time.perf_counter() - t0, step)
    if not out.valid:
        raise infeasible(problem, results)
    return out


def _penalty(r: CandidateResult) -> float:
    return r.f_f if r.valid else 1.0 + (1.0 - r.reach_fraction)


def cmaes_search(
    problem: PlacementProblem,
    *,
    step: float = 0.03,
    region: Region | None = None,
    executor: Executor | None = None,
    budget: int = 300,
    seed: int = 0,
    sigma0: float | None = None,
    popsize: int = 8,
    on_progress: OnProgress | None = None,
) -> PlacementResult:
    """CMA-ES over continuous base positions (``cma`` package), within ``budget`` evaluations.

    Args:
        problem: the placement problem.
        step: grid spacing [m]; the seeding lattice uses 4·step.
        region: search box (default as the grid's).
        executor: parallel evaluation of each generation.
        budget: maximal number of candidate evaluations, seeding included.
        seed: RNG seed (runs are reproducible).
        sigma0: initial step size [m] (default 2·step).
        popsize: CMA-ES population per generation.
    """
    try:
        import cma
    except ImportError:
        raise AirisError("CMA-ES needs the cma package: pip install 'airis[placement]'") from None

    if budget < 2 * popsize:
        raise InputError(
            f"must be at least {2 * popsize} (two generations), got {budget}", param="budget"
        )
    executor = executor or InProcessExecutor()
    t0 = time.perf_counter()
    use_reach = region is None
    box = region or default_region(problem, step)
    coarse, _ = grid_points(problem, 4 * step, None if use_reach else box)
    rng = np.random.default_rng(seed)
    if len(coarse) > budget // 3:
        coarse = coarse[rng.choice(len(coarse), budget // 3, replace=False)]
    results: list[CandidateResult] = list(_evaluate_many(problem, coarse, executor, None))
    evals = len(results)

    def report() -> None:
        if on_progress is not None:
            on_progress(min(evals, budget), budget)

    report()
    seeds = sorted(results, key=_penalty)
    # CMA-ES runs over the free coordinates only (a region may be a plane or a line);
    # cma needs at least two dimensions, so a single free one gets an ignored companion.
    free = np.flatnonzero(box.hi - box.lo > 1e-12)
    n_dummy = 1 if len(free) == 1 else 0
    lo = np.r_[box.lo[free], np.zeros(n_dummy)]
    hi = np.r_[box.hi[free], np.ones(n_dummy)]

    def to_bases(xs: np.ndarray) -> np.ndarray:
        out = np.tile(box.lo, (len(xs), 1))
        out[:, free] = xs[:, : len(free)]
        return out

    restarts = 0
    for start in seeds if len(free) else []:
        if evals >= budget - popsize or restarts >= 5:
            break
        if restarts and not start.valid:
            break
        restarts += 1
        es = cma.CMAEvolutionStrategy(
            np.r_[start.base[free], np.full(n_dummy, 0.5)].tolist(),
            sigma0 or 2 * step,
            {
                "bounds": [lo.tolist(), hi.tolist()],
                "seed": int(rng.integers(1, 2**31 - 1)),
                "popsize": popsize,
                "verbose": -9,
                "tolx": 1e-4,
                "tolfun": 1e-6,
                "maxfevals": budget - evals,
            },
        )
        while not es.stop() and evals + popsize <= budget:
            xs = np.array(es.ask())
            rs = _evaluate_many(problem, to_bases(xs), executor, None)
            evals += len(rs)
            results.extend(rs)
            es.tell(xs.tolist(), [_penalty(r) for r in rs])
            report()
    out = PlacementResult(
        "cmaes",
        evals,
        results,
        0,
        time.perf_counter() - t0,
        step,
        extra={"restarts": restarts, "budget": budget, "seed": seed},
    )
    if not out.valid:
        raise infeasible(problem, results)
    return out

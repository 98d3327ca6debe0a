"""The strong reference for the spray order: OR-Tools routing with guided local search
(issue 5 compares the paper's GA with it on the same zones)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from airis.core.tours.base import (
    CycleProblem,
    Tour,
    as_points,
    as_start,
    distance_matrix,
    exact_small,
)
from airis.errors import AirisError, InputError

#: OR-Tools' search time per zone when no budget is given [s]
DEFAULT_TIME_S = 2.0


def ortools_tsp(
    points: np.ndarray,
    time_limit_s: float = DEFAULT_TIME_S,
    *,
    start: np.ndarray | None = None,
    closed: bool = False,
) -> Tour:
    """Strong reference: OR-Tools routing, path-cheapest-arc then guided local search.

    Distances are scaled to integers (largest distance ≈ 10⁶) for the solver; the
    returned length is recomputed in floating point.

    Args:
        points: (N, 2|3) points.
        time_limit_s: search time [s] (guided local search always uses all of it).
        start: optional fixed start point.
        closed: tour or open path (default).
    """
    try:
        from ortools.constraint_solver import pywrapcp, routing_enums_pb2
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise AirisError("ortools_tsp needs OR-Tools: pip install 'airis[painting]'") from exc
    if not time_limit_s > 0:
        raise InputError(f"time_limit_s must be positive, got {time_limit_s}")
    p = as_points(points)
    s = as_start(start, p.shape[1])
    n = len(p)
    prob = CycleProblem(p, s, closed)
    if n <= 3:
        return exact_small(prob, n)
    # nodes: the points, then the start (if any), then a free depot for open paths
    # without start; open paths with a start return to it at zero cost
    nodes = p if s is None else np.vstack([p, s])
    d = distance_matrix(nodes)
    if s is not None:
        depot = n
        if not closed:
            d[:, depot] = 0.0
    elif closed:
        depot = 0
    else:
        d = np.pad(d, ((0, 1), (0, 1)))
        depot = n
    scale = 1e6 / max(float(d.max()), 1e-12)
    di = np.rint(d * scale).astype(np.int64)
    manager = pywrapcp.RoutingIndexManager(len(di), 1, depot)
    routing = pywrapcp.RoutingModel(manager)
    transit = routing.RegisterTransitMatrix(di.tolist())
    routing.SetArcCostEvaluatorOfAllVehicles(transit)
    params = pywrapcp.DefaultRoutingSearchParameters()
    params.first_solution_strategy = routing_enums_pb2.FirstSolutionStrategy.PATH_CHEAPEST_ARC
    params.local_search_metaheuristic = (
        routing_enums_pb2.LocalSearchMetaheuristic.GUIDED_LOCAL_SEARCH
    )
    params.time_limit.FromMilliseconds(max(int(time_limit_s * 1000), 1))
    solution = routing.SolveWithParameters(params)
    if solution is None:  # pragma: no cover - a TSP always has a solution
        raise RuntimeError("OR-Tools returned no solution")
    route = []
    index = routing.Start(0)
    while not routing.IsEnd(index):
        route.append(manager.IndexToNode(index))
        index = solution.Value(routing.NextVar(index))
    order = np.array([r for r in route if r < n], dtype=np.intp)
    return Tour(order, float(prob.lengths(order[None])[0]), np.empty(0))


@dataclass(frozen=True)
class ORToolsSolver:
    """:func:`ortools_tsp` as a :class:`~airis.core.tours.base.TourSolver` (guided local
    search uses the whole budget; None: :data:`DEFAULT_TIME_S`; deterministic, no seed)."""

    name: str = "ortools"

    def __call__(
        self,
        points: np.ndarray,
        *,
        time_limit_s: float | None = None,
        seed: int = 0,
        start: np.ndarray | None = None,
        closed: bool = False,
    ) -> Tour:
        budget = DEFAULT_TIME_S if time_limit_s is None else time_limit_s
        return ortools_tsp(points, budget, start=start, closed=closed)

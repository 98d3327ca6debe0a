"""Nearest neighbour followed by 2-opt and Or-opt local search: the simple baseline of
paper 04's spray order (Sec. 5.2), run on the same zones as the GA, and a quick tour for
any point set.

Example:
    >>> import numpy as np
    >>> nn_2opt_tsp(np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 0.0]])).order.tolist()
    [0, 2, 1]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from airis.core.tours.base import (
    CycleProblem,
    Tour,
    as_points,
    as_start,
    check_order,
    distance_matrix,
)
from airis.core.tours.moves import local_search, nn_order


def two_opt(
    points: np.ndarray,
    order: np.ndarray,
    *,
    start: np.ndarray | None = None,
    closed: bool = False,
    or_opt: bool = False,
    neighbours: int | None = None,
) -> np.ndarray:
    """Improves a visiting order by 2-opt moves (and Or-opt segment moves) until none helps.

    Every step evaluates all candidate moves at once with numpy and applies the best.

    Args:
        points: (N, 2|3) points.
        order: (N,) initial visiting order.
        start: optional fixed start point (not part of ``order``).
        closed: tour (True) or open path (False).
        or_opt: also move segments of 1-3 points (Or-opt).
        neighbours: candidate edges per point; None: all (a true 2-opt local optimum).

    Returns:
        (N,) the improved order; its length is never longer than the input's.
    """
    p = as_points(points)
    prob = CycleProblem(p, as_start(start, p.shape[1]), closed)
    o = check_order(order, len(p))
    cyc = local_search(prob.D, prob.to_cycle(o), prob.neighbours(neighbours), or_opt)
    return prob.from_cycle(cyc)


def nearest_neighbour(points: np.ndarray, start: np.ndarray | None = None) -> np.ndarray:
    """Nearest-neighbour order: from ``start`` (or from point 0) always to the closest.

    Args:
        points: (N, 2|3) points.
        start: optional start point; the first visited point is the one nearest to it.

    Returns:
        (N,) visiting order.
    """
    p = as_points(points)
    s = as_start(start, p.shape[1])
    return nn_order(distance_matrix(p), 0 if s is None else None, p, s)


def nn_2opt_tsp(
    points: np.ndarray,
    *,
    start: np.ndarray | None = None,
    closed: bool = False,
    or_opt: bool = True,
    neighbours: int | None = 10,
) -> Tour:
    """Nearest neighbour followed by 2-opt (and Or-opt) local search.

    Args:
        points: (N, 2|3) points.
        start: optional fixed start point.
        closed: tour or open path (default).
        or_opt: add Or-opt segment moves.
        neighbours: candidate edges per point for the local search (None: all).
    """
    p = as_points(points)
    s = as_start(start, p.shape[1])
    prob = CycleProblem(p, s, closed)
    o = nn_order(prob.D_points, 0 if s is None else None, p, s)
    cyc = local_search(prob.D, prob.to_cycle(o), prob.neighbours(neighbours), or_opt)
    order = prob.from_cycle(cyc)
    return Tour(order, float(prob.lengths(order[None])[0]), np.empty(0))


@dataclass(frozen=True)
class TwoOptSolver:
    """:func:`nn_2opt_tsp` as a :class:`~airis.core.tours.base.TourSolver` (it is
    deterministic and stops at a local optimum: no time budget, no seed)."""

    or_opt: bool = True
    neighbours: int | None = 10
    name: str = "2opt"

    def __call__(
        self,
        points: np.ndarray,
        *,
        time_limit_s: float | None = None,
        seed: int = 0,
        start: np.ndarray | None = None,
        closed: bool = False,
    ) -> Tour:
        return nn_2opt_tsp(
            points, start=start, closed=closed, or_opt=self.or_opt, neighbours=self.neighbours
        )

"""Travelling-salesman tours through point sets: one protocol
(:class:`~airis.core.tours.base.TourSolver`), one file per solver family.

Users: paper 04's spray order inside a platform zone (:mod:`airis.painting.tours` adds the
paper's GA and OR-Tools) and paper 02's waypoint tour of a scan subsegment (Algorithm 2).

* :mod:`~airis.core.tours.base`: the protocol, :class:`Tour`, the path model (open or
  closed, optional fixed start) and the tour length;
* :mod:`~airis.core.tours.moves`: nearest-neighbour construction and the 2-opt + Or-opt
  local search, shared by the families;
* :mod:`~airis.core.tours.nn2opt`: nearest neighbour + 2-opt/Or-opt;
* :mod:`~airis.core.tours.christofides`: Christofides' 3/2 approximation (paper 02,
  Algorithm 2, through networkx), optionally improved by 2-opt/Or-opt;
* :mod:`~airis.core.tours.lkh`: LKH-3 through elkai, the strong reference;
* :mod:`~airis.core.tours.exact`: the Held–Karp DP, exact for at most 12 points.

Every solver: ``solver(points, *, time_limit_s=None, seed=0, start=None, closed=False)``.

Example:
    >>> import numpy as np
    >>> pts = np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    >>> [s.name for s in (TwoOptSolver(), ChristofidesSolver(improve=True), HeldKarpSolver())]
    ['2opt', 'christofides+2opt', 'exact']
    >>> round(HeldKarpSolver()(pts, closed=True).length, 6)  # 2 + 2·√2
    4.828427
"""

from __future__ import annotations

from airis.core.tours.base import (
    CycleProblem,
    Tour,
    TourSolver,
    as_points,
    as_start,
    check_order,
    distance_matrix,
    exact_small,
    tour_length,
)
from airis.core.tours.christofides import ChristofidesSolver, christofides_cycle, christofides_tsp
from airis.core.tours.exact import MAX_POINTS, HeldKarpSolver, held_karp, held_karp_tsp
from airis.core.tours.lkh import LKHSolver, lkh_tsp
from airis.core.tours.moves import (
    changed_nodes,
    double_bridge,
    iterated_local_search,
    local_search,
    nn_order,
)
from airis.core.tours.nn2opt import TwoOptSolver, nearest_neighbour, nn_2opt_tsp, two_opt

__all__ = [
    "MAX_POINTS",
    "ChristofidesSolver",
    "CycleProblem",
    "HeldKarpSolver",
    "LKHSolver",
    "Tour",
    "TourSolver",
    "TwoOptSolver",
    "as_points",
    "as_start",
    "changed_nodes",
    "check_order",
    "christofides_cycle",
    "christofides_tsp",
    "distance_matrix",
    "double_bridge",
    "exact_small",
    "held_karp",
    "held_karp_tsp",
    "iterated_local_search",
    "lkh_tsp",
    "local_search",
    "nearest_neighbour",
    "nn_2opt_tsp",
    "nn_order",
    "tour_length",
    "two_opt",
]

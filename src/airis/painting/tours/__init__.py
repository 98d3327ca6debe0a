"""Spray-order solvers inside one platform zone (paper 04, Wang et al., Sec. 5.2): one
protocol (:class:`~airis.core.tours.base.TourSolver`), one file per family, and the
registry :func:`make_solver` of the families the pipeline compares.

The shared parts live in :mod:`airis.core.tours` and are re-exported here: the protocol,
:class:`Tour`, the path model and the tour length (:mod:`~airis.core.tours.base`), the
2-opt + Or-opt local search (:mod:`~airis.core.tours.moves`) and nearest neighbour +
2-opt/Or-opt (:mod:`~airis.core.tours.nn2opt`). Paper 04's own families:

* :mod:`~airis.painting.tours.ga`: the paper's genetic algorithm (OX, roulette, elitism,
  Eq. 31) with its memetic local search;
* :mod:`~airis.painting.tours.ortools`: OR-Tools routing, the strong reference.

Example:
    >>> import numpy as np
    >>> solve = make_solver("2opt")
    >>> solve(np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 0.0]])).order.tolist()
    [0, 2, 1]
"""

from __future__ import annotations

from typing import Literal

from airis.core.tours import (
    Tour,
    TourSolver,
    TwoOptSolver,
    distance_matrix,
    nearest_neighbour,
    nn_2opt_tsp,
    tour_length,
    two_opt,
)
from airis.errors import InputError
from airis.painting.tours.ga import (
    GAOptions,
    GASolver,
    ga_tsp,
    inversion_mutation,
    order_crossover,
)
from airis.painting.tours.ortools import ORToolsSolver, ortools_tsp

SolverName = Literal["ga", "ortools", "2opt"]
#: the solver families, in the order the pipeline compares them
SOLVERS: tuple[str, ...] = ("ga", "ortools", "2opt")


def make_solver(name: str, ga: GAOptions | None = None) -> TourSolver:
    """The :class:`TourSolver` of family ``name`` (``ga`` takes its options)."""
    if name == "ga":
        return GASolver(GAOptions() if ga is None else ga)
    if name == "ortools":
        return ORToolsSolver()
    if name == "2opt":
        return TwoOptSolver()
    raise InputError(f"must be one of {', '.join(SOLVERS)}, got {name!r}", param="solver")


__all__ = [
    "SOLVERS",
    "GAOptions",
    "GASolver",
    "ORToolsSolver",
    "SolverName",
    "Tour",
    "TourSolver",
    "TwoOptSolver",
    "distance_matrix",
    "ga_tsp",
    "inversion_mutation",
    "make_solver",
    "nearest_neighbour",
    "nn_2opt_tsp",
    "order_crossover",
    "ortools_tsp",
    "tour_length",
    "two_opt",
]

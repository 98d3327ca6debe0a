"""LKH-3 (Lin-Kernighan-Helsgaun) through ``elkai``: the strong tour reference (paper 02's
peer for Algorithm 2's tours; paper 04's benchmark compares against it too).

``elkai`` solves a symmetric explicit integer matrix: distances are scaled so that the
largest entry is :data:`SCALE` and rounded (LKH multiplies costs by its precision, 100,
in 32-bit integers, so the scale stays far below 2³¹ / 100). The returned length is
recomputed in floating point; ``polish=True`` (default) then runs the shared 2-opt + Or-opt
local search on the float distances, which repairs rounding ties and never lengthens.

Path model (:mod:`~airis.core.tours.base`) as symmetric TSPs on extra nodes:

* closed, no start: the points;
* closed, start: the points and the start, rotated to the start;
* open, no start: a dummy node at distance 0 from every point, the path is the cycle cut
  there;
* open, start: the start and a dummy node z with d(z, start) = 0 and d(z, point) = K,
  K = 2·max d. A cycle in which z has two point neighbours costs at least K − max d more
  than one through start–z (reverse one side to reconnect), so the optimum uses the edge
  start–z and its other edge at z is the constant K: the open path from start.

Example:
    >>> import numpy as np
    >>> square = np.array([[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]])
    >>> round(lkh_tsp(square, closed=True).length, 9)
    4.0
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from airis.core.checks import require_int
from airis.core.tours.base import (
    CycleProblem,
    Tour,
    as_points,
    as_start,
    distance_matrix,
    exact_small,
)
from airis.core.tours.moves import local_search
from airis.errors import AirisError

__all__ = ["SCALE", "LKHSolver", "lkh_matrix", "lkh_tsp"]

#: the largest scaled integer distance handed to LKH
SCALE = 1_000_000


def _elkai():
    try:
        import elkai
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise AirisError("lkh_tsp needs elkai (LKH-3): pip install elkai") from exc
    return elkai


def lkh_matrix(points: np.ndarray, start: np.ndarray | None, closed: bool) -> np.ndarray:
    """The float matrix of the symmetric TSP that models the case (see the module text).

    Rows/columns: the N points, then the start (if given), then the dummy (if open).
    """
    nodes = points if start is None else np.vstack([points, start])
    d = distance_matrix(nodes)
    if closed:
        return d
    n = len(points)
    m = len(d) + 1
    d2 = np.zeros((m, m))
    d2[:-1, :-1] = d
    if start is not None:
        d2[-1, :n] = d2[:n, -1] = 2.0 * max(float(d.max()), 1e-12)  # K
    return d2


def _order_from_cycle(
    cycle: np.ndarray, n: int, m: int, has_start: bool, closed: bool
) -> np.ndarray:
    """The visiting order of the points from an LKH cycle over the nodes of
    :func:`lkh_matrix` (robust to a heuristic cycle that misses the forced edge)."""
    c = np.asarray(cycle, dtype=np.intp)
    if closed and not has_start:
        return c
    if closed:  # rotate to the start, drop it
        return np.roll(c, -int(np.flatnonzero(c == n)[0]))[1:]
    z = m - 1
    c = np.roll(c, -int(np.flatnonzero(c == z)[0]))[1:]  # z removed: a path over the rest
    if not has_start:
        return c
    i = int(np.flatnonzero(c == n)[0])  # the start: at an end of the path when LKH kept z-start
    if i == 0:
        return c[1:]
    if i == len(c) - 1:
        return c[:-1][::-1].copy()
    return np.concatenate([c[i + 1 :], c[:i][::-1]])  # a heuristic miss: the polish repairs


def lkh_tsp(
    points: np.ndarray,
    *,
    start: np.ndarray | None = None,
    closed: bool = False,
    runs: int = 1,
    polish: bool = True,
) -> Tour:
    """LKH-3's tour of the points (elkai).

    Args:
        points: (N, 2|3) points [any length unit].
        start: optional fixed start point (not part of the order).
        closed: tour (back to ``start`` or the first point) or open path (default).
        runs: LKH runs (elkai's ``runs``; each run is a full LKH search).
        polish: 2-opt + Or-opt on the float distances afterwards (never longer).

    Returns:
        The :class:`~airis.core.tours.base.Tour` (``history`` empty).
    """
    require_int("runs", runs, lo=1)
    p = as_points(points)
    s = as_start(start, p.shape[1])
    n = len(p)
    prob = CycleProblem(p, s, closed)
    if n <= 3:
        return exact_small(prob, n)
    d = lkh_matrix(p, s, closed)
    scale = SCALE / max(float(d.max()), 1e-300)
    di = np.rint(d * scale).astype(np.int64)
    di = np.minimum(di, di.T)  # exactly symmetric: elkai then solves a TSP, not an ATSP
    cycle = _elkai().DistanceMatrix(di.tolist()).solve_tsp(runs=runs)
    cycle = cycle[:-1] if len(cycle) > 1 and cycle[0] == cycle[-1] else cycle
    order = _order_from_cycle(np.asarray(cycle), n, len(d), s is not None, closed)
    if polish:
        order = prob.from_cycle(local_search(prob.D, prob.to_cycle(order), prob.neighbours(10)))
    return Tour(order, float(prob.lengths(order[None])[0]), np.empty(0))


@dataclass(frozen=True)
class LKHSolver:
    """:func:`lkh_tsp` as a :class:`~airis.core.tours.base.TourSolver` (LKH stops by its own
    rule: ``time_limit_s`` is ignored; LKH's seed is fixed, so is ``seed``).

    Attributes:
        runs: LKH runs per call.
        polish: 2-opt + Or-opt afterwards.
    """

    runs: int = 1
    polish: bool = True
    name: str = "lkh"

    def __post_init__(self) -> None:
        require_int("runs", self.runs, lo=1)

    def __call__(
        self,
        points: np.ndarray,
        *,
        time_limit_s: float | None = None,
        seed: int = 0,
        start: np.ndarray | None = None,
        closed: bool = False,
    ) -> Tour:
        return lkh_tsp(points, start=start, closed=closed, runs=self.runs, polish=self.polish)

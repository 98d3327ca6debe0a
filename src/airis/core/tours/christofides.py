"""Christofides' 3/2 approximation of the travelling salesman problem (paper 02, Engemann et
al., Sec. 2.3.3, Algorithm 2), optionally improved by 2-opt + Or-opt.

Algorithm 2 on the complete graph of the points with Euclidean edge weights (ERRATA 02: the
cost function Ω is not given; Euclidean presumed), through ``networkx``:

1. a root node r (the fixed ``start`` when given, else point 0);
2. the minimum spanning tree T by Prim from r (``networkx.minimum_spanning_tree``,
   ``algorithm="prim"``);
3. the minimum-weight perfect matching m of T's odd-degree nodes (``min_weight_matching``,
   an exact blossom matching in place of the paper's Blossom V);
4. T + m has even degrees only: its Euler circuit Γ (``eulerian_circuit``);
5. the Hamiltonian cycle H is Γ with repeated nodes skipped (shortcutting).

Steps 3-5 are ``networkx.algorithms.approximation.christofides`` with the Prim tree of
step 2. On metric instances (Euclidean points are) the closed tour is at most 3/2 of the
optimum.

Open paths (not in the paper; :mod:`~airis.core.tours.base`'s path model): the closed
Christofides cycle through the points (and ``start``) is cut at its longest edge (with a
``start``: at the longer of start's two edges). This keeps the cycle's order but carries no
3/2 guarantee for the path. ``improve=True`` then runs the shared 2-opt + Or-opt local
search (:mod:`~airis.core.tours.moves`) on the actual problem, which never lengthens it,
optionally followed by ``kicks`` iterated-local-search steps (double bridge + repair, kept
when not longer; not in the paper, seeded).

The matching is networkx's pure-Python blossom (O(n³)): a few hundred points take seconds.

Example:
    >>> import numpy as np
    >>> square = np.array([[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]])
    >>> christofides_tsp(square, closed=True).length
    4.0
"""

from __future__ import annotations

from dataclasses import dataclass

import networkx as nx
import numpy as np

from airis.core.checks import require_int
from airis.core.tours.base import CycleProblem, Tour, as_points, as_start, exact_small
from airis.core.tours.moves import iterated_local_search

__all__ = ["ChristofidesSolver", "christofides_cycle", "christofides_tsp"]


def christofides_cycle(D: np.ndarray, root: int = 0) -> np.ndarray:
    """Algorithm 2 on the complete graph with edge weights ``D``: a Hamiltonian cycle.

    Args:
        D: (M, M) symmetric distances, M >= 3 (metric for the 3/2 bound).
        root: the root node r of Prim's minimum spanning tree (Algorithm 2, line 2).

    Returns:
        (M,) the nodes in cycle order, starting at ``root`` (the closing edge back to the
        first node is implied).
    """
    m = len(D)
    G = nx.Graph()
    G.add_nodes_from(range(m))
    # every pair explicitly: a zero distance (duplicate points) is still an edge
    iu, ju = np.triu_indices(m, 1)
    G.add_weighted_edges_from(zip(iu.tolist(), ju.tolist(), D[iu, ju].tolist(), strict=True))
    tree = nx.minimum_spanning_tree(G, algorithm="prim")  # line 3 (Prim; unique up to ties)
    cycle = nx.algorithms.approximation.christofides(G, tree=tree)  # lines 4-7
    c = np.asarray(cycle[:-1], dtype=np.intp)
    return np.roll(c, -int(np.flatnonzero(c == root)[0]))


def _cut(D: np.ndarray, cycle: np.ndarray, n: int, has_start: bool) -> np.ndarray:
    """The open path of a cycle through the points (node ``n`` = start when given)."""
    if has_start:  # cycle starts at the start node n: drop the longer of its two edges
        c = cycle[1:]
        return c if D[n, c[-1]] >= D[n, c[0]] else c[::-1].copy()
    nxt = np.roll(cycle, -1)
    k = int(np.argmax(D[cycle, nxt]))  # longest edge cycle[k] -> cycle[k + 1]
    return np.roll(cycle, -(k + 1))


def christofides_tsp(
    points: np.ndarray,
    *,
    start: np.ndarray | None = None,
    closed: bool = False,
    improve: bool = False,
    neighbours: int | None = 10,
    kicks: int = 0,
    seed: int = 0,
) -> Tour:
    """Christofides' tour (Algorithm 2), optionally improved by 2-opt + Or-opt.

    Args:
        points: (N, 2|3) points [any length unit].
        start: optional fixed start point (the root r; not part of the order).
        closed: tour (back to ``start`` or the first point) or open path (default).
        improve: run the 2-opt + Or-opt local search on the result (never longer).
        neighbours: candidate edges per point of the local search (None: all).
        kicks: with ``improve``, iterated-local-search steps after it (localized double
            bridge + repair, kept when not longer; 0: the local search alone).
        seed: seed of the kicks' random generator.

    Returns:
        The :class:`~airis.core.tours.base.Tour` (``history`` empty).
    """
    require_int("kicks", kicks, lo=0)
    p = as_points(points)
    s = as_start(start, p.shape[1])
    n = len(p)
    prob = CycleProblem(p, s, closed)
    if n <= 3:
        return exact_small(prob, n)
    nodes = p if s is None else np.vstack([p, s])
    D = prob.D[: len(nodes), : len(nodes)]  # the metric part: points (and start)
    cycle = christofides_cycle(D, root=n if s is not None else 0)
    if closed:
        order = cycle[1:] if s is not None else cycle
    else:
        order = _cut(D, cycle, n, s is not None)
    if improve:  # 2-opt + Or-opt (+ kicks)
        nbr = prob.neighbours(neighbours)
        order = iterated_local_search(prob, order, nbr, kicks, np.random.default_rng(seed))
    return Tour(order, float(prob.lengths(order[None])[0]), np.empty(0))


@dataclass(frozen=True)
class ChristofidesSolver:
    """:func:`christofides_tsp` as a :class:`~airis.core.tours.base.TourSolver` (no time
    budget: ``time_limit_s`` is ignored; ``seed`` seeds the kicks).

    Attributes:
        improve: add the 2-opt + Or-opt local search (``"christofides+2opt"``).
        neighbours: candidate edges per point of the local search.
        kicks: with ``improve``, iterated-local-search steps after the local search. The
            default 200 brings the tour within 2 % of LKH on the inspection's waypoint
            grids (100-300 points, well under a second); 0 is the local search alone.
    """

    improve: bool = False
    neighbours: int | None = 10
    kicks: int = 200

    def __post_init__(self) -> None:
        require_int("kicks", self.kicks, lo=0)

    @property
    def name(self) -> str:
        """``"christofides"`` or ``"christofides+2opt"``."""
        return "christofides+2opt" if self.improve else "christofides"

    def __call__(
        self,
        points: np.ndarray,
        *,
        time_limit_s: float | None = None,
        seed: int = 0,
        start: np.ndarray | None = None,
        closed: bool = False,
    ) -> Tour:
        return christofides_tsp(
            points,
            start=start,
            closed=closed,
            improve=self.improve,
            neighbours=self.neighbours,
            kicks=self.kicks,
            seed=seed,
        )

"""The exact tour for small point sets: the Held–Karp dynamic programme, the oracle that the
heuristics are checked against (paper 02's "Christofides ≤ 1.5× the exact tour"; issue 13
names python-tsp's exact DP, which cannot be installed beside networkx 3, so this is the
same DP written out).

Held & Karp (1962): with a root node r and the other nodes F (|F| = m), the shortest path
from r through the subset S ⊆ F ending at j ∈ S is

    C(S, j) = min_{k ∈ S∖{j}} C(S∖{j}, k) + d(k, j),        C({j}, j) = d(r, j),

and the optimum is min_j C(F, j) + d(j, r). It is exact (no heuristic step): O(2^m·m²)
time, O(2^m·m) memory, vectorised over the subsets of one size with numpy. The path model
of :mod:`~airis.core.tours.base` picks r and the end costs:

* closed, no start: r = point 0, F = the other points;
* fixed ``start``: r = start, F = all points; the closing edge d(j, r) only if closed;
* open, no start: a free root at distance 0 from every point, F = all points.

Example:
    >>> import numpy as np
    >>> square = np.array([[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]])
    >>> held_karp_tsp(square, closed=True).length, held_karp_tsp(square).length
    (4.0, 3.0)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from airis.core.tours.base import CycleProblem, Tour, as_points, as_start
from airis.errors import InputError

__all__ = ["MAX_POINTS", "HeldKarpSolver", "held_karp", "held_karp_tsp"]

#: the most points :func:`held_karp_tsp` accepts (2^12·12 table entries)
MAX_POINTS = 12


def held_karp(D: np.ndarray, init: np.ndarray, close: np.ndarray) -> tuple[np.ndarray, float]:
    """The Held–Karp DP over the nodes of ``D`` from a root outside them.

    Args:
        D: (m, m) distances between the free nodes, m >= 1.
        init: (m,) cost of the first edge, root → j.
        close: (m,) cost of the last edge, j → root (zeros for an open path).

    Returns:
        The optimal order of the m nodes and its cost (first + inner + last edges).
    """
    m = len(D)
    full = (1 << m) - 1
    C = np.full((1 << m, m), np.inf)
    parent = np.full((1 << m, m), -1, dtype=np.int8)
    bits = 1 << np.arange(m)
    C[bits, np.arange(m)] = init  # C({j}, j) = d(r, j)
    subsets = np.arange(1 << m)
    size = np.zeros(1 << m, dtype=np.intp)
    for b in bits:
        size += (subsets & b) != 0
    for k in range(2, m + 1):
        S = subsets[size == k]
        for j in range(m):
            Sj = S[(S & bits[j]) != 0]
            prev = C[Sj ^ bits[j]] + D[:, j]  # C(S∖{j}, k) + d(k, j); inf where k ∉ S∖{j}
            best = np.argmin(prev, axis=1)
            C[Sj, j] = prev[np.arange(len(Sj)), best]
            parent[Sj, j] = best
    total = C[full] + close
    j = int(np.argmin(total))
    cost = float(total[j])
    order = np.empty(m, dtype=np.intp)
    S = full
    for pos in range(m - 1, -1, -1):  # walk the parents back from the last node
        order[pos] = j
        j, S = int(parent[S, j]), S ^ (1 << j)
    return order, cost


def held_karp_tsp(
    points: np.ndarray, *, start: np.ndarray | None = None, closed: bool = False
) -> Tour:
    """The exact shortest tour or path through at most :data:`MAX_POINTS` points.

    Args:
        points: (N, 2|3) points, N <= 12 [any length unit].
        start: optional fixed start point (not part of the order).
        closed: tour (back to ``start`` or the first point) or open path (default).

    Returns:
        The optimal :class:`~airis.core.tours.base.Tour` (``history`` empty).

    Raises:
        InputError: more than :data:`MAX_POINTS` points.
    """
    p = as_points(points)
    s = as_start(start, p.shape[1])
    n = len(p)
    if n > MAX_POINTS:
        raise InputError(
            f"the exact tour takes at most {MAX_POINTS} points, got {n}", param="points"
        )
    prob = CycleProblem(p, s, closed)
    D = prob.D_points
    if s is not None:
        d0 = prob.d_start
        order, _ = held_karp(D, d0, d0 if closed else np.zeros(n))
    elif closed:
        if n == 1:
            order = np.zeros(1, dtype=np.intp)
        else:
            sub, _ = held_karp(D[1:, 1:], D[0, 1:], D[1:, 0])
            order = np.concatenate([[0], sub + 1]).astype(np.intp)
    else:
        order, _ = held_karp(D, np.zeros(n), np.zeros(n))
    return Tour(order, float(prob.lengths(order[None])[0]), np.empty(0))


@dataclass(frozen=True)
class HeldKarpSolver:
    """:func:`held_karp_tsp` as a :class:`~airis.core.tours.base.TourSolver` (exact and
    deterministic: ``time_limit_s`` and ``seed`` are ignored)."""

    name: str = "exact"

    def __call__(
        self,
        points: np.ndarray,
        *,
        time_limit_s: float | None = None,
        seed: int = 0,
        start: np.ndarray | None = None,
        closed: bool = False,
    ) -> Tour:
        return held_karp_tsp(points, start=start, closed=closed)

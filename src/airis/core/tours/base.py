"""What every travelling-salesman solver shares: the protocol, :class:`Tour`, the path
model and the tour length.

Users visit every point of a set once with Euclidean weights: paper 04's spray order
inside a platform zone (Wang et al., Sec. 5.2.2 (2)) and paper 02's waypoint tour of a
scan subsegment (Engemann et al., Sec. 2.3.3, Algorithm 2). Every solver family (here:
:mod:`~airis.core.tours.nn2opt`, :mod:`~airis.core.tours.christofides`,
:mod:`~airis.core.tours.lkh`, :mod:`~airis.core.tours.exact`; paper 04's GA and OR-Tools
live in :mod:`airis.painting.tours`) offers one :class:`TourSolver`:
``solver(points, *, time_limit_s=None, seed=0, start=None, closed=False) -> Tour``.

Path model: paper 04 sums the distances between consecutive points and returns the arm to
its origin between zones, so the default is an *open* path (``closed=False``), optionally
from a fixed ``start`` point that is not itself part of the permutation; ``closed=True``
gives a tour (back to ``start``, or a cycle through the points: paper 02's Hamiltonian
cycle). :class:`CycleProblem` turns every case into a cycle for the local search.

Example:
    >>> import numpy as np
    >>> pts = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 4.0]])
    >>> tour_length(pts, [0, 1, 2]), tour_length(pts, [0, 1, 2], closed=True)
    (7.0, 12.0)
"""

from __future__ import annotations

import itertools
from typing import NamedTuple, Protocol

import numpy as np

from airis.errors import InputError

#: forces the fixed start next to the open path's free end (see :class:`CycleProblem`)
BIG = 1e9


class Tour(NamedTuple):
    """A visiting order of the points.

    Attributes:
        order: (N,) indices into the points, in visiting order (after ``start``).
        length: path length [units of the points: mm in painting, m in inspection].
        history: best length per generation of a GA (empty for other solvers).
    """

    order: np.ndarray
    length: float
    history: np.ndarray


class TourSolver(Protocol):
    """One solver family behind one signature: points -> visiting order.

    Family options (a GA's population, the LKH runs) are the solver object's
    fields; the call takes what every family shares.
    """

    #: the name of the family (``"2opt"``, ``"christofides"``, ``"lkh"``, ...)
    name: str

    def __call__(
        self,
        points: np.ndarray,
        *,
        time_limit_s: float | None = None,
        seed: int = 0,
        start: np.ndarray | None = None,
        closed: bool = False,
    ) -> Tour:
        """The order of ``points`` (N, 2|3).

        Args:
            points: the points of one zone.
            time_limit_s: wall-time budget [s] (None: the family's own stop rule).
            seed: seed of the solver's random generator (ignored by deterministic ones).
            start: optional fixed start point (not part of the order).
            closed: tour or open path (default).
        """
        ...


def as_points(points: np.ndarray) -> np.ndarray:
    """``points`` as a finite (N, 2|3) float array, N >= 1."""
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] not in (2, 3):
        raise InputError(f"points must have shape (N, 2) or (N, 3), got {p.shape}")
    if len(p) == 0:
        raise InputError("points must not be empty")
    if not np.all(np.isfinite(p)):
        raise InputError("points must be finite")
    return p


def as_start(start: np.ndarray | None, dim: int) -> np.ndarray | None:
    """``start`` as a finite point of dimension ``dim`` (None stays None)."""
    if start is None:
        return None
    s = np.asarray(start, dtype=float).reshape(-1)
    if s.shape != (dim,) or not np.all(np.isfinite(s)):
        raise InputError(f"start must be a finite point of dimension {dim}, got {s.tolist()}")
    return s


def distance_matrix(points: np.ndarray) -> np.ndarray:
    """(N, N) Euclidean distances between the points (paper 04 Sec. 5.2.2 (2), paper 02
    Algorithm 2's cost function Ω, Euclidean by ERRATA 02)."""
    p = np.asarray(points, dtype=float)
    diff = p[:, None, :] - p[None, :, :]
    return np.sqrt(np.einsum("ijk,ijk->ij", diff, diff))


def tour_length(
    points: np.ndarray,
    order: np.ndarray,
    closed: bool = False,
    start: np.ndarray | None = None,
) -> float:
    """Length of visiting ``points[order]`` (from ``start`` if given, back if ``closed``).

    Args:
        points: (N, 2|3) points.
        order: (N,) visiting order.
        closed: return to ``start`` (or to the first point when ``start`` is None).
        start: optional fixed start point, not part of ``order``.
    """
    p = as_points(points)
    s = as_start(start, p.shape[1])
    seq = p[np.asarray(order, dtype=np.intp)]
    if s is not None:
        seq = np.vstack([s, seq])
    if closed:
        seq = np.vstack([seq, seq[:1]])
    return float(np.linalg.norm(np.diff(seq, axis=0), axis=1).sum())


class CycleProblem:
    """Distances of the points plus the start/dummy nodes that make every case a cycle.

    Node ``n`` is ``start`` when given; for an open path a last dummy node ``z`` at zero
    distance from all nodes closes the cycle. With both, the edge (start, z) costs −BIG
    so that no improving move ever breaks it: the cycle is start → path → z → start.
    """

    def __init__(self, points: np.ndarray, start: np.ndarray | None, closed: bool):
        self.points = points
        self.n = len(points)
        self.closed = closed
        self.has_start = start is not None
        nodes = points if start is None else np.vstack([points, start])
        d = distance_matrix(nodes)
        self.s = self.n if self.has_start else -1
        self.z = -1
        if not closed:
            m = len(d) + 1
            d2 = np.zeros((m, m))
            d2[:-1, :-1] = d
            self.z = m - 1
            if self.has_start:
                d2[self.s, self.z] = d2[self.z, self.s] = -BIG
            d = d2
        self.D = d
        self.m = len(d)
        self.D_points = d[: self.n, : self.n]
        self.d_start = d[self.s, : self.n] if self.has_start else None

    def lengths(self, pop: np.ndarray) -> np.ndarray:
        """Path lengths of a population (P, n) of permutations, one numpy expression."""
        tot = self.D_points[pop[:, :-1], pop[:, 1:]].sum(axis=1)
        if self.has_start:
            tot = tot + self.d_start[pop[:, 0]]
            if self.closed:
                tot = tot + self.d_start[pop[:, -1]]
        elif self.closed:
            tot = tot + self.D_points[pop[:, -1], pop[:, 0]]
        return tot

    def to_cycle(self, order: np.ndarray) -> np.ndarray:
        parts = ([[self.s]] if self.has_start else []) + [order]
        if not self.closed:
            parts.append([self.z])
        return np.concatenate(parts).astype(np.intp)

    def from_cycle(self, cycle: np.ndarray) -> np.ndarray:
        c = np.asarray(cycle, dtype=np.intp)
        if self.has_start:
            c = np.roll(c, -int(np.flatnonzero(c == self.s)[0]))
            if not self.closed and c[1] == self.z:
                c = np.concatenate([c[:1], c[:0:-1]])
            c = c[1:]
            return c[:-1] if not self.closed else c
        if not self.closed:
            c = np.roll(c, -int(np.flatnonzero(c == self.z)[0]) - 1)
            return c[:-1]
        return c

    def neighbours(self, k: int | None) -> np.ndarray:
        d = self.D.copy()
        np.fill_diagonal(d, np.inf)
        kk = self.m - 1 if k is None else min(k, self.m - 1)
        return np.argsort(d, axis=1, kind="stable")[:, :kk]


def check_order(order: np.ndarray, n: int) -> np.ndarray:
    """``order`` as an index array, checked to be a permutation of 0..n-1."""
    o = np.asarray(order, dtype=np.intp)
    if o.shape != (n,) or not np.array_equal(np.sort(o), np.arange(n)):
        raise InputError(f"order must be a permutation of 0..{n - 1}")
    return o


def exact_small(prob: CycleProblem, n: int) -> Tour:
    """Exact answer for n ≤ 3 points by enumeration."""
    perms = np.array(list(itertools.permutations(range(n))), dtype=np.intp)
    lengths = prob.lengths(perms)
    i = int(np.argmin(lengths))
    return Tour(perms[i].copy(), float(lengths[i]), np.empty(0))

"""Spray-sequence TSP inside one platform zone (paper 04, Wang et al., Sec. 5.2).

The arm visits every target point of its zone once; the order is a travelling-salesman
problem with Euclidean weights (Sec. 5.2.2 (2)). Solvers:

* :func:`ga_tsp`, the paper's genetic algorithm (Sec. 5.2.2, Figs. 17-20): permutation
  chromosomes, fitness ``f = N / length``, elitism plus roulette-wheel selection (Fig. 18),
  order crossover on the non-elite individuals with probability ``P_c``
  (:func:`order_crossover`, Fig. 19) and inversion mutation with the adaptive rate of
  Eq. 31 (Fig. 20). All operators act on the whole population with numpy.
* :func:`ortools_tsp`, the strong reference: OR-Tools routing with guided local search.
* :func:`nn_2opt_tsp`, nearest neighbour then 2-opt (and Or-opt) local search.

Path model: the paper sums the distances between consecutive points and returns the arm
to its origin between zones, so the default is an *open* path (``closed=False``),
optionally from a fixed ``start`` point that is not itself part of the permutation;
``closed=True`` gives a tour (back to ``start``, or a cycle through the points).

Choices where the paper is silent:

* Fig. 18 normalises "the distribution function" with min-max scaling; we read this as
  min-max scaling of the fitness before the roulette (``selection="minmax"``, the worst
  individual is never drawn), with plain fitness-proportional roulette as the option.
* Fig. 20 step 3 tests ``P > P_c``; it must be ``P > P_m`` (Eq. 31). Eq. 31's ``f`` is the
  individual's fitness after crossover. Cut points are uniform, ``start ≤ end``.
* The paper's OX fills the free positions left to right in the other parent's order
  (its worked example), not from the second cut as in Davis' OX; we follow the paper.
* The paper's GA (population 5000, 25 000 generations: :meth:`GAOptions.paper`) is far
  too slow for a 60 s pipeline and pure GA tours stay well above the optimum in a few
  seconds. The default GA is therefore *memetic*: the initial population holds locally
  optimal tours (nearest neighbour + 2-opt/Or-opt, then perturbed), every offspring of
  crossover and mutation is improved by the same local search (restarted only from the
  nodes whose edges the operators changed), each generation ends with a few
  iterated-local-search kicks on the best individual (``elite_kicks``), and the run
  stops at ``time_limit_s`` (``generations`` is only a cap). :meth:`GAOptions.pure` is
  the paper's operators alone with random initialisation.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, replace
from typing import Literal, NamedTuple

import numpy as np

from airis.errors import InputError

__all__ = [
    "GAOptions",
    "Tour",
    "distance_matrix",
    "ga_tsp",
    "inversion_mutation",
    "nearest_neighbour",
    "nn_2opt_tsp",
    "order_crossover",
    "ortools_tsp",
    "tour_length",
    "two_opt",
]

logger = logging.getLogger(__name__)

_BIG = 1e9  # forces the fixed start next to the open path's free end (see _Problem)


class Tour(NamedTuple):
    """A visiting order of the points.

    Attributes:
        order: (N,) indices into the points, in visiting order (after ``start``).
        length: path length [units of the points, mm in airis].
        history: best length per GA generation (empty for other solvers).
    """

    order: np.ndarray
    length: float
    history: np.ndarray


def _as_points(points: np.ndarray) -> np.ndarray:
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] not in (2, 3):
        raise InputError(f"points must have shape (N, 2) or (N, 3), got {p.shape}")
    if len(p) == 0:
        raise InputError("points must not be empty")
    if not np.all(np.isfinite(p)):
        raise InputError("points must be finite")
    return p


def _as_start(start: np.ndarray | None, dim: int) -> np.ndarray | None:
    if start is None:
        return None
    s = np.asarray(start, dtype=float).reshape(-1)
    if s.shape != (dim,) or not np.all(np.isfinite(s)):
        raise InputError(f"start must be a finite point of dimension {dim}, got {s.tolist()}")
    return s


def distance_matrix(points: np.ndarray) -> np.ndarray:
    """(N, N) Euclidean distances between the points (Sec. 5.2.2 (2))."""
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
    p = _as_points(points)
    s = _as_start(start, p.shape[1])
    seq = p[np.asarray(order, dtype=np.intp)]
    if s is not None:
        seq = np.vstack([s, seq])
    if closed:
        seq = np.vstack([seq, seq[:1]])
    return float(np.linalg.norm(np.diff(seq, axis=0), axis=1).sum())


class _Problem:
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
                d2[self.s, self.z] = d2[self.z, self.s] = -_BIG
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


# ------------------------------------------------------------------ local search


def _ls_fast(D, t, nbr, queue, tol, or_opt=True):
    """First-improvement 2-opt + Or-opt on the cycle ``t`` (a list, changed in place).

    Scalar Python with neighbour lists and a queue of active nodes ("don't-look bits"):
    a node leaves the queue when none of its moves improves, and the end nodes of every
    changed edge re-enter it. Moves from node ``a`` (``nbr[a]`` sorted by distance, the
    scan stops once the new edge at ``a`` is no shorter than the one it replaces):

    * 2-opt in both tour directions (new edge (a, c), c a neighbour of a);
    * Or-opt: the segment of 1-3 nodes that starts at ``a`` (going forward or backward)
      is re-inserted next to a neighbour ``c`` of ``a``, on either side of ``c`` and in
      either orientation (a segment insertion with or without reversal, "or-2opt").

    Every move is applied as one to three 2-opt reversals, each of the shorter side, so
    a move costs O(min(k, m − k)) list operations.
    """
    m = len(t)
    pos = [0] * m
    for k, v in enumerate(t):
        pos[v] = k
    d = memoryview(D)
    inq = [False] * m
    q = []
    for v in queue:
        if not inq[v]:
            inq[v] = True
            q.append(v)

    def rev(i, j):  # reverse forward positions i..j (cyclic)
        L = (j - i) % m + 1
        if 2 * L > m:
            i, j = (j + 1) % m, (i - 1) % m
            L = m - L
        if i <= j:
            seg = t[i : j + 1]
            seg.reverse()
            t[i : j + 1] = seg
            for k in range(i, j + 1):
                pos[t[k]] = k
        else:
            for _ in range(L // 2):
                a, b = t[i], t[j]
                t[i], t[j] = b, a
                pos[b], pos[a] = i, j
                i = i + 1 if i + 1 < m else 0
                j = j - 1 if j > 0 else m - 1

    def make(x, y, z, w):  # path x y ... z w -> edges (x,z), (y,w)
        if t[(pos[x] + 1) % m] == y:
            rev(pos[y], pos[z])
        else:
            rev(pos[z], pos[y])

    def push(*vs):
        for v in vs:
            if not inq[v]:
                inq[v] = True
                q.append(v)

    qi = 0
    while qi < len(q):
        a = q[qi]
        qi += 1
        inq[a] = False
        if qi > 4096:
            del q[:qi]
            qi = 0
        improved = True
        while improved:
            improved = False
            pa = pos[a]
            na = nbr[a]
            # 2-opt, both directions
            for step in (1, -1):
                b = t[(pa + step) % m]
                dab = d[a, b]
                for c in na:
                    g1 = dab - d[a, c]
                    if g1 <= tol:
                        break
                    pc = pos[c]
                    e = t[(pc + step) % m]
                    if c == b or e == a:
                        continue
                    delta = g1 + d[c, e] - d[b, e]
                    if delta > tol:
                        if step == 1:
                            make(a, b, c, e)
                        else:
                            make(c, e, a, b)
                        push(a, b, c, e)
                        improved = True
                        break
                if improved:
                    break
            if improved or not or_opt:
                continue
            # Or-opt: segment s1=a .. sL (going `step`), moved next to a neighbour c of a
            for step in (1, -1):
                p = t[(pa - step) % m]
                sl = a
                for L in (1, 2, 3):
                    if L > 1:
                        sl = t[(pa + step * (L - 1)) % m]
                    nx = t[(pa + step * L) % m]
                    if nx == p or m < L + 3:
                        break
                    g = d[p, a] + d[sl, nx] - d[p, nx]
                    if g <= tol:
                        continue
                    for c in na:
                        g1 = g - d[c, a]
                        if g1 <= tol:
                            break
                        pc = pos[c]
                        if (pc - pa) * step % m < L:  # c inside the segment
                            continue
                        for e in (t[(pc + 1) % m], t[(pc - 1) % m]):
                            if (pos[e] - pa) * step % m < L:
                                continue
                            if g1 - d[sl, e] + d[c, e] > tol:
                                if step == 1:
                                    f, l, P, N = a, sl, p, nx
                                else:
                                    f, l, P, N = sl, a, nx, p
                                if t[(pos[c] + 1) % m] == e:
                                    u, v = c, e
                                else:
                                    u, v = e, c
                                if u == N or v == P:
                                    continue
                                make(P, f, u, v)
                                make(P, u, N, l)
                                if L > 1 and not (u == c) == (l == a):
                                    make(u, l, f, v)
                                push(p, nx, a, sl, c, e)
                                improved = True
                                break
                        if improved:
                            break
                    if improved:
                        break
                if improved:
                    break
    return t


def _local_search(
    D: np.ndarray,
    cycle: np.ndarray,
    nbr: np.ndarray | list,
    or_opt: bool = True,
    active: np.ndarray | None = None,
) -> np.ndarray:
    """2-opt (+ Or-opt) local search on a cycle with neighbour lists (:func:`_ls_fast`).

    ``active`` (bool per node, default all) are the nodes queued first; the search then
    follows the changed edges only, so repairing a local perturbation is cheap.
    """
    t = [int(v) for v in cycle]
    m = len(t)
    if m < 4:
        return np.array(t, dtype=np.intp)
    tol = 1e-9 * max(float(np.abs(D[D > -_BIG / 2]).max(initial=1.0)), 1.0)
    nb = nbr if isinstance(nbr, list) else nbr.tolist()
    queue = t if active is None else [int(v) for v in np.flatnonzero(active)]
    return np.array(_ls_fast(D, t, nb, queue, tol, or_opt), dtype=np.intp)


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
    p = _as_points(points)
    prob = _Problem(p, _as_start(start, p.shape[1]), closed)
    o = _check_order(order, len(p))
    cyc = _local_search(prob.D, prob.to_cycle(o), prob.neighbours(neighbours), or_opt)
    return prob.from_cycle(cyc)


def _check_order(order: np.ndarray, n: int) -> np.ndarray:
    o = np.asarray(order, dtype=np.intp)
    if o.shape != (n,) or not np.array_equal(np.sort(o), np.arange(n)):
        raise InputError(f"order must be a permutation of 0..{n - 1}")
    return o


def nearest_neighbour(points: np.ndarray, start: np.ndarray | None = None) -> np.ndarray:
    """Nearest-neighbour order: from ``start`` (or from point 0) always to the closest.

    Args:
        points: (N, 2|3) points.
        start: optional start point; the first visited point is the one nearest to it.

    Returns:
        (N,) visiting order.
    """
    p = _as_points(points)
    s = _as_start(start, p.shape[1])
    return _nn_order(distance_matrix(p), 0 if s is None else None, p, s)


def _nn_order(
    D: np.ndarray, first: int | None, p: np.ndarray | None = None, s: np.ndarray | None = None
) -> np.ndarray:
    n = len(D)
    if first is None:
        first = int(np.argmin(np.linalg.norm(p - s, axis=1)))
    order = np.empty(n, dtype=np.intp)
    free = np.ones(n, dtype=bool)
    cur = first
    for k in range(n):
        order[k] = cur
        free[cur] = False
        if k + 1 < n:
            row = np.where(free, D[cur], np.inf)
            cur = int(np.argmin(row))
    return order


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
    p = _as_points(points)
    s = _as_start(start, p.shape[1])
    prob = _Problem(p, s, closed)
    o = _nn_order(prob.D_points, 0 if s is None else None, p, s)
    cyc = _local_search(prob.D, prob.to_cycle(o), prob.neighbours(neighbours), or_opt)
    order = prob.from_cycle(cyc)
    return Tour(order, float(prob.lengths(order[None])[0]), np.empty(0))


# ------------------------------------------------------------------ genetic algorithm


@dataclass(frozen=True)
class GAOptions:
    """Options of :func:`ga_tsp`.

    Attributes:
        population: individuals per generation (paper: 5000).
        generations: maximum number of generations (paper: 25 000); the default is
            large so that ``time_limit_s`` is the stop that counts.
        elite: best individuals copied unchanged (the paper keeps 1).
        p_crossover: crossover probability ``P_c`` (paper: 0.9).
        k1: Eq. 31 ``K_1``, mutation scale for fitter-than-average individuals (0.15).
        k2: Eq. 31 ``K_2``, mutation rate of the others (0.2).
        selection: roulette weights: ``"minmax"`` min-max scaled fitness (Fig. 18) or
            ``"proportional"`` raw fitness ``N / length``.
        init: ``"random"`` permutations or ``"local"``: nearest-neighbour + local-search
            tours, then perturbed by random double-bridge moves.
        local_search: improve every offspring by 2-opt + Or-opt (memetic GA).
        kick: with ``local_search``, mutated offspring also get a double-bridge move
            (a local search undoes a lone inversion; this is not in the paper).
        polish: improve the final best by 2-opt + Or-opt.
        neighbours: candidate edges per point for the local search.
        elite_kicks: with ``local_search`` and ``kick``, iterated-local-search steps per
            generation on the best individual: localized double bridge, repair by the
            local search from the changed edges only, kept when not longer (memetic
            addition, not in the paper; 0 turns it off).
        time_limit_s: stop after this wall time [s] (None: run all generations).
        seed: seed of the default random generator.
    """

    population: int = 12
    generations: int = 100_000
    elite: int = 1
    p_crossover: float = 0.9
    k1: float = 0.15
    k2: float = 0.2
    selection: Literal["minmax", "proportional"] = "minmax"
    init: Literal["random", "local"] = "local"
    local_search: bool = True
    kick: bool = True
    polish: bool = True
    neighbours: int = 8
    elite_kicks: int = 50
    time_limit_s: float | None = 3.0
    seed: int | None = 0

    def __post_init__(self) -> None:
        if self.population < 2:
            raise InputError(f"population must be at least 2, got {self.population}")
        if self.generations < 0:
            raise InputError(f"generations must be non-negative, got {self.generations}")
        if not 0 <= self.elite < self.population:
            raise InputError(f"elite must lie in [0, population), got {self.elite}")
        for name in ("p_crossover", "k1", "k2"):
            v = getattr(self, name)
            if not 0.0 <= v <= 1.0:
                raise InputError(f"{name} must lie in [0, 1], got {v}")
        if self.selection not in ("minmax", "proportional"):
            raise InputError(
                f"unknown selection {self.selection!r}; choose 'minmax' or 'proportional'"
            )
        if self.init not in ("random", "local"):
            raise InputError(f"unknown init {self.init!r}; choose 'random' or 'local'")
        if self.neighbours < 1:
            raise InputError(f"neighbours must be positive, got {self.neighbours}")
        if self.time_limit_s is not None and not self.time_limit_s > 0:
            raise InputError(f"time_limit_s must be positive, got {self.time_limit_s}")

    @classmethod
    def paper(cls, **changes) -> GAOptions:
        """The paper's setting (Sec. 6.3): 5000 × 25 000, P_c 0.9, K_1 0.15, K_2 0.2, pure."""
        base = cls(
            population=5000,
            generations=25_000,
            init="random",
            local_search=False,
            kick=False,
            polish=False,
            time_limit_s=None,
        )
        return replace(base, **changes)

    @classmethod
    def pure(cls, **changes) -> GAOptions:
        """The paper's operators alone (random start, no local search) at a usable size."""
        base = cls(
            population=200,
            generations=2000,
            init="random",
            local_search=False,
            kick=False,
            polish=False,
            time_limit_s=None,
        )
        return replace(base, **changes)


def order_crossover(
    p1: np.ndarray, p2: np.ndarray, cut1: int, cut2: int
) -> tuple[np.ndarray, np.ndarray]:
    """The paper's order crossover (Fig. 19) of two permutations.

    Offspring 1 keeps ``p1[cut1:cut2]`` in place and fills the other positions, left to
    right, with the remaining genes in ``p2``'s order; offspring 2 likewise with the
    parents swapped. The paper's example (n = 5, 1-based start = 2, end = 3) is
    ``cut1 = 1, cut2 = 3``:

    >>> a, b = order_crossover([1, 2, 3, 4, 5], [5, 4, 3, 2, 1], 1, 3)
    >>> a.tolist(), b.tolist()
    ([5, 2, 3, 4, 1], [1, 4, 3, 2, 5])

    Args:
        p1: (n,) parent 1.
        p2: (n,) parent 2, a permutation of the same genes.
        cut1: first kept position (0-based, inclusive).
        cut2: end of the kept segment (0-based, exclusive).
    """
    a = np.asarray(p1)
    b = np.asarray(p2)
    if a.shape != b.shape or a.ndim != 1 or not np.array_equal(np.sort(a), np.sort(b)):
        raise InputError("parents must be permutations of the same genes")
    if not 0 <= cut1 <= cut2 <= len(a):
        raise InputError(f"cuts must satisfy 0 ≤ cut1 ≤ cut2 ≤ {len(a)}, got {cut1}, {cut2}")
    genes, ia = np.unique(a, return_inverse=True)
    ib = np.searchsorted(genes, b)
    P1, P2 = np.stack([ia, ib]), np.stack([ib, ia])
    c = np.array([cut1, cut1])
    d = np.array([cut2, cut2])
    kids = _ox_batch(P1, P2, c, d)
    return genes[kids[0]], genes[kids[1]]


def _ox_batch(P1: np.ndarray, P2: np.ndarray, c1: np.ndarray, c2: np.ndarray) -> np.ndarray:
    """Vectorized order crossover: row b keeps P1[b, c1:c2], fills from P2[b] (Fig. 19)."""
    B, n = P1.shape
    rows = np.arange(B)[:, None]
    idx = np.arange(n)[None, :]
    seg = (idx >= c1[:, None]) & (idx < c2[:, None])  # (B, n) positions kept from P1
    in_seg = np.zeros((B, n), dtype=bool)
    in_seg[rows, P1] = seg  # genes kept from P1
    keep2 = ~in_seg[rows, P2]  # genes of P2 that fill, in P2's order
    src = np.argsort(~keep2, axis=1, kind="stable")  # fill genes first
    dst = np.argsort(seg, axis=1, kind="stable")  # free positions first
    n_fill = (~seg).sum(axis=1)
    child = np.where(seg, P1, -1)
    valid = idx < n_fill[:, None]
    r = np.broadcast_to(rows, (B, n))
    child[r[valid], dst[valid]] = P2[r[valid], src[valid]]
    return child


def inversion_mutation(order: np.ndarray, start: int, end: int) -> np.ndarray:
    """Fig. 20: reverse the genes from ``start`` to ``end`` (0-based, inclusive)."""
    o = np.array(order)
    if not 0 <= start <= end < len(o):
        raise InputError(f"need 0 ≤ start ≤ end < {len(o)}, got {start}, {end}")
    o[start : end + 1] = o[start : end + 1][::-1]
    return o


def _invert_batch(pop: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Reverses pop[b, lo[b]:hi[b]+1] for every row b (vectorized Fig. 20)."""
    n = pop.shape[1]
    idx = np.arange(n)[None, :]
    inside = (idx >= lo[:, None]) & (idx <= hi[:, None])
    src = np.where(inside, lo[:, None] + hi[:, None] - idx, idx)
    return np.take_along_axis(pop, src, axis=1)


def _random_cuts(rng: np.random.Generator, B: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    ab = rng.integers(0, n, size=(B, 2))
    return ab.min(axis=1), ab.max(axis=1)


def _double_bridge(rng: np.random.Generator, order: np.ndarray, window: int = 50) -> np.ndarray:
    """Double-bridge kick (segments A B C D → A C B D) with its cuts within ``window``."""
    n = len(order)
    if n < 8:
        return rng.permutation(order)
    w = min(window, n - 1)
    lo = int(rng.integers(1, n - w + 1)) if n - w >= 1 else 1
    a, b, c = np.sort(rng.choice(np.arange(lo, min(lo + w, n)), size=3, replace=False))
    return np.concatenate([order[:a], order[b:c], order[a:b], order[c:]])


def _changed_nodes(prob: _Problem, child: np.ndarray, parents: list[np.ndarray]) -> np.ndarray:
    """Nodes of the child's cycle with an edge that none of the parents' cycles has."""
    c = prob.to_cycle(child)
    succ = np.empty(prob.m, dtype=np.intp)
    succ[c] = np.roll(c, -1)
    new = np.ones(prob.m, dtype=bool)
    for par in parents:
        q = prob.to_cycle(par)
        s_q, p_q = np.empty_like(succ), np.empty_like(succ)
        s_q[q], p_q[q] = np.roll(q, -1), np.roll(q, 1)
        new &= (succ != s_q) & (succ != p_q)
    act = new.copy()
    act[succ[new]] = True
    return act


def ga_tsp(
    points: np.ndarray,
    options: GAOptions | None = None,
    rng: np.random.Generator | None = None,
    *,
    start: np.ndarray | None = None,
    closed: bool = False,
) -> Tour:
    """The paper's genetic algorithm for the spray order (Sec. 5.2.2).

    Each generation: fitness ``f = 1 / length`` of the whole population in one numpy
    expression; the ``elite`` best are kept (Fig. 18) and the rest drawn by roulette;
    consecutive pairs of non-elite individuals undergo order crossover with probability
    ``P_c`` (Fig. 19); each non-elite individual is inverted with probability ``P_m`` of
    Eq. 31 (Fig. 20); with ``options.local_search`` the offspring are then improved by
    2-opt + Or-opt (memetic variant, see the module docstring) and the best individual
    gets ``options.elite_kicks`` iterated-local-search steps.

    Args:
        points: (N, 2|3) points of one zone.
        options: GA options; default :class:`GAOptions` ().
        rng: random generator; default ``np.random.default_rng(options.seed)``.
        start: optional fixed start point (not part of the order).
        closed: tour or open path (default).

    Returns:
        The best order found, its length, and the best length per generation.
    """
    opt = GAOptions() if options is None else options
    gen = np.random.default_rng(opt.seed) if rng is None else rng
    p = _as_points(points)
    s = _as_start(start, p.shape[1])
    prob = _Problem(p, s, closed)
    n = len(p)
    if n <= 3:
        return _tiny(prob, n)
    t0 = time.perf_counter()
    nbr = prob.neighbours(opt.neighbours).tolist()
    tol = 1e-9 * max(float(np.abs(prob.D_points).max(initial=1.0)), 1.0)

    def improve(order: np.ndarray, active: np.ndarray | None = None) -> np.ndarray:
        cyc = [int(v) for v in prob.to_cycle(order)]
        queue = cyc if active is None else np.flatnonzero(active).tolist()
        return prob.from_cycle(np.array(_ls_fast(prob.D, cyc, nbr, queue, tol), dtype=np.intp))

    P = opt.population
    if opt.init == "local":
        first = improve(_nn_order(prob.D_points, 0 if s is None else None, p, s))
        pop = [first]
        while len(pop) < P:
            parent = pop[int(gen.integers(len(pop)))]
            kid = _double_bridge(gen, parent)
            pop.append(improve(kid, _changed_nodes(prob, kid, [parent])))
        pop = np.stack(pop)
    else:
        pop = np.argsort(gen.random((P, n)), axis=1)
    lengths = prob.lengths(pop)
    history = [float(lengths.min())]
    n_el = opt.elite
    t_gen = 0.0  # duration of the last generation, so the run ends near the limit
    for _ in range(opt.generations):
        t_g = time.perf_counter()
        if opt.time_limit_s is not None and t_g - t0 + 0.5 * t_gen > opt.time_limit_s:
            break
        # (4) selection: elitism + roulette wheel over the whole population (Fig. 18)
        f = 1.0 / lengths
        rank = np.argsort(lengths, kind="stable")
        elite = pop[rank[:n_el]]
        if opt.selection == "minmax":
            span = f.max() - f.min()
            w = (f - f.min()) / span if span > 0 else np.ones(P)
        else:
            w = f
        cdf = np.cumsum(w)
        cdf /= cdf[-1]
        pick = np.searchsorted(cdf, gen.random(P - n_el), side="right").clip(0, P - 1)
        kids = pop[pick].copy()
        parents = np.stack([pick, pick], axis=1)  # (kid, 2) population indices
        # (5) order crossover of consecutive pairs with probability P_c (Fig. 19)
        n_pair = len(kids) // 2
        if n_pair:
            do = gen.random(n_pair) < opt.p_crossover
            ia = 2 * np.flatnonzero(do)
            if len(ia):
                c1, c2 = _random_cuts(gen, len(ia), n)
                pa, pb = kids[ia], kids[ia + 1]
                kids[ia] = _ox_batch(pa, pb, c1, c2 + 1)
                kids[ia + 1] = _ox_batch(pb, pa, c1, c2 + 1)
                parents[ia, 1] = pick[ia + 1]
                parents[ia + 1, 1] = pick[ia]
        # (6) adaptive inversion mutation, Eq. 31 (Fig. 20)
        fk = 1.0 / prob.lengths(kids)
        f_all = np.concatenate([f[rank[:n_el]], fk])
        f_max, f_avg = f_all.max(), f_all.mean()
        if f_max > f_avg:
            pm = np.where(fk >= f_avg, opt.k1 * (f_max - fk) / (f_max - f_avg), opt.k2)
        else:
            pm = np.full(len(kids), opt.k2)
        mut = np.flatnonzero(gen.random(len(kids)) < pm)
        if len(mut):
            lo, hi = _random_cuts(gen, len(mut), n)
            kids[mut] = _invert_batch(kids[mut], lo, hi)
        if opt.local_search:
            if opt.kick:
                for r in mut:
                    kids[r] = _double_bridge(gen, kids[r])
            kids = np.stack(
                [
                    improve(k, _changed_nodes(prob, k, [pop[parents[r, 0]], pop[parents[r, 1]]]))
                    for r, k in enumerate(kids)
                ]
            )
        pop = np.vstack([elite, kids])
        lengths = prob.lengths(pop)
        if opt.local_search and opt.kick and opt.elite_kicks:
            # iterated local search on the best: localized double bridge + repair, kept
            # when not longer (memetic addition, not in the paper)
            ib = int(np.argmin(lengths))
            cur, cur_len = pop[ib], float(lengths[ib])
            for _ in range(opt.elite_kicks):
                if opt.time_limit_s is not None and time.perf_counter() - t0 > opt.time_limit_s:
                    break
                kid = _double_bridge(gen, cur)
                kid = improve(kid, _changed_nodes(prob, kid, [cur]))
                k_len = float(prob.lengths(kid[None])[0])
                if k_len <= cur_len:
                    cur, cur_len = kid, k_len
            pop[ib], lengths[ib] = cur, cur_len
        t_gen = time.perf_counter() - t_g
        history.append(float(lengths.min()))
    best = pop[int(np.argmin(lengths))]
    if opt.polish:
        best = improve(best)
    length = float(prob.lengths(best[None])[0])
    logger.debug("ga_tsp: n=%d, %d generations, length %.1f", n, len(history) - 1, length)
    return Tour(best.copy(), length, np.array(history))


def _tiny(prob: _Problem, n: int) -> Tour:
    """Exact answer for n ≤ 3 points by enumeration."""
    import itertools

    perms = np.array(list(itertools.permutations(range(n))), dtype=np.intp)
    lengths = prob.lengths(perms)
    i = int(np.argmin(lengths))
    return Tour(perms[i].copy(), float(lengths[i]), np.empty(0))


# ------------------------------------------------------------------ OR-Tools


def ortools_tsp(
    points: np.ndarray,
    time_limit_s: float = 2.0,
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
        raise ImportError("ortools_tsp needs OR-Tools: pip install 'airis[baselines]'") from exc
    if not time_limit_s > 0:
        raise InputError(f"time_limit_s must be positive, got {time_limit_s}")
    p = _as_points(points)
    s = _as_start(start, p.shape[1])
    n = len(p)
    prob = _Problem(p, s, closed)
    if n <= 3:
        return _tiny(prob, n)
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

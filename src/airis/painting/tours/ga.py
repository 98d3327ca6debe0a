"""The paper's genetic algorithm for the spray order (Wang et al., Sec. 5.2.2, Figs. 17-20)
and the memetic local search it uses here.

Permutation chromosomes, fitness ``f = N / length``, elitism plus roulette-wheel
selection (Fig. 18), order crossover on the non-elite individuals with probability
``P_c`` (:func:`order_crossover`, Fig. 19) and inversion mutation with the adaptive rate
of Eq. 31 (Fig. 20). All operators act on the whole population with numpy.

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
  optimal tours (nearest neighbour + 2-opt/Or-opt of :mod:`~airis.core.tours.moves`,
  then perturbed), every offspring of crossover and mutation is improved by the same
  local search (restarted only from the nodes whose edges the operators changed), each
  generation ends with a few iterated-local-search kicks on the best individual
  (``elite_kicks``), and the run stops at ``time_limit_s`` (``generations`` is only a
  cap). :meth:`GAOptions.pure` is the paper's operators alone with random
  initialisation.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np

from airis.core.tours.base import CycleProblem, Tour, as_points, as_start, exact_small
from airis.core.tours.moves import changed_nodes, double_bridge, improve_cycle, nn_order
from airis.errors import InputError

logger = logging.getLogger(__name__)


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
    p = as_points(points)
    s = as_start(start, p.shape[1])
    prob = CycleProblem(p, s, closed)
    n = len(p)
    if n <= 3:
        return exact_small(prob, n)
    t0 = time.perf_counter()
    nbr = prob.neighbours(opt.neighbours).tolist()
    tol = 1e-9 * max(float(np.abs(prob.D_points).max(initial=1.0)), 1.0)

    def improve(order: np.ndarray, active: np.ndarray | None = None) -> np.ndarray:
        cyc = [int(v) for v in prob.to_cycle(order)]
        queue = cyc if active is None else np.flatnonzero(active).tolist()
        return prob.from_cycle(np.array(improve_cycle(prob.D, cyc, nbr, queue, tol), dtype=np.intp))

    P = opt.population
    if opt.init == "local":
        first = improve(nn_order(prob.D_points, 0 if s is None else None, p, s))
        pop = [first]
        while len(pop) < P:
            parent = pop[int(gen.integers(len(pop)))]
            kid = double_bridge(gen, parent)
            pop.append(improve(kid, changed_nodes(prob, kid, [parent])))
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
                    kids[r] = double_bridge(gen, kids[r])
            kids = np.stack(
                [
                    improve(k, changed_nodes(prob, k, [pop[parents[r, 0]], pop[parents[r, 1]]]))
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
                kid = double_bridge(gen, cur)
                kid = improve(kid, changed_nodes(prob, kid, [cur]))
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


@dataclass(frozen=True)
class GASolver:
    """:func:`ga_tsp` as a :class:`~airis.core.tours.base.TourSolver`.

    ``time_limit_s`` replaces ``options.time_limit_s`` (None: run ``options.generations``
    generations, a reproducible stop); ``seed`` seeds the generator.
    """

    options: GAOptions = field(default_factory=lambda: GAOptions())
    name: str = "ga"

    def __call__(
        self,
        points: np.ndarray,
        *,
        time_limit_s: float | None = None,
        seed: int = 0,
        start: np.ndarray | None = None,
        closed: bool = False,
    ) -> Tour:
        opt = replace(self.options, time_limit_s=time_limit_s)
        return ga_tsp(points, opt, np.random.default_rng(seed), start=start, closed=closed)

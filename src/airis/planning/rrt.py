"""Generic N-dimensional RRT (paper 06, Kang, Choi & Jung 2021, Algorithms 1 and 2).

:func:`rrt` is Algorithm 1: draw a uniform sample ``q_rand`` in the box ``[lower, upper]``,
find the nearest tree node ``q_near`` (vectorized over a preallocated node array), steer
to ``q_new`` at most ``λ`` (``step``) away, insert it when ``q_near → q_new`` is free, and,
when ``q_goal`` is within ``λ`` of ``q_new``, connect the goal. ERRATA 06: Algorithm 1 never
checks ``q_new → q_goal``; we check it, and, as the paper's experiments do, stop at the
first complete path instead of keeping the shortest of several.

With ``triangular_rewiring`` the insertion follows Algorithm 2 (the triangular rewiring of
the authors' earlier RRT-connect paper): ``q_new`` is attached to the oldest ancestor of
``q_near`` that it sees directly (walking up parent by parent while ``q_ancestor → q_new``
is free). The paper's pseudocode also deletes the skipped parent nodes; in a tree they
may have other children, so we only rewire ``q_new``'s edge and keep them.

A failed run (no path within ``max_samples`` samples) returns ``success=False`` and an
empty path; callers that need a path raise :class:`~airis.errors.InfeasibleError`.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

if TYPE_CHECKING:
    from airis.planning.collision import MapCollision
    from airis.planning.polygon_map import PolygonMap

log = logging.getLogger(__name__)

SegmentFree = Callable[[np.ndarray, np.ndarray], bool]

_SAMPLE_BATCH = 1024  #: random samples drawn per generator call


@dataclass(frozen=True)
class RRTOptions:
    """Settings of :func:`rrt`.

    Attributes:
        step: step length λ [map units] (paper: 30 px).
        max_samples: sample budget N of Algorithm 1.
        goal_bias: probability of sampling ``q_goal`` instead of a uniform sample (the
            paper uses 0).
        triangular_rewiring: insert new nodes with Algorithm 2.
    """

    step: float = 30.0
    max_samples: int = 20000
    goal_bias: float = 0.0
    triangular_rewiring: bool = False

    def __post_init__(self) -> None:
        if not (self.step > 0 and np.isfinite(self.step)):
            raise ValueError(f"step must be a positive number, got {self.step}")
        if int(self.max_samples) != self.max_samples or self.max_samples < 1:
            raise ValueError(f"max_samples must be a positive integer, got {self.max_samples}")
        if not 0.0 <= self.goal_bias <= 1.0:
            raise ValueError(f"goal_bias must be in [0, 1], got {self.goal_bias}")


class Tree(NamedTuple):
    """The search tree: ``nodes (n, d)`` and ``parents (n,)`` (root: -1)."""

    nodes: np.ndarray
    parents: np.ndarray

    def edges(self) -> np.ndarray:
        """``(n - 1, 2, d)`` segments child → parent, for plotting."""
        child = np.flatnonzero(self.parents >= 0)
        return np.stack([self.nodes[child], self.nodes[self.parents[child]]], axis=1)


class RRTResult(NamedTuple):
    """Outcome of :func:`rrt`.

    Attributes:
        path: ``(k, d)`` waypoints from start to goal (``(0, d)`` when it failed).
        success: whether a path was found within the budget.
        samples: random samples used.
        nodes: tree nodes, the root and (on success) the goal included.
        time_ms: planning time [ms].
        tree: the search tree.
    """

    path: np.ndarray
    success: bool
    samples: int
    nodes: int
    time_ms: float
    tree: Tree


def _trace(nodes: np.ndarray, parents: np.ndarray, i: int) -> np.ndarray:
    idx = []
    while i >= 0:
        idx.append(i)
        i = int(parents[i])
    return nodes[idx[::-1]].copy()


def rrt(
    start: np.ndarray,
    goal: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    segment_free: SegmentFree,
    options: RRTOptions = RRTOptions(),
    rng: np.random.Generator | None = None,
    *,
    segment_free_xy: Callable[[float, float, float, float], bool] | None = None,
) -> RRTResult:
    """Plan with RRT (Algorithm 1, optionally with the rewiring of Algorithm 2).

    Args:
        start: ``(d,)`` start configuration ``q_start``.
        goal: ``(d,)`` goal configuration ``q_goal``.
        lower: ``(d,)`` lower corner of the sampling box.
        upper: ``(d,)`` upper corner of the sampling box.
        segment_free: ``segment_free(a, b)`` is True when the straight segment is free
            (the paper's ``not isTrapped``).
        options: step, budget, goal bias, rewiring.
        rng: random generator (default: ``np.random.default_rng()``).
        segment_free_xy: for ``d = 2``, the same test on plain floats
            ``(ax, ay, bx, by)``; the loop then runs on Python floats (the same
            arithmetic and random draws, about 3× faster), e.g.
            :meth:`MapCollision.segment_free_xy`.

    Returns:
        The first complete path found (ERRATA 06) and the tree.
    """
    t0 = time.perf_counter()
    q_start = np.asarray(start, dtype=float).reshape(-1)
    q_goal = np.asarray(goal, dtype=float).reshape(-1)
    lo = np.asarray(lower, dtype=float).reshape(-1)
    hi = np.asarray(upper, dtype=float).reshape(-1)
    d = len(q_start)
    if not (q_goal.shape == lo.shape == hi.shape == (d,)) or not np.all(lo < hi):
        raise ValueError("start, goal, lower, upper must be (d,) arrays with lower < upper")
    rng = np.random.default_rng() if rng is None else rng
    lam = float(options.step)
    cap = int(options.max_samples) + 2
    nodes = np.empty((cap, d))
    parents = np.full(cap, -1, dtype=np.int64)
    nodes[0] = q_start
    n = 1

    def done(success: bool, samples: int, goal_parent: int, n_nodes: int | None = None):
        nonlocal n
        if n_nodes is not None:
            n = n_nodes
        if success:
            nodes[n] = q_goal
            parents[n] = goal_parent
            n += 1
            path = _trace(nodes, parents, n - 1)
        else:
            path = np.empty((0, d))
        ms = (time.perf_counter() - t0) * 1e3
        log.debug("rrt: success=%s samples=%d nodes=%d %.1f ms", success, samples, n, ms)
        return RRTResult(path, success, samples, n, ms, Tree(nodes[:n].copy(), parents[:n].copy()))

    # a start that already sees the goal within one step (Algorithm 1 would need a sample)
    if np.linalg.norm(q_goal - q_start) <= lam and segment_free(q_start, q_goal):
        return done(True, 0, 0)

    bias = float(options.goal_bias)
    if segment_free_xy is not None and d == 2:
        return _loop_2d(nodes, parents, q_start, q_goal, lo, hi, lam, bias, options, rng,
                        segment_free_xy, done)  # fmt: skip
    samples = 0
    batch = np.empty((0, d))
    coin = np.empty(0)
    j = _SAMPLE_BATCH
    while samples < options.max_samples:
        if j >= len(batch):  # line 3: draw the next random samples
            batch = rng.uniform(lo, hi, size=(_SAMPLE_BATCH, d))
            coin = rng.random(_SAMPLE_BATCH) if bias > 0 else coin
            j = 0
        q_rand = q_goal if bias > 0 and coin[j] < bias else batch[j]
        j += 1
        samples += 1
        diff = nodes[:n] - q_rand  # line 5: nearest node, vectorized
        i_near = int(np.einsum("ij,ij->i", diff, diff).argmin())
        q_near = nodes[i_near]
        v = q_rand - q_near
        dist = float(np.sqrt(v @ v))
        if dist == 0.0:
            continue
        q_new = q_near + v * (lam / dist) if dist > lam else q_rand  # lines 6-8
        if not segment_free(q_near, q_new):  # line 9
            continue
        parent = i_near
        if options.triangular_rewiring:  # Algorithm 2
            anc = int(parents[parent])
            while anc >= 0 and segment_free(nodes[anc], q_new):
                parent = anc
                anc = int(parents[anc])
        nodes[n] = q_new  # line 10
        parents[n] = parent
        n += 1
        g = q_goal - q_new
        # lines 11-13, with the missing q_new → q_goal check (ERRATA 06)
        if float(np.sqrt(g @ g)) <= lam and segment_free(q_new, q_goal):
            return done(True, samples, n - 1)
    return done(False, samples, -1)


def _loop_2d(nodes, parents, q_start, q_goal, lo, hi, lam, bias, options, rng, free, done):
    """Algorithm 1's loop for ``d = 2`` on Python floats: the same draws and steering
    expressions as the generic loop, without per-sample numpy scalars; the nearest node is
    the argmin of ``|z_i − z|`` over the nodes as complex numbers (one vectorized ``abs``)."""
    gx, gy = float(q_goal[0]), float(q_goal[1])
    xy = [(float(q_start[0]), float(q_start[1]))]  # the nodes as float pairs
    zs = np.empty(len(nodes), dtype=complex)  # and as complex numbers x + iy
    zs[0] = complex(*xy[0])
    par = [-1]
    n = 1
    samples = 0
    batch: list = []
    coin: list = []
    j = _SAMPLE_BATCH
    while samples < options.max_samples:
        if j >= len(batch):  # line 3: draw the next random samples
            batch = rng.uniform(lo, hi, size=(_SAMPLE_BATCH, 2)).tolist()
            coin = rng.random(_SAMPLE_BATCH).tolist() if bias > 0 else coin
            j = 0
        rx, ry = (gx, gy) if bias > 0 and coin[j] < bias else batch[j]
        j += 1
        samples += 1
        i_near = int(np.abs(zs[:n] - complex(rx, ry)).argmin())  # line 5: nearest node
        nx, ny = xy[i_near]
        vx, vy = rx - nx, ry - ny
        dist = (vx * vx + vy * vy) ** 0.5
        if dist == 0.0:
            continue
        if dist > lam:  # lines 6-8
            f = lam / dist
            qx, qy = nx + vx * f, ny + vy * f
        else:
            qx, qy = rx, ry
        if not free(nx, ny, qx, qy):  # line 9
            continue
        parent = i_near
        if options.triangular_rewiring:  # Algorithm 2
            anc = par[parent]
            while anc >= 0 and free(xy[anc][0], xy[anc][1], qx, qy):
                parent = anc
                anc = par[anc]
        nodes[n] = (qx, qy)  # line 10
        zs[n] = complex(qx, qy)
        parents[n] = parent
        xy.append((qx, qy))
        par.append(parent)
        n += 1
        ex, ey = gx - qx, gy - qy
        # lines 11-13, with the missing q_new → q_goal check (ERRATA 06)
        if (ex * ex + ey * ey) ** 0.5 <= lam and free(qx, qy, gx, gy):
            return done(True, samples, n - 1, n)
    return done(False, samples, -1, n)


def rrt_map(
    m: PolygonMap,
    options: RRTOptions = RRTOptions(),
    rng: np.random.Generator | None = None,
    collision: MapCollision | None = None,
) -> RRTResult:
    """:func:`rrt` on a :class:`~airis.planning.polygon_map.PolygonMap` (samples its bounds)."""
    from airis.planning.collision import MapCollision

    col = MapCollision(m) if collision is None else collision
    b = m.bounds
    return rrt(m.start, m.goal, b[:2], b[2:], col.segment_free, options, rng,
               segment_free_xy=col.segment_free_xy)  # fmt: skip

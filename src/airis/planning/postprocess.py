"""Post triangular processing and midpoint interpolation of a path (paper 06, Algorithms 3-5).

Kang, Choi & Jung (2021), Sec. 3. Both functions take any piecewise-linear path in any
dimension and a collision callback ``segment_free(a, b) -> bool`` (the paper's
``not isTrapped``), so they post-process RRT, RRT-connect or OMPL paths alike.

Algorithm 3 walks the path with a focus index ``t`` on the triple ``q_child = R[t]``,
``q_parent = R[t+1]``, ``q_ancestor = R[t+2]``:

* if ``q_child → q_ancestor`` is free, ``postTriangular`` (Algorithm 4) deletes
  ``q_parent``;
* otherwise ``interpolation`` (Algorithm 5) takes the altitude ``d`` of the triangle on the
  base ``q_child q_ancestor`` (Eq. 1, ``n = 0``; computed as ``2·area/γ`` with the area from
  Lagrange's identity, which equals Heron's formula of Eq. 1 but is stable for thin
  triangles), and the midpoints ``m_a`` of ``q_child q_parent`` and ``m_b`` of
  ``q_parent q_ancestor`` (Eq. 4, ``k = 1``). While ``d >= ε`` it tries ``m_a → m_b``: when
  free, ``q_parent`` is replaced by ``m_a, m_b``; otherwise ``d`` is halved (Eq. 1,
  ``n > 0``) and both points move half-way towards ``q_parent`` (Eq. 4, ``k > 1``). When
  ``d < ε``, ``t`` advances.

After either branch the triple is re-read at the (possibly advanced) ``t`` (ERRATA 06: the
pseudocode's indentation is ambiguous, the prose says the refresh follows both branches).
The sweep over the path repeats while it modified the path (``f_modify``). ERRATA 06 also
asks for an iteration cap: ``max_iterations`` bounds the number of modifications.

Properties, by construction: every segment of the result is one the callback accepted or a
sub-segment of an input segment (``m_a`` lies on ``q_child q_parent``, ``m_b`` on
``q_parent q_ancestor``), so the result is collision-free when the input is; each step
replaces two sides of a triangle by a chord (triangle inequality), and a step that would
lengthen the path in floating point is refused, so the result is never longer than the
input. Results for several ε are made non-increasing in length by
:func:`midpoint_interpolation_sweep`, which refines each ε result from the previous (larger
ε) one.

What the functions take: ``midpoint_interpolation`` runs the whole of Algorithm 3 (both
branches) on the path it is given, as the paper does on the raw RRT path;
``post_triangular`` is Algorithm 3 with Algorithm 4 only (the interpolation branch just
advances ``t``, i.e. ``ε = ∞``).

Collision checks dominate the cost, so each is asked at most once: answers are memoized on
the end points' coordinates for the whole ε sweep, triples already examined at an ε are
skipped, and the successive ``q_child → R[t+2], R[t+3], ...`` pruning checks of Algorithm 4
are asked one at a time, each only after its predecessor succeeded (a look-ahead batch would
ask checks whose answers are never used). When a batch callback
``segments_free(A, B) -> (N,)`` is given, it answers the rest of the halving ladder of
Algorithm 5 (the candidates ``m_a, m_b`` for ``k = 2, 3, ...`` while ``d_k >= ε``, fixed in
advance) in one call after the first candidate was blocked; the result is the same as with
the scalar callback alone.
"""

from __future__ import annotations

import itertools
import logging
import math
import time
from collections.abc import Callable, Sequence

import numpy as np

log = logging.getLogger(__name__)

SegmentFree = Callable[[np.ndarray, np.ndarray], bool]
SegmentsFree = Callable[[np.ndarray, np.ndarray], np.ndarray]

#: default cap on the number of path modifications of Algorithm 3 (ERRATA 06)
MAX_ITERATIONS = 100_000


def path_length(path: np.ndarray) -> float:
    """Sum of the segment lengths of a ``(k, d)`` polyline (0 for k < 2)."""
    P = np.asarray(path, dtype=float)
    if len(P) < 2:
        return 0.0
    return float(np.sum(np.linalg.norm(np.diff(P, axis=0), axis=1)))


def triangle_altitude(q_child: np.ndarray, q_parent: np.ndarray, q_ancestor: np.ndarray) -> float:
    """Altitude of the triangle on the base ``q_child q_ancestor`` (Eq. 1, ``n = 0``).

    ``2·area/γ``; the area comes from Lagrange's identity
    ``(2·area)² = |u|²|v|² - (u·v)²`` with ``u = q_parent - q_child``,
    ``v = q_ancestor - q_child`` (Heron's formula of Eq. 1, stable for thin triangles and
    valid in any dimension). A zero base gives ``|u|``.
    """
    u = np.asarray(q_parent, dtype=float) - q_child
    v = np.asarray(q_ancestor, dtype=float) - q_child
    uu = float(u @ u)
    vv = float(v @ v)
    if vv == 0.0:
        return math.sqrt(uu)
    uv = float(u @ v)
    return math.sqrt(max(uu * vv - uv * uv, 0.0) / vv)


def _altitude(c: tuple, p: tuple, a: tuple) -> float:
    """:func:`triangle_altitude` on coordinate tuples (pure Python, same formula)."""
    if len(c) == 2:
        ux, uy = p[0] - c[0], p[1] - c[1]
        vx, vy = a[0] - c[0], a[1] - c[1]
        uu = ux * ux + uy * uy
        vv = vx * vx + vy * vy
        uv = ux * vx + uy * vy
    else:
        u = [x - y for x, y in zip(p, c, strict=True)]
        v = [x - y for x, y in zip(a, c, strict=True)]
        uu = math.fsum(x * x for x in u)
        vv = math.fsum(x * x for x in v)
        uv = math.fsum(x * y for x, y in zip(u, v, strict=True))
    if vv == 0.0:
        return math.sqrt(uu)
    return math.sqrt(max(uu * vv - uv * uv, 0.0) / vv)


class _Checker:
    """Scalar or batched collision checks, memoized on the end points' coordinates.

    Algorithm 3 re-tests the unchanged triples on every sweep (and on every ε of a sweep);
    the callback is deterministic, so repeated questions are answered from the cache.
    Points are keyed by their coordinate tuples.
    """

    def __init__(self, segment_free: SegmentFree, segments_free: SegmentsFree | None):
        self.one = segment_free
        self.many = segments_free
        self.checks = 0
        self.cache: dict[tuple, bool] = {}
        #: triples (and ε) known to leave the path unchanged and advance t
        self.idle: set[tuple] = set()

    def free(self, ka: tuple, kb: tuple, a: np.ndarray, b: np.ndarray) -> bool:
        key = (ka, kb)
        hit = self.cache.get(key)
        if hit is None:
            self.checks += 1
            hit = self.cache[key] = bool(self.one(a, b))
        return hit

    def first_free(self, KA: list, KB: list, A: np.ndarray, B: np.ndarray) -> int:
        """Index of the first free ``A[i] → B[i]`` (``len(A)`` if none), asked as one batch."""
        n = len(KA)
        if self.many is None or n == 1:
            for i in range(n):
                if self.free(KA[i], KB[i], A[i], B[i]):
                    return i
            return n
        known = [self.cache.get((ka, kb)) for ka, kb in zip(KA, KB, strict=True)]
        todo = [i for i, v in enumerate(known) if v is None]
        if todo:
            self.checks += len(todo)
            ok = np.asarray(self.many(A[todo], B[todo]), dtype=bool).tolist()
            for i, v in zip(todo, ok, strict=True):
                known[i] = self.cache[(KA[i], KB[i])] = v
        for i, v in enumerate(known):
            if v:
                return i
        return n


def _check_path(path: np.ndarray) -> np.ndarray:
    P = np.array(path, dtype=float)
    if P.ndim != 2 or len(P) < 1:
        raise ValueError(f"path must be a (k, d) array with k >= 1, got shape {P.shape}")
    return P


def _process(
    R: list[np.ndarray],
    chk: _Checker,
    epsilon: float,
    max_iterations: int,
) -> tuple[list[np.ndarray], int]:
    """Algorithm 3 on the waypoint list ``R`` (in place); returns (R, modifications).

    ``K`` mirrors ``R`` with coordinate tuples (cache keys and pure-Python distances).
    """
    K = [tuple(q.tolist()) for q in R]
    dist = math.dist
    interpolate = math.isfinite(epsilon)
    mods = 0
    f_modify = True
    while f_modify and mods < max_iterations:  # line 1
        f_modify = False  # line 2
        t = 0  # line 3
        while t + 2 < len(R) and mods < max_iterations:  # line 6
            kc = K[t]
            if (kc, K[t + 1], K[t + 2], epsilon) in chk.idle:  # examined before: no change
                t += 1
                continue
            # Algorithm 4, repeated at the same t while q_child sees the next point; the
            # checks are asked one by one, each only once its predecessor succeeded
            blocked = False  # whether q_child -> R[t + 2] is blocked (or may not be cut)
            while t + 2 < len(R):
                kp, ka = K[t + 1], K[t + 2]
                if not chk.free(kc, ka, R[t], R[t + 2]):
                    blocked = True
                    break
                # floating-point guard: a deletion must not lengthen the path
                if dist(kc, ka) > dist(kc, kp) + dist(kp, ka):
                    blocked = True
                    break
                del R[t + 1]  # Algorithm 4, lines 4-5
                del K[t + 1]
                f_modify = True  # Algorithm 4, line 6
                mods += 1
                if mods >= max_iterations:
                    break
            if not blocked:
                continue
            kp, ka = K[t + 1], K[t + 2]
            key = (kc, kp, ka, epsilon)
            if not interpolate:
                chk.idle.add(key)
                t += 1
                continue
            # Algorithm 5
            d = _altitude(kc, kp, ka)  # Eq. 1, n = 0
            if d < epsilon:
                chk.idle.add(key)
                t += 1  # lines 15-17
                continue
            n_k = math.floor(math.log2(d / epsilon)) + 1  # d / 2^k >= ε for k < n_k
            while n_k > 1 and d / 2.0 ** (n_k - 1) < epsilon:  # float safety
                n_k -= 1
            # Eq. 4: m_F(q, k) = q_p + (q - q_p) / 2^k, k = 1 .. n_k (lines 4-14); the first
            # candidate is usually free and is asked alone, the rest as one batch
            q_child, q_parent, q_ancestor = R[t], R[t + 1], R[t + 2]
            w = 0.5 ** np.arange(1, n_k + 1)[:, None]
            m_a = q_parent + w * (q_child - q_parent)
            m_b = q_parent + w * (q_ancestor - q_parent)
            ka_list = [tuple(r) for r in m_a.tolist()]
            kb_list = [tuple(r) for r in m_b.tolist()]
            if chk.free(ka_list[0], kb_list[0], m_a[0], m_b[0]):
                i = 0
            else:
                i = 1 + chk.first_free(ka_list[1:], kb_list[1:], m_a[1:], m_b[1:])
            if i < n_k:
                ta, tb = ka_list[i], kb_list[i]
                old = dist(kc, kp) + dist(kp, ka)
                new = dist(kc, ta) + dist(ta, tb) + dist(tb, ka)
                if new < old:
                    R[t + 1 : t + 2] = [m_a[i], m_b[i]]  # lines 7-8
                    K[t + 1 : t + 2] = [ta, tb]
                    f_modify = True  # line 9
                    mods += 1
                    continue
            chk.idle.add(key)
            t += 1  # d fell below ε without a free chord
    if mods >= max_iterations:
        log.warning("post-processing stopped at the iteration cap (%d)", max_iterations)
    return R, mods


def _run(
    path: np.ndarray,
    segment_free: SegmentFree,
    epsilon: float,
    max_iterations: int,
    segments_free: SegmentsFree | None,
    chk: _Checker | None = None,
) -> np.ndarray:
    P = _check_path(path)
    if len(P) < 3:
        return P
    if int(max_iterations) < 0:
        raise ValueError(f"max_iterations must be >= 0, got {max_iterations}")
    chk = _Checker(segment_free, segments_free) if chk is None else chk
    R, mods = _process(list(P), chk, float(epsilon), int(max_iterations))
    out = np.array(R)
    if path_length(out) > path_length(P):  # floating-point guard: never longer
        return P
    log.debug(
        "post-process eps=%s: %d -> %d points, %d modifications, %d checks",
        epsilon,
        len(P),
        len(out),
        mods,
        chk.checks,
    )
    return out


def post_triangular(
    path: np.ndarray,
    segment_free: SegmentFree,
    *,
    max_iterations: int = MAX_ITERATIONS,
    segments_free: SegmentsFree | None = None,
) -> np.ndarray:
    """Post triangular processing: Algorithm 3 with Algorithm 4 only.

    Deletes every waypoint whose neighbours see each other, sweeping until nothing changes.

    Args:
        path: ``(k, d)`` waypoints, start to goal.
        segment_free: ``segment_free(a, b)`` is True when the segment is free.
        max_iterations: cap on the number of deleted points (ERRATA 06).
        segments_free: optional batch form ``(N, d), (N, d) -> (N,) bool`` of the same test.

    Returns:
        The pruned path (same end points, never longer).
    """
    return _run(path, segment_free, math.inf, max_iterations, segments_free)


def midpoint_interpolation(
    path: np.ndarray,
    segment_free: SegmentFree,
    epsilon: float,
    *,
    max_iterations: int = MAX_ITERATIONS,
    segments_free: SegmentsFree | None = None,
) -> np.ndarray:
    """Post triangular processing of midpoint interpolation: Algorithms 3-5.

    Args:
        path: ``(k, d)`` waypoints, start to goal (e.g. the raw RRT path, as in the paper).
        segment_free: ``segment_free(a, b)`` is True when the segment is free.
        epsilon: threshold ε > 0 of the triangle altitude (the paper's "minimum
            clearance") [map units].
        max_iterations: cap on the number of path modifications (ERRATA 06).
        segments_free: optional batch form ``(N, d), (N, d) -> (N,) bool`` of the same test.

    Returns:
        The processed path (same end points, never longer than ``path``).
    """
    if not (epsilon > 0 and math.isfinite(epsilon)):
        raise ValueError(f"epsilon must be a positive number, got {epsilon}")
    return _run(path, segment_free, float(epsilon), max_iterations, segments_free)


def midpoint_interpolation_sweep(
    path: np.ndarray,
    segment_free: SegmentFree,
    epsilons: Sequence[float],
    *,
    max_iterations: int = MAX_ITERATIONS,
    segments_free: SegmentsFree | None = None,
    timings_ms: list[float] | None = None,
) -> list[np.ndarray]:
    """:func:`midpoint_interpolation` for decreasing ε, each refined from the previous one.

    The result for ``epsilons[i]`` is Algorithm 3 at ``epsilons[i]`` applied to the result for
    ``epsilons[i - 1]`` (the first to ``path``), so lengths are non-increasing along the
    list by construction.

    Args:
        path: ``(k, d)`` waypoints.
        segment_free: scalar collision callback.
        epsilons: thresholds, strictly decreasing.
        max_iterations: cap per ε.
        segments_free: optional batch callback.
        timings_ms: if given, the cumulative time [ms] after each ε is appended to it.

    Returns:
        One path per ε, in the given order.
    """
    eps = [float(e) for e in epsilons]
    if any(not (e > 0 and math.isfinite(e)) for e in eps):
        raise ValueError(f"epsilons must be positive numbers, got {eps}")
    if any(b >= a for a, b in itertools.pairwise(eps)):
        raise ValueError(f"epsilons must be strictly decreasing, got {eps}")
    chk = _Checker(segment_free, segments_free)  # one memo for the whole sweep
    t0 = time.perf_counter()
    out = []
    cur = _check_path(path)
    for e in eps:
        cur = _run(cur, segment_free, e, max_iterations, segments_free, chk)
        out.append(cur)
        if timings_ms is not None:
            timings_ms.append((time.perf_counter() - t0) * 1e3)
    return out

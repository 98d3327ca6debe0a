"""IK branch tracking and joint-limit fitting along a tool path (placement, paper 12).

:func:`track_branches` follows the analytic UR IK solutions
(:meth:`airis.core.ur_ik.URKinematics.ik`) along a Cartesian path and returns continuous
(unwrapped) joint paths; :func:`limit_fit` shifts such a path by multiples of 2π per joint
into the joint limits.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["BranchSet", "LimitFit", "fit_to_limits", "limit_fit", "track_branches"]

_TWO_PI = 2.0 * math.pi


# ----- branch tracking --------------------------------------------------------------------
class BranchSet(NamedTuple):
    """Continuous joint paths found by :func:`track_branches`.

    Attributes:
        paths: unwrapped joint paths (B, N, 6) [rad]; NaN from ``broken_at`` on.
        start_slots: IK slot of each branch at sample 0 (B,).
        slots: IK slot followed at each sample (B, N); −1 from ``broken_at`` on.
        broken_at: first sample with no admissible continuation (B,); −1 = not broken.
    """

    paths: np.ndarray
    start_slots: np.ndarray
    slots: np.ndarray
    broken_at: np.ndarray

    @property
    def ok(self) -> np.ndarray:
        """Mask (B,) of the branches that are continuous over the whole path."""
        return self.broken_at < 0

    @property
    def continuous(self) -> np.ndarray:
        """The unbroken paths (B_ok, N, 6) [rad]."""
        return self.paths[self.ok]


_TIE = 1e-12  # scaled-distance tie tolerance (prefer the own slot)
_CHUNK = 512  # samples per block of the pairwise separations
_PAIRS = np.array([(i, j) for i in range(8) for j in range(i + 1, 8)]).T  # (2, 28)
# For each slot, the indices of the 7 pairs it belongs to.
_SLOT_PAIRS = np.array([[p for p in range(28) if s in _PAIRS[:, p]] for s in range(8)])


def track_branches(
    solutions: ArrayLike, max_step: float | ArrayLike, *, dedup_tol: float = 1e-6
) -> BranchSet:
    """Follow IK branches along a path of poses into continuous joint paths.

    Distance between two solutions: ``max_j |wrap(q_j − q'_j)| / max_step_j`` (the plain
    max-norm over joints when ``max_step`` is a scalar); a step is admissible when this is
    ≤ 1. From each valid solution at sample 0 a branch moves, at every next sample, to the
    nearest admissible solution (ties keep the own slot, then the lowest slot); it is
    *broken* at the first sample with no admissible solution. Passing near a wrist,
    shoulder or elbow singularity the branch may change slot (e.g. ``θ5`` changing sign);
    a sample *exactly* at the wrist singularity (where :meth:`URKinematics.ik` sets
    ``θ6 = 0``) usually is a jump larger than ``max_step`` and breaks the branch there.

    Fast path: where a slot's own next solution is admissible and closer than half its
    separation from every other solution at that sample (so it is certainly the nearest),
    the branch continues in its slot without further work; only the remaining steps are
    resolved one by one.

    Args:
        solutions: IK solutions per sample (N, 8, 6) [rad], wrapped to (−π, π] (as from
            :meth:`URKinematics.ik`), NaN rows for missing solutions.
        max_step: largest admissible joint change between two samples [rad], scalar or
            per joint (6,), > 0 (``inf`` allowed).
        dedup_tol: two branches whose paths agree within this [rad] at every sample (and
            break at the same sample) are one; the first start slot is kept. The default
            absorbs the ~1e-8 split of the elbow solutions at a stretched elbow.

    Returns:
        The distinct branches, ordered by start slot.
    """
    sol = np.asarray(solutions, dtype=float)
    if sol.ndim != 3 or sol.shape[1:] != (8, 6):
        raise ValueError(f"solutions must have shape (N, 8, 6), got {sol.shape}")
    n = sol.shape[0]
    if n == 0:
        raise ValueError("solutions must have at least one sample")
    step = np.broadcast_to(np.asarray(max_step, dtype=float), (6,))
    if not np.all(step > 0):
        raise ValueError(f"max_step must be > 0, got {max_step!r}")
    S = sol.transpose(2, 1, 0)  # (6, 8, N) view; contiguous when sol comes from ik()
    valid = np.isfinite(S.sum(axis=0))  # (8, N)
    starts = np.flatnonzero(valid[:, 0])

    slots = np.full((8, n), -1, dtype=np.int64)
    broken = np.full(8, -1, dtype=np.int64)
    if n > 1 and len(starts):
        if np.all(step == step[0]):
            Sx, per, unit = S, np.full(6, _TWO_PI), float(step[0])
        else:
            # Joint values scaled by 1/max_step: distances are then plain max-norms with
            # the per-joint period 2π/max_step and the unit step 1.
            inv = 1.0 / step
            Sx, per, unit = S * inv[:, None, None], _TWO_PI * inv, 1.0
        certified = _certify(Sx, per, unit)  # (8, N-1)
        for s in starts:
            _follow(int(s), Sx, per, unit, certified, slots, broken)
    else:
        slots[starts, 0] = starts

    # Paths: gather the followed solutions (wrapped), merge duplicates, unwrap.
    wrapped: dict[int, np.ndarray] = {}
    for s in starts:
        row = slots[s]
        m = int(np.count_nonzero(row >= 0))
        if np.all(row[:m] == s):
            wrapped[int(s)] = S[:, s, :m]
        else:
            wrapped[int(s)] = S[:, row[:m], np.arange(m)]
    keep: list[int] = []
    for s in wrapped:
        if not any(
            broken[t] == broken[s] and _same_path(wrapped[t], wrapped[s], dedup_tol) for t in keep
        ):
            keep.append(s)
    idx = np.array(keep, dtype=np.int64)
    q = np.full((len(keep), 6, n), np.nan)
    for b, s in enumerate(keep):
        q[b, :, : wrapped[s].shape[1]] = wrapped[s]
    _unwrap(q.reshape(-1, n))
    return BranchSet(
        paths=np.ascontiguousarray(q.transpose(0, 2, 1)),
        start_slots=idx.copy(),
        slots=slots[idx],
        broken_at=broken[idx],
    )


def _unwrap(q: np.ndarray) -> None:
    """Unwrap wrapped angle rows (R, N) in place by whole turns (NaN tails allowed)."""
    if q.shape[1] < 2:
        return
    d = q[:, 1:] - q[:, :-1]
    up = d < -np.pi  # the wrapped value fell by ~2π: one turn up from here on
    down = d > np.pi
    rows = np.flatnonzero(np.any(up, axis=1) | np.any(down, axis=1))
    if len(rows):
        turns = np.cumsum(up[rows].astype(float) - down[rows], axis=1)
        q[rows, 1:] += _TWO_PI * turns


def _same_path(a: np.ndarray, b: np.ndarray, tol: float) -> bool:
    """Whether two wrapped joint paths (6, m) are the same angles within ``tol``."""
    if a.shape != b.shape:
        return False
    d = np.abs(a[:, 0] - b[:, 0])
    if not np.all(np.minimum(d, _TWO_PI - d) <= tol):
        return False
    d = np.abs(a - b)
    return not np.any(np.minimum(d, _TWO_PI - d) > tol)


def _certify(Ssc: np.ndarray, per: np.ndarray, unit: float) -> np.ndarray:
    """Steps (8, N-1) where the own slot is admissible and certainly the nearest.

    ``Ssc`` (6, 8, N) holds joint values with periods ``per`` (6,); ``unit`` is the
    largest admissible distance.

    Certain by the triangle inequality: the own next solution is within ``d_own`` and
    every other solution at the next sample is more than ``2·d_own`` away from it.
    """
    n1 = Ssc.shape[2] - 1
    d_own = np.zeros((8, n1))
    for j in range(6):
        d = np.abs(Ssc[j, :, 1:] - Ssc[j, :, :-1])
        np.minimum(d, per[j] - d, out=d)
        np.maximum(d_own, d, out=d_own)  # NaN (missing solution) propagates
    # Lower bound of the 28 pairwise separations at each next sample from joints 1, 3, 6
    # (they tell the UR branches apart), in chunks of samples (small temporaries).
    pa, pb = _PAIRS
    minsep = np.empty((8, n1))
    for c0 in range(0, n1, _CHUNK):
        c1 = min(c0 + _CHUNK, n1)
        lb = np.zeros((len(pa), c1 - c0))
        for j in (0, 2, 5):
            A = Ssc[j, :, 1 + c0 : 1 + c1]
            d = np.abs(A[pa] - A[pb])
            np.minimum(d, per[j] - d, out=d)
            np.maximum(lb, d, out=lb)
        # A missing solution is never nearer; refine small bounds with all 6 joints,
        # where coinciding solutions are equivalent (ignored).
        np.copyto(lb, np.inf, where=np.isnan(lb))
        pi, ki = np.nonzero(lb <= 2.0 * unit)
        if len(pi):
            kk = ki + 1 + c0
            d = np.abs(Ssc[:, pa[pi], kk] - Ssc[:, pb[pi], kk])
            np.minimum(d, per[:, None] - d, out=d)
            exact = d.max(axis=0)
            exact[~(exact > _TIE * unit)] = np.inf
            lb[pi, ki] = exact
        np.minimum.reduce(lb[_SLOT_PAIRS], axis=1, out=minsep[:, c0:c1])
    return (d_own <= unit) & (2.0 * d_own < minsep)


def _follow(
    s0: int,
    Ssc: np.ndarray,
    per: np.ndarray,
    unit: float,
    certified: np.ndarray,
    slots: np.ndarray,
    broken: np.ndarray,
) -> None:
    """Follow the branch starting in slot ``s0``; fills ``slots[s0]`` and ``broken[s0]``."""
    cur, k = s0, 0
    row = slots[s0]
    while True:
        rest = certified[cur, k:]
        bad = int(np.argmin(rest)) if len(rest) else 0
        if len(rest) == 0 or rest[bad]:
            row[k:] = cur
            return
        kb = k + bad  # the step kb -> kb + 1 needs an exact decision
        row[k : kb + 1] = cur
        d = np.abs(Ssc[:, :, kb + 1] - Ssc[:, cur, kb][:, None])
        d = np.minimum(d, per[:, None] - d).max(axis=0)
        d[np.isnan(d)] = np.inf
        dmin = float(d.min())
        if not dmin <= unit:
            broken[s0] = kb + 1
            return
        if d[cur] > dmin + _TIE * unit:
            cur = int(np.flatnonzero(d <= dmin + _TIE * unit)[0])
        k = kb + 1


# ----- joint limits -----------------------------------------------------------------------
class LimitFit(NamedTuple):
    """Result of :func:`limit_fit`.

    Attributes:
        q: the shifted path (N, 6) [rad], or None when some joint cannot fit.
        failed_joint: index (0-based) of the first joint that cannot fit, else None.
    """

    q: np.ndarray | None
    failed_joint: int | None


def limit_fit(q_path: ArrayLike, lower: ArrayLike, upper: ArrayLike, tol: float = 1e-9) -> LimitFit:
    """Shift each joint of a path by a multiple of 2π into ``[lower, upper]``.

    When several shifts fit, the one whose start value is closest to 0 is chosen (an
    exact tie, a start at ±π, goes to the lower shift).

    Args:
        q_path: continuous joint path (N, 6) [rad] (finite).
        lower: lower joint limits (6,) [rad].
        upper: upper joint limits (6,) [rad].
        tol: slack on both limits [rad].

    Returns:
        The shifted path and None, or None and the first joint that cannot fit.
    """
    q = np.asarray(q_path, dtype=float)
    if q.ndim != 2 or q.shape[0] == 0:
        raise ValueError(f"q_path must have shape (N, n_joints), got {q.shape}")
    if not np.all(np.isfinite(q)):
        raise ValueError("q_path must be finite (pass the unbroken part of a branch)")
    nj = q.shape[1]
    lo = np.broadcast_to(np.asarray(lower, dtype=float), (nj,)) - tol
    hi = np.broadcast_to(np.asarray(upper, dtype=float), (nj,)) + tol
    qmin, qmax, q0 = q.min(axis=0), q.max(axis=0), q[0]
    with np.errstate(invalid="ignore"):
        m_lo = np.ceil((lo - qmin) / _TWO_PI)
        m_hi = np.floor((hi - qmax) / _TWO_PI)
    fits = m_lo <= m_hi
    if not np.all(fits):
        return LimitFit(None, int(np.flatnonzero(~fits)[0]))
    m_a = np.clip(np.floor(-q0 / _TWO_PI), m_lo, m_hi)
    m_b = np.clip(m_a + 1.0, m_lo, m_hi)
    m = np.where(np.abs(q0 + _TWO_PI * m_b) < np.abs(q0 + _TWO_PI * m_a), m_b, m_a)
    return LimitFit(q + _TWO_PI * m, None)


def fit_to_limits(q_path: ArrayLike, lower: ArrayLike, upper: ArrayLike) -> np.ndarray | None:
    """Shift a joint path by multiples of 2π per joint into ``[lower, upper]``.

    Same as :func:`limit_fit` (start closest to 0 among the fitting shifts) but returns
    only the path, or None when some joint cannot fit; use :func:`limit_fit` to know which.

    Args:
        q_path: continuous joint path (N, 6) [rad].
        lower: lower joint limits (6,) [rad].
        upper: upper joint limits (6,) [rad].
    """
    return limit_fit(q_path, lower, upper).q

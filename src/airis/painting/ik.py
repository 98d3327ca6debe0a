"""Analytic inverse kinematics of the nine-axis robot (paper 04, Wang et al., Sec. 4.1)
and the choice among its solutions for the recommended region.

Analytic IK (Sec. 4.1, Eqs. 14–19). ERRATA 04: the printed Rot(z) has transposed sine signs
and Eqs. 16–18 contain typos, so the standard UR closed-form IK is used instead: Table 1 is
the UR standard DH structure with the signs of ``a2``, ``a3`` flipped, which the closed-form
solver :class:`airis.core.ur_ik.URKinematics` handles (its elbow stage works with
``|a2|``, ``|a3|`` and the sign of ``a2·a3``; the tests certify every solution by FK against
Pinocchio's model of Table 1). :func:`ik_all` returns the 8 solution slots per target (NaN
rows where a branch has no solution), each re-certified by :func:`fk` in the world frame.
:func:`ik_closest` and :func:`ik_sequence` pick, per target, the solution closest to the
previous joint vector (Sec. 4.1 and 6.4: "the smallest Euler distance"), see
:func:`ik_closest` for the metric and the ±2π wrap-around.

Example:
    >>> import numpy as np
    >>> q = np.array([0.3, -1.2, 1.5, -0.4, 1.1, 0.2])
    >>> from airis.painting.nine_axis import fk
    >>> T = fk(np.array([100.0, 0.0, 1500.0]), q)
    >>> sols = ik_all(T, np.array([100.0, 0.0, 1500.0]))
    >>> sols.shape, bool(np.nanmin(np.abs(sols[0] - q).max(axis=1)) < 1e-9)
    ((1, 8, 6), True)
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from airis.errors import InfeasibleError, InputError
from airis.painting.nine_axis import (
    CERTIFY_TOL,
    UR_IK,
    as_limits,
    as_poses,
    as_vectors,
    fk_platform,
)

_TWO_PI = 2.0 * math.pi


def ik_all(T_target: ArrayLike, platform: ArrayLike) -> np.ndarray:
    """All closed-form solutions (standard UR IK on Table 1; ERRATA 04), vectorized.

    Args:
        T_target: target poses in the world (4, 4) or (N, 4, 4) [mm].
        platform: platform position (3,) or one per target (N, 3) [mm].

    Returns:
        Joint angles (N, 8, 6) [rad] wrapped to (−π, π] (inside Table 1's ±2π), ``N = 1``
        for a single pose; slot ``4·shoulder + 2·wrist + elbow`` as in
        :mod:`airis.core.ur_ik`; NaN rows for branches without a solution. Every finite
        row reproduces its target by :func:`fk` to :data:`CERTIFY_TOL` (position [mm],
        rotation entries).
    """
    t = as_poses("T_target", T_target).reshape(-1, 4, 4)
    p = as_vectors("platform", platform, 3)
    n = len(t)
    if p.ndim == 1:
        p = np.broadcast_to(p, (n, 3))
    elif p.shape != (n, 3):
        raise InputError(f"platform must have shape (3,) or ({n}, 3), got {p.shape}")
    t_pt = t.copy()
    t_pt[:, :3, 3] -= p  # target in the platform frame
    sols = UR_IK.ik(t_pt, tol=CERTIFY_TOL)
    # Re-certify in the world frame (the guarantee of this function).
    ok = np.isfinite(sols).all(axis=-1)
    t_fk = fk_platform(np.where(ok[..., None], sols, 0.0))
    t_fk[..., :3, 3] += p[:, None, :]
    err = np.abs(t_fk[..., :3, :] - t[:, None, :3, :]).max(axis=(-2, -1))
    sols[~(ok & (err <= CERTIFY_TOL))] = np.nan
    return sols


def nearest_equivalents(
    sols: np.ndarray, q_prev: np.ndarray, lim: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Shift each joint of each solution (..., 8, 6) by whole turns to the value nearest
    ``q_prev`` (..., 6) within ``lim``; return the shifted solutions and their squared
    distances (..., 8) (inf for NaN rows or a joint that fits no turn)."""
    prev = q_prev[..., None, :]
    k = np.round((prev - sols) / _TWO_PI)
    c = sols + _TWO_PI * k
    c = np.where(c > lim[:, 1], c - _TWO_PI, c)
    c = np.where(c < lim[:, 0], c + _TWO_PI, c)
    inside = np.all((c >= lim[:, 0]) & (c <= lim[:, 1]), axis=-1)
    d2 = np.sum((c - prev) ** 2, axis=-1)
    d2 = np.where(inside & np.isfinite(d2), d2, np.inf)
    return c, d2


def ik_closest(
    T_target: ArrayLike,
    platform: ArrayLike,
    q_prev: ArrayLike,
    *,
    joint_limits: ArrayLike | None = None,
) -> np.ndarray:
    """The analytic solution closest to the previous joint vector (Sec. 4.1, Sec. 6.4).

    Metric: the Euclidean norm of the joint change ``‖q − q_prev‖`` [rad] (the paper's
    "smallest Euler distance"). Wrap-around: a revolute joint value and the same value
    ±2π are the same pose; each joint of each solution is first moved by whole turns to
    the value nearest ``q_prev`` that lies within the joint limits (Table 1: ±2π), so the
    returned vector is the nearest *equivalent* and may lie outside (−π, π].

    Args:
        T_target: target pose in the world (4, 4) [mm].
        platform: platform position (3,) [mm].
        q_prev: previous joint vector (6,) [rad].
        joint_limits: (6, 2) [rad]; default :data:`JOINT_LIMITS`.

    Returns:
        Joint angles (6,) [rad].

    Raises:
        InfeasibleError: no solution (``reason="reach"``) or none within the limits
            (``reason="joint_limits"``).
    """
    t = as_poses("T_target", T_target)
    if t.shape != (4, 4):
        raise InputError(f"T_target must have shape (4, 4), got {t.shape}; see ik_sequence")
    prev = as_vectors("q_prev", q_prev, 6)
    if prev.shape != (6,):
        raise InputError(f"q_prev must have shape (6,), got {prev.shape}")
    sols = ik_all(t, platform)[0]
    if not np.isfinite(sols).any():
        raise InfeasibleError(
            f"target at {np.round(t[:3, 3], 3).tolist()} mm is out of the arm's reach from "
            f"platform {np.round(np.asarray(platform, float), 3).tolist()} mm",
            reason="reach",
        )
    c, d2 = nearest_equivalents(sols, prev, as_limits(joint_limits))
    best = int(np.argmin(d2))
    if not np.isfinite(d2[best]):
        raise InfeasibleError("no ik solution within the joint limits", reason="joint_limits")
    return c[best]


class IkSequence(NamedTuple):
    """Result of :func:`ik_sequence`.

    Attributes:
        q: chosen joint vectors (N, 6) [rad] (unwrapped, continuous); NaN rows where
            ``reachable`` is False.
        reachable: mask (N,) of the targets with an analytic solution within the limits.
    """

    q: np.ndarray
    reachable: np.ndarray


def ik_sequence(
    T_targets: ArrayLike,
    platform: ArrayLike,
    q_start: ArrayLike,
    *,
    joint_limits: ArrayLike | None = None,
) -> IkSequence:
    """Analytic IK along an ordered list of targets, each closest to the previous one.

    The batch version of :func:`ik_closest` (same metric and wrap-around): the 8
    solutions of all targets are computed at once, then target ``i`` takes the solution
    nearest the joint vector chosen for the last reachable target before it (``q_start``
    for the first). Unreachable targets are flagged, not raised, so that a caller can send
    them to :func:`sqp`.

    Args:
        T_targets: target poses in the world (N, 4, 4) [mm].
        platform: platform position (3,) or per target (N, 3) [mm].
        q_start: joint vector before the first target (6,) [rad].
        joint_limits: (6, 2) [rad]; default :data:`JOINT_LIMITS`.
    """
    t = as_poses("T_targets", T_targets).reshape(-1, 4, 4)
    q_start = as_vectors("q_start", q_start, 6)
    if q_start.shape != (6,):
        raise InputError(f"q_start must have shape (6,), got {q_start.shape}")
    lim = as_limits(joint_limits)
    sols = ik_all(t, platform)
    n = len(t)
    q = np.full((n, 6), np.nan)
    reach = np.zeros(n, dtype=bool)
    if n == 0:
        return IkSequence(q, reach)
    slots = _chain_slots(sols, q_start)
    # Unwrap along the chain: q_i = q_prev + wrap(s_i - q_prev) (the nearest equivalent).
    prev = q_start.copy()
    idx = np.flatnonzero(slots >= 0)
    if len(idx):
        w = sols[idx, slots[idx]]
        steps = np.diff(np.vstack([prev, w]), axis=0)
        steps -= _TWO_PI * np.round(steps / _TWO_PI)
        q[idx] = prev + np.cumsum(steps, axis=0)
        reach[idx] = True
    lo, hi = lim[:, 0], lim[:, 1]
    bad = np.flatnonzero(reach & np.any((q < lo) | (q > hi), axis=1))
    if len(bad):
        # A nearest equivalent left the limits: redo from there, step by step, exactly.
        i0 = int(bad[0])
        before = np.flatnonzero(reach[:i0])
        prev = q[before[-1]].copy() if len(before) else q_start.copy()
        q[i0:] = np.nan
        reach[i0:] = False
        for i in range(i0, n):
            c, d2 = nearest_equivalents(sols[i], prev, lim)
            k = int(np.argmin(d2))
            if np.isfinite(d2[k]):
                prev = c[k]
                q[i] = prev
                reach[i] = True
    return IkSequence(q, reach)


_SEQ_CHUNK = 2048  # targets per block of the slot-transition table


def _chain_slots(sols: np.ndarray, q_start: np.ndarray) -> np.ndarray:
    """Slot (N,) chosen at each target by the wrapped Euclidean distance to the previous
    choice (−1: no solution); exact for the nearest-equivalent metric while no limit binds.

    The (8 × 8) distances between consecutive targets are computed at once; the chain is
    then followed by table look-ups (a gap of unreachable targets is bridged explicitly).
    """
    n = len(sols)
    valid = np.isfinite(sols).all(axis=-1)  # (N, 8)
    S = np.where(valid[..., None], sols, 0.0)
    pen = np.where(valid, 0.0, np.inf)
    nxt = np.empty((max(n - 1, 0), 8), dtype=np.int64)
    for c0 in range(0, n - 1, _SEQ_CHUNK):
        c1 = min(c0 + _SEQ_CHUNK, n - 1)
        d = S[c0 + 1 : c1 + 1, None, :, :] - S[c0:c1, :, None, :]  # (m, a, b, 6)
        d -= _TWO_PI * np.round(d / _TWO_PI)
        dist = np.einsum("mabj,mabj->mab", d, d) + pen[c0 + 1 : c1 + 1, None, :]
        nxt[c0:c1] = np.argmin(dist, axis=2)
    any_valid = valid.any(axis=1)

    def nearest(w: np.ndarray, i: int) -> int:
        d = S[i] - w
        d -= _TWO_PI * np.round(d / _TWO_PI)
        return int(np.argmin(np.sum(d * d, axis=1) + pen[i]))

    slots = np.full(n, -1, dtype=np.int64)
    last_i, last_s = -1, -1
    nxt_l = nxt.tolist()
    ok_l = any_valid.tolist()
    for i in range(n):
        if not ok_l[i]:
            continue
        if last_i == i - 1 and last_i >= 0:
            s = nxt_l[last_i][last_s]
        else:
            s = nearest(q_start if last_i < 0 else S[last_i, last_s], i)
        slots[i] = s
        last_i, last_s = i, s
    return slots

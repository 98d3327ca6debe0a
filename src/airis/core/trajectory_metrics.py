"""Trajectory accuracy: association, Umeyama alignment, ATE, RPE and loop closure error.

The numbers match evo 1.38 (``evo_ape tum ref est -a`` and ``evo_rpe tum ref est
--delta 1 --delta_unit m --all_pairs``, translation part and rotation angle) and are
tested against evo's Python API:

* :func:`associate` pairs an estimate with a reference like
  ``evo.core.sync.associate_trajectories(ref, est, max_diff)``: the trajectory with
  fewer poses keeps the poses that have a partner within ``max_dt``; with
  ``method="nearest"`` (evo's default, used by :func:`ate` and :func:`rpe` unless told
  otherwise) the partner is the nearest pose in time, with ``method="interpolate"``
  the denser trajectory is interpolated at those stamps (linear position, slerp).
* :func:`umeyama` is Umeyama's closed form (1991); :func:`ate` aligns the estimate to
  the reference with it (SE(3), as ``-a``) and reports statistics of
  ``|p_est - p_ref|`` and the RMSE of the z error (``ate_z_rmse``).
* :func:`rpe` uses evo's index pairs by path length (``filter_pairs_by_path``: for
  each pose the later pose whose travelled distance is nearest to ``delta``, kept
  when within ``rel_tol * delta``) and the relative error
  ``E = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j)``.
* :func:`closure` is the paper's Eq. 10: ``x_o = x_s - x_e`` (etc.) and
  ``RTE = sqrt(x_o^2 + y_o^2 + z_o^2)``. ERRATA 05: this "RTE" is the start-to-end
  closure distance, not the usual relative error; the components are reported as
  absolute values, as in Table 1.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
from typing import Literal, NamedTuple

import numpy as np

from airis.core.geometry import pose_matrices, quat_slerp, rotation_angle_between
from airis.core.trajectory import PoseTrajectory
from airis.errors import InputError

__all__ = [
    "AteResult",
    "Closure",
    "Poses",
    "RpeResult",
    "associate",
    "ate",
    "closure",
    "interpolate",
    "matching_indices",
    "path_pairs",
    "rpe",
    "summary",
    "umeyama",
]

SyncMethod = Literal["nearest", "interpolate"]


def matching_indices(
    t_short: np.ndarray, t_long: np.ndarray, max_dt: float
) -> tuple[np.ndarray, np.ndarray]:
    """For each stamp of ``t_short`` the nearest stamp of ``t_long`` within ``max_dt``.

    Ties go to the earlier stamp (as evo's ``matching_time_indices``).

    Args:
        t_short: stamps (N,) [s].
        t_long: increasing stamps (M,) [s].
        max_dt: largest accepted time difference [s].

    Returns:
        Index arrays ``(i_short, i_long)`` of the matches.
    """
    t_short = np.asarray(t_short, dtype=float)
    t_long = np.asarray(t_long, dtype=float)
    inside = (t_short >= t_long[0] - max_dt) & (t_short <= t_long[-1] + max_dt)
    k = np.minimum(np.searchsorted(t_long, t_short, side="right"), t_long.size - 1)
    diff_ub = t_long[k] - t_short
    diff_lb = np.where(k > 0, t_short - t_long[np.maximum(k - 1, 0)], np.inf)
    take_ub = (diff_ub <= max_dt) & (diff_ub < diff_lb)
    take_lb = ~take_ub & (diff_lb <= max_dt) & (diff_lb <= diff_ub)
    ok = inside & (take_ub | take_lb)
    best = np.where(take_ub, k, k - 1)
    return np.flatnonzero(ok), best[ok]


def interpolate(traj: PoseTrajectory, t: np.ndarray) -> PoseTrajectory:
    """Poses of ``traj`` at stamps ``t`` (linear position, slerp; clamped at the ends)."""
    t = np.asarray(t, dtype=float)
    if traj.n < 2:
        raise ValueError("cannot interpolate a trajectory with fewer than 2 poses")
    idx = np.clip(np.searchsorted(traj.t, t, side="left"), 1, traj.n - 1)
    t0, t1 = traj.t[idx - 1], traj.t[idx]
    s = np.clip((t - t0) / (t1 - t0), 0.0, 1.0)
    p = traj.positions[idx - 1] + s[:, None] * (traj.positions[idx] - traj.positions[idx - 1])
    q = quat_slerp(traj.quaternions[idx - 1], traj.quaternions[idx], s)
    return PoseTrajectory(t, p, q, traj.name)


class Poses(NamedTuple):
    """Matched poses: stamps (N,) [s], positions (N, 3) [m], quaternions (N, 4) xyzw.

    Unlike a :class:`PoseTrajectory` the stamps may repeat (a nearest partner can be
    used twice, as in evo).
    """

    t: np.ndarray
    positions: np.ndarray
    quaternions: np.ndarray

    @property
    def n(self) -> int:
        """Number of poses."""
        return int(self.t.shape[0])

    def matrices(self) -> np.ndarray:
        """Poses as homogeneous transforms (N, 4, 4)."""
        return pose_matrices(self.positions, self.quaternions)


def _subset(traj: PoseTrajectory | Poses, idx: np.ndarray) -> Poses:
    return Poses(traj.t[idx], traj.positions[idx], traj.quaternions[idx])


def associate(
    est: PoseTrajectory,
    ref: PoseTrajectory,
    max_dt: float = 0.01,
    method: SyncMethod = "nearest",
) -> tuple[Poses, Poses]:
    """Pair the poses of an estimate and a reference by time, as evo does.

    The trajectory with fewer poses (the estimate on a tie) keeps those of its poses
    that have a pose of the other within ``max_dt``. The other trajectory gives, for
    each, its nearest pose (``"nearest"``) or its pose interpolated at that stamp
    (``"interpolate"``). The nearest partner may repeat.

    Returns:
        ``(est_matched, ref_matched)``, the same length.

    Raises:
        InputError: no stamp pairs within ``max_dt``.
    """
    ref_shorter = ref.n < est.n
    short, long = (ref, est) if ref_shorter else (est, ref)
    i_short, i_long = matching_indices(short.t, long.t, max_dt)
    if i_short.size == 0:
        raise InputError(
            f"no matching stamps between the estimate and the reference within {max_dt:g} s"
        )
    short_m = _subset(short, i_short)
    if method == "interpolate":
        it = interpolate(long, short_m.t)
        long_m = Poses(it.t, it.positions, it.quaternions)
    elif method == "nearest":
        long_m = _subset(long, i_long)
    else:
        raise ValueError(f"method must be 'nearest' or 'interpolate', got {method!r}")
    return (long_m, short_m) if ref_shorter else (short_m, long_m)


def umeyama(
    src: np.ndarray, dst: np.ndarray, with_scale: bool = False
) -> tuple[np.ndarray, np.ndarray, float]:
    """Least-squares similarity ``dst ~ s R src + t`` (Umeyama 1991).

    Args:
        src: points (N, 3).
        dst: corresponding points (N, 3).
        with_scale: also estimate the scale ``s`` (else ``s = 1``).

    Returns:
        ``(R (3, 3), t (3,), s)``.

    Raises:
        InputError: fewer than 2 distinct point pairs or collinear points make the
            alignment undefined (evo refuses these too).
    """
    x = np.asarray(src, dtype=float)
    y = np.asarray(dst, dtype=float)
    if x.shape != y.shape or x.ndim != 2 or x.shape[1] != 3:
        raise ValueError(f"src and dst must both be (N, 3), got {x.shape} and {y.shape}")
    mx, my = x.mean(axis=0), y.mean(axis=0)
    xc, yc = x - mx, y - my
    var_x = np.sum(xc * xc) / x.shape[0]
    cov = yc.T @ xc / x.shape[0]
    u, d, vt = np.linalg.svd(cov)
    if np.count_nonzero(d > np.finfo(float).eps) < 2:
        raise InputError("trajectory alignment is degenerate (too few or collinear positions)")
    S = np.eye(3)
    if np.linalg.det(u) * np.linalg.det(vt) < 0.0:
        S[2, 2] = -1.0
    R = u @ S @ vt
    s = float(np.trace(np.diag(d) @ S) / var_x) if with_scale else 1.0
    t = my - s * R @ mx
    return R, t, s


@dataclass(frozen=True, eq=False)
class AteResult:
    """Absolute trajectory error (positions) of :func:`ate`.

    Attributes:
        rmse, mean, median, std, min, max: statistics of ``|p_est - p_ref|`` [m].
        z_rmse: RMSE of the z error after alignment [m].
        n: number of pose pairs.
        errors: ``|p_est - p_ref|`` per pair (n,) [m].
        R, t, s: the alignment ``p -> s R p + t`` applied to the estimate.
    """

    rmse: float
    mean: float
    median: float
    std: float
    min: float
    max: float
    z_rmse: float
    n: int
    errors: np.ndarray
    R: np.ndarray
    t: np.ndarray
    s: float

    @property
    def alignment(self) -> np.ndarray:
        """The alignment as a 4x4 matrix ``[[s R, t], [0, 1]]`` (estimate -> reference)."""
        A = np.eye(4)
        A[:3, :3] = self.s * self.R
        A[:3, 3] = self.t
        return A


@dataclass(frozen=True, eq=False)
class RpeResult:
    """Relative pose error of :func:`rpe`.

    Attributes:
        trans_rmse: RMSE of the translation of ``E`` [m] (``rpe_trans_m``).
        rot_rmse_deg: RMSE of the rotation angle of ``E`` [deg] (``rpe_rot_deg``).
        n: number of pose pairs.
        pairs: index pairs (n, 2) into the associated poses.
        trans_errors: per pair [m].
        rot_errors_deg: per pair [deg].
    """

    trans_rmse: float
    rot_rmse_deg: float
    n: int
    pairs: np.ndarray
    trans_errors: np.ndarray
    rot_errors_deg: np.ndarray

    @property
    def rpe_trans_m(self) -> float:
        """Alias of :attr:`trans_rmse` (the JSON key)."""
        return self.trans_rmse

    @property
    def rpe_rot_deg(self) -> float:
        """Alias of :attr:`rot_rmse_deg` (the JSON key)."""
        return self.rot_rmse_deg


def _rmse(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(x**2)))


def ate(
    est: PoseTrajectory,
    ref: PoseTrajectory,
    align: Literal["se3", "sim3", "none"] = "se3",
    *,
    max_dt: float = 0.01,
    sync: SyncMethod = "nearest",
) -> AteResult:
    """Absolute trajectory error of the positions (``evo_ape tum ref est -a``).

    Args:
        est: estimated trajectory.
        ref: reference (ground truth).
        align: ``"se3"`` (Umeyama without scale, evo's ``-a``), ``"sim3"`` (``-as``)
            or ``"none"`` (e.g. ENU ATE of a GPS-fused run).
        max_dt: association tolerance [s].
        sync: association method (:func:`associate`).

    Returns:
        The statistics of ``|p_est - p_ref|``, the z RMSE and the alignment.
    """
    e, r = associate(est, ref, max_dt, sync)
    p = e.positions
    R, t, s = np.eye(3), np.zeros(3), 1.0
    if align != "none":
        if align not in {"se3", "sim3"}:
            raise ValueError(f"align must be 'se3', 'sim3' or 'none', got {align!r}")
        R, t, s = umeyama(p, r.positions, with_scale=align == "sim3")
        p = s * p @ R.T + t
    diff = p - r.positions
    errors = np.linalg.norm(diff, axis=1)
    return AteResult(
        rmse=_rmse(errors),
        mean=float(np.mean(errors)),
        median=float(np.median(errors)),
        std=float(np.std(errors)),
        min=float(np.min(errors)),
        max=float(np.max(errors)),
        z_rmse=_rmse(diff[:, 2]),
        n=int(errors.size),
        errors=errors,
        R=R,
        t=t,
        s=float(s),
    )


def path_pairs(
    positions: np.ndarray, delta: float, rel_tol: float = 0.1, all_pairs: bool = True
) -> np.ndarray:
    """Index pairs ``(i, j)`` about ``delta`` metres of travelled path apart (as evo).

    With ``all_pairs`` every pose ``i`` pairs with the later pose whose travelled
    distance from ``i`` is nearest to ``delta`` (the first of equals), kept when within
    ``rel_tol * delta``. Otherwise consecutive pairs: a new index each time the path
    since the last one reaches ``delta``.

    Returns:
        (K, 2) int array.
    """
    p = np.asarray(positions, dtype=float)
    steps = np.linalg.norm(np.diff(p, axis=0), axis=1)
    if not all_pairs:
        ids, run = [0], 0.0
        for k, step in enumerate(steps.tolist(), start=1):
            run += step
            if run >= delta:
                ids.append(k)
                run = 0.0
        return np.column_stack([ids[:-1], ids[1:]]).astype(int).reshape(-1, 2)
    d = np.concatenate([[0.0], np.cumsum(steps)])
    n = d.size
    i = np.arange(n - 1)
    target = d[i] + delta
    hi = np.clip(np.searchsorted(d, target, side="left"), i + 1, n - 1)  # first d >= target
    lo = np.maximum(hi - 1, i + 1)
    lo = np.maximum(np.searchsorted(d, d[lo], side="left"), i + 1)  # first of equal values
    err_hi = np.abs((d[hi] - d[i]) - delta)
    err_lo = np.abs((d[lo] - d[i]) - delta)
    j = np.where(err_lo <= err_hi, lo, hi)
    err = np.minimum(err_lo, err_hi)
    keep = err <= delta * rel_tol
    return np.column_stack([i[keep], j[keep]])


def rpe(
    est: PoseTrajectory,
    ref: PoseTrajectory,
    delta: float = 1.0,
    unit: Literal["m"] = "m",
    *,
    all_pairs: bool = True,
    rel_tol: float = 0.1,
    max_dt: float = 0.01,
    sync: SyncMethod = "nearest",
) -> RpeResult:
    """Relative pose error over ``delta`` metres of path (``evo_rpe --delta 1 --delta_unit m``).

    Pairs come from the estimate's path (evo's default). Alignment does not change
    the RPE (rigid), so none is applied.

    Returns:
        RMSE of ``|t(E)|`` and of the rotation angle of ``E``, per-pair errors.

    Raises:
        InputError: no pair of poses ``delta`` apart (trajectory too short).
    """
    if unit != "m":
        raise ValueError(f"unit must be 'm', got {unit!r}")
    e, r = associate(est, ref, max_dt, sync)
    pairs = path_pairs(e.positions, delta, rel_tol, all_pairs)
    if pairs.shape[0] == 0:
        raise InputError(f"no pose pairs {delta:g} m of path apart: trajectory too short")
    P, Q = e.matrices(), r.matrices()
    i, j = pairs[:, 0], pairs[:, 1]
    P_rel = np.linalg.inv(P[i]) @ P[j]
    Q_rel = np.linalg.inv(Q[i]) @ Q[j]
    E = np.linalg.inv(Q_rel) @ P_rel
    trans = np.linalg.norm(E[:, :3, 3], axis=1)
    rot = np.degrees(rotation_angle_between(np.eye(3), E[:, :3, :3]))
    return RpeResult(_rmse(trans), _rmse(rot), int(pairs.shape[0]), pairs, trans, rot)


class Closure(NamedTuple):
    """Start-to-end closure error (Eq. 10): absolute components and the norm [m]."""

    x_o: float
    y_o: float
    z_o: float
    rte: float


def closure(est: PoseTrajectory) -> Closure:
    """Eq. 10: ``|p_start - p_end|`` per axis and ``RTE = sqrt(x_o^2 + y_o^2 + z_o^2)``."""
    o = est.positions[0] - est.positions[-1]  # x_o = x_s - x_e, ...
    x_o, y_o, z_o = np.abs(o).tolist()
    return Closure(x_o, y_o, z_o, float(np.linalg.norm(o)))


def summary(
    est: PoseTrajectory,
    ref: PoseTrajectory | None,
    *,
    delta_m: float = 1.0,
    max_dt: float = 0.01,
    sync: SyncMethod = "nearest",
) -> dict[str, float]:
    """The per-method accuracy numbers of ``airis slam run --json``.

    Returns:
        ``rte``, ``x_o``, ``y_o``, ``z_o`` (Eq. 10, from the estimate alone) and, given a
        reference, ``ate_rmse`` (SE(3)-aligned), ``ate_z_rmse``, ``ate_enu_rmse``
        (unaligned), ``rpe_trans_m``, ``rpe_rot_deg`` (delta ``delta_m``, all pairs);
        NaN where undefined (no reference, too short for RPE, degenerate alignment).
    """
    c = closure(est)
    out = {"rte": c.rte, "x_o": c.x_o, "y_o": c.y_o, "z_o": c.z_o}
    nan = float("nan")
    out |= dict.fromkeys(
        ("ate_rmse", "ate_z_rmse", "ate_enu_rmse", "rpe_trans_m", "rpe_rot_deg"), nan
    )
    if ref is None:
        return out
    out["ate_enu_rmse"] = ate(est, ref, "none", max_dt=max_dt, sync=sync).rmse
    with contextlib.suppress(InputError):
        a = ate(est, ref, "se3", max_dt=max_dt, sync=sync)
        out["ate_rmse"], out["ate_z_rmse"] = a.rmse, a.z_rmse
    with contextlib.suppress(InputError):
        r = rpe(est, ref, delta_m, max_dt=max_dt, sync=sync)
        out["rpe_trans_m"], out["rpe_rot_deg"] = r.trans_rmse, r.rot_rmse_deg
    return out

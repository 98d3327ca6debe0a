"""GPS in factor mode (paper 05, Sec. 3.2): the covariance gate and the local-to-ENU alignment.

The paper adds GPS "when the estimated position covariance is larger than the received GPS
position covariance" (Sec. 3.2; no numbers given, ERRATA 05). :class:`GpsGate` is that test
(horizontal by default: the trace of the horizontal block against the fix's).

While the smoother runs in a local gravity-aligned frame with unknown yaw (yaw is unobservable
at start-up), :class:`EnuAligner` collects (local L1 position, ENU fix) pairs and, once the
horizontal travel reaches ``align_min_distance``, solves the 4-DOF alignment
``p_enu = Rz(ψ) p_local + t`` by weighted least squares: ``t_z`` is the weighted mean of the
vertical offsets (vertical variances); ``ψ, t_xy`` are the weighted 2-D Procrustes solution with
per-fix isotropic weights ``2 / (σ_e² + σ_n²)``, which is the exact minimizer. The caller then
re-expresses its states in ENU (``T_enu_local @ T_local_L1``) or re-initializes the smoother
there. UKF mode is :mod:`airis.slam.gps_ukf`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, NamedTuple

import numpy as np

from airis.core.checks import require_choice, require_finite
from airis.errors import InputError

__all__ = ["EnuAligner", "EnuAlignment", "GpsGate", "align_yaw_translation"]

GateAxes = Literal["horizontal", "all"]


def _as_cov(var) -> np.ndarray:
    c = np.asarray(var, dtype=float)
    return np.diag(c.reshape(3)) if c.size == 3 else c.reshape(3, 3)


@dataclass(frozen=True)
class GpsGate:
    """Whether a fix enters the smoother: only when it is more certain than the estimate.

    Attributes:
        enabled: False rejects every fix (``--gps off``).
        axes: ``"horizontal"`` compares ``Σxx + Σyy`` with the fix's ``σe² + σn²``;
            ``"all"`` compares the full traces.
    """

    enabled: bool = True
    axes: GateAxes = "horizontal"

    def __post_init__(self):
        require_choice("axes", self.axes, ("horizontal", "all"))

    def accept(self, position_cov: np.ndarray, fix_var: np.ndarray) -> bool:
        """True when enabled and the estimate's position covariance exceeds the fix's.

        Args:
            position_cov: (3, 3) [m²], e.g. ``FixedLagSmoother.position_covariance()``.
            fix_var: the fix's variances (3,) or covariance (3, 3) [m²].
        """
        if not self.enabled:
            return False
        P, F = _as_cov(position_cov), _as_cov(fix_var)
        n = 2 if self.axes == "horizontal" else 3
        return bool(np.trace(P[:n, :n]) > np.trace(F[:n, :n]))


class EnuAlignment(NamedTuple):
    """A 4-DOF local-to-ENU alignment ``p_enu = Rz(yaw) p_local + t``.

    Attributes:
        yaw: [rad]; t: (3,) [m]; T_enu_local: (4, 4); rms: weighted-fit residual rms [m];
        n: number of fixes used.
    """

    yaw: float
    t: np.ndarray
    T_enu_local: np.ndarray
    rms: float
    n: int


def align_yaw_translation(
    p_local: np.ndarray, p_enu: np.ndarray, var: np.ndarray | None = None
) -> EnuAlignment:
    """Weighted least-squares yaw + translation from local positions to ENU fixes.

    Args:
        p_local: (N, 3) positions in the local frame [m] (N >= 2, spread horizontally).
        p_enu: (N, 3) the matching fixes [m].
        var: (N, 3) fix variances [m²] (ones if None).

    Returns:
        The :class:`EnuAlignment` minimizing ``Σ w_xy |Δxy|² + Σ w_z Δz²``.
    """
    q = np.asarray(p_local, dtype=float).reshape(-1, 3)
    y = np.asarray(p_enu, dtype=float).reshape(-1, 3)
    v = np.ones_like(q) if var is None else np.asarray(var, dtype=float).reshape(-1, 3)
    if len(q) < 2 or len(y) != len(q) or len(v) != len(q):
        raise ValueError("need >= 2 matching local positions, fixes and variances")
    w = 2.0 / (v[:, 0] + v[:, 1])
    wz = 1.0 / v[:, 2]
    qc = (w[:, None] * q[:, :2]).sum(0) / w.sum()
    yc = (w[:, None] * y[:, :2]).sum(0) / w.sum()
    a, b = q[:, :2] - qc, y[:, :2] - yc
    s = np.sum(w * (a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]))
    c = np.sum(w * (a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1]))
    yaw = float(np.arctan2(s, c))
    cy, sy = np.cos(yaw), np.sin(yaw)
    R2 = np.array([[cy, -sy], [sy, cy]])
    t = np.empty(3)
    t[:2] = yc - R2 @ qc
    t[2] = float(np.sum(wz * (y[:, 2] - q[:, 2])) / wz.sum())
    T = np.eye(4)
    T[:2, :2] = R2
    T[:3, 3] = t
    res = y - (q @ T[:3, :3].T + t)
    rms = float(np.sqrt(np.mean(np.sum(res * res, axis=1))))
    return EnuAlignment(yaw, t, T, rms, len(q))


class EnuAligner:
    """Accumulates (local position, ENU fix) pairs and aligns once there is enough travel.

    Args:
        align_min_distance: horizontal distance [m] the local positions must span from the
            first one before :meth:`solve` answers (yaw needs a baseline).
    """

    def __init__(self, align_min_distance: float = 10.0):
        self.align_min_distance = require_finite(
            "align_min_distance", align_min_distance, lo=0.0, lo_open=True
        )
        self._q: list[np.ndarray] = []
        self._y: list[np.ndarray] = []
        self._v: list[np.ndarray] = []
        self._span = 0.0

    def add(self, p_local: np.ndarray, enu: np.ndarray, var: np.ndarray) -> None:
        """Add one pair: the local L1 position at the fix time and the fix (3,) with variances."""
        q = np.asarray(p_local, dtype=float).reshape(3)
        y = np.asarray(enu, dtype=float).reshape(3)
        v = np.diag(_as_cov(var)).copy()
        if not (np.isfinite(q).all() and np.isfinite(y).all()) or np.any(v <= 0):
            raise InputError("gps fix must be finite with positive variances", param="gps")
        self._q.append(q)
        self._y.append(y)
        self._v.append(v)
        self._span = max(self._span, float(np.hypot(*(q[:2] - self._q[0][:2]))))

    @property
    def travel(self) -> float:
        """Largest horizontal distance [m] of a local position from the first one."""
        return self._span

    @property
    def ready(self) -> bool:
        """Whether the travel reached ``align_min_distance``."""
        return len(self._q) >= 2 and self._span >= self.align_min_distance

    def solve(self) -> EnuAlignment | None:
        """The alignment from all pairs so far, or None while not :attr:`ready`."""
        if not self.ready:
            return None
        return align_yaw_translation(np.array(self._q), np.array(self._y), np.array(self._v))

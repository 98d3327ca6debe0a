"""Joint wear criterion of Kot et al. (paper 12), Eqs. 4-10.

* Eq. 4  W_j = Σ_i |τ_ij ω_ij| Δt_i — mechanical work of joint j with absolute power.
  ``Δt_i`` are trapezoidal weights (t_{i+1} − t_{i−1})/2 (half steps at the two ends),
  which equal the paper's constant Δt on a uniform grid except at the two end samples,
  where rest-to-rest trajectories have ω = 0 anyway; on non-uniform (user TUM) time
  stamps it stays a second-order quadrature of Eq. 3.
* Eq. 5  w_j = W_j / (τ_mj ω_mj) — relative wear factor with the manufacturer's ratings.
* Eq. 6  A = mean_j w_j;  Eq. 7  σ = population standard deviation of w_j.
* Eq. 8  f_f = A/2 + σ/2.
* Eqs. 9-10  imp_W^B = 100(1 − f_f^B/f_f^W),  imp_A^B = 100(1 − f_f^B/f_f^A).

ERRATA 12: the ratings are Table 1's (UR3: 56/56/28/12/12/12 N·m, π/π/π/2π/2π/2π rad/s),
not the URDF's effort limits.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from airis.errors import AirisError


@dataclass(frozen=True)
class JointRatings:
    """Manufacturer's maximal permissible torque and angular velocity per joint.

    Attributes:
        torque: τ_m per joint [N·m].
        velocity: ω_m per joint [rad/s].
        source: where the numbers come from.
    """

    torque: np.ndarray
    velocity: np.ndarray
    source: str = ""

    def __post_init__(self) -> None:
        tau = np.asarray(self.torque, dtype=float)
        om = np.asarray(self.velocity, dtype=float)
        if tau.shape != om.shape or tau.ndim != 1:
            raise ValueError("torque and velocity ratings must be 1-D of equal length")
        if np.any(tau <= 0) or np.any(om <= 0):
            raise ValueError("ratings must be positive")
        tau.setflags(write=False)
        om.setflags(write=False)
        object.__setattr__(self, "torque", tau)
        object.__setattr__(self, "velocity", om)


#: Table 1 of the paper (UR3) and the UR5 datasheet values, for w_j (Eq. 5).
RATINGS: dict[str, JointRatings] = {
    "ur3": JointRatings(
        torque=np.array([56.0, 56.0, 28.0, 12.0, 12.0, 12.0]),
        velocity=np.array([1, 1, 1, 2, 2, 2]) * np.pi,
        source="Kot et al. 2021, Table 1",
    ),
    "ur5": JointRatings(
        torque=np.array([150.0, 150.0, 150.0, 28.0, 28.0, 28.0]),
        velocity=np.full(6, np.pi),
        source="UR5 datasheet (CB3): 150/150/150/28/28/28 N·m, 180 deg/s",
    ),
    "ur10": JointRatings(
        torque=np.array([330.0, 330.0, 150.0, 56.0, 56.0, 56.0]),
        velocity=np.array([2.0, 2.0, 3.0, 6.0, 6.0, 6.0]) * np.pi / 3,
        source="UR10 datasheet (CB3): 330/330/150/56/56/56 N·m, 120/120/180/360 deg/s",
    ),
}


def ratings_for(robot: str) -> JointRatings:
    """Ratings of a known robot, with the valid names in the error."""
    if robot not in RATINGS:
        raise AirisError(f"no joint ratings for robot {robot!r}; known: {', '.join(RATINGS)}")
    return RATINGS[robot]


def time_weights(t: np.ndarray) -> np.ndarray:
    """Trapezoidal Δt_i for Eq. 4 on a possibly non-uniform grid t (N,) [s]."""
    t = np.asarray(t, dtype=float)
    w = np.empty_like(t)
    dt = np.diff(t)
    w[0] = dt[0] / 2
    w[-1] = dt[-1] / 2
    w[1:-1] = (dt[:-1] + dt[1:]) / 2
    return w


def joint_work(tau: np.ndarray, omega: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Eq. 4: W_j = Σ_i |τ_ij ω_ij| Δt_i for rows = samples (N, n); returns (n,) [J]."""
    return np.abs(tau * omega).T @ time_weights(t)


class WearScore(NamedTuple):
    """Eqs. 5-8 for one candidate: w (n,), A, σ and f_f, all in [s] (J / (N·m · rad/s))."""

    w: np.ndarray
    A: float
    sigma: float
    f_f: float


def wear_score(work: np.ndarray, ratings: JointRatings) -> WearScore:
    """Eqs. 5-8 from the per-joint work W (n,) [J]."""
    w = np.asarray(work, dtype=float) / (ratings.torque * ratings.velocity)  # Eq. 5
    A = float(np.mean(w))  # Eq. 6
    sigma = float(np.sqrt(np.mean((w - A) ** 2)))  # Eq. 7 (population)
    return WearScore(w=w, A=A, sigma=sigma, f_f=A / 2 + sigma / 2)  # Eq. 8


def improvement(f_best: float, f_ref: float) -> float:
    """Eqs. 9/10: 100·(1 − f_f^B / f_f^ref) [%]; NaN when f_f^ref is 0 (nothing to improve)."""
    if f_ref == 0:
        return float("nan")
    return 100.0 * (1.0 - f_best / f_ref)

"""GPS loosely coupled through an unscented Kalman filter (paper 05, ``--gps ukf``).

The paper couples GPS with the IMU "through a UKF" and feeds the corrected state back to the
estimator; its parameters are not given (ERRATA 05). :class:`Ukf` is a generic additive-noise
UKF with Merwe's scaled sigma points (``alpha = 1e-3, beta = 2, kappa = 0`` by default):
``λ = α²(n + κ) - n``, points ``x ± columns of chol((n + λ) P)``, weights
``Wm0 = λ/(n+λ)``, ``Wc0 = Wm0 + 1 - α² + β``, ``Wi = 1/(2(n+λ))``. Means are accumulated about
the central point (Σ W = 1) to keep the large ``|Wm0|`` of a small ``α`` harmless.

:class:`GpsUkf` is the filter over ``x = [p (3), v (3)]`` in ENU: it is propagated by the
odometry increments (:meth:`GpsUkf.predict_increment`, ``p += Δp, v += Δv``) or by IMU
kinematics (:meth:`GpsUkf.predict`, constant acceleration with white-acceleration noise) and
updated by GPS fixes (``h(x) = p``). :meth:`GpsUkf.position_prior` is what goes back into the
smoother (e.g. ``FixedLagSmoother.add_gps(t, p, P)``); the caller should not also add the raw
fixes then (that would count them twice).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from airis.core.checks import require_finite
from airis.errors import InputError

__all__ = ["GpsUkf", "Ukf", "UkfParams", "merwe_weights"]


@dataclass(frozen=True)
class UkfParams:
    """Merwe scaled sigma-point parameters."""

    alpha: float = 1e-3
    beta: float = 2.0
    kappa: float = 0.0

    def __post_init__(self):
        require_finite("alpha", self.alpha, lo=0.0, hi=1.0, lo_open=True)
        require_finite("beta", self.beta, lo=0.0)
        require_finite("kappa", self.kappa)


def merwe_weights(n: int, p: UkfParams) -> tuple[np.ndarray, np.ndarray, float]:
    """``(Wm (2n+1,), Wc (2n+1,), λ)`` of Merwe's scaled unscented transform."""
    lam = p.alpha**2 * (n + p.kappa) - n
    wm = np.full(2 * n + 1, 1.0 / (2.0 * (n + lam)))
    wc = wm.copy()
    wm[0] = lam / (n + lam)
    wc[0] = wm[0] + 1.0 - p.alpha**2 + p.beta
    return wm, wc, lam


class Ukf:
    """Additive-noise unscented Kalman filter.

    Args:
        x0: initial state (n,).
        P0: initial covariance (n, n), SPD.
        params: :class:`UkfParams`.
    """

    def __init__(self, x0: np.ndarray, P0: np.ndarray, params: UkfParams | None = None):
        self.x = np.asarray(x0, dtype=float).copy()
        self.P = np.asarray(P0, dtype=float).copy()
        self.params = params or UkfParams()
        n = len(self.x)
        self.wm, self.wc, self.lam = merwe_weights(n, self.params)

    def sigma_points(self) -> np.ndarray:
        """(2n+1, n) sigma points of the current ``(x, P)``."""
        n = len(self.x)
        L = np.linalg.cholesky((n + self.lam) * self.P)
        return np.vstack([self.x, self.x + L.T, self.x - L.T])

    def _mean_cov(self, Y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        dY0 = Y - Y[0]
        mean = Y[0] + self.wm @ dY0
        d = Y - mean
        return mean, (self.wc[:, None] * d).T @ d, d

    def predict(self, f: Callable[[np.ndarray], np.ndarray], Q: np.ndarray) -> None:
        """``x ← f(x) + w``, ``w ~ N(0, Q)``; ``f`` maps (n,) -> (n,)."""
        X = self.sigma_points()
        Y = np.array([f(s) for s in X])
        self.x, P, _ = self._mean_cov(Y)
        self.P = 0.5 * (P + P.T) + Q

    def update(
        self, z: np.ndarray, h: Callable[[np.ndarray], np.ndarray], R: np.ndarray
    ) -> np.ndarray:
        """Fuse ``z = h(x) + r``, ``r ~ N(0, R)``; returns the innovation."""
        X = self.sigma_points()
        Z = np.array([h(s) for s in X])
        z_mean, S, dZ = self._mean_cov(Z)
        S = S + R
        x_mean = X[0] + self.wm @ (X - X[0])
        Pxz = (self.wc[:, None] * (X - x_mean)).T @ dZ
        K = np.linalg.solve(S, Pxz.T).T
        innov = np.asarray(z, dtype=float) - z_mean
        self.x = self.x + K @ innov
        P = self.P - K @ S @ K.T
        self.P = 0.5 * (P + P.T)
        return innov


class GpsUkf:
    """UKF over ``[p (3), v (3)]`` in ENU, propagated by odometry/IMU, corrected by GPS.

    Args:
        p0: initial position (3,) [m]; v0: initial velocity (3,) [m/s].
        sigma_p0, sigma_v0: initial sigmas [m], [m/s].
        params: :class:`UkfParams`.
        accel_noise: white-acceleration density of :meth:`predict` [m/s²/√Hz].
    """

    def __init__(
        self,
        p0: np.ndarray,
        v0: np.ndarray | None = None,
        *,
        sigma_p0: float = 1.0,
        sigma_v0: float = 0.5,
        params: UkfParams | None = None,
        accel_noise: float = 0.5,
    ):
        x0 = np.concatenate([np.asarray(p0, float).reshape(3), np.zeros(3) if v0 is None else v0])
        P0 = np.diag([sigma_p0**2] * 3 + [sigma_v0**2] * 3)
        self.ukf = Ukf(x0, P0, params)
        self.accel_noise = require_finite("accel_noise", accel_noise, lo=0.0)

    @property
    def x(self) -> np.ndarray:
        """State ``[p, v]`` (6,)."""
        return self.ukf.x

    @property
    def P(self) -> np.ndarray:
        """Covariance (6, 6)."""
        return self.ukf.P

    def predict(self, dt: float, accel: np.ndarray | None = None) -> None:
        """Kinematic step: ``p += v dt + ½ a dt², v += a dt`` (``a`` world acceleration without
        gravity, zeros if None) with white-acceleration process noise."""
        a = np.zeros(3) if accel is None else np.asarray(accel, dtype=float).reshape(3)
        q = self.accel_noise**2
        Q1 = q * np.array([[dt**3 / 3, dt**2 / 2], [dt**2 / 2, dt]])
        Q = np.kron(Q1, np.eye(3))

        def f(x):
            return np.concatenate([x[:3] + x[3:] * dt + 0.5 * a * dt * dt, x[3:] + a * dt])

        self.ukf.predict(f, Q)

    def predict_increment(
        self, delta_p: np.ndarray, delta_v: np.ndarray | None = None, Q: np.ndarray | None = None
    ) -> None:
        """Odometry step: ``p += Δp, v += Δv`` with increment covariance ``Q`` (6, 6) (or (3,)/(6,)
        variances; zeros if None) -- the smoother's motion since the last step."""
        u = np.concatenate(
            [np.asarray(delta_p, float).reshape(3), np.zeros(3) if delta_v is None else delta_v]
        )
        Qa = np.zeros(6) if Q is None else np.asarray(Q, dtype=float)
        if Qa.shape == (3,):
            Qa = np.r_[Qa, np.zeros(3)]
        Qm = np.diag(Qa) if Qa.shape == (6,) else Qa.reshape(6, 6)
        self.ukf.predict(lambda x: x + u, Qm)

    def update_gps(self, enu: np.ndarray, var: np.ndarray) -> np.ndarray:
        """Fuse a fix (3,) with variances (3,) or covariance (3, 3); returns the innovation."""
        z = np.asarray(enu, dtype=float).reshape(3)
        c = np.asarray(var, dtype=float)
        R = np.diag(c.reshape(3)) if c.size == 3 else c.reshape(3, 3)
        if not (np.isfinite(z).all() and np.isfinite(R).all()) or np.any(np.diag(R) <= 0):
            raise InputError("gps fix must be finite with positive variances", param="gps")
        return self.ukf.update(z, lambda x: x[:3], R)

    def position_prior(self) -> tuple[np.ndarray, np.ndarray]:
        """``(p (3,), P_pp (3, 3))``: the corrected position and its covariance, to feed back
        into the smoother as a position prior."""
        return self.ukf.x[:3].copy(), self.ukf.P[:3, :3].copy()

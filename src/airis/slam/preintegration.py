"""IMU preintegration (paper 05, Eq. 3) with gtsam, a numpy reference of Eq. 3, and Eq. 9.

:func:`make_params` builds gtsam's ``PreintegrationCombinedParams`` from named noise densities
(defaults: the simulator's IMU) and :func:`preintegrate` feeds it the zero-order-hold segments of
:func:`airis.slam.imu_propagation.imu_segments` -- ERRATA 05: each product term of Eq. 3 uses the
per-sample ``δt_k``, not ``Δt_ij``. The discrete scheme (gtsam's manifold preintegration)::

    Δp ← Δp + Δv δt + ½ ΔR a δt²,   Δv ← Δv + ΔR a δt,   ΔR ← ΔR Exp(ω δt)

with ``a = â - b_a``, ``ω = ω̂ - b_ω``. :func:`preintegrate_numpy` is the same in plain numpy and
serves as the independent test reference. gtsam's factors (``CombinedImuFactor``) take the
*tangent-space* preintegration (``PreintegratedCombinedMeasurements``), which integrates the
rotation in the tangent space of ``ΔR`` (first order in ``δt`` per step); it equals the manifold
form exactly when the rate's direction is constant and differs by O(δt · |ω|²) otherwise
(~1e-5 over 1 s at walking rates). :func:`preintegrate` returns that factor-ready object;
``manifold=True`` returns gtsam's manifold form, which equals Eq. 3 to rounding.

:func:`imu_residual` is Eq. 9 (position, velocity, rotation, bias residuals, 15 entries).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from airis.core.checks import require_finite
from airis.slam.imu_propagation import GRAVITY, ImuState, imu_segments, so3_exp

__all__ = [
    "ImuNoise",
    "imu_residual",
    "make_params",
    "preintegrate",
    "preintegrate_numpy",
]


@dataclass(frozen=True)
class ImuNoise:
    """Continuous-time IMU noise densities (the simulator's defaults).

    Attributes:
        acc_noise: accelerometer white noise [m/s²/√Hz].
        gyro_noise: gyroscope white noise [rad/s/√Hz].
        acc_bias_walk: accelerometer bias random walk [m/s³/√Hz].
        gyro_bias_walk: gyroscope bias random walk [rad/s²/√Hz].
        integration_sigma: position integration uncertainty [m/√Hz] (gtsam's
            ``integrationCovariance``).
    """

    acc_noise: float = 0.02
    gyro_noise: float = 0.002
    acc_bias_walk: float = 5e-4
    gyro_bias_walk: float = 2e-5
    integration_sigma: float = 1e-4

    def __post_init__(self):
        for name in (
            "acc_noise",
            "gyro_noise",
            "acc_bias_walk",
            "gyro_bias_walk",
            "integration_sigma",
        ):
            require_finite(name, getattr(self, name), lo=0.0, lo_open=True)


def make_params(noise: ImuNoise | None = None, gravity: float = 9.80665):
    """gtsam ``PreintegrationCombinedParams`` (z up, ``g = (0, 0, -gravity)``) from ``noise``."""
    import gtsam

    noise = noise or ImuNoise()
    p = gtsam.PreintegrationCombinedParams.MakeSharedU(gravity)
    eye = np.eye(3)
    p.setAccelerometerCovariance(eye * noise.acc_noise**2)
    p.setGyroscopeCovariance(eye * noise.gyro_noise**2)
    p.setIntegrationCovariance(eye * noise.integration_sigma**2)
    p.setBiasAccCovariance(eye * noise.acc_bias_walk**2)
    p.setBiasOmegaCovariance(eye * noise.gyro_bias_walk**2)
    return p


def preintegrate(
    params,
    imu,
    t0: float,
    t1: float,
    bias: np.ndarray | None = None,
    *,
    manifold: bool = False,
):
    """Preintegrate the IMU samples over ``[t0, t1]`` (Eq. 3, per-sample δt).

    Args:
        params: from :func:`make_params`.
        imu: object with ``t`` (N,), ``acc`` (N, 3), ``gyro`` (N, 3); the sample at or before
            ``t0`` holds from ``t0`` (zero-order hold).
        t0, t1: interval [s].
        bias: (6,) ``[b_a, b_ω]`` the preintegration is linearized at (zeros if None).
        manifold: return gtsam's manifold preintegration (equal to Eq. 3 to rounding, but not
            accepted by the factors) instead of the factor-ready tangent one.

    Returns:
        ``gtsam.PreintegratedCombinedMeasurements`` (or ``...Manifold``).
    """
    import gtsam

    b = np.zeros(6) if bias is None else np.asarray(bias, dtype=float)
    cb = gtsam.imuBias.ConstantBias(b[:3], b[3:])
    cls = (
        gtsam.PreintegratedCombinedMeasurementsManifold
        if manifold
        else gtsam.PreintegratedCombinedMeasurements
    )
    pim = cls(params, cb)
    idx, dt = imu_segments(imu.t, t0, t1)
    acc = np.asarray(imu.acc, dtype=float)
    gyro = np.asarray(imu.gyro, dtype=float)
    for k, d in zip(idx.tolist(), dt.tolist(), strict=True):
        pim.integrateMeasurement(acc[k], gyro[k], d)
    return pim


def preintegrate_numpy(
    t: np.ndarray,
    acc: np.ndarray,
    gyro: np.ndarray,
    ba: np.ndarray,
    bg: np.ndarray,
    t_end: float | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eq. 3 in numpy, the reference: ``(Δp (3,), Δv (3,), ΔR (3, 3))`` from ``t[0]`` to ``t_end``.

    Sample ``k`` holds on ``[t_k, t_{k+1})`` (the last one up to ``t_end``, default ``t[-1]``);
    each step uses its own ``δt_k`` (ERRATA 05), ``ΔR`` is the product of ``Exp(ω_k δt_k)``.
    """
    t = np.asarray(t, dtype=float)
    t_end = float(t[-1]) if t_end is None else float(t_end)
    dts = np.diff(np.append(t, t_end))
    a = np.asarray(acc, dtype=float) - ba
    w = np.asarray(gyro, dtype=float) - bg
    dR = np.eye(3)
    dp = np.zeros(3)
    dv = np.zeros(3)
    for k, d in enumerate(dts):
        if d <= 0:
            continue
        ra = dR @ a[k]
        dp = dp + dv * d + 0.5 * ra * d * d
        dv = dv + ra * d
        dR = dR @ so3_exp(w[k] * d)
    return dp, dv, dR


def imu_residual(
    state_i: ImuState,
    state_j: ImuState,
    dp: np.ndarray,
    dv: np.ndarray,
    dq: np.ndarray,
    dt: float,
    g: np.ndarray = GRAVITY,
) -> np.ndarray:
    """Eq. 9: the IMU residual (15,) ``[r_p, r_v, r_q, r_ba, r_bg]`` between two states.

    Args:
        state_i, state_j: IMU states (:class:`~airis.slam.imu_propagation.ImuState`).
        dp, dv: preintegrated position and velocity (3,) (at state i's bias).
        dq: preintegrated rotation, a quaternion xyzw (4,) or a matrix (3, 3).
        dt: ``Δt`` between the states [s].
        g: gravity (3,) in the world.

    Returns:
        ``R_iᵀ(p_j - p_i - v_i Δt - ½ g Δt²) - Δp``, ``R_iᵀ(v_j - v_i - g Δt) - Δv``,
        ``2 [Δq⁻¹ ⊗ q_i⁻¹ ⊗ q_j]_xyz`` (scalar part made non-negative), ``b_a,j - b_a,i``,
        ``b_ω,j - b_ω,i``.
    """
    Ri = np.asarray(state_i.R)
    r_p = Ri.T @ (state_j.p - state_i.p - state_i.v * dt - 0.5 * g * dt * dt) - dp
    r_v = Ri.T @ (state_j.v - state_i.v - g * dt) - dv
    dq = np.asarray(dq, dtype=float)
    q_d = Rotation.from_matrix(dq) if dq.shape == (3, 3) else Rotation.from_quat(dq)
    err = (q_d.inv() * Rotation.from_matrix(Ri).inv() * Rotation.from_matrix(state_j.R)).as_quat()
    if err[3] < 0:
        err = -err
    r_q = 2.0 * err[:3]
    return np.concatenate(
        [r_p, r_v, r_q, np.subtract(state_j.ba, state_i.ba), np.subtract(state_j.bg, state_i.bg)]
    )

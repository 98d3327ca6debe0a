"""A 6-axis IMU model driven by a pose spline, and the paper's IMU propagation (Eq. 2).

**Frames.** The spline moves the horizontal lidar L1 (``T_world_L1(t)``); the IMU frame I
sits at ``T_L1_I`` (paper Eq. 7: R = I, H = (x_I, 0, −0.125) m, x_I garbled, ERRATA).
The IMU reads the specific force of its own origin r = H in its own axes,

    f = R_WIᵀ (a_I − g),   a_I = p̈ + R_WL1 (α × r + ω × (ω × r)),   R_WI = R_WL1 R_L1_I,

and the body rate ω_I = R_L1_Iᵀ ω with ω, α the body-frame rate and angular acceleration
of L1 (from :class:`~airis.core.pose_spline.PoseSpline`). World gravity
g = (0, 0, −9.80665) m/s², so a level IMU at rest reads f = (0, 0, +9.80665).

**Sampling** (``ImuModel.sampling``). Real MEMS IMUs sample internally at kHz and
output coning/sculling-compensated *increments* over each output interval. The default
``"interval"`` models that: sample k (stamped t_k) covers [t_k, t_k + Δt] and reports

    gyro_k = Log(R_WI(t_k)ᵀ R_WI(t_k+1)) / Δt,
    acc_k  = R_WI(t_k)ᵀ ((v_I(t_k+1) − v_I(t_k)) / Δt − g),   v_I = ṗ + R_WL1 (ω × r),

i.e. the delta-angle and the delta-velocity in the body frame at the interval's start,
divided by Δt (∫ R_WI(t_k)ᵀ R_WI(t) f(t) dt = R_WI(t_k)ᵀ (Δv_I − g Δt) exactly). With these
the first-order Eq. 2 is exact for velocity, trapezoidal for position and off by
θ³/12 per step in rotation, so a noise-free run retraces the trajectory to micrometres
(the issue's "within 1 mm over 10 s"). ``"instant"`` reports f and ω at t_k (a point
sample); Eq. 2 then lags the attitude by half a sample, which tilts gravity into the
horizontal and drifts by decimetres over 10 s of walking.

**Noise** (per axis, independent): white noise of density ``acc_noise`` [m/s²/√Hz] and
``gyro_noise`` [rad/s/√Hz], discretised as σ_d = density · √rate; biases random walks
b_k+1 = b_k + density · √Δt · N(0, 1) with the issue's "bias walks 5e-4 / 2e-5" read as
densities ``acc_bias_walk`` [m/s³/√Hz] and ``gyro_bias_walk`` [rad/s²/√Hz]. The initial
biases have the issue's magnitudes **per axis** (0.05 m/s², 0.3 °/s), each with a random
sign drawn from the generator (a datasheet's turn-on bias is per axis).

**Eq. 2** (:func:`integrate_imu`), with â, ω̂ the measurement of sample k applied over
[t_k, t_k+1], δt = t_k+1 − t_k:

    v_k+1 = v_k + g δt + R_k (â_k − b_a) δt
    p_k+1 = p_k + v_k δt + ½ g δt² + ½ R_k (â_k − b_a) δt²
    q_k+1 = q_k ⊗ [½ δt (ω̂_k − b_ω), 1]   (Hamilton, then normalised)

The normalisation does not change the rotation the product represents; it keeps the
quaternion a unit one as every implementation does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, NamedTuple

import numpy as np
from scipy.spatial.transform import Rotation

from airis.core.checks import require_choice, require_finite
from airis.core.pose_spline import PoseSpline

__all__ = [
    "GRAVITY",
    "ImuData",
    "ImuModel",
    "ImuState",
    "ImuTruth",
    "integrate_imu",
    "simulate_imu",
]

#: gravity in the world frame (z up) [m/s²]
GRAVITY = np.array([0.0, 0.0, -9.80665])


@dataclass(frozen=True)
class ImuModel:
    """IMU noise model and output rate (defaults: the issue's 200 Hz IMU).

    Attributes:
        rate_hz: output rate [Hz].
        acc_noise: accelerometer white-noise density [m/s²/√Hz].
        gyro_noise: gyroscope white-noise density [rad/s/√Hz].
        acc_bias_walk: accelerometer bias random-walk density [m/s³/√Hz].
        gyro_bias_walk: gyroscope bias random-walk density [rad/s²/√Hz].
        acc_bias_init: initial accelerometer bias per axis, random sign [m/s²].
        gyro_bias_init: initial gyroscope bias per axis, random sign [rad/s] (0.3 °/s).
        sampling: ``"interval"`` (increments over each output interval, default) or
            ``"instant"`` (point samples); see the module docstring.
    """

    rate_hz: float = 200.0
    acc_noise: float = 0.02
    gyro_noise: float = 0.002
    acc_bias_walk: float = 5e-4
    gyro_bias_walk: float = 2e-5
    acc_bias_init: float = 0.05
    gyro_bias_init: float = math.radians(0.3)
    sampling: Literal["interval", "instant"] = "interval"

    def __post_init__(self) -> None:
        require_finite("imu.rate_hz", self.rate_hz, lo=0.0, lo_open=True)
        for name in (
            "acc_noise",
            "gyro_noise",
            "acc_bias_walk",
            "gyro_bias_walk",
            "acc_bias_init",
            "gyro_bias_init",
        ):
            require_finite(f"imu.{name}", getattr(self, name), lo=0.0)
        require_choice("imu.sampling", self.sampling, ("interval", "instant"))

    @property
    def dt(self) -> float:
        """Sample interval [s]."""
        return 1.0 / self.rate_hz

    @property
    def acc_sigma(self) -> float:
        """Discrete accelerometer white-noise std per sample [m/s²]."""
        return self.acc_noise * math.sqrt(self.rate_hz)

    @property
    def gyro_sigma(self) -> float:
        """Discrete gyroscope white-noise std per sample [rad/s]."""
        return self.gyro_noise * math.sqrt(self.rate_hz)


@dataclass(frozen=True, eq=False)
class ImuData:
    """IMU samples: ``acc`` specific force [m/s²] and ``gyro`` rate [rad/s] in the IMU frame.

    Attributes:
        t: sample stamps (N,) [s], strictly increasing.
        acc: specific force (N, 3) [m/s²]; a level IMU at rest reads (0, 0, +9.80665).
        gyro: angular rate (N, 3) [rad/s].
    """

    t: np.ndarray
    acc: np.ndarray
    gyro: np.ndarray

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        acc = np.asarray(self.acc, dtype=float)
        gyro = np.asarray(self.gyro, dtype=float)
        if t.ndim != 1:
            raise ValueError(f"t must have shape (N,), got {t.shape}")
        n = t.shape[0]
        if acc.shape != (n, 3) or gyro.shape != (n, 3):
            raise ValueError(
                f"acc and gyro must have shape ({n}, 3), got {acc.shape} and {gyro.shape}"
            )
        if n > 1 and not np.all(np.diff(t) > 0.0):
            raise ValueError("imu stamps must be strictly increasing")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "acc", acc)
        object.__setattr__(self, "gyro", gyro)

    @property
    def n(self) -> int:
        """Number of samples."""
        return int(self.t.shape[0])


@dataclass(frozen=True, eq=False)
class ImuTruth:
    """What the simulator knows about each sample k (stamp t_k).

    Attributes:
        t: sample stamps (N,) [s].
        acc: noise- and bias-free specific force (N, 3) [m/s²].
        gyro: noise- and bias-free rate (N, 3) [rad/s].
        bias_acc: accelerometer bias in sample k (N, 3) [m/s²].
        bias_gyro: gyroscope bias in sample k (N, 3) [rad/s].
        p: IMU origin in the world at t_k (N, 3) [m].
        v: IMU origin velocity in the world at t_k (N, 3) [m/s].
        R: IMU orientation ``R_world_I`` at t_k (N, 3, 3).
    """

    t: np.ndarray
    acc: np.ndarray
    gyro: np.ndarray
    bias_acc: np.ndarray
    bias_gyro: np.ndarray
    p: np.ndarray
    v: np.ndarray
    R: np.ndarray


class ImuState(NamedTuple):
    """IMU states from :func:`integrate_imu` at the sample stamps."""

    t: np.ndarray  #: stamps (N,) [s]
    p: np.ndarray  #: positions in the world (N, 3) [m]
    v: np.ndarray  #: velocities in the world (N, 3) [m/s]
    R: np.ndarray  #: orientations R_world_I (N, 3, 3)


def _imu_kinematics(
    spline: PoseSpline, T_L1_I: np.ndarray, t: np.ndarray
) -> tuple[Rotation, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Rotation R_WI, IMU position, velocity and acceleration, body rate ω_I at ``t``."""
    R_L1_I = T_L1_I[:3, :3]
    r = T_L1_I[:3, 3]
    rot_wl = spline.rotations(t)
    R_wl = rot_wl.as_matrix().reshape(-1, 3, 3)
    w = spline.angular_velocity(t)  # body rates of L1
    alpha = spline.angular_acceleration(t)
    wxr = np.cross(w, r)
    p_i = spline.position(t) + R_wl @ r
    v_i = spline.velocity(t) + np.einsum("nij,nj->ni", R_wl, wxr)
    a_i = spline.acceleration(t) + np.einsum(
        "nij,nj->ni", R_wl, np.cross(alpha, r) + np.cross(w, wxr)
    )
    rot_wi = rot_wl * Rotation.from_matrix(R_L1_I)
    return rot_wi, p_i, v_i, a_i, w @ R_L1_I  # R_L1_Iᵀ ω row-wise


def simulate_imu(
    spline: PoseSpline,
    T_L1_I: np.ndarray,
    t_start: float,
    t_end: float,
    model: ImuModel,
    rng: np.random.Generator | None,
    noise: bool = True,
    g: np.ndarray = GRAVITY,
) -> tuple[ImuData, ImuTruth]:
    """Simulate IMU samples at ``model.rate_hz`` from ``t_start`` on.

    Sample k is stamped t_k = t_start + k Δt; with ``"interval"`` sampling it describes
    [t_k, t_k + Δt], so the last sample ends at or before ``t_end``.

    Args:
        spline: motion of L1 in the world.
        T_L1_I: IMU pose in L1 (4, 4).
        t_start: first stamp [s], inside the spline.
        t_end: end of the last sample [s], inside the spline.
        model: noise model and rate.
        rng: generator for biases and noise (may be None when ``noise`` is False).
        noise: add white noise and biases (False: exact measurements, zero biases).
        g: world gravity (3,) [m/s²].

    Returns:
        The measurements and the truth (clean measurements, biases, IMU states).

    Raises:
        ValueError: times outside the spline, fewer than one sample, or ``noise``
            without ``rng``.
    """
    T_L1_I = np.asarray(T_L1_I, dtype=float)
    g = np.asarray(g, dtype=float)
    dt = model.dt
    n = math.floor((t_end - t_start) * model.rate_hz + 1e-9)
    if model.sampling == "instant":
        n += 1  # point samples may sit on t_end itself
    if n < 1:
        raise ValueError(f"no imu sample fits in [{t_start}, {t_end}] s")
    k = np.arange(n)
    t = t_start + k * dt
    if model.sampling == "interval":
        tt = t_start + np.arange(n + 1) * dt
        rot, p_i, v_i, _a_i, _w = _imu_kinematics(spline, T_L1_I, tt)
        gyro = (rot[:-1].inv() * rot[1:]).as_rotvec().reshape(-1, 3) / dt
        dv = (v_i[1:] - v_i[:-1]) / dt - g
        R_wi = rot.as_matrix().reshape(-1, 3, 3)
        acc = np.einsum("nji,nj->ni", R_wi[:-1], dv)
        p_i, v_i, R_wi = p_i[:-1], v_i[:-1], R_wi[:-1]
    else:
        rot, p_i, v_i, a_i, gyro = _imu_kinematics(spline, T_L1_I, t)
        R_wi = rot.as_matrix().reshape(-1, 3, 3)
        acc = np.einsum("nji,nj->ni", R_wi, a_i - g)

    if noise:
        if rng is None:
            raise ValueError("a noisy imu needs a seeded rng")
        sign = rng.choice([-1.0, 1.0], size=(2, 3))
        walk = rng.standard_normal((2, n, 3)) * math.sqrt(dt)
        walk[:, 0] = 0.0
        bias_acc = sign[0] * model.acc_bias_init + np.cumsum(walk[0] * model.acc_bias_walk, 0)
        bias_gyro = sign[1] * model.gyro_bias_init + np.cumsum(walk[1] * model.gyro_bias_walk, 0)
        white = rng.standard_normal((2, n, 3))
        acc_m = acc + bias_acc + model.acc_sigma * white[0]
        gyro_m = gyro + bias_gyro + model.gyro_sigma * white[1]
    else:
        bias_acc = np.zeros((n, 3))
        bias_gyro = np.zeros((n, 3))
        acc_m, gyro_m = acc.copy(), gyro.copy()
    truth = ImuTruth(t, acc, gyro, bias_acc, bias_gyro, p_i, v_i, R_wi)
    return ImuData(t, acc_m, gyro_m), truth


def integrate_imu(
    imu: ImuData,
    p0: np.ndarray,
    v0: np.ndarray,
    R0: np.ndarray,
    bias_acc: np.ndarray | float = 0.0,
    bias_gyro: np.ndarray | float = 0.0,
    g: np.ndarray = GRAVITY,
) -> ImuState:
    """Propagate the IMU state with the paper's Eq. 2 from the first stamp to the last.

    Sample k's measurement is applied over [t_k, t_k+1]; the last sample is not used
    (it has no successor stamp).

    Args:
        imu: the measurements.
        p0: position at ``imu.t[0]`` (3,) [m].
        v0: velocity at ``imu.t[0]`` (3,) [m/s].
        R0: orientation ``R_world_I`` at ``imu.t[0]`` (3, 3).
        bias_acc: accelerometer bias, (3,) or per sample (N, 3) [m/s²].
        bias_gyro: gyroscope bias, (3,) or per sample (N, 3) [rad/s].
        g: world gravity (3,) [m/s²].

    Returns:
        States at every stamp ``imu.t``.
    """
    n = imu.n
    dts = np.diff(imu.t)
    a = imu.acc - np.broadcast_to(np.asarray(bias_acc, dtype=float), (n, 3))
    w = imu.gyro - np.broadcast_to(np.asarray(bias_gyro, dtype=float), (n, 3))
    # Eq. 2, rotation: q_k+1 = q_k ⊗ [½ δt ω, 1] (Hamilton, xyzw), sequential
    half = 0.5 * dts[:, None] * w[:-1]
    x, y, z, s = Rotation.from_matrix(np.asarray(R0, dtype=float)).as_quat()
    q = np.empty((n, 4))
    q[0] = (x, y, z, s)
    for k, (hx, hy, hz) in enumerate(half.tolist(), start=1):
        x, y, z, s = (
            s * hx + x + y * hz - z * hy,
            s * hy + y + z * hx - x * hz,
            s * hz + z + x * hy - y * hx,
            s - x * hx - y * hy - z * hz,
        )
        norm = math.sqrt(x * x + y * y + z * z + s * s)
        x, y, z, s = x / norm, y / norm, z / norm, s / norm
        q[k] = (x, y, z, s)
    R = Rotation.from_quat(q).as_matrix().reshape(-1, 3, 3)
    # Eq. 2, velocity and position, with R_k and â_k held over [t_k, t_k+1]
    acc_w = np.einsum("nij,nj->ni", R[:-1], a[:-1]) + g
    dv = acc_w * dts[:, None]
    v = np.empty((n, 3))
    v[0] = v0
    v[1:] = np.asarray(v0, dtype=float) + np.cumsum(dv, axis=0)
    dp = v[:-1] * dts[:, None] + 0.5 * acc_w * dts[:, None] ** 2
    p = np.empty((n, 3))
    p[0] = p0
    p[1:] = np.asarray(p0, dtype=float) + np.cumsum(dp, axis=0)
    return ImuState(imu.t.copy(), p, v, R)

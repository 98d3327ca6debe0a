"""The HSDLIO fixed-lag smoother (paper 05, Eq. 8-9) on gtsam's ``IncrementalFixedLagSmoother``.

One state ``(X_k, V_k, B_k)`` per scan: the IMU pose ``T_W_I``, the IMU velocity ``v_W_I`` and the
bias ``[b_a, b_ω]``. Between consecutive states a ``CombinedImuFactor`` carries the preintegrated
IMU (Eq. 3, per-sample δt) and the bias random walk (the Eq. 9 residual, whitened by the
preintegration covariance); each scan adds the registration result as a ``PriorFactorPose3`` on
its state (LIO-SAM's "lidar odometry factor"); GPS fixes enter as ``GPSFactorArm``. States older
than ``window_s`` are marginalized by iSAM2 (the ``u_o`` prior of Eq. 8).

Frames (the convention chosen): the states are **IMU** poses, and every interface speaks L1:
``T_W_L1 = T_W_I @ T_I_L1``. gtsam's ``body_P_sensor`` alternative (L1 states, IMU measurements)
is not used: it removes only the centripetal term ``ω × (ω × r)`` of the lever arm, not the
tangential ``ω̇ × r`` (about 0.5 m/s² for the simulator's ±1.5° sway at 1.8 Hz and
|r| = 0.14 m), so Eq. 9 would not vanish at the true states. Velocities returned are of the L1
origin: ``v_W_L1 = v_W_I + R_W_I (ω × t_I_L1)`` with the latest bias-corrected rate ``ω``.
Pose noise is given in L1's body tangent ``[rot (rad), trans (m)]`` (gtsam's Pose3 ordering,
right perturbation ``T Exp(ξ)``) and moved to the IMU by the adjoint ``Ad(T_I_L1)``.
"""

from __future__ import annotations

import logging
from typing import NamedTuple

import numpy as np

from airis.errors import InputError
from airis.slam.imu_propagation import GRAVITY, ImuState, ImuTrack, propagate
from airis.slam.preintegration import ImuNoise, make_params, preintegrate

__all__ = ["DEFAULT_T_L1_I", "EstimatedState", "FixedLagSmoother", "PriorSigmas"]

log = logging.getLogger(__name__)

#: T_L1_I of the shared conventions: identity rotation, t = (x_I, 0, -0.125), x_I = -0.063
DEFAULT_T_L1_I = np.array(
    [[1.0, 0, 0, -0.063], [0, 1.0, 0, 0], [0, 0, 1.0, -0.125], [0, 0, 0, 1.0]]
)


class PriorSigmas(NamedTuple):
    """Initial prior sigmas: rotation [rad], translation [m] (L1 body frame), velocity [m/s],
    accelerometer bias [m/s²], gyro bias [rad/s]."""

    rot: float = 0.01
    trans: float = 0.01
    vel: float = 0.1
    acc_bias: float = 0.1
    gyro_bias: float = 0.01

    def scaled(self, s: float) -> PriorSigmas:
        """All sigmas times ``s``."""
        return PriorSigmas(*(s * x for x in self))


class EstimatedState(NamedTuple):
    """The smoother's newest state after an update.

    Attributes:
        t: time [s].
        T_W_L1: L1 pose (4, 4).
        v_W: L1 origin's velocity in the world (3,) [m/s].
        bias: ``[b_a (m/s²), b_ω (rad/s)]`` (6,).
        cov_position: covariance (3, 3) [m²] of the L1 origin in the world (zeros when the
            smoother was built with ``compute_covariance=False``).
        reset: the update failed and the smoother was re-initialized at this scan.
        T_W_I: IMU pose (4, 4); ``v_W_I``: IMU velocity (3,).
    """

    t: float
    T_W_L1: np.ndarray
    v_W: np.ndarray
    bias: np.ndarray
    cov_position: np.ndarray
    reset: bool
    T_W_I: np.ndarray
    v_W_I: np.ndarray


class _ImuBuffer:
    """Growing IMU sample arrays with cheap appends and trimming."""

    def __init__(self):
        self.t = np.empty(0)
        self.acc = np.empty((0, 3))
        self.gyro = np.empty((0, 3))
        self._chunks: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        self.last_t = -np.inf

    def append(self, t, acc, gyro):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        acc = np.asarray(acc, dtype=float).reshape(-1, 3)
        gyro = np.asarray(gyro, dtype=float).reshape(-1, 3)
        if not (len(t) == len(acc) == len(gyro)):
            raise ValueError("t, acc and gyro must have the same number of samples")
        if len(t) == 0:
            return
        if t[0] <= self.last_t or np.any(np.diff(t) <= 0):
            raise InputError("imu stamps are not increasing", param="imu")
        if not (np.isfinite(acc).all() and np.isfinite(gyro).all()):
            raise InputError("imu sample is not finite", param="imu")
        self._chunks.append((t, acc, gyro))
        self.last_t = float(t[-1])

    def _flush(self):
        if self._chunks:
            ts, accs, gyros = zip(*self._chunks, strict=True)
            self.t = np.concatenate([self.t, *ts])
            self.acc = np.concatenate([self.acc, *accs])
            self.gyro = np.concatenate([self.gyro, *gyros])
            self._chunks.clear()

    def view(self) -> _ImuBuffer:
        self._flush()
        return self

    def trim(self, t0: float):
        """Drop samples not needed from ``t0`` on (the one holding at ``t0`` stays)."""
        self._flush()
        i = max(int(np.searchsorted(self.t, t0, side="right")) - 1, 0)
        if i:
            self.t, self.acc, self.gyro = self.t[i:], self.acc[i:], self.gyro[i:]

    def rate_at(self, t: float) -> np.ndarray | None:
        self._flush()
        if len(self.t) == 0:
            return None
        i = max(int(np.searchsorted(self.t, t, side="right")) - 1, 0)
        return self.gyro[i]


def _skew(w: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


class FixedLagSmoother:
    """Fixed-lag smoother over IMU states, fed with scan poses, IMU samples and GPS fixes.

    Args:
        T_L1_I: IMU pose in L1 (4, 4); default :data:`DEFAULT_T_L1_I`.
        window_s: smoother lag [s] (the window of Eq. 8).
        noise: IMU noise densities (:class:`~airis.slam.preintegration.ImuNoise`).
        relinearize_threshold: iSAM2 relinearization threshold.
        extra_updates: additional iSAM2 iterations per scan (an empty ``update()``).
        compute_covariance: compute the marginal position covariance at every scan (~0.3 ms).
        reset_sigma_scale: factor on the prior sigmas when re-initializing after a failure.
        map_tilt_sigma: estimate the lidar map's frame as a state ``M = T_W_map`` whose roll
            and pitch are free with this prior sigma [rad] (``None``: the map is the world).
            A map frozen at the first keyframe carries the initial alignment's tilt (an
            accelerometer bias read as gravity, bias / g ≈ 0.3° for 0.05 m/s²); held to
            that map, the smoother has to explain the IMU with a bias that changes with
            the heading. With M the tilt becomes observable once the walk turns.

    Example:
        >>> import numpy as np
        >>> s = FixedLagSmoother()
        >>> s.initialize(0.0, np.eye(4))
        >>> s.add_imu(np.arange(1, 21) * 0.005, np.tile([0, 0, 9.80665], (20, 1)),
        ...           np.zeros((20, 3)))
        >>> est = s.add_scan(0.1, np.eye(4), sigma=[1e-3] * 3 + [0.01] * 3)
        >>> bool(np.abs(est.T_W_L1[:3, 3]).max() < 1e-3)
        True
    """

    def __init__(
        self,
        T_L1_I: np.ndarray | None = None,
        *,
        window_s: float = 3.0,
        noise: ImuNoise | None = None,
        relinearize_threshold: float = 0.1,
        extra_updates: int = 1,
        compute_covariance: bool = True,
        reset_sigma_scale: float = 10.0,
        map_tilt_sigma: float | None = None,
    ):
        import gtsam

        self._gtsam = gtsam
        self.T_L1_I = DEFAULT_T_L1_I.copy() if T_L1_I is None else np.asarray(T_L1_I, float)
        self.T_I_L1 = np.linalg.inv(self.T_L1_I)
        self._ad_I_L1 = gtsam.Pose3(self.T_I_L1).AdjointMap()
        self.window_s = float(window_s)
        if not self.window_s > 0:
            raise InputError(f"must be > 0, got {window_s}", param="window_s")
        self.noise = noise or ImuNoise()
        self.params = make_params(self.noise, gravity=-float(GRAVITY[2]))
        self.relinearize_threshold = float(relinearize_threshold)
        self.extra_updates = int(extra_updates)
        self.compute_covariance = bool(compute_covariance)
        self.reset_sigma_scale = float(reset_sigma_scale)
        self._imu = _ImuBuffer()
        self._state: ImuState | None = None
        self._last: EstimatedState | None = None
        self._k = -1
        self._key_times: list[tuple[int, float]] = []
        self._pending_gps: list[tuple[float, np.ndarray, np.ndarray]] = []
        self._prior_sigmas = PriorSigmas()
        self._smoother = None
        #: with ``map_tilt_sigma``: the map's frame as a state M = T_W_map, free in roll and
        #: pitch (prior sigma map_tilt_sigma [rad]), pinned in yaw and translation
        self.map_tilt_sigma = None if map_tilt_sigma is None else float(map_tilt_sigma)
        self._M = np.eye(4)

    # -- set-up ---------------------------------------------------------------------------
    def _new_smoother(self):
        gtsam = self._gtsam
        p = gtsam.ISAM2Params()
        p.setRelinearizeThreshold(self.relinearize_threshold)
        p.relinearizeSkip = 1
        # QR, not Cholesky: the bias random walk over 0.1 s (~1e-5) against a loose bias prior
        # (>= 0.3 m/s², 0.03 rad/s) makes Cholesky report an indeterminant system
        p.setFactorization("QR")
        return gtsam.IncrementalFixedLagSmoother(self.window_s, p)

    @property
    def initialized(self) -> bool:
        """Whether :meth:`initialize` was called."""
        return self._state is not None

    def state_times(self) -> np.ndarray:
        """Times [s] of the states in the window (the newest last)."""
        return np.array([tt for _, tt in self._key_times])

    @property
    def latest(self) -> EstimatedState | None:
        """The newest estimate (None before :meth:`initialize`)."""
        return self._last

    def _v_imu_from_l1(self, R_W_I: np.ndarray, v_W_L1: np.ndarray, w: np.ndarray) -> np.ndarray:
        return v_W_L1 - R_W_I @ np.cross(w, self.T_I_L1[:3, 3])

    def _v_l1_from_imu(self, R_W_I: np.ndarray, v_W_I: np.ndarray, w: np.ndarray) -> np.ndarray:
        return v_W_I + R_W_I @ np.cross(w, self.T_I_L1[:3, 3])

    def _rate(self, t: float, bg: np.ndarray) -> np.ndarray:
        w = self._imu.rate_at(t)
        return np.zeros(3) if w is None else w - bg

    def _pose_noise(self, sigma=None, information=None):
        """Gaussian noise on the IMU pose from L1-tangent sigmas or a 6x6 information."""
        gtsam = self._gtsam
        Ad = self._ad_I_L1
        if information is not None:
            info = np.asarray(information, dtype=float)
            if info.shape != (6, 6) or not np.isfinite(info).all():
                raise InputError("information must be a finite (6, 6) matrix", param="information")
            Ad_inv = np.linalg.inv(Ad)
            return gtsam.noiseModel.Gaussian.Information(Ad_inv.T @ info @ Ad_inv)
        s = np.asarray(sigma, dtype=float).reshape(-1)
        if s.shape != (6,) or not (np.isfinite(s).all() and (s > 0).all()):
            raise InputError("sigma must be 6 positive numbers (rot rad, trans m)", param="sigma")
        return gtsam.noiseModel.Gaussian.Covariance(Ad @ np.diag(s * s) @ Ad.T)

    def initialize(
        self,
        t: float,
        T_W_L1: np.ndarray,
        v_W: np.ndarray | None = None,
        bias: np.ndarray | None = None,
        prior_sigmas: PriorSigmas | None = None,
    ) -> None:
        """Start (or restart) the smoother at time ``t`` [s].

        Args:
            t: time of the first state [s].
            T_W_L1: L1 pose (4, 4).
            v_W: L1 origin's velocity (3,) [m/s] (zeros if None).
            bias: ``[b_a, b_ω]`` (6,) (zeros if None).
            prior_sigmas: :class:`PriorSigmas` of the priors on the first state.
        """
        gtsam = self._gtsam
        X, V, B = gtsam.symbol_shorthand.X, gtsam.symbol_shorthand.V, gtsam.symbol_shorthand.B
        T_W_L1 = np.asarray(T_W_L1, dtype=float)
        b = np.zeros(6) if bias is None else np.asarray(bias, dtype=float).reshape(6)
        sig = prior_sigmas or PriorSigmas()
        self._prior_sigmas = sig
        T_W_I = T_W_L1 @ self.T_L1_I
        w = self._rate(t, b[3:])
        v_L1 = np.zeros(3) if v_W is None else np.asarray(v_W, dtype=float).reshape(3)
        v_I = self._v_imu_from_l1(T_W_I[:3, :3], v_L1, w)
        self._smoother = self._new_smoother()
        self._k += 1
        k = self._k
        graph = gtsam.NonlinearFactorGraph()
        pose = gtsam.Pose3(T_W_I)
        bias_c = gtsam.imuBias.ConstantBias(b[:3], b[3:])
        graph.add(
            gtsam.PriorFactorPose3(X(k), pose, self._pose_noise([sig.rot] * 3 + [sig.trans] * 3))
        )
        graph.add(gtsam.PriorFactorVector(V(k), v_I, gtsam.noiseModel.Isotropic.Sigma(3, sig.vel)))
        bsig = np.array([sig.acc_bias] * 3 + [sig.gyro_bias] * 3)
        graph.add(
            gtsam.PriorFactorConstantBias(B(k), bias_c, gtsam.noiseModel.Diagonal.Sigmas(bsig))
        )
        values = gtsam.Values()
        values.insert(X(k), pose)
        values.insert(V(k), v_I)
        values.insert(B(k), bias_c)
        stamps = {X(k): t, V(k): t, B(k): t}
        if self.map_tilt_sigma is not None:
            Mk = self._map_key()
            m_sig = np.array([self.map_tilt_sigma] * 2 + [1e-6] * 4)
            graph.add(gtsam.PriorFactorPose3(Mk, gtsam.Pose3(self._M),
                                             gtsam.noiseModel.Diagonal.Sigmas(m_sig)))  # fmt: skip
            values.insert(Mk, gtsam.Pose3(self._M))
            stamps[Mk] = t
        self._smoother.update(graph, values, stamps)
        self._key_times = [(k, float(t))]
        self._pending_gps = []
        self._state = ImuState(
            float(t), T_W_I[:3, :3].copy(), T_W_I[:3, 3].copy(), v_I, b[:3], b[3:]
        )
        self._imu.trim(t)
        cov = np.diag([sig.trans**2] * 3)
        self._last = EstimatedState(float(t), T_W_L1.copy(), v_L1, b, cov, False, T_W_I, v_I)

    def _map_key(self):
        return self._gtsam.symbol("m", 0)

    @property
    def map_frame(self) -> np.ndarray:
        """``T_W_map`` (4, 4): the map's frame in the smoother's world (identity without
        ``map_tilt_sigma``)."""
        return self._M.copy()

    def transform_world(
        self, T_new_old: np.ndarray, prior_sigmas: PriorSigmas | None = None
    ) -> EstimatedState:
        """Re-express the smoother in another world frame (e.g. ENU after
        :class:`~airis.slam.gps_fusion.EnuAligner`): restart at the newest state mapped by
        ``T_new_old`` (4, 4) (pose and velocity; biases and buffered IMU kept). The window's
        history is dropped; the new priors use ``prior_sigmas`` (default: the initial ones).
        """
        self._require_init()
        T = np.asarray(T_new_old, dtype=float)
        last = self._last
        self._M = T @ self._M
        self.initialize(
            last.t,
            T @ last.T_W_L1,
            T[:3, :3] @ last.v_W,
            last.bias,
            prior_sigmas or self._prior_sigmas,
        )
        return self._last

    def _require_init(self):
        if self._state is None:
            raise ValueError("FixedLagSmoother.initialize must be called first")

    # -- inputs ---------------------------------------------------------------------------
    def add_imu(self, t, acc, gyro) -> None:
        """Buffer IMU samples: ``t`` scalar or (N,) [s], ``acc``/``gyro`` (3,) or (N, 3) (IMU
        frame, specific force [m/s²], rate [rad/s]); stamps must increase."""
        self._imu.append(t, acc, gyro)

    def _track(self, t_end: float) -> ImuTrack:
        self._require_init()
        s = self._state
        return propagate(s, self._imu.view(), max(float(t_end), s.t))

    def predict(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """``(T_W_L1 (4, 4), v_W_L1 (3,))`` at ``t``, IMU-propagated (Eq. 2) from the newest state.

        Used as the initial guess of scan-to-map registration; samples after ``t`` are ignored.
        """
        t = float(t)
        tr = self._track(t)
        T_W_I = tr.pose_at(np.array([t]))[0]
        w = tr.gyro[-1] if len(tr.gyro) else self._rate(t, self._state.bg)
        v_I = tr.v[-1] if t >= tr.t[-1] else tr.v[0] + GRAVITY * (t - tr.t[0])
        return T_W_I @ self.T_I_L1, self._v_l1_from_imu(T_W_I[:3, :3], v_I, w)

    def motion(self, times: np.ndarray) -> np.ndarray:
        """L1 poses (K, 4, 4) at ``times`` [s], IMU-propagated from the newest state (deskew).

        Times before the newest state extrapolate backwards with its held input.
        """
        times = np.atleast_1d(np.asarray(times, dtype=float))
        return self._track(float(times.max())).pose_at(times, self.T_I_L1)

    def add_gps(self, t: float, enu: np.ndarray, var: np.ndarray) -> None:
        """Queue a GPS fix of the antenna (= L1 origin) for the next :meth:`add_scan`.

        It is attached, as a ``GPSFactorArm``, to the state nearest in time (in the window or the
        new scan's), after shifting it by the estimated velocity times the time difference.

        Args:
            t: fix time [s].
            enu: antenna position (3,) [m] in the smoother's world frame.
            var: variances (3,) [m²] or a covariance (3, 3).
        """
        self._require_init()
        p = np.asarray(enu, dtype=float).reshape(3)
        c = np.asarray(var, dtype=float)
        c = np.diag(c.reshape(3)) if c.size == 3 else c.reshape(3, 3)
        if not (np.isfinite(p).all() and np.isfinite(c).all()) or np.any(np.diag(c) <= 0):
            raise InputError("gps fix must be finite with positive variances", param="gps")
        self._pending_gps.append((float(t), p, c))

    def position_covariance(self) -> np.ndarray:
        """Marginal covariance (3, 3) [m²] of the newest L1 position in the world."""
        self._require_init()
        if self.compute_covariance or self._last.reset:
            return self._last.cov_position
        return self._position_cov(self._k, self._last.T_W_I)

    def _position_cov(self, k: int, T_W_I: np.ndarray) -> np.ndarray:
        X = self._gtsam.symbol_shorthand.X
        S = self._smoother.marginalCovariance(X(k))
        # p_L1 = t + R r, with T Exp([δθ, δt]): δp_L1 = R (δt - [r]x δθ)
        J = T_W_I[:3, :3] @ np.hstack([-_skew(self.T_I_L1[:3, 3]), np.eye(3)])
        return J @ S @ J.T

    def add_scan(
        self,
        t: float,
        T_W_L1_meas: np.ndarray,
        sigma: np.ndarray | None = None,
        information: np.ndarray | None = None,
        zero_velocity: float | None = None,
    ) -> EstimatedState:
        """Add the scan state at ``t`` with its registered L1 pose and optimize.

        Adds ``X, V, B`` at ``t``, the ``CombinedImuFactor`` from the previous state over the
        buffered IMU, a ``PriorFactorPose3`` from the registration and the queued GPS factors.

        Args:
            t: scan time [s], after the newest state.
            T_W_L1_meas: registered L1 pose (4, 4) (in the map's frame with
                ``map_tilt_sigma``: a ``BetweenFactorPose3`` from the map-frame state M).
            sigma: (6,) sigmas ``[rot (rad) x3, trans (m) x3]`` in L1's body tangent, or
            information: a (6, 6) information matrix in the same tangent (one of the two).
            zero_velocity: the rig stands still (a zero-velocity update): the IMU's velocity
                is zero with this sigma [m/s] (``None``: no such factor).

        Returns:
            The new :class:`EstimatedState` (``reset=True`` if the update failed and the smoother
            restarted at the measured pose with ``reset_sigma_scale`` times the prior sigmas).
        """
        self._require_init()
        gtsam = self._gtsam
        X, V, B = gtsam.symbol_shorthand.X, gtsam.symbol_shorthand.V, gtsam.symbol_shorthand.B
        t = float(t)
        s = self._state
        if not t > s.t:
            raise InputError(f"scan time {t} is not after the previous state's {s.t}", param="t")
        if (sigma is None) == (information is None):
            raise ValueError("give exactly one of sigma and information")
        T_meas = np.asarray(T_W_L1_meas, dtype=float)
        noise = self._pose_noise(sigma, information)
        bias = np.concatenate([s.ba, s.bg])
        imu = self._imu.view()
        pim = preintegrate(self.params, imu, s.t, t, bias)
        kp, k = self._k, self._k + 1
        bias_c = gtsam.imuBias.ConstantBias(s.ba, s.bg)
        nav = pim.predict(gtsam.NavState(gtsam.Rot3(s.R), s.p, s.v), bias_c)
        graph = gtsam.NonlinearFactorGraph()
        graph.add(gtsam.CombinedImuFactor(X(kp), V(kp), X(k), V(k), B(kp), B(k), pim))
        stamps = {X(k): t, V(k): t, B(k): t}
        if self.map_tilt_sigma is None:
            T_W_I_meas = T_meas @ self.T_L1_I
            graph.add(gtsam.PriorFactorPose3(X(k), gtsam.Pose3(T_W_I_meas), noise))
        else:  # the registration is in the map's frame: M⁻¹ X = T_map_I
            Mk = self._map_key()
            graph.add(gtsam.BetweenFactorPose3(Mk, X(k), gtsam.Pose3(T_meas @ self.T_L1_I),
                                               noise))  # fmt: skip
            stamps[Mk] = t
            T_meas = self._M @ T_meas  # into the world
            T_W_I_meas = T_meas @ self.T_L1_I
        self._add_gps_factors(graph, t, k, nav)
        if zero_velocity is not None:
            graph.add(
                gtsam.PriorFactorVector(
                    V(k), np.zeros(3), gtsam.noiseModel.Isotropic.Sigma(3, float(zero_velocity))
                )
            )
        values = gtsam.Values()
        values.insert(X(k), gtsam.Pose3(T_W_I_meas))
        values.insert(V(k), nav.velocity())
        values.insert(B(k), bias_c)
        try:
            self._smoother.update(graph, values, stamps)
            for _ in range(self.extra_updates):
                self._smoother.update()
            est = self._smoother.calculateEstimate()
            if self.map_tilt_sigma is not None:
                self._M = est.atPose3(self._map_key()).matrix()
            pose = est.atPose3(X(k))
            v_I = np.asarray(est.atVector(V(k)), dtype=float)
            bc = est.atConstantBias(B(k))
            T_W_I = pose.matrix()
            cov = self._position_cov(k, T_W_I) if self.compute_covariance else np.zeros((3, 3))
        except RuntimeError as exc:  # gtsam: indeterminant system, marginalization failure
            log.warning("smoother update failed at t=%.3f (%s): re-initializing", t, exc)
            return self._reset(t, T_meas, s, imu)
        self._k = k
        ba = np.asarray(bc.accelerometer(), dtype=float)
        bg = np.asarray(bc.gyroscope(), dtype=float)
        self._state = ImuState(t, T_W_I[:3, :3], T_W_I[:3, 3], v_I, ba, bg)
        self._key_times.append((k, t))
        self._key_times = [(kk, tt) for kk, tt in self._key_times if tt >= t - self.window_s]
        self._imu.trim(t)
        w = self._rate(t, bg)
        self._last = EstimatedState(
            t,
            T_W_I @ self.T_I_L1,
            self._v_l1_from_imu(T_W_I[:3, :3], v_I, w),
            np.concatenate([ba, bg]),
            cov,
            False,
            T_W_I,
            v_I,
        )
        return self._last

    def _add_gps_factors(self, graph, t: float, k: int, nav) -> None:
        if not self._pending_gps:
            return
        gtsam = self._gtsam
        X = gtsam.symbol_shorthand.X
        # candidate states: those in the window (still in the smoother) and the new one
        cand = [(kk, tt) for kk, tt in self._key_times if tt >= t - self.window_s + 1e-6]
        cand.append((k, t))
        ck = np.array([c[0] for c in cand])
        ct = np.array([c[1] for c in cand])
        v_new = np.asarray(nav.velocity(), dtype=float)
        lever = self.T_I_L1[:3, 3]
        for tf, p, c in self._pending_gps:
            i = int(np.argmin(np.abs(ct - tf)))
            v = v_new if ck[i] == k else self._last.v_W
            p_at = p + v * (ct[i] - tf)
            model = gtsam.noiseModel.Gaussian.Covariance(c)
            graph.add(gtsam.GPSFactorArm(X(int(ck[i])), p_at, lever, model))
        self._pending_gps = []

    def _reset(self, t, T_meas, s: ImuState, imu) -> EstimatedState:
        tr = propagate(s, imu, t)
        w = tr.gyro[-1] if len(tr.gyro) else np.zeros(3)
        v_L1 = self._v_l1_from_imu(tr.R[-1], tr.v[-1], w)
        base = self._prior_sigmas
        self.initialize(
            t, T_meas, v_L1, np.concatenate([s.ba, s.bg]), base.scaled(self.reset_sigma_scale)
        )
        self._prior_sigmas = base
        self._last = self._last._replace(reset=True)
        return self._last

"""A C² continuous-time pose through timed poses: the simulator's ground-truth motion.

The issue's trajectories (a TUM file at >= 50 Hz, or waypoints with bounce and sway) are
sampled poses of the horizontal lidar L1; the simulator needs the pose, its velocity and
acceleration and the body rates at arbitrary instants (every lidar column fires at its
own time, the IMU needs p̈, ω and ω̇). :class:`PoseSpline` gives them:

* position: one :class:`scipy.interpolate.CubicSpline` per axis with **not-a-knot** end
  conditions (scipy's default): exact for cubic motion and most accurate near the ends
  of a trajectory that starts or stops in motion; a natural spline would force zero
  acceleration at both ends, which is wrong for a TUM file cut from a longer run;
* rotation: :class:`scipy.spatial.transform.RotationSpline`, C² (continuous angular rate
  and angular acceleration). Its first and second derivatives are the angular rate and
  acceleration **in the body frame**: R(t) = R_i Exp(φ(t)) on each segment, so
  Rᵀ Ṙ = [ω_body]×. ``tests/core/test_pose_spline.py`` checks this against finite
  differences of R(t) and checks ``angular_acceleration`` = d/dt ``angular_velocity``.

Times are seconds on the trajectory's clock. Evaluating outside [t0, t1] raises
``ValueError`` (a slack of ``TIME_SLACK`` absorbs rounding of computed stamps; such times
are clamped onto the ends).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation, RotationSpline

from airis.core.trajectory import PoseTrajectory

__all__ = ["TIME_SLACK", "Pose", "PoseSpline"]

#: times this far outside [t0, t1] [s] are clamped onto the ends instead of rejected
TIME_SLACK = 1e-9


class Pose(NamedTuple):
    """Poses ``T_world_body`` at N instants."""

    R: np.ndarray  #: rotations body → world (N, 3, 3)
    p: np.ndarray  #: body origins in the world (N, 3) [m]


class PoseSpline:
    """C² interpolation of a :class:`~airis.core.trajectory.PoseTrajectory`.

    Args:
        traj: timed poses ``T_world_body`` (at least 2).

    Raises:
        ValueError: fewer than 2 poses.

    Example:
        >>> import numpy as np
        >>> from airis.core.trajectory import PoseTrajectory
        >>> t = np.linspace(0.0, 1.0, 11)
        >>> q = np.tile([0.0, 0.0, 0.0, 1.0], (11, 1))
        >>> s = PoseSpline(PoseTrajectory(t, np.c_[2.0 * t, 0 * t, 0 * t], q))
        >>> s.velocity(np.array([0.5]))
        array([[2., 0., 0.]])
    """

    def __init__(self, traj: PoseTrajectory):
        if traj.n < 2:
            raise ValueError(f"a pose spline needs at least 2 poses, got {traj.n}")
        self.traj = traj
        self._pos = CubicSpline(traj.t, traj.positions, axis=0, bc_type="not-a-knot")
        self._vel = self._pos.derivative(1)
        self._acc = self._pos.derivative(2)
        self._rot = RotationSpline(traj.t, Rotation.from_quat(traj.quaternions))
        # R(t) = R_i Exp(φ(t)) on segment i (scipy's construction), evaluated in numpy
        self._key_R = self._rot.rotations.as_matrix()
        self._rotvec = self._rot.interpolator

    @property
    def t0(self) -> float:
        """First time of the spline [s]."""
        return float(self.traj.t[0])

    @property
    def t1(self) -> float:
        """Last time of the spline [s]."""
        return float(self.traj.t[-1])

    def _times(self, t: np.ndarray) -> np.ndarray:
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if t.ndim != 1:
            raise ValueError(f"times must have shape (N,), got {t.shape}")
        if t.size and (
            not np.all(np.isfinite(t))
            or t.min() < self.t0 - TIME_SLACK
            or t.max() > self.t1 + TIME_SLACK
        ):
            bad = t[~((t >= self.t0 - TIME_SLACK) & (t <= self.t1 + TIME_SLACK))]
            raise ValueError(f"time {bad[0]!r} outside the trajectory [{self.t0!r}, {self.t1!r}] s")
        return np.clip(t, self.t0, self.t1)

    def _matrices(self, t: np.ndarray) -> np.ndarray:
        # the segment index as in RotationSpline.__call__, then R_i Exp(φ) by Rodrigues
        i = np.clip(np.searchsorted(self.traj.t, t, side="right") - 1, 0, self.traj.n - 2)
        phi = self._rotvec(t)
        theta = np.sqrt(np.einsum("ni,ni->n", phi, phi))
        a = np.sinc(theta / np.pi)  # sin θ / θ
        b = 0.5 * np.sinc(theta / (2.0 * np.pi)) ** 2  # (1 − cos θ) / θ²
        K = np.zeros((t.shape[0], 3, 3))
        K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -phi[:, 2], phi[:, 1], -phi[:, 0]
        K[:, 1, 0], K[:, 2, 0], K[:, 2, 1] = phi[:, 2], -phi[:, 1], phi[:, 0]
        E = a[:, None, None] * K + b[:, None, None] * (K @ K)
        E[:, 0, 0] += 1.0
        E[:, 1, 1] += 1.0
        E[:, 2, 2] += 1.0
        return self._key_R[i] @ E

    def rotations(self, t: np.ndarray) -> Rotation:
        """Orientations body → world at ``t`` (N,) as a scipy ``Rotation``."""
        return self._rot(self._times(t))

    def rotation_matrices(self, t: np.ndarray) -> np.ndarray:
        """Orientations ``R_world_body`` (N, 3, 3) at times ``t`` (N,) [s]."""
        return self._matrices(self._times(t))

    def pose(self, t: np.ndarray) -> Pose:
        """Rotations (N, 3, 3) and positions (N, 3) [m] at times ``t`` (N,) [s]."""
        t = self._times(t)
        return Pose(self._matrices(t), self._pos(t))

    def matrices(self, t: np.ndarray) -> np.ndarray:
        """Homogeneous transforms ``T_world_body`` (N, 4, 4) at times ``t`` (N,) [s]."""
        R, p = self.pose(t)
        T = np.zeros((R.shape[0], 4, 4))
        T[:, :3, :3] = R
        T[:, :3, 3] = p
        T[:, 3, 3] = 1.0
        return T

    def position(self, t: np.ndarray) -> np.ndarray:
        """Body origin in the world (N, 3) [m]."""
        return self._pos(self._times(t))

    def velocity(self, t: np.ndarray) -> np.ndarray:
        """Velocity of the body origin in the world frame (N, 3) [m/s]."""
        return self._vel(self._times(t))

    def acceleration(self, t: np.ndarray) -> np.ndarray:
        """Acceleration of the body origin in the world frame (N, 3) [m/s²]."""
        return self._acc(self._times(t))

    def angular_velocity(self, t: np.ndarray) -> np.ndarray:
        """Angular rate ω in the body frame (Rᵀ Ṙ = [ω]×) (N, 3) [rad/s]."""
        return np.asarray(self._rot(self._times(t), 1)).reshape(-1, 3)

    def angular_acceleration(self, t: np.ndarray) -> np.ndarray:
        """Angular acceleration dω/dt of the body-frame rate (N, 3) [rad/s²].

        (Equal to Rᵀ times the world-frame angular acceleration, since ω × ω = 0.)
        """
        return np.asarray(self._rot(self._times(t), 2)).reshape(-1, 3)

"""A walking test trajectory shared by the sensor-model tests (imu, lidar, pose spline)."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from airis.core.trajectory import PoseTrajectory


def walking_trajectory(duration: float = 12.0, rate: float = 100.0) -> PoseTrajectory:
    """A walk at 1.2 m/s on a 4.8 m circle: 2 cm bounce at 1.8 Hz, ±1.5° sway, pitch nod."""
    t = np.arange(0.0, duration + 0.5 / rate, 1.0 / rate)
    speed, yaw_rate = 1.2, 0.25
    radius = speed / yaw_rate
    p = np.c_[
        radius * np.sin(yaw_rate * t),
        radius * (1.0 - np.cos(yaw_rate * t)),
        1.9 + 0.01 * np.sin(2 * np.pi * 1.8 * t),
    ]
    rpy = np.c_[
        np.radians(1.5) * np.sin(2 * np.pi * 0.9 * t),
        np.radians(0.8) * np.sin(2 * np.pi * 1.8 * t + 0.5),
        yaw_rate * t + np.radians(1.0) * np.sin(2 * np.pi * 0.9 * t + 1.0),
    ]
    return PoseTrajectory(t, p, Rotation.from_euler("xyz", rpy).as_quat())

"""What one SLAM method produces on one log: L1's estimated poses at the L1 stamps (one per
synchronised pair, none skipped), the map, and how long each scan took."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from airis.core.geometry import matrix_to_quat
from airis.core.trajectory import PoseTrajectory

__all__ = ["Estimate"]


@dataclass
class Estimate:
    """One method's output.

    Attributes:
        method: the method's name (``hsdlio``, ``single``, ...).
        stamps: (K,) the L1 stamps [s].
        poses: (K, 4, 4) ``T_W_L1`` at those stamps, in the method's world frame (gravity
            aligned for the IMU methods; ENU once GPS anchored it).
        ms_per_scan: (K,) processing time of each scan [ms].
        stage_ms: mean time per scan of each stage [ms].
        map_xyz: (M, 3) the map in the method's world frame.
        processing_s: the whole run's processing time [s].
        failed: tracking was lost (the poses after it are the last prediction).
        fail_reason: why, in words.
        info: counters (degenerate scans, GPS factors, smoother resets, keyframes).
        enu: whether the poses are in the ENU frame of the GPS origin.
    """

    method: str
    stamps: np.ndarray
    poses: np.ndarray
    ms_per_scan: np.ndarray
    stage_ms: dict[str, float] = field(default_factory=dict)
    map_xyz: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    processing_s: float = 0.0
    failed: bool = False
    fail_reason: str | None = None
    info: dict[str, float] = field(default_factory=dict)
    enu: bool = False

    def trajectory(self) -> PoseTrajectory:
        """The poses as a TUM-ready trajectory."""
        q = matrix_to_quat(self.poses[:, :3, :3])
        return PoseTrajectory(self.stamps, self.poses[:, :3, 3], q, name=self.method)

"""The navigator protocol of paper 03's navigation trials (Ribeiro et al., Sec. 2.2.3):
what the closed-loop simulator asks of a navigation method.

Every method (the dynamical-systems navigator with its global A* carrot, the purely
reactive ``ds`` form and the A* + pure-pursuit peer) sees the same inputs each control
period: the time, the robot's pose in the map frame (true pose: localisation is
evaluated on its own) and the latest lidar :class:`~airis.core.lidar2d.Scan` with its
map-frame points. It answers a body-frame velocity command (vx, vy, ω) [m/s, m/s, rad/s]
for the omnidirectional base, or reports that it gave up (no route).

Example:
    >>> cmd = Command(np.array([0.3, 0.0, 0.1]))
    >>> cmd.status
    'moving'
"""

from __future__ import annotations

from typing import Literal, NamedTuple, Protocol

import numpy as np

from airis.core.lidar2d import Scan

__all__ = ["Command", "Navigator", "Status"]

#: ``moving`` (keep going), ``arrived`` (within the goal tolerance: the trial ends),
#: ``failed`` (no route: the trial ends unsuccessfully, ``reason`` says why).
Status = Literal["moving", "arrived", "failed"]


class Command(NamedTuple):
    """One control period's answer.

    Attributes:
        velocity: body-frame (vx, vy, ω) [m/s, m/s, rad/s].
        status: see :data:`Status`.
        reason: why it failed ("" otherwise).
    """

    velocity: np.ndarray
    status: Status = "moving"
    reason: str = ""


class Navigator(Protocol):
    """A navigation method driven by the closed-loop simulator."""

    def reset(self, start: np.ndarray, goal: np.ndarray) -> None:
        """A new trial from ``start`` (x, y, yaw) to ``goal`` (x, y) [m, rad]."""
        ...

    def command(self, t: float, pose: np.ndarray, scan: Scan, points: np.ndarray) -> Command:
        """The command at time ``t`` [s] for ``pose`` (x, y, yaw) given ``scan`` and its
        (K, 2) map-frame hit points [m]."""
        ...

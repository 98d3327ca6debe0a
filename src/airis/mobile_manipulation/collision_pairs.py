"""The self-collision distances a controller keeps positive (Sec. 4.2.2): the paper's
elbow/wrist point-to-plane pairs (Sec. 5.2), coal's arm-body-to-platform clearances
(:mod:`airis.mobile_manipulation.self_collision`), or none."""

from __future__ import annotations

from typing import Literal

import numpy as np

from airis.mobile_manipulation.self_collision import (
    ITRI_PLATFORM_BOX,
    PlatformBox,
    PlatformClearance,
)
from airis.mobile_manipulation.weights import plane_distance

SelfCollision = Literal["paper", "coal", "none"]
SELF_COLLISION_MODES: tuple[str, ...] = ("paper", "coal", "none")


class PlanePair:
    """A paper-style self-collision pair: one coordinate of a link point in the platform
    frame against a fixed plane (Sec. 5.2); d > 0 means clear of the platform.

    Args:
        frame: the model frame of the point (the elbow or the wrist).
        axis: the plane's normal axis in the platform frame.
        plane: the plane's offset along ``axis`` [m].
        active_below: the pair counts only while the point is below this height [m]
            (None: always).
    """

    def __init__(self, frame: str, axis: int, plane: float, active_below: float | None):
        self.frame, self.axis, self.plane, self.active_below = frame, axis, plane, active_below

    def distance_and_gradient(
        self, robot, q: np.ndarray, T_w_plat: np.ndarray
    ) -> tuple[float, np.ndarray, bool]:
        """(d, ∂d/∂q (n,), active) at q (Eq. 22 through
        :func:`~airis.mobile_manipulation.weights.plane_distance`); ``T_w_plat`` is the
        platform pose at q."""
        model = robot.model
        T_w_pt = model.fk(q, self.frame)
        R = T_w_plat[:3, :3]
        p = R.T @ (T_w_pt[:3, 3] - T_w_plat[:3, 3])
        J = R.T @ model.jacobian(q, self.frame, "local_world_aligned")[:3]
        J[:, :3] = 0.0  # the platform pose moves point and platform together
        active = self.active_below is None or p[2] < self.active_below
        d, grad = plane_distance(p, J, self.axis, self.plane)
        return d, grad, active


class CollisionPairs:
    """The self-collision constraints of one run.

    Calling it at q returns ``[(d, ∂d/∂q, active), ...]``, one entry per pair, named by
    :attr:`names`.
    """

    def __init__(self, robot, mode: str, *, elbow_frame: str, wrist_frame: str, elbow_height:
                 float, wrist_front: float, wrist_check_height: float, platform_box=None,
                 capsule_radii=None, collision_skip: int = 2) -> None:  # fmt: skip
        self.robot, self.mode = robot, mode
        self.pairs: list[PlanePair] = []
        self.clearance: PlatformClearance | None = None
        if mode == "paper":
            self.pairs = [
                PlanePair(elbow_frame, 2, elbow_height, None),
                PlanePair(wrist_frame, 0, wrist_front, wrist_check_height),
            ]
            self.names: tuple[str, ...] = ("elbow", "wrist")
        elif mode == "coal":
            box = PlatformBox(*(platform_box or ITRI_PLATFORM_BOX))
            self.clearance = PlatformClearance(robot, box, capsule_radii, collision_skip)
            self.names = self.clearance.bodies
        else:
            self.names = ()

    def __len__(self) -> int:
        return len(self.names)

    def __call__(self, q: np.ndarray) -> list[tuple[float, np.ndarray, bool]]:
        if self.clearance is not None:
            c = self.clearance(q)
            return [(float(d), g, True) for d, g in zip(c.distance, c.gradient, strict=True)]
        if not self.pairs:
            return []
        T_w_plat = self.robot.model.fk(q, "platform")
        return [p.distance_and_gradient(self.robot, q, T_w_plat) for p in self.pairs]

    @classmethod
    def from_options(cls, robot, opt, elbow_frame: str, wrist_frame: str) -> CollisionPairs:
        """The pairs named by a controller's options (``self_collision``, the planes, the
        box, the capsule radii)."""
        return cls(
            robot, opt.self_collision, elbow_frame=elbow_frame, wrist_frame=wrist_frame,
            elbow_height=opt.elbow_height, wrist_front=opt.wrist_front,
            wrist_check_height=opt.wrist_check_height, platform_box=opt.platform_box,
            capsule_radii=opt.capsule_radii, collision_skip=opt.collision_skip,
        )  # fmt: skip

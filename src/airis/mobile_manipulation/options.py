"""Every parameter of a paper-01 run (``airis mobile-manipulator``), validated.

The top-level fields are the CLI's flags; :attr:`Options.planner` and :attr:`Options.qp`
hold the two controllers' own parameters (gains, criteria, dampers). Their ``objective``
and ``self_collision`` are taken from the top-level fields by the pipeline.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

from airis.core.checks import require_choice, require_finite, require_finite_vector
from airis.errors import InputError
from airis.mobile_manipulation.collision_pairs import SELF_COLLISION_MODES, SelfCollision
from airis.mobile_manipulation.controllers.paper import PlannerOptions
from airis.mobile_manipulation.controllers.qp import QPOptions
from airis.mobile_manipulation.mobile_manipulator import ITRI_A_ZPJ_FIXED
from airis.mobile_manipulation.objectives import OBJECTIVES, Objective
from airis.mobile_manipulation.scenario import BASES, Base, RobotSpec

ControllerName = Literal["paper", "qp"]
CONTROLLERS: tuple[str, ...] = ("paper", "qp")
#: the largest |value| of a start coordinate [m or rad]
MAX_START = 1000.0


def parse_start(text: str) -> tuple[float, ...]:
    """``--start`` as comma-separated numbers (metres and radians).

    Raises:
        InputError: not numbers (``param="start"``); finiteness and size are checked by
            :class:`Options` and the scenario.
    """
    try:
        return tuple(float(x) for x in str(text).split(","))
    except ValueError:
        raise InputError(f"not numbers: {text!r}", param="start") from None


@dataclass(frozen=True)
class Options:
    """One run of the paper-01 planner.

    Attributes:
        trajectory: ``"lissajous"`` (Sec. 5.4), ``"ellipse"`` (Sec. 5.5) or a TUM pose file
            (uniform time stamps).
        start: start configuration [m, rad]: ``x_p, y_p, θ_p, z_pj, q_a1..q_a6`` for the
            ITRI robot, ``x_p, y_p, θ_p, q_arm...`` for a URDF arm (None: the paper's start
            of the shipped task; a TUM task needs one).
        objective: the manipulability objective F: ``mm`` (Ω_MM, Eq. 15, the paper's),
            ``arm``, ``system`` or ``linear`` (Fig. 9).
        controller: ``paper`` (the paper's law) or ``qp`` (the QP resolved-rate baseline).
        base: ``differential`` (the paper's platform) or ``omni``.
        arm: ``itri`` (the paper's lift + UR5, Table 1), ``ur5`` (example-robot-data) or a
            URDF file.
        ee_frame: end-effector frame of a URDF arm (None: ``tool0``).
        self_collision: ``paper`` (the elbow/wrist pairs of Sec. 5.2), ``coal`` (every arm
            body to the platform box) or ``none`` (None: ``paper`` for the ITRI robot,
            ``coal`` for a URDF arm).
        a_zpj: lift DH offset a of the ITRI robot [m] (+0.011 fits the paper's starts,
            ERRATA 01; Table 1 prints −0.049).
        max_start_offset: how far a TUM task may start from the end-effector at ``start``
            [m].
        planner: the paper law's parameters (Sec. 5.3 defaults).
        qp: the QP baseline's parameters.
    """

    trajectory: str = "lissajous"
    start: tuple[float, ...] | None = None
    objective: Objective = "mm"
    controller: ControllerName = "paper"
    base: Base = "differential"
    arm: str = "itri"
    ee_frame: str | None = None
    self_collision: SelfCollision | None = None
    a_zpj: float = ITRI_A_ZPJ_FIXED
    max_start_offset: float = 0.05
    planner: PlannerOptions = field(default_factory=PlannerOptions)
    qp: QPOptions = field(default_factory=QPOptions)

    def __post_init__(self) -> None:
        if not str(self.trajectory).strip():
            raise InputError("must be lissajous, ellipse or a TUM file", param="trajectory")
        require_choice("objective", self.objective, OBJECTIVES)
        require_choice("controller", self.controller, CONTROLLERS)
        require_choice("base", self.base, BASES)
        if self.self_collision is not None:
            require_choice("self_collision", self.self_collision, SELF_COLLISION_MODES)
        if not str(self.arm).strip():
            raise InputError("must be itri, ur5 or a URDF file", param="arm")
        if self.ee_frame is not None and not self.ee_frame.strip():
            raise InputError("must name a frame of the URDF", param="ee_frame")
        require_finite("a_zpj", self.a_zpj, lo=-0.5, hi=0.5)
        require_finite("max_start_offset", self.max_start_offset, lo=0.0, hi=10.0)
        if self.start is not None:
            if not 1 <= len(self.start) <= 64:
                raise InputError(f"needs one value per joint, got {len(self.start)}",
                                 param="start")  # fmt: skip
            start = require_finite_vector("start", self.start)
            for i, v in enumerate(start):
                if not math.isfinite(v) or abs(v) > MAX_START:
                    raise InputError(f"value {i + 1} = {v:g} is out of range (|value| <= "
                                     f"{MAX_START:g} m or rad)", param="start")  # fmt: skip
            object.__setattr__(self, "start", start)
        if self.self_collision == "paper" and self.arm != "itri":
            raise InputError(
                "the paper's elbow/wrist pairs are defined for the ITRI robot only; "
                "use --self-collision coal or none",
                param="self_collision",
            )
        if not isinstance(self.planner, PlannerOptions) or not isinstance(self.qp, QPOptions):
            raise InputError("planner and qp must be PlannerOptions and QPOptions",
                             param="planner")  # fmt: skip

    @property
    def robot(self) -> RobotSpec:
        """The robot these options name."""
        return RobotSpec(arm=self.arm, base=self.base, a_zpj=self.a_zpj, ee_frame=self.ee_frame)

    @property
    def collision_mode(self) -> SelfCollision:
        """The self-collision model used (the default resolved for the arm)."""
        if self.self_collision is not None:
            return self.self_collision
        return "paper" if self.arm == "itri" else "coal"

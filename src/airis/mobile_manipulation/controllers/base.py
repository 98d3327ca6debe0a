"""The controller protocol of the paper-01 control loop.

Each control step the loop (:func:`airis.mobile_manipulation.loop.track`) senses the robot
(forward kinematics, the pose errors, Ω_a, Ω_{p+a} and their gradients) and hands a
:class:`Sensed` to the controller's :meth:`Controller.step`, which returns a
:class:`Command`: the inputs u and q̇ = S(q) u, or the reason the step is infeasible. The
loop records both and integrates q̇ over one sampling time.
"""

from __future__ import annotations

from typing import Any, NamedTuple, Protocol

import numpy as np

from airis.mobile_manipulation.task import TaskTrajectory


class Sensed(NamedTuple):
    """What the loop measured at step ``k``.

    Attributes:
        k: the step index.
        t: time since the task's start [s].
        q: configuration (n,) [m, rad].
        p_c: end-effector position (3,) [m]; quat_c: its orientation (xyzw).
        omega_a, omega_pa: Ω_a and Ω_{p+a} at q.
        grad_a, grad_pa: ∇_q Ω_a and ∇_q Ω_{p+a} (n,).
    """

    k: int
    t: float
    q: np.ndarray
    p_c: np.ndarray
    quat_c: np.ndarray
    omega_a: float
    omega_pa: float
    grad_a: np.ndarray
    grad_pa: np.ndarray


class Command(NamedTuple):
    """A controller's answer for one step.

    Attributes:
        u: inputs (δ_m,) (None when the step is infeasible).
        qdot: q̇ = S(q) u (n,) (None when infeasible).
        alpha: the self-motion gain used (the paper's α(t); the QP's κ).
        beta: β(t) (Eq. 24).
        distances: the self-collision distances (m,) [m], NaN for inactive pairs.
        failure: why the step is infeasible, naming the step and input ("" when it is not).
    """

    u: np.ndarray | None
    qdot: np.ndarray | None
    alpha: float
    beta: float
    distances: np.ndarray
    failure: str = ""


class Controller(Protocol):
    """A resolved-rate controller of the mobile manipulator (see module doc).

    Attributes:
        name: ``"paper"`` or ``"qp"``.
        pair_names: names of the self-collision distances it reports.
    """

    name: str
    pair_names: tuple[str, ...]

    def start(self, task: TaskTrajectory, omega_a_max: float, omega_pa_max: float) -> None:
        """Reset the per-run state for ``task`` with the manipulability normalizers."""
        ...

    def step(self, sensed: Sensed) -> Command:
        """The command at one control step."""
        ...

    def extra(self, steps: int) -> dict[str, Any]:
        """Controller-specific per-step records of the first ``steps`` steps."""
        ...


def failure_message(k: int, t: float, what: str) -> str:
    """The failure text of an infeasible step: ``step k (t = ... s): what``."""
    return f"step {k} (t = {t:.2f} s): {what}"

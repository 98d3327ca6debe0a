"""One paper-01 run: robot, task, controller, control loop (Leoro & Hsiao, Secs. 2-5).

``run(Options(...))`` is the one way to run the system: the CLI, the reproduction, the
benchmark and the tests call it.
"""

from __future__ import annotations

import dataclasses
from functools import partial

from airis.core.system import Progress, no_progress
from airis.mobile_manipulation.controllers.base import Controller
from airis.mobile_manipulation.controllers.paper import PaperController
from airis.mobile_manipulation.controllers.qp import QPController
from airis.mobile_manipulation.loop import track
from airis.mobile_manipulation.manipulability import manipulabilities
from airis.mobile_manipulation.options import Options
from airis.mobile_manipulation.result import Result
from airis.mobile_manipulation.scenario import URDF_CAPSULE_RADII, Scenario, scenario


def make_controller(sc: Scenario, options: Options) -> Controller:
    """The controller ``options`` name, with the run's objective and self-collision model
    (a URDF arm gets capsule radii for a 6-joint arm without a lift)."""
    extra: dict = {"objective": options.objective, "self_collision": options.collision_mode}
    if not sc.spec.is_itri:
        extra |= {"capsule_radii": URDF_CAPSULE_RADII, "collision_skip": 1}
    if options.controller == "qp":
        return QPController(sc.robot, dataclasses.replace(options.qp, **extra))
    return PaperController(sc.robot, dataclasses.replace(options.planner, **extra))


def run(options: Options, progress: Progress | None = None) -> Result:
    """Run the planner of paper 01 as ``options`` say.

    Returns:
        The :class:`~airis.mobile_manipulation.result.Result` (an infeasible run is a
        result with ``feasible`` False and its ``failure``, not an exception).

    Raises:
        InputError: a bad robot, task file or start, before the loop starts.
    """
    progress = progress or no_progress
    # 1. the robot (Table 1's ITRI robot or a URDF arm on the platform), the task
    #    (Sec. 5.4 Lissajous, Sec. 5.5 ellipse or a TUM file) from the start configuration,
    #    and the manipulability maxima that normalize Ω_a and Ω_{p+a} (Eq. 15)
    progress("setup", 0, None)
    sc = scenario(options.trajectory, options.start, spec=options.robot,
                  max_start_offset=options.max_start_offset)  # fmt: skip
    # 2. the controller: the paper's law (Eqs. 6-30) or the QP baseline
    controller = make_controller(sc, options)
    # 3. the control loop along the task (Eqs. 1-5, 31-33), one step per sampling time
    plan = track(
        sc.robot, sc.task, sc.q0, partial(manipulabilities, sc.robot), sc.omega_a_max,
        sc.omega_pa_max, controller, on_progress=lambda done, n: progress("control loop", done, n),
    )  # fmt: skip
    return Result(options, sc, plan)

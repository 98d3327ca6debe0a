"""The one way to run a placement (paper 12): the steps of Kot et al.'s Sec. 2, top to
bottom. The CLI, ``airis reproduce``, the benchmark and the tests call :func:`run`.

Example:
    >>> res = run(Options(trajectory="B2", step=0.09,
    ...                   region=(-0.1, 0.35, -0.35, 0.1, 0.0, 0.15)))
    >>> res.to_json()["valid"] > 0
    True
"""

from __future__ import annotations

import logging

from airis.core.executor import Executor, InProcessExecutor
from airis.core.system import Progress
from airis.placement.cell import default_cell, load_cell
from airis.placement.evaluate import PlacementOptions, PlacementProblem
from airis.placement.options import Options
from airis.placement.result import Result
from airis.placement.scenarios import resolve_trajectory
from airis.placement.search import Region, cmaes_search, grid_search
from airis.placement.wear import ratings_for

logger = logging.getLogger(__name__)


def problem_for(options: Options) -> PlacementProblem:
    """The trajectory, the cell, the robot's ratings and the evaluation options of a run."""
    # the tool trajectory: a shipped run (sampled path), a TUM file or a path YAML
    traj = resolve_trajectory(
        options.trajectory, speed=options.speed, dt=options.dt, accel=options.accel
    )
    # the cell: the paper's table, or the user's boxes, planes and meshes
    cell = load_cell(options.cell) if options.cell is not None else default_cell()
    # Table 1's ratings (Eq. 5) and the evaluation choices the paper leaves open
    evaluation = PlacementOptions(
        velocity_limits=options.velocity_limits,  # type: ignore[arg-type]
        continuity_factor=options.continuity_factor,
        self_collision=options.self_collision,
        gravity=options.gravity,
        collision_resolution=options.collision_resolution,
    )
    return PlacementProblem(options.robot, traj, cell, ratings_for(options.robot), evaluation)


def run(
    options: Options,
    progress: Progress | None = None,
    executor: Executor | None = None,
) -> Result:
    """Find the base location of least joint wear (Eq. 8) for ``options``.

    Args:
        options: the run.
        progress: ``progress(stage, done, total)`` as candidates finish.
        executor: where candidates are evaluated (default: this process).

    Raises:
        InputError: a file cannot be read or a size bound is exceeded.
        InfeasibleError: no candidate location is valid (the tightest reason named).
    """
    problem = problem_for(options)
    region = None if options.region is None else Region(options.region[0::2], options.region[1::2])
    stage = f"{options.search} {problem.trajectory.name}"

    def report(done: int, total: int) -> None:
        if progress is not None:
            progress(stage, done, total)

    ex = executor or InProcessExecutor()
    # Sec. 2.2: every candidate base (IK along the path, joint and velocity limits,
    # collisions, RNEA torques, wear w_j and f_f by Eqs. 4-8), least f_f wins
    if options.search == "grid":
        found = grid_search(
            problem, step=options.step, region=region, executor=ex, on_progress=report
        )
    else:  # the Discussion's global optimizer instead of the exhaustive grid
        found = cmaes_search(
            problem,
            step=options.step,
            region=region,
            executor=ex,
            budget=options.budget,
            seed=options.seed,
            on_progress=report,
        )
    logger.info("%s: %d candidates, %d valid", stage, found.candidates, len(found.valid))
    # Eqs. 9-10 (imp_W^B, imp_A^B) are in the result's JSON
    return Result(options, found, problem.trajectory, problem.cell)

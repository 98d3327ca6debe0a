"""The one way to run paper 06's experiment (Kang, Choi & Jung 2021, Sec. 4, Tables 2-5):
``airis rrt``, ``airis reproduce``, the benchmark and the tests call :func:`run`.

Example:
    >>> from airis.planning.options import Options
    >>> res = run(Options(map="map3", trials=2))
    >>> res.methods["midpoint_eps10"].mean_length <= res.methods["rrt"].mean_length
    True
"""

from __future__ import annotations

import logging
from functools import partial

from airis.core.executor import Executor, InProcessExecutor
from airis.core.system import Progress, no_progress
from airis.errors import InfeasibleError
from airis.planning.options import Options
from airis.planning.polygon_map import PolygonMap, resolve_map
from airis.planning.result import Result, TrialFigure
from airis.planning.trials import TrialSpec, method_stats, run_trial
from airis.planning.visibility import shortest_path

log = logging.getLogger(__name__)


def run(
    options: Options, progress: Progress | None = None, executor: Executor | None = None
) -> Result:
    """Run the experiment of paper 06 on one map.

    Args:
        options: the run's options.
        progress: ``progress(stage, done, total)``; stages ``map``, ``optimum``, ``trials``.
        executor: where the independent trials run (default: in this process); the
            result is the same for every executor (timings aside).

    Returns:
        Per-method statistics, the optimum and trial 0's tree and paths (the figure).

    Raises:
        InputError: an unknown map, an unreadable or malformed map file, or the OMPL
            baseline without OMPL installed.
        InfeasibleError: RRT found no path in any trial (``reason="budget"``).
    """
    report = progress or no_progress
    # the map (a shipped reconstruction or a user's file) and, if asked, the OMPL peer
    report("map", 0, 1)
    m = options.map if isinstance(options.map, PolygonMap) else resolve_map(options.map)
    if options.baseline == "ompl":
        from airis.planning.ompl_baseline import require_ompl

        require_ompl()
    # the exact optimum by visibility graph, the reference of every row
    report("optimum", 0, 1)
    optimum = shortest_path(m)
    # the independent trials: RRT (Alg. 1), post triangular (Alg. 3-4), midpoint
    # interpolation per ε (Alg. 3-5) and the OMPL peers
    spec = TrialSpec(map=m, rrt=options.rrt, epsilons=options.epsilons, seed=options.seed,
                     ompl_trials=options.n_ompl_trials, ompl_time=options.ompl_time)  # fmt: skip
    report("trials", 0, options.trials)
    ex = executor if executor is not None else InProcessExecutor()
    outcomes = ex.map(
        partial(run_trial, spec),
        range(options.trials),
        chunksize=1 if spec.ompl_trials else None,  # OMPL trials are slow: balance them
        on_progress=lambda done, total: report("trials", done, total),
    )
    # the statistics of Tables 2-5 over the trials
    if not any(o.samples is not None for o in outcomes):
        raise InfeasibleError(
            f"no path within the sample budget ({options.max_samples} samples)", reason="budget"
        )
    samples = [o.samples for o in outcomes if o.samples is not None]
    first = outcomes[0]
    figure = None
    if first.tree is not None and first.paths is not None:
        figure = TrialFigure(tree=first.tree, paths=first.paths)
    log.debug("planning %s: %d trials, optimum %.1f", m.name, options.trials, optimum.length)
    return Result(
        map=m,
        options=options,
        optimal_length=float(optimum.length),
        optimum=optimum.path,
        methods=method_stats(outcomes, spec.keys(), optimum.length),
        rrt_samples_mean=float(sum(samples) / len(samples)),
        figure=figure,
    )

"""OMPL peer baseline for paper 06 (Kang, Choi & Jung 2021, RRT + midpoint interpolation).

Runs OMPL's RRT, RRT-Connect or RRT* on a :class:`~airis.planning.polygon_map.PolygonMap` with the
same start, goal and collision geometry as our planner, so that planning times and path lengths
can be compared in one process.

Choices (OMPL 2.0.1's nanobind bindings):
    * State space: a 2-D ``RealVectorStateSpace`` with the map's bounds.
    * Validity: a Python callback on :meth:`MapCollision.point_free` (one point per call; the
      RRTs check new states only through the motion validator, which also tests the ends).
    * Motions: a ``MotionValidator`` subclass that calls the exact
      :meth:`MapCollision.segment_free`; OMPL's discretized checker (longest valid segment
      fraction) is not used, so OMPL and airis agree on every edge. The 2.0.1 trampoline answers
      the ``lastValid`` overload with the plain check. Every returned path is verified again
      with :meth:`MapCollision.path_free`.
    * Range = ``step`` (λ of the paper, 30 px). RRT and RRT-Connect stop at the first exact
      solution (the paper compares first complete paths); RRT* keeps improving until
      ``time_limit`` (its path-length objective has no cost threshold), so its time is the
      caller's budget. A planner that ends with only an approximate solution reports
      ``success=False``.
    * Goal: the exact goal state (threshold ~ machine epsilon). OMPL's RRT and RRT* reach it
      only through goal-biased samples, so their default goal bias (0.05) is kept.
    * Seeding: ``ompl.util.RNG.setSeed(seed + 1)`` before the space, planner and simplifier are
      built (OMPL reseeds its seed generator; seed 0 would be ignored, hence the ``+ 1``), which
      makes runs with the same seed reproducible within one process.
    * Simplification: ``"reduce_shortcut"`` is ``reduceVertices`` followed by
      ``partialShortcutPath`` (OMPL's ``shortcutPath`` is not exposed by the 2.0.1 bindings; on a
      non-compound space the partial shortcut shortcuts all coordinates); ``"simplify_max"`` is
      ``simplifyMax`` (shortcuts, B-spline corner cutting, vertex reduction until no progress).
    * Times: :func:`time.perf_counter` around ``solve()`` only (planner set-up excluded) and
      around the simplification separately; both include the Python callbacks, which dominate
      (see :func:`ompl_plan_profiled`).
    * OMPL's console output is switched off (``LOG_NONE``) during a call and restored after.

OMPL is an optional dependency: ``pip install 'airis[planning]'``.
"""

from __future__ import annotations

import contextlib
import logging
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any, Literal, NamedTuple, get_args

import numpy as np

from airis.errors import InputError
from airis.planning.collision import MapCollision
from airis.planning.polygon_map import PolygonMap

log = logging.getLogger(__name__)

Planner = Literal["rrt", "rrtconnect", "rrtstar"]
Simplify = Literal["none", "reduce_shortcut", "simplify_max"]
PLANNERS: tuple[str, ...] = get_args(Planner)
SIMPLIFIERS: tuple[str, ...] = get_args(Simplify)


@dataclass(frozen=True)
class OmplResult:
    """One OMPL planning run.

    Attributes:
        path: (k, 2) waypoints from start to goal [px]; (0, 2) when ``success`` is false.
        success: an exact, collision-free (re-verified) solution was found.
        time_ms: wall time of ``solve()`` [ms].
        simplify_ms: wall time of the simplification [ms]; 0 for ``"none"``.
    """

    path: np.ndarray = field(repr=False)
    success: bool
    time_ms: float
    simplify_ms: float


class OmplProfile(NamedTuple):
    """Where an OMPL run spends its time in Python (from :func:`ompl_plan_profiled`).

    Attributes:
        state_checks: calls of the state validity callback.
        motion_checks: calls of the motion validator callback.
        callback_ms: wall time inside both callbacks (planning and simplification) [ms].
        total_ms: ``time_ms + simplify_ms`` of the same run [ms].
    """

    state_checks: int
    motion_checks: int
    callback_ms: float
    total_ms: float

    @property
    def callback_fraction(self) -> float:
        """Share of the run spent in the Python callbacks."""
        return self.callback_ms / self.total_ms if self.total_ms > 0 else float("nan")


#: what to install for the OMPL baseline
OMPL_INSTALL_HINT = "the OMPL baseline needs ompl: pip install 'airis[planning]'"


def ompl_available() -> bool:
    """Whether the optional OMPL bindings can be imported."""
    try:
        import ompl  # noqa: F401
    except ImportError:
        return False
    return True


def require_ompl() -> None:
    """Check that OMPL is installed (before any work of a run that needs it).

    Raises:
        InputError: OMPL is missing (``param="baseline"``; the message names the extra).
    """
    if not ompl_available():
        raise InputError(OMPL_INSTALL_HINT, param="baseline")


def _import_ompl() -> tuple[Any, Any, Any]:
    require_ompl()
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    return ob, og, ou


@contextlib.contextmanager
def _quiet(ou: Any) -> Iterator[None]:
    """Silence OMPL's console output for the duration of the block."""
    previous = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_NONE)
    try:
        yield
    finally:
        ou.setLogLevel(previous)


class _Counter:
    """Call counts and time spent in the Python callbacks."""

    def __init__(self, timed: bool) -> None:
        self.timed = timed
        self.states = 0
        self.motions = 0
        self.seconds = 0.0


def _check_inputs(
    m: PolygonMap, planner: str, step: float, time_limit: float, simplify: str
) -> MapCollision:
    if planner not in PLANNERS:
        raise InputError(f"unknown ompl planner {planner!r}; valid choices: {', '.join(PLANNERS)}")
    if simplify not in SIMPLIFIERS:
        raise InputError(
            f"unknown simplification {simplify!r}; valid choices: {', '.join(SIMPLIFIERS)}"
        )
    if not np.isfinite(step) or step <= 0:
        raise InputError(f"step must be positive, got {step}")
    if not np.isfinite(time_limit) or time_limit <= 0:
        raise InputError(f"time_limit must be positive [s], got {time_limit}")
    return MapCollision(m)  # PolygonMap guarantees a free start and goal


def _run(
    m: PolygonMap,
    planner: str,
    step: float,
    time_limit: float,
    seed: int,
    simplify: str,
    counter: _Counter,
) -> OmplResult:
    return _run_variants(m, planner, step, time_limit, seed, (simplify,), counter)[simplify]


def _run_variants(
    m: PolygonMap,
    planner: str,
    step: float,
    time_limit: float,
    seed: int,
    modes: tuple[str, ...],
    counter: _Counter,
) -> dict[str, OmplResult]:
    """Plan once, then simplify a copy of the raw path with each of ``modes``."""
    ob, og, ou = _import_ompl()
    for mode in modes:
        col = _check_inputs(m, planner, step, time_limit, mode)
    xmin, ymin, xmax, ymax = (float(v) for v in m.bounds)
    clock = time.perf_counter

    if counter.timed:

        def state_valid(s: Any) -> bool:
            t0 = clock()
            counter.states += 1
            ok = col.point_free((s[0], s[1]))
            counter.seconds += clock() - t0
            return ok

    else:

        def state_valid(s: Any) -> bool:
            counter.states += 1
            return col.point_free((s[0], s[1]))

    class ExactMotionValidator(ob.MotionValidator):
        """Exact segment-vs-polygon check of an edge (no discretization)."""

        def checkMotion(self, s1: Any, s2: Any) -> bool:
            t0 = clock() if counter.timed else 0.0
            counter.motions += 1
            ok = bool(col.segment_free(np.array([s1[0], s1[1]]), np.array([s2[0], s2[1]])))
            if counter.timed:
                counter.seconds += clock() - t0
            return ok

    with _quiet(ou):
        ou.RNG.setSeed(int(seed) + 1)
        space = ob.RealVectorStateSpace(2)
        bounds = ob.RealVectorBounds(2)
        bounds.setLow(0, xmin)
        bounds.setLow(1, ymin)
        bounds.setHigh(0, xmax)
        bounds.setHigh(1, ymax)
        space.setBounds(bounds)
        si = ob.SpaceInformation(space)
        si.setStateValidityChecker(state_valid)
        validator = ExactMotionValidator(si)
        si.setMotionValidator(validator)
        si.setup()
        start, goal = si.allocState(), si.allocState()
        start[0], start[1] = float(m.start[0]), float(m.start[1])
        goal[0], goal[1] = float(m.goal[0]), float(m.goal[1])
        pdef = ob.ProblemDefinition(si)
        pdef.setStartAndGoalStates(start, goal)
        cls = {"rrt": og.RRT, "rrtconnect": og.RRTConnect, "rrtstar": og.RRTstar}[planner]
        p = cls(si)
        p.setRange(float(step))
        p.setProblemDefinition(pdef)
        p.setup()
        simplifier = og.PathSimplifier(si)

        t0 = clock()
        status = p.solve(float(time_limit))
        time_ms = 1e3 * (clock() - t0)
        exact = bool(pdef.hasExactSolution())
        if not exact:
            log.debug("ompl %s on %s: %s", planner, m.name, status.asString())
            return {mode: OmplResult(np.empty((0, 2)), False, time_ms, 0.0) for mode in modes}
        raw = pdef.getSolutionPath()
        paths = {}
        for mode in modes:
            path = og.PathGeometric(raw)  # a copy: each mode starts from the raw path
            simplify_ms = 0.0
            if mode != "none":
                t0 = clock()
                if mode == "reduce_shortcut":
                    simplifier.reduceVertices(path)
                    simplifier.partialShortcutPath(path)
                else:
                    simplifier.simplifyMax(path)
                simplify_ms = 1e3 * (clock() - t0)
            P = np.array([[s[0], s[1]] for s in path.getStates()], dtype=float)
            paths[mode] = (P, simplify_ms)
    out = {}
    for mode, (P, simplify_ms) in paths.items():
        ok = bool(col.path_free(P))
        if not ok:  # cannot happen with the exact validator; never report a colliding path
            log.warning("ompl %s returned a colliding path on %s", planner, m.name)
        out[mode] = OmplResult(P if ok else np.empty((0, 2)), ok, time_ms, simplify_ms)
    return out


def ompl_plan(
    m: PolygonMap,
    planner: Literal["rrt", "rrtconnect", "rrtstar"],
    *,
    step: float = 30.0,
    time_limit: float = 1.0,
    seed: int = 0,
    simplify: Literal["none", "reduce_shortcut", "simplify_max"] = "none",
) -> OmplResult:
    """Plan on ``m`` with an OMPL planner (same start, goal and exact collision geometry).

    Args:
        m: the polygon map.
        planner: ``"rrt"``, ``"rrtconnect"`` (both stop at the first solution) or ``"rrtstar"``
            (runs for the whole ``time_limit``).
        step: OMPL's range, λ of the paper [px].
        time_limit: planning budget [s].
        seed: seed of OMPL's random number generators.
        simplify: ``"none"``, ``"reduce_shortcut"`` or ``"simplify_max"``.

    Returns:
        The path, whether it is an exact collision-free solution, and the planning and
        simplification times.

    Raises:
        InputError: unknown planner or simplification, or a non-positive step or time limit.
        ImportError: ompl is not installed.
    """
    return _run(m, planner, step, time_limit, seed, simplify, _Counter(timed=False))


def ompl_plan_variants(
    m: PolygonMap,
    planner: Literal["rrt", "rrtconnect", "rrtstar"],
    *,
    step: float = 30.0,
    time_limit: float = 1.0,
    seed: int = 0,
    modes: tuple[str, ...] = ("none", "reduce_shortcut", "simplify_max"),
) -> dict[str, OmplResult]:
    """One OMPL solve, its raw path simplified by each of ``modes`` (each from the raw
    path; the planning time is the same solve's). Arguments as :func:`ompl_plan`."""
    return _run_variants(m, planner, step, time_limit, seed, tuple(modes), _Counter(timed=False))


def ompl_plan_profiled(
    m: PolygonMap,
    planner: Literal["rrt", "rrtconnect", "rrtstar"],
    *,
    step: float = 30.0,
    time_limit: float = 1.0,
    seed: int = 0,
    simplify: Literal["none", "reduce_shortcut", "simplify_max"] = "none",
) -> tuple[OmplResult, OmplProfile]:
    """:func:`ompl_plan` with the callbacks counted and timed (slightly slower; for reports).

    Returns:
        The result and an :class:`OmplProfile` of the Python callbacks.
    """
    counter = _Counter(timed=True)
    res = _run(m, planner, step, time_limit, seed, simplify, counter)
    prof = OmplProfile(
        counter.states, counter.motions, 1e3 * counter.seconds, res.time_ms + res.simplify_ms
    )
    return res, prof

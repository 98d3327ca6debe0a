"""The one way to run the bigraph system (paper 13): load a model, explore its tracking
transition system (Sec. 2.2), then plan walks to a goal (Sec. 2.4, Table 22) or verify a
walk (Sec. 2.5, with the requirements of Sec. 3.3).

Run times are measured without tracing. Peak memory (tracemalloc, which slows Python code
about tenfold) is measured only when ``Options.memory`` asks for it, in a second, traced
run of the same step; ``peak_memory_mb`` is ``None`` otherwise.

Example:
    >>> result = run(Options(model="intro", command="plan", strategy="up-to-l", l=2))
    >>> [w["labels"] for w in result.to_json()["walks"]]
    [['f3'], ['f1', 'f4'], ['f2', 'f4']]
"""

from __future__ import annotations

import time
import tracemalloc
from collections.abc import Callable
from typing import Any, TypeVar

from airis.bigraphs.goals import goal_states, named_pattern
from airis.bigraphs.options import Options
from airis.bigraphs.parser import load_brs, model_path
from airis.bigraphs.result import Result
from airis.bigraphs.search import SearchStats, find_walks
from airis.bigraphs.tts import explore
from airis.bigraphs.verify import verify_walk
from airis.bigraphs.walks import parse_walk
from airis.core.system import Progress, no_progress
from airis.errors import InfeasibleError

T = TypeVar("T")


def timed(fn: Callable[[], T]) -> tuple[T, float]:
    """``fn()`` and its wall time [s] (untraced)."""
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def traced_peak_mb(fn: Callable[[], Any]) -> float:
    """The tracemalloc peak [MB] of ``fn()`` (a separate run: tracing slows it down)."""
    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1] / 2**20
    finally:
        tracemalloc.stop()


def run(options: Options, progress: Progress | None = None) -> Result:
    """Run ``options.command`` on ``options.model``; see the module docstring.

    Raises:
        InputError: a bad model file, pattern, goal or walk.
        InfeasibleError: plan found no walk.
        ModelError: verify: the model is incorrect on the walk (Sec. 3.1).
    """
    progress = progress or no_progress
    o = options
    # the tracking BRS: a shipped model or a .big file, and its forbidden patterns
    progress("load", 0, 1)
    path = model_path(o.model)
    brs = load_brs(path)
    forbidden = [named_pattern(brs, f) for f in o.forbid]
    # the TTS, breadth first from the initial state (Sec. 2.2)
    progress("explore", 0, 1)
    tts, t_explore = timed(lambda: explore(brs, max_states=o.max_states))
    progress("explore", 1, 1)
    if o.command == "explore":
        peak = traced_peak_mb(lambda: explore(brs, max_states=o.max_states)) if o.memory else None
        n = len(tts.states)
        data = {
            "model": str(path),
            "states": n,
            "transitions": len(tts.transitions),
            "objects": {str(k): v for k, v in tts.objects.items()},
            "agents": list(tts.agents),
            "truncated": tts.truncated,
            "runtime_s": t_explore,
            "states_per_s": n / t_explore if t_explore > 0 else float("inf"),
            "peak_memory_mb": peak,
        }
        return Result(o, data, tts)
    if o.command == "plan":
        # the goal states and the walks of the strategy (Table 22), M_K^{t+1} = M_K^t · M_F
        progress("plan", 0, 1)
        goals = goal_states(tts, o.goal, brs=brs)
        strat = o.strategy_enum
        stats = SearchStats()

        def search(st: SearchStats | None = None):
            return find_walks(tts, goals, strat, n=o.n, l=o.l, max_time=o.max_time,
                              forbidden=forbidden, sync=o.sync, brs=brs, stats=st)  # fmt: skip

        walks, t_plan = timed(lambda: search(stats))
        peak = traced_peak_mb(search) if o.memory else None
        progress("plan", 1, 1)
        if not walks:
            raise InfeasibleError(
                f"no walk to {o.goal} within {o.l} steps ({strat.value}"
                + (f", mission time <= {o.max_time}" if o.max_time is not None else "")
                + ")",
                reason="no-walk",
            )
        data = {
            "model": str(path),
            "states": len(tts.states),
            "transitions": len(tts.transitions),
            "goal_states": sorted(goals),
            "strategy": strat.value,
            "n": o.n,
            "l": o.l,
            "max_time": o.max_time,
            "explore_s": t_explore,
            "plan_s": t_plan,
            "peak_memory_mb": peak,
            "steps": stats.steps,
            "count": len(walks),
            "lengths": sorted({w.length for w in walks}),
            "min_mission_time": min(w.mission_time for w in walks),
            "walks": [w.as_dict() for w in walks],
        }
        return Result(o, data, tts, walks=walks)
    # verify: the four phases on the walk (Sec. 2.5) and the requirements (Sec. 3.3)
    progress("verify", 0, 1)
    w = parse_walk(tts, o.walk or "", o.sync)
    res = verify_walk(brs, tts, w, forbidden=forbidden, max_time=o.max_time)
    model_error = res.error  # a ModelError (an AirisError) naming the time, rule and c1/c2
    if model_error is not None:
        raise model_error
    progress("verify", 1, 1)
    data = {
        "model": str(path),
        "walk": list(w.labels),
        "rules": list(w.rules),
        "length": w.length,
        "mission_time": w.mission_time,
        "ok": res.ok,
        "states_at_time": [s.as_dict() for s in res.states_at_time],
        "violations": [
            {"d": v.d, "requirement": v.requirement, "detail": v.detail} for v in res.violations
        ],
    }
    return Result(o, data, tts, walks=[w], verification=res)

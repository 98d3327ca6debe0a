"""Reproduction of Cybulski & Zieliński's examples (paper 13) for the HTML report: the
introductory example's ``M_F``, ``M_K^1`` and ``M_K^2`` (Sec. 2.4), Table 21's ``E(i)``,
Example 1's Phase 4 failure and its fix (Sec. 3.1, Table 16), Example 2's states at each time
(Sec. 3.2, Table 18), and the warehouse (Sec. 3.3-3.4): state-space sizes against 666 / 5325
and 5765 / 70 701 (ERRATA 13: Fig. 11 is not in the text, order-of-magnitude targets), the
15-step single-robot walks of 21 time units, the mission-time requirement ``T = 20`` met by
two-robot walks of 18 steps, the collision patterns of Fig. 14, and the memory of the walk
search at ``N = 500`` against the paper's ~700 MB.

The positional order of the pairs inside a SAT configuration follows the vertex order of the
states (Table 3's supports in the paper, the rewriting engine's here); both are shown: the
Table 4 functions as printed reproduce the paper's tuples exactly, ``intro.big`` reproduces
them up to that order.
"""

from __future__ import annotations

import logging
import time
from functools import partial
from pathlib import Path
from typing import Any

from airis.bigraphs.gantt import plot_gantt, plot_states
from airis.bigraphs.goals import goal_states, named_pattern
from airis.bigraphs.parser import load_brs, model_path
from airis.bigraphs.pipeline import timed, traced_peak_mb
from airis.bigraphs.search import SearchStats, find_walks
from airis.bigraphs.statespace import (
    TransitionFunction,
    evaluate,
    format_matrix,
    initial_matrix,
    make_matrix,
    sat_by_id,
    sat_time,
    step,
    transition_functions,
    transition_matrix,
)
from airis.bigraphs.tts import explore
from airis.bigraphs.verify import extend_walk, verify_walk
from airis.bigraphs.walks import parse_walk
from airis.core.checks import require_choice
from airis.core.executor import Executor, InProcessExecutor
from airis.core.report import Report
from airis.core.system import BUDGETS, Budget, Progress, Section, no_progress

log = logging.getLogger(__name__)

#: the paper's printed values
PAPER = {
    "M_F": [["f_null", "f1 + f2", "f3"], ["f_null", "f_null", "f4"],
            ["f_null", "f_null", "f_null"]],
    "M_K^1": ["0", "[⟨(2,0), (1,2)⟩, {r1_1}] + [⟨(1,0), (2,2)⟩, {r1_1}]",
              "[⟨(1,1), (2,1)⟩, {r2_1}]"],
    "M_K^2": ["0", "0", "[⟨(1,2), (2,2)⟩, {r1_1, r1_2}] + [⟨(2,2), (1,2)⟩, {r1_1, r1_2}]"],
    "table21": [(((1, 2), (2, 2), (3, 2)), 2, 3.0), (((1, 6), (2, 0), (3, 0)), 6, 1.0),
                (((1, 2), (2, 4), (3, 0)), 4, 1.5), (((1, 1), (2, 1), (3, 4)), 4, 1.5),
                (((1, 3), (2, 2), (3, 1)), 3, 2.0), (((1, 1), (2, 1), (3, 0)), 1, 2.0)],
    "example2_sat": {0: ((1, 0), (2, 0)), 1: ((1, 1), (2, 1)), 2: ((1, 2), (2, 2))},
    "example2_ui": {0: "{(0,0),(1,1),(2,2),(3,3),(4,4)}", 1: "{(0,0),(3,1),(2,2),(1,3),(4,4)}",
                    2: "{(0,3),(3,0),(4,1),(1,4),(2,2)}"},
    "warehouse": (666, 5325),
    "warehouse3": (5765, 70701),
    "first_walk": (15, 21),
    "two_robot_walk": (18, 20),
    "memory_mb_n500": 700.0,
}  # fmt: skip


def table4_functions() -> list[TransitionFunction]:
    """Table 4's ``f1``-``f4`` as printed (positions as in Table 3's supports)."""
    return [
        TransitionFunction(0, "f1", "r1", 0, 1, (1, 0), (0,), 2),
        TransitionFunction(1, "f2", "r1", 0, 1, (0, 1), (1,), 2),
        TransitionFunction(2, "f3", "r2", 0, 2, (0, 1), (0, 1), 1),
        TransitionFunction(3, "f4", "r1", 1, 2, (1, 0), (0,), 2),
    ]


def _rule_view(mk) -> list[str]:
    """A matrix with rule-labelled histories, as Sec. 2.4 prints it."""
    out = []
    for col in mk:
        if not col:
            out.append("0")
            continue
        parts = []
        for c in col:
            sat = ", ".join(f"({o},{t})" for o, t in c.sat)
            hist = ", ".join(sorted(c.rule_history(), key=lambda s: (s.rsplit("_", 1)[1], s)))
            parts.append(f"[⟨{sat}⟩, {{{hist}}}]")
        out.append(" + ".join(parts))
    return out


def intro_oracles() -> dict:
    """``M_F``, ``M_K^1``, ``M_K^2``: Table 4 as printed and ``intro.big`` through the engine."""
    mf4 = make_matrix(3, table4_functions())
    mk = initial_matrix(3, 2)
    table4 = {}
    for t in range(2):
        mk = step(mk, mf4, t)
        table4[f"M_K^{t + 1}"] = _rule_view(mk)
    tts = explore(load_brs(model_path("intro")))
    mf = transition_matrix(tts)
    mk = initial_matrix(tts)
    ours, ours_sorted = {}, {}
    for t in range(2):
        mk = step(mk, mf, t)
        ours[f"M_K^{t + 1}"] = format_matrix(mk)
        ours_sorted[f"M_K^{t + 1}"] = [sorted((sat_by_id(c.sat), sorted(c.rule_history()))
                                              for c in col) for col in mk]  # fmt: skip
    mk4 = initial_matrix(3, 2)
    t4_sorted = {}
    for t in range(2):
        mk4 = step(mk4, mf4, t)
        t4_sorted[f"M_K^{t + 1}"] = [sorted((sat_by_id(c.sat), sorted(c.rule_history()))
                                            for c in col) for col in mk4]  # fmt: skip
    return {
        "M_F": mf.symbolic(),
        "M_F_matches": mf.symbolic() == PAPER["M_F"],
        "table4": table4,
        "table4_matches": all(table4[k] == PAPER[k] for k in ("M_K^1", "M_K^2")),
        "ours": ours,
        "ours_match_up_to_order": ours_sorted == t4_sorted,
    }


def example1() -> dict:
    """Example 1: Phase 4 fails for mov2 with c1 = false; the fixed model passes."""
    brs = load_brs(model_path("example1"))
    tts = explore(brs)
    w = parse_walk(tts, "mov1,mov2")
    res = verify_walk(brs, tts, w)
    err = res.error
    out: dict[str, Any] = {
        "walk": list(w.labels),
        "ok": res.ok,
        "error": None if err is None else str(err),
        "rule": None if err is None else err.rule,
        "c1": None if err is None else err.c1,
        "d": None if err is None else err.d,
    }
    brs_f = load_brs(model_path("example1_fixed"))
    tts_f = explore(brs_f)
    goal = goal_states(tts_f, "AT3.(B | O | id)", brs_f)
    walks = find_walks(tts_f, goal, "first", brs=brs_f)
    fixed = [(list(wf.rules), verify_walk(brs_f, tts_f, wf).ok) for wf in walks]
    out["fixed"] = [{"rules": r, "ok": ok} for r, ok in fixed]
    out["fixed_ok"] = bool(fixed) and all(ok for _, ok in fixed)
    return out


def example2(figdir: Path | None = None) -> dict:
    """Example 2: the paper's walk (r1, r2 by robot 2, then r1, r2 by robot 1), Table 18."""
    brs = load_brs(model_path("example2"))
    tts = explore(brs)
    goal = goal_states(tts, "AT3.(B | B)", brs)
    chosen = None
    for w in find_walks(tts, goal, "up-to-l", l=4):
        objs = [set(e.objects) for e in extend_walk(tts, w)]
        if w.rules == ("r1", "r2", "r1", "r2") and objs == [{2}, {2}, {1}, {1}]:
            chosen = w
            break
    if chosen is None:  # pragma: no cover - the shipped model has it
        return {"found": False}
    res = verify_walk(brs, tts, chosen)
    rows = []
    for s in res.states_at_time:
        ui_of = {v: u for u, v in s.ui_map.items()}
        where = {}
        for u, v in sorted(s.ui_map.items()):
            p = s.state.parents[v]
            where[u] = (s.state.controls[v].name, ui_of[p] if p >= 0 else "root")
        rows.append({"d": s.d, "sat": s.sat, "state": str(s.state), "where": where,
                     "ui_map": dict(sorted(s.ui_map.items()))})  # fmt: skip
    out = {
        "found": True,
        "walk": list(chosen.labels),
        "ok": res.ok,
        "states": rows,
        "sat_match": [r["sat"] for r in rows] == [PAPER["example2_sat"][d] for d in range(3)],
    }
    if figdir is not None:
        out["states_png"] = str(plot_states(res.states_at_time, figdir / "bigraph_example2.png"))
        out["gantt_png"] = str(plot_gantt(chosen, tts, figdir / "bigraph_example2_gantt.png",
                                          title="Example 2 (Fig. 10)"))  # fmt: skip
    return out


def _explore_measured(name: str) -> tuple[Any, Any, dict]:
    """Explore a shipped model; run time without tracing (tracemalloc slows Python down)."""
    brs = load_brs(model_path(name))
    tts, dt = timed(lambda: explore(brs))
    return brs, tts, {"states": len(tts.states), "transitions": len(tts.transitions),
                      "runtime_s": dt, "states_per_s": len(tts.states) / dt}  # fmt: skip


def warehouse_goal(brs: Any) -> str:
    """The goal of a warehouse model: its ``goal`` bigraph or first predicate if it has one,
    else "every object in an unloading area of its type and every robot back at the beacon",
    ``MA{x}.(B | A | A | id) || DT1.OT1 || DT2.(OT2 | OT2)`` for the two-robot warehouse."""
    if "goal" in brs.bigraphs:
        return "goal"
    if brs.preds:
        return brs.preds[0]
    names = [c.name for c in brs.initial.controls]

    def many(ctrl: str) -> str:
        k = names.count(ctrl)
        return ctrl if k == 1 else "(" + " | ".join([ctrl] * k) + ")"

    robots = " | ".join(["A"] * names.count("A"))
    return f"MA{{x}}.(B | {robots} | id) || DT1.{many('OT1')} || DT2.{many('OT2')}"


#: Fig. 14: two robots in one area while at least one carries an object of type 1 / 2
COLLISIONS = ("MA{x}.(A.OT1 | A.id | id)", "MA{x}.(A.OT2 | A.id | id)")


def collision_patterns(brs: Any) -> list:
    """Fig. 14's patterns: the model's ``collision*`` bigraphs, else :data:`COLLISIONS`."""
    names = sorted(n for n in brs.bigraphs if n.startswith("collision")) or list(COLLISIONS)
    return [named_pattern(brs, n) for n in names]


def search_measured(tts, goal, strategy: str, *, trace: bool = True, **kw) -> tuple[list, dict]:
    """``find_walks`` with its run time (untraced) and, with ``trace``, its tracemalloc peak."""
    stats = SearchStats()
    walks, dt = timed(lambda: find_walks(tts, goal, strategy, stats=stats, **kw))
    out = {"runtime_s": dt, "steps": stats.steps, "count": len(walks)}
    if trace:
        out["peak_memory_mb"] = traced_peak_mb(lambda: find_walks(tts, goal, strategy, **kw))
    return walks, out


def warehouse(figdir: Path | None = None, *, n: int = 500) -> dict:
    """The warehouse of Sec. 3.3: sizes, the first walks, T = 20, collisions, memory."""
    out: dict[str, Any] = {}
    brs, tts, size = _explore_measured("warehouse")
    out["size"] = size
    goal = goal_states(tts, warehouse_goal(brs), brs)
    out["goal_states"] = len(goal)
    # Fig. 12: the first walks, first N found
    first, m1 = search_measured(tts, goal, "first-n", n=n, l=25)
    out["first"] = {**m1, **_summary(tts, first)}
    # Sec. 3.3.1: mission time <= 20; the best N (by E) favour using both robots
    timed, m2 = search_measured(tts, goal, "best-n", n=n, l=25, max_time=20)
    out["max_time_20"] = {**m2, **_summary(tts, timed)}
    _, m3 = search_measured(tts, goal, "first-n", n=n, l=25, max_time=20, trace=False)
    out["max_time_20_first_n"] = {"count": m3["count"], "runtime_s": m3["runtime_s"]}
    # Sec. 3.3.2: and no collision (Fig. 14) in any state at time d
    pats = collision_patterns(brs)
    out["collision_patterns"] = len(pats)
    safe, m4 = search_measured(tts, goal, "best-n", n=n, l=25, max_time=20, forbidden=pats,
                               brs=brs, trace=False)  # fmt: skip
    out["collision_free"] = {**m4, **_summary(tts, safe)}
    out["collisions_in_t20_walks"] = sum(
        not verify_walk(brs, tts, w, forbidden=pats, stop_at_violation=True).ok for w in timed[:50]
    )
    if figdir is not None:
        if first:
            out["first_gantt_png"] = str(plot_gantt(
                first[0], tts, figdir / "bigraph_warehouse_first.png",
                title=f"warehouse: first walk ({first[0].length} steps, "
                f"{first[0].mission_time} time units; Fig. 12)"))  # fmt: skip
        for key, walks, what in (
            ("timed_gantt_png", timed, "T <= 20 (Fig. 13)"),
            ("safe_gantt_png", safe, "T <= 20, no collision"),
        ):
            if walks:
                best = min(walks, key=lambda w: (w.mission_time, w.length))
                out[key] = str(plot_gantt(
                    best, tts, figdir / f"bigraph_warehouse_{key.split('_')[0]}.png",
                    title=f"warehouse, {what}: {best.length} steps, {best.mission_time} "
                    "time units"))  # fmt: skip
    return out


def _summary(tts, walks) -> dict:
    return {
        "lengths": sorted({w.length for w in walks}),
        "mission_times": sorted({w.mission_time for w in walks}),
        "agents_used": sorted({len(_agents_used(tts, w)) for w in walks}),
    }


def _agents_used(tts, w) -> set[int]:
    agents = set(tts.agents)
    used: set[int] = set()
    for a in w.schedule(transition_functions(tts)):
        used.update(o for o in a.objects if o in agents)
    return used


TITLE = "Bigraphs for multi-agent systems (Cybulski & Zieliński, paper 13)"

#: the independent parts of the section, the longest first (they go through the executor)
PARTS_QUICK = ("warehouse", "example2", "example1", "intro")
PARTS_FULL = ("warehouse3", *PARTS_QUICK)


def compute(part: str, figdir: Path) -> dict:
    """One independent part of the section (a top-level function: executors pickle it)."""
    if part == "intro":
        return intro_oracles()
    if part == "example1":
        return example1()
    if part == "example2":
        return example2(figdir)
    if part == "warehouse":
        return warehouse(figdir)
    if part == "warehouse3":
        return _explore_measured("warehouse3")[2]
    raise ValueError(f"unknown part {part!r}")


def section(
    budget: Budget = "quick",
    executor: Executor | None = None,
    out: Path = Path("airis-out/figures/bigraphs"),
    progress: Progress | None = None,
) -> Section:
    """The paper-13 part of ``airis reproduce``.

    Args:
        budget: ``full``: the oracles, Examples 1 and 2, the two-robot warehouse (sizes,
            walks, T = 20, collisions, memory, Gantt charts) and the three-robot warehouse's
            exploration; ``quick``: the same without the three-robot exploration (about
            90 s on its own).
        executor: where the independent parts run (default: this process).
        out: folder for the PNGs.
        progress: ``progress(stage, done, total)``.

    Returns:
        The section; ``summary`` holds ``intro``, ``table21_ok``, ``example1``,
        ``example2`` and ``warehouse`` (with ``size3`` for ``full``).
    """
    require_choice("budget", budget, BUDGETS)
    t0 = time.perf_counter()
    progress = progress or no_progress
    parts = PARTS_FULL if budget == "full" else PARTS_QUICK
    reduced = [] if budget == "full" else [
        "the three-robot warehouse (warehouse3, 5765 states / 70 701 transitions in the "
        "paper) is not explored"
    ]  # fmt: skip
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    ex = executor if executor is not None else InProcessExecutor()
    progress("bigraphs", 0, len(parts))
    done = ex.map(partial(compute, figdir=out), parts, chunksize=1,
                  on_progress=lambda d, t: progress("bigraphs", d, t))  # fmt: skip
    results = dict(zip(parts, done, strict=True))
    if "warehouse3" in results:
        results["warehouse"]["size3"] = results.pop("warehouse3")
    body = Report("")
    summary = fill_report(body, results)
    return Section("bigraphs", TITLE, budget, reduced, body, summary,
                   elapsed_s=time.perf_counter() - t0)  # fmt: skip


def fill_report(report: Report, results: dict[str, dict]) -> dict:
    """The section's tables and figures from the parts' results; returns its summary."""
    report.paragraph(
        "Walk generation by M_K^{t+1} = M_K^t · M_F (Sec. 2.4), the evaluation function E "
        "(Table 21), the four verification phases (Sec. 2.5) and the non-functional "
        "requirements (Sec. 3.3) on the paper's models. Cooperating objects must be at the "
        "same time (Table 4's f3). ERRATA 13: histories name transition functions; E = 0 "
        "when t_max = 0; the warehouse layout is ours (Fig. 11 is not in the text)."
    )
    out: dict[str, Any] = {}
    intro = results["intro"]
    out["intro"] = {k: intro[k] for k in ("M_F_matches", "table4_matches",
                                          "ours_match_up_to_order")}  # fmt: skip
    rows = [
        [
            "M_F",
            " | ".join(" ; ".join(r) for r in PAPER["M_F"]),
            " | ".join(" ; ".join(r) for r in intro["M_F"]),
            _yes(intro["M_F_matches"]),
        ]
    ]
    for k in ("M_K^1", "M_K^2"):
        rows.append(
            [
                f"{k} (Table 4 as printed)",
                " | ".join(PAPER[k]),
                " | ".join(intro["table4"][k]),
                _yes(intro["table4"][k] == PAPER[k]),
            ]
        )
        rows.append(
            [
                f"{k} (intro.big)",
                " | ".join(PAPER[k]),
                " | ".join(intro["ours"][k]),
                "same up to pair order" if intro["ours_match_up_to_order"] else "no",
            ]
        )
    report.table(["matrix", "paper", "ours", "match"], rows,
                 caption="Introductory example (Sec. 2.4)")  # fmt: skip
    t21 = []
    for sat, t_max, e in PAPER["table21"]:
        t21.append([str(sat), t_max, e, sat_time(sat), evaluate(sat),
                    _yes(abs(evaluate(sat) - e) < 1e-12)])  # fmt: skip
    out["table21_ok"] = all(r[-1] == "yes" for r in t21)
    report.table(["i", "t_max (paper)", "E (paper)", "t_max (ours)", "E (ours)", "match"], t21,
                 caption="Table 21: the evaluation function")  # fmt: skip
    ex1 = results["example1"]
    out["example1"] = ex1
    report.table(
        ["model", "paper", "ours"],
        [["example1 (mov1, mov2)", "Phase 4: c1 = false for mov2 (Table 16)",
          ex1["error"] or "passed"],
         ["example1_fixed", "passes (O passive, robot in AT3 waits)",
          "; ".join(f"{','.join(f['rules'])}: {'passes' if f['ok'] else 'fails'}"
                    for f in ex1["fixed"])]],
        caption="Example 1: model verification (Sec. 3.1)",
    )  # fmt: skip
    ex2 = results["example2"]
    out["example2"] = {k: v for k, v in ex2.items() if k != "states"}
    if ex2.get("found"):
        report.table(
            ["d", "SAT (paper)", "SAT (ours)", "UI map (paper)", "where each UI is (ours)"],
            [[r["d"], str(PAPER["example2_sat"][r["d"]]), str(r["sat"]),
              PAPER["example2_ui"][r["d"]],
              ", ".join(f"{u}:{c}∈{p}" for u, (c, p) in r["where"].items())]
             for r in ex2["states"]],
            caption="Example 2: states at each time d (Table 18); at d = 1 both robots are "
            "in AT2, a state the walk does not visit",
        )  # fmt: skip
        report.image(ex2["states_png"], "Example 2 states at each time")
        report.image(ex2["gantt_png"], "Example 2 Gantt chart")
    wh = results["warehouse"]
    out["warehouse"] = wh
    size_rows = [
        [
            "warehouse (2 robots)",
            *PAPER["warehouse"],
            wh["size"]["states"],
            wh["size"]["transitions"],
            wh["size"]["runtime_s"],
        ]
    ]
    if "size3" in wh:
        size_rows.append(
            [
                "warehouse3 (3 robots)",
                *PAPER["warehouse3"],
                wh["size3"]["states"],
                wh["size3"]["transitions"],
                wh["size3"]["runtime_s"],
            ]
        )
    report.table(["model", "states (paper)", "transitions (paper)", "states", "transitions",
                  "explore (s)"], size_rows,
                 caption="Warehouse state spaces (ERRATA 13: orders of magnitude)")  # fmt: skip
    f, t, c = wh["first"], wh["max_time_20"], wh["collision_free"]
    report.table(
        ["search (N = 500)", "paper", "lengths", "mission times", "agents used", "walks",
         "peak (MB)", "time (s)"],
        [["first N found", "15 steps, 21 time units, one robot (Fig. 12)", str(f["lengths"]),
          str(f["mission_times"]), str(f["agents_used"]), f["count"], f["peak_memory_mb"],
          f["runtime_s"]],
         ["first N best found, T = 20", "18 steps, <= 20 time units, two robots (Fig. 13)",
          str(t["lengths"]), str(t["mission_times"]), str(t["agents_used"]), t["count"],
          t["peak_memory_mb"], t["runtime_s"]],
         ["first N best found, T = 20, no collision (Fig. 14)", "(not reported)",
          str(c["lengths"]), str(c["mission_times"]), str(c["agents_used"]), c["count"],
          "-", c["runtime_s"]]],
        caption="Warehouse walks; the paper's peak memory at N = 500 was about 700 MB. "
        f"First N found with T = 20 finds {wh['max_time_20_first_n']['count']} walks within "
        "25 steps: its columns fill with slow courses. "
        f"{wh['collisions_in_t20_walks']} of the first 50 T = 20 walks have a collision.",
    )  # fmt: skip
    for key, alt in (
        ("first_gantt_png", "warehouse first walk"),
        ("timed_gantt_png", "warehouse walk with T <= 20"),
        ("safe_gantt_png", "warehouse walk with T <= 20 and no collision"),
    ):
        if key in wh:
            report.image(wh[key], alt)
    return out


def _yes(b: bool) -> str:
    return "yes" if b else "no"

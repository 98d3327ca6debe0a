"""The navigation experiment of paper 02 (Engemann et al., Sec. 3.1): every start-goal
tuple of a hall through the four planners, scored against the generated right-hand
reference (aMSE, Eq. 5, m²), with the peers (pyastar2d, scikit-image MCP) on the default
weights and the csgraph optimum as the oracle of Dijkstra's cost; and the aggregation into
Tables 1 and 2.

One hall is one independent item of the sweep (:func:`evaluate_hall`), so the ten halls
go through :mod:`airis.core.executor` like every other sweep.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from airis.inspection.hall import load_hall
from airis.inspection.layers import build_costmap
from airis.inspection.metrics import amse
from airis.inspection.options import PlanOptions
from airis.inspection.paper import GROUPS
from airis.inspection.planners import Planners
from airis.inspection.reference import reference_path


@dataclass(frozen=True)
class HallJob:
    """One hall of the sweep: its name (or YAML), the planner options, and whether to run
    the peers and the oracle."""

    hall: str
    options: PlanOptions
    peers: bool = True
    oracle: bool = True


def _round(v: float, nd: int = 4) -> float:
    return float(round(float(v), nd))


def evaluate_hall(job: HallJob) -> list[dict[str, Any]]:
    """Every tuple of one hall: per planner its cost, expanded cells, time, length and
    aMSE; the peers' times and costs; the oracle's optimum."""
    from airis.inspection.peer import GridGraph, mcp, pyastar2d, weights

    o = job.options
    hall = load_hall(job.hall)
    costmap = build_costmap(hall.grid, hall.zones, o.costmap)
    planners = Planners(costmap, o)
    w = weights(costmap.costs, o.move_cost, o.lethal_threshold) if job.peers or job.oracle else None
    graph = GridGraph(w) if job.oracle and o.connectivity == 4 else None
    rows = []
    for k, t in enumerate(hall.tuples):
        ref = reference_path(hall.axes, t.start, t.goal, traffic=o.traffic,
                             guard_rail=o.costmap.guard_rail,
                             resolution=hall.grid.resolution)  # fmt: skip
        row: dict[str, Any] = {"hall": hall.name, "index": k, "group": t.group,
                               "start": list(t.start), "goal": list(t.goal),
                               "reference_length_m": _round(float(np.linalg.norm(
                                   np.diff(ref, axis=0), axis=1).sum()), 3),
                               "planners": {}}  # fmt: skip
        s = planners.cell(t.start, "start")
        g = planners.cell(t.goal, "goal")
        for name in o.planners:
            r = planners.run(name, t.start, t.goal)
            row["planners"][name] = {
                "cost": _round(r.search.cost, 6), "potential": _round(r.search.potential, 6),
                "expanded_cells": int(r.search.expanded), "time_ms": _round(r.time_ms, 3),
                "length_m": _round(r.length_m, 3), "amse_m2": _round(amse(r.path_xy, ref), 5),
                "path": r.path_xy,
            }  # fmt: skip
        if job.peers and o.connectivity == 4:
            a = pyastar2d(w, s, g)
            m = mcp(w, s, g)
            row["peers"] = {
                "pyastar2d": {"cost": _round(a.cost, 6), "time_ms": _round(a.time_ms, 3)},
                "mcp": {"cost": _round(m.cost, 6), "time_ms": _round(m.time_ms, 3)},
            }
        if graph is not None:
            best = [v["cost"] for n, v in row["planners"].items() if n in ("dijkstra", "astar")]
            limit = (max(best) * (1 + 1e-6) + 1.0) if best else np.inf
            row["oracle_cost"] = _round(graph.cost(s, g, limit=limit), 6)
        rows.append(row)
    return rows


def _mean(values: Sequence[float]) -> float:
    return float(np.mean(values)) if len(values) else float("nan")


def table_1(rows: list[dict[str, Any]], planners: Sequence[str]) -> dict[str, dict[str, float]]:
    """Table 1: per planner, the averages over all tuples."""
    out = {}
    for name in planners:
        v = [r["planners"][name] for r in rows if name in r["planners"]]
        out[name] = {key: _round(_mean([x[key] for x in v]), 4)
                     for key in ("amse_m2", "time_ms", "expanded_cells", "length_m")}  # fmt: skip
    return out


def table_2(rows: list[dict[str, Any]], planners: Sequence[str]) -> dict[str, dict[str, float]]:
    """Table 2: per planner and group, expanded cells per metre of path (tuple mean)."""
    out = {}
    for name in planners:
        out[name] = {}
        for grp in GROUPS:
            v = [r["planners"][name] for r in rows if r["group"] == grp and name in r["planners"]]
            out[name][grp] = _round(
                _mean([x["expanded_cells"] / max(x["length_m"], 1e-9) for x in v]), 1
            )
    return out


def peers_summary(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Median query times of ours and the peers, the time ratios and cost agreement."""
    with_peers = [r for r in rows if "peers" in r]
    if not with_peers:
        return {}
    med = {n: float(np.median([r["planners"][n]["time_ms"] for r in rows if n in r["planners"]]))
           for n in rows[0]["planners"]}  # fmt: skip
    pa = float(np.median([r["peers"]["pyastar2d"]["time_ms"] for r in with_peers]))
    mc = float(np.median([r["peers"]["mcp"]["time_ms"] for r in with_peers]))
    out: dict[str, Any] = {
        "median_time_ms": {k: _round(v, 3) for k, v in med.items()},
        "pyastar2d_median_ms": _round(pa, 3),
        "mcp_median_ms": _round(mc, 3),
    }
    if "astar" in med:
        out["astar_over_pyastar2d"] = _round(med["astar"] / pa, 3)
    if "dijkstra" in med:
        out["dijkstra_over_mcp"] = _round(med["dijkstra"] / mc, 3)
    return out


def oracle_summary(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """The largest relative difference of Dijkstra's and A*'s costs from the csgraph
    optimum, and of the peers' costs."""
    out: dict[str, Any] = {}
    checked = [r for r in rows if "oracle_cost" in r]
    if not checked:
        return out
    for name in ("dijkstra", "astar"):
        errs = [abs(r["planners"][name]["cost"] - r["oracle_cost"]) / r["oracle_cost"]
                for r in checked if name in r["planners"]]  # fmt: skip
        if errs:
            out[f"{name}_max_rel_error"] = float(max(errs))
    for peer in ("pyastar2d", "mcp"):
        errs = [abs(r["peers"][peer]["cost"] - r["oracle_cost"]) / r["oracle_cost"]
                for r in checked if "peers" in r]  # fmt: skip
        if errs:
            out[f"{peer}_max_rel_error"] = float(max(errs))
    out["tuples"] = len(checked)
    return out

"""Results of ``airis inspection``: zone-costmap planning (:class:`PlanResult`), Tables 1-2
(:class:`TableResult`) and the inspection mission (:class:`Result`), each with
``to_json()`` (exactly what ``--json`` prints) and ``write(run_dir)``."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from airis.core.occupancy_grid import write_costmap
from airis.core.system import write_run_dir
from airis.inspection.layers import Costmap

__all__ = ["PlanResult", "Result", "TableResult", "strip_paths"]


def _path_json(xy: np.ndarray) -> list[list[float]]:
    return [[round(float(x), 4), round(float(y), 4)] for x, y in np.asarray(xy)]


def strip_paths(row: dict[str, Any], keep: bool = True) -> dict[str, Any]:
    """A tuple row with each planner's path as [x, y] lists (``keep``) or without paths."""
    out = dict(row)
    out["planners"] = {}
    for name, v in row["planners"].items():
        v = dict(v)
        if keep:
            v["path"] = _path_json(v["path"])
        else:
            v.pop("path", None)
        out["planners"][name] = v
    return out


@dataclass
class PlanResult:
    """``airis inspection plan``: one query or a hall's ten tuples through the planners.

    Attributes:
        options: the :class:`~airis.inspection.options.PlanOptions` used.
        costmap: the master costmap.
        hall: the hall's name (``None`` for a user map).
        rows: one entry per query: ``start``, ``goal``, ``planners`` {name: ``path``
            (N, 2) [m], ``cost``, ``potential``, ``expanded_cells``, ``time_ms``,
            ``length_m``, and ``amse_m2`` with a hall's tuples}.
        plots: the figures drawn.
    """

    options: Any
    costmap: Costmap
    hall: str | None
    rows: list[dict[str, Any]]
    potentials: dict[str, np.ndarray] = field(default_factory=dict)
    plots: list[Path] = field(default_factory=list)

    def with_plots(self, path: str | Path) -> PlanResult:
        """Fig. 6/12-style figures (paths over the costmap, the potentials) into the folder
        ``path``, or only the paths figure when ``path`` ends in ``.png``."""
        from airis.inspection.plot import draw_plan

        return replace(self, plots=draw_plan(self, Path(path)))

    def summary(self) -> dict[str, dict[str, float]]:
        """Per planner the mean over the rows of cost, expanded cells, time, length (and
        aMSE with tuples)."""
        out: dict[str, dict[str, float]] = {}
        for name in self.options.planners:
            vals = [r["planners"][name] for r in self.rows if name in r["planners"]]
            keys = ["cost", "expanded_cells", "time_ms", "length_m"]
            if vals and "amse_m2" in vals[0]:
                keys.append("amse_m2")
            out[name] = {k: round(float(np.mean([v[k] for v in vals])), 5) for k in keys}
        return out

    def to_json(self) -> dict[str, Any]:
        g = self.costmap.grid
        o = self.options
        d: dict[str, Any] = {
            "hall": self.hall,
            "resolution": g.resolution,
            "origin": list(g.origin),
            "size": [g.width, g.height],
            "move_cost": o.move_cost,
            "connectivity": o.connectivity,
            "lethal_threshold": o.lethal_threshold,
            "traffic": o.traffic,
            "guard_rail": o.costmap.guard_rail,
        }
        if o.tuples:
            d["tuples"] = [strip_paths(r) for r in self.rows]
            d["planners"] = self.summary()
            d["amse_m2"] = {n: v["amse_m2"] for n, v in d["planners"].items()}
        else:
            d["start"] = self.rows[0]["start"]
            d["goal"] = self.rows[0]["goal"]
            d["planners"] = strip_paths(self.rows[0])["planners"]
        return d

    def write_costmap(self, yaml_path: str | Path) -> Path:
        """The master costmap as a P5 PGM (byte = cost) and its map_server YAML."""
        g = self.costmap.grid
        return write_costmap(yaml_path, self.costmap.costs, g.resolution, g.origin)

    def write(self, run_dir: str | Path) -> list[Path]:
        def artifacts(stage: Path) -> list[Path]:
            return [self.write_costmap(stage / "costmap.yaml")]

        return write_run_dir(run_dir, config=self.options, result=self.to_json(),
                             artifacts=artifacts)  # fmt: skip


@dataclass
class TableResult:
    """``airis inspection table``: Tables 1-2 over the halls' tuples, the peers and the
    oracle check.

    Attributes:
        options: the :class:`~airis.inspection.options.TableOptions` used.
        rows: one entry per tuple (see :func:`~airis.inspection.evaluation.evaluate_hall`).
        table1, table2, peers, oracle: the aggregates.
    """

    options: Any
    rows: list[dict[str, Any]]
    table1: dict[str, dict[str, float]]
    table2: dict[str, dict[str, float]]
    peers: dict[str, Any]
    oracle: dict[str, Any]
    plots: list[Path] = field(default_factory=list)

    def length_increase(self) -> dict[str, float]:
        """Mean zone path length over the default planner's, minus one, per zone planner."""
        out = {}
        for z, base in (("astar_zone", "astar"), ("dijkstra_zone", "dijkstra")):
            if z in self.table1 and base in self.table1:
                out[z] = round(self.table1[z]["length_m"] / self.table1[base]["length_m"] - 1, 4)
        return out

    def to_json(self) -> dict[str, Any]:
        from airis.inspection.paper import TABLE_1, TABLE_2

        return {
            "halls": list(self.options.halls),
            "tuples": len(self.rows),
            "table1": self.table1,
            "table2": self.table2,
            "paper": {"table1": TABLE_1, "table2": TABLE_2},
            "length_increase": self.length_increase(),
            "peers": self.peers,
            "oracle": self.oracle,
            "rows": [strip_paths(r, keep=False) for r in self.rows],
        }

    def write(self, run_dir: str | Path) -> list[Path]:
        return write_run_dir(run_dir, config=self.options, result=self.to_json())


@dataclass
class Result:
    """``airis inspection mission``: the blade-tip inspection (Sec. 3.2) end to end.

    Attributes:
        options: the mission :class:`~airis.inspection.options.Options` used.
        analysis: the UR5 workspace analysis (box, D_MW, max_reach).
        segmentation: Algorithm 3's subsegments and platform poses.
        stops: one entry per stop: segment, side, pose, waypoints, tour lengths, its
            program and waypoints.
        legs: the platform's drives (to, length, time, expanded cells).
        program: the whole robot program, in execution order.
        accuracy: per-waypoint standoff/normal errors on the true mesh.
        fk_position_m, fk_angle_rad: per-row Pinocchio FK errors of the program.
        mission_time_s: simulated mission time [s].
        records: the state machine's log records.
        workshop: the zone map the platform drove on.
        outcome: the main machine's outcome.
    """

    options: Any
    analysis: Any
    segmentation: Any
    stops: list[dict[str, Any]]
    legs: list[dict[str, Any]]
    program: Any
    accuracy: Any
    fk_position_m: np.ndarray
    fk_angle_rad: np.ndarray
    mission_time_s: float
    records: list[dict[str, Any]]
    workshop: Any
    outcome: str
    mesh: Any = None
    plots: list[Path] = field(default_factory=list)

    def with_plots(self, path: str | Path) -> Result:
        """Fig. 15a/b (segmentation and stops) and Fig. 19-20 (waypoints) into the folder
        ``path``, or only the segmentation when ``path`` ends in ``.png``."""
        from airis.inspection.plot import draw_mission

        return replace(self, plots=draw_mission(self, Path(path)))

    def to_json(self) -> dict[str, Any]:
        from airis.core.tours import tour_length  # noqa: F401  (documents the metric)

        a = self.analysis
        seg = self.segmentation
        tours: dict[str, float] = {}
        for s in self.stops:
            for k, v in s["tour_length_m"].items():
                tours[k] = round(tours.get(k, 0.0) + v, 4)
        o = self.options
        box = seg.box
        return {
            "mesh": o.mesh,
            "outcome": self.outcome,
            "segments": len(seg.subsegments),
            "waypoints": len(self.program),
            "coverage": round(float(seg.coverage), 4),
            "mount_xyz": list(o.mount_xyz),
            "tool_offset_m": o.tool_offset_m,
            "standoff_m": o.standoff,
            "spacing_m": o.spacing,
            "tour": o.tour,
            "tour_length_m": tours,
            "max_standoff_error_m": round(float(np.max(self.accuracy.standoff_m, initial=0.0)), 6),
            "max_normal_error_deg": round(float(np.max(self.accuracy.normal_deg, initial=0.0)), 4),
            "max_fk_position_error_m": float(np.max(self.fk_position_m, initial=0.0)),
            "max_fk_angle_error_deg": float(np.degrees(np.max(self.fk_angle_rad, initial=0.0))),
            "mission_time_s": round(self.mission_time_s, 3),
            "workspace_box_m": [round(float(v), 4) for v in box.size],
            "workspace_analysis": {
                "box_m": [round(float(v), 4) for v in a.box.size],
                "box_centre_m": [round(float(v), 4) for v in a.box.centre],
                "d_mw_m": round(float(a.d_mw), 4),
                "max_reach_m": round(float(a.max_reach), 4),
                "threshold": a.threshold,
            },
            "stops": [
                {k: v for k, v in s.items() if k not in ("program", "waypoint_set", "order")}
                for s in self.stops
            ],
            "legs": self.legs,
            "states": [
                {"path": r["path"], "outcome": r.get("outcome")}
                for r in self.records
                if r.get("event") == "exit"
            ],
        }

    def write_program(self, path: str | Path) -> Path:
        from airis.inspection.program import write_program

        return write_program(path, self.program)

    def write_log(self, path: str | Path) -> Path:
        """The state machine's JSON-lines log."""
        import json

        from airis.core.results import atomic_write, to_jsonable

        path = Path(path)
        with atomic_write(path) as f:
            for r in self.records:
                f.write(json.dumps(to_jsonable(r)) + "\n")
        return path

    def write(self, run_dir: str | Path) -> list[Path]:
        def artifacts(stage: Path) -> list[Path]:
            return [
                self.write_program(stage / "program.csv"),
                self.write_log(stage / "mission.jsonl"),
            ]

        return write_run_dir(run_dir, config=self.options, result=self.to_json(),
                             artifacts=artifacts)  # fmt: skip

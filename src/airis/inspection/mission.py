"""The inspection mission of paper 02 (Engemann et al., Sec. 2.3-2.4, 3.2, Fig. 10): the
nested state machine that drives the platform between the subsegments' stops (A*_zone on
the workshop's zone map) and, at each stop, scans the workpiece, reconstructs the surface,
generates the surface-orthogonal waypoints, orders them (Algorithm 2) and solves the UR5's
IK (the manipulation executor).

Fig. 10's machines (the ROS nodes are functions here):

* ``main``: ``workspace`` (the UR5 workspace analysis and the box Y, Eq. 6) →
  ``segmentation`` (Algorithm 3 and the platform poses) → ``next_stop`` → ``navigation``
  → ``manipulation`` → ``next_stop`` … → ``return`` (navigation to the dock);
* ``navigation``: ``plan`` (A*_zone to the stop; retried on failure) → ``execute`` (the
  platform drives the path at ``platform_speed`` and turns at ``turn_speed``);
* ``manipulation``: ``point_cloud`` (the RGB-D cloud of the scan area, cropped) →
  ``waypoint_generator`` (down-sampling, B-spline surface, waypoints, tour) →
  ``executor`` (IK per waypoint, closest branch; the arm moves at ``tool_speed`` and
  dwells ``dwell`` per waypoint).

The mission's time is simulated (the durations above), not wall time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from airis.core.tours import ChristofidesSolver, LKHSolver, tour_length
from airis.errors import AirisError, InfeasibleError
from airis.inspection.state_machine import CallbackState, StateMachine, Step

#: the tour solvers of ``--tour`` (Algorithm 2, then 2-opt/Or-opt; LKH-3 via elkai)
TOUR_SOLVERS = {
    "christofides": lambda: ChristofidesSolver(improve=False),
    "christofides+2opt": lambda: ChristofidesSolver(improve=True),
    "lkh": lambda: LKHSolver(),
}


@dataclass
class MissionContext:
    """What the states share besides the userdata: the inputs and the models.

    Attributes:
        options: the mission :class:`~airis.inspection.options.Options`.
        mesh: the workpiece (mesh frame).
        cloud: the user's cloud (N, 3) instead of the simulated camera, or ``None``.
        arm: the UR5 on the platform.
        workshop: the zone map the platform drives on.
        planners: A*_zone on the workshop's costmap.
        rng: the camera noise's generator.
    """

    options: Any
    mesh: Any
    cloud: np.ndarray | None
    arm: Any
    workshop: Any
    planners: Any
    rng: np.random.Generator
    caster: Any = None
    stage_times: dict[str, float] = field(default_factory=dict)


def _tour(points: np.ndarray, name: str, seed: int) -> tuple[np.ndarray, float]:
    """A closed tour (Hamiltonian cycle, Sec. 2.3.3) of ``points`` by solver ``name``."""
    if len(points) < 3:
        order = np.arange(len(points))
        return order, tour_length(points[order], closed=True) if len(points) > 1 else 0.0
    t = TOUR_SOLVERS[name]()(points, seed=seed, closed=True)
    return np.asarray(t.order), float(t.length)


def build_machine(ctx: MissionContext) -> StateMachine:
    """Fig. 10's main machine with its nested navigation and manipulation machines."""
    from airis.inspection.camera import Camera, crop, scan_cloud
    from airis.inspection.program import ProgramSegment, build_program
    from airis.inspection.segmentation import segment_workpiece
    from airis.inspection.surface import fit_surface
    from airis.inspection.waypoints import grid_waypoints
    from airis.inspection.workspace import analyse_workspace, box_from_size

    o = ctx.options

    def workspace(ud):
        ud["analysis"] = analyse_workspace(tool_offset_m=ctx.arm.tool_offset_m, d_rpf=o.d_rpf,
                                           d_pfw=o.d_pfw)  # fmt: skip
        ud["box"] = box_from_size(o.workspace, x_min=o.d_rpf + o.d_pfw)
        return "succeeded"

    def segmentation(ud):
        seg = segment_workpiece(ctx.mesh, ud["box"], spacing=o.spacing, standoff=o.standoff,
                                max_reach=ud["analysis"].max_reach, arm=ctx.arm, d_rpf=o.d_rpf,
                                d_pfw=o.d_pfw, caster=ctx.caster)  # fmt: skip
        if not seg.subsegments:
            raise InfeasibleError("no subsegment of the workpiece is reachable from its sides "
                                  f"(max_reach {seg.max_reach:.3f} m)", reason="reach")  # fmt: skip
        ud["segmentation"] = seg
        ud["queue"] = list(seg.subsegments)
        ud["stops"] = []
        return "succeeded"

    def next_stop(ud):
        if not ud["queue"]:
            ud["goal"] = (*ctx.workshop.dock, 0.0)
            return "done"
        sub = ud["queue"].pop(0)
        ud["sub"] = sub
        ud["goal"] = tuple(sub.pose)
        return "go"

    def plan(ud):
        start = ud["pose"]
        goal = ud["goal"]
        try:
            run = ctx.planners.run("astar_zone", start[:2], goal[:2])
        except AirisError as exc:
            ud["error"] = str(exc)
            return "aborted"
        ud["path"] = run
        return "planned"

    def execute(ud):
        run = ud["path"]
        goal = ud["goal"]
        turn = abs(math.remainder(goal[2] - ud["pose"][2], 2 * math.pi))
        t = run.length_m / o.platform_speed + turn / o.turn_speed
        ud["time_s"] += t
        ud["drive_m"] += run.length_m
        ud["legs"].append({"to": [round(float(v), 4) for v in goal],
                           "length_m": round(run.length_m, 3), "time_s": round(t, 3),
                           "expanded_cells": int(run.search.expanded)})  # fmt: skip
        ud["pose"] = goal
        return "arrived"

    def point_cloud(ud):
        sub = ud["sub"]
        if ctx.cloud is not None:
            pts = crop(ctx.cloud, sub.scan_lower, sub.scan_upper, margin=0.1, z_min=0.05)
        else:
            pts = scan_cloud(ctx.mesh, sub.scan_lower, sub.scan_upper,
                             camera=Camera(noise=o.noise), rng=ctx.rng,
                             caster=ctx.caster).points  # fmt: skip
        if len(pts) < 16:
            ud["error"] = f"subsegment {sub.index}: {len(pts)} cloud points in its scan area"
            return "aborted"
        ud["cloud"] = pts
        ud["time_s"] += o.capture_time
        return "succeeded"

    def waypoint_generator(ud):
        sub = ud["sub"]
        seg = ud["segmentation"]
        fit = fit_surface(ud["cloud"])
        wp = grid_waypoints(fit, seg.grid_xy[sub.points], o.standoff)
        lengths = {}
        order = None
        for name in TOUR_SOLVERS:
            ordr, length = _tour(wp.positions, name, o.seed)
            lengths[name] = length
            if name == o.tour:
                order = ordr
        ud["waypoints"] = wp
        ud["order"] = order
        ud["tour_lengths"] = lengths
        return "succeeded"

    def executor(ud):
        sub = ud["sub"]
        wp = ud["waypoints"]
        order = ud["order"]
        seg_prog = ProgramSegment(sub.index, tuple(sub.pose), wp.positions[order],
                                  wp.quaternions[order])  # fmt: skip
        prog = build_program([seg_prog], ctx.arm)
        path = float(np.linalg.norm(np.diff(wp.positions[order], axis=0), axis=1).sum())
        ud["time_s"] += path / o.tool_speed + o.dwell * len(order)
        ud["stops"].append({"segment": int(sub.index), "side": sub.side,
                            "pose": [round(float(v), 4) for v in sub.pose],
                            "waypoints": len(order), "cloud_points": len(ud["cloud"]),
                            "tour_length_m": {k: round(v, 4)
                                              for k, v in ud["tour_lengths"].items()},
                            "program": prog, "waypoint_set": wp, "order": order})  # fmt: skip
        return "succeeded"

    def cb(outcomes, fn):
        return CallbackState(outcomes, fn)

    navigation = StateMachine(
        outcomes=("arrived", "aborted"),
        states={
            "plan": Step(cb(("planned", "aborted"), plan),
                         {"planned": "execute", "aborted": "aborted"}, retries=1),
            "execute": Step(cb(("arrived",), execute), {"arrived": "arrived"}),
        },
        name="navigation",
    )  # fmt: skip
    manipulation = StateMachine(
        outcomes=("scanned", "aborted"),
        states={
            "point_cloud": Step(cb(("succeeded", "aborted"), point_cloud),
                                {"succeeded": "waypoint_generator", "aborted": "aborted"},
                                retries=1),
            "waypoint_generator": Step(cb(("succeeded",), waypoint_generator),
                                       {"succeeded": "executor"}),
            "executor": Step(cb(("succeeded",), executor), {"succeeded": "scanned"}),
        },
        name="manipulation",
    )  # fmt: skip
    back = StateMachine(
        outcomes=("arrived", "aborted"),
        states={
            "plan": Step(cb(("planned", "aborted"), plan),
                         {"planned": "execute", "aborted": "aborted"}, retries=1),
            "execute": Step(cb(("arrived",), execute), {"arrived": "arrived"}),
        },
        name="return",
    )  # fmt: skip
    return StateMachine(
        outcomes=("succeeded", "aborted"),
        states={
            "workspace": Step(cb(("succeeded",), workspace), {"succeeded": "segmentation"}),
            "segmentation": Step(cb(("succeeded",), segmentation), {"succeeded": "next_stop"}),
            "next_stop": Step(cb(("go", "done"), next_stop),
                              {"go": "navigation", "done": "return"}),
            "navigation": Step(navigation, {"arrived": "manipulation", "aborted": "aborted"}),
            "manipulation": Step(manipulation, {"scanned": "next_stop", "aborted": "aborted"}),
            "return": Step(back, {"arrived": "succeeded", "aborted": "aborted"}),
        },
        initial="workspace",
        name="main",
    )  # fmt: skip

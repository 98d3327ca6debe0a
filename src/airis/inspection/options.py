"""The options of paper 02's wind-blade inspection (Engemann et al.): the zone costmap and
planners of Sec. 2.1-2.2 (:class:`CostmapOptions`, :class:`PlanOptions`) and the mission of
Sec. 2.3-2.4 (:class:`Options`).

Every field is checked at construction (:mod:`airis.core.checks`): a bad value raises
:class:`~airis.errors.InputError` with ``param=`` the field, before any work. ERRATA 02:
the paper gives no Ω_mv (we take ROS global_planner's neutral cost, 50), no grid resolution
(0.05 m), no Christofides edge cost (Euclidean) and no waypoint x axis (the grid row
direction in the tangent plane); each is a named field.

Example:
    >>> PlanOptions(planners="astar,dijkstra").planners
    ('astar', 'dijkstra')
    >>> PlanOptions(traffic="middle")
    Traceback (most recent call last):
    ...
    airis.errors.InputError: traffic: must be one of right, left, got 'middle'
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from airis.core.checks import require_choice, require_finite, require_int, require_seed
from airis.errors import InputError

#: the four planners of Table 1, in its order
PLANNERS: tuple[str, ...] = ("astar", "dijkstra", "astar_zone", "dijkstra_zone")
TRAFFIC: tuple[str, ...] = ("right", "left")
#: ``map``: Algorithm 1 with the handedness of ``traffic`` in the y-up map frame;
#: ``printed``: the paper's index pattern literally (left-hand in the map frame, ERRATA 02)
ALGORITHM1: tuple[str, ...] = ("map", "printed")
ZONE_HEURISTICS: tuple[str, ...] = ("lane", "move")
TOURS: tuple[str, ...] = ("christofides", "christofides+2opt", "lkh")
#: the shipped halls (``src/airis/data/inspection``)
HALLS: tuple[str, ...] = tuple(f"hall{i:02d}" for i in range(1, 11))


def _put(obj: Any, name: str, value: Any) -> None:
    object.__setattr__(obj, name, value)


def _flag(obj: Any, name: str) -> None:
    if not isinstance(getattr(obj, name), bool):
        raise InputError("must be true or false", param=name)


def parse_planners(value: str | tuple[str, ...]) -> tuple[str, ...]:
    """``"all"`` or ``"astar,dijkstra_zone"`` → the planners, in Table 1's order."""
    items = value.split(",") if isinstance(value, str) else list(value)
    names = [str(i).strip().lower() for i in items if str(i).strip()]
    if names == ["all"]:
        return PLANNERS
    for n in names:
        if n not in PLANNERS:
            raise InputError(f"unknown planner {n!r} (choose from {', '.join(PLANNERS)}, all)",
                             param="planner")  # fmt: skip
    if not names:
        raise InputError(f"no planner given (choose from {', '.join(PLANNERS)}, all)",
                         param="planner")  # fmt: skip
    return tuple(p for p in PLANNERS if p in names)


@dataclass(frozen=True)
class CostmapOptions:
    """The layered costmap of Sec. 2.1 (the zone costs are the paper's, fixed in
    :mod:`airis.inspection.layers`).

    Attributes:
        guard_rail: width of the guard-rail band inside the corridor union's border [m].
        inflation_radius: obstacle inflation radius [m] (Nav2's default 0.55).
        cost_scaling: Nav2's cost_scaling_factor of the inflation decay [1/m].
        inscribed_radius: the robot's inscribed radius [m]: inflated cells within it cost
            253.
        human_threshold: human cells are heatmap cells with confidence at least this.
        human_buffer: radius of the buffer zone (cost 200) around human cells [m].
        human_safety: radius of the human safety zone [m] (reported, larger than the
            buffer).
    """

    guard_rail: float = 0.5
    inflation_radius: float = 0.55
    cost_scaling: float = 10.0
    inscribed_radius: float = 0.0
    human_threshold: float = 0.5
    human_buffer: float = 0.5
    human_safety: float = 1.5

    def __post_init__(self) -> None:
        limits = {"guard_rail": 10.0, "inflation_radius": 20.0, "cost_scaling": 1e4,
                  "inscribed_radius": 10.0, "human_threshold": 1.0, "human_buffer": 20.0,
                  "human_safety": 50.0}  # fmt: skip
        for name, hi in limits.items():
            _put(self, name, require_finite(name, getattr(self, name), lo=0.0, hi=hi))


@dataclass(frozen=True)
class PlanOptions:
    """``airis inspection plan``: a map (a shipped hall or the user's map + zones) and the
    planners of Sec. 2.2.

    Attributes:
        hall: a shipped hall (``hall01`` .. ``hall10``) or a hall YAML; ignored with
            ``map``.
        map: a ROS map_server YAML (its PGM next to it); needs ``zones``.
        zones: the zones YAML (corridor / restricted / station / prohibition polygons).
        start: (x, y) in the map frame [m]; ``None`` with ``tuples``.
        goal: (x, y) [m].
        tuples: run the hall's ten start-goal tuples (``True``) instead of one query.
        planners: which of A*, Dijkstra, A*_zone, Dijkstra_zone.
        traffic: ``right`` (the paper's) or ``left`` hand driving.
        algorithm1: ``map`` (handedness of ``traffic`` in the map frame) or ``printed``
            (the paper's printed indices; left-hand in the map frame, ERRATA 02).
        move_cost: Ω_mv of Eq. 3 (ROS global_planner's neutral cost).
        connectivity: 4 (the paper's grid) or 8 neighbours.
        heuristic_weight: the A* heuristic is this times the planner's cheapest step
            times the Manhattan (octile) cell distance: the cheapest step is Ω_mv for A*
            (ROS global_planner's heuristic) and min(Ω_mv, lane cost) for A*_zone, so 1
            is admissible for both; larger is greedier.
        zone_heuristic: the cheapest step of A*_zone's heuristic: ``lane``
            (min(Ω_mv, lane cost): admissible for the zone potential) or ``move`` (Ω_mv,
            the same heuristic as A*, as ROS global_planner would run it: greedier).
        lane_cost: Eq. 4's step along a right-hand driving cell, M_Corridor / 4; ``None``
            reads M_Corridor as the cost of a step into a corridor cell, M + Ω_mv (ROS
            global_planner charges a cell its cost plus the neutral cost), giving 15;
            the costmap value alone (10 / 4 = 2.5) makes the lanes almost free and
            Dijkstra_zone follows them around every block (ERRATA 02: Ω_mv not given).
        lethal_threshold: no planner enters a cell of at least this cost (250: prohibition
            zones closed).
        allow_unknown: unknown cells (255) may be crossed.
        costmap: the layered costmap's options.
    """

    hall: str = "hall01"
    map: str | None = None
    zones: str | None = None
    start: tuple[float, float] | None = None
    goal: tuple[float, float] | None = None
    tuples: bool = False
    planners: tuple[str, ...] | str = PLANNERS
    traffic: str = "right"
    algorithm1: str = "map"
    move_cost: float = 50.0
    connectivity: int = 4
    heuristic_weight: float = 1.0
    zone_heuristic: str = "lane"
    lane_cost: float | None = None
    lethal_threshold: int = 250
    allow_unknown: bool = False
    costmap: CostmapOptions = CostmapOptions()

    def __post_init__(self) -> None:
        if self.map is not None and self.zones is None:
            raise InputError("--map needs --zones (the zone polygons)", param="zones")
        if self.zones is not None and self.map is None:
            raise InputError("--zones needs --map (the occupancy grid)", param="map")
        if not isinstance(self.hall, str) or not self.hall.strip():
            raise InputError(f"no hall given ({HALLS[0]}..{HALLS[-1]} or a hall YAML)",
                             param="hall")  # fmt: skip
        _flag(self, "tuples")
        _flag(self, "allow_unknown")
        for name in ("start", "goal"):
            v = getattr(self, name)
            if v is not None:
                if len(v) != 2:
                    raise InputError(f"must be two numbers x,y, got {len(v)}", param=name)
                _put(self, name, tuple(require_finite(name, float(c)) for c in v))
        if (self.start is None) != (self.goal is None):
            raise InputError("give both --start and --goal", param="goal")
        if self.tuples and self.start is not None:
            raise InputError("--tuples all and --start/--goal exclude each other", param="tuples")
        if self.tuples and self.map is not None:
            raise InputError("--tuples needs a hall (its tuples), not --map", param="tuples")
        if self.map is not None and self.start is None:
            raise InputError("a user map needs --start and --goal", param="start")
        _put(self, "planners", parse_planners(self.planners))
        _put(self, "traffic", require_choice("traffic", self.traffic, TRAFFIC))
        _put(self, "algorithm1", require_choice("algorithm1", self.algorithm1, ALGORITHM1))
        _put(self, "move_cost", require_finite("move_cost", self.move_cost, lo=0.0, hi=1e6))
        c = require_int("connectivity", self.connectivity)
        if c not in (4, 8):
            raise InputError(f"must be 4 or 8, got {c}", param="connectivity")
        _put(self, "connectivity", c)
        weight = require_finite("heuristic_weight", self.heuristic_weight, lo=0.0, hi=100.0)
        _put(self, "heuristic_weight", weight)
        _put(self, "zone_heuristic",
             require_choice("zone_heuristic", self.zone_heuristic, ZONE_HEURISTICS))  # fmt: skip
        if self.lane_cost is not None:
            _put(self, "lane_cost", require_finite("lane_cost", self.lane_cost, lo=0.0,
                                                   hi=1e6))  # fmt: skip
        _put(self, "lethal_threshold",
             require_int("lethal_threshold", self.lethal_threshold, lo=1, hi=256))  # fmt: skip
        if not isinstance(self.costmap, CostmapOptions):
            raise InputError("must be CostmapOptions", param="costmap")


@dataclass(frozen=True)
class TableOptions:
    """``airis inspection table``: Tables 1-2 over the halls' start-goal tuples.

    Attributes:
        halls: the shipped halls (or hall YAMLs) to run.
        plan: the planner options (``planners``: all four for Table 1).
        peers: also time pyastar2d and scikit-image MCP on the default weights.
        oracle: also check Dijkstra's and A*'s costs against the csgraph optimum.
    """

    halls: tuple[str, ...] | str = HALLS
    plan: PlanOptions = PlanOptions(tuples=True)
    peers: bool = True
    oracle: bool = True

    def __post_init__(self) -> None:
        halls = self.halls.split(",") if isinstance(self.halls, str) else list(self.halls)
        halls = [h.strip() for h in halls if h.strip()]
        if not halls:
            raise InputError(f"no hall given ({HALLS[0]}..{HALLS[-1]})", param="halls")
        _put(self, "halls", tuple(halls))
        if not isinstance(self.plan, PlanOptions):
            raise InputError("must be PlanOptions", param="plan")
        _flag(self, "peers")
        _flag(self, "oracle")


@dataclass(frozen=True)
class Options:
    """``airis inspection mission``: the blade-tip inspection of Sec. 3.2 end to end.

    Attributes:
        mesh: ``blade_tip`` (shipped) or the user's STL/OBJ/PLY (mesh frame: floor z = 0,
            the platform approaches along x).
        cloud: the user's PCD/PLY cloud of the workpiece instead of the simulated RGB-D
            clouds (mesh frame).
        standoff: sensor-to-surface distance along the normal [m].
        spacing: waypoint grid spacing [m].
        workspace: (x, y, z) size of the workspace box used to segment [m] (the
            paper's 0.45 × 0.7 × 0.1).
        noise: σ of the simulated RGB-D range noise [m].
        tour: the waypoint order: ``christofides`` (Algorithm 2), ``christofides+2opt``
            (then 2-opt/Or-opt) or ``lkh`` (LKH-3, elkai).
        seed: every random draw (camera noise) comes from it.
        d_rpf: Eq. 6's distance from the robot base to the platform front [m].
        d_pfw: Eq. 6's safety distance from the platform front to the workpiece [m].
        mount_xyz: the UR5's base in the platform frame (no rotation) [m].
        tool_offset_m: the sensor along tool0's z axis (no rotation) [m].
        platform_speed: the platform's driving speed [m/s].
        turn_speed: the platform's turning rate [rad/s].
        capture_time: time to capture one stop's RGB-D cloud [s].
        tool_speed: the sensor's speed between waypoints [m/s].
        dwell: the radar's measuring time at each waypoint [s].
        plan: the navigation planner options (A*_zone on the workshop map,
            :mod:`airis.inspection.workshop`).
    """

    mesh: str = "blade_tip"
    cloud: str | None = None
    standoff: float = 0.1
    spacing: float = 0.05
    workspace: tuple[float, float, float] = (0.45, 0.7, 0.1)
    noise: float = 0.001
    tour: str = "christofides+2opt"
    seed: int = 0
    d_rpf: float = 0.3
    d_pfw: float = 0.15
    mount_xyz: tuple[float, float, float] = (0.0, 0.0, 0.76)
    tool_offset_m: float = 0.1
    platform_speed: float = 0.3
    turn_speed: float = 0.5
    capture_time: float = 2.0
    tool_speed: float = 0.1
    dwell: float = 0.5
    plan: PlanOptions = PlanOptions(planners=("astar_zone",))

    def __post_init__(self) -> None:
        if not isinstance(self.mesh, str) or not self.mesh.strip():
            raise InputError("no mesh given (blade_tip or an STL file)", param="mesh")
        _put(self, "standoff", require_finite("standoff", self.standoff, lo=0.0, lo_open=True,
                                              hi=2.0))  # fmt: skip
        _put(self, "spacing", require_finite("spacing", self.spacing, lo=0.005, hi=1.0))
        if len(self.workspace) != 3:
            raise InputError(f"must be three numbers x,y,z, got {len(self.workspace)}",
                             param="workspace")  # fmt: skip
        _put(self, "workspace", tuple(require_finite("workspace", float(v), lo=0.0,
                                                     lo_open=True, hi=5.0)
                                      for v in self.workspace))  # fmt: skip
        _put(self, "noise", require_finite("noise", self.noise, lo=0.0, hi=0.1))
        _put(self, "tour", require_choice("tour", self.tour, TOURS))
        _put(self, "seed", require_seed(self.seed))
        _put(self, "d_rpf", require_finite("d_rpf", self.d_rpf, lo=0.0, hi=5.0))
        _put(self, "d_pfw", require_finite("d_pfw", self.d_pfw, lo=0.0, hi=5.0))
        if len(self.mount_xyz) != 3:
            raise InputError(f"must be three numbers x,y,z, got {len(self.mount_xyz)}",
                             param="mount_xyz")  # fmt: skip
        _put(self, "mount_xyz", tuple(require_finite("mount_xyz", float(v), lo=-5.0, hi=5.0)
                                      for v in self.mount_xyz))  # fmt: skip
        _put(self, "tool_offset_m",
             require_finite("tool_offset_m", self.tool_offset_m, lo=0.0, hi=2.0))  # fmt: skip
        for name, hi in (("platform_speed", 10.0), ("turn_speed", 10.0), ("tool_speed", 10.0)):
            _put(self, name, require_finite(name, getattr(self, name), lo=0.0, lo_open=True,
                                            hi=hi))  # fmt: skip
        _put(self, "capture_time", require_finite("capture_time", self.capture_time, lo=0.0,
                                                  hi=3600.0))  # fmt: skip
        _put(self, "dwell", require_finite("dwell", self.dwell, lo=0.0, hi=3600.0))
        if not isinstance(self.plan, PlanOptions):
            raise InputError("must be PlanOptions", param="plan")

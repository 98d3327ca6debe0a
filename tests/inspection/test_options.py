"""Options of paper 02's system: every field checked at construction, errors naming it."""

from __future__ import annotations

import pytest

from airis.errors import InputError
from airis.inspection.options import (
    PLANNERS,
    CostmapOptions,
    Options,
    PlanOptions,
    TableOptions,
    parse_planners,
)


def test_planners_parse_in_table_order():
    assert parse_planners("all") == PLANNERS
    assert parse_planners("dijkstra_zone, astar") == ("astar", "dijkstra_zone")
    with pytest.raises(InputError, match="unknown planner 'rrt'"):
        parse_planners("rrt")
    with pytest.raises(InputError, match="no planner"):
        parse_planners(",")


@pytest.mark.parametrize(
    ("kwargs", "param"),
    [
        ({"traffic": "middle"}, "traffic"),
        ({"connectivity": 6}, "connectivity"),
        ({"move_cost": float("nan")}, "move_cost"),
        ({"lethal_threshold": 0}, "lethal_threshold"),
        ({"heuristic_weight": -1.0}, "heuristic_weight"),
        ({"lane_cost": float("inf")}, "lane_cost"),
        ({"zone_heuristic": "fast"}, "zone_heuristic"),
        ({"algorithm1": "mirror"}, "algorithm1"),
        ({"map": "m.yaml"}, "zones"),
        ({"zones": "z.yaml"}, "map"),
        ({"start": (1.0, 2.0)}, "goal"),
        ({"start": (1.0, 2.0), "goal": (3.0, 4.0), "tuples": True}, "tuples"),
        ({"map": "m.yaml", "zones": "z.yaml"}, "start"),
        ({"start": (1.0, float("nan")), "goal": (3.0, 4.0)}, "start"),
    ],
)
def test_plan_options_refuse(kwargs, param):
    with pytest.raises(InputError) as err:
        PlanOptions(**kwargs)
    assert err.value.param == param


@pytest.mark.parametrize(
    ("kwargs", "param"),
    [
        ({"standoff": 0.0}, "standoff"),
        ({"spacing": 0.001}, "spacing"),
        ({"workspace": (0.45, 0.7)}, "workspace"),
        ({"workspace": (0.45, -0.7, 0.1)}, "workspace"),
        ({"noise": -0.001}, "noise"),
        ({"tour": "greedy"}, "tour"),
        ({"seed": -1}, "seed"),
        ({"mount_xyz": (0.0, 0.0, float("inf"))}, "mount_xyz"),
        ({"platform_speed": 0.0}, "platform_speed"),
        ({"dwell": -1.0}, "dwell"),
        ({"mesh": " "}, "mesh"),
    ],
)
def test_mission_options_refuse(kwargs, param):
    with pytest.raises(InputError) as err:
        Options(**kwargs)
    assert err.value.param == param


def test_costmap_and_table_options():
    with pytest.raises(InputError) as err:
        CostmapOptions(human_threshold=1.5)
    assert err.value.param == "human_threshold"
    assert TableOptions(halls="hall01, hall02").halls == ("hall01", "hall02")
    with pytest.raises(InputError):
        TableOptions(halls="")

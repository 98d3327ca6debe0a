"""Algorithm 1's handedness pinned in the y-up map frame (ERRATA 02), on hand-built master
costmaps: an east-west and a north-south corridor with their guard-rail bands."""

from __future__ import annotations

import numpy as np
import pytest

from airis.core.grid_search import DIRS, grid_search
from airis.inspection.lane_rule import PRINTED, lane_tables, upstream_dirs
from airis.inspection.layers import GUARD_RAIL_COST, ZONE_COSTS

C, G, R = ZONE_COSTS["corridor"], GUARD_RAIL_COST, ZONE_COSTS["restricted"]


def east_west(h: int = 80, w: int = 300) -> np.ndarray:
    """Rows 20..59 corridor, rails rows 20..27 (south) and 52..59 (north)."""
    m = np.full((h, w), R, np.uint8)
    m[20:60, :] = C
    m[20:28, :] = G
    m[52:60, :] = G
    return m


def _lane_row(m, start, goal, traffic="right", algorithm1="map", weight=1.0):
    rule, step = lane_tables(m, traffic, algorithm1)
    r = grid_search(m, start, goal, move_cost=50.0, lane_rule=rule, lane_step=step,
                    heuristic_weight=weight)  # fmt: skip
    assert r.found
    ys = r.path[:, 1]
    xs = r.path[:, 0]
    middle = (xs > 40) & (xs < m.shape[1] - 40)
    return np.unique(ys[middle])


@pytest.mark.parametrize("weight", [0.0, 1.0])
def test_right_hand_east_takes_southern_lane_west_northern(weight):
    m = east_west()
    # south lane: the corridor row next to the south rail (row 28); north lane: row 51
    assert _lane_row(m, (5, 40), (295, 40), weight=weight).tolist() == [28]
    assert _lane_row(m, (295, 40), (5, 40), weight=weight).tolist() == [51]


@pytest.mark.parametrize("weight", [0.0, 1.0])
def test_left_traffic_mirrors(weight):
    m = east_west()
    assert _lane_row(m, (5, 40), (295, 40), "left", weight=weight).tolist() == [51]
    assert _lane_row(m, (295, 40), (5, 40), "left", weight=weight).tolist() == [28]


def test_printed_pattern_is_left_hand_in_the_map_frame():
    m = east_west()
    assert _lane_row(m, (5, 40), (295, 40), "right", "printed").tolist() == [51]
    assert upstream_dirs("right", "printed") == PRINTED
    assert upstream_dirs("left", "map") == PRINTED


def test_north_south_corridor_right_hand():
    m = east_west().T.copy()  # corridor columns 20..59, rails at columns 20..27 (west)
    rule, step = lane_tables(m, "right")
    r = grid_search(m, (40, 5), (40, 295), lane_rule=rule, lane_step=step)
    xs = r.path[(r.path[:, 1] > 40) & (r.path[:, 1] < 260), 0]
    assert np.unique(xs).tolist() == [51]  # northbound: rail on the right = east side
    r = grid_search(m, (40, 295), (40, 5), lane_rule=rule, lane_step=step)
    xs = r.path[(r.path[:, 1] > 40) & (r.path[:, 1] < 260), 0]
    assert np.unique(xs).tolist() == [28]


def test_tables_mark_only_corridor_cells_next_to_the_rail():
    m = east_west(40, 12)
    m[:] = R
    m[10:30, :] = C
    m[10:12, :] = G
    m[28:30, :] = G
    rule, step = lane_tables(m, "right")
    assert step == C / 4  # Eq. 4
    lane = rule[..., 0] >= 0
    assert np.flatnonzero(lane.any(axis=1)).tolist() == [12, 27]
    # south lane, eastbound: upstream is the west neighbour (dx = -1)
    assert DIRS[rule[12, 5, 0]] == (-1, 0)
    assert DIRS[rule[27, 5, 0]] == (1, 0)
    assert (rule[12, 5, 1:] == -1).all()


def test_lane_potential_follows_eq4_exactly():
    m = east_west(80, 60)
    rule, step = lane_tables(m, "right")
    r = grid_search(m, (5, 28), (50, 28), lane_rule=rule, lane_step=step, keep_potential=True)
    phi = r.potential_map
    # along the south lane eastwards each cell adds M_corridor / 4 to its west neighbour
    assert np.allclose(np.diff(phi[28, 5:51]), step)
    assert r.potential == pytest.approx(45 * step)
    assert r.cost == pytest.approx(45 * (C + 50.0))  # Eq. 3 along the same path

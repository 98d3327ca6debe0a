"""Tests of the three Q-learning mazes (paper 03, Fig. 12; our reconstructions)."""

import numpy as np
import pytest
from scipy.ndimage import distance_transform_edt

from airis.core.grid_search import grid_search
from airis.errors import InputError
from airis.service_robot.mazes import MAZE_NAMES, curriculum, maze


def test_sizes_and_order():
    sizes = [m.grid.size_xy for m in curriculum()]
    assert [m.name for m in curriculum()] == list(MAZE_NAMES) == ["maze1", "maze2", "maze3"]
    assert sizes == [(4.0, 4.0), (6.0, 6.0), (8.0, 8.0)]
    assert all(m.grid.resolution == 0.05 for m in curriculum())


@pytest.mark.parametrize("name", MAZE_NAMES)
def test_start_and_goal_free_and_connected(name):
    m = maze(name)
    g = m.grid
    s = tuple(int(v) for v in g.world_to_cell(m.start[:2]))
    t = tuple(int(v) for v in g.world_to_cell(m.goal))
    assert g.occupancy[s[1], s[0]] == 0 and g.occupancy[t[1], t[0]] == 0
    # the disc of the default learner (0.15 m) fits: route through cells whose centre is
    # more than 0.2 m from every occupied centre
    clear = distance_transform_edt(g.occupancy < 65) * g.resolution
    costs = np.where(clear > 0.2, 0, 254).astype(np.uint8)
    assert grid_search(costs, s, t).found
    # and the straight line is blocked in every maze (the robot has to go round)
    line = np.linspace(m.start[:2], m.goal, 400)
    cells = g.world_to_cell(line)
    assert (g.occupancy[cells[:, 1], cells[:, 0]] == 100).any()


def test_complexity_grows():
    """Each maze has one more inner wall than the previous one (more turns)."""
    walls = [int((m.grid.occupancy[1:-1] == 100).any(axis=1).sum()) for m in curriculum()]
    assert walls[0] < walls[1] < walls[2]


def test_deterministic():
    a, b = maze("maze3"), maze("maze3")
    assert (a.grid.occupancy == b.grid.occupancy).all()


def test_unknown_name():
    with pytest.raises(InputError, match="maze1, maze2, maze3"):
        maze("maze4")

"""Tests of airis.service_robot.people (walking people for the navigation of paper 03).

References: the exact distance from each person's centre to every occupied cell's square
(and to the map's border), brute-force distances for the walkable mask, seeded replays,
and the lidar's analytic ray–circle hit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from airis.core.lidar2d import LidarModel, cast
from airis.core.occupancy_grid import grid_from_rectangles
from airis.errors import InfeasibleError, InputError
from airis.service_robot.people import PeopleParams, WalkingPeople, walkable_mask

# two rooms joined by a 0.9 m door, with a table in the left one
RECTS = [
    (0.0, 0.0, 8.0, 0.1),
    (0.0, 4.9, 8.0, 5.0),
    (0.0, 0.0, 0.1, 5.0),
    (7.9, 0.0, 8.0, 5.0),
    (3.9, 0.0, 4.1, 2.0),
    (3.9, 2.9, 4.1, 5.0),
    (1.2, 1.5, 2.4, 2.3),
]


@pytest.fixture(scope="module")
def grid():
    return grid_from_rectangles((8.0, 5.0), 0.05, RECTS)


def _clearance(grid, xy):
    """Exact distance from points (N, 2) to the nearest occupied square or the border."""
    iy, ix = np.nonzero(grid.occupancy >= 65)
    res = grid.resolution
    x0, y0 = ix * res, iy * res
    dx = np.maximum(np.maximum(x0[None] - xy[:, :1], 0.0), xy[:, :1] - (x0[None] + res))
    dy = np.maximum(np.maximum(y0[None] - xy[:, 1:], 0.0), xy[:, 1:] - (y0[None] + res))
    cells = np.hypot(dx, dy).min(axis=1)
    sx, sy = grid.size_xy
    border = np.minimum.reduce([xy[:, 0], xy[:, 1], sx - xy[:, 0], sy - xy[:, 1]])
    return np.minimum(cells, border)


def _walk(grid, seed, steps=400, dt=0.1, count=3):
    people = WalkingPeople(grid, count, seed=seed)
    track = [people.positions.copy()]
    for _ in range(steps):
        people.step(dt)
        track.append(people.positions.copy())
    return people, np.array(track)


def test_people_stay_in_free_space_inflated_by_their_radius(grid):
    people, track = _walk(grid, seed=3)
    r = people.params.radius
    assert _clearance(grid, track.reshape(-1, 2)).min() >= r - 1e-9
    # and the segments between samples too (dense resampling of each step)
    a, b = track[:-1].reshape(-1, 2), track[1:].reshape(-1, 2)
    s = np.linspace(0, 1, 6)[:, None, None]
    assert _clearance(grid, (a + s * (b - a)).reshape(-1, 2)).min() >= r - 1e-9
    # they really move around: both rooms get visited
    xs = track[:, :, 0]
    assert (xs < 3.9).any() and (xs > 4.1).any()


def test_walkable_mask_matches_brute_force(grid):
    r = 0.25
    mask = walkable_mask(grid, r)
    res = grid.resolution
    iy, ix = np.nonzero(grid.occupancy >= 65)
    occ_c = np.column_stack((ix, iy)) * res + res / 2
    rng = np.random.default_rng(0)
    cells = np.column_stack((rng.integers(0, grid.width, 300), rng.integers(0, grid.height, 300)))
    centres = grid.cell_center(cells)
    d = np.hypot(*(centres[:, None, :] - occ_c[None]).transpose(2, 0, 1)).min(axis=1)
    sx, sy = grid.size_xy
    border = np.minimum.reduce(
        [
            centres[:, 0] + res / 2,
            centres[:, 1] + res / 2,
            sx - centres[:, 0] + res / 2,
            sy - centres[:, 1] + res / 2,
        ]
    )  # centre distance to the first cell outside the map
    ref = np.minimum(d, border) >= r + math.sqrt(2) * res
    assert np.array_equal(mask[cells[:, 1], cells[:, 0]], ref)


def test_seeded_reproducibility(grid):
    _, a = _walk(grid, seed=11, steps=150)
    _, b = _walk(grid, seed=11, steps=150)
    _, c = _walk(grid, seed=12, steps=150)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_walking_speed(grid):
    speed, dt = 0.6, 0.1
    people = WalkingPeople(grid, 2, PeopleParams(speed=speed), seed=5)
    steps = []
    for _ in range(300):
        before = people.positions.copy()
        people.step(dt)
        steps.append(np.hypot(*(people.positions - before).T))
        assert np.allclose(people.velocities, (people.positions - before) / dt)
    steps = np.array(steps)
    assert steps.max() <= speed * dt + 1e-12  # never faster than walking speed
    assert steps.mean() >= 0.9 * speed * dt  # corners of the grid route cut a little


def test_circles_are_seen_by_the_lidar(grid):
    people = WalkingPeople(grid, 1, seed=2, keep_out=[(6.0, 2.5, 1.0)])
    assert np.hypot(*(people.positions[0] - (6.0, 2.5))) >= 1.0 + people.params.radius
    circles = people.circles()
    assert circles.shape == (1, 3) and circles[0, 2] == 0.25
    px, py = circles[0, :2]
    # a sensor 0.8 m from the person, on a free cell, facing them
    for ang in np.linspace(0, 2 * math.pi, 16, endpoint=False):
        sx, sy = px + 0.8 * math.cos(ang), py + 0.8 * math.sin(ang)
        cell = grid.world_to_cell((sx, sy))
        if not grid.inside(cell) or grid.occupancy[cell[1], cell[0]] != 0:
            continue
        pose = (sx, sy, ang + math.pi)  # facing the person
        scan = cast(grid, pose, LidarModel(noise="none"), circles=circles)
        mid = scan.ranges[len(scan.ranges) // 2]
        assert mid == pytest.approx(0.8 - 0.25, abs=1e-9)
        break
    else:
        pytest.fail("no free spot to look from")


def test_bad_input_and_infeasible(grid):
    with pytest.raises(InputError):
        PeopleParams(radius=0.0)
    with pytest.raises(InputError):
        WalkingPeople(grid, -1)
    narrow = grid_from_rectangles((2.0, 0.6), 0.05, [(0, 0, 2, 0.1), (0, 0.5, 2, 0.6)])
    with pytest.raises(InfeasibleError) as err:
        WalkingPeople(narrow, 1)
    assert err.value.reason == "free space"
    assert WalkingPeople(narrow, 0).circles().shape == (0, 3)
    people = WalkingPeople(grid, 1)
    with pytest.raises(InputError):
        people.step(0.0)


def test_people_yield_to_a_robot_and_walk_off(grid):
    """A person never closes in on a robot disc below the yield gap, and one kept waiting
    draws a new goal; with yield_gap 0 people walk blind."""
    people = WalkingPeople(grid, 3, seed=4)
    gap = people.params.yield_gap
    r = people.params.radius
    rng = np.random.default_rng(0)
    for _ in range(300):
        # a robot parked on the first person's route, 0.6 m ahead of them
        route = people._routes[0][people._legs[0] :]
        ahead = route[min(len(route) - 1, 12)] if len(route) else people.positions[0]
        robot = np.array([[*ahead, 0.27]])
        before = np.hypot(*(people.positions - robot[0, :2]).T) - r - 0.27
        people.step(0.1, robots=robot)
        after = np.hypot(*(people.positions - robot[0, :2]).T) - r - 0.27
        closing = after < before - 1e-12
        assert (after[closing] >= gap - 1e-9).all()
        if rng.random() < 0.1:
            people.step(0.1)
    blind = WalkingPeople(grid, 1, PeopleParams(yield_gap=0.0), seed=4)
    target = blind._routes[0][-1]
    closest = np.inf
    for _ in range(400):
        blind.step(0.1, robots=[[*target, 0.27]])
        closest = min(closest, float(np.hypot(*(blind.positions[0] - target))))
    assert closest < 0.27 + r  # walked right into the robot parked at its goal


def test_a_person_kept_waiting_walks_off(grid):
    people = WalkingPeople(grid, 1, PeopleParams(reroute_after=1.0), seed=7)
    route = people._routes[0]
    robot = np.array([[*route[min(len(route) - 1, 8)], 0.27]])
    goal = people.goals[0].copy()
    for _ in range(30):
        people.step(0.1, robots=robot)
    assert not np.allclose(people.goals[0], goal)  # gave up waiting: a new goal


def test_a_person_waiting_between_cells_walks_off():
    # a yielding person stops wherever its step was refused, also on a cell that is not
    # walkable; walking off after the wait then starts from the nearest walkable one
    grid = grid_from_rectangles((6.0, 4.0), 0.05, [(2.8, 0.0, 3.2, 2.5)])
    people = WalkingPeople(grid, 1, PeopleParams(reroute_after=0.2), seed=3)
    iy, ix = np.nonzero(~people.walkable)
    inner = (ix > 2) & (ix < 117) & (iy > 2) & (iy < 77)
    k = int(np.flatnonzero(inner)[0])
    blocked_xy = grid.cell_center(np.array([[ix[k], iy[k]]]))[0]
    people.positions[0] = blocked_xy
    people._new_goal(0, (int(ix[k]), int(iy[k])))  # no error, a route from a free cell
    assert len(people._routes[0]) >= 1

"""Tests of airis.service_robot.footprint (CHARMIE's octagon and the collision check).

References: the octagon's closed-form radii and side, and shapely's exact polygon
distance to the union of the occupied cells' squares and to people's discs.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from airis.core.occupancy_grid import OccupancyGrid, grid_from_rectangles
from airis.errors import InputError
from airis.service_robot.footprint import CIRCUMRADIUS, INRADIUS, clearance, collides, octagon
from airis.service_robot.world import load_world


def _cells(grid, threshold=65):
    """shapely: the union of the occupied cells' squares (None when there is none)."""
    res = grid.resolution
    ox, oy = grid.origin[:2]
    iy, ix = np.nonzero(grid.occupancy >= threshold)
    boxes = [shapely.box(ox + i * res, oy + j * res, ox + (i + 1) * res, oy + (j + 1) * res)
             for i, j in zip(ix, iy, strict=True)]  # fmt: skip
    return shapely.union_all(boxes) if boxes else None


def _reference(pose, grid, people=None, cells=None):
    """shapely: the octagon's distance to every occupied square and person disc."""
    poly = shapely.Polygon(octagon(pose))
    cells = _cells(grid) if cells is None else cells
    d = poly.distance(cells) if cells is not None else math.inf
    for x, y, r in [] if people is None else people:
        d = min(d, max(poly.distance(shapely.Point(x, y)) - r, 0.0))
    return d


def test_octagon_geometry():
    pose = np.array([1.0, -2.0, 0.3])
    c = octagon(pose)
    assert c.shape == (8, 2)
    np.testing.assert_allclose(np.hypot(*(c - pose[:2]).T), 0.27, atol=1e-15)
    mid = 0.5 * (c + np.roll(c, -1, axis=0)) - pose[:2]
    np.testing.assert_allclose(np.hypot(*mid.T), INRADIUS, atol=1e-15)
    assert INRADIUS == pytest.approx(0.27 * math.cos(math.pi / 8)) and CIRCUMRADIUS == 0.27
    np.testing.assert_allclose(np.hypot(*np.diff(c, axis=0).T), 0.54 * math.sin(math.pi / 8))
    # a face (its midpoint) points along the yaw, the first corner at yaw + π/8
    ang = np.arctan2(mid[:, 1], mid[:, 0])
    assert np.isclose(np.cos(ang - pose[2]), 1.0).sum() == 1
    a0 = math.atan2(*(c[0] - pose[:2])[::-1])
    assert a0 == pytest.approx(pose[2] + math.pi / 8)
    assert shapely.Polygon(c).exterior.is_ccw


def test_face_and_corner_towards_a_wall():
    grid = grid_from_rectangles((3.0, 2.0), 0.05, [(2.0, 0.0, 2.1, 2.0)])
    assert clearance([1.0, 1.0, 0.0], grid) == pytest.approx(1.0 - INRADIUS, abs=1e-12)
    assert clearance([1.0, 1.0, math.pi / 8], grid) == pytest.approx(0.73, abs=1e-12)
    x = 2.0 - INRADIUS
    assert collides([x + 1e-9, 1.0, 0.0], grid)
    assert not collides([x - 1e-9, 1.0, 0.0], grid)
    assert clearance([x - 1e-3, 1.0, 0.0], grid) == pytest.approx(1e-3, abs=1e-12)


def test_people_discs():
    grid = OccupancyGrid(np.zeros((40, 40), np.int8), 0.05)
    assert clearance([1.0, 1.0, 0.0], grid) == math.inf
    people = np.array([[1.6, 1.0, 0.25], [1.0, 1.8, 0.25]])
    # face at x = 1 + INRADIUS, the first disc's edge at 1.35
    want = 0.35 - INRADIUS
    assert clearance([1.0, 1.0, 0.0], grid, people) == pytest.approx(want, abs=1e-12)
    assert collides([1.2, 1.0, 0.0], grid, people)
    assert clearance([1.0, 1.0, 0.0], grid, np.zeros((0, 3))) == math.inf


def test_window_grows_to_a_far_obstacle():
    occ = np.zeros((200, 200), np.int8)
    occ[190, 195] = 100  # one cell ~ 9 m away
    grid = OccupancyGrid(occ, 0.05)
    pose = [0.5, 0.5, 0.2]
    assert clearance(pose, grid) == pytest.approx(_reference(pose, grid), abs=1e-12)


def test_unknown_and_threshold():
    occ = np.zeros((20, 40), np.int8)
    occ[:, 30] = -1
    occ[:, 35] = 50
    grid = OccupancyGrid(occ, 0.05)
    pose = [0.8, 0.5, 0.0]
    assert clearance(pose, grid) == math.inf
    assert clearance(pose, grid, unknown_is_obstacle=True) == pytest.approx(1.5 - 0.8 - INRADIUS)
    assert clearance(pose, grid, occupied_threshold=50) == pytest.approx(1.75 - 0.8 - INRADIUS)


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    density=st.floats(0.0, 0.05),
    x=st.floats(0.0, 2.0),
    y=st.floats(0.0, 2.0),
    yaw=st.floats(-math.pi, math.pi),
    n_people=st.integers(0, 3),
)
def test_clearance_matches_shapely(seed, density, x, y, yaw, n_people):
    rng = np.random.default_rng(seed)
    occ = np.where(rng.random((40, 40)) < density, 100, 0).astype(np.int8)
    grid = OccupancyGrid(occ, 0.05, (-0.2, 0.1, 0.0))
    people = np.column_stack(
        [rng.uniform(-0.5, 2.5, (n_people, 2)), rng.uniform(0.1, 0.3, n_people)]
    )
    pose = [x, y, yaw]
    want = _reference(pose, grid, people)
    got = clearance(pose, grid, people)
    assert got == pytest.approx(want, abs=1e-9)
    assert collides(pose, grid, people) == (want <= 0.0)


def test_apartment_against_shapely_and_fast():
    grid = load_world("apartment").grid
    rng = np.random.default_rng(3)
    poses = np.column_stack([rng.uniform(0, 10, 300), rng.uniform(0, 8, 300),
                             rng.uniform(-math.pi, math.pi, 300)])  # fmt: skip
    cells = _cells(grid)
    for p in poses[:100]:
        assert clearance(p, grid) == pytest.approx(_reference(p, grid, cells=cells), abs=1e-9)
    t0 = time.perf_counter()
    for p in poses:
        clearance(p, grid, [[5.0, 4.0, 0.25], [2.0, 6.0, 0.25]])
    assert (time.perf_counter() - t0) / len(poses) < 0.005  # a trial calls it every 0.1 s


def test_bad_input():
    grid = OccupancyGrid(np.zeros((10, 10), np.int8), 0.05)
    with pytest.raises(InputError, match="pose"):
        clearance([0.0, math.nan, 0.0], grid)
    with pytest.raises(InputError, match="people_circles"):
        clearance([0.0, 0.0, 0.0], grid, [[1.0, 2.0]])
    with pytest.raises(InputError, match="people_circles"):
        collides([0.0, 0.0, 0.0], grid, [[1.0, 2.0, -0.1]])

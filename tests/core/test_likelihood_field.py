"""likelihood_field: the distance field equals a brute-force nearest-occupied-cell search; the
beam model equals a plain-Python per-beam evaluation (both combinations, sensor offset,
endpoints off the map, skipped readings); ROS's cube sum by hand on two beams."""

from __future__ import annotations

import math

import numpy as np
import pytest

from airis.core.likelihood_field import LikelihoodField, beam_indices
from airis.core.occupancy_grid import OccupancyGrid, grid_from_rectangles
from airis.errors import InputError


def random_grid(rng, h=17, w=23, res=0.1):
    occ = np.where(rng.random((h, w)) < 0.08, 100, 0).astype(np.int8)
    occ[rng.random((h, w)) < 0.05] = -1  # unknown: not an obstacle
    occ[rng.random((h, w)) < 0.03] = 70  # >= 65: occupied
    occ[rng.random((h, w)) < 0.03] = 50  # < 65: not occupied
    return OccupancyGrid(occ, res, (-0.7, 0.3, 0.0))


def brute_distance(grid, max_dist):
    occ = np.argwhere(grid.occupancy >= 65)  # (iy, ix)
    h, w = grid.shape
    out = np.full((h, w), max_dist)
    for iy in range(h):
        for ix in range(w):
            for oy, ox in occ:
                d = math.hypot(ix - ox, iy - oy) * grid.resolution
                out[iy, ix] = min(out[iy, ix], d)
    return out


def brute_log_likelihood(lf, grid, pose, ranges, angles, offset, combine, max_beams):
    n = len(ranges)
    step = max(1, (n - 1) // (max_beams - 1))
    c, s = math.cos(pose[2]), math.sin(pose[2])
    lx = pose[0] + c * offset[0] - s * offset[1]
    ly = pose[1] + s * offset[0] + c * offset[1]
    acc = 1.0 if combine == "ros" else 0.0
    for i in range(0, n, step):
        r = ranges[i]
        if not math.isfinite(r) or r >= lf.range_max or r < lf.range_min:
            continue
        a = pose[2] + offset[2] + angles[i]
        ex, ey = lx + r * math.cos(a), ly + r * math.sin(a)
        ix = math.floor((ex - grid.origin[0]) / grid.resolution)
        iy = math.floor((ey - grid.origin[1]) / grid.resolution)
        if 0 <= ix < grid.width and 0 <= iy < grid.height:
            d = lf.distance[iy, ix]
        else:
            d = lf.max_dist
        p = lf.z_hit * math.exp(-d * d / (2 * lf.sigma_hit**2)) + lf.z_rand / lf.range_max
        acc += p**3 if combine == "ros" else math.log(p)
    return math.log(acc) if combine == "ros" else acc


def test_field_equals_brute_force_nearest_occupied_cell():
    rng = np.random.default_rng(3)
    for max_dist in (0.35, 2.0):
        grid = random_grid(rng)
        lf = LikelihoodField.from_grid(grid, max_dist=max_dist)
        np.testing.assert_allclose(lf.distance, brute_distance(grid, max_dist), atol=1e-12)


def test_empty_map_is_max_dist_everywhere():
    grid = OccupancyGrid(np.zeros((4, 5), np.int8), 0.5)
    lf = LikelihoodField.from_grid(grid, max_dist=1.5)
    assert np.all(lf.distance == 1.5)
    assert lf.distance_at(np.array([[100.0, 100.0]]))[0] == 1.5


@pytest.mark.parametrize("combine", ["ros", "product"])
def test_log_likelihood_equals_per_beam_reference(combine):
    rng = np.random.default_rng(11)
    grid = random_grid(rng)
    lf = LikelihoodField.from_grid(grid, max_dist=1.0, sigma_hit=0.15, range_max=3.0)
    n = 97
    angles = np.linspace(-2.0, 2.0, n)
    ranges = rng.uniform(0.0, 3.5, n)  # some >= range_max, some < range_min
    ranges[[3, 40]] = np.nan
    ranges[5] = 0.01
    poses = np.column_stack(
        [rng.uniform(-1.5, 2.5, 30), rng.uniform(-0.5, 2.5, 30), rng.uniform(-4, 4, 30)]
    )  # some endpoints land off the map
    offset = (0.12, -0.05, 0.3)
    got = lf.log_likelihood(
        poses, ranges, angles, max_beams=20, sensor_offset=offset, combine=combine
    )
    ref = [brute_log_likelihood(lf, grid, p, ranges, angles, offset, combine, 20) for p in poses]
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-12)


def test_ros_cube_sum_by_hand_two_beams():
    # a wall at x in [3.0, 3.1); robot at (1, 1) facing +x, res 0.1
    g = grid_from_rectangles((4.0, 2.0), 0.1, [(3.0, 0.0, 3.1, 2.0)])
    lf = LikelihoodField.from_grid(g)  # sigma 0.2, z_hit 0.95, z_rand 0.05, rmax 5.6
    pose = np.array([[1.0, 1.05, 0.0]])
    # beam 1 ends at x = 3.05 (in the wall, d = 0); beam 2 at x = 2.55 (5 cells off, d = 0.5)
    ranges, angles = np.array([2.05, 1.55]), np.array([0.0, 0.0])
    p1 = 0.95 + 0.05 / 5.6
    p2 = 0.95 * math.exp(-(0.5**2) / (2 * 0.2**2)) + 0.05 / 5.6
    got = lf.log_likelihood(pose, ranges, angles)[0]
    assert got == pytest.approx(math.log(1.0 + p1**3 + p2**3), rel=1e-14)
    prod = lf.log_likelihood(pose, ranges, angles, combine="product")[0]
    assert prod == pytest.approx(math.log(p1) + math.log(p2), rel=1e-14)
    # a max-range reading and a no-return add nothing
    more = lf.log_likelihood(pose, np.array([2.05, 1.55, 5.6, np.inf]), np.zeros(4))[0]
    assert more == pytest.approx(got, rel=1e-14)


def test_beam_subsampling_follows_ros_step():
    assert beam_indices(667, 60).tolist() == list(range(0, 667, 11))
    assert beam_indices(30, 60).tolist() == list(range(30))
    assert beam_indices(61, 60).tolist() == list(range(61))


def test_bad_input():
    g = grid_from_rectangles((1.0, 1.0), 0.1)
    lf = LikelihoodField.from_grid(g)
    with pytest.raises(InputError, match="combine"):
        lf.log_likelihood(np.zeros((1, 3)), [1.0], [0.0], combine="sum")
    with pytest.raises(InputError, match="max_beams"):
        lf.log_likelihood(np.zeros((1, 3)), [1.0], [0.0], max_beams=1)
    with pytest.raises(InputError, match="sigma_hit"):
        LikelihoodField.from_grid(g, sigma_hit=0.0)

"""Search helpers: collision sampling resolution, flat regions, trajectory checks."""

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from airis.core.trajectory import PoseTrajectory
from airis.errors import InputError
from airis.placement.cell import default_cell
from airis.placement.evaluate import PlacementProblem, collision_samples
from airis.placement.scenarios import check_trajectory, run_trajectory
from airis.placement.search import Region, cmaes_search, grid_points
from airis.placement.wear import ratings_for


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.floats(1e-4, 0.2))
def test_collision_samples_bound_joint_motion_between_checks(seed, res):
    rng = np.random.default_rng(seed)
    q = np.cumsum(rng.normal(0, rng.uniform(1e-4, 0.05), (200, 6)), axis=0)
    idx = collision_samples(q, res)
    assert idx[0] == 0 and idx[-1] == len(q) - 1 and np.all(np.diff(idx) > 0)
    step = np.abs(np.diff(q, axis=0)).max(axis=1)
    for a, b in itertools.pairwise(idx):
        # accumulated motion between checks: at most res plus the first step
        assert step[a:b].sum() <= res + step[a] + 1e-12
        # so every skipped sample is within that distance of the check before it
        assert np.abs(q[a:b] - q[a]).max() <= res + step[a] + 1e-12


def test_collision_samples_zero_resolution_is_every_sample():
    q = np.zeros((5, 6))
    assert collision_samples(q, 0.0).tolist() == [0, 1, 2, 3, 4]


@pytest.fixture(scope="module")
def b2():
    return PlacementProblem("ur3", run_trajectory("B2"), default_cell(), ratings_for("ur3"))


def test_flat_region_grid_and_cmaes(b2):
    plane = Region.parse("-0.4,0.4,-0.4,0.4,0.05,0.05")  # z = 0.05 is off the lattice
    pts, _ = grid_points(b2, 0.09, plane)
    assert len(pts) > 0 and np.all(pts[:, 2] == 0.05)
    res = cmaes_search(b2, step=0.09, region=plane, budget=48, seed=1)
    assert res.candidates <= 48
    assert all(r.base[2] == 0.05 for r in res.results)
    line = Region.parse("-0.4,0.4,0.2,0.2,0,0")
    res = cmaes_search(b2, step=0.09, region=line, budget=40, seed=1)
    assert all(r.base[1] == 0.2 and r.base[2] == 0.0 for r in res.results)


@pytest.mark.parametrize("text", ["nan,1,0,1,0,1", "0,inf,0,1,0,1", "1,0,0,1,0,1", "1,2"])
def test_bad_regions(text):
    with pytest.raises(InputError, match="region"):
        Region.parse(text)


def test_check_trajectory_rejects_static_and_sparse(tmp_path):
    t = np.array([0.0, 1.0, 2.0])
    q = np.tile([1.0, 0, 0, 0], (3, 1))
    static = PoseTrajectory(t, np.zeros((3, 3)), q)
    with pytest.raises(InputError, match="does not move"):
        check_trajectory(static, tmp_path / "s.tum")
    sparse = PoseTrajectory(t, np.array([[0, 0, 0], [0.02, 0, 0], [0.021, 0, 0]]), q)
    with pytest.raises(InputError, match="poses 1 and 2"):
        check_trajectory(sparse, tmp_path / "s.tum")
    ok = PoseTrajectory(t, np.array([[0, 0, 0], [0.005, 0, 0], [0.01, 0, 0]]), q)
    assert check_trajectory(ok, "x") is ok

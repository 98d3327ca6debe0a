"""The run figures: a perfect estimate scores zero, a shifted map scores its shift."""

from __future__ import annotations

import numpy as np
import pytest

from airis.core.geometry import matrix_to_quat
from airis.core.pose_spline import PoseSpline
from airis.slam.estimate import Estimate
from airis.slam.metrics import evaluate, surface_samples
from airis.slam.options import SimOptions
from airis.slam.simulate import simulate_log


@pytest.fixture(scope="module")
def log():
    return simulate_log(SimOptions(scene="corridor", duration=4.0, noise=False))[0]


def _perfect(log, map_shift=0.0) -> Estimate:
    stamps = np.array([s.stamp for s in log.sweeps1])
    spline = PoseSpline(log.groundtruth)
    poses = spline.matrices(stamps)
    # the map: every sweep's returns in the world, moved by map_shift along z
    pts = []
    for s in log.sweeps1:
        p = s.points
        T = spline.matrices(s.stamp + p["time"].astype(float))
        xyz = np.stack([p["x"], p["y"], p["z"]], 1).astype(float)
        pts.append(np.einsum("nij,nj->ni", T[:, :3, :3], xyz) + T[:, :3, 3])
    m = np.vstack(pts)
    m[:, 2] += map_shift
    return Estimate("hsdlio", stamps, poses, np.full(len(stamps), 10.0), map_xyz=m,
                    processing_s=1.0)  # fmt: skip


def test_perfect_estimate_scores_zero(log):
    f = evaluate(_perfect(log), log)
    assert f["ate_rmse"] < 1e-9 and f["rpe_trans_m"] < 1e-9 and f["rte"] >= 0
    assert f["map_error_p95"] < 1e-4
    assert 0.0 < f["map_completeness"] <= 1.0
    assert not f["failed"] and f["ms_per_scan"]["median"] == 10.0
    assert f["realtime_factor"] == pytest.approx(log.duration + 0.1)


def test_map_error_measures_a_shifted_map(log):
    f = evaluate(_perfect(log, map_shift=0.05), log)
    assert f["map_error_p95"] == pytest.approx(0.05, abs=2e-3)


def test_ate_above_the_fail_fraction_fails(log):
    est = _perfect(log)
    est.poses[len(est.poses) // 2 :, 0, 3] += 2.0  # a 2 m jump half way
    f = evaluate(est, log, fail_ate_fraction=0.05)
    assert f["failed"] and "ATE" in f["fail_reason"]


def test_surface_samples_are_on_horizontal_visible_surfaces(log):
    from airis.core.scene import load_scene

    sc = load_scene("corridor")
    pts = surface_samples(sc, log.groundtruth.positions)
    assert len(pts) > 100
    assert sc.distance(pts).max() < 1e-6
    assert not sc.inside_solid(pts + np.array([0.0, 0.0, 0.01])).all()


def test_trajectory_of_an_estimate_round_trips(log):
    est = _perfect(log)
    tr = est.trajectory()
    assert np.allclose(tr.quaternions, matrix_to_quat(est.poses[:, :3, :3]))

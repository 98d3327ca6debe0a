"""AMCL localisation runs (simulated and from logs): convergence, RMSE, determinism."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

from airis.core.amcl import wrap_angle
from airis.core.scan_log import write_scan_log
from airis.errors import InputError
from airis.service_robot.localization import (
    LocalizationJob,
    LocalizationOptions,
    held_from,
    run_localization,
    simulate_route,
)
from airis.service_robot.world import load_world

FAST = LocalizationOptions(init="gaussian", particles=1000, min_particles=200, duration_s=15.0)


def test_held_from_brute_force():
    rng = np.random.default_rng(0)
    for _ in range(50):
        ok = rng.random(30) < 0.7
        t = np.cumsum(rng.uniform(0.1, 0.5, 30))
        want = None
        for i in range(30):
            j = [k for k in range(i, 30) if t[k] - t[i] >= 1.0 - 1e-9]
            if j and ok[i : j[0] + 1].all():
                want = i
                break
        assert held_from(ok, t, 1.0) == want


def test_simulated_drive_consistent():
    w = load_world("apartment")
    tr = simulate_route(w, LocalizationOptions(duration_s=10.0), 3)
    assert tr.log.t.size == 101 and tr.kidnap_index == -1
    step = np.hypot(*np.diff(tr.truth[:, :2], axis=0).T)
    assert step.max() <= 0.4 * 0.1 + 1e-9 and step.mean() > 0.03  # drives at ~0.4 m/s
    free = w.free_mask(0.2)  # stays off the walls (route on the 0.27 m inflated map)
    ij = w.grid.world_to_cell(tr.truth[:, :2])
    assert free[ij[:, 1], ij[:, 0]].all()
    # odometry increments are the truth's up to small noise
    d_true = np.hypot(*np.diff(tr.truth[:, :2], axis=0).T)
    d_odom = np.hypot(*np.diff(tr.log.odom[:, :2], axis=0).T)
    assert abs(d_odom.sum() - d_true.sum()) < 0.05 * d_true.sum()


def test_tracking_converges_and_is_seeded():
    job = LocalizationJob(options=FAST, seed=4)
    a = run_localization(job)
    assert a.converged and a.converged_at_s < 5.0
    assert a.position_rmse_m < 0.12 and a.yaw_rmse_deg < 4.0
    assert len(a.estimates) == len(a.truth) == 151
    b = run_localization(pickle.loads(pickle.dumps(job)))
    assert a.estimates == b.estimates and a.position_rmse_m == b.position_rmse_m
    est, tru = np.array(a.estimates), np.array(a.truth)
    k = round(a.converged_at_s / 0.1)
    assert np.hypot(*(est[k:, 1:3] - tru[k:, 1:3]).T).max() < 0.5
    assert np.abs(wrap_angle(est[k:, 3] - tru[k:, 3])).max() < math.radians(15)


def test_from_csv_log(tmp_path):
    w = load_world("apartment")
    tr = simulate_route(w, LocalizationOptions(duration_s=12.0), 7)
    p = write_scan_log(tmp_path / "run.csv", tr.log.t, tr.log.odom, tr.log.ranges)
    job = LocalizationJob(log=str(p), options=FAST, seed=1, initial_pose=tuple(tr.truth[0]))
    r = run_localization(job)
    assert r.converged and r.truth is None and r.position_rmse_m is None
    est = np.array(r.estimates)
    assert len(est) == tr.log.t.size
    assert np.hypot(*(est[-20:, 1:3] - tr.truth[-20:, :2]).T).max() < 0.3


def test_log_gaussian_needs_pose(tmp_path):
    p = tmp_path / "s.csv"
    p.write_text("t,odom_x,odom_y,odom_yaw,r_0,r_1\n0,0,0,0,1,1\n")
    with pytest.raises(InputError, match="initial_pose"):
        run_localization(LocalizationJob(log=str(p), options=FAST))


def test_bad_options():
    with pytest.raises(InputError):
        LocalizationOptions(init="random")
    with pytest.raises(InputError):
        LocalizationOptions(particles=10, min_particles=100)


def test_ours_options():
    o = LocalizationOptions.ours(particles=800)
    assert o.particles == 800 and o.laser_combine == "product"
    assert o.recovery_injection == "scan" and o.recovery_average == "mean"
    a = o.amcl_params()
    assert (a.laser_combine, a.recovery_injection) == ("product", "scan") and not a.recovery_reset
    d = LocalizationOptions().amcl_params()  # the defaults keep ROS's algorithm and model
    assert (d.laser_combine, d.recovery_injection, d.recovery_average) == ("ros", "uniform", "ros")
    assert d.recovery_reset and d.global_candidates == 1


@pytest.mark.slow
@pytest.mark.parametrize("world", ["apartment", "nursing_home"])
def test_global_convergence_ours(world):
    """Must show: global convergence within 30 s, then RMSE <= 0.08 m and <= 2 deg (10 runs;
    measured 40/40 and 40/40 on seeds 0-39 with the drive's odometry noise twice the
    filter's)."""
    opts = LocalizationOptions.ours()
    res = [run_localization(LocalizationJob(world=world, options=opts, seed=s)) for s in range(10)]
    assert sum(r.converged and r.converged_at_s <= 30.0 for r in res) >= 9
    p = np.array([r.position_rmse_m for r in res if r.converged])
    y = np.array([r.yaw_rmse_deg for r in res if r.converged])
    assert math.sqrt(np.mean(p**2)) <= 0.08 and math.sqrt(np.mean(y**2)) <= 2.0


@pytest.mark.slow
@pytest.mark.parametrize("world", ["apartment", "nursing_home"])
def test_kidnapping_recovered_ours(world):
    opts = LocalizationOptions.ours(init="gaussian", kidnap_at_s=30.0, duration_s=70.0)
    res = [run_localization(LocalizationJob(world=world, options=opts, seed=s)) for s in range(6)]
    assert all(r.kidnapped_at_s == pytest.approx(30.0) for r in res)
    assert sum(bool(r.recovered) for r in res) >= 5


@pytest.mark.slow
def test_global_convergence_ros_defaults():
    """ROS's algorithm (cube-sum model, uniform injection): the apartment mostly converges
    (measured 15 of seeds 0-19 within 30 s, pooled 0.078 m / 2.6° with the drive's
    odometry noise twice the filter's): the bound is a regression check, below the
    issue's target, which ``ours()`` meets."""
    res = [run_localization(LocalizationJob(world="apartment", seed=s)) for s in range(10)]
    fast = [r.converged and r.converged_at_s <= 30.0 for r in res]
    assert sum(fast) >= 6
    p = np.array([r.position_rmse_m for r in res if r.converged])
    y = np.array([r.yaw_rmse_deg for r in res if r.converged])
    assert math.sqrt(np.mean(p**2)) <= 0.10 and math.sqrt(np.mean(y**2)) <= 3.5

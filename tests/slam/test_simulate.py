"""The simulator end to end (Embree scene, both lidars, IMU, GPS) and its run folder."""

from __future__ import annotations

import numpy as np
import pytest

from airis.core.pose_spline import PoseSpline
from airis.core.scene import load_scene
from airis.errors import InputError
from airis.slam.options import SimOptions
from airis.slam.simulate import simulate, simulate_log


@pytest.fixture(scope="module")
def street():
    return simulate_log(SimOptions(scene="street", duration=1.5, seed=3))


def test_counts_stamps_and_arrival(street):
    log, timing = street
    s1 = np.array([s.stamp for s in log.sweeps1])
    s2 = np.array([s.stamp for s in log.sweeps2])
    assert len(s1) == 15 and np.allclose(np.diff(s1), 0.1)
    assert np.allclose(s2 - s1[: len(s2)], 0.037)  # L2 37 ms after L1
    late = np.array([s.arrival - s.stamp - 0.1 for s in (*log.sweeps1, *log.sweeps2)])
    assert late.min() >= 0.005 and late.max() <= 0.040
    assert abs(np.median(np.diff(log.imu.t)) - 0.005) < 1e-9  # 200 Hz
    assert log.gnss is not None and abs(np.median(np.diff(log.gnss.t)) - 0.2) < 1e-9  # 5 Hz
    assert timing["rays_per_s"] > 0


def test_returns_lie_on_the_scene_within_4_sigma(street):
    """Each return mapped with the true pose of its firing time is on the (static or
    moving) scene within 4σ (σ = 1.5 cm along the beam)."""
    log, _ = street
    sc = load_scene("street")
    spline = PoseSpline(sc.trajectory)
    for sw, T_body in ((log.sweeps1[5], np.eye(4)), (log.sweeps2[5], log.extrinsics.T_L1_L2)):
        p = sw.points
        t = sw.stamp + p["time"].astype(float)
        T = spline.matrices(t) @ T_body
        xyz = np.stack([p["x"], p["y"], p["z"]], 1).astype(float)
        world = np.einsum("nij,nj->ni", T[:, :3, :3], xyz) + T[:, :3, 3]
        d = sc.distance(world, t)
        assert np.mean(d < 4 * 0.015) > 0.9995, np.percentile(d, [50, 99, 100])


def test_noise_free_simulation_is_exact():
    log, _ = simulate_log(SimOptions(scene="corridor", duration=0.5, noise=False))
    sc = load_scene("corridor")
    spline = PoseSpline(sc.trajectory)
    p = log.sweeps1[2].points
    t = log.sweeps1[2].stamp + p["time"].astype(float)
    T = spline.matrices(t)
    xyz = np.stack([p["x"], p["y"], p["z"]], 1).astype(float)
    world = np.einsum("nij,nj->ni", T[:, :3, :3], xyz) + T[:, :3, 3]
    assert sc.distance(world, t).max() < 1e-4  # float32 storage


def test_seeded_and_reproducible():
    a, _ = simulate_log(SimOptions(scene="corridor", duration=0.3, seed=5))
    b, _ = simulate_log(SimOptions(scene="corridor", duration=0.3, seed=5))
    c, _ = simulate_log(SimOptions(scene="corridor", duration=0.3, seed=6))
    assert np.array_equal(a.sweeps1[1].points, b.sweeps1[1].points)
    assert np.array_equal(a.imu.acc, b.imu.acc)
    assert not np.array_equal(a.imu.acc, c.imu.acc)


def test_too_short_is_refused():
    with pytest.raises(InputError) as e:
        simulate_log(SimOptions(scene="corridor", duration=0.1))
    assert e.value.param == "duration"


def test_run_folder(tmp_path):
    res = simulate(SimOptions(scene="corridor", duration=0.5, pcd_every=2))
    res.write(tmp_path / "sim")
    out = tmp_path / "sim"
    for name in ("bag", "groundtruth.tum", "extrinsics.yaml", "config.json", "result.json",
                 "pcd/index.csv"):  # fmt: skip
        assert (out / name).exists(), name
    rows = (out / "pcd" / "index.csv").read_text().splitlines()
    assert rows[0] == "file,topic,stamp" and len(rows) == 1 + 3 + 2  # L1: 0,2,4; L2: 0,2
    d = res.to_json()
    for key in ("duration_s", "distance_m", "scans", "imu_samples", "gps_fixes", "rays_per_s",
                "realtime_factor"):  # fmt: skip
        assert key in d


def test_workers_give_the_same_log():
    from airis.core.executor import LocalExecutor

    o = SimOptions(scene="corridor", duration=0.6, seed=2)
    a, _ = simulate_log(o)
    with LocalExecutor(2) as ex:
        b, _ = simulate_log(o, executor=ex)
    for sa, sb in zip(a.sweeps1 + a.sweeps2, b.sweeps1 + b.sweeps2, strict=True):
        assert sa.stamp == sb.stamp and sa.arrival == sb.arrival
        assert np.array_equal(sa.points, sb.points)
    assert np.array_equal(a.imu.acc, b.imu.acc)

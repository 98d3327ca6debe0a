"""Bag I/O of a run: the simulator's bag read back gives the same log and the same result."""

from __future__ import annotations

import numpy as np
import pytest

from airis.core.bag import write_bag
from airis.errors import InputError
from airis.slam.methods import run_method
from airis.slam.options import Options, SimOptions
from airis.slam.sensor_log import read_log, write_log_bag
from airis.slam.simulate import simulate_log


@pytest.fixture(scope="module")
def log():
    return simulate_log(SimOptions(scene="corridor", duration=2.0, seed=1))[0]


def test_bag_round_trip_equals_the_log(log, tmp_path):
    write_log_bag(log, tmp_path / "bag")
    log.extrinsics.write(tmp_path / "extrinsics.yaml")
    back = read_log(tmp_path / "bag")
    assert len(back.sweeps1) == len(log.sweeps1) and len(back.sweeps2) == len(log.sweeps2)
    for a, b in zip(log.sweeps1 + log.sweeps2, back.sweeps1 + back.sweeps2, strict=True):
        assert abs(a.stamp - b.stamp) < 1e-9
        assert np.array_equal(a.points, b.points)
    assert np.allclose(back.imu.t, log.imu.t, atol=1e-9)
    assert np.array_equal(back.imu.acc, log.imu.acc)
    assert np.allclose(back.extrinsics.T_L1_I, log.extrinsics.T_L1_I)


def test_bag_run_equals_in_memory_run(log, tmp_path):
    write_log_bag(log, tmp_path / "bag")
    log.extrinsics.write(tmp_path / "extrinsics.yaml")
    back = read_log(tmp_path / "bag")
    o = Options(methods="hsdlio")
    a = run_method(log, "hsdlio", o)
    b = run_method(back, "hsdlio", o)
    assert np.allclose(a.poses, b.poses, atol=1e-9)


def test_missing_topic_lists_the_bag(log, tmp_path):
    write_log_bag(log, tmp_path / "bag")
    from airis.slam.options import Topics

    with pytest.raises(InputError, match="/nope") as e:
        read_log(tmp_path / "bag", topics=Topics(lidar1="/nope"))
    assert "/lidar_201/points" in str(e.value)


def test_imu_stamps_not_increasing(log, tmp_path):
    t = log.imu.t.copy()
    t[10] = t[9]
    write_bag(tmp_path / "bag", clouds={
        "/lidar_201/points": [(s.stamp, s.arrival, s.points, "l1") for s in log.sweeps1]},
        imu={"/imu/data": (t, log.imu.acc, log.imu.gyro, "imu")}, gnss={})  # fmt: skip
    with pytest.raises(InputError, match="not increasing"):
        read_log(tmp_path / "bag")


def test_missing_bag():
    with pytest.raises(InputError, match="not found"):
        read_log("/nonexistent/bag")

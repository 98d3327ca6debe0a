"""LaserScan + Odometry bags into a ScanLog (rosbag2 MCAP/sqlite3, ROS 1)."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("rosbags")

from airis.core.bag import read_scan_bag, write_scan_bag
from airis.errors import InputError


def _inputs():
    rng = np.random.default_rng(3)
    t = 50.0 + 0.1 * np.arange(8)
    ranges = rng.uniform(0.0, 7.0, (8, 11)).astype(np.float32).astype(float)
    ranges[2, 4] = np.inf
    ot = 49.95 + 0.033 * np.arange(30)
    # a straight line in x and yaw growing through +π (closed-form interpolation)
    odom = np.column_stack([2.0 * ot, -ot, 3.0 + 0.5 * (ot - 49.95)])
    odom[:, 2] = (odom[:, 2] + math.pi) % (2 * math.pi) - math.pi
    return t, ranges, ot, odom


@pytest.mark.parametrize("storage", ["mcap", "sqlite3", "ros1"])
def test_round_trip(tmp_path, storage):
    t, ranges, ot, odom = _inputs()
    path = tmp_path / ("r.bag" if storage == "ros1" else "r")
    write_scan_bag(path, t, ranges, ot, odom, angle_min=-1.0, angle_increment=0.2,
                   range_min=0.02, range_max=5.6, storage=storage)  # fmt: skip
    log = read_scan_bag(path)
    inside = (t >= ot[0]) & (t <= ot[-1])
    np.testing.assert_allclose(log.t, t[inside], atol=1e-9)
    np.testing.assert_allclose(log.odom[:, 0], 2.0 * log.t, atol=1e-9)
    np.testing.assert_allclose(log.odom[:, 1], -log.t, atol=1e-9)
    yaw = (3.0 + 0.5 * (log.t - 49.95) + math.pi) % (2 * math.pi) - math.pi
    np.testing.assert_allclose(log.odom[:, 2], yaw, atol=1e-6)
    want = np.where((ranges < 0.02) | (ranges > 5.6) | ~np.isfinite(ranges), np.inf, ranges)
    np.testing.assert_array_equal(log.ranges, want[inside])
    np.testing.assert_allclose(log.angles, -1.0 + 0.2 * np.arange(11), atol=1e-6)


def test_tighter_range_limits(tmp_path):
    t, ranges, ot, odom = _inputs()
    write_scan_bag(tmp_path / "b", t, ranges, ot, odom, angle_min=0.0, angle_increment=0.1,
                   range_min=0.0, range_max=30.0)  # fmt: skip
    wide = read_scan_bag(tmp_path / "b")
    narrow = read_scan_bag(tmp_path / "b", range_max=5.6)
    assert np.isfinite(wide.ranges).sum() > np.isfinite(narrow.ranges).sum()
    assert (narrow.ranges[np.isfinite(narrow.ranges)] <= 5.6).all()


def test_missing_topic_lists_topics(tmp_path):
    t, ranges, ot, odom = _inputs()
    write_scan_bag(tmp_path / "b", t, ranges, ot, odom, angle_min=0.0, angle_increment=0.1)
    with pytest.raises(InputError) as e:
        read_scan_bag(tmp_path / "b", scan_topic="/laser")
    assert "/scan (sensor_msgs/msg/LaserScan)" in str(e.value) and "/odom" in str(e.value)
    with pytest.raises(InputError, match="expected sensor_msgs/msg/LaserScan"):
        read_scan_bag(tmp_path / "b", scan_topic="/odom")


def test_no_odometry_topic(tmp_path):
    t, ranges, _, _ = _inputs()
    write_scan_bag(tmp_path / "b", t, ranges, np.zeros(0), np.zeros((0, 3)), angle_min=0.0,
                   angle_increment=0.1)  # fmt: skip
    with pytest.raises(InputError, match="no nav_msgs/msg/Odometry topics"):
        read_scan_bag(tmp_path / "b")


def test_not_a_bag(tmp_path):
    with pytest.raises(InputError, match="not a ros bag"):
        read_scan_bag(tmp_path)

"""The rig's extrinsics: the paper's Eq. 5-7 values and the YAML file."""

from __future__ import annotations

import numpy as np
import pytest

from airis.errors import InputError
from airis.slam.extrinsics import Extrinsics, read_extrinsics


def test_paper_rig_is_eq_5_to_7():
    e = Extrinsics.paper(x_imu=-0.063)
    th = np.radians(-77.94)
    R6 = np.array([[np.cos(th), 0, np.sin(th)], [0, 1, 0], [-np.sin(th), 0, np.cos(th)]])  # Eq. 6
    assert np.allclose(e.T_L1_L2[:3, :3], R6, atol=1e-15)
    assert np.allclose(e.T_L1_L2[:3, 3], [-0.177, 0.0, -0.213])  # Eq. 5's H
    assert np.allclose(e.T_L1_I, [[1, 0, 0, -0.063], [0, 1, 0, 0], [0, 0, 1, -0.125],
                                  [0, 0, 0, 1]])  # fmt: skip  # Eq. 7


def test_round_trip(tmp_path):
    e = Extrinsics.paper(x_imu=0.02, origin_lla=(28.1, 112.9, 40.0))
    back = read_extrinsics(e.write(tmp_path / "x.yaml"))
    assert np.allclose(back.T_L1_L2, e.T_L1_L2, atol=1e-9)
    assert np.allclose(back.T_L1_I, e.T_L1_I, atol=1e-12)
    assert back.origin_lla == (28.1, 112.9, 40.0)
    assert back.topics == e.topics


def test_single_lidar_rig_without_gps(tmp_path):
    p = tmp_path / "x.yaml"
    p.write_text("imu: {xyz: [0, 0, -0.1], rpy_deg: [0, 0, 90]}\n")
    e = read_extrinsics(p)
    assert e.T_L1_L2 is None and e.origin_lla is None
    assert np.allclose(e.T_L1_I[:3, :3], [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-12)


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("lidar2: {xyz: [0, 0, 0]}\n", "missing 'imu'"),
        ("imu: {rpy_deg: [0, 0, 0]}\n", "imu: missing 'xyz'"),
        ("imu: {xyz: [0, 0]}\n", "imu.xyz"),
        ("imu: {xyz: [0, 0, 0], color: red}\n", "unknown key 'color'"),
        ("imu: {xyz: [0, 0, 0]}\ncamera: {}\n", "unknown key 'camera'"),
        ("imu: {xyz: [0, 0, 0]}\nlidar1: {xyz: [1, 0, 0]}\n", "identity"),
        ("imu: {xyz: [0, 0, 0]}\ngps: {xyz: [0, 0, 0], origin_lla: [95, 0, 0]}\n", "latitude"),
        ("- 1\n", "mapping"),
    ],
)
def test_malformed_files_one_line_naming_the_entry(tmp_path, text, needle):
    p = tmp_path / "x.yaml"
    p.write_text(text)
    with pytest.raises(InputError, match=needle) as e:
        read_extrinsics(p)
    assert "x.yaml" in str(e.value) and "\n" not in str(e.value)

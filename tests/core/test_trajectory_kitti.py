"""KITTI pose files and times.txt for PoseTrajectory."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from airis.core.trajectory import PoseTrajectory, read_kitti, write_kitti, write_times
from airis.errors import InputError


def _traj(n=25, seed=0):
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.05, 0.15, n))
    return PoseTrajectory(t, rng.normal(size=(n, 3)), Rotation.random(n, rng).as_quat(), "x")


def test_kitti_lines_are_row_major_3x4(tmp_path):
    traj = _traj()
    write_kitti(traj, tmp_path / "a.kitti")
    lines = (tmp_path / "a.kitti").read_text().splitlines()
    assert len(lines) == traj.n
    row = np.array(lines[3].split(), dtype=float).reshape(3, 4)
    R = Rotation.from_quat(traj.quaternions[3]).as_matrix()
    np.testing.assert_allclose(row[:, :3], R, atol=1e-15)
    np.testing.assert_array_equal(row[:, 3], traj.positions[3])


def test_kitti_round_trip_with_times(tmp_path):
    traj = _traj()
    write_kitti(traj, tmp_path / "a.kitti")
    write_times(traj, tmp_path / "times.txt")
    assert [float(s) for s in (tmp_path / "times.txt").read_text().split()] == traj.t.tolist()
    back = read_kitti(tmp_path / "a.kitti", tmp_path / "times.txt")
    np.testing.assert_array_equal(back.t, traj.t)
    np.testing.assert_array_equal(back.positions, traj.positions)
    np.testing.assert_allclose(back.matrices(), traj.matrices(), atol=1e-14)
    assert read_kitti(tmp_path / "a.kitti").t.tolist() == list(range(traj.n))


def test_kitti_errors(tmp_path):
    traj = _traj(5)
    write_kitti(traj, tmp_path / "a.kitti")
    lines = (tmp_path / "a.kitti").read_text().splitlines()
    (tmp_path / "short.kitti").write_text("\n".join([*lines[:2], "1 2 3", *lines[3:]]) + "\n")
    with pytest.raises(InputError, match=r"short.kitti:3: expected 12 numbers per line, got 3"):
        read_kitti(tmp_path / "short.kitti")
    scaled = " ".join(["2", *lines[1].split()[1:]])
    (tmp_path / "rot.kitti").write_text(scaled + "\n")
    with pytest.raises(InputError, match=r"rot\.kitti:1: rotation part is not orthonormal"):
        read_kitti(tmp_path / "rot.kitti")
    (tmp_path / "t.txt").write_text("0\n1\n2\n")
    with pytest.raises(InputError, match="3 stamps for 5 poses"):
        read_kitti(tmp_path / "a.kitti", tmp_path / "t.txt")

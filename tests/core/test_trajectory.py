"""Tests for airis.core.trajectory (PoseTrajectory and TUM I/O)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import airis.core.trajectory as trajectory_module
from airis.core.geometry import quat_to_matrix
from airis.core.trajectory import PoseTrajectory, read_tum, write_tum
from airis.errors import InputError

GOOD_LINE = "0.0 0 0 0 0 0 0 1"


def _random_traj(rng: np.random.Generator, n: int = 20, name: str = "r") -> PoseTrajectory:
    t = np.cumsum(rng.uniform(1e-3, 0.5, size=n)) + rng.uniform(-1e3, 1e3)
    p = rng.normal(scale=rng.uniform(1e-6, 1e3), size=(n, 3))
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return PoseTrajectory(t, p, q, name=name)


def test_construction_copies_validates_and_normalises() -> None:
    t = np.array([0.0, 1.0, 3.0])
    p = np.zeros((3, 3))
    q = np.tile([0.0, 0.0, 0.0, 1.0005], (3, 1))
    traj = PoseTrajectory(t, p, q, name="x")
    np.testing.assert_allclose(np.linalg.norm(traj.quaternions, axis=1), 1.0, atol=1e-15)
    t[0] = -5.0
    assert traj.t[0] == 0.0
    with pytest.raises(ValueError):
        traj.t[0] = 1.0  # read-only
    assert (traj.n, traj.duration, traj.name) == (3, 3.0, "x")


@pytest.mark.parametrize(
    ("t", "p", "q"),
    [
        ([0.0, 0.0], np.zeros((2, 3)), np.tile([0, 0, 0, 1.0], (2, 1))),
        ([0.0, 1.0], np.zeros((2, 2)), np.tile([0, 0, 0, 1.0], (2, 1))),
        ([0.0, 1.0], np.zeros((2, 3)), np.tile([0, 0, 0, 1.1], (2, 1))),
        ([0.0, np.nan], np.zeros((2, 3)), np.tile([0, 0, 0, 1.0], (2, 1))),
        ([], np.zeros((0, 3)), np.zeros((0, 4))),
    ],
)
def test_construction_rejects_bad_arrays(t: list, p: np.ndarray, q: np.ndarray) -> None:
    with pytest.raises(ValueError):
        PoseTrajectory(np.array(t), p, q)


def test_properties() -> None:
    t = np.linspace(0.0, 2.0, 21)
    p = np.column_stack([0.3 * t, 0.4 * t, np.zeros_like(t)])  # 0.5 m/s
    q = np.tile([1.0, 0.0, 0.0, 0.0], (21, 1))
    traj = PoseTrajectory(t, p, q)
    assert traj.path_length == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(traj.tool_speed(), 0.5, atol=1e-12)
    T = traj.matrices()
    assert T.shape == (21, 4, 4)
    np.testing.assert_allclose(T[:, :3, :3], quat_to_matrix(q))
    np.testing.assert_array_equal(T[:, :3, 3], p)
    moved = traj.translated([1.0, 2.0, 3.0])
    np.testing.assert_allclose(moved.positions, p + np.array([1.0, 2.0, 3.0]))
    np.testing.assert_array_equal(moved.quaternions, traj.quaternions)
    np.testing.assert_array_equal(moved.t, traj.t)


def test_tum_round_trip_is_exact(tmp_path: Path) -> None:
    rng = np.random.default_rng(0)
    traj = _random_traj(rng, 50, name="round trip")
    f = tmp_path / "traj.tum"
    write_tum(traj, f)
    back = read_tum(f)
    np.testing.assert_array_equal(back.t, traj.t)
    np.testing.assert_array_equal(back.positions, traj.positions)
    np.testing.assert_array_equal(back.quaternions, traj.quaternions)
    assert back.name == "traj.tum"
    assert read_tum(f, name="n").name == "n"
    assert [p.name for p in tmp_path.iterdir()] == ["traj.tum"]


@settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(2, 10))
def test_property_tum_round_trip(tmp_path: Path, seed: int, n: int) -> None:
    traj = _random_traj(np.random.default_rng(seed), n)
    f = tmp_path / "p.tum"
    write_tum(traj, f)
    back = read_tum(f)
    for a, b in ((back.t, traj.t), (back.positions, traj.positions)):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(back.quaternions, traj.quaternions)


def test_read_skips_comments_and_blank_lines(tmp_path: Path) -> None:
    f = tmp_path / "c.tum"
    f.write_text("# header\n\n  \n0.0 1 2 3 0 0 0 1\n   # indented comment\n0.5\t1 2 3 0 0 1 0\r\n")
    traj = read_tum(f)
    np.testing.assert_array_equal(traj.t, [0.0, 0.5])
    np.testing.assert_array_equal(traj.quaternions[1], [0, 0, 1, 0])


@pytest.mark.parametrize(
    ("body", "line", "phrase"),
    [
        (
            f"# c\n{GOOD_LINE}\n1.0 0 0 0 0\n",
            3,
            "expected 8 columns (t tx ty tz qx qy qz qw), got 5",
        ),
        (f"{GOOD_LINE}\n1.0 0 0 0 0 0 0 1 9\n", 2, "got 9"),
        (f"{GOOD_LINE}\n\n1.0 0 abc 0 0 0 0 1\n", 3, "non-numeric value 'abc' in column ty"),
        (f"{GOOD_LINE}\n1.0 0 0 nan 0 0 0 1\n", 2, "non-finite value 'nan' in column tz"),
        (f"{GOOD_LINE}\n1.0 0 0 0 0 0 0 inf\n", 2, "non-finite"),
        (f"{GOOD_LINE}\n1.0 {GOOD_LINE[4:]}\n1.0 {GOOD_LINE[4:]}\n", 3, "not greater"),
        (f"{GOOD_LINE}\n-1.0 {GOOD_LINE[4:]}\n", 2, "not greater"),
        (f"{GOOD_LINE}\n# x\n1.0 0 0 0 0 0 0 1.01\n", 3, "norm 1.01"),
        ("0.0 0 0 0 0 0 0 0\n1.0 0 0 0 0 0 0 1\n", 1, "norm 0"),
    ],
)
def test_malformed_tum_names_file_and_line(
    tmp_path: Path, body: str, line: int, phrase: str
) -> None:
    f = tmp_path / "bad.tum"
    f.write_text(body)
    with pytest.raises(InputError) as info:
        read_tum(f)
    assert info.value.line == line
    assert info.value.path == f
    assert str(info.value).startswith(f"{f}:{line}: ")
    assert phrase in str(info.value)


@pytest.mark.parametrize("body", ["", "# only a comment\n", f"{GOOD_LINE}\n"])
def test_fewer_than_two_poses(tmp_path: Path, body: str) -> None:
    f = tmp_path / "short.tum"
    f.write_text(body)
    with pytest.raises(InputError, match="at least 2 poses") as info:
        read_tum(f)
    assert str(info.value).startswith(f"{f}: ")


def test_missing_file_and_directory(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="not found") as info:
        read_tum(tmp_path / "nope.tum")
    assert str(tmp_path / "nope.tum") in str(info.value)
    with pytest.raises(InputError, match="directory"):
        read_tum(tmp_path)


def _two_pose_traj() -> PoseTrajectory:
    return PoseTrajectory([0.0, 1.0], np.zeros((2, 3)), np.tile([0, 0, 0, 1.0], (2, 1)))


@pytest.mark.parametrize("failing", ["replace", "fsync"])
def test_write_tum_leaves_no_file_on_failure(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, failing: str
) -> None:
    def boom(*args: object) -> None:
        raise OSError("disk full")

    monkeypatch.setattr(trajectory_module.os, failing, boom)
    with pytest.raises(OSError, match="disk full"):
        write_tum(_two_pose_traj(), tmp_path / "out.tum")
    assert list(tmp_path.iterdir()) == []


def test_write_tum_failure_keeps_existing_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    f = tmp_path / "out.tum"
    f.write_text("old\n")

    def boom(*args: object) -> None:
        raise OSError("nope")

    monkeypatch.setattr(trajectory_module.os, "replace", boom)
    with pytest.raises(OSError):
        write_tum(_two_pose_traj(), f)
    assert f.read_text() == "old\n"
    assert list(tmp_path.iterdir()) == [f]


def test_write_tum_overwrites_and_rejects_missing_folder(tmp_path: Path) -> None:
    f = tmp_path / "out.tum"
    f.write_text("old\n")
    write_tum(_two_pose_traj(), f)
    assert read_tum(f).n == 2
    with pytest.raises(InputError, match="folder does not exist"):
        write_tum(_two_pose_traj(), tmp_path / "missing" / "out.tum")

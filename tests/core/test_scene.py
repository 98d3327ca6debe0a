"""Tests for airis.core.scene: YAML errors, exact distances, the walking trajectory."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from airis.core.scene import (
    Box,
    Cylinder,
    Mover,
    Scene,
    WalkParams,
    load_scene,
    walking_trajectory,
)
from airis.core.trajectory import PoseTrajectory, write_tum
from airis.errors import InputError

TRAJ = "trajectory: {waypoints: [[0, 0], [10, 0]], speed: 1.0}\n"


def _write(tmp_path: Path, text: str, name: str = "scene.yaml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


# --------------------------------------------------------------------------- YAML errors


@pytest.mark.parametrize(
    ("body", "expect", "line"),
    [
        (
            "boxes:\n  - {center: [0, 5, 0], size: [1, 1, 1]}\n  - {center: [0, 5, 0]}\n",
            "boxes[1]: missing 'size'",
            3,
        ),
        ("cylinders:\n  - {base: [0, 5, 0], radius: -1, height: 2}\n", "cylinders[0]: radius", 2),
        ("boxes:\n  - {center: [0, a, 0], size: [1, 1, 1]}\n", "boxes[0]: 'center' must", 2),
        ("boxes:\n  - {center: [0, 0], size: [1, 1, 1]}\n", "boxes[0]: 'center' must", 2),
        ("boxes:\n  - {center: [0, 5, 0], size: [1, 0, 1]}\n", "boxes[0]: 'size' must be pos", 2),
        ("boxes:\n  - {center: [0, 5, 0], size: [1, 1, 1], colour: red}\n", "unknown key", 2),
        ("walls: []\n", "unknown key 'walls'", 1),
        ("movers:\n  - {radius: 0.3, height: 1.7, path: [[0, 5]], speed: 1}\n", "movers[0]", 2),
        ("movers:\n  - {radius: 0.3, height: 1.7, path: [[0, 5], [1, 5]]}\n", "missing 'speed'", 2),
        ("gps: {origin_lla: [100, 0, 0]}\n", "gps: origin_lla", 1),
        ("meshes:\n  - {file: nothing.stl}\n", "file not found", None),
    ],
)
def test_malformed_entries_give_one_input_error(tmp_path, body, expect, line):
    path = _write(tmp_path, body + TRAJ)
    with pytest.raises(InputError) as err:
        load_scene(path)
    assert expect in str(err.value)
    if line is not None:
        assert err.value.path == path
        assert err.value.line == line


def test_bad_trajectory_entries(tmp_path):
    with pytest.raises(InputError, match="missing 'trajectory'"):
        load_scene(_write(tmp_path, "boxes: []\n"))
    bad = "trajectory: {waypoints: [[0, 0], [10, 0]], speed: -1}\n"
    with pytest.raises(InputError, match="trajectory: speed must be a positive"):
        load_scene(_write(tmp_path, bad))
    bad = "trajectory: {waypoints: [[0, 0], [10, 0]], speed: 1, hop: 2}\n"
    with pytest.raises(InputError, match="unknown key 'hop'"):
        load_scene(_write(tmp_path, bad))
    with pytest.raises(InputError, match="unknown scene"):
        load_scene("atrium")


def test_tum_below_50_hz_is_refused_and_above_is_read(tmp_path):
    def tum(rate: float, name: str) -> None:
        t = np.arange(0.0, 3.0, 1.0 / rate)
        p = np.column_stack([t, np.zeros_like(t), np.full_like(t, 1.9)])
        q = np.tile([0.0, 0.0, 0.0, 1.0], (len(t), 1))
        write_tum(PoseTrajectory(t, p, q), tmp_path / name)

    tum(20.0, "slow.tum")
    with pytest.raises(InputError, match=r"20 Hz, need >= 50 Hz") as err:
        load_scene(_write(tmp_path, "trajectory: {tum: slow.tum}\n"))
    assert err.value.path == tmp_path / "slow.tum"
    tum(100.0, "fast.tum")
    scene = load_scene(_write(tmp_path, "trajectory: {tum: fast.tum}\n"))
    assert scene.trajectory.n == 300


def test_trajectory_through_a_solid_names_the_box(tmp_path):
    body = (
        "boxes:\n  - {center: [0, 5, 0], size: [1, 1, 1]}\n"
        "  - {center: [4, 0, 1.9], size: [0.5, 3, 0.5]}\n"
    )
    with pytest.raises(InputError) as err:
        load_scene(_write(tmp_path, body + TRAJ))
    msg = str(err.value)
    assert "trajectory enters a solid at t = " in msg and "(boxes[1])" in msg
    # the L1 clearance ball (0.2 m) reaches the box face at x = 3.75 - 0.2 = 3.55 m
    t_hit = float(msg.split("t = ")[1].split(" s")[0])
    traj = walking_trajectory([[0, 0], [10, 0]], WalkParams(speed=1.0))
    x_at = np.interp(t_hit, traj.t, traj.positions[:, 0])
    assert 3.55 - 1e-3 < x_at <= 3.55 + 0.006  # first 5 ms sample past it, t to 1 ms


# --------------------------------------------------------------------------- distances


def _box_surface(box: Box, h: float) -> np.ndarray:
    half = 0.5 * box.size
    pts = []
    for axis in range(3):
        u, v = [k for k in range(3) if k != axis]
        gu = np.arange(-half[u], half[u] + 1e-12, h)
        gv = np.arange(-half[v], half[v] + 1e-12, h)
        U, V = np.meshgrid(gu, gv, indexing="ij")
        for sign in (-1, 1):
            q = np.zeros((U.size, 3))
            q[:, u], q[:, v], q[:, axis] = U.ravel(), V.ravel(), sign * half[axis]
            pts.append(q)
    return np.vstack(pts) @ box.R.T + box.center


def _brute(points: np.ndarray, surface: np.ndarray) -> np.ndarray:
    from scipy.spatial import cKDTree

    return cKDTree(surface).query(points)[0]


def test_box_distance_matches_surface_sampling():
    rng = np.random.default_rng(0)
    box = Box.from_rpy([1.0, -2.0, 0.5], [2.0, 1.0, 0.6], [20.0, -35.0, 60.0])
    h = 0.004
    surf = _box_surface(box, h)
    pts = box.center + rng.uniform(-2.0, 2.0, (400, 3))
    scene = Scene(boxes=(box,))
    d = scene.distance(pts)
    ref = _brute(pts, surf)
    assert np.all(d <= ref + 1e-9)  # the samples lie on the surface
    assert np.all(ref - d < h)  # and are dense enough
    inside = scene.inside_solid(pts)
    local = np.abs((pts - box.center) @ box.R)
    assert np.array_equal(inside, np.all(local < 0.5 * box.size, axis=1))
    assert inside.any() and (~inside).any()


def test_cylinder_distance_matches_surface_sampling():
    rng = np.random.default_rng(1)
    cyl = Cylinder([0.5, 1.0, -0.3], 0.4, 1.2)
    n_a, h = 2000, 0.002
    ang = np.linspace(0, 2 * np.pi, n_a, endpoint=False)
    zs = np.arange(0, cyl.height + 1e-12, h)
    A, Z = np.meshgrid(ang, zs, indexing="ij")
    side = np.column_stack(
        [cyl.radius * np.cos(A.ravel()), cyl.radius * np.sin(A.ravel()), Z.ravel()]
    )
    rs = np.arange(0, cyl.radius + 1e-12, h)
    R, A2 = np.meshgrid(rs, ang[::4], indexing="ij")
    disc = np.column_stack([R.ravel() * np.cos(A2.ravel()), R.ravel() * np.sin(A2.ravel())])
    caps = [np.column_stack([disc, np.full(len(disc), z)]) for z in (0.0, cyl.height)]
    surf = np.vstack([side, *caps]) + cyl.base
    pts = cyl.base + np.array([0, 0, 0.6]) + rng.uniform(-1.0, 1.0, (400, 3))
    scene = Scene(cylinders=(cyl,))
    d = scene.distance(pts)
    ref = _brute(pts, surf)
    assert np.all(d <= ref + 1e-9)
    assert np.all(ref - d < 0.003)
    rel = pts - cyl.base
    inside = (np.hypot(rel[:, 0], rel[:, 1]) < cyl.radius) & (rel[:, 2] > 0) & (rel[:, 2] < 1.2)
    assert np.array_equal(scene.inside_solid(pts), inside)


def test_mover_positions_loop_and_ping_pong():
    loop = Mover(0.25, 1.75, [[0, 0], [4, 0], [4, 3]], 1.0, loop=True)  # closed: 4 + 3 + 5 = 12 m
    assert loop.length == pytest.approx(12.0)
    np.testing.assert_allclose(loop.position(5.0), [4, 1, 0])
    np.testing.assert_allclose(loop.position(9.5), [4 - 0.8 * 2.5, 3 - 0.6 * 2.5, 0])
    np.testing.assert_allclose(loop.position(12.0 + 2.0), [2, 0, 0])
    pp = Mover(0.25, 1.75, [[0, 0, 1], [4, 0, 1]], 2.0, loop=False)
    np.testing.assert_allclose(
        pp.position(np.array([1.0, 3.0, 4.5])), [[2, 0, 1], [2, 0, 1], [1, 0, 1]]
    )
    scene = Scene(movers=(loop, pp))
    np.testing.assert_allclose(scene.mover_positions(1.0), [[1, 0, 0], [2, 0, 1]])
    # distance to a mover follows it in time: 1 m beside the base at t = 5
    np.testing.assert_allclose(Scene(movers=(loop,)).distance([[5.25, 1.0, 1.0]], 5.0), [1.0])


def test_mesh_scene_from_stl(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    trimesh.creation.box(extents=(1.0, 2.0, 0.5)).export(tmp_path / "block.stl")
    body = (
        "meshes:\n  - {file: block.stl, xyz: [5, 3, 1], rpy_deg: [0, 0, 90]}\n"
        "trajectory: {waypoints: [[0, 0], [10, 0]], speed: 1.0}\n"
    )
    scene = load_scene(_write(tmp_path, body))
    ref = Scene(boxes=(Box.from_rpy([5, 3, 1], [1.0, 2.0, 0.5], [0, 0, 90]),))
    rng = np.random.default_rng(2)
    pts = np.array([5, 3, 1]) + rng.uniform(-2, 2, (200, 3))
    np.testing.assert_allclose(scene.distance(pts), ref.distance(pts), atol=1e-9)
    np.testing.assert_array_equal(scene.inside_solid(pts), ref.inside_solid(pts))
    assert scene.primitive_name(0) == "meshes[0]"
    (tmp_path / "junk.stl").write_text("solid nothing\n garbage\n")
    bad = body.replace("block.stl", "junk.stl")
    with pytest.raises(InputError, match=r"junk\.stl"):
        load_scene(_write(tmp_path, bad, "bad.yaml"))


# --------------------------------------------------------------------------- the walk


def _rates(traj: PoseTrajectory):
    dt = float(np.median(np.diff(traj.t)))
    p = traj.positions
    v = np.diff(p, axis=0) / dt
    acc = np.diff(p, 2, axis=0) / dt**2
    jerk = np.diff(p, 3, axis=0) / dt**3
    R = Rotation.from_quat(traj.quaternions)
    w = (R[:-1].inv() * R[1:]).as_rotvec() / dt
    alpha = np.diff(w, axis=0) / dt
    return dt, v, acc, jerk, w, alpha


@pytest.mark.parametrize("name", ["corridor", "stairs", "street"])
def test_shipped_scene_trajectories_are_smooth_closed_and_clear(name):
    scene = load_scene(name)
    traj = scene.trajectory
    scene.check_trajectory(traj, clearance=0.2)
    np.testing.assert_allclose(traj.positions[-1], traj.positions[0], atol=1e-6)
    dt, _, acc, jerk, w, alpha = _rates(traj)
    assert dt == pytest.approx(1.0 / 200.0)
    # C2: a jump of 15 mm/s in velocity would read as an acceleration > 3 m/s^2, a jump of
    # 0.4 m/s^2 in acceleration as a jerk > 80 m/s^3 (finite differences over 5 ms)
    assert np.abs(acc).max() < 3.0
    assert np.abs(jerk).max() < 80.0
    # the yaw rate stays below turn_rate_deg (90 deg/s) plus the sway's roll rate
    assert np.abs(w).max() < math.radians(90.0) + math.radians(1.5) * math.pi * 1.8
    assert np.abs(alpha).max() < 10.0
    # 2 s standstill at both ends, with exactly zero motion
    for part in (traj.t <= 2.0, traj.t >= traj.t[-1] - 2.0):
        assert part.sum() == 401
        assert np.all(traj.positions[part] == traj.positions[part][0])
        assert np.all(traj.quaternions[part] == traj.quaternions[part][0])


def test_corridor_lap_length_and_duration():
    traj = load_scene("corridor").trajectory
    # standstills + lap at 1.2 m/s + one ramp + four 90 deg turns at 90 deg/s (1 s each)
    assert traj.duration == pytest.approx(2 * 2.0 + 120.0 / 1.2 + 1.0 + 4 * 1.0, abs=0.006)
    horiz = np.sum(np.linalg.norm(np.diff(traj.positions[:, :2], axis=0), axis=1))
    # the four rounded corners cut (4 - pi) ... a little: between 119 and 120 m
    assert 119.0 < horiz < 120.0
    _, v, *_ = _rates(traj)
    speed = np.linalg.norm(v[:, :2], axis=1)
    assert speed.max() == pytest.approx(1.2, abs=2e-3)
    mid = (traj.t[:-1] > 10) & (traj.t[:-1] < 20)  # straight, cruising
    np.testing.assert_allclose(speed[mid], 1.2, atol=1e-6)


def test_bounce_and_sway_amplitudes_and_frequencies():
    params = WalkParams(speed=1.2, bounce_m=0.02, bounce_hz=1.8, sway_deg=1.5)
    traj = walking_trajectory([[0, 0], [40, 0]], params)
    cruise = (traj.t > 5.0) & (traj.t < 30.0)
    z = traj.positions[cruise, 2] - 1.9
    assert z.max() - z.min() == pytest.approx(0.02, abs=1e-5)  # peak to peak
    roll, pitch, yaw = Rotation.from_quat(traj.quaternions[cruise]).as_euler("xyz").T
    assert np.degrees(np.abs(roll).max()) == pytest.approx(1.5, abs=1e-3)
    np.testing.assert_allclose(pitch, 0.0, atol=1e-12)
    np.testing.assert_allclose(yaw, 0.0, atol=1e-12)

    def freq(x, t):
        up = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
        return (len(up) - 1) / (t[up[-1]] - t[up[0]])

    tc = traj.t[cruise]
    assert freq(z, tc) == pytest.approx(1.8, rel=1e-3)
    assert freq(roll, tc) == pytest.approx(0.9, rel=1e-3)
    # fades in: no bounce at the start of the ramp
    assert abs(traj.positions[np.searchsorted(traj.t, 2.05), 2] - 1.9) < 1e-5


def test_walk_heading_follows_corners_and_floor_height():
    traj = walking_trajectory(
        [[0, 0, 0], [5, 0, 0], [5, 5, 1.0]], WalkParams(speed=1.0, bounce_m=0, sway_deg=0)
    )
    yaw = Rotation.from_quat(traj.quaternions).as_euler("xyz")[:, 2]
    assert yaw[0] == pytest.approx(0.0) and yaw[-1] == pytest.approx(math.pi / 2)
    np.testing.assert_allclose(traj.positions[-1], [5, 5, 2.9], atol=1e-12)
    with pytest.raises(ValueError, match="180"):
        walking_trajectory([[0, 0], [5, 0], [0, 0.1]], WalkParams(speed=1.0))

"""Tests of airis.service_robot.pursuit_peer (the A* + pure pursuit navigation peer).

References: an own closed loop (exact SE(2) integration of the commands, noisy lidar
casts) checked by the independent footprint check, the replanning clock, and
hand-built maps where the route is known (a wall with a gap, an enclosed goal).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from airis.core.lidar2d import cast, scan_points
from airis.core.occupancy_grid import grid_from_rectangles
from airis.errors import InputError
from airis.service_robot.footprint import clearance
from airis.service_robot.navigator import Navigator
from airis.service_robot.omni_base import integrate
from airis.service_robot.pursuit_peer import PursuitParams, PursuitPeer
from airis.service_robot.world import load_world

DT = 0.1


def _drive(peer, grid, start, goal, circles=None, t_max=90.0, seed=0):
    """Close the loop at 10 Hz; returns (last command, time, poses, min clearance)."""
    rng = np.random.default_rng(seed)
    pose = np.asarray(start, float)
    peer.reset(pose, np.asarray(goal, float))
    t, poses, min_clear = 0.0, [pose], math.inf
    while t < t_max:
        scan = cast(grid, pose, circles=circles, rng=rng)
        cmd = peer.command(t, pose, scan, scan_points(scan, pose))
        if cmd.status != "moving":
            return cmd, t, np.array(poses), min_clear
        pose = integrate(pose, cmd.velocity, DT)
        t += DT
        poses.append(pose)
        min_clear = min(min_clear, clearance(pose, grid, circles))
    return cmd, t, np.array(poses), min_clear


@pytest.fixture(scope="module")
def apartment():
    return load_world("apartment")


@pytest.mark.parametrize(("a", "b"), [("kitchen_table", "bed"), ("bathroom_sink", "sofa")])
def test_arrives_between_rooms_without_collision(apartment, a, b):
    grid = apartment.grid
    start, goal = np.array(apartment.place(a).pose), np.array(apartment.place(b).pose[:2])
    peer: Navigator = PursuitPeer(grid)
    cmd, t, poses, min_clear = _drive(peer, grid, start, goal)
    assert cmd.status == "arrived", cmd.reason
    assert np.hypot(*(poses[-1, :2] - goal)) <= 0.10
    assert min_clear > 0.0  # the independent footprint check
    assert apartment.room_at(poses[0, :2]) != apartment.room_at(poses[-1, :2])
    steps = np.hypot(*np.diff(poses[:, :2], axis=0).T)
    assert steps.max() <= 0.5 * DT + 1e-12  # v_max
    # 2 Hz replanning: one plan per 0.5 s (plus immediate ones when blocked: none here)
    assert abs(peer.plans - (math.floor(t / 0.5 + 1e-9) + 1)) <= 2
    # yaw follows the motion direction (omega limited)
    heading = np.arctan2(*np.diff(poses[-15:, :2], axis=0).T[::-1])
    err = np.angle(np.exp(1j * (poses[-15:-1, 2] - heading)))
    assert np.median(np.abs(err)) < 0.5


def _gap_map():
    # a 6 x 4 m room split by a wall at x = 2.9..3.1 with a 1.2 m gap at y = 2.6..3.8
    walls = [(0.0, 0.0, 6.0, 0.1), (0.0, 3.9, 6.0, 4.0), (0.0, 0.0, 0.1, 4.0),
             (5.9, 0.0, 6.0, 4.0), (2.9, 0.0, 3.1, 2.6)]  # fmt: skip
    return grid_from_rectangles((6.0, 4.0), 0.05, walls)


def test_path_avoids_inflated_obstacles_and_person():
    grid = _gap_map()
    peer = PursuitPeer(grid)
    pose = np.array([1.0, 1.0, 0.0])
    scan = cast(grid, pose)
    peer.reset(pose, np.array([5.0, 1.0]))
    assert peer.command(0.0, pose, scan, scan_points(scan, pose)).status == "moving"
    path = peer.path
    np.testing.assert_allclose(path[0], pose[:2])
    np.testing.assert_allclose(path[-1], [5.0, 1.0])
    through = path[(path[:, 0] > 2.9) & (path[:, 0] < 3.1)]
    assert len(through) and np.all(through[:, 1] >= 2.6 + 0.27)  # through the gap
    # a person appears on the path: the next command replans at once (before 0.5 s)
    k = np.flatnonzero(path[:, 0] >= 2.0)[0]  # the path's point at x = 2
    y = np.interp(2.0, path[k - 1 : k + 1, 0], path[k - 1 : k + 1, 1])
    person = np.array([[2.0, y, 0.25]])
    scan = cast(grid, pose, circles=person)
    plans = peer.plans
    peer.command(0.1, pose, scan, scan_points(scan, pose))
    assert peer.plans == plans + 1
    hits = scan_points(scan, pose)
    hits = hits[np.hypot(*(hits - person[0, :2]).T) < 0.3]
    assert len(hits)
    p = peer.path
    dense = np.vstack([np.linspace(p[i], p[i + 1], 50) for i in range(len(p) - 1)])
    d = np.hypot(*(dense[:, None, :] - hits[None, :, :]).transpose(2, 0, 1))
    assert d.min() >= 0.27  # the new path keeps the robot's radius off the person's hits
    # the loop gets there around the (standing) person without touching it
    cmd, _, _, min_clear = _drive(PursuitPeer(grid), grid, pose, [5.0, 1.0], circles=person)
    assert cmd.status == "arrived" and min_clear > 0.0


def test_fails_when_no_path():
    grid = _gap_map()
    closed = grid_from_rectangles((6.0, 4.0), 0.05, [(0.0, 0.0, 6.0, 0.1), (2.9, 0.0, 3.1, 4.0)])
    peer = PursuitPeer(closed, max_failures=4)
    cmd, t, poses, _ = _drive(peer, closed, [1.0, 1.0, 0.0], [5.0, 1.0], t_max=10.0)
    assert cmd.status == "failed" and "no path" in cmd.reason
    assert t == pytest.approx(1.5)  # plans at 0, 0.5, 1.0, 1.5 s
    np.testing.assert_allclose(poses[-1], poses[0])  # it waited in place
    assert grid.shape == closed.shape


def test_keep_yaw_and_body_frame():
    grid = _gap_map()
    peer = PursuitPeer(grid, yaw_mode="keep")
    pose = np.array([1.0, 1.0, math.pi / 2])
    peer.reset(pose, np.array([2.2, 1.0]))
    scan = cast(grid, pose)
    v = peer.command(0.0, pose, scan, scan_points(scan, pose)).velocity
    # the goal lies east; facing north, that is the body's -y
    assert v[0] == pytest.approx(0.0, abs=1e-9) and v[1] < 0.0 and v[2] == pytest.approx(0.0)
    cmd, _, poses, _ = _drive(peer, grid, pose, [2.2, 1.0])
    assert cmd.status == "arrived"
    np.testing.assert_allclose(poses[:, 2], math.pi / 2, atol=1e-9)


def test_arrived_within_tolerance():
    grid = _gap_map()
    peer = PursuitPeer(grid)
    pose = np.array([1.0, 1.0, 0.0])
    peer.reset(pose, np.array([1.09, 1.0]))
    scan = cast(grid, pose)
    cmd = peer.command(0.0, pose, scan, scan_points(scan, pose))
    assert cmd.status == "arrived" and not cmd.velocity.any()


def test_params():
    assert PursuitPeer(_gap_map(), lookahead=0.8).params.lookahead == 0.8
    assert PursuitParams().replan_hz == 2.0
    with pytest.raises(InputError, match="v_max"):
        PursuitParams(v_max=-1.0)
    with pytest.raises(InputError, match="yaw_mode"):
        PursuitParams(yaw_mode="spin")
    with pytest.raises(InputError, match="v_min"):
        PursuitParams(v_min=0.6)
    with pytest.raises(TypeError, match="unknown PursuitPeer option"):
        PursuitPeer(_gap_map(), speed=1.0)

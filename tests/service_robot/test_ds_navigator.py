"""Tests of the DS navigator (paper 03, Eqs. 1-5 with a global A* carrot)."""

import math

import numpy as np
import pytest

from airis.core.lidar2d import cast, scan_points
from airis.core.occupancy_grid import grid_from_rectangles
from airis.errors import InputError
from airis.service_robot.ds_navigator import DSNavigator, NavigatorParams
from airis.service_robot.simulation import SimParams, simulate


def _u_trap():
    """A U open toward the start, the goal behind its bottom (8 x 6 m)."""
    walls = [(4.4, 1.6, 4.6, 4.4), (3.0, 1.6, 4.6, 1.8), (3.0, 4.2, 4.6, 4.4)]
    return grid_from_rectangles((8.0, 6.0), 0.05, walls)


def _command(nav, pose, goal, t=0.0):
    grid = nav.grid
    pose = np.asarray(pose, float)
    if t == 0.0:
        nav.reset(pose, np.asarray(goal, float))
    scan = cast(grid, pose)
    return nav.command(t, pose, scan, scan_points(scan, pose))


def test_command_is_the_body_frame_velocity():
    grid = grid_from_rectangles((6.0, 6.0), 0.05, [])
    nav = DSNavigator(grid, mode="ds")
    cmd = _command(nav, (1.0, 3.0, math.pi / 2), (5.0, 3.0))
    # travel +x in the world with the yaw at +90° is body -y (90° off the yaw: within
    # the lidar's view, so the view factor lets it move)
    vx, vy, w = cmd.velocity
    assert cmd.status == "moving"
    assert vy < 0.0 and abs(vx) < 1e-9 and w < 0.0  # yaw turns toward +x (clockwise)


def test_arrived_and_failed():
    grid = grid_from_rectangles(
        (6.0, 6.0),
        0.05,
        [(3.5, 2.5, 4.5, 2.6), (3.5, 3.4, 4.5, 3.5), (3.5, 2.5, 3.6, 3.5), (4.4, 2.5, 4.5, 3.5)],
    )
    nav = DSNavigator(grid)
    assert _command(nav, (1.0, 1.0, 0.0), (1.05, 1.0)).status == "arrived"
    cmd = _command(nav, (1.0, 1.0, 0.0), (4.0, 3.0))  # inside a closed box
    assert cmd.status == "failed" and "no route" in cmd.reason
    with pytest.raises(InputError):
        NavigatorParams(obstacles="rays")


def test_ds_alone_is_trapped_where_ds_global_succeeds():
    grid = _u_trap()
    sim = SimParams(time_limit=60.0)
    nav = NavigatorParams(give_up_time=12.0)
    start, goal = (1.5, 3.0, 0.0), (6.5, 3.0)
    rec_ds = simulate(grid, DSNavigator(grid, mode="ds", nav=nav), start, goal, params=sim)
    rec_g = simulate(grid, DSNavigator(grid, mode="ds+global", nav=nav), start, goal,
                     params=sim)  # fmt: skip
    assert not rec_ds.success and not rec_ds.collided
    traj = np.array(rec_ds.trajectory)
    assert traj[-1, 1] < 4.4  # still in front of the U's bottom (the local minimum)
    assert rec_g.success and not rec_g.collided
    assert rec_g.min_clearance_m > 0.0


def test_replans_around_an_unmapped_obstacle():
    known = grid_from_rectangles((8.0, 4.0), 0.05, [])
    # the true world has a box the map does not: the robot sees it and replans
    world = grid_from_rectangles((8.0, 4.0), 0.05, [(3.6, 1.2, 4.4, 2.8)])
    nav = DSNavigator(known)
    rec = simulate(world, nav, (1.0, 2.0, 0.0), (7.0, 2.0), params=SimParams(time_limit=60))
    assert rec.success and not rec.collided
    assert nav.replans >= 1


def test_nearest_feasible_matches_a_brute_force_search():
    from airis.service_robot.ds_navigator import _nearest_feasible

    rng = np.random.default_rng(4)
    g = np.linspace(-1.0, 1.0, 401)
    ux, uy = np.meshgrid(g, g)
    grid_u = np.column_stack((ux.ravel(), uy.ravel()))
    for _ in range(30):
        m = int(rng.integers(1, 6))
        ang = rng.uniform(-math.pi, math.pi, m)
        n = np.column_stack((np.cos(ang), np.sin(ang)))
        a = rng.uniform(0.0, 0.4, m)  # the origin is always feasible
        u0 = rng.uniform(-0.6, 0.6, 2)
        got = _nearest_feasible(u0, n, a)
        assert got is not None and (n @ got <= a + 1e-9).all()
        ok = (grid_u @ n.T <= a + 1e-12).all(axis=1)
        best = np.hypot(*(grid_u[ok] - u0).T).min()
        assert np.hypot(*(got - u0)) <= best + 1e-12
        assert np.hypot(*(got - u0)) >= best - 0.5 * (g[1] - g[0]) * math.sqrt(2) - 1e-12
    # infeasible bounds: None
    assert _nearest_feasible(np.zeros(2), np.array([[1.0, 0.0], [-1.0, 0.0]]),
                             np.array([-0.1, -0.1])) is None  # fmt: skip


def test_the_guard_keeps_the_exact_wall_clearance():
    from airis.service_robot.footprint import clearance as octagon_clearance
    from airis.service_robot.omni_base import integrate

    grid = grid_from_rectangles((4.0, 4.0), 0.05, [(2.0, 0.0, 2.2, 4.0)])
    nav = DSNavigator(grid)
    rng = np.random.default_rng(2)
    for _ in range(20):
        pose = np.array([rng.uniform(1.6, 1.72), rng.uniform(1.0, 3.0), rng.uniform(-3, 3)])
        cmd = np.array([*rng.uniform(-0.8, 0.8, 2), rng.uniform(-1.5, 1.5)])
        out = nav._guard(pose, cmd, 0.1)
        assert out[2] == cmd[2]
        before = 2.0 - pose[0] - nav.params.robot_radius  # the disc's gap to the wall face
        for tau in np.linspace(0.0, 0.1, 11):
            p = integrate(pose, out, float(tau))
            gap = 2.0 - p[0] - nav.params.robot_radius
            assert gap >= min(before, nav.nav.wall_margin) - 2e-3  # between the samples
            assert octagon_clearance(p, grid) > 0.0


def test_a_waiting_person_is_evaded_and_waited_for_before_the_route_goes_around():
    from airis.service_robot.route import blocked

    grid = grid_from_rectangles((8.0, 4.0), 0.05, [])
    person = np.array([[3.0, 2.0, 0.25]])
    nav = DSNavigator(grid, nav=NavigatorParams(person_wait=3.0, stuck_time=100.0))
    pose = np.array([1.0, 2.0, 0.0])
    nav.reset(pose, np.array([7.0, 2.0]))
    r = nav.params.robot_radius
    for k in range(60):  # the robot is held in place; the person stands 2 m ahead
        t = 0.1 * k
        scan = cast(grid, pose, circles=person)
        nav.command(t, pose, scan, scan_points(scan, pose))
        through = blocked(nav.route, 0, person, r)
        if t < 2.9:
            assert through, t  # person-sized and lately seen: no detour yet
    assert not through  # standing for person_wait: the route goes around

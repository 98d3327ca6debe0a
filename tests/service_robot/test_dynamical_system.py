"""Tests of airis.service_robot.dynamical_system (paper 03, Sec. 2.2.3, Eqs. 1–5).

References: finite differences of Eq. 1 and Eq. 5, the closed-form solution of the target
attractor tan((φ − ψ)/2) = tan((φ0 − ψ)/2)·exp(−λ_tar t), hand-derived signs (a repeller
slightly left of the heading turns it right), Eq. 2/3 evaluated by hand, the exact speed
relaxation v = v_max(1 − exp(−c_v t)), and a closed loop on a lidar-scanned map checked
against the exact rectangle geometry (box corridor: reached; U-trap: the local minimum
the purely reactive controller cannot leave).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from airis.core.lidar2d import LidarModel, cast, scan_points
from airis.core.occupancy_grid import grid_from_rectangles
from airis.errors import InputError
from airis.service_robot.dynamical_system import (
    ROBOT_RADIUS,
    DSController,
    DSParams,
    Repellers,
    desired_speed,
    heading_rate,
    obstacle_force,
    repulsion_strength,
    repulsion_width,
    target_force,
    wrap_angle,
    yaw_rate,
)


def test_robot_radius_is_half_the_octagon_across_corners():
    assert ROBOT_RADIUS == pytest.approx(0.54 / 2)
    assert DSParams().robot_radius == ROBOT_RADIUS
    assert DSParams().obstacle_range == 1.5  # Sec. 2.2.3: "inside a 1.50 m radius"


def test_wrap_angle():
    a = np.array([0.0, math.pi, -math.pi, 3 * math.pi / 2, -7.0, 7.0])
    w = wrap_angle(a)
    assert np.all((w >= -math.pi) & (w < math.pi))
    assert np.allclose(np.cos(w), np.cos(a)) and np.allclose(np.sin(w), np.sin(a))
    assert wrap_angle(2 * math.pi + 0.25) == pytest.approx(0.25)


def test_obstacle_force_derivative_matches_finite_differences():
    rng = np.random.default_rng(0)
    phi = rng.uniform(-3.0, 3.0, 400)
    psi = rng.uniform(-3.0, 3.0, 400)
    lam = rng.uniform(0.1, 10.0, 400)
    sig = rng.uniform(0.1, 1.5, 400)
    u = wrap_angle(phi - psi)
    ok = np.abs(u) < math.pi - 1e-3  # away from the wrap's jump
    f, df = obstacle_force(phi, psi, lam, sig)
    h = 1e-6
    fd = (obstacle_force(phi + h, psi, lam, sig)[0] - obstacle_force(phi - h, psi, lam, sig)[0]) / (
        2 * h
    )
    assert np.allclose(df[ok], fd[ok], rtol=1e-6, atol=1e-7)
    # Eq. 1 written out independently
    assert np.allclose(f, lam * u * np.exp(-(u**2) / (2 * sig**2)))


def test_heading_rate_derivative_matches_finite_differences():
    rng = np.random.default_rng(1)
    rep = Repellers(
        psi=rng.uniform(-3, 3, 7),
        distance=rng.uniform(0.2, 1.5, 7),
        width=np.full(7, 0.2),
        sigma=rng.uniform(0.2, 0.8, 7),
        strength=rng.uniform(0.5, 8.0, 7),
    )
    for phi in rng.uniform(-3, 3, 50):
        df = heading_rate(phi, rep, 0.4, 1.5)[1]
        h = 1e-6
        fd = (heading_rate(phi + h, rep, 0.4, 1.5)[0] - heading_rate(phi - h, rep, 0.4, 1.5)[0]) / (
            2 * h
        )
        u = wrap_angle(phi - rep.psi)
        if np.all(np.abs(u) < math.pi - 1e-3):
            assert df == pytest.approx(fd, rel=1e-6, abs=1e-6)


def test_target_attractor_fixed_point_is_stable():
    lam, psi = 1.5, 0.7
    f, df = target_force(psi, psi, lam)
    assert f == 0.0 and df == pytest.approx(-lam) and df < 0
    f_r, df_r = target_force(psi + math.pi, psi, lam)  # the antipode repels
    assert abs(f_r) < 1e-12 and df_r > 0
    assert target_force(psi + 0.1, psi, lam)[0] < 0 < target_force(psi - 0.1, psi, lam)[0]


def test_heading_follows_the_closed_form_without_obstacles():
    params = DSParams(lambda_tar=1.5, max_heading_rate=100.0)
    ctrl = DSController(params)
    phi0, dt, steps = -2.0, 1e-3, 1500
    state = np.array([0.0, 0.0, phi0, 0.0])
    target = np.array([1e6, 0.0])  # ψ_tar stays 0 while the robot creeps
    for _ in range(steps):
        state = ctrl.step(state, np.zeros((0, 2)), target, dt).state
    t = dt * steps
    psi_tar = math.atan2(-state[1], 1e6 - state[0])
    exact = 2 * math.atan(math.tan((phi0 - psi_tar) / 2) * math.exp(-params.lambda_tar * t))
    assert state[2] - psi_tar == pytest.approx(exact, abs=2e-3)  # first-order in dt


def test_large_steps_are_stable():
    # dt·λ_tar = 3: explicit Euler would oscillate (|1 − 3| > 1), the linearly implicit rule
    # contracts |φ − ψ_tar| every step and keeps its sign near the fixed point
    ctrl = DSController(DSParams(max_heading_rate=1e3))
    state = np.array([0.0, 0.0, 1.2, 0.0])
    errs = []
    for _ in range(20):
        state = ctrl.step(state, np.zeros((0, 2)), [1e6, 0.0], 2.0).state
        errs.append(abs(state[2]))
    assert all(b < a for a, b in itertools.pairwise(errs[:9])) and errs[-1] < 1e-6
    near = ctrl.step([0.0, 0.0, 0.05, 0.0], np.zeros((0, 2)), [1e6, 0.0], 2.0).state[2]
    assert 0.0 < near < 0.05 / 3


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_obstacle_ahead_turns_the_heading_away(side):
    # one point 0.8 m ahead, slightly to the left (side=+1) or right; the target straight ahead
    ctrl = DSController()
    obs = np.array([[0.8, side * 0.05]])
    rep = ctrl.repellers((0.0, 0.0), obs)
    assert rep.psi.size == 1 and rep.strength[0] > ctrl.params.lambda_tar
    f = heading_rate(0.0, rep, 0.0, ctrl.params.lambda_tar)[0]
    assert np.sign(f) == -side  # turn right of an obstacle on the left, and vice versa
    # straight at it: φ = ψ_obs = ψ_tar is a fixed point made unstable by the repeller
    f0, df0 = heading_rate(0.0, ctrl.repellers((0, 0), [[0.8, 0.0]]), 0.0, 1.5)
    assert abs(f0) < 1e-12 and df0 > 0
    out = ctrl.step([0.0, 0.0, 0.0, 0.3], obs, [5.0, 0.0], 0.1)
    assert np.sign(out.state[2]) == -side


def test_eq2_and_eq3_by_hand():
    d, dtheta, r = 0.6, math.radians(10), 0.27
    team = repulsion_width(d, dtheta, r, "team")
    printed = repulsion_width(d, dtheta, r, "printed")
    assert team == pytest.approx(math.atan(math.tan(dtheta / 2) + r / (r + d)))
    assert printed == pytest.approx(math.atan(math.tan(dtheta / 2) + r / d))
    assert printed > team
    # at contact the printed form saturates at π/2, the team's stays bounded
    assert repulsion_width(0.0, dtheta, r, "printed") == pytest.approx(math.pi / 2)
    assert repulsion_width(0.0, dtheta, r, "team") == pytest.approx(
        math.atan(math.tan(dtheta / 2) + 1)
    )
    assert repulsion_strength(0.5, 10.0, 0.5) == pytest.approx(10 * math.exp(-1))
    with pytest.raises(InputError):
        repulsion_width(1.0, 0.1, 0.27, "paper")


def test_sigma_option_reaches_the_repellers():
    pts = np.array([[0.8, 0.0]])
    a = DSController(DSParams(sigma="team")).repellers((0, 0), pts)
    b = DSController(DSParams(sigma="printed")).repellers((0, 0), pts)
    assert b.sigma[0] > a.sigma[0] and a.strength[0] == b.strength[0]


def test_sector_binning_keeps_the_nearest_point_per_sector():
    ctrl = DSController(DSParams(delta_theta=math.radians(10)))
    # 50 points on a short arc in one sector (1° .. 9°), at distances 0.9 .. 1.4 m
    ang = np.radians(np.linspace(1, 9, 50))
    dist = np.linspace(1.4, 0.9, 50)
    pts = np.column_stack((dist * np.cos(ang), dist * np.sin(ang)))
    rep = ctrl.repellers((0, 0), pts)
    assert rep.psi.size == 1 and rep.distance[0] == pytest.approx(0.9)
    dense = ctrl.repellers((0, 0), np.repeat(pts, 5, axis=0))  # beam density changes nothing
    assert np.allclose(dense.strength, rep.strength)
    far = ctrl.repellers((0, 0), [[1.6, 0.0], [0.0, -2.0]])  # beyond 1.5 m: ignored
    assert far.psi.size == 0
    raw = DSController(DSParams(bin_sectors=False)).repellers((0, 0), pts)
    assert raw.psi.size == 50


def test_bigger_disc_repels_more_widely():
    ctrl = DSController()
    small = ctrl.repellers((0, 0), [[1.0, 0.0, 0.1]])
    big = ctrl.repellers((0, 0), [[1.0, 0.0, 0.3]])
    assert big.width[0] == pytest.approx(2 * math.asin(0.3))
    assert big.distance[0] == pytest.approx(0.7) and small.distance[0] == pytest.approx(0.9)
    assert big.sigma[0] > small.sigma[0] and big.strength[0] > small.strength[0]
    f_small = heading_rate(-0.2, small, -0.2, 1.5)[0]
    f_big = heading_rate(-0.2, big, -0.2, 1.5)[0]
    assert f_big < f_small < 0  # both push φ = −0.2 further right, the big one harder


def test_speed_attractor():
    p = DSParams()
    assert desired_speed(math.inf, 10.0, p) == p.v_max
    assert desired_speed(p.d_safe, 10.0, p) == 0.0
    mid = 0.5 * (p.d_safe + p.d_free)
    assert desired_speed(mid, 0.5 * p.d_slow, p) == pytest.approx(0.25 * p.v_max)
    ctrl = DSController(p)
    state = np.array([0.0, 0.0, 0.0, 0.0])
    dt = 0.05
    for _ in range(30):
        state = ctrl.step(state, np.zeros((0, 2)), [100.0, 0.0], dt).state
    assert state[3] == pytest.approx(p.v_max * (1 - math.exp(-p.c_v * 30 * dt)), rel=1e-12)
    # a wall ahead slows, one beside does not
    ahead = ctrl.step([0, 0, 0, 0.5], [[0.5, 0.0]], [5.0, 0.0], 0.1)
    beside = ctrl.step([0, 0, 0, 0.5], [[0.0, 0.5]], [5.0, 0.0], 0.1)
    assert ahead.obstacle_distance == pytest.approx(0.5) and beside.obstacle_distance == math.inf
    assert ahead.desired_speed < beside.desired_speed == p.v_max


def test_yaw_rate():
    p = DSParams(yaw_gain=2.0, yaw_rate_max=1.5)
    assert yaw_rate(0.0, 0.3, p) == pytest.approx(0.6)
    assert yaw_rate(0.0, 3.0, p) == 1.5 and yaw_rate(0.0, -3.0, p) == -1.5
    assert yaw_rate(3.0, -3.0, p) > 0  # the short way round across ±π


def test_bad_input():
    with pytest.raises(InputError, match="sigma"):
        DSParams(sigma="paper")
    with pytest.raises(InputError) as err:
        DSParams(d_free=0.2, d_safe=0.3)
    assert err.value.param == "d_free"
    ctrl = DSController()
    with pytest.raises(InputError):
        ctrl.step([0, 0, 0], [], [1, 1], 0.1)
    with pytest.raises(InputError):
        ctrl.step([0, 0, 0, 0], np.zeros((3, 4)), [1, 1], 0.1)
    with pytest.raises(InputError):
        ctrl.step([0, 0, 0, 0], [], [1, 1], 0.0)


# --- closed loop on a lidar-scanned map -------------------------------------------------

WALLS = [(0.0, 0.0, 8.0, 0.1), (0.0, 2.5, 8.0, 2.6), (0.0, 0.0, 0.1, 2.6), (7.9, 0.0, 8.0, 2.6)]


def _rect_distance(xy, rect):
    x0, y0, x1, y1 = rect
    dx = max(x0 - xy[0], 0.0, xy[0] - x1)
    dy = max(y0 - xy[1], 0.0, xy[1] - y1)
    return math.hypot(dx, dy)


def _drive(rects, start, goal, t_max, dt=0.1):
    grid = grid_from_rectangles((8.0, 2.6), 0.05, rects)
    ctrl = DSController()
    model = LidarModel(noise="none")
    heading = math.atan2(goal[1] - start[1], goal[0] - start[0])
    state = np.array([*start, heading, 0.0])
    yaw = heading
    clearance = math.inf
    path = [state[:2].copy()]
    for _ in range(int(t_max / dt)):
        pose = (state[0], state[1], yaw)
        pts = scan_points(cast(grid, pose, model), pose)
        state = ctrl.step(state, pts, goal, dt).state
        yaw += dt * yaw_rate(yaw, state[2], ctrl.params)
        clearance = min(clearance, min(_rect_distance(state[:2], r) for r in rects))
        path.append(state[:2].copy())
        if math.hypot(*(np.asarray(goal) - state[:2])) < 0.10:
            return True, clearance, np.array(path)
    return False, clearance, np.array(path)


def test_closed_loop_corridor_with_a_box_reaches_the_goal():
    box = (3.6, 1.15, 4.0, 1.55)  # straight in the way, a little above the line
    ok, clearance, path = _drive([*WALLS, box], (0.8, 1.3), (7.2, 1.3), t_max=40.0)
    assert ok
    assert clearance > ROBOT_RADIUS  # the robot's disc never touched a wall or the box
    length = np.hypot(*np.diff(path, axis=0).T).sum()
    assert length < 1.15 * 6.4


def test_closed_loop_u_trap_is_a_local_minimum_of_ds_alone():
    # "show where ds alone fails": a U open toward the robot with the goal behind it
    u_trap = [(2.9, 0.5, 4.1, 0.6), (2.9, 2.0, 4.1, 2.1), (4.0, 0.5, 4.1, 2.1)]
    ok, clearance, path = _drive([*WALLS, *u_trap], (0.8, 1.3), (6.0, 1.3), t_max=40.0)
    assert not ok  # the reactive controller stalls in the U: the goal is never reached
    assert clearance > ROBOT_RADIUS  # ... but it stays safe
    end = path[-1]
    assert 2.9 < end[0] < 4.0 and 0.6 < end[1] < 2.0  # trapped inside the U
    assert np.hypot(*(path[-1] - path[-50])) < 0.05  # and at rest there


def test_a_wide_obstacle_at_one_metre_destabilises_the_target_direction():
    # the defaults' design point: a 0.35 m wide wall segment 1 m ahead makes φ = ψ_tar unstable
    y = np.linspace(-0.175, 0.175, 40)
    rep = DSController().repellers((0.0, 0.0), np.column_stack((np.full(40, 1.0), y)))
    f, df = heading_rate(0.0, rep, 0.0, DSParams().lambda_tar)
    assert abs(f) < 1e-9 and df > 0

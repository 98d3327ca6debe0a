"""The UR5 workspace analysis (paper 02 Sec. 3.2, Fig. 14, Eq. 6)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from airis.core.robot import load_example_robot
from airis.inspection.workspace import (
    WorkspaceBox,
    analyse_workspace,
    box_from_size,
    hemisphere_directions,
    largest_rectangle,
    max_reach,
    reachability_map,
    ur_kinematics,
    within_limits,
)


@pytest.mark.parametrize("cone", [30.0, 90.0])
def test_hemisphere_directions_cover_the_cap_evenly(cone):
    d = hemisphere_directions(400, cone)
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0)
    ang = np.degrees(np.arccos(-d[:, 2]))
    assert ang.max() <= cone + 1e-9 and ang[0] < ang.max() / 10
    # equal solid angle: the mean of cos(angle) over the cap is (1 + cos cone) / 2
    assert np.mean(-d[:, 2]) == pytest.approx((1 + math.cos(math.radians(cone))) / 2, abs=2e-3)
    assert np.linalg.norm(d[:, :2].mean(axis=0)) < 0.02


def _brute_rectangle(g):
    best = 0
    nx, ny = g.shape
    for i0, i1 in itertools.combinations_with_replacement(range(nx), 2):
        for j0, j1 in itertools.combinations_with_replacement(range(ny), 2):
            if g[i0 : i1 + 1, j0 : j1 + 1].all():
                best = max(best, (i1 - i0 + 1) * (j1 - j0 + 1))
    return best


def test_largest_rectangle_matches_brute_force():
    rng = np.random.default_rng(3)
    for _ in range(30):
        g = rng.random((rng.integers(1, 8), rng.integers(1, 8))) < 0.7
        r = largest_rectangle(g)
        best = _brute_rectangle(g)
        if best == 0:
            assert r is None
            continue
        i0, i1, j0, j1 = r
        assert g[i0 : i1 + 1, j0 : j1 + 1].all()
        assert (i1 - i0 + 1) * (j1 - j0 + 1) == best


def test_reachability_agrees_with_pinocchio_and_reach():
    rmap = reachability_map(extent=1.0, n_dirs=8)
    # beyond the arm's longest stretch nothing is reachable
    d = 0.425 + 0.39225 + 0.10915 + 0.09465 + 0.0823 + 0.1
    far = np.hypot(*np.meshgrid(rmap.x, rmap.y, indexing="ij")) > d
    assert np.all(rmap.reach[far] == 0.0)
    assert rmap.reach.max() == 1.0
    # a reachable sample's IK solution reproduces the pose through Pinocchio's FK
    robot = load_example_robot("ur5", with_collision=False)
    kin = ur_kinematics("ur5")
    z = hemisphere_directions(8)[3]
    x = np.cross([0.0, 1.0, 0.0], z)
    x /= np.linalg.norm(x)
    t = np.eye(4)
    t[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    t[:3, 3] = np.array([0.5, 0.1, 0.1]) - 0.1 * z
    q = kin.ik(t)
    q = q[np.all(np.isfinite(q), axis=1)][0]
    np.testing.assert_allclose(robot.fk(q, "tool0"), t, atol=1e-9)


def test_within_limits_uses_two_pi_images():
    lo, hi = np.zeros(6), np.full(6, 2 * np.pi)
    assert within_limits(np.full(6, -1.0), lo, hi)
    assert not within_limits(np.array([np.nan, 0, 0, 0, 0, 0]), lo, hi)


def test_analysis_box_and_eq6():
    a = analyse_workspace(d_rpf=0.3, d_pfw=0.1)
    good = np.all(a.map.reach >= 0.5, axis=2)
    # every voxel of the box is reachable in both layers and in front of d_rpf + d_pfw
    lo, hi = a.box.lower, a.box.upper
    ix = (a.map.x > lo[0]) & (a.map.x < hi[0])
    iy = (a.map.y > lo[1]) & (a.map.y < hi[1])
    assert good[np.ix_(ix, iy)].all() and a.map.x[ix].min() >= 0.4 - 1e-9
    assert a.box.size[2] == pytest.approx(0.1) and a.box.centre[2] == pytest.approx(0.1)
    # the box is maximal: one more voxel row or column on any side is not all reachable
    front = good & (a.map.x[:, None] >= 0.4 - 1e-9)
    i0, i1 = np.flatnonzero(ix)[[0, -1]]
    j0, j1 = np.flatnonzero(iy)[[0, -1]]
    for di0, di1, dj0, dj1 in ((-1, 0, 0, 0), (0, 1, 0, 0), (0, 0, -1, 0), (0, 0, 0, 1)):
        assert not front[i0 + di0 : i1 + di1 + 1, j0 + dj0 : j1 + dj1 + 1].all()
    assert a.max_reach == pytest.approx(max_reach(a.d_mw, 0.3, 0.1))
    assert a.max_reach == pytest.approx(a.d_mw - 0.4)  # Eq. 6
    axis = int(np.argmin(np.abs(a.map.y)))
    beyond = a.map.x > a.d_mw + 1e-9
    assert not good[beyond, axis].any() and good[np.isclose(a.map.x, a.d_mw), axis].all()


def test_box_from_size_and_contains():
    box = box_from_size((0.45, 0.7, 0.1), x_min=0.3, z_r=0.1)
    np.testing.assert_allclose(box.lower, [0.3, -0.35, 0.05])
    np.testing.assert_allclose(box.upper, [0.75, 0.35, 0.15])
    assert box.contains(np.array([[0.3, 0.35, 0.15], [0.5, 0.0, 0.16]])).tolist() == [True, False]
    with pytest.raises(Exception, match="workspace"):
        WorkspaceBox((0.0, 1.0, 1.0), (0, 0, 0))

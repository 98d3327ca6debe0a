"""Tests of tabular Q-learning navigation (paper 03, Fig. 12)."""

import math

import numpy as np
import pytest

from airis.core.occupancy_grid import grid_from_rectangles
from airis.errors import InputError
from airis.service_robot.mazes import maze
from airis.service_robot.q_learning import (
    CurriculumJob,
    DiscCollider,
    QParams,
    curriculum_job,
    discretise,
    episodes_to_rate,
    fig12_curves,
    geodesic_field,
    greedy_rollout,
    q_update,
    run_curriculum,
    train,
)


@pytest.fixture(scope="module")
def maze1_seed1():
    return train(maze("maze1"), QParams(), seed=1)


def test_reproducible():
    p = QParams(episodes=15, max_steps=60)
    a = train(maze("maze1"), p, seed=3)
    b = train(maze("maze1"), p, seed=3)
    c = train(maze("maze1"), p, seed=4)
    assert np.array_equal(a.q_table, b.q_table)
    assert np.array_equal(a.episode_returns, b.episode_returns)
    assert np.array_equal(a.final_path, b.final_path)
    assert not np.array_equal(a.episode_returns, c.episode_returns)


def test_q_update_textbook():
    q = np.array([[1.0, 2.0, 3.0], [0.5, -4.0, 7.0]])
    td = q_update(q, 0, 1, r=-0.5, s_next=1, terminal=False, alpha=0.25, gamma=0.9)
    expected = 2.0 + 0.25 * (-0.5 + 0.9 * 7.0 - 2.0)
    assert q[0, 1] == pytest.approx(expected, abs=1e-15)
    assert td == pytest.approx(-0.5 + 0.9 * 7.0 - 2.0, abs=1e-15)
    assert q[0, 0] == 1.0 and q[0, 2] == 3.0 and (q[1] == [0.5, -4.0, 7.0]).all()
    # terminal: no bootstrap
    q_update(q, 1, 0, r=100.0, s_next=1, terminal=True, alpha=0.5, gamma=0.9)
    assert q[1, 0] == pytest.approx(0.5 + 0.5 * (100.0 - 0.5), abs=1e-13)


def test_maze1_learnt(maze1_seed1):
    t = maze1_seed1
    assert t.final_reached and not t.final_collided
    end = t.final_path[-1]
    assert math.hypot(end[0] - 1.0, end[1] - 3.4) <= QParams().goal_radius
    # every pose of the greedy path is collision-free
    col = DiscCollider(maze("maze1").grid, QParams().robot_radius)
    assert not any(col.collides(p[:2]) for p in t.final_path)
    # greedy_rollout replays the same path
    roll = greedy_rollout(maze("maze1"), t.q_table, QParams())
    assert np.array_equal(roll.path, t.final_path)


def test_transfer_beats_scratch_on_maze2(maze1_seed1):
    """Measured (seed 1, defaults): with maze 1's table the windowed (20) success rate on
    maze 2 reaches 30 % after 102 episodes, from scratch after 145. Asserted with margin:
    transfer within 130 episodes and before scratch."""
    m2 = maze("maze2")
    tr = train(m2, QParams(), seed=1, q_init=maze1_seed1.q_table)
    sc = train(m2, QParams(), seed=1)
    n_tr = episodes_to_rate(tr.episode_successes, 0.3)
    n_sc = episodes_to_rate(sc.episode_successes, 0.3)
    assert n_tr is not None and n_tr <= 130
    assert n_sc is None or n_sc > n_tr
    assert tr.episode_successes.sum() > sc.episode_successes.sum()
    assert tr.final_reached


@pytest.mark.slow
def test_transfer_over_seeds():
    """Seeds 1-3 (about 10 s each): maze 3 is learnt (windowed success rate 30 %) and
    transfer reaches it first on mazes 2 and 3. Measured episodes to 30 %, transfer vs
    scratch: maze 2 102/145, 80/136, 82/121; maze 3 144/261, 152/186, 212/214."""
    for seed in (1, 2, 3):
        c = run_curriculum(seed)
        assert set(c.transfer) == {"maze1", "maze2", "maze3"}
        assert set(c.scratch) == {"maze2", "maze3"}
        assert c.transfer["maze1"].final_reached and c.transfer["maze2"].final_reached
        for name in ("maze2", "maze3"):
            n_tr = episodes_to_rate(c.transfer[name].episode_successes, 0.3)
            n_sc = episodes_to_rate(c.scratch[name].episode_successes, 0.3)
            assert n_tr is not None and (n_sc is None or n_tr < n_sc), (seed, name)


def test_euclidean_progress_fails_maze3():
    """The first version's straight-line progress: maze 3 not learnt (measured 1 success
    in 300 episodes after maze 1 and 2, seed 1); here from scratch, 120 episodes: none."""
    t = train(maze("maze3"), QParams(progress="euclidean", episodes=120), seed=1)
    assert t.episode_successes.sum() == 0 and not t.final_reached


def test_geodesic_field_references():
    # empty room: the route is the octile distance between cell centres
    g = grid_from_rectangles((3.0, 2.0), 0.1, [])
    f = geodesic_field(g, (0.55, 0.55), 0.05)
    iy, ix = np.mgrid[0:20, 0:30]
    dx, dy = np.abs(ix - 5), np.abs(iy - 5)
    octile = 0.1 * (np.maximum(dx, dy) + (math.sqrt(2) - 1) * np.minimum(dx, dy))
    assert np.abs(f - octile).max() <= 1e-12
    # a maze: never shorter than the straight line between cell centres, and the route
    # from maze 3's start must go round all three walls (> 3 corridor lengths)
    m = maze("maze3")
    f = geodesic_field(m.grid, m.goal, 0.15)
    ix, iy = m.grid.world_to_cell(m.start[:2])
    gx, gy = m.grid.world_to_cell(m.goal)
    assert f[iy, ix] > 3 * 5.0
    assert f[iy, ix] >= 0.05 * math.hypot(ix - gx, iy - gy) - 1e-9
    assert np.isfinite(f).all() and f[gy, gx] == 0.0


def test_fig12_curves_shape():
    p = QParams(episodes=6, max_steps=15)
    c = fig12_curves(0, p, window=3)
    assert [m.maze for m in c.mazes] == ["maze1", "maze2", "maze3"]
    for m in c.mazes:
        assert len(m.transfer_success_rate) == len(m.scratch_return) == 6
        assert all(0.0 <= v <= 1.0 for v in m.transfer_success_rate)
    m1 = c.mazes[0]
    assert m1.transfer_return == m1.scratch_return  # maze 1: one run
    assert curriculum_job(CurriculumJob(0, p, window=3)) == c
    # the running rate: mean over the last `window` episodes (fewer at the start)
    t = train(maze("maze1"), p, seed=0)
    assert c.mazes[0].transfer_return == t.episode_returns.tolist()
    x = t.episode_successes.astype(float)
    ref = [x[max(0, k - 2) : k + 1].mean() for k in range(6)]
    assert c.mazes[0].transfer_success_rate == pytest.approx(ref, abs=1e-15)


def test_collision_exactly_at_radius():
    # wall cells x in [2.0, 2.5): face at ix * res exactly as the collider computes it
    g = grid_from_rectangles((4.0, 4.0), 0.05, [(2.0, 1.0, 2.5, 3.0)])
    face = g.origin[0] + 40 * g.resolution
    col = DiscCollider(g, 0.15)
    x = face - 0.15
    assert col.clearance((x, 2.0)) == pytest.approx(face - x, abs=1e-15)
    assert col.collides((x, 2.0))  # touching counts
    assert not col.collides((x - 1e-9, 2.0))
    # a corner: distance to the corner point (2.0, 3.0)
    p = (face - 0.09, 3.0 + 0.12)
    assert col.clearance(p) == pytest.approx(math.hypot(0.09, 0.12), abs=1e-12)
    d = col.clearance(p)
    assert DiscCollider(g, d).collides(p)
    assert not DiscCollider(g, d - 1e-9).collides(p)
    # brute force over random points near the wall
    rng = np.random.default_rng(0)
    occ = np.argwhere(g.occupancy >= 65)
    for xy in rng.uniform([1.5, 0.5], [3.0, 3.5], size=(200, 2)):
        x0 = occ[:, 1] * 0.05
        y0 = occ[:, 0] * 0.05
        dx = np.maximum(np.maximum(x0 - xy[0], xy[0] - x0 - 0.05), 0)
        dy = np.maximum(np.maximum(y0 - xy[1], xy[1] - y0 - 0.05), 0)
        d = np.sqrt(dx * dx + dy * dy).min()
        assert col.collides(xy) == (d <= 0.15)
    # leaving the map collides
    assert col.collides((-0.01, 2.0)) and col.collides((1.0, 4.0))


def test_discretise_digits():
    p = QParams()
    ranges = np.full(p.lidar_beams, np.inf)
    ranges[:5] = 0.2  # rightmost sector near
    ranges[12] = 0.5  # middle sector mid
    s = discretise(ranges, (0.0, 0.0, 0.0), (1.0, 0.0), p)
    # digits right..left (0, 2, 1, 2, 2), then bearing bin 0 of 8
    assert s == ((((0 * 3 + 2) * 3 + 1) * 3 + 2) * 3 + 2) * 8 + 0
    # goal straight behind: bearing bin 4 of 8; just left of 22.5°: bin 1
    assert discretise(ranges, (0.0, 0.0, 0.0), (-1.0, 0.0), p) % 8 == 4
    a = math.pi / 8 + 1e-6
    assert discretise(ranges, (0, 0, 0), (math.cos(a), math.sin(a)), p) % 8 == 1
    assert discretise(ranges, (0, 0, 0), (math.cos(a), -math.sin(a)), p) % 8 == 7


def test_bad_params():
    with pytest.raises(InputError, match="multiple of sectors"):
        QParams(lidar_beams=24)
    with pytest.raises(InputError, match="increasing"):
        QParams(distance_edges=(0.7, 0.35))
    with pytest.raises(InputError):
        QParams(alpha=0.0)
    with pytest.raises(InputError, match="geodesic, euclidean"):
        QParams(progress="manhattan")
    with pytest.raises(InputError, match="shape"):
        train(maze("maze1"), QParams(episodes=1), seed=0, q_init=np.zeros((3, 3)))

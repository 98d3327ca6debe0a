"""The joint-space demonstration of paper 06's post-processor on a planar 3-link arm.

References: forward kinematics against complex-number accumulation, and collision checks
against shapely (LineString links vs Polygon obstacles) at a finer joint resolution than the
planner's.
"""

import itertools

import numpy as np
import pytest
import shapely

from airis.errors import InputError
from airis.planning.arm import (
    ArmPlan,
    ArmProblem,
    PlanarArm,
    default_arm_problem,
    plan_arm,
    plot_arm,
)
from airis.planning.polygon_map import PolygonMap
from airis.planning.postprocess import path_length
from airis.planning.rrt import RRTOptions


def fk_complex(lengths, base, q):
    """Joint positions by accumulating l_i · exp(i Σ_{j<=i} q_j) in the complex plane."""
    z = complex(*base)
    out = [z]
    angle = 0.0
    for length, qi in zip(lengths, q, strict=True):
        angle += qi
        z += length * np.exp(1j * angle)
        out.append(z)
    return np.array([[p.real, p.imag] for p in out])


def shapely_configs_free(problem: ArmProblem, Q: np.ndarray) -> np.ndarray:
    """Independent check of (m, dof) configurations: every link inside the bounds, off obstacles."""
    obstacles = shapely.union_all([shapely.Polygon(o) for o in problem.workspace.obstacles])
    box = shapely.box(*problem.workspace.bounds)
    P = np.stack([fk_complex(problem.arm.lengths, problem.arm.base, q) for q in Q])
    lines = shapely.linestrings(P)  # each configuration's arm as one polyline
    return shapely.covers(box, lines) & ~shapely.intersects(lines, obstacles)


def densify(path: np.ndarray, step: float) -> np.ndarray:
    """Configurations along a joint path, at most ``step`` apart per joint."""
    out = [path[:1]]
    for a, b in itertools.pairwise(path):
        n = max(1, int(np.ceil(np.abs(b - a).max() / step)))
        t = np.arange(1, n + 1)[:, None] / n
        out.append(a + t * (b - a))
    return np.concatenate(out)


@pytest.fixture(scope="module")
def problem() -> ArmProblem:
    return default_arm_problem()


@pytest.fixture(scope="module")
def plan(problem) -> ArmPlan:
    return plan_arm(problem, RRTOptions(step=0.3), np.random.default_rng(1))


def test_forward_kinematics_matches_complex_accumulation():
    rng = np.random.default_rng(0)
    arm = PlanarArm(lengths=(1.3, 0.7, 0.4, 0.9), base=(0.5, -2.0))
    Q = rng.uniform(-np.pi, np.pi, (6, 5, 4))
    P = arm.joint_positions(Q)
    assert P.shape == (6, 5, 5, 2)
    for idx in np.ndindex(6, 5):
        np.testing.assert_allclose(
            P[idx], fk_complex(arm.lengths, arm.base, Q[idx]), rtol=0, atol=1e-12
        )
    A, B = arm.links(Q)
    np.testing.assert_array_equal(A[..., 1:, :], B[..., :-1, :])
    np.testing.assert_allclose(
        np.linalg.norm(B - A, axis=-1), np.broadcast_to(arm.lengths, (6, 5, 4))
    )


def test_edge_check_catches_a_collision_between_free_endpoints():
    # one link of length 100 sweeping a quarter turn past a small box at 45 degrees
    box = np.array([[40.0, 40.0], [50.0, 40.0], [50.0, 50.0], [40.0, 50.0]]) + 100.0
    ws = PolygonMap(
        (0.0, 0.0, 300.0, 300.0), (box,), np.array([200.0, 100.0]), np.array([100.0, 200.0])
    )
    p = ArmProblem(PlanarArm((100.0,), (100.0, 100.0)), ws, [0.0], [np.pi / 2], [-4.0], [4.0])
    assert p.configs_free(np.array([[0.0], [np.pi / 2]])).all()  # endpoints alone look fine
    assert not p.segment_free(p.q_start, p.q_goal)
    assert not p.segments_free(p.q_start[None], p.q_goal[None])[0]
    assert not shapely_configs_free(p, densify(np.stack([p.q_start, p.q_goal]), 0.001)).all()


def test_default_problem_needs_planning(problem):
    assert problem.configs_free(np.stack([problem.q_start, problem.q_goal])).all()
    assert shapely_configs_free(problem, np.stack([problem.q_start, problem.q_goal])).all()
    assert not problem.segment_free(problem.q_start, problem.q_goal)


def test_edge_configurations_respect_the_resolution(problem):
    Q = problem.edge_configs(problem.q_start, problem.q_goal)
    np.testing.assert_array_equal(Q[[0, -1]], np.stack([problem.q_start, problem.q_goal]))
    assert np.abs(np.diff(Q, axis=0)).max() <= problem.resolution + 1e-15


def test_batched_edge_check_equals_the_scalar_one(problem):
    rng = np.random.default_rng(4)
    QA = rng.uniform(problem.lower, problem.upper, (60, 3))
    QB = np.clip(QA + rng.uniform(-0.6, 0.6, (60, 3)), problem.lower, problem.upper)
    batch = problem.segments_free(QA, QB)
    scalar = np.array([problem.segment_free(a, b) for a, b in zip(QA, QB, strict=True)])
    np.testing.assert_array_equal(batch, scalar)
    assert 0 < batch.sum() < len(batch)


def test_smoothed_joint_path_is_free_and_shorter(problem, plan):
    for path in (plan.raw, plan.pruned, plan.smoothed):
        np.testing.assert_array_equal(path[0], problem.q_start)
        np.testing.assert_array_equal(path[-1], problem.q_goal)
        assert np.all(path >= problem.lower) and np.all(path <= problem.upper)
    # independent dense check at a 5x finer joint resolution than the planner's
    assert shapely_configs_free(problem, densify(plan.smoothed, problem.resolution / 5)).all()
    assert shapely_configs_free(problem, densify(plan.pruned, problem.resolution / 5)).all()
    assert plan.raw_length == pytest.approx(path_length(plan.raw))
    assert plan.smoothed_length == pytest.approx(path_length(plan.smoothed))
    assert plan.smoothed_length <= plan.raw_length
    assert plan.pruned_length <= plan.raw_length
    assert plan.smoothed_length < 0.8 * plan.raw_length
    # never shorter than the (colliding) straight joint path
    assert plan.smoothed_length > np.linalg.norm(problem.q_goal - problem.q_start)


def test_bad_problems_raise_input_error(problem):
    ws = problem.workspace
    with pytest.raises(InputError, match="lengths"):
        PlanarArm(lengths=(1.0, -1.0))
    with pytest.raises(InputError, match="collision"):
        ArmProblem(
            problem.arm, ws, [np.pi / 2, 0.0, 0.0], problem.q_goal, problem.lower, problem.upper
        )
    with pytest.raises(InputError, match="joint limits"):
        ArmProblem(problem.arm, ws, [4.0, 0.0, 0.0], problem.q_goal, problem.lower, problem.upper)
    with pytest.raises(InputError, match="q_goal"):
        ArmProblem(problem.arm, ws, problem.q_start, [1.0, 2.0], problem.lower, problem.upper)


def test_plot_writes_a_png(problem, plan, tmp_path):
    out = plot_arm(problem, plan, tmp_path / "arm.png", frames=5)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_accepted_edges_are_free_between_the_checked_configurations(problem):
    # the margin makes the resolution check conservative: densify 20x and check with shapely
    rng = np.random.default_rng(8)
    QA = rng.uniform(problem.lower, problem.upper, (300, 3))
    QB = np.clip(QA + rng.uniform(-0.4, 0.4, (300, 3)), problem.lower, problem.upper)
    ok = problem.segments_free(QA, QB)
    assert ok.sum() > 50
    for a, b in zip(QA[ok], QB[ok], strict=True):
        assert shapely_configs_free(
            problem, densify(np.stack([a, b]), problem.resolution / 20)
        ).all()

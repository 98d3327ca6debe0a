"""RobotModel: loading, limits as data, FK/Jacobian consistency, error paths."""

import numpy as np
import pytest

from airis.core.robot import example_robot_urdf, load_example_robot, load_urdf
from airis.errors import AirisError, RobotModelError


@pytest.fixture(scope="module")
def ur3():
    return load_example_robot("ur3")


def test_ur3_structure_and_limits(ur3):
    assert ur3.nq == 6 and ur3.joint_names[2] == "elbow_joint"
    lim = ur3.limits
    np.testing.assert_allclose(lim.upper, [2 * np.pi] * 2 + [np.pi] + [2 * np.pi] * 3)
    assert lim.velocity.shape == (6,) and np.all(lim.effort > 0)
    assert len(ur3.collision_model.geometryObjects) >= 7


def test_fk_batch_equals_fk(ur3):
    rng = np.random.default_rng(0)
    q = rng.uniform(-np.pi, np.pi, (5, 6))
    batch = ur3.fk_batch(q, "tool0")
    for qi, Ti in zip(q, batch, strict=True):
        np.testing.assert_allclose(ur3.fk(qi, "tool0"), Ti, atol=1e-15)


def test_zero_configuration_tool_position(ur3):
    # UR3 at q = 0: arm stretched along -x of base_link's DH 'base' (+x of base_link
    # rotated by pi), tool at height d1 - d5 = 0.1519 - 0.08535, y = -(d4 + d6).
    T = ur3.fk(np.zeros(6), "tool0")
    np.testing.assert_allclose(
        T[:3, 3], [0.24365 + 0.21325, 0.11235 + 0.0819, 0.1519 - 0.08535], atol=1e-9
    )


def test_jacobian_matches_finite_differences(ur3):
    rng = np.random.default_rng(1)
    q = rng.uniform(-2, 2, 6)
    J = ur3.jacobian(q, "tool0", "local_world_aligned")
    eps = 1e-7
    for k in range(6):
        dq = np.zeros(6)
        dq[k] = eps
        Tp, Tm = ur3.fk(q + dq, "tool0"), ur3.fk(q - dq, "tool0")
        v = (Tp[:3, 3] - Tm[:3, 3]) / (2 * eps)
        dR = (Tp[:3, :3] - Tm[:3, :3]) / (2 * eps) @ ur3.fk(q, "tool0")[:3, :3].T
        w = np.array([dR[2, 1], dR[0, 2], dR[1, 0]])
        np.testing.assert_allclose(J[:3, k], v, atol=1e-7)
        np.testing.assert_allclose(J[3:, k], w, atol=1e-7)


def test_errors():
    with pytest.raises(RobotModelError, match="choose one of"):
        example_robot_urdf("ur99")
    with pytest.raises(RobotModelError, match="not found"):
        load_urdf("/nonexistent.urdf")
    assert issubclass(RobotModelError, AirisError)
    with pytest.raises(RobotModelError, match="no frame"):
        load_example_robot("ur3", with_collision=False).frame_id("nope")


def test_malformed_urdf(tmp_path):
    f = tmp_path / "bad.urdf"
    f.write_text("<robot name='x'><link name='a'/><joint name='j' type='revolute'>")
    with pytest.raises(RobotModelError, match=r"bad\.urdf"):
        load_urdf(f)

"""Coal arm-to-platform clearances: distances against an independent point-sampling
reference, gradients against finite differences, the skeleton against joint origins."""

import numpy as np
import pinocchio as pin
import pytest

from airis.core.robot import example_robot_urdf
from airis.errors import InputError
from airis.mobile_manipulation.mobile_manipulator import (
    ITRI_A_ZPJ_FIXED,
    itri_mobile_manipulator,
    mobile_manipulator_from_urdf,
)
from airis.mobile_manipulation.self_collision import (
    ITRI_CAPSULE_RADII,
    ITRI_PLATFORM_BOX,
    PlatformBox,
    PlatformClearance,
)


@pytest.fixture(scope="module")
def itri():
    return itri_mobile_manipulator(a_zpj=ITRI_A_ZPJ_FIXED)


def box_distance(p, lo, hi):
    """Euclidean distance of points (N, 3) outside an axis-aligned box (0 inside)."""
    return np.linalg.norm(np.maximum(np.maximum(lo - p, 0.0), p - hi), axis=-1)


def reference(robot, q, radii, skip):
    """Sample each skeleton segment densely (platform frame) and take the nearest sample."""
    m = robot.model.model
    d = m.createData()
    pin.framesForwardKinematics(m, d, q)
    T_wp = d.oMf[m.getFrameId("platform")]
    ee = m.frames[m.getFrameId(robot.ee_frame)]
    chain = [int(j) for j in m.supports[ee.parentJoint] if j > 3]
    pts = [d.oMi[j].translation for j in chain] + [d.oMf[m.getFrameId(robot.ee_frame)].translation]
    lo, hi = np.array(ITRI_PLATFORM_BOX[0]), np.array(ITRI_PLATFORM_BOX[1])
    out = []
    s = np.linspace(0, 1, 4001)[:, None]
    for i in range(skip, len(chain)):
        a, b = T_wp.actInv(pts[i]), T_wp.actInv(pts[i + 1])
        seg = a + s * (b - a)
        out.append(box_distance(seg, lo, hi).min() - radii[i])
    return np.array(out)


def test_distances_match_sampling_when_clear(itri):
    pc = PlatformClearance(itri)
    rng = np.random.default_rng(3)
    checked = 0
    for _ in range(40):
        q = itri.random_configuration(rng)
        c = pc(q)
        ref = reference(itri, q, ITRI_CAPSULE_RADII, 2)
        clear = ref > 1e-3  # the sampling reference is exact only outside the box
        np.testing.assert_allclose(c.distance[clear], ref[clear], atol=2e-5)
        checked += clear.sum()
        assert np.all(c.distance[~clear] < 2e-3)  # penetrating: signed distance ≤ 0
    assert checked > 100


def test_gradient_matches_finite_differences(itri):
    pc = PlatformClearance(itri)
    rng = np.random.default_rng(4)
    h = 1e-6
    for _ in range(6):
        q = itri.random_configuration(rng)
        c = pc(q)
        fd = np.array([(pc(q + h * e).distance - pc(q - h * e).distance) / (2 * h)
                       for e in np.eye(itri.nq)]).T  # fmt: skip
        np.testing.assert_allclose(c.gradient, fd, atol=1e-6)
        assert np.all(c.gradient[:, :3] == 0.0)


def test_platform_pose_does_not_change_distances(itri):
    pc = PlatformClearance(itri)
    q = itri.random_configuration(np.random.default_rng(5))
    q2 = q.copy()
    q2[:3] = [3.0, -2.0, 1.1]
    np.testing.assert_allclose(pc(q).distance, pc(q2).distance, atol=1e-12)


def test_urdf_arm_bodies_and_bad_options():
    robot = mobile_manipulator_from_urdf(example_robot_urdf("ur5"), "tool0", mount=np.eye(4))
    pc = PlatformClearance(robot, radii=(0.06,), skip=1)
    assert pc.bodies == ("shoulder_lift_joint", "elbow_joint", "wrist_1_joint",
                         "wrist_2_joint", "wrist_3_joint")  # fmt: skip
    with pytest.raises(InputError):
        PlatformClearance(robot, skip=9)
    with pytest.raises(InputError):
        PlatformClearance(robot, radii=(-0.1,))
    with pytest.raises(InputError):
        PlatformBox((0, 0, 0), (1, -1, 1))

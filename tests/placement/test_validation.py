"""Independent check of Pinocchio's RNEA (RobotModel.rnea / rnea_batch) against MuJoCo.

The same URDF (example-robot-data's ur3_robot.urdf) is loaded by both engines. MuJoCo gets
a copy without <visual>/<collision> (their package:// meshes are not resolvable and are
irrelevant to dynamics) and a <mujoco><compiler/> block that keeps the URDF inertias as
written: no inertia from geometry, no inertia balancing, no body fusing. Armature, damping
and friction loss are zero (the URDF has no <dynamics>), gravity is MuJoCo's default
−9.81 m/s² along z, as Pinocchio's.
"""

from __future__ import annotations

import numpy as np
import pytest

from airis.core.robot import RobotModel, example_robot_urdf, load_example_robot
from airis.placement.validation import mujoco_inverse_dynamics, mujoco_urdf_string

mujoco = pytest.importorskip("mujoco")


@pytest.fixture(scope="module")
def ur3() -> RobotModel:
    return load_example_robot("ur3", with_collision=False)


@pytest.fixture(scope="module")
def mj_model():
    return mujoco.MjModel.from_xml_string(mujoco_urdf_string(example_robot_urdf("ur3")))


def sine_trajectory(n: int = 200, duration: float = 2.0):
    """q = q0 + A sin(ωt + φ) with analytic q̇, q̈; (n, 6) each, inside the URDF limits."""
    t = np.linspace(0.0, duration, n)[:, None]
    q0 = np.array([0.3, -1.2, 1.0, -0.8, 0.6, 0.0])
    amp = np.array([1.5, 0.9, 1.2, 1.4, 1.3, 2.0])
    omega = np.array([2.1, 3.3, 2.7, 4.1, 3.7, 5.3])
    phase = np.array([0.0, 0.4, 1.1, 2.0, 0.7, 1.6])
    arg = omega * t + phase
    q = q0 + amp * np.sin(arg)
    qd = amp * omega * np.cos(arg)
    qdd = -amp * omega**2 * np.sin(arg)
    return q, qd, qdd


def mj_inverse_batch(model, q, qd, qdd):
    return mujoco_inverse_dynamics(model, q, qd, qdd)


def test_mujoco_model_is_the_urdf(ur3, mj_model):
    m = mj_model
    assert [m.joint(j).name for j in range(m.njnt)] == ur3.joint_names
    assert np.all(m.jnt_type == mujoco.mjtJoint.mjJNT_HINGE)
    assert np.array_equal(m.opt.gravity, [0.0, 0.0, -9.81])
    assert np.allclose(ur3.gravity, m.opt.gravity)
    for name in ("dof_armature", "dof_damping", "dof_frictionloss"):
        assert not np.any(getattr(m, name)), name
    # same inertial parameters, body by body (MuJoCo stores principal moments)
    for j in range(m.njnt):
        body = m.jnt_bodyid[j]
        pin_inertia = ur3.model.inertias[j + 1]
        assert m.body_mass[body] == pytest.approx(pin_inertia.mass, rel=1e-12)
        assert np.allclose(m.body_ipos[body], pin_inertia.lever, atol=1e-12)
        assert np.allclose(
            np.sort(m.body_inertia[body]), np.linalg.eigvalsh(pin_inertia.inertia), rtol=1e-9
        )


def test_rnea_matches_mujoco_inverse_dynamics(ur3, mj_model):
    q, qd, qdd = sine_trajectory()
    tau_mj = mj_inverse_batch(mj_model, q, qd, qdd)
    tau_pin = np.array([ur3.rnea(*s) for s in zip(q, qd, qdd, strict=True)])
    tau_batch = ur3.rnea_batch(q, qd, qdd)
    assert np.abs(tau_mj).max() > 1.0  # non-trivial torques along the trajectory
    tol = 1e-6 * np.maximum(1.0, np.abs(tau_mj))
    assert np.all(np.abs(tau_pin - tau_mj) <= tol)
    assert np.all(np.abs(tau_batch - tau_mj) <= tol)


def test_gravity_torque_matches_mujoco(ur3, mj_model):
    rng = np.random.default_rng(0)
    q = rng.uniform(-np.pi, np.pi, (50, 6))
    zero = np.zeros_like(q)
    tau_mj = mj_inverse_batch(mj_model, q, zero, zero)
    tau_pin = ur3.rnea_batch(q, zero, zero)
    assert np.all(np.abs(tau_pin - tau_mj) <= 1e-6 * np.maximum(1.0, np.abs(tau_mj)))


@pytest.mark.parametrize("threads", [1, 2])
def test_rnea_batch_equals_loop(ur3, threads):
    rng = np.random.default_rng(1)
    q, v, a = rng.uniform(-3.0, 3.0, (3, 64, 6))
    loop = np.array([ur3.rnea(qi, vi, ai) for qi, vi, ai in zip(q, v, a, strict=True)])
    batch = ur3.rnea_batch(q, v, a, threads=threads)
    assert batch.shape == (64, 6)
    assert np.abs(batch - loop).max() <= 1e-12

"""Loop and controller helpers: exact unicycle integration and the Fig. 9 objective
gradients."""

import numpy as np
import pytest

from airis.mobile_manipulation.controllers.paper import PlannerOptions
from airis.mobile_manipulation.loop import integrate
from airis.mobile_manipulation.objectives import objective_gradient


def test_unicycle_step_is_exact_on_a_circle():
    v, w, dt = 0.3, 0.5, 0.02
    q = np.array([0.0, 0.0, 0.0, 0.1])
    for _ in range(100):
        th = q[2]
        qdot = np.array([v * np.cos(th), v * np.sin(th), w, 0.01])
        q = integrate(q, qdot, dt, differential=True)
    T = 100 * dt
    r = v / w
    np.testing.assert_allclose(
        q[:3], [r * np.sin(w * T), r * (1 - np.cos(w * T)), w * T], atol=1e-12
    )
    assert q[3] == pytest.approx(0.1 + 0.01 * T)


def test_objective_gradients():
    ga, gpa = np.array([1.0, 2.0]), np.array([3.0, -1.0])
    np.testing.assert_allclose(objective_gradient("arm", 0.2, 0.5, ga, gpa, 2.0, 4.0), ga / 2)
    np.testing.assert_allclose(objective_gradient("system", 0.2, 0.5, ga, gpa, 2.0, 4.0), gpa / 4)
    np.testing.assert_allclose(
        objective_gradient("linear", 0.2, 0.5, ga, gpa, 2.0, 4.0), 0.5 * gpa / 4 + 0.5 * ga / 2
    )
    # Eq. 16 is the product rule of (om_pa/om_pa_max)(om_a/om_a_max)
    np.testing.assert_allclose(
        objective_gradient("mm", 0.2, 0.5, ga, gpa, 2.0, 4.0), (0.2 * gpa + 0.5 * ga) / 8
    )
    with pytest.raises(ValueError, match="objective"):
        PlannerOptions(objective="speed")  # type: ignore[arg-type]


def test_quat_from_matrix_matches_scipy():
    """The loop's quaternion of one matrix (core.geometry's scalar path)."""
    from scipy.spatial.transform import Rotation

    from airis.core.geometry import matrix_to_quat

    rots = Rotation.random(200, random_state=3)
    special = Rotation.from_euler("xyz", [[np.pi, 0, 0], [0, np.pi, 0], [0, 0, np.pi], [0, 0, 0]])
    for r in [*rots, *special]:
        ref = r.as_quat(canonical=True)
        got = matrix_to_quat(r.as_matrix())
        assert np.allclose(got, ref, atol=1e-12) or np.allclose(got, -ref, atol=1e-12)
        assert got[3] >= 0

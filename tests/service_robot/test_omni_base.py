"""Tests of airis.service_robot.omni_base (paper 03, Sec. 2.1.1).

References: the round trip inverse → forward, a fine Euler integration of the body twist,
the contact-point velocity of a rigid body (independent of the Jacobian's formula) and the
octagon's geometry.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from airis.errors import InfeasibleError, InputError
from airis.service_robot.omni_base import (
    DEFAULT_CENTRE_DISTANCE,
    INRADIUS,
    SIDE,
    WHEEL_RADIUS,
    OmniBase,
    integrate,
)


def test_geometry_defaults():
    assert INRADIUS == pytest.approx(0.249, abs=5e-4)
    assert SIDE > 2 * WHEEL_RADIUS  # the 203 mm wheel fits in one octagon face
    assert 0.0 < DEFAULT_CENTRE_DISTANCE < INRADIUS
    base = OmniBase()
    assert base.n_wheels == 4 and base.working_wheels == (0, 1, 2, 3)
    assert np.allclose(np.degrees(base.wheel_angles), [45, 135, 225, 315])


@pytest.mark.parametrize("faulty", [(), (0,), (1,), (2,), (3,)])
def test_round_trip_random_twists(faulty):
    base = OmniBase(faulty_wheels=faulty)
    rng = np.random.default_rng(3)
    v = rng.uniform(-1.0, 1.0, (500, 3))
    back = base.forward(base.inverse(v))
    assert np.abs(back - v).max() <= 1e-12
    for vi in v[:20]:  # one at a time too
        assert np.abs(base.forward(base.inverse(vi)) - vi).max() <= 1e-12


def test_faulty_wheel_speed_is_ignored():
    base = OmniBase(faulty_wheels=(2,))
    v = np.array([0.2, -0.1, 0.4])
    w = base.inverse(v)
    w[2] = 123.0  # the lifted wheel spins freely
    assert np.abs(base.forward(w) - v).max() <= 1e-12
    # with all four wheels in contact, the same reading is inconsistent and gives another twist
    assert np.abs(OmniBase().forward(w) - v).max() > 1.0


def test_least_squares_is_the_best_fit():
    base = OmniBase()
    rng = np.random.default_rng(4)
    w = rng.normal(size=4)  # inconsistent wheel speeds (slip)
    v = base.forward(w)
    ref, *_ = np.linalg.lstsq(base.jacobian, w, rcond=None)
    assert np.allclose(v, ref, atol=1e-13)


def test_too_few_wheels_infeasible():
    base = OmniBase(faulty_wheels=(0, 2))
    with pytest.raises(InfeasibleError) as err:
        base.forward(np.zeros(4))
    assert err.value.reason == "wheels"


def test_pure_rotation_turns_all_wheels_equally():
    base = OmniBase()
    w = base.inverse([0.0, 0.0, 0.7])
    assert np.allclose(w, w[0], atol=1e-15)
    assert w[0] == pytest.approx(0.7 * DEFAULT_CENTRE_DISTANCE / WHEEL_RADIUS, rel=1e-14)


def test_inverse_matches_contact_point_velocity():
    """Wheel speed = contact-point velocity of the rigid body along the drive direction / r."""
    base = OmniBase(wheel_angles=(0.1, 1.9, 3.3, 5.0), centre_distance=0.2, wheel_radius=0.05)
    rng = np.random.default_rng(5)
    for vx, vy, om in rng.uniform(-1, 1, (20, 3)):
        w = base.inverse([vx, vy, om])
        for i, (px, py) in enumerate(base.wheel_positions()):
            vel = np.array([vx - om * py, vy + om * px])  # v + ω × p
            a = base.wheel_angles[i]
            drive = np.array([-math.sin(a), math.cos(a)])
            radial = np.array([math.cos(a), math.sin(a)])
            assert w[i] == pytest.approx(vel @ drive / 0.05, abs=1e-12)
            # the radial component is carried by the free rollers: it turns no wheel
            assert base.jacobian[i, :2] @ radial == pytest.approx(0.0, abs=1e-15)


def euler(pose, v_body, dt, steps):
    x, y, yaw = pose
    h = dt / steps
    vx, vy, om = v_body
    for _ in range(steps):
        c, s = math.cos(yaw), math.sin(yaw)
        x += (c * vx - s * vy) * h
        y += (s * vx + c * vy) * h
        yaw += om * h
    return np.array([x, y, yaw])


@pytest.mark.parametrize(
    "v_body", [(0.5, 0.2, 1.3), (0.0, 0.4, -2.0), (0.3, 0.0, 0.0), (0.2, -0.1, 1e-6)]
)
def test_se2_exponential_matches_fine_euler(v_body):
    pose = (1.0, -2.0, 0.4)
    exact = integrate(pose, v_body, 1.5)
    ref = euler(pose, v_body, 1.5, 200_000)
    assert np.abs(exact[:2] - ref[:2]).max() < 1e-5
    d_yaw = (exact[2] - ref[2] + math.pi) % (2 * math.pi) - math.pi
    assert abs(d_yaw) < 1e-9


def test_integrate_composes_and_closes_circles():
    v = (0.4, 0.1, 0.8)
    a = integrate(integrate((0.0, 0.0, 0.0), v, 0.7), v, 0.3)
    b = integrate((0.0, 0.0, 0.0), v, 1.0)
    assert np.allclose(a, b, atol=1e-14)
    full = integrate((0.3, 0.2, 0.1), (0.5, 0.0, 1.0), 2 * math.pi)  # one full circle
    assert np.allclose(full[:2], (0.3, 0.2), atol=1e-12)
    assert OmniBase().integrate((0, 0, 0), v, 1.0) == pytest.approx(b)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"wheel_radius": 0.0},
        {"centre_distance": -0.1},
        {"wheel_angles": (0.0, 1.0)},
        {"wheel_angles": (0.0, 1.0, 2.0 * math.pi)},
        {"faulty_wheels": (4,)},
        {"faulty_wheels": (1, 1)},
    ],
)
def test_bad_options(kwargs):
    with pytest.raises(InputError):
        OmniBase(**kwargs)


def test_bad_inputs():
    base = OmniBase()
    with pytest.raises(InputError):
        base.inverse([1.0, 2.0])
    with pytest.raises(InputError):
        base.forward([1.0, 2.0, float("nan"), 0.0])
    with pytest.raises(InputError):
        integrate((0, 0, 0), (1, 0, 0), -1.0)

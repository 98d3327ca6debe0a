"""Tests for airis.core.differentiation."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from airis.core.differentiation import derivative, velocity_acceleration


def _nonuniform_grid(rng: np.random.Generator, n: int) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(rng.uniform(0.01, 0.2, size=n - 1))])


def test_exact_on_quadratics_nonuniform_grid() -> None:
    rng = np.random.default_rng(0)
    t = _nonuniform_grid(rng, 40)
    a, b, c = rng.normal(size=(3, 2, 3))
    x = a + b * t[:, None, None] + c * t[:, None, None] ** 2
    dx = derivative(t, x)
    assert dx.shape == x.shape
    np.testing.assert_allclose(dx, b + 2 * c * t[:, None, None], rtol=0, atol=1e-10)


def test_velocity_acceleration_exact_on_quadratics() -> None:
    rng = np.random.default_rng(1)
    t = _nonuniform_grid(rng, 25)
    a, b, c = rng.normal(size=(3, 6))
    q = a + b * t[:, None] + c * t[:, None] ** 2
    qd, qdd = velocity_acceleration(t, q)
    np.testing.assert_allclose(qd, b + 2 * c * t[:, None], atol=1e-10)
    np.testing.assert_allclose(qdd, np.broadcast_to(2 * c, q.shape), atol=1e-9)


def test_second_order_convergence() -> None:
    errors = []
    for n in (51, 101, 201):
        t = np.linspace(0.0, 1.0, n)
        errors.append(np.max(np.abs(derivative(t, np.sin(3 * t)) - 3 * np.cos(3 * t))))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all(ratios > 3.5)


def test_short_inputs() -> None:
    np.testing.assert_allclose(derivative([0.0, 2.0], [[1.0], [5.0]]), [[2.0], [2.0]])
    np.testing.assert_array_equal(derivative([1.0], [[3.0, 4.0]]), [[0.0, 0.0]])


@pytest.mark.parametrize(
    ("t", "x"),
    [
        ([0.0, 1.0, 1.0], [0.0, 1.0, 2.0]),
        ([0.0, 2.0, 1.0], [0.0, 1.0, 2.0]),
        ([0.0, 1.0, 2.0], [0.0, 1.0]),
        ([[0.0, 1.0]], [[0.0, 1.0]]),
    ],
)
def test_bad_grid_is_a_programmer_error(t: list, x: list) -> None:
    with pytest.raises(ValueError):
        derivative(np.array(t), np.array(x))


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(3, 30),
    coeffs=st.tuples(*[st.floats(-10, 10)] * 3),
)
def test_property_exact_on_random_quadratics(seed: int, n: int, coeffs: tuple) -> None:
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(-5.0, 5.0, size=n))
    if np.min(np.diff(t)) < 1e-3:
        t = np.linspace(-5.0, 5.0, n) + rng.uniform(0, 0.1, size=n)
    a, b, c = coeffs
    x = a + b * t + c * t**2
    np.testing.assert_allclose(derivative(t, x), b + 2 * c * t, atol=1e-7 * (1 + abs(c)))

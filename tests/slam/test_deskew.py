"""Deskew against a constant-twist motion (exact screw motion by scipy's matrix exponential)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from airis.core.pointcloud import POINT_DTYPE
from airis.errors import InputError
from airis.slam.deskew import deskew, transform


def _hat(xi):
    w, v = xi[:3], xi[3:]
    X = np.zeros((4, 4))
    X[:3, :3] = [[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]
    X[:3, 3] = v
    return X


XI = np.array([0.1, -0.2, 0.9, 1.5, 0.3, -0.1])  # body twist: 0.9 rad/s yaw, 1.5 m/s forward


def _motion(t):
    return np.stack([expm(_hat(XI) * ti) for ti in np.atleast_1d(t)])


def _scene(n=3000, seed=0):
    rng = np.random.default_rng(seed)
    P_ref = rng.uniform(-20, 20, (n, 3))  # rigid points in the sensor frame at t = 0
    t = np.sort(rng.uniform(0.0, 0.1, n))
    p_skewed = np.einsum("nij,nj->ni", np.linalg.inv(_motion(t))[:, :3, :3], P_ref)
    p_skewed += np.linalg.inv(_motion(t))[:, :3, 3]
    return P_ref, p_skewed, t


def test_exact_motion_recovers_rigid_points():
    P_ref, p, t = _scene()
    out = deskew(p, t, _motion, n_slices=None)
    assert np.abs(out - P_ref).max() < 1e-9


def test_sliced_motion_within_1e4_and_converges():
    P_ref, p, t = _scene()
    err20 = np.abs(deskew(p, t, _motion, n_slices=20) - P_ref).max()
    err2 = np.abs(deskew(p, t, _motion, n_slices=2) - P_ref).max()
    assert err20 < 1e-4
    assert err2 > 4 * err20  # interpolation error shrinks with more slices
    # skew is real: without deskew the error is centimetres
    assert np.abs(p - P_ref).max() > 0.05


def test_structured_input_and_absolute_times():
    P_ref, p, t = _scene(500, seed=1)
    pts = np.zeros(len(p), POINT_DTYPE)
    pts["x"], pts["y"], pts["z"], pts["time"] = *p.T, t
    t_abs = 1000.0 + t

    def motion_abs(ta):
        return _motion(np.asarray(ta) - 1000.0)

    out = deskew(pts, t_abs, motion_abs, n_slices=20)
    assert np.abs(out - P_ref).max() < 5e-5 + 2e-5 * np.abs(P_ref).max()  # float32 input


def test_transform_single_and_stack():
    rng = np.random.default_rng(2)
    p = rng.normal(size=(5, 3))
    T = _motion(np.array([0.3]))[0]
    ref = (T @ np.c_[p, np.ones(5)].T).T[:, :3]
    assert np.allclose(transform(p, T), ref)
    assert np.allclose(transform(p, np.repeat(T[None], 5, axis=0)), ref)


def test_bad_input():
    with pytest.raises(InputError, match="times"):
        deskew(np.zeros((3, 3)), np.zeros(2), _motion)
    with pytest.raises(InputError, match="n_slices"):
        deskew(np.zeros((3, 3)), np.arange(3.0), _motion, n_slices=0)

"""Target frames by Rodrigues' formula (paper 04, Eq. 5, ERRATA 04)."""

from __future__ import annotations

import numpy as np
import pytest

from airis.errors import InputError
from airis.painting.poses import ROT_X_PI, rotation_between, spray_frames


def _normals(rng, n=500):
    v = rng.normal(size=(n, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    special = np.array([[0, 0, 1.0], [0, 0, -1.0], [1e-17, 0, -1.0], [0, 1e-9, 1.0], [1, 0, 0]])
    special /= np.linalg.norm(special, axis=1, keepdims=True)
    return np.vstack([v, special])


@pytest.mark.parametrize("base", ["down", "up"])
def test_frames_z_is_minus_normal_and_orthonormal(base):
    rng = np.random.default_rng(0)
    n = _normals(rng)
    p = rng.uniform(-1000, 1000, n.shape)
    T = spray_frames(p, n, base=base)
    R = T[:, :3, :3]
    assert np.abs(R[:, :, 2] + n).max() < 1e-12
    assert np.abs(np.einsum("nji,njk->nik", R, R) - np.eye(3)).max() < 1e-12
    assert np.allclose(np.linalg.det(R), 1.0, atol=1e-12)
    assert np.array_equal(T[:, :3, 3], p)
    assert np.array_equal(T[:, 3], np.tile([0, 0, 0, 1.0], (len(p), 1)))


def test_degenerate_directions():
    up, down = np.array([[0, 0, 1.0]]), np.array([[0, 0, -1.0]])
    # roof (n = +z, spray straight down)
    assert np.allclose(spray_frames(np.zeros((1, 3)), up)[0, :3, :3], ROT_X_PI)
    assert np.allclose(spray_frames(np.zeros((1, 3)), up, base="up")[0, :3, :3], ROT_X_PI)
    # underside (n = -z, spray straight up)
    assert np.allclose(spray_frames(np.zeros((1, 3)), down)[0, :3, :3], np.eye(3))
    assert np.allclose(spray_frames(np.zeros((1, 3)), down, base="up")[0, :3, :3], np.eye(3))


def test_down_base_is_smooth_on_a_roof():
    rng = np.random.default_rng(2)
    tilt = rng.normal(scale=1e-3, size=(200, 2))
    n = np.column_stack([tilt, np.ones(200)])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    R = spray_frames(np.zeros_like(n), n)[:, :3, :3]
    assert np.abs(R - ROT_X_PI).max() < 1e-2  # small rotations of Rot(x, π)
    R_up = spray_frames(np.zeros_like(n), n, base="up")[:, :3, :3]
    assert np.abs(R_up[:, :, 0] - R_up[0, :, 0]).max() > 1.0  # x axes flip (paper's n0)


def test_rotation_between_matches_rodrigues_reference():
    rng = np.random.default_rng(3)
    n0 = np.array([0.0, 0.0, 1.0])
    a = _normals(rng, 50)[:50]
    R = rotation_between(n0, a)
    for Ri, ai in zip(R, a, strict=True):
        axis = np.cross(n0, ai)
        theta = np.arctan2(np.linalg.norm(axis), n0 @ ai)
        k = axis / np.linalg.norm(axis)
        K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
        ref = np.eye(3) + np.sin(theta) * K + (1 - np.cos(theta)) * K @ K
        assert np.allclose(Ri, ref, atol=1e-12)


def test_bad_input():
    with pytest.raises(InputError):
        spray_frames(np.zeros((2, 3)), np.zeros((2, 3)))
    with pytest.raises(InputError):
        spray_frames(np.zeros((2, 3)), np.ones((3, 3)))
    with pytest.raises(InputError):
        spray_frames(np.zeros((1, 3)), np.ones((1, 3)), base="side")  # type: ignore[arg-type]

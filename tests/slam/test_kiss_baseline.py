"""KISS-ICP peer: deskew model vs the compiled preprocessor, trajectory on a synthetic room."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm, logm
from scipy.spatial.transform import Rotation

from airis.errors import InputError
from airis.slam.kiss_baseline import run_kiss_icp, se3_exp_apply, se3_log

# Walls without floor and ceiling in range (floor and ceiling rings are fixed in the sensor
# frame, and KISS-ICP's point-to-point ICP then underestimates the motion by ~25 % over the first
# frames of a map: a property of the peer, reported, not tested) plus boxes and pillars.
ROOM = (np.array([-10.0, -6.0, -40.0]), np.array([10.0, 6.0, 44.0]))
_rng = np.random.default_rng(5)
_PILLARS = []
for _ in range(14):
    _c = np.array([_rng.uniform(-9, 9), _rng.uniform(-5.5, 5.5)])
    if abs(_c[1]) < 1.2:
        _c[1] += 2.5 * np.sign(_c[1] + 1e-9)
    _w = _rng.uniform(0.2, 0.6, 2)
    _PILLARS.append((np.r_[_c - _w / 2, 0.0], np.r_[_c + _w / 2, 4.0]))
BOXES = [
    *_PILLARS,
    (np.array([2.0, 3.0, 0.0]), np.array([3.5, 4.5, 1.2])),
    (np.array([-6.0, -5.0, 0.0]), np.array([-4.0, -3.5, 2.5])),
    (np.array([6.0, -4.0, 0.0]), np.array([7.0, -1.0, 3.0])),
    (np.array([-2.0, 4.0, 2.5]), np.array([0.0, 6.0, 4.0])),
]


def _cast(o, d):
    """Ranges of rays o + r d inside ROOM against its walls and the solid BOXES (slab test)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / d
        a, b = (ROOM[0] - o) * inv, (ROOM[1] - o) * inv
        r = np.maximum(a, b).min(axis=1)
        for lo, hi in BOXES:
            a, b = (lo - o) * inv, (hi - o) * inv
            tin, tout = np.minimum(a, b).max(axis=1), np.maximum(a, b).min(axis=1)
            hit = (tin <= tout) & (tin > 0)
            r = np.where(hit & (tin < r), tin, r)
    return r


def _pose(t):
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler("z", 0.25 * t + 0.1).as_matrix()
    T[:3, 3] = [-4.0 + 1.2 * t, 0.3 * np.sin(t), 1.5 + 0.02 * np.sin(11.3 * t)]
    return T


def _sweep(stamp, rng, n_cols=900, noise=0.01):
    """A VLP-16-like skewed sweep: column c fires at c / n_cols * 0.1 s."""
    el = np.deg2rad(-15.0 + 2.0 * np.arange(16))
    az = 2 * np.pi * np.arange(n_cols) / n_cols
    E, A = np.meshgrid(el, az, indexing="ij")
    d_s = np.stack([np.cos(E) * np.cos(A), np.cos(E) * np.sin(A), np.sin(E)], -1).reshape(-1, 3)
    t_rel = np.broadcast_to(np.arange(n_cols) / n_cols * 0.1, E.shape).reshape(-1)
    T = np.stack([_pose(stamp + t) for t in np.arange(n_cols) / n_cols * 0.1])
    Tk = T[np.tile(np.arange(n_cols), 16)]
    o = Tk[:, :3, 3]
    d = np.einsum("nij,nj->ni", Tk[:, :3, :3], d_s)
    r = _cast(o, d) + rng.normal(0.0, noise, len(o))
    return d_s * r[:, None], t_rel


def test_deskew_model_equals_kiss_preprocessor():
    from kiss_icp.preprocess import Preprocessor

    rng = np.random.default_rng(0)
    p = rng.uniform(-10, 10, (400, 3))
    t = np.linspace(0.0, 0.1, 400)
    delta = np.eye(4)
    delta[:3, :3] = Rotation.from_rotvec([0.02, -0.01, 0.09]).as_matrix()
    delta[:3, 3] = [0.15, 0.02, -0.01]
    ref_end = Preprocessor(1e3, 0.0, True, 1).preprocess(p, t, delta)  # KISS: frame at t_max
    ours_stamp = se3_exp_apply(se3_log(delta), t / 0.1, p)  # ours: frame at the stamp
    ours_end = ours_stamp @ np.linalg.inv(delta)[:3, :3].T + np.linalg.inv(delta)[:3, 3]
    assert ref_end.shape == p.shape
    assert np.abs(ours_end - ref_end).max() < 1e-9
    # log/exp against scipy's matrix logarithm
    X = np.real(logm(delta))
    assert np.allclose(se3_log(delta), np.r_[X[2, 1], X[0, 2], X[1, 0], X[:3, 3]], atol=1e-12)
    assert np.allclose(
        se3_exp_apply(se3_log(delta), np.full(1, 0.3), p[:1]),
        (expm(0.3 * X) @ np.r_[p[0], 1.0])[:3],
        atol=1e-12,
    )


@pytest.mark.parametrize("deskew", [True, False])
def test_trajectory_close_to_truth(deskew):
    rng = np.random.default_rng(1)
    stamps = 0.1 * np.arange(20)
    sweeps = [(s, *_sweep(s, rng)) for s in stamps]
    res = run_kiss_icp(
        sweeps, deskew=deskew, max_range=30.0, voxel_size=0.25, T_world_start=_pose(0.0)
    )
    truth = np.stack([_pose(s) for s in stamps])
    assert res.poses.shape == (20, 4, 4) and len(res.ms_per_scan) == 20
    assert np.allclose(res.stamps, stamps)
    assert np.allclose(res.poses[0], truth[0])
    err = np.linalg.norm(res.poses[:, :3, 3] - truth[:, :3, 3], axis=1)
    assert err.max() < 0.08  # 2.3 m travelled at 1.2 m/s and 14 deg/s
    # frame-to-frame motion after the first frames (skewed map, no velocity yet)
    dE = np.linalg.inv(res.poses[:-1]) @ res.poses[1:]
    dT = np.linalg.inv(truth[:-1]) @ truth[1:]
    d_err = np.linalg.norm(dE[5:, :3, 3] - dT[5:, :3, 3], axis=1)
    rot = Rotation.from_matrix(np.swapaxes(dT[5:, :3, :3], 1, 2) @ dE[5:, :3, :3]).magnitude()
    assert d_err.max() < 0.03
    assert np.rad2deg(rot.max()) < 0.35


def test_bad_input():
    with pytest.raises(InputError, match="no sweeps"):
        run_kiss_icp([])
    with pytest.raises(InputError, match="increasing"):
        run_kiss_icp([(0.0, np.zeros((5, 3)), None), (0.0, np.zeros((5, 3)), None)])

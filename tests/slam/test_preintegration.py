"""Eq. 3 (gtsam vs an independent numpy product) and Eq. 9 (zero at the true states)."""

from __future__ import annotations

from types import SimpleNamespace

import gtsam
import numpy as np
import pytest
from gtsam.symbol_shorthand import B, V, X
from scipy.spatial.transform import Rotation

from airis.errors import InputError
from airis.slam.imu_propagation import GRAVITY, ImuState, propagate
from airis.slam.preintegration import (
    ImuNoise,
    imu_residual,
    make_params,
    preintegrate,
    preintegrate_numpy,
)

DT = 0.005
BA = np.array([0.05, -0.02, 0.03])
BG = np.array([0.004, -0.003, 0.002])


def random_imu(seed=0, n=200, w_scale=0.8, fixed_axis=False):
    rng = np.random.default_rng(seed)
    t = 1.0 + np.arange(n + 1) * DT + np.concatenate([[0], rng.uniform(-5e-4, 5e-4, n - 1), [0]])
    acc = rng.normal(0, 1.5, (n + 1, 3)) + np.array([0, 0, 9.8])
    if fixed_axis:  # rate of varying magnitude about one fixed axis
        gyro = BG + np.outer(rng.uniform(-1, 1, n + 1), [0.3, -0.5, 0.8])
    else:
        gyro = rng.normal(0, w_scale, (n + 1, 3))
    return SimpleNamespace(t=t, acc=acc, gyro=gyro)


def test_gtsam_manifold_equals_numpy_eq3():
    imu = random_imu()
    pim = preintegrate(make_params(), imu, imu.t[0], imu.t[-1], np.r_[BA, BG], manifold=True)
    dp, dv, dR = preintegrate_numpy(imu.t[:-1], imu.acc[:-1], imu.gyro[:-1], BA, BG, imu.t[-1])
    assert pim.deltaTij() == pytest.approx(1.0, abs=1e-12)
    assert np.abs(pim.deltaPij() - dp).max() < 1e-6
    assert np.abs(pim.deltaVij() - dv).max() < 1e-6
    assert np.abs(pim.deltaRij().matrix() - dR).max() < 1e-6
    # in fact to rounding: the same discrete scheme
    assert np.abs(pim.deltaPij() - dp).max() < 1e-12


def test_numpy_eq3_uses_per_sample_dt():
    """ERRATA 05: with Δt_ij in every product term the rotation would be wildly wrong."""
    imu = random_imu(1)
    _, _, dR = preintegrate_numpy(imu.t[:-1], imu.acc[:-1], imu.gyro[:-1], BA, BG, imu.t[-1])
    dts = np.diff(imu.t)
    R_ref = Rotation.identity()
    for w, d in zip(imu.gyro[:-1] - BG, dts, strict=True):
        R_ref = R_ref * Rotation.from_rotvec(w * d)
    assert np.allclose(dR, R_ref.as_matrix(), atol=1e-12)
    R_bad = Rotation.identity()
    for w in imu.gyro[:-1] - BG:
        R_bad = R_bad * Rotation.from_rotvec(w * 1.0)
    assert np.abs(R_bad.as_matrix() - dR).max() > 0.1


def test_gtsam_tangent_close_to_eq3():
    """The factor-ready tangent preintegration: exact for a fixed rate axis, O(δt |ω|²) else."""
    params = make_params()
    for fixed, tol in ((True, 1e-9), (False, 2e-5)):
        imu = random_imu(2, w_scale=0.3, fixed_axis=fixed)
        pim = preintegrate(params, imu, imu.t[0], imu.t[-1], np.r_[BA, BG])
        dp, dv, dR = preintegrate_numpy(imu.t[:-1], imu.acc[:-1], imu.gyro[:-1], BA, BG, imu.t[-1])
        err = max(
            np.abs(pim.deltaPij() - dp).max(),
            np.abs(pim.deltaVij() - dv).max(),
            np.abs(pim.deltaRij().matrix() - dR).max(),
        )
        assert err < tol


def test_preintegrate_sub_interval_holds_samples():
    """[t0, t1] inside the samples: the sample before t0 holds from t0, the one before t1 to t1."""
    imu = random_imu(3)
    t0, t1 = imu.t[3] + 0.002, imu.t[50] + 0.001
    pim = preintegrate(make_params(), imu, t0, t1, np.r_[BA, BG], manifold=True)
    sel = slice(3, 51)
    t = imu.t[sel].copy()
    t[0] = t0
    dp, _, dR = preintegrate_numpy(t, imu.acc[sel], imu.gyro[sel], BA, BG, t1)
    assert pim.deltaTij() == pytest.approx(t1 - t0, abs=1e-12)
    assert np.abs(pim.deltaPij() - dp).max() < 1e-12
    assert np.abs(pim.deltaRij().matrix() - dR).max() < 1e-12


def _true_states(imu):
    """States i (at t[0]) and j (at t[-1]) by world-frame integration of the same samples."""
    R0 = Rotation.from_euler("xyz", [0.1, -0.05, 1.2]).as_matrix()
    si = ImuState(
        float(imu.t[0]), R0, np.array([1.0, 2.0, 0.5]), np.array([0.8, -0.3, 0.1]), BA, BG
    )
    tr = propagate(si, imu, float(imu.t[-1]))
    sj = ImuState(float(imu.t[-1]), tr.R[-1], tr.p[-1], tr.v[-1], BA, BG)
    return si, sj


def _values(si, sj):
    vals = gtsam.Values()
    for k, s in enumerate((si, sj)):
        vals.insert(X(k), gtsam.Pose3(gtsam.Rot3(s.R), s.p))
        vals.insert(V(k), s.v)
        vals.insert(B(k), gtsam.imuBias.ConstantBias(s.ba, s.bg))
    return vals


def test_eq9_zero_at_true_states_gtsam():
    imu = random_imu(4, fixed_axis=True)
    si, sj = _true_states(imu)
    params = make_params()
    pim = preintegrate(params, imu, si.t, sj.t, np.r_[BA, BG])
    vals = _values(si, sj)
    f = gtsam.CombinedImuFactor(X(0), V(0), X(1), V(1), B(0), B(1), pim)
    assert np.abs(f.unwhitenedError(vals)).max() < 1e-9
    pim2 = gtsam.PreintegratedImuMeasurements(params, gtsam.imuBias.ConstantBias(BA, BG))
    t = imu.t
    for k in range(len(t) - 1):
        pim2.integrateMeasurement(imu.acc[k], imu.gyro[k], t[k + 1] - t[k])
    f2 = gtsam.ImuFactor(X(0), V(0), X(1), V(1), B(0), pim2)
    assert np.abs(f2.unwhitenedError(vals)).max() < 1e-9
    # a 1 cm shift of the end position is seen, rotated into frame i
    sj2 = sj._replace(p=sj.p + np.array([0.01, 0, 0]))
    e = f.unwhitenedError(_values(si, sj2))
    # gtsam: [rot, pos, vel, ba, bg], predicted minus actual, in the predicted frame j
    assert np.allclose(e[3:6], -sj.R.T @ [0.01, 0, 0], atol=1e-9)
    assert np.abs(np.delete(e, [3, 4, 5])).max() < 1e-9


def test_eq9_numpy_zero_at_true_states_and_sensitive():
    imu = random_imu(5)  # general rates: the numpy Eq. 3 matches the true states exactly
    si, sj = _true_states(imu)
    dp, dv, dR = preintegrate_numpy(imu.t[:-1], imu.acc[:-1], imu.gyro[:-1], BA, BG, imu.t[-1])
    dt = sj.t - si.t
    r = imu_residual(si, sj, dp, dv, dR, dt, GRAVITY)
    assert r.shape == (15,) and np.abs(r).max() < 1e-9
    q = Rotation.from_matrix(dR).as_quat()
    assert np.abs(imu_residual(si, sj, dp, dv, q, dt)).max() < 1e-9
    # each block sees its own perturbation
    d = np.array([1e-3, -2e-3, 0.5e-3])
    cases = {
        "p": (sj._replace(p=sj.p + d), slice(0, 3), si.R.T @ d),
        "v": (sj._replace(v=sj.v + d), slice(3, 6), si.R.T @ d),
        "q": (sj._replace(R=sj.R @ Rotation.from_rotvec(d).as_matrix()), slice(6, 9), d),
        "ba": (sj._replace(ba=sj.ba + d), slice(9, 12), d),
        "bg": (sj._replace(bg=sj.bg + d), slice(12, 15), d),
    }
    for sjp, block, expect in cases.values():
        rp = imu_residual(si, sjp, dp, dv, dR, dt)
        assert np.allclose(rp[block], expect, atol=1e-8)
        others = np.delete(rp, np.arange(15)[block])
        assert np.abs(others).max() < 1e-9


def test_eq9_numpy_matches_gtsam_error_near_truth():
    """Perturbed states: numpy Eq. 9 = gtsam's CombinedImuFactor error (reordered) to 2nd order."""
    imu = random_imu(6, fixed_axis=True)
    si, sj = _true_states(imu)
    rng = np.random.default_rng(7)
    sj = sj._replace(
        p=sj.p + rng.normal(0, 1e-4, 3),
        v=sj.v + rng.normal(0, 1e-4, 3),
        R=sj.R @ Rotation.from_rotvec(rng.normal(0, 1e-4, 3)).as_matrix(),
        ba=sj.ba + 1e-5,
    )
    pim = preintegrate(make_params(), imu, si.t, sj.t, np.r_[BA, BG])
    f = gtsam.CombinedImuFactor(X(0), V(0), X(1), V(1), B(0), B(1), pim)
    e = f.unwhitenedError(_values(si, sj))
    dR = pim.deltaRij().matrix()
    r = imu_residual(si, sj, pim.deltaPij(), pim.deltaVij(), dR, sj.t - si.t)
    # gtsam's error is (predicted ⊖ actual) in the predicted frame j (R_i ΔR): rotate and negate;
    # they agree to first order: second-order terms of 1e-4 perturbations are ~1e-8
    ref = np.r_[-dR @ e[3:6], -dR @ e[6:9], -e[0:3], -e[9:15]]
    assert np.abs(r).max() > 1e-4
    assert np.allclose(r, ref, atol=5e-8)


def test_params_from_noise():
    n = ImuNoise(acc_noise=0.03, gyro_noise=0.004)
    p = make_params(n)
    assert np.allclose(p.getAccelerometerCovariance(), np.eye(3) * 0.03**2)
    assert np.allclose(p.getGyroscopeCovariance(), np.eye(3) * 0.004**2)
    assert np.allclose(p.getBiasAccCovariance(), np.eye(3) * 5e-4**2)
    assert np.allclose(p.getBiasOmegaCovariance(), np.eye(3) * 2e-5**2)
    assert np.allclose(p.n_gravity, [0, 0, -9.80665])
    with pytest.raises(InputError, match="acc_noise"):
        ImuNoise(acc_noise=-1.0)

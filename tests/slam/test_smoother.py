"""The fixed-lag smoother on an analytic walk: accuracy, biases, GPS, frames, reset, speed."""

from __future__ import annotations

import time
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from airis.errors import InputError
from airis.slam.smoother import DEFAULT_T_L1_I, FixedLagSmoother, PriorSigmas

G = np.array([0.0, 0.0, -9.80665])
RADIUS, SPEED = 6.0, 1.2


def l1_pose(t: np.ndarray) -> np.ndarray:
    """Analytic L1 poses (K, 4, 4): a circle at 1.2 m/s, 1 cm bounce at 1.8 Hz, ±1.5° sway."""
    t = np.atleast_1d(t)
    ang = SPEED / RADIUS * t
    p = np.stack(
        [
            RADIUS * np.sin(ang),
            RADIUS * (1 - np.cos(ang)),
            1.9 + 0.01 * np.sin(2 * np.pi * 1.8 * t),
        ],
        axis=1,
    )
    sway = np.deg2rad(1.5)
    rpy = np.stack(
        [sway * np.sin(2 * np.pi * 0.9 * t), 0.5 * sway * np.sin(2 * np.pi * 1.8 * t + 0.3), ang],
        axis=1,
    )
    T = np.zeros((len(t), 4, 4))
    T[:, :3, :3] = Rotation.from_euler("xyz", rpy).as_matrix()
    T[:, :3, 3] = p
    T[:, 3, 3] = 1
    return T


def imu_readings(t: np.ndarray, T_L1_I: np.ndarray, h: float = 1e-4):
    """Noise-free specific force and rate of the IMU at ``t`` (central differences)."""
    T = l1_pose(np.concatenate([t - h, t, t + h])) @ T_L1_I
    n = len(t)
    Tm, T0, Tp = T[:n], T[n : 2 * n], T[2 * n :]
    acc_w = (Tp[:, :3, 3] - 2 * T0[:, :3, 3] + Tm[:, :3, 3]) / h**2
    f_b = np.einsum("kji,kj->ki", T0[:, :3, :3], acc_w - G)
    dR = np.einsum("kji,kjl->kil", Tm[:, :3, :3], Tp[:, :3, :3])
    w_b = Rotation.from_matrix(dR).as_rotvec() / (2 * h)
    return f_b, w_b


def imu_velocity(t: float, T_L1_I: np.ndarray, h: float = 1e-5) -> np.ndarray:
    T = l1_pose(np.array([t - h, t + h])) @ T_L1_I
    return (T[1, :3, 3] - T[0, :3, 3]) / (2 * h)


def simulate(duration=20.0, ba=(0, 0, 0), bg=(0, 0, 0), T_L1_I=DEFAULT_T_L1_I):
    """IMU at 200 Hz, sampled at the middle of each hold (so the zero-order hold is O(dt²))."""
    dt = 0.005
    t_imu = np.arange(0, duration + 1e-9, dt)
    f, w = imu_readings(t_imu + dt / 2, T_L1_I)
    return t_imu, f + np.asarray(ba), w + np.asarray(bg)


def run_smoother(duration, ba, bg, seed=0, gps_every=None, **kw):
    rng = np.random.default_rng(seed)
    t_imu, acc, gyro = simulate(duration, ba, bg)
    sm = FixedLagSmoother(**kw)
    T0 = l1_pose(np.array([0.0]))[0]
    v0_L1 = (l1_pose(np.array([1e-5]))[0, :3, 3] - l1_pose(np.array([-1e-5]))[0, :3, 3]) / 2e-5
    sm.add_imu(t_imu[:1], acc[:1], gyro[:1])
    sm.initialize(0.0, T0, v0_L1, np.zeros(6), PriorSigmas(vel=0.05))
    sig = np.array([np.deg2rad(0.1)] * 3 + [0.01] * 3)
    out, times = [], []
    scans = np.arange(1, round(duration * 10) + 1) * 0.1
    j = 1
    for ts in scans:
        e = np.searchsorted(t_imu, ts, side="right")
        sm.add_imu(t_imu[j:e], acc[j:e], gyro[j:e])
        j = e
        T = l1_pose(np.array([ts]))[0]
        noise = Rotation.from_rotvec(rng.normal(0, sig[:3])).as_matrix()
        Tm = T.copy()
        Tm[:3, :3] = T[:3, :3] @ noise
        Tm[:3, 3] += T[:3, :3] @ rng.normal(0, sig[3:])
        if gps_every and round(ts * 10) % gps_every == 0:
            sm.add_gps(ts - 0.03, l1_pose(np.array([ts - 0.03]))[0, :3, 3], [0.04, 0.04, 0.04])
        t0 = time.perf_counter()
        est = sm.add_scan(ts, Tm, sigma=sig)
        times.append(time.perf_counter() - t0)
        out.append(est)
    return sm, scans, out, np.array(times)


@pytest.fixture(scope="module")
def biased_run():
    ba = np.array([0.05, -0.03, 0.04])
    bg = np.deg2rad([0.3, -0.2, 0.25])
    return ba, bg, run_smoother(20.0, ba, bg)


def test_imu_readings_are_consistent():
    """Reference check: the IMU of the test retraces the analytic walk (independent integrator)."""
    t_imu, acc, gyro = simulate(2.0)
    T = l1_pose(np.array([0.0]))[0] @ DEFAULT_T_L1_I
    R, p, v = Rotation.from_matrix(T[:3, :3]), T[:3, 3].copy(), imu_velocity(0.0, DEFAULT_T_L1_I)
    for k in range(len(t_imu) - 1):
        a = R.apply(acc[k]) + G
        p, v = p + v * 0.005 + 0.5 * a * 0.005**2, v + a * 0.005
        R = R * Rotation.from_rotvec(gyro[k] * 0.005)
    Tt = l1_pose(np.array([t_imu[-1]]))[0] @ DEFAULT_T_L1_I
    assert np.linalg.norm(p - Tt[:3, 3]) < 1e-3
    assert np.linalg.norm((R.inv() * Rotation.from_matrix(Tt[:3, :3])).as_rotvec()) < 1e-5


def test_estimates_track_truth_and_recover_biases(biased_run):
    ba, bg, (sm, scans, out, _) = biased_run
    T_true = l1_pose(scans)
    pos_err = np.array(
        [np.linalg.norm(e.T_W_L1[:3, 3] - T[:3, 3]) for e, T in zip(out, T_true, strict=True)]
    )
    rot_err = np.array(
        [
            np.linalg.norm(Rotation.from_matrix(e.T_W_L1[:3, :3].T @ T[:3, :3]).as_rotvec())
            for e, T in zip(out, T_true, strict=True)
        ]
    )
    assert pos_err.max() < 0.02 and np.sqrt(np.mean(pos_err**2)) < 0.012
    # the raw measurements have a 0.17° rms rotation error (0.1° per axis)
    assert np.rad2deg(rot_err).max() < 0.25 and np.rad2deg(np.sqrt(np.mean(rot_err**2))) < 0.1
    # velocity of the L1 origin (with the lever-arm term) after the transient
    v_true = np.array(
        [
            (l1_pose(np.array([s + 1e-5]))[0] - l1_pose(np.array([s - 1e-5]))[0])[:3, 3] / 2e-5
            for s in scans
        ]
    )
    v_err = np.linalg.norm(np.array([e.v_W for e in out]) - v_true, axis=1)
    assert v_err[20:].max() < 0.05
    # the lever-arm term ω × r matters: the IMU's own velocity is a worse L1 velocity
    v_imu_err = np.linalg.norm(np.array([e.v_W_I for e in out]) - v_true, axis=1)
    rms = np.sqrt(np.mean(v_err[20:] ** 2))
    assert rms < 0.02 and rms < 0.7 * np.sqrt(np.mean(v_imu_err[20:] ** 2))
    # biases recovered within 30 % by the end of the run
    b = out[-1].bias
    assert np.linalg.norm(b[:3] - ba) < 0.3 * np.linalg.norm(ba)
    assert np.linalg.norm(b[3:] - bg) < 0.3 * np.linalg.norm(bg)
    # the covariance is a sane SPD matrix of the order of the 1 cm measurement noise
    # the window keeps 3 s of states (31 at 10 Hz) and iSAM2 marginalized the rest
    assert len(sm.state_times()) == 31 and sm.state_times()[-1] == pytest.approx(20.0)
    assert len(sm._smoother.timestamps()) == 3 * 31
    cov = sm.position_covariance()
    assert np.allclose(cov, cov.T) and np.all(np.linalg.eigvalsh(cov) > 0)
    assert 1e-3 < np.sqrt(np.trace(cov) / 3) < 0.02


def test_add_scan_is_fast(biased_run):
    *_, times = biased_run[2]
    assert np.median(times[30:]) < 0.005


def test_predict_and_motion_follow_the_imu(biased_run):
    ba, bg, (sm, scans, out, _) = biased_run
    t_last = scans[-1]
    # feed 0.1 s of IMU past the last state: the prediction tracks the truth to ~mm
    t_imu, acc, gyro = simulate(20.3, ba, bg)
    sel = (t_imu > t_last) & (t_imu <= t_last + 0.1 + 1e-9)
    sm.add_imu(t_imu[sel], acc[sel], gyro[sel])
    T_pred, _ = sm.predict(t_last + 0.1)
    T_true = l1_pose(np.array([t_last + 0.1]))[0]
    assert np.linalg.norm(T_pred[:3, 3] - T_true[:3, 3]) < 0.02
    dp = T_pred[:3, 3] - out[-1].T_W_L1[:3, 3]
    assert np.linalg.norm(dp - (T_true[:3, 3] - l1_pose(np.array([t_last]))[0, :3, 3])) < 0.005
    times = t_last + np.linspace(0, 0.1, 7)
    M = sm.motion(times)
    assert M.shape == (7, 4, 4)
    assert np.allclose(M[-1], T_pred, atol=1e-12)
    assert np.allclose(M[0], out[-1].T_W_L1, atol=1e-9)
    rel_true = np.linalg.inv(l1_pose(times[:1])[0]) @ l1_pose(times)
    rel_est = np.linalg.inv(M[0]) @ M
    assert np.abs(rel_est[:, :3, 3] - rel_true[:, :3, 3]).max() < 0.003


def test_gps_factor_uses_the_antenna_lever_arm():
    """GPSFactorArm at the L1 origin: zero error at the true IMU pose; GPSFactor (no arm) is off."""
    import gtsam

    T_W_L1 = l1_pose(np.array([3.0]))[0]
    T_W_I = T_W_L1 @ DEFAULT_T_L1_I
    lever = np.linalg.inv(DEFAULT_T_L1_I)[:3, 3]
    f = gtsam.GPSFactorArm(0, T_W_L1[:3, 3], lever, gtsam.noiseModel.Isotropic.Sigma(3, 1.0))
    vals = gtsam.Values()
    vals.insert(0, gtsam.Pose3(T_W_I))
    assert np.abs(f.unwhitenedError(vals)).max() < 1e-12
    g = gtsam.GPSFactor(0, T_W_L1[:3, 3], gtsam.noiseModel.Isotropic.Sigma(3, 1.0))
    assert np.linalg.norm(g.unwhitenedError(vals)) > 0.1


def test_gps_pulls_a_biased_track():
    """Scan poses with a 0.3 m offset in x; precise GPS fixes pull the estimate to the truth."""
    rng = np.random.default_rng(1)
    t_imu, acc, gyro = simulate(6.0)
    sm = FixedLagSmoother()
    T0 = l1_pose(np.array([0.0]))[0]
    v0 = (l1_pose(np.array([1e-5]))[0, :3, 3] - l1_pose(np.array([-1e-5]))[0, :3, 3]) / 2e-5
    sm.add_imu(t_imu[:1], acc[:1], gyro[:1])
    sm.initialize(0.0, T0, v0, prior_sigmas=PriorSigmas(trans=1.0))
    sig = np.array([1e-3] * 3 + [0.5] * 3)
    j = 1
    for ts in np.arange(1, 61) * 0.1:
        e = np.searchsorted(t_imu, ts, side="right")
        sm.add_imu(t_imu[j:e], acc[j:e], gyro[j:e])
        j = e
        Tm = l1_pose(np.array([ts]))[0]
        Tm[:3, 3] += [0.3, 0, 0]
        if round(ts * 10) % 2 == 0:
            p = l1_pose(np.array([ts - 0.02]))[0, :3, 3] + rng.normal(0, 0.02, 3)
            sm.add_gps(ts - 0.02, p, [4e-4] * 3)
        est = sm.add_scan(ts, Tm, sigma=sig)
    err = est.T_W_L1[:3, 3] - l1_pose(np.array([6.0]))[0, :3, 3]
    assert np.linalg.norm(err) < 0.05
    assert np.sqrt(est.cov_position[0, 0]) < 0.1


def test_information_equals_sigma():
    """A diagonal information matrix gives the same estimate as the equivalent sigmas."""
    t_imu, acc, gyro = simulate(1.0)
    sig = np.array([2e-3] * 3 + [0.02] * 3)
    res = []
    for use_info in (False, True):
        sm = FixedLagSmoother()
        sm.add_imu(t_imu, acc, gyro)
        sm.initialize(0.0, l1_pose(np.array([0.0]))[0], imu_velocity(0.0, np.eye(4)))
        for ts in np.arange(1, 6) * 0.1:
            Tm = l1_pose(np.array([ts]))[0]
            Tm[:3, 3] += 0.01
            kw = {"information": np.diag(sig**-2)} if use_info else {"sigma": sig}
            est = sm.add_scan(ts, Tm, **kw)
        res.append(est.T_W_L1)
    assert np.allclose(res[0], res[1], atol=1e-9)


def test_reset_on_failure(monkeypatch):
    t_imu, acc, gyro = simulate(1.0)
    sm = FixedLagSmoother()
    sm.add_imu(t_imu, acc, gyro)
    sm.initialize(0.0, l1_pose(np.array([0.0]))[0])
    sig = [1e-3] * 3 + [0.01] * 3
    sm.add_scan(0.1, l1_pose(np.array([0.1]))[0], sigma=sig)

    class Failing:
        def update(self, *a, **k):
            raise RuntimeError("Indeterminant linear system detected")

    monkeypatch.setattr(sm, "_smoother", Failing())
    est = sm.add_scan(0.2, l1_pose(np.array([0.2]))[0], sigma=sig)
    assert est.reset
    assert np.allclose(est.T_W_L1, l1_pose(np.array([0.2]))[0], atol=1e-9)
    est = sm.add_scan(0.3, l1_pose(np.array([0.3]))[0], sigma=sig)
    assert not est.reset


def test_bad_input():
    sm = FixedLagSmoother()
    with pytest.raises(ValueError):
        sm.add_scan(0.1, np.eye(4), sigma=[0.1] * 6)
    sm.initialize(0.0, np.eye(4))
    sm.add_imu([0.0, 0.005], np.zeros((2, 3)), np.zeros((2, 3)))
    with pytest.raises(InputError, match="not increasing"):
        sm.add_imu([0.005], np.zeros((1, 3)), np.zeros((1, 3)))
    with pytest.raises(InputError, match="sigma"):
        sm.add_scan(0.1, np.eye(4), sigma=[0.1] * 5)
    with pytest.raises(InputError, match="not after"):
        sm.add_scan(0.0, np.eye(4), sigma=[0.1] * 6)
    with pytest.raises(InputError):
        FixedLagSmoother(window_s=0)


def test_transform_world_moves_the_prediction():
    t_imu, acc, gyro = simulate(1.0)
    sm = FixedLagSmoother()
    sm.add_imu(t_imu[:1], acc[:1], gyro[:1])
    sm.initialize(0.0, l1_pose(np.array([0.0]))[0], imu_velocity(0.0, np.eye(4)))
    sm.add_imu(t_imu[1:21], acc[1:21], gyro[1:21])
    before = sm.add_scan(0.1, l1_pose(np.array([0.1]))[0], sigma=[1e-3] * 3 + [0.01] * 3)
    sm.add_imu(t_imu[21:41], acc[21:41], gyro[21:41])
    T_before, v_before = sm.predict(0.2)
    c, s = np.cos(0.7), np.sin(0.7)
    T_new_old = np.array([[c, -s, 0, 100.0], [s, c, 0, -20.0], [0, 0, 1, 3.0], [0, 0, 0, 1]])
    est = sm.transform_world(T_new_old)
    assert est.t == before.t and np.allclose(est.T_W_L1, T_new_old @ before.T_W_L1, atol=1e-12)
    assert np.allclose(est.bias, before.bias)
    T_after, v_after = sm.predict(0.2)
    assert np.allclose(T_after, T_new_old @ T_before, atol=1e-9)
    assert np.allclose(v_after, T_new_old[:3, :3] @ v_before, atol=1e-9)
    # and it keeps running in the new frame
    est = sm.add_scan(0.2, T_new_old @ l1_pose(np.array([0.2]))[0], sigma=[1e-3] * 3 + [0.01] * 3)
    assert not est.reset
    assert (
        np.linalg.norm(est.T_W_L1[:3, 3] - (T_new_old @ l1_pose(np.array([0.2]))[0])[:3, 3]) < 0.01
    )


def test_imu_states_fit_where_body_p_sensor_does_not():
    """The convention: IMU states. gtsam's body_P_sensor (L1 states) drops the ω̇ × r term of the
    lever arm, so its IMU factor is far from zero at the true L1 states of a swaying walk."""
    import gtsam
    from gtsam.symbol_shorthand import B, V, X

    from airis.slam.preintegration import make_params, preintegrate

    t_imu, acc, gyro = simulate(3.0)
    imu = SimpleNamespace(t=t_imu, acc=acc, gyro=gyro)
    for t0 in (1.0, 1.3, 2.1):
        errs = []
        for body_p_sensor in (False, True):
            p = make_params()
            T_X = np.eye(4) if body_p_sensor else DEFAULT_T_L1_I
            if body_p_sensor:
                p.setBodyPSensor(gtsam.Pose3(DEFAULT_T_L1_I))
            f = gtsam.CombinedImuFactor(
                X(0), V(0), X(1), V(1), B(0), B(1), preintegrate(p, imu, t0, t0 + 0.1)
            )
            vals = gtsam.Values()
            for k, t in enumerate((t0, t0 + 0.1)):
                T = l1_pose(np.array([t - 1e-5, t, t + 1e-5])) @ T_X
                vals.insert(X(k), gtsam.Pose3(T[1]))
                vals.insert(V(k), (T[2, :3, 3] - T[0, :3, 3]) / 2e-5)
                vals.insert(B(k), gtsam.imuBias.ConstantBias())
            errs.append(np.abs(f.unwhitenedError(vals)[6:9]).max())  # velocity residual
        assert errs[0] < 1e-3 < 5e-3 < errs[1]


def test_pose_noise_is_in_the_l1_frame():
    """Tight L1 translation, loose rotation; measurements rotated 2° about the L1 origin: the
    estimate keeps the L1 positions (the adjoint moves the noise to the IMU correctly) while the
    IMU holds the rotation. Sigmas applied in the IMU frame would shift L1 by ~5 mm."""
    t_imu, acc, gyro = simulate(1.0)
    sm = FixedLagSmoother()
    sm.add_imu(t_imu[:1], acc[:1], gyro[:1])
    sm.initialize(0.0, l1_pose(np.array([0.0]))[0], imu_velocity(0.0, np.eye(4)))
    wobble = np.eye(4)
    wobble[:3, :3] = Rotation.from_rotvec(np.deg2rad([0, 2.0, 0])).as_matrix()
    j = 1
    for ts in np.arange(1, 6) * 0.1:
        e = np.searchsorted(t_imu, ts, side="right")
        sm.add_imu(t_imu[j:e], acc[j:e], gyro[j:e])
        j = e
        T = l1_pose(np.array([ts]))[0]
        est = sm.add_scan(ts, T @ wobble, sigma=[0.5] * 3 + [1e-4] * 3)
        assert np.linalg.norm(est.T_W_L1[:3, 3] - T[:3, 3]) < 5e-4
    ang = Rotation.from_matrix(est.T_W_L1[:3, :3].T @ T[:3, :3]).magnitude()
    assert np.rad2deg(ang) < 0.2

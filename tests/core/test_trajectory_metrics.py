"""Trajectory metrics against evo's Python API (evo 1.38) and analytic cases."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from airis.core.trajectory import PoseTrajectory
from airis.core.trajectory_metrics import (
    associate,
    ate,
    closure,
    matching_indices,
    path_pairs,
    rpe,
    umeyama,
)
from airis.errors import InputError

evo_metrics = pytest.importorskip("evo.core.metrics")
from evo.core import filters, sync  # noqa: E402
from evo.core.trajectory import PoseTrajectory3D  # noqa: E402


def _walk(rng: np.random.Generator, t: np.ndarray) -> PoseTrajectory:
    """A smooth-ish 3D walk with turning orientation."""
    n = t.size
    v = np.cumsum(rng.normal(0.0, 0.3, (n, 3)), axis=0) * 0.05 + np.array([1.2, 0.3, 0.05])
    p = np.cumsum(v * np.gradient(t)[:, None], axis=0)
    rv = np.cumsum(rng.normal(0.0, 0.05, (n, 3)), axis=0)
    q = Rotation.from_rotvec(rv).as_quat()
    return PoseTrajectory(t, p, q, "ref")


def _noisy(rng, ref: PoseTrajectory, t: np.ndarray, sigma=0.05, drift=0.01) -> PoseTrajectory:
    """The reference sampled at ``t`` (nearest sample), rigidly moved, with noise and drift."""
    idx = np.clip(np.searchsorted(ref.t, t), 0, ref.n - 1)
    R0 = Rotation.from_euler("xyz", [3.0, -2.0, 40.0], degrees=True)
    p = R0.apply(ref.positions[idx]) + np.array([5.0, -2.0, 1.0])
    p += rng.normal(0.0, sigma, p.shape) + drift * np.arange(t.size)[:, None] * 0.01
    r = (
        R0
        * Rotation.from_quat(ref.quaternions[idx])
        * Rotation.from_rotvec(rng.normal(0.0, 0.02, (t.size, 3)))
    )
    return PoseTrajectory(t + rng.uniform(-0.003, 0.003, t.size), p, r.as_quat(), "est")


def _evo(traj) -> PoseTrajectory3D:
    q = np.asarray(traj.quaternions)
    return PoseTrajectory3D(
        positions_xyz=np.asarray(traj.positions),
        orientations_quat_wxyz=q[:, [3, 0, 1, 2]],
        timestamps=np.asarray(traj.t),
    )


@pytest.fixture(params=[0, 1, 2])
def pair(request):
    rng = np.random.default_rng(request.param)
    ref = _walk(rng, np.arange(0.0, 60.0, 0.02))  # 50 Hz ground truth
    est = _noisy(rng, ref, np.arange(0.05, 59.0, 0.1))  # 10 Hz estimate, jittered stamps
    return est, ref


def test_associate_matches_evo(pair):
    est, ref = pair
    for method, evo_method in (
        ("nearest", sync.SyncMethod.nearest_time),
        ("interpolate", sync.SyncMethod.interpolation),
    ):
        r_evo, e_evo = sync.associate_trajectories(
            _evo(ref), _evo(est), max_diff=0.01, sync_method=evo_method
        )
        e, r = associate(est, ref, 0.01, method)
        np.testing.assert_allclose(e.t, e_evo.timestamps, atol=1e-12)
        np.testing.assert_allclose(r.positions, r_evo.positions_xyz, atol=1e-9)
        np.testing.assert_allclose(e.positions, e_evo.positions_xyz, atol=1e-12)
        dots = np.abs(np.sum(r.quaternions[:, [3, 0, 1, 2]] * r_evo.orientations_quat_wxyz, 1))
        np.testing.assert_allclose(dots, 1.0, atol=1e-9)


def test_matching_indices_equals_evo_on_random_stamps():
    rng = np.random.default_rng(7)
    for _ in range(20):
        a = np.sort(rng.uniform(0, 10, 50))
        b = np.sort(rng.choice(np.round(rng.uniform(0, 10, 80), 2), 80))
        i1, i2 = matching_indices(a, b, 0.05)
        j1, j2 = sync.matching_time_indices(a, b, 0.05)
        assert i1.tolist() == j1 and i2.tolist() == j2


@pytest.mark.parametrize("align", ["se3", "sim3", "none"])
def test_ate_matches_evo_ape(pair, align):
    est, ref = pair
    r_evo, e_evo = sync.associate_trajectories(_evo(ref), _evo(est), max_diff=0.01)
    if align != "none":
        e_evo = copy.deepcopy(e_evo)
        e_evo.align(r_evo, correct_scale=align == "sim3")
    ape = evo_metrics.APE(evo_metrics.PoseRelation.translation_part)
    ape.process_data((r_evo, e_evo))
    stats = ape.get_all_statistics()
    ours = ate(est, ref, align)
    for key in ("rmse", "mean", "median", "max", "min", "std"):
        assert getattr(ours, key) == pytest.approx(stats[key], abs=1e-6)
    np.testing.assert_allclose(ours.errors, ape.error, atol=1e-6)
    z = e_evo.positions_xyz[:, 2] - r_evo.positions_xyz[:, 2]
    assert ours.z_rmse == pytest.approx(np.sqrt(np.mean(z**2)), abs=1e-6)
    if align != "none":
        assert ours.rmse < 0.5  # the rigid offset (5 m, 40 deg) is removed
        moved = _evo(est)
        moved.transform(ours.alignment)  # the 4x4 alignment is evo's
        r_m, e_m = sync.associate_trajectories(_evo(ref), moved, max_diff=0.01)
        err = np.linalg.norm(e_m.positions_xyz - r_m.positions_xyz, axis=1)
        np.testing.assert_allclose(err, ours.errors, atol=1e-6)


@pytest.mark.parametrize("all_pairs", [True, False])
def test_rpe_matches_evo(pair, all_pairs):
    est, ref = pair
    r_evo, e_evo = sync.associate_trajectories(_evo(ref), _evo(est), max_diff=0.01)
    out = rpe(est, ref, 1.0, "m", all_pairs=all_pairs)
    for relation, key in (
        (evo_metrics.PoseRelation.translation_part, "trans_rmse"),
        (evo_metrics.PoseRelation.rotation_angle_deg, "rot_rmse_deg"),
    ):
        m = evo_metrics.RPE(relation, 1.0, evo_metrics.Unit.meters, all_pairs=all_pairs)
        m.process_data((r_evo, e_evo))
        expect = m.get_statistic(evo_metrics.StatisticsType.rmse)
        assert getattr(out, key) == pytest.approx(expect, abs=1e-6)
        assert out.n == len(m.delta_ids)
    assert out.n > 20 and out.rpe_trans_m == out.trans_rmse


def test_path_pairs_equal_evo_with_standstills():
    rng = np.random.default_rng(3)
    steps = rng.uniform(0.0, 0.3, (400, 3)) * (rng.uniform(size=(400, 1)) > 0.3)  # repeats
    p = np.cumsum(steps, axis=0)
    poses = [np.block([[np.eye(3), x[:, None]], [np.zeros((1, 3)), 1.0]]) for x in p]
    for all_pairs in (True, False):
        expect = filters.filter_pairs_by_path(poses, 1.0, 0.1, all_pairs)
        got = path_pairs(p, 1.0, 0.1, all_pairs)
        assert [tuple(r) for r in got.tolist()] == expect


def test_umeyama_recovers_similarity():
    rng = np.random.default_rng(5)
    src = rng.normal(size=(50, 3))
    R = Rotation.from_rotvec([0.3, -1.0, 2.0]).as_matrix()
    dst = 2.5 * src @ R.T + np.array([1.0, 2.0, 3.0])
    R_e, t_e, s_e = umeyama(src, dst, with_scale=True)
    np.testing.assert_allclose(R_e, R, atol=1e-12)
    np.testing.assert_allclose(t_e, [1.0, 2.0, 3.0], atol=1e-12)
    assert s_e == pytest.approx(2.5, abs=1e-12)
    R_1, _, s_1 = umeyama(src, src @ R.T)
    np.testing.assert_allclose(R_1, R, atol=1e-12)
    assert s_1 == 1.0


def test_umeyama_degenerate_raises():
    line = np.outer(np.arange(10.0), [1.0, 0.0, 0.0])
    with pytest.raises(InputError, match="degenerate"):
        umeyama(line, line + 1.0)


def test_closure_eq10():
    t = np.arange(5.0)
    p = np.array([[1.0, 2.0, 3.0], [4, 5, 6], [0, 0, 0], [7, 7, 7], [1.3, 1.6, 3.2]])
    q = np.tile([0.0, 0.0, 0.0, 1.0], (5, 1))
    c = closure(PoseTrajectory(t, p, q))
    assert c.x_o == pytest.approx(0.3) and c.y_o == pytest.approx(0.4)
    assert c.z_o == pytest.approx(0.2)
    assert c.rte == pytest.approx(np.sqrt(0.09 + 0.16 + 0.04))


def test_no_matching_stamps_and_too_short():
    rng = np.random.default_rng(0)
    ref = _walk(rng, np.arange(0.0, 10.0, 0.1))
    far = PoseTrajectory(ref.t + 100.0, ref.positions, ref.quaternions)
    with pytest.raises(InputError, match="no matching stamps"):
        ate(far, ref)
    short = PoseTrajectory(ref.t[:3], ref.positions[:3] * 0.01, ref.quaternions[:3])
    with pytest.raises(InputError, match="too short"):
        rpe(short, ref)


def test_identical_trajectories_have_zero_error():
    rng = np.random.default_rng(1)
    ref = _walk(rng, np.arange(0.0, 30.0, 0.1))
    a = ate(ref, ref)
    r = rpe(ref, ref)
    assert a.rmse < 1e-9 and a.z_rmse < 1e-9
    assert r.trans_rmse < 1e-9 and r.rot_rmse_deg < 1e-6


def test_summary_combines_the_metrics(pair):
    from airis.core.trajectory_metrics import summary

    est, ref = pair
    s = summary(est, ref)
    assert s["ate_rmse"] == ate(est, ref).rmse
    assert s["ate_enu_rmse"] == ate(est, ref, "none").rmse > s["ate_rmse"]
    assert s["rpe_trans_m"] == rpe(est, ref).trans_rmse
    assert s["rte"] == closure(est).rte
    alone = summary(est, None)
    assert np.isnan(alone["ate_rmse"]) and alone["z_o"] == closure(est).z_o
    short = PoseTrajectory(est.t[:3], est.positions[:3] * 1e-3, est.quaternions[:3])
    assert np.isnan(summary(short, ref)["rpe_trans_m"])

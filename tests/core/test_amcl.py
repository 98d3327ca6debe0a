"""amcl: KLD bound against its closed form and the χ² quantile it approximates; the omni and
diff odometry models' sample moments against their formulas; gating, seeding, clustering;
tracking and global localisation on a small room with exact scans from an independent
grid ray caster (Amanatides–Woo); kidnapping recovered with α_slow/α_fast."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy.stats import chi2, norm

from airis.core.amcl import Amcl, AmclParams, kld_limit, sample_motion, wrap_angle
from airis.core.occupancy_grid import grid_from_rectangles
from airis.errors import InputError

FOV = math.radians(240.0)
ANGLES = np.linspace(-FOV / 2, FOV / 2, 61)

# a 6 m x 4.5 m room, 0.1 m walls, three boxes that break its symmetry
ROOM = grid_from_rectangles(
    (6.0, 4.5),
    0.05,
    [
        (0.0, 0.0, 6.0, 0.1),
        (0.0, 4.4, 6.0, 4.5),
        (0.0, 0.0, 0.1, 4.5),
        (5.9, 0.0, 6.0, 4.5),
        (1.0, 3.2, 1.6, 4.4),
        (3.6, 1.6, 4.2, 2.0),
        (5.1, 0.1, 5.9, 0.7),
    ],
)


def cast(grid, pose, angles, rmax=5.6):
    """Exact ranges from ``pose`` to the first occupied cell's boundary (inf: none by rmax)."""
    occ = grid.occupancy >= 65
    res, ox, oy = grid.resolution, grid.origin[0], grid.origin[1]
    h, w = occ.shape
    out = np.full(len(angles), np.inf)
    for k, a in enumerate(angles):
        dx, dy = math.cos(pose[2] + a), math.sin(pose[2] + a)
        fx, fy = (pose[0] - ox) / res, (pose[1] - oy) / res
        ix, iy = math.floor(fx), math.floor(fy)
        sx, sy = (1 if dx > 0 else -1), (1 if dy > 0 else -1)
        tdx = abs(res / dx) if dx != 0 else math.inf
        tdy = abs(res / dy) if dy != 0 else math.inf
        tx = ((ix + (sx > 0)) - fx) * res / dx if dx != 0 else math.inf
        ty = ((iy + (sy > 0)) - fy) * res / dy if dy != 0 else math.inf
        t = 0.0
        while t <= rmax and 0 <= ix < w and 0 <= iy < h:
            if occ[iy, ix]:
                out[k] = t
                break
            if tx < ty:
                t, tx, ix = tx, tx + tdx, ix + sx
            else:
                t, ty, iy = ty, ty + tdy, iy + sy
    out[out > rmax] = np.inf
    return out


LOOP = [(1.0, 1.0), (4.6, 1.0), (4.6, 2.8), (1.0, 2.8), (1.0, 1.0), (2.0, 1.0)]
#: where the kidnapped robot goes on: a loop in the room's upper right, facing the other way
KIDNAP_LOOP = [(5.2, 3.6), (2.8, 3.6), (2.8, 2.6), (5.2, 2.6), (5.2, 3.6), (4.0, 3.6)]


def odometry(path, start):
    """The odometry of a robot driving ``path`` whose odometer reads ``start`` at path[0]."""
    out = []
    for p in path:
        dx, dy = p[0] - path[0][0], p[1] - path[0][1]
        c, s = math.cos(start[2] - path[0][2]), math.sin(start[2] - path[0][2])
        out.append((start[0] + c * dx - s * dy, start[1] + s * dx + c * dy,
                    float(wrap_angle(start[2] + p[2] - path[0][2]))))  # fmt: skip
    return np.array(out)


def loop_path(corners=LOOP):
    """Poses along ``corners``, steps of 0.3 m at most, turning in place by halves."""
    poses = []
    for (x0, y0), (x1, y1) in itertools.pairwise(corners):
        yaw = math.atan2(y1 - y0, x1 - x0)
        if poses:
            prev = poses[-1][2]
            turn = float(wrap_angle(yaw - prev))
            for f in (0.5, 1.0):
                poses.append((x0, y0, prev + f * turn))
        n = max(1, round(math.hypot(x1 - x0, y1 - y0) / 0.3))
        for i in range(n + (not poses)):
            f = i / n if not poses else (i + 1) / n
            poses.append((x0 + f * (x1 - x0), y0 + f * (y1 - y0), yaw))
    return np.array(poses)


def run(amcl, truth, odom, rng, noise=0.01):
    errs = []
    for p, o in zip(truth, odom, strict=True):
        r = cast(ROOM, p, ANGLES)
        r = r + rng.normal(0, noise, r.size)
        amcl.update(o, r, ANGLES)
        est = amcl.estimate().pose
        errs.append((math.hypot(*(est[:2] - p[:2])), abs(float(wrap_angle(est[2] - p[2])))))
    return np.array(errs)


def test_cast_reference_against_geometry():
    r = cast(ROOM, (1.0, 1.0, 0.0), np.array([0.0, math.pi / 2, math.pi, -math.pi / 2]))
    np.testing.assert_allclose(r, [4.9, 2.2, 0.9, 0.9], atol=1e-12)


def test_kld_limit_closed_form_and_chi2():
    k = np.arange(1, 400)
    got = kld_limit(k, 0.01, 0.99, 1, 10**9)
    km1 = k[1:] - 1
    x = 1 - 2 / (9 * km1) + np.sqrt(2 / (9 * km1)) * 0.99
    np.testing.assert_array_equal(got[1:], np.ceil(km1 / 0.02 * x**3))
    assert got[0] == 10**9  # k = 1: max
    # Wilson–Hilferty ≈ χ²_{k−1}(Φ(z)) / (2ε) (Fox 2003), within 1 % for k > 10
    exact = chi2.ppf(norm.cdf(0.99), km1) / 0.02
    np.testing.assert_allclose(got[11:], exact[10:], rtol=0.01)
    np.testing.assert_array_equal(kld_limit([2, 50, 400], 0.01, 0.99, 100, 5000), [100, 2936, 5000])


def test_omni_motion_sample_moments():
    rng = np.random.default_rng(0)
    a = (0.1, 0.2, 0.3, 0.4, 0.5)
    old, new = np.array([1.0, 2.0, 0.3]), np.array([1.3, 2.4, 0.5])
    yaw_p = -1.2
    m = 200_000
    out = sample_motion(np.tile([5.0, -1.0, yaw_p], (m, 1)), old, new, a, "omni", rng)
    dt, dr = 0.5, 0.2
    st2 = a[2] * dt**2 + a[0] * dr**2
    sr2 = a[3] * dt**2 + a[1] * dr**2
    ss2 = a[0] * dr**2 + a[4] * dt**2
    b = math.atan2(0.4, 0.3) - 0.3 + yaw_p
    u, v = np.array([math.cos(b), math.sin(b)]), np.array([math.sin(b), -math.cos(b)])
    mean_xy = np.array([5.0, -1.0]) + dt * u
    cov_xy = st2 * np.outer(u, u) + ss2 * np.outer(v, v)
    se = np.sqrt(np.diag(cov_xy) / m)
    np.testing.assert_array_less(np.abs(out[:, :2].mean(0) - mean_xy), 5 * se)
    np.testing.assert_allclose(np.cov(out[:, :2].T), cov_xy, atol=5 * np.sqrt(2 / m) * st2)
    dyaw = wrap_angle(out[:, 2] - (yaw_p + dr))
    assert abs(dyaw.mean()) < 5 * math.sqrt(sr2 / m)
    assert dyaw.var() == pytest.approx(sr2, rel=0.02)
    assert abs(np.corrcoef(dyaw, out[:, 0])[0, 1]) < 0.01  # yaw noise independent


def test_diff_motion_sample_moments():
    rng = np.random.default_rng(1)
    a = (0.1, 0.2, 0.3, 0.4, 0.5)
    old, new = np.array([0.0, 0.0, 0.0]), np.array([0.4, 0.0, 0.0])  # straight ahead
    m = 200_000
    out = sample_motion(np.tile([1.0, 1.0, math.pi / 2], (m, 1)), old, new, a, "diff", rng)
    # rot1 = rot2 = 0: trans noise σ_t² = α3 t², each rotation noise σ_r² = α2 t²;
    # y − 1 = t̂ cos r̂1, x − 1 = −t̂ sin r̂1 with t̂ ~ N(t, σ_t²), r̂1 ~ N(0, σ_r²)
    t, st2, sr2 = 0.4, 0.3 * 0.16, 0.2 * 0.16
    ec, ec2 = math.exp(-sr2 / 2), (1 + math.exp(-2 * sr2)) / 2
    var_y = (t**2 + st2) * ec2 - (t * ec) ** 2
    var_x = (t**2 + st2) * (1 - ec2)
    assert out[:, 1].mean() == pytest.approx(1 + t * ec, abs=5 * math.sqrt(var_y / m))
    assert abs(out[:, 0].mean() - 1.0) < 5 * math.sqrt(var_x / m)
    assert np.var(out[:, 1]) == pytest.approx(var_y, rel=0.03)
    assert np.var(out[:, 0]) == pytest.approx(var_x, rel=0.03)
    assert np.var(wrap_angle(out[:, 2] - math.pi / 2)) == pytest.approx(2 * 0.2 * 0.16, rel=0.03)


def test_params_defaults_and_validation():
    p = AmclParams()
    assert (p.min_particles, p.max_particles, p.kld_err, p.kld_z) == (100, 5000, 0.01, 0.99)
    assert (p.update_min_d, p.update_min_a, p.resample_interval) == (0.2, math.pi / 6, 1)
    assert p.alphas == (0.2,) * 5 and p.odom_model == "omni" and p.laser_max_beams == 60
    with pytest.raises(InputError, match="odom_model"):
        AmclParams(odom_model="ackermann")
    with pytest.raises(InputError, match="max_particles"):
        AmclParams(min_particles=500, max_particles=100)
    with pytest.raises(InputError, match="recovery_alpha_fast"):
        AmclParams(recovery_alpha_fast=1.5)
    amcl = Amcl(ROOM, p, np.random.default_rng(0))
    with pytest.raises(InputError, match="cov"):
        amcl.init_gaussian((1, 1, 0), -np.eye(3))


def test_gating_and_seeded_reproducibility():
    def make():
        a = Amcl(ROOM, AmclParams(max_particles=500), np.random.default_rng(7))
        a.init_gaussian((1.2, 1.2, 0.0), np.diag([1e-3, 1e-3, 1e-3]))
        return a

    a, b = make(), make()
    r = cast(ROOM, (1.0, 1.0, 0.0), ANGLES)
    steps = [((0, 0, 0), True), ((0.15, 0.15, 0.1), False), ((0.15, 0.21, 0.1), True),
             ((0.15, 0.21, 0.7), True), ((0.3, 0.3, 0.7), False)]  # fmt: skip
    for i, (odom, expect) in enumerate(steps):
        assert a.update(odom, r, ANGLES) is expect
        b.update(odom, r, ANGLES)
        if i == 0:
            assert 100 < a.particles.shape[0] < 500  # KLD shrank the tight cloud
    np.testing.assert_array_equal(a.particles, b.particles)
    np.testing.assert_array_equal(a.estimate().pose, b.estimate().pose)


def test_estimate_heaviest_cluster_across_yaw_seam():
    a = Amcl(ROOM, AmclParams(max_particles=400), np.random.default_rng(2))
    rng = np.random.default_rng(3)
    c1 = np.column_stack([rng.normal(1, 0.05, 200), rng.normal(1, 0.05, 200),
                          wrap_angle(math.pi + rng.normal(0, 0.1, 200))])  # fmt: skip
    c2 = np.column_stack([rng.normal(4, 0.05, 200), rng.normal(3, 0.05, 200), np.zeros(200)])
    a.particles = np.vstack([c1, c2])
    a.weights = np.r_[np.full(200, 0.6 / 200), np.full(200, 0.4 / 200)]
    hyps = a.hypotheses()
    assert [h.count for h in hyps] == [200, 200]
    assert [h.weight for h in hyps] == pytest.approx([0.6, 0.4])
    est = a.estimate()
    np.testing.assert_array_equal(est.pose, hyps[0].pose)
    np.testing.assert_allclose(est.pose[:2], c1[:, :2].mean(0), atol=1e-12)
    assert abs(float(wrap_angle(est.pose[2] - math.pi))) < 0.03
    assert est.cov[2, 2] == pytest.approx(
        np.mean(wrap_angle(c1[:, 2] - est.pose[2]) ** 2), rel=1e-9
    )


#: odometry noise matched to the tests' odometry (ROS's default 0.2 is far noisier)
ALPHAS_005 = {f"odom_alpha{k}": 0.05 for k in range(1, 6)}


@pytest.mark.parametrize(("alphas", "tol", "tol_deg"), [(ALPHAS_005, 0.1, 5), ({}, 0.25, 10)])
def test_tracking_from_gaussian_start(alphas, tol, tol_deg):
    """ROS's defaults (α = 0.2) track too, more loosely: their odometry noise is 4x ours."""
    rng = np.random.default_rng(5)
    truth = np.vstack([loop_path()] * 2)
    odom = truth + rng.normal(0, [0.01, 0.01, 0.005], truth.shape)  # jittered odometry
    amcl = Amcl(ROOM, AmclParams(**alphas), np.random.default_rng(5))
    amcl.init_gaussian(truth[0] + [0.3, -0.2, 0.15], np.diag([0.25, 0.25, 0.07]))
    errs = run(amcl, truth, odom, rng)
    assert errs[-48:, 0].max() < tol and errs[-48:, 1].max() < math.radians(tol_deg)


def test_global_localisation_from_uniform_start():
    rng = np.random.default_rng(8)
    truth = np.vstack([loop_path()] * 2)
    amcl = Amcl(ROOM, AmclParams(**ALPHAS_005), np.random.default_rng(8))
    amcl.init_uniform()
    errs = run(amcl, truth, truth, rng)
    assert errs[-48:, 0].max() < 0.1 and errs[-48:, 1].max() < math.radians(5)


def kidnap_errors(recovery_alpha_slow, recovery_alpha_fast, seed=0, **extra):
    """Position errors after a kidnap: the filter tracks LOOP, then the robot is carried
    3.5 m and turned by π onto KIDNAP_LOOP (three laps) while odometry runs on unbroken."""
    rng = np.random.default_rng(seed)
    truth = loop_path()
    params = AmclParams(
        recovery_alpha_slow=recovery_alpha_slow,
        recovery_alpha_fast=recovery_alpha_fast,
        **ALPHAS_005,
        **extra,
    )
    amcl = Amcl(ROOM, params, np.random.default_rng(seed))
    amcl.init_gaussian(truth[0], np.diag([0.01, 0.01, 0.01]))
    errs = run(amcl, truth, truth, rng)
    assert errs[-1, 0] < 0.1
    carried = np.vstack([loop_path(KIDNAP_LOOP)] * 3)
    return run(amcl, carried, odometry(carried, truth[-1]), rng)[:, 0]


def test_kidnapping_recovered_with_alpha_slow_fast():
    errs = kidnap_errors(0.001, 0.5)
    assert errs[0] > 1.0  # lost right after the kidnap
    assert errs[-10:].max() < 0.1
    # without recovery the same run stays lost
    assert kidnap_errors(0.0, 0.0)[-10:].min() > 1.0


def test_extensions_default_off_and_validated():
    p = AmclParams()
    assert (p.recovery_average, p.recovery_reset, p.recovery_injection) == ("ros", True, "uniform")
    assert (p.recovery_max_share, p.global_candidates, p.laser_combine) == (1.0, 1, "ros")
    for bad in ({"recovery_average": "median"}, {"recovery_injection": "gaussian"},
                {"recovery_reset": 1}, {"recovery_max_share": 1.5},
                {"injection_candidates": 0}, {"global_candidates": 0}):  # fmt: skip
        with pytest.raises(InputError, match=next(iter(bad))):
            AmclParams(**bad)


def test_w_diff_cap_and_mean_average():
    a = Amcl(ROOM, AmclParams(recovery_max_share=0.2), np.random.default_rng(0))
    a.init_uniform()
    a._log_w_slow, a._log_w_fast = 0.0, math.log(0.5)
    assert a.w_diff() == pytest.approx(0.2)  # 1 − 0.5 = 0.5, capped
    # "mean" and "ros" averages differ by exactly log M on the first scan
    r = cast(ROOM, (1.0, 1.0, 0.0), ANGLES)
    logs = []
    for avg in ("ros", "mean"):
        b = Amcl(ROOM, AmclParams(max_particles=300, recovery_average=avg,
                                  recovery_alpha_slow=0.001), np.random.default_rng(1))  # fmt: skip
        b.init_uniform()
        b._sensor_update(r, ANGLES)
        logs.append(b._log_w_slow)
    assert logs[1] - logs[0] == pytest.approx(math.log(300), rel=1e-12)


def test_scan_injection_is_best_of_candidates():
    """ "scan" injection = the n best of k·n uniform poses by the product score (brute force)."""
    prm = AmclParams(recovery_injection="scan", injection_candidates=7)
    a = Amcl(ROOM, prm, np.random.default_rng(4))
    a.init_uniform()
    r = cast(ROOM, (1.0, 1.0, 0.3), ANGLES)
    a._sensor_update(r, ANGLES)
    ref = Amcl(ROOM, prm, np.random.default_rng(4))  # same draws
    ref.init_uniform()
    got = a.injected_poses(20)
    cand = ref.random_poses(140)
    score = [ref.field.log_likelihood(c[None], r, ANGLES, combine="product")[0] for c in cand]
    np.testing.assert_array_equal(got, cand[np.argsort(-np.array(score), kind="stable")[:20]])
    assert np.min(score) < np.sort(score)[-20]  # they are a real selection
    # global_candidates: the first scan keeps the best of K·M uniform poses
    g = Amcl(ROOM, AmclParams(max_particles=200, global_candidates=5), np.random.default_rng(6))
    g.init_uniform()
    g.update((0, 0, 0), r, ANGLES)
    assert g.particles.shape[0] <= 200
    picked = g.field.log_likelihood(g.particles, r, ANGLES, combine="product")
    plain = g.field.log_likelihood(g.random_poses(200), r, ANGLES, combine="product")
    assert np.median(picked) > np.percentile(plain, 80)


def test_kidnapping_recovered_by_extensions():
    """Without ROS's / M, with scan-chosen injections: recovered."""
    errs = kidnap_errors(0.001, 0.5, recovery_average="mean", recovery_injection="scan")
    assert errs[0] > 1.0 and errs[-10:].max() < 0.1

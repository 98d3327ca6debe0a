"""Scan-to-map registration: recovery of a known pose in a synthetic room, analytic
Jacobians against finite differences through gtsam's Pose3 retraction, degeneracy in a
featureless corridor, and the information matrix."""

from __future__ import annotations

import gtsam
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from airis.errors import InputError
from airis.slam.local_map import LocalMap, make_map_view
from airis.slam.registration import (
    DEGENERATE_FLOOR,
    RegistrationOptions,
    _eigvals3,
    _eigvec3,
    _match,
    plane_residuals,
    register,
)

# --------------------------------------------------------------------------- scenes


def _pose(xyz, rpy_deg) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler("xyz", rpy_deg, degrees=True).as_matrix()
    T[:3, 3] = xyz
    return T


def _faces_grid(faces, h: float) -> np.ndarray:
    """Grid points (spacing h) on rectangles (center, u, v, half_u, half_v)."""
    out = []
    for c, u, v, a, b in faces:
        s = np.arange(-a, a + 1e-9, h)
        t = np.arange(-b, b + 1e-9, h)
        S, T = np.meshgrid(s, t)
        out.append(c + S.reshape(-1, 1) * u + T.reshape(-1, 1) * v)
    return np.concatenate(out)


def _faces_random(rng, faces, density: float) -> np.ndarray:
    out = []
    for c, u, v, a, b in faces:
        n = max(1, int(4 * a * b * density))
        s = rng.uniform(-a, a, (n, 1))
        t = rng.uniform(-b, b, (n, 1))
        out.append(c + s * u + t * v)
    return np.concatenate(out)


def _segments_grid(segments, h: float) -> np.ndarray:
    out = []
    for a, b in segments:
        n = max(2, int(np.linalg.norm(b - a) / h) + 1)
        s = np.linspace(0.0, 1.0, n)[:, None]
        out.append(a + s * (b - a))
    return np.concatenate(out)


def _segments_random(rng, segments, density: float) -> np.ndarray:
    out = []
    for a, b in segments:
        n = max(1, int(np.linalg.norm(b - a) * density))
        s = rng.uniform(0.0, 1.0, (n, 1))
        out.append(a + s * (b - a))
    return np.concatenate(out)


def _box(center, size, yaw_deg: float, inner: bool = False):
    """Faces (without the bottom unless inner) and the 12 edges of a yawed box."""
    R = Rotation.from_euler("z", yaw_deg, degrees=True).as_matrix()
    c = np.asarray(center, float)
    h = 0.5 * np.asarray(size, float)
    ex, ey, ez = R[:, 0], R[:, 1], R[:, 2]
    faces = [
        (c + h[0] * ex, ey, ez, h[1], h[2]),
        (c - h[0] * ex, ey, ez, h[1], h[2]),
        (c + h[1] * ey, ex, ez, h[0], h[2]),
        (c - h[1] * ey, ex, ez, h[0], h[2]),
        (c + h[2] * ez, ex, ey, h[0], h[1]),
    ]
    if inner:
        faces.append((c - h[2] * ez, ex, ey, h[0], h[1]))
    corners = np.array(
        [
            c + sx * h[0] * ex + sy * h[1] * ey + sz * h[2] * ez
            for sx in (-1, 1)
            for sy in (-1, 1)
            for sz in (-1, 1)
        ]
    )
    segs = []
    for i in range(8):
        for j in range(i + 1, 8):
            if bin(i ^ j).count("1") == 1:
                segs.append((corners[i], corners[j]))
    return faces, segs


def _room():
    faces, segs = _box((0.0, 0.0, 1.5), (20.0, 10.0, 3.0), 0.0, inner=True)
    for center, size, yaw in [
        ((3.0, 2.0, 0.5), (1.2, 0.8, 1.0), 25.0),
        ((-2.5, -2.0, 0.75), (1.0, 1.0, 1.5), -40.0),
        ((-4.0, 2.5, 0.4), (2.0, 0.6, 0.8), 10.0),
        ((5.5, -2.5, 1.0), (0.6, 0.6, 2.0), 60.0),
        ((0.5, -3.5, 0.3), (1.5, 1.0, 0.6), 0.0),
    ]:
        f, s = _box(center, size, yaw)
        faces += f
        segs += s
    return faces, segs


def _corridor():
    """Two walls y = ±1, floor z = 0, ceiling z = 2.8, 80 m long: nothing along x."""
    L, w, h = 40.0, 1.0, 2.8
    ex, ey, ez = np.eye(3)
    faces = [
        (np.array([0.0, -w, h / 2]), ex, ez, L, h / 2),
        (np.array([0.0, w, h / 2]), ex, ez, L, h / 2),
        (np.array([0.0, 0.0, 0.0]), ex, ey, L, w),
        (np.array([0.0, 0.0, h]), ex, ey, L, w),
    ]
    segs = [(np.array([-L, sy, sz]), np.array([L, sy, sz])) for sy in (-w, w) for sz in (0.0, h)]
    return faces, segs


def _scan(rng, faces, segs, T_true, radius=8.0, noise=0.0, n_plane=4000, n_edge=1500):
    """Random surface points within ``radius`` of the sensor, in the sensor frame."""
    planes = _faces_random(rng, faces, 30.0)
    edges = _segments_random(rng, segs, 150.0)
    out = []
    for p, n in ((edges, n_edge), (planes, n_plane)):
        p = p[np.linalg.norm(p - T_true[:3, 3], axis=1) < radius]
        p = p[rng.choice(len(p), size=min(n, len(p)), replace=False)]
        p = p + noise * rng.standard_normal(p.shape)
        out.append((p - T_true[:3, 3]) @ T_true[:3, :3])
    return out[0], out[1]


def _map(faces, segs, noise=0.0, rng=None):
    planes = _faces_grid(faces, 0.2)
    edges = _segments_grid(segs, 0.1)
    if noise:
        planes = planes + noise * rng.standard_normal(planes.shape)
        edges = edges + noise * rng.standard_normal(edges.shape)
    return make_map_view(edges, planes)


def _perturb(rng, T, trans=0.3, rot_deg=5.0):
    d = rng.standard_normal(3)
    a = rng.standard_normal(3)
    P = np.eye(4)
    P[:3, :3] = Rotation.from_rotvec(np.deg2rad(rot_deg) * a / np.linalg.norm(a)).as_matrix()
    P[:3, 3] = trans * d / np.linalg.norm(d)
    return T @ P


def _errors(T, T_ref):
    dT = np.linalg.inv(T_ref) @ T
    return np.linalg.norm(dT[:3, 3]), np.rad2deg(Rotation.from_matrix(dT[:3, :3]).magnitude())


# --------------------------------------------------------------------------- tests


def test_closed_form_eigen_matches_lapack():
    rng = np.random.default_rng(0)
    pts = rng.standard_normal((500, 5, 3)) * np.array([1.0, 0.3, 0.01])
    pts = pts @ Rotation.random(500, random_state=1).as_matrix()
    dd = pts - pts.mean(1, keepdims=True)
    C = np.einsum("nki,nkj->nij", dd, dd)
    w_ref, v_ref = np.linalg.eigh(C)
    w = _eigvals3(C)
    np.testing.assert_allclose(w, w_ref, atol=1e-10 * w_ref[:, 2:].max())
    for j in (0, 2):
        v = _eigvec3(C, w[:, j])
        np.testing.assert_allclose(np.abs(np.sum(v * v_ref[:, :, j], axis=1)), 1.0, atol=1e-8)


@pytest.mark.parametrize("seed", [0, 1])
def test_room_noise_free_recovers_pose(seed):
    rng = np.random.default_rng(seed)
    faces, segs = _room()
    view = _map(faces, segs)
    T_true = _pose((1.0 + seed, 0.5, 1.6), (2.0, -3.0, 20.0 + 90 * seed))
    edges, planes = _scan(rng, faces, segs, T_true)
    T0 = _perturb(rng, T_true)
    reg = register(edges, planes, view, T0)
    dt, dr = _errors(reg.T, T_true)
    assert reg.converged and not reg.degenerate
    assert dt < 1e-3 and dr < 0.01, (dt, dr)
    assert reg.n_plane > 3000 and reg.n_edge > 300
    assert reg.rms < 5e-3
    # the start was 0.3 m / 5 deg off
    assert _errors(T0, T_true)[0] == pytest.approx(0.3)


def test_room_noisy_recovers_pose():
    rng = np.random.default_rng(3)
    faces, segs = _room()
    view = _map(faces, segs, noise=0.015, rng=rng)
    T_true = _pose((-1.0, -0.5, 1.8), (-1.5, 2.0, -70.0))
    edges, planes = _scan(rng, faces, segs, T_true, noise=0.015)
    reg = register(edges, planes, view, _perturb(rng, T_true))
    dt, dr = _errors(reg.T, T_true)
    assert reg.converged and not reg.degenerate
    assert dt < 0.01 and dr < 0.1, (dt, dr)
    assert 0.01 < reg.rms < 0.05


def _gtsam_retract(T, xi):
    return gtsam.Pose3(T).compose(gtsam.Pose3.Expmap(xi)).matrix()


def test_jacobian_matches_finite_differences_of_pose3_expmap():
    rng = np.random.default_rng(4)
    T = _pose((1.0, -2.0, 0.5), (10.0, -20.0, 130.0))
    p = rng.uniform(-10, 10, (50, 3))
    n = rng.standard_normal((50, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    d = rng.uniform(-3, 3, 50)
    r0, J = plane_residuals(T, p, n, d)
    # independent residual: n · (T p) + d with gtsam's transformFrom
    pose = gtsam.Pose3(T)
    r_ref = np.array([n[i] @ pose.transformFrom(p[i]) + d[i] for i in range(50)])
    np.testing.assert_allclose(r0, r_ref, atol=1e-12)
    h = 1e-6
    J_fd = np.zeros_like(J)
    for k in range(6):
        e = np.zeros(6)
        e[k] = h
        rp, _ = plane_residuals(_gtsam_retract(T, e), p, n, d)
        rm, _ = plane_residuals(_gtsam_retract(T, -e), p, n, d)
        J_fd[:, k] = (rp - rm) / (2 * h)
    np.testing.assert_allclose(J, J_fd, rtol=1e-6, atol=1e-6 * np.abs(J).max())


def test_edge_rows_measure_point_to_line_distance():
    """The two rows of an edge correspondence span the distance to the fitted line."""
    rng = np.random.default_rng(5)
    a, b = np.array([1.0, 2.0, 0.0]), np.array([1.0, 2.0, 3.0])  # vertical line x=1, y=2
    line = np.linspace(a, b, 31)
    view = make_map_view(line, np.zeros((0, 3)))
    T = _pose((0.2, 0.1, 0.0), (0.0, 0.0, 30.0))
    q_w = np.c_[1.0 + rng.uniform(-0.3, 0.3, 20), 2.0 + rng.uniform(-0.3, 0.3, 20),
                rng.uniform(0.5, 2.5, 20)]  # fmt: skip
    q_l = (q_w - T[:3, 3]) @ T[:3, :3]
    rows = _match(T, q_l, np.zeros((0, 3)), view, RegistrationOptions())
    assert rows.n_edge == 20 and rows.n_plane == 0
    r, _ = plane_residuals(T, rows.points, rows.normals, rows.offsets)
    dist = np.sqrt(np.bincount(rows.group, weights=r * r))
    np.testing.assert_allclose(dist, np.hypot(q_w[:, 0] - 1.0, q_w[:, 1] - 2.0), atol=1e-9)


@pytest.mark.parametrize(("z5", "accepted"), [(0.06, True), (0.15, False), (0.5, False)])
def test_plane_fit_rejects_a_neighbour_off_the_plane(z5, accepted):
    """Four neighbours on z = 0 and one at z5: accepted iff all are within plane_tolerance
    (0.08 m) of the fit."""
    tol = RegistrationOptions().plane_tolerance
    nb = np.array([[0.6, 0, 0], [-0.6, 0, 0], [0, 0.6, 0], [0, -0.6, 0], [0, 0, z5]])
    c = nb.mean(0)
    w, v = np.linalg.eigh((nb - c).T @ (nb - c))
    assert (np.abs((nb - c) @ v[:, 0]).max() <= tol) == accepted  # the reference fit
    assert w[1] > 3 * w[0]  # planar enough: only the tolerance decides
    view = make_map_view(np.zeros((0, 3)), nb)
    q = np.array([[0.05, 0.05, 0.02]])
    rows = _match(np.eye(4), np.zeros((0, 3)), q, view, RegistrationOptions())
    assert rows.n_plane == int(accepted)
    if accepted:
        assert abs(rows.normals[0] @ v[:, 0]) == pytest.approx(1.0)
        assert rows.offsets[0] == pytest.approx(-rows.normals[0] @ c)


def test_collinear_neighbours_are_no_plane():
    line = np.c_[np.linspace(0, 1, 5), np.zeros(5), np.zeros(5)]
    view = make_map_view(line, line)
    q = np.array([[0.5, 0.1, 0.0]])
    rows = _match(np.eye(4), q, q, view, RegistrationOptions())
    assert (rows.n_edge, rows.n_plane) == (1, 0)


def test_corridor_is_degenerate_along_its_axis():
    rng = np.random.default_rng(6)
    faces, segs = _corridor()
    view = _map(faces, segs, noise=0.01, rng=rng)
    T_true = _pose((0.0, 0.2, 1.9), (1.0, -1.0, 8.0))
    edges, planes = _scan(rng, faces, segs, T_true, noise=0.01)
    T0 = _perturb(rng, T_true)
    reg = register(edges, planes, view, T0)
    assert reg.degenerate
    np.testing.assert_array_equal(reg.degenerate_axes, [0, 0, 0, 1, 0, 0])
    # the weak direction is the world x axis seen from the sensor: (0, R^T e_x)
    assert reg.degenerate_directions.shape == (1, 6)
    body_x = np.r_[np.zeros(3), reg.T[:3, :3].T @ np.array([1.0, 0.0, 0.0])]
    assert abs(reg.degenerate_directions[0] @ body_x) > 0.999
    assert (
        reg.eigenvalues[0] < 0.01 < RegistrationOptions().degeneracy_threshold < reg.eigenvalues[1]
    )
    # x stays at the start's (the IMU's) value; y, z and the rotation are corrected
    assert abs(reg.T[0, 3] - T0[0, 3]) < 2e-3
    np.testing.assert_allclose(reg.T[1:3, 3], T_true[1:3, 3], atol=0.01)
    dr = np.rad2deg(Rotation.from_matrix(T_true[:3, :3].T @ reg.T[:3, :3]).magnitude())
    assert dr < 0.1
    # information: ~0 along the corridor, large elsewhere
    w, V = np.linalg.eigh(reg.information)
    assert w[0] < 1e-6 * w[-1]
    assert abs(V[:, 0] @ body_x) > 0.999
    assert w[1] > 1e-3 * w[-1]
    assert body_x @ reg.information @ body_x < 1e-6 * w[-1]
    # usable as a gtsam noise model: 1 m along the weak direction costs < 0.5 sigma, 1 cm
    # across the corridor > 10 sigma
    model = gtsam.noiseModel.Gaussian.Information(reg.information)
    assert np.linalg.norm(model.whiten(reg.degenerate_directions[0])) < 0.5
    across = np.r_[np.zeros(3), reg.T[:3, :3].T @ np.array([0.0, 0.01, 0.0])]
    assert np.linalg.norm(model.whiten(across)) > 10.0


def test_information_is_jtwj_at_the_solution():
    """Non-degenerate: information = JᵀWJ/σ² with J by finite differences through gtsam."""
    rng = np.random.default_rng(7)
    faces, segs = _room()
    view = _map(faces, segs)
    T_true = _pose((2.0, 1.0, 1.5), (0.0, 0.0, 45.0))
    edges, planes = _scan(rng, faces, segs, T_true, noise=0.005)
    # re-associate at every pose so that the solution's correspondences are _match's
    opts = RegistrationOptions(reassociate_translation=1e-9, reassociate_rotation_deg=1e-9)
    reg = register(edges, planes, view, _perturb(rng, T_true, 0.05, 1.0), opts)
    assert reg.converged and not reg.degenerate
    rows = _match(reg.T, edges, planes, view, opts)
    assert (rows.n_edge, rows.n_plane) == (reg.n_edge, reg.n_plane)
    h = 1e-6
    J = np.zeros((len(rows.points), 6))
    for k in range(6):
        e = np.zeros(6)
        e[k] = h
        rp, _ = plane_residuals(_gtsam_retract(reg.T, e), rows.points, rows.normals, rows.offsets)
        rm, _ = plane_residuals(_gtsam_retract(reg.T, -e), rows.points, rows.normals, rows.offsets)
        J[:, k] = (rp - rm) / (2 * h)
    r, _ = plane_residuals(reg.T, rows.points, rows.normals, rows.offsets)
    s = np.sqrt(np.bincount(rows.group, weights=r * r))
    w = 1.0 / (1.0 + (s / opts.robust_scale) ** 2)
    info = (J * w[rows.group, None]).T @ J / opts.residual_sigma**2
    np.testing.assert_allclose(reg.information, info, rtol=1e-5, atol=1e-6 * np.abs(info).max())
    assert np.linalg.eigvalsh(reg.information).min() > 1e-3 * np.abs(info).max()
    assert reg.rms == pytest.approx(np.sqrt(np.mean(s**2)))


def test_floor_only_keeps_the_unobservable_directions():
    """A floor fixes z, roll and pitch; x, y and yaw stay at the start's values."""
    g = np.arange(-6.0, 6.01, 0.2)
    X, Y = np.meshgrid(g, g)
    floor = np.c_[X.ravel(), Y.ravel(), np.zeros(X.size)]
    view = make_map_view(np.zeros((0, 3)), floor)
    rng = np.random.default_rng(8)
    scan_w = np.c_[rng.uniform(-5, 5, (2000, 2)), np.zeros(2000)]
    T_true = _pose((0.0, 0.0, 1.9), (0.0, 0.0, 0.0))
    T0 = _pose((0.2, -0.1, 2.0), (1.0, -2.0, 5.0))
    reg = register(np.zeros((0, 3)), scan_w - T_true[:3, 3], view, T0)
    assert reg.degenerate and len(reg.degenerate_directions) == 3
    np.testing.assert_array_equal(reg.degenerate_axes, [0, 0, 1, 1, 1, 0])
    np.testing.assert_allclose(reg.T[:2, 3], T0[:2, 3], atol=1e-3)
    assert reg.T[2, 3] == pytest.approx(1.9, abs=1e-6)
    np.testing.assert_allclose(reg.T[2, :3], [0.0, 0.0, 1.0], atol=1e-6)  # level
    yaw = Rotation.from_matrix(reg.T[:3, :3]).as_euler("xyz", degrees=True)[2]
    assert yaw == pytest.approx(5.0, abs=0.05)


def test_empty_map_keeps_the_start():
    view = make_map_view(np.zeros((0, 3)), np.zeros((0, 3)))
    T0 = _pose((1.0, 2.0, 3.0), (0.0, 0.0, 10.0))
    reg = register(np.ones((10, 3)), np.ones((10, 3)), view, T0)
    assert not reg.converged and reg.n_edge == reg.n_plane == 0
    np.testing.assert_array_equal(reg.T, T0)
    np.testing.assert_array_equal(reg.information, np.zeros((6, 6)))


def test_options_are_checked():
    with pytest.raises(InputError, match="max_neighbor_distance") as e:
        RegistrationOptions(max_neighbor_distance=0.0)
    assert e.value.param == "max_neighbor_distance"
    with pytest.raises(InputError) as e:
        RegistrationOptions(workers=0)
    assert e.value.param == "workers"
    with pytest.raises(InputError):
        RegistrationOptions(edge_eigen_ratio=0.5)
    assert RegistrationOptions().degeneracy_threshold > 100 * DEGENERATE_FLOOR


def test_odometry_on_the_keyframe_map_drifts_little():
    """Scan-to-map odometry over 4 m of a room with the map built from its own keyframes."""
    rng = np.random.default_rng(9)
    faces, segs = _room()
    local = LocalMap()
    poses = [_pose((-3.0 + 0.12 * i, 0.5 + 0.02 * i, 1.6), (0.0, 0.0, 2.0 * i)) for i in range(35)]
    T = poses[0]
    errors = []
    for i, T_true in enumerate(poses):
        edges, planes = _scan(rng, faces, segs, T_true, noise=0.015, n_plane=3000, n_edge=800)
        if i > 0:
            # the prediction: the true motion with a 2 cm / 0.3 deg error
            delta = _perturb(rng, np.linalg.inv(poses[i - 1]) @ T_true, 0.02, 0.3)
            reg = register(edges, planes, local.build(T @ delta), T @ delta)
            assert reg.converged and not reg.degenerate
            T = reg.T
        errors.append(_errors(T, T_true))
        if local.is_keyframe(T):
            local.add_keyframe(float(i), T, edges, planes)
    dt, dr = np.max(errors, axis=0)
    assert dt < 0.015 and dr < 0.15, (dt, dr)
    assert len(local) == 7  # every 5th frame: 0.61 m (4 frames: 0.49 m; 10 deg < 0.2 rad)

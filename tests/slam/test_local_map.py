"""The keyframe local map: keyframe rule, window, cache invalidation, world points."""

from __future__ import annotations

import gtsam
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from airis.errors import InputError
from airis.slam.local_map import LocalMap, MapOptions, make_map_view


def _pose(xyz, rpy_deg=(0.0, 0.0, 0.0)) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler("xyz", rpy_deg, degrees=True).as_matrix()
    T[:3, 3] = xyz
    return T


def _sparse(rng, n: int, spacing: float = 1.0) -> np.ndarray:
    """n points on a jittered grid with at least ~spacing/2 between them (no voxel merges)."""
    g = np.stack(np.meshgrid(*[np.arange(6)] * 3), -1).reshape(-1, 3)[:n] * spacing
    return g + rng.uniform(0.05, 0.2, g.shape) * spacing


def _sorted(p: np.ndarray) -> np.ndarray:
    return p[np.lexsort(np.round(p, 9).T[::-1])]


def test_keyframe_rule_distance_and_angle():
    m = LocalMap()
    assert m.is_keyframe(_pose((5.0, 0.0, 0.0)))  # the first pose always
    m.add_keyframe(0.0, _pose((1.0, 2.0, 0.0), (0, 0, 30)), np.zeros((0, 3)), np.zeros((0, 3)))
    base = _pose((1.0, 2.0, 0.0), (0, 0, 30))
    step = np.eye(4)
    for d, expect in [(0.49, False), (0.499, False), (0.501, True), (0.6, True)]:
        step[:3, 3] = [0.0, d * 0.6, d * 0.8]
        assert m.is_keyframe(base @ step) is expect
    # 0.2 rad about a tilted axis, no translation
    axis = np.array([1.0, 2.0, 2.0]) / 3.0
    for a, expect in [(0.19, False), (0.201, True)]:
        R = np.eye(4)
        R[:3, :3] = Rotation.from_rotvec(a * axis).as_matrix()
        assert m.is_keyframe(base @ R) is expect
    # relative to the *last* keyframe
    m.add_keyframe(1.0, base @ R, np.zeros((0, 3)), np.zeros((0, 3)))
    assert not m.is_keyframe(base @ R)
    assert m.is_keyframe(base)
    opts = MapOptions(keyframe_distance=1.0, keyframe_angle=0.5)
    m2 = LocalMap(opts)
    m2.add_keyframe(0.0, np.eye(4), np.zeros((0, 3)), np.zeros((0, 3)))
    assert not m2.is_keyframe(_pose((0.7, 0.0, 0.0), (0, 0, 20)))


def test_points_world_are_keyframe_points_in_the_world():
    rng = np.random.default_rng(0)
    m = LocalMap(MapOptions(output_voxel=0.01))
    expected = []
    for i in range(4):
        T = _pose(rng.uniform(-5, 5, 3), rng.uniform(-30, 30, 3))
        e = _sparse(rng, 20)
        p = _sparse(rng, 50)
        m.add_keyframe(0.1 * i, T, e, p)
        pose = gtsam.Pose3(T)
        expected += [pose.transformFrom(q) for q in np.concatenate([e, p])]
    got = m.points_world()
    assert got.shape == (len(expected), 3)
    np.testing.assert_allclose(_sorted(got), _sorted(np.array(expected)), atol=1e-5)  # float32
    assert len(m) == 4
    np.testing.assert_allclose(m.keyframe_times, [0.0, 0.1, 0.2, 0.3])


def test_voxel_filters_merge_to_centroids():
    m = LocalMap(
        MapOptions(edge_voxel=0.2, plane_voxel=0.4, output_voxel=0.4, voxel_mode="centroid")
    )
    planes = np.array([[0.05, 0.05, 0.05], [0.35, 0.15, 0.25], [0.45, 0.05, 0.05]])
    edges = np.array([[0.01, 0.01, 0.01], [0.19, 0.01, 0.01]])
    m.add_keyframe(0.0, np.eye(4), edges, planes)
    view = m.build(np.eye(4))
    np.testing.assert_allclose(_sorted(view.planes_world), [[0.2, 0.1, 0.15], [0.45, 0.05, 0.05]])
    np.testing.assert_allclose(view.edges_world, [[0.1, 0.01, 0.01]], atol=1e-7)
    np.testing.assert_allclose(
        _sorted(m.points_world()), [[0.15, 0.055, 0.08], [0.45, 0.05, 0.05]], atol=1e-6
    )


def test_window_radius_and_count():
    m = LocalMap(MapOptions(map_radius=10.0, max_keyframes=5))
    for i in range(12):  # keyframes at x = 0, 2, ..., 22
        m.add_keyframe(float(i), _pose((2.0 * i, 0, 0)), np.zeros((0, 3)), np.array([[0, 0, 0]]))
    np.testing.assert_array_equal(m.window(_pose((22.0, 0, 0))), [7, 8, 9, 10, 11])
    np.testing.assert_array_equal(m.window(_pose((12.0, 0, 0))), [7, 8, 9, 10, 11])
    np.testing.assert_array_equal(m.window(_pose((4.0, 0, 0))), [7])  # x=14 only
    np.testing.assert_array_equal(m.window(_pose((-50.0, 0, 0))), [11])  # none near: newest
    view = m.build(_pose((4.0, 0, 0)))
    np.testing.assert_allclose(view.planes_world, [[14.0, 0.0, 0.0]])


def test_build_is_cached_until_the_keyframes_change():
    rng = np.random.default_rng(1)
    m = LocalMap(MapOptions(max_keyframes=3))
    for i in range(3):
        m.add_keyframe(float(i), _pose((0.6 * i, 0, 0)), _sparse(rng, 10), _sparse(rng, 30))
    v1 = m.build(_pose((1.2, 0, 0)))
    assert m.build(_pose((1.3, 0.1, 0))) is v1 and m.rebuilds == 1
    assert not v1.planes_world.flags.writeable
    # a pose update of a keyframe in the window rebuilds, with the points moved
    T_new = _pose((0.6, 0.5, 0), (0, 0, 10))
    assert m.update_poses({1.0: T_new, 99.0: np.eye(4)}) == 1
    v2 = m.build(_pose((1.2, 0, 0)))
    assert v2 is not v1 and m.rebuilds == 2
    assert len(v2.planes_world) == len(v1.planes_world)
    assert not np.allclose(_sorted(v2.planes_world), _sorted(v1.planes_world))
    # an unchanged pose or unknown stamps change nothing
    assert m.update_poses({1.0: T_new, 7.5: np.eye(4)}) == 0
    assert m.build(_pose((1.2, 0, 0))) is v2
    # a new keyframe shifts the window: keyframe 0 leaves it
    m.add_keyframe(3.0, _pose((1.8, 0, 0)), _sparse(rng, 10), _sparse(rng, 30))
    v3 = m.build(_pose((1.8, 0, 0)))
    assert m.rebuilds == 3
    # an update of the keyframe outside the window does not rebuild
    assert m.update_poses({0.0: _pose((0.0, 1.0, 0.0))}) == 1
    assert m.build(_pose((1.8, 0, 0))) is v3
    np.testing.assert_allclose(m.keyframe_poses[0], _pose((0.0, 1.0, 0.0)))
    # the KD-trees index the view's points
    _, i = v3.plane_tree.query(v3.planes_world[:5])
    np.testing.assert_array_equal(i, np.arange(5))
    assert v3.edge_tree.n == len(v3.edges_world)


def test_empty_map_and_bad_input():
    m = LocalMap()
    view = m.build(np.eye(4))
    assert view.edges_world.shape == (0, 3) and view.planes_world.shape == (0, 3)
    assert m.points_world().shape == (0, 3)
    m.add_keyframe(0.0, np.eye(4), np.zeros((0, 3)), np.zeros((0, 3)))
    with pytest.raises(ValueError, match="already exists"):
        m.add_keyframe(0.0, np.eye(4), np.zeros((0, 3)), np.zeros((0, 3)))
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        m.add_keyframe(1.0, np.eye(4), np.zeros((4, 2)), np.zeros((0, 3)))
    with pytest.raises(ValueError, match="transform"):
        m.is_keyframe(np.eye(3))
    with pytest.raises(InputError) as e:
        MapOptions(keyframe_distance=0.0)
    assert e.value.param == "keyframe_distance"
    with pytest.raises(InputError) as e:
        MapOptions(max_keyframes=0)
    assert e.value.param == "max_keyframes"
    v = make_map_view(np.ones((2, 3)), np.zeros((3, 3)))
    assert v.edge_tree.n == 2 and v.plane_tree.n == 3


def test_voxel_filters_keep_measured_points_by_default():
    m = LocalMap(MapOptions(edge_voxel=0.2, plane_voxel=0.4))
    planes = np.array([[0.05, 0.05, 0.05], [0.35, 0.15, 0.25], [0.45, 0.05, 0.05]])
    edges = np.array([[0.01, 0.01, 0.01], [0.19, 0.01, 0.01]])
    m.add_keyframe(0.0, np.eye(4), edges, planes)
    view = m.build(np.eye(4))
    # one measured point per voxel (the first), never a mean that lies on no surface
    np.testing.assert_allclose(_sorted(view.planes_world), [[0.05, 0.05, 0.05], [0.45, 0.05, 0.05]])
    np.testing.assert_allclose(view.edges_world, [[0.01, 0.01, 0.01]], atol=1e-7)


def test_voxel_mode_is_checked():
    with pytest.raises(InputError):
        MapOptions(voxel_mode="median")

"""Algorithm 3 and the platform poses (paper 02 Sec. 2.3.4)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from airis.errors import InputError
from airis.inspection.mould import load_mesh
from airis.inspection.program import Arm
from airis.inspection.segmentation import (
    algorithm3,
    project_grid,
    sampling_grid,
    segment_workpiece,
)
from airis.inspection.workspace import box_from_size

BOX = box_from_size((0.45, 0.7, 0.1), x_min=0.3, z_r=0.1)


def _plate(x=1.0, y=1.4, z=0.75):
    plate = trimesh.creation.box((x, y, z))
    plate.apply_translation([x / 2, y / 2, z / 2])
    return plate


def _in_R(sub, points):
    t = np.linalg.inv(sub.T_mesh_base)
    return points @ t[:3, :3].T + t[:3, 3]


def test_sampling_grid_is_centred_cell_centres():
    g = sampling_grid((0.0, 0.0), (0.9, 2.0), 0.05)
    assert g.shape == (18 * 40, 2)
    np.testing.assert_allclose(g[[0, 1, 18]], [[0.025, 0.025], [0.075, 0.025], [0.025, 0.075]])
    # float32 bounds just below 0.9 keep the 18 columns
    assert len(sampling_grid((0.0, 0.0), (np.float32(0.9), 2.0), 0.05)) == 720


def test_projection_hits_the_plate_top():
    pr = project_grid(_plate(), [[0.5, 0.5], [2.0, 0.5]])
    assert pr.hit.tolist() == [True, False]
    np.testing.assert_allclose(pr.projected[0], [0.5, 0.5, 0.75])
    np.testing.assert_allclose(pr.normals[0], [0, 0, 1])


def test_flat_plate_tiling():
    seg = segment_workpiece(_plate(), BOX, spacing=0.05, standoff=0.1, sides=("x-",),
                            check_ik=False)  # fmt: skip
    ix, iy = np.meshgrid(np.arange(20), np.arange(28))
    ix, iy = ix.ravel(), iy.ravel()
    expected = [  # 10 x 15 points fill 0.45 x 0.7; the rest of the plate: 10 x 13
        (ix < 10) & (iy < 15),
        (ix >= 10) & (iy < 15),
        (ix < 10) & (iy >= 15),
        (ix >= 10) & (iy >= 15),
    ]
    assert len(seg.subsegments) == 4 and seg.coverage == 1.0
    for sub, mask in zip(seg.subsegments, expected, strict=True):
        assert sub.points.tolist() == np.flatnonzero(mask).tolist()
    np.testing.assert_allclose(seg.subsegments[0].dims, [0.45, 0.7, 0.0], atol=1e-9)
    np.testing.assert_allclose(seg.subsegments[3].centre, [0.75, 1.075, 0.85], atol=1e-9)
    for sub in seg.subsegments:  # centre at the box centre, platform facing +x
        assert sub.pose.theta == 0.0
        r = _in_R(sub, seg.reflected[sub.points])
        assert BOX.contains(r).all()
        np.testing.assert_allclose(0.5 * (r.min(axis=0) + r.max(axis=0))[1], BOX.centre[1])


def test_algorithm3_grows_in_switching_directions():
    # a 2 x 6 strip and a box taking 2 x 3 points: two clusters, seeded nearest the origin
    x, y = np.meshgrid([0.05, 0.15], np.arange(6) * 0.1 + 0.05)
    p = np.column_stack([x.ravel(), y.ravel(), np.zeros(12)])
    clusters = algorithm3(p, p, (0.1, 0.2, 0.0), (0.0, 0.0), (0.2, 0.6), 0.1)
    assert [c.tolist() for c in clusters] == [[0, 1, 2, 3, 4, 5], [6, 7, 8, 9, 10, 11]]
    # a point too high for the box (z) starts a cluster of its own
    q = p.copy()
    q[3, 2] = 0.5
    sizes = sorted(len(c) for c in algorithm3(q, q, (0.1, 0.2, 0.1), (0, 0), (0.2, 0.6), 0.1))
    assert sum(sizes) == 12 and 1 in sizes


@pytest.fixture(scope="module")
def mould_seg():
    mesh = load_mesh("blade_tip")
    return mesh, segment_workpiece(mesh, BOX, max_reach=0.55, d_rpf=0.2, d_pfw=0.1)


def test_mould_subsegments_fit_the_box_at_their_stops(mould_seg):
    _, seg = mould_seg
    assert len(seg.subsegments) == 6 and seg.coverage == 1.0
    seen = np.zeros(len(seg.grid_xy), dtype=int)
    for sub in seg.subsegments:
        seen[sub.points] += 1
        assert BOX.contains(_in_R(sub, seg.reflected[sub.points])).all()
        assert sub.pose.theta == (0.0 if sub.side == "x-" else math.pi)
        assert sub.clearance_m >= 0.1 - 0.03
        # the robot base sits at the mount height, d_rpf behind the platform front
        np.testing.assert_allclose(sub.T_mesh_base[2, 3], Arm().mount_xyz[2])
    assert np.all(seen[seg.hit] == 1)
    # the symmetric mould is segmented symmetrically from both sides
    xm = [sorted(np.round(seg.grid_xy[s.points], 6).tolist()) for s in seg.subsegments[:3]]
    xp = [sorted(np.round([[0.9 - x, y] for x, y in seg.grid_xy[s.points]], 6).tolist())
          for s in seg.subsegments[3:]]  # fmt: skip
    assert xm == xp


def test_points_beyond_max_reach_stay_uncovered(mould_seg):
    mesh, _ = mould_seg
    seg = segment_workpiece(mesh, BOX, max_reach=0.2, d_rpf=0.2, d_pfw=0.1)
    covered = seg.label >= 0
    depth = np.minimum(seg.reflected[:, 0], 0.9 - seg.reflected[:, 0])
    assert np.all(depth[covered] <= 0.2 + 1e-9)
    assert np.all(~covered[seg.hit & (depth > 0.2)])
    assert seg.coverage == pytest.approx(covered.sum() / seg.hit.sum()) and seg.coverage < 0.5
    mid = np.abs(seg.grid_xy[:, 0] - 0.45) < 0.1
    assert not covered[mid].any()  # the middle of the form stays uncovered


def test_far_corners_out_of_ik_reach_are_dropped(mould_seg):
    mesh, _ = mould_seg
    far = box_from_size((0.45, 0.7, 0.1), x_min=0.4, z_r=0.1)
    seg = segment_workpiece(mesh, far, max_reach=0.45, d_rpf=0.3, d_pfw=0.1)
    assert 0.95 < seg.coverage < 1.0
    r = np.hypot(*np.array([_in_R(s, seg.reflected[s.points])[:, :2].T.max(axis=1)
                            for s in seg.subsegments]).T)  # fmt: skip
    assert r.max() < 0.9


def test_bad_input():
    with pytest.raises(InputError, match="side"):
        segment_workpiece(_plate(), BOX, sides=("y+",))
    far = _plate()
    far.apply_translation([0, 0, -5])  # below the box's z band: nothing covered
    assert segment_workpiece(far, BOX, check_ik=False).coverage == 0.0

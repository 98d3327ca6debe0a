"""The paper-04 pipeline end to end on part of the car roof: every program row through an
independent Eq. 8 chain, each compressed point painted exactly once, full coverage."""

from dataclasses import replace
from functools import cache

import numpy as np
import pytest
from scipy.spatial import cKDTree

from airis.errors import InfeasibleError
from airis.painting.coverage import compress, default_h_min, spacing
from airis.painting.mesh import load_mesh, parse_region, select_faces
from airis.painting.options import Options
from airis.painting.pipeline import run, run_on_mesh
from airis.painting.result import PROGRAM_COLUMNS
from airis.painting.surface import fill_triangles

REGION = parse_region("box:-2000,-2000,1400,2000,2000,2000")  # the roof's top
OPTS = Options(region=REGION, solver="2opt", compare_solvers=False)

# Table 1 exactly as printed (standard DH, mm): (d, a, alpha)
DH = [(89.2, 0.0, np.pi / 2), (0.0, 425.0, 0.0), (0.0, 392.3, 0.0), (109.2, 0.0, np.pi / 2),
      (94.7, 0.0, -np.pi / 2), (82.3, 0.0, 0.0)]  # fmt: skip


def trans(x, y, z):
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def eq8(platform, q):
    """Eq. 8 written out here, independently of airis.painting.nine_axis."""
    T = trans(*platform) @ np.diag([1.0, -1.0, -1.0, 1.0])  # Rot(x, π)
    for (d, a, al), th in zip(DH, q, strict=True):
        ct, st, ca, sa = np.cos(th), np.sin(th), np.cos(al), np.sin(al)
        T = T @ np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st],
                          [0, sa, ca, d], [0, 0, 0, 1]])  # fmt: skip
    return T @ trans(5.5, 94.5, 165.5) @ trans(0, 0, 113)


@cache
def roof_top():
    mesh = load_mesh("car")
    return mesh, run_on_mesh(mesh, OPTS)


def test_every_row_reaches_its_target_within_5mm_and_5deg():
    _, res = roof_top()
    assert res.compressed_points == len(res.program) > 1000
    for row in res.program:
        T = eq8(row[1:4], row[4:10])
        pos = np.linalg.norm(T[:3, 3] - row[10:13])
        cos = np.clip(T[:3, 2] @ -row[13:16] / np.linalg.norm(row[13:16]), -1, 1)
        assert pos <= 5.0 + 1e-6 and np.degrees(np.arccos(cos)) <= 5.0 + 1e-6
    assert res.max_position_error_mm <= 5.0 + 1e-6 and res.max_axis_error_deg <= 5.0 + 1e-6


def test_each_compressed_point_once_and_full_coverage():
    mesh, res = roof_top()
    d = spacing(OPTS.radius, OPTS.coverage)
    samples = fill_triangles(mesh, select_faces(mesh, REGION), default_h_min(d), "linear")
    comp = compress(samples.points, samples.normals, d)
    got = {tuple(np.round(p, 9)) for p in res.program[:, 10:13]}
    assert len(got) == len(res.program) == len(comp.points)  # no target twice
    assert got == {tuple(np.round(p, 9)) for p in comp.points}
    gap = cKDTree(res.program[:, 10:13]).query(samples.points)[0]
    assert gap.max() <= OPTS.radius  # every sampled point under some spray circle
    zones = res.program[:, 0].astype(int)
    runs = np.flatnonzero(np.diff(zones)) + 1  # zones are painted one after the other
    assert list(zones[np.r_[0, runs]]) == res.platform_order


def test_program_csv(tmp_path):
    _, res = roof_top()
    path = res.write_program(tmp_path / "p.csv")
    lines = path.read_text().splitlines()
    assert lines[0] == ",".join(PROGRAM_COLUMNS) and len(lines) == len(res.program) + 1
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    np.testing.assert_allclose(data, res.program, rtol=1e-9, atol=1e-9)


def test_thickness_and_tours_are_reported():
    _, res = roof_top()
    s = res.to_json()
    assert set(s["thickness"]) == {"mean", "min", "max", "cv"} and 0 < s["thickness"]["cv"] < 1
    assert s["tour_length_mm"]["2opt"] > 0 and len(s["zones"]) == len(s["platform_order"])


def test_a_region_too_tall_for_the_platform_is_infeasible(tmp_path):
    import trimesh

    wall = trimesh.creation.box(extents=(200, 1000, 4000))
    wall.apply_translation((0, 0, 2000))
    with pytest.raises(InfeasibleError, match="no platform position can reach"):
        run_on_mesh(wall, replace(OPTS, region=parse_region("z>0")))


@pytest.mark.slow
def test_whole_roof_with_every_solver():
    res = run()
    assert len(res.stops) == 6  # the paper's six platform stops
    assert res.max_position_error_mm <= 5 + 1e-6 and res.max_axis_error_deg <= 5 + 1e-6
    assert set(res.tour_length_mm) == {"ga", "ortools", "2opt"}
    assert res.coverage_gap_mm <= 50.0

"""Paper 02 end to end: the mission's must-shows (program rows through Pinocchio FK, the
waypoints on the true mesh, the subsegments inside the workspace box at their stops, the
tours), plan and table on the shipped halls, and users' own meshes, clouds and maps."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from airis.core.occupancy_grid import read_costmap
from airis.core.pointcloud import write_ply
from airis.errors import InfeasibleError
from airis.inspection.options import Options, PlanOptions, TableOptions
from airis.inspection.pipeline import plan, run, table
from airis.inspection.program import read_program


@pytest.fixture(scope="module")
def mission():
    return run(Options())


def test_program_rows_match_pinocchio_fk(mission):
    d = mission.to_json()
    assert d["outcome"] == "succeeded" and d["waypoints"] > 300
    assert d["max_fk_position_error_m"] < 1e-3
    assert d["max_fk_angle_error_deg"] < 0.1


def test_waypoints_on_the_true_mesh_at_one_mm_noise(mission):
    assert mission.options.noise == 0.001
    assert mission.accuracy.standoff_m.max() <= 2e-3  # standoff ± 2 mm
    assert mission.accuracy.normal_deg.max() <= 2.0  # within 2° of −normal


def test_subsegments_inside_the_workspace_box_at_their_stops(mission):
    from airis.inspection.program import Arm

    arm = Arm(mount_xyz=mission.options.mount_xyz, tool_offset_m=mission.options.tool_offset_m)
    box = mission.segmentation.box
    prog = mission.program
    for sub in mission.segmentation.subsegments:
        t = np.linalg.inv(arm.T_mesh_base(tuple(sub.pose)))
        reflected = mission.segmentation.reflected[sub.points]
        local = reflected @ t[:3, :3].T + t[:3, 3]
        assert box.contains(local).all(), sub.index
        assert np.allclose(prog.platform[prog.segment == sub.index], tuple(sub.pose))
    assert 0.5 < mission.segmentation.coverage < 1.0  # the middle stays uncovered (Sec. 3.2)


def test_tours_per_stop(mission):
    for stop in mission.stops:
        t = stop["tour_length_m"]
        assert t["christofides+2opt"] <= t["christofides"] + 1e-9
        assert t["christofides+2opt"] <= 1.02 * t["lkh"]  # within 2 % of LKH
        assert t["christofides"] <= 1.5 * t["lkh"]


def test_state_machine_log(mission):
    d = mission.to_json()
    paths = [s["path"] for s in d["states"]]
    for p in ("main/workspace", "main/segmentation", "main/navigation/plan",
              "main/manipulation/point_cloud", "main/manipulation/waypoint_generator",
              "main/manipulation/executor", "main/return/execute", "main"):  # fmt: skip
        assert p in paths
    assert len(d["legs"]) == d["segments"] + 1  # to every stop, then back to the dock
    assert d["states"][-1] == {"path": "main", "outcome": "succeeded"}


def test_seeded_and_written(mission, tmp_path):
    again = run(Options(spacing=0.1, seed=3))
    assert again.to_json() == run(Options(spacing=0.1, seed=3)).to_json()
    paths = mission.write(tmp_path / "run")
    names = {p.name for p in paths}
    assert {"config.json", "result.json", "program.csv", "mission.jsonl"} <= names
    back = read_program(tmp_path / "run" / "program.csv")
    assert len(back) == len(mission.program)
    np.testing.assert_allclose(back.q, mission.program.q, atol=1e-9)


def test_users_mesh_and_cloud(tmp_path):
    # a flat plate of another size as a user's STL: reachable at 0.75 m, not at 0.5 m
    outline = np.array([[0, 0], [0.7, 0], [0.7, 1.2], [0, 1.2]])
    faces = np.array([[0, 1, 2], [0, 2, 3]])
    for height, ok in ((0.75, True), (0.5, False)):
        path = tmp_path / f"plate{height}.stl"
        trimesh.creation.extrude_triangulation(outline, faces, height).export(path)
        if ok:
            res = run(Options(mesh=str(path), spacing=0.1))
            assert res.to_json()["segments"] >= 2
            assert res.accuracy.standoff_m.max() <= 2e-3
        else:
            with pytest.raises(InfeasibleError, match="reachable"):
                run(Options(mesh=str(path), spacing=0.1))
    # the blade tip's surface sampled as a user's PLY cloud: the camera is not simulated
    from airis.inspection.mould import load_mesh

    pts, faces_hit = trimesh.sample.sample_surface(load_mesh("blade_tip"), 200_000, seed=1)
    top = pts[load_mesh("blade_tip").face_normals[faces_hit][:, 2] > 0.3]
    rec = np.zeros(len(top), dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4")])
    rec["x"], rec["y"], rec["z"] = top.T
    cloud = write_ply(tmp_path / "c.ply", rec)
    res = run(Options(cloud=str(cloud), spacing=0.1))
    assert res.accuracy.standoff_m.max() <= 2e-3
    assert res.accuracy.normal_deg.max() <= 2.0


def test_plan_json_and_costmap_out(tmp_path):
    res = plan(PlanOptions(hall="hall02", planners="astar,astar_zone"))
    d = res.to_json()
    for key in ("resolution", "origin", "size", "move_cost", "connectivity", "lethal_threshold",
                "planners"):  # fmt: skip
        assert key in d
    assert d["size"] == [1200, 1200] and d["resolution"] == 0.05
    for v in d["planners"].values():
        assert {"path", "cost", "expanded_cells", "time_ms", "length_m"} <= set(v)
        assert v["path"][0] == pytest.approx(d["start"], abs=0.05)
    yaml_path = res.write_costmap(tmp_path / "c.pgm")
    back = read_costmap(yaml_path)
    np.testing.assert_array_equal(back.costs, res.costmap.costs)


def test_table_on_one_hall_matches_the_oracle():
    res = table(TableOptions(halls=("hall03",)))
    o = res.oracle
    assert o["tuples"] == 10
    assert o["dijkstra_max_rel_error"] <= 1e-9 and o["astar_max_rel_error"] <= 1e-9
    assert o["pyastar2d_max_rel_error"] <= 1e-9 and o["mcp_max_rel_error"] <= 1e-9
    t1 = res.table1
    assert t1["astar_zone"]["amse_m2"] <= 0.25 and t1["dijkstra_zone"]["amse_m2"] <= 0.25
    assert t1["astar"]["expanded_cells"] < t1["dijkstra"]["expanded_cells"]

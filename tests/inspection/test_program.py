"""The robot program (paper 02 Sec. 2.3.3-2.4): IK per waypoint, Pinocchio FK, the CSV."""

from __future__ import annotations

import math

import numpy as np
import pytest

from airis.core.geometry import pose_matrices, rotation_angle_between
from airis.core.raycast import RayCaster
from airis.core.robot import load_example_robot
from airis.errors import InfeasibleError, InputError
from airis.inspection.camera import scan_cloud
from airis.inspection.mould import load_mesh
from airis.inspection.program import (
    HEADER,
    HOME_Q,
    Arm,
    ProgramSegment,
    build_program,
    fk_errors,
    platform_matrix,
    read_program,
    solve_ik,
    write_program,
)
from airis.inspection.segmentation import segment_workpiece
from airis.inspection.surface import fit_surface
from airis.inspection.waypoints import grid_waypoints
from airis.inspection.workspace import analyse_workspace, box_from_size, ur_kinematics

ARM = Arm(mount_xyz=(0.1, 0.0, 0.76), tool_offset_m=0.1)


@pytest.fixture(scope="module")
def program():
    """The mission's manipulation chain on the shipped mould at σ = 1 mm."""
    mesh = load_mesh("blade_tip")
    caster = RayCaster(mesh)
    ana = analyse_workspace(tool_offset_m=ARM.tool_offset_m, d_rpf=0.2, d_pfw=0.1)
    box = box_from_size((0.45, 0.7, 0.1), x_min=0.3)
    seg = segment_workpiece(mesh, box, max_reach=ana.max_reach, arm=ARM, d_rpf=0.2,
                            d_pfw=0.1, caster=caster)  # fmt: skip
    rng = np.random.default_rng(0)
    stops = []
    for sub in seg.subsegments:
        cloud = scan_cloud(mesh, sub.scan_lower, sub.scan_upper, rng=rng, caster=caster)
        wp = grid_waypoints(fit_surface(cloud.points), seg.grid_xy[sub.points], 0.1)
        g = seg.grid_xy[sub.points]
        row = np.round((g[:, 1] - g[:, 1].min()) / 0.05).astype(int)
        order = np.lexsort((np.where(row % 2, -g[:, 0], g[:, 0]), row))  # serpentine
        stops.append(ProgramSegment(sub.index, tuple(sub.pose), wp.positions[order],
                                    wp.quaternions[order]))  # fmt: skip
    return stops, build_program(stops, ARM)


def test_rows_match_their_pose_through_pinocchio_fk(program):
    """Must show: each row through Pinocchio FK of platform + mount + UR5 + tool matches
    its pose to 1 mm / 0.1°."""
    stops, prog = program
    assert len(prog) == sum(len(s.positions) for s in stops) == 720
    robot = load_example_robot("ur5", with_collision=False)
    t_row = pose_matrices(prog.positions, prog.quaternions)
    for i in range(len(prog)):
        t_base = robot.fk(prog.q[i], "base_link")
        t_tool0 = robot.fk(prog.q[i], "tool0")
        mount = np.eye(4)
        mount[:3, 3] = ARM.mount_xyz  # in the platform frame
        t = platform_matrix(prog.platform[i]) @ mount @ np.linalg.solve(t_base, t_tool0)
        t[:3, 3] += ARM.tool_offset_m * t[:3, 2]
        assert np.linalg.norm(t[:3, 3] - t_row[i, :3, 3]) < 1e-3
        assert math.degrees(float(rotation_angle_between(t[:3, :3], t_row[i, :3, :3]))) < 0.1
    pos, ang = fk_errors(prog, ARM)
    assert pos.max() < 1e-9 and ang.max() < 1e-9


def test_nearest_branch_and_limits(program):
    _, prog = program
    lim = load_example_robot("ur5", with_collision=False).limits
    assert np.all(prog.q >= lim.lower) and np.all(prog.q <= lim.upper)
    kin = ur_kinematics("ur5")
    # brute force over the 8 branches and the 2π images: the program's pick is nearest
    for i in range(1, len(prog)):
        if prog.segment[i] != prog.segment[i - 1]:
            continue
        t = np.linalg.inv(ARM.T_mesh_base(prog.platform[i])) @ pose_matrices(
            prog.positions[i], prog.quaternions[i]) @ np.linalg.inv(ARM.T_tool0_sensor)  # fmt: skip
        best = math.inf
        for q in kin.ik(t):
            if not np.all(np.isfinite(q)):
                continue
            alts = q + 2 * np.pi * np.array([[-1], [0], [1]])
            alts = np.where((alts >= lim.lower) & (alts <= lim.upper), alts, np.inf)
            step = np.min(np.abs(alts - prog.q[i - 1]), axis=0)
            best = min(best, float(np.linalg.norm(step)))
        assert np.linalg.norm(prog.q[i] - prog.q[i - 1]) == pytest.approx(best, abs=1e-9)
    # neighbouring waypoints (≤ 6 cm apart) need small joint moves: no branch flips
    same = prog.segment[1:] == prog.segment[:-1]
    assert np.linalg.norm(np.diff(prog.positions, axis=0), axis=1)[same].max() < 0.06
    assert np.abs(np.diff(prog.q, axis=0))[same].max() < 0.5


def test_first_waypoint_nearest_home():
    t = ARM.sensor_pose((0.0, 0.0, 0.0), np.array(HOME_Q))
    q = solve_ik(ARM, (0.0, 0.0, 0.0), t[None])
    np.testing.assert_allclose(q[0], HOME_Q, atol=1e-9)


def test_infeasible_waypoint_is_named():
    t = np.tile(np.eye(4), (2, 1, 1))
    t[:, :3, :3] = np.diag([1.0, -1.0, -1.0])
    t[0, :3, 3] = [0.5, 0.0, 0.9]
    t[1, :3, 3] = [3.0, 0.0, 0.9]  # far out of reach
    with pytest.raises(InfeasibleError, match=r"segment 4 waypoint 1 at \(3\.000") as exc:
        solve_ik(ARM, (0.0, 0.0, 0.0), t, segment=4)
    assert exc.value.reason == "ik"


def test_csv_round_trip_header_and_atomicity(program, tmp_path):
    _, prog = program
    path = write_program(tmp_path / "p.csv", prog)
    lines = path.read_text().splitlines()
    assert lines[0] == ("segment,platform_x,platform_y,platform_theta,q1,q2,q3,q4,q5,q6,"
                        "x,y,z,qx,qy,qz,qw")  # fmt: skip
    assert ",".join(HEADER) == lines[0] and len(lines) == len(prog) + 1
    back = read_program(path)
    for name in ("segment", "platform", "q", "positions", "quaternions"):
        np.testing.assert_array_equal(getattr(back, name), getattr(prog, name))
    # a failing write leaves no file
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(OSError):
        write_program(blocker / "p.csv", prog)
    assert not (blocker / "p.csv").exists()


@pytest.mark.parametrize(
    ("text", "words", "line"),
    [
        ("a,b\n1,2\n", "header", 1),
        (",".join(HEADER) + "\n0,1,2\n", "columns", 2),
        (",".join(HEADER) + "\n" + ",".join(["0"] + ["x"] * 16) + "\n", "not a number", 2),
        (",".join(HEADER) + "\n" + ",".join(["0"] + ["nan"] * 16) + "\n", "non-finite", 2),
    ],
)
def test_bad_program_files(tmp_path, text, words, line):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(InputError, match=words) as exc:
        read_program(path)
    assert exc.value.line == line and exc.value.path == path


def test_empty_program():
    prog = build_program([], ARM)
    assert len(prog) == 0 and prog.q.shape == (0, 6)

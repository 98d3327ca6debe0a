"""``airis mobile-manipulator``: JSON keys, CSV output, bad input."""

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from airis.cli.main import app
from airis.core.trajectory import PoseTrajectory, write_tum
from airis.mobile_manipulation.scenario import default_start, scenario

runner = CliRunner()


def test_ellipse_json_and_csv(tmp_path):
    csv = tmp_path / "joints.csv"
    r = runner.invoke(app, ["mobile-manipulator", "--trajectory", "ellipse", "--json",
                            "--out", str(csv)])  # fmt: skip
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    for k in ("steps", "feasible", "max_position_error", "max_orientation_error",
              "limit_violations", "initial", "final", "min", "min_self_collision_distance",
              "us_per_step"):  # fmt: skip
        assert k in d
    for k in ("initial", "final", "min"):
        assert set(d[k]) >= {"omega_a", "omega_pa", "omega_mm"}
    assert d["feasible"] and d["limit_violations"] == 0 and d["max_position_error"] < 1e-3
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert data.shape == (d["steps"], 1 + 10 + 9)


def test_user_tum_task_follows_the_poses(tmp_path):
    sc = scenario("ellipse")
    # the first 4 s of the ellipse as a TUM file, started from the same configuration
    k = 201
    traj = PoseTrajectory(sc.task.t[:k], sc.task.p[:k], sc.task.q[:k], name="arc")
    f = tmp_path / "arc.tum"
    write_tum(traj, f)
    start = ",".join(repr(float(x)) for x in default_start("ellipse"))
    r = runner.invoke(app, ["mobile-manipulator", "--trajectory", str(f), f"--start={start}",
                            "--json"])  # fmt: skip
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["steps"] == k and d["max_position_error"] < 2e-3


@pytest.mark.parametrize(
    "args, what",
    [
        (["--start", "1,2,3"], "10 values"),
        (["--start", "a,b"], "not numbers"),
        (["--start", "0,0,0,0.5,0,0,0,0,0,0"], "outside"),
        (["--trajectory", "nope.tum", "--start", "0,0,0,0.1,-0.5,-1,1,-1,-1.5,0"], "nope.tum"),
    ],
)
def test_bad_input_is_one_line_exit_2(args, what):
    r = runner.invoke(app, ["mobile-manipulator", *args])
    assert r.exit_code == 2
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and what in lines[0]


def test_malformed_tum(tmp_path):
    f = tmp_path / "bad.tum"
    f.write_text("0 0 0 0 0 0 0 1\n0.02 0 0 0 0 0 1\n")
    start = ",".join(repr(float(x)) for x in default_start("lissajous"))
    r = runner.invoke(app, ["mobile-manipulator", "--trajectory", str(f), f"--start={start}"])
    assert r.exit_code == 2 and "bad.tum:2" in r.stderr


def test_qp_controller_with_plots(tmp_path):
    r = runner.invoke(app, ["mobile-manipulator", "--trajectory", "ellipse", "--controller",
                            "qp", "--plot", str(tmp_path / "figs"), "--json"])  # fmt: skip
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["controller"] == "qp" and d["feasible"] and d["limit_violations"] == 0
    assert d["qp_median_ms"] > 0 and d["min_limit_margin"] > 0
    assert (tmp_path / "figs" / "run.png").stat().st_size > 10_000
    assert "<canvas" in (tmp_path / "figs" / "replay.html").read_text()


def test_urdf_arm_on_an_omni_base():
    r = runner.invoke(app, ["mobile-manipulator", "--trajectory", "ellipse", "--arm", "ur5",
                            "--base", "omni", "--json"])  # fmt: skip
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["robot"] == {"arm": "ur5", "base": "omni", "nq": 9, "nu": 9}
    assert d["feasible"] and d["limit_violations"] == 0 and d["max_position_error"] < 1e-3
    assert d["self_collision_pairs"][0] == "shoulder_lift_joint"  # coal by default


@pytest.mark.parametrize(
    "args, what",
    [
        (["--arm", "nope.urdf"], "nope.urdf"),
        (["--arm", "ur5", "--start", "0,0,0,0.1,0,0,0,0,0,0"], "9 values"),
        (["--arm", "ur5", "--self-collision", "paper"], "ITRI robot only"),
        (["--plot", __file__], "must be a folder"),
    ],
)
def test_bad_robot_options(args, what):
    r = runner.invoke(app, ["mobile-manipulator", "--trajectory", "ellipse", *args])
    assert r.exit_code == 2, r.output
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and what in lines[0]


@pytest.mark.parametrize("content", [b"<robot name='x'><link name='a'/><joint", b"hello\n", b""])
def test_bad_urdf_is_one_line_without_parser_noise(tmp_path, content):
    """In a real process (fd 2 not captured): the C++ URDF parser prints nothing."""
    import subprocess
    import sys

    f = tmp_path / "arm.urdf"
    f.write_bytes(content)
    r = subprocess.run(
        [sys.executable, "-m", "airis.cli.main", "mobile-manipulator", "--trajectory",
         "ellipse", "--arm", str(f)],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert r.returncode == 2 and r.stdout == ""
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: ") and "arm.urdf" in lines[0]


def test_infeasible_run_exits_1_and_writes_nothing(tmp_path):
    r = runner.invoke(app, ["mobile-manipulator", "--objective", "arm", "--json",
                            "--out", str(tmp_path / "j.csv")])  # fmt: skip
    assert r.exit_code == 1
    doc = json.loads(r.stdout)  # issue 3: the JSON says feasible false and why
    assert doc["feasible"] is False and "step" in doc["failure"]
    assert "infeasible" in r.stderr and "step" in r.stderr
    assert not any(tmp_path.iterdir())

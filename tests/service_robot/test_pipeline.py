"""The service-robot pipeline: each command's result against independent references
(FK of the IK answer, the speech parser, the chores' own summaries), run folders, and
user inputs (a bare ROS map, a scan log written by the simulator)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from airis.errors import InfeasibleError, InputError
from airis.service_robot.arm import Arm
from airis.service_robot.options import IKOptions, LocalizeOptions, Options, SayOptions, TaskOptions
from airis.service_robot.pipeline import DEFAULT_TARGET, ik, localize, run, say, task


def test_default_ik_target_is_reachable_and_fk_checks_it():
    d = ik(IKOptions(target=DEFAULT_TARGET)).to_json()
    (s,) = d["solutions"]
    assert s["reachable"] and s["position_error_m"] <= 1e-9
    np.testing.assert_allclose(Arm().position(s["q"]), DEFAULT_TARGET, atol=1e-9)


def test_ik_csv_with_an_unreachable_row(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text("x,y,z\n0.493,0.305,-0.238\n3,0,0\n")
    d = ik(IKOptions(targets=str(p))).to_json()
    assert [s["reachable"] for s in d["solutions"]] == [True, False]
    assert d["solutions"][1]["position_error_m"] > 1.0


def test_say_fills_slots_from_the_world():
    d = say(
        SayOptions("charmie bring the water botle from the kitchen counter to grandma")
    ).to_json()
    assert d["intent"] == "find_and_bring"
    assert d["slots"] == {"user": "grandma", "object": "water bottle", "place": "kitchen counter"}
    assert d["names"]["object"] == "water_bottle"
    assert d["confirm"].startswith("Do you want me to bring the water bottle")
    assert say(SayOptions("bring me a cup")).to_json()["intent"] == "none"  # no wake word


def test_task_matches_the_chores_summary(tmp_path):
    from airis.service_robot.chores import ChoreJob, run_chore, summarize

    res = task(TaskOptions(chores="carry-bag,check-patients", episodes=4, seed=3))
    d = res.to_json()
    ref = summarize([run_chore(ChoreJob("carry-bag", seed=3 + k)) for k in range(4)])
    assert d["chores"]["carry-bag"]["success_rate"] == pytest.approx(ref.success_rate)
    assert d["chores"]["carry-bag"]["collisions"] == ref.collisions
    assert set(d["chores"]) == {"carry-bag", "check-patients"}
    res.write(tmp_path / "run")
    mmd = (tmp_path / "run" / "check-patients.mmd").read_text()
    assert "stateDiagram" in mmd
    assert json.loads((tmp_path / "run" / "result.json").read_text())["episodes"] == 4


def test_navigate_one_trial_has_a_trajectory_that_reaches_the_goal(tmp_path):
    res = run(Options(trials=1, people=0, seed=2))
    d = res.to_json()
    (t,) = d["trials"]
    traj = np.asarray(d["trajectory"])
    assert traj.shape[1] == 4 and traj[0, 0] == 0.0
    assert t["success"] and not t["collided"], t["reason"]
    assert math.hypot(*(traj[-1, 1:3] - t["goal"])) <= 0.10 + 0.05
    assert t["path_length_m"] >= t["optimal_length_m"] * 0.9
    res.write(tmp_path / "out")
    assert (tmp_path / "out" / "config.json").exists()
    png = res.with_plots(tmp_path / "p.png").plots
    assert png and png[0].exists()


def test_navigate_on_a_bare_ros_map_with_a_wall(tmp_path):
    from airis.core.occupancy_grid import grid_from_rectangles, write_map

    grid = grid_from_rectangles((6.0, 3.0), 0.05, [(2.9, 0.0, 3.1, 2.0)])
    path = write_map(tmp_path / "lab.yaml", grid)
    d = run(Options(map=str(path), start=(1.0, 1.0), goal=(5.0, 1.0), trials=1, people=0)).to_json()
    assert d["map"] == "lab"
    assert d["trials"][0]["success"], d["trials"][0]["reason"]
    assert d["mean_optimal_length_m"] > 4.0  # around the wall's open end


def test_navigate_blocked_start_and_no_route(tmp_path):
    from airis.core.occupancy_grid import grid_from_rectangles, write_map

    grid = grid_from_rectangles((6.0, 3.0), 0.05, [(2.9, 0.0, 3.1, 3.0)])
    path = str(write_map(tmp_path / "closed.yaml", grid))
    with pytest.raises(InputError, match="start"):
        run(Options(map=path, start=(3.0, 1.0), goal=(5.0, 1.0), trials=1))
    with pytest.raises(InfeasibleError, match="no path"):
        run(Options(map=path, start=(1.0, 1.0), goal=(5.0, 1.0), trials=1))


def test_localize_on_the_simulators_scan_log(tmp_path):
    from airis.core.scan_log import write_scan_log
    from airis.service_robot.localization import LocalizationOptions, simulate_route
    from airis.service_robot.world import load_world

    trace = simulate_route(load_world("apartment"), LocalizationOptions(duration_s=25.0), 1)
    log = trace.log
    p = write_scan_log(tmp_path / "log.csv", log.t, log.odom, log.ranges)
    d = localize(LocalizeOptions(log=str(p), particles=3000, seed=1)).to_json()
    assert len(d["estimates"]) == log.t.size
    np.testing.assert_allclose([e[0] for e in d["estimates"]], log.t)
    if d["converged"]:  # then the estimate is near the truth at the end
        est = np.asarray(d["estimates"][-1][1:3])
        assert np.hypot(*(est - trace.truth[-1][:2])) < 0.5
    sim = localize(LocalizeOptions(runs=1, seed=0, amcl="ours")).to_json()
    assert sim["converged"] and sim["position_rmse_m"] <= 0.08


def test_localize_reads_a_rosbag2_like_the_csv(tmp_path):
    from airis.core.bag import write_scan_bag
    from airis.core.scan_log import write_scan_log
    from airis.service_robot.localization import LocalizationOptions, simulate_route
    from airis.service_robot.world import load_world

    log = simulate_route(load_world("apartment"), LocalizationOptions(duration_s=8.0), 2).log
    a = log.angles
    bag = write_scan_bag(tmp_path / "drive", log.t + 100.0, log.ranges, log.t + 100.0, log.odom,
                         angle_min=float(a[0]), angle_increment=float(a[1] - a[0]))  # fmt: skip
    # LaserScan ranges are float32: the CSV gets the same values
    r32 = log.ranges.astype(np.float32).astype(float)
    csv = write_scan_log(tmp_path / "drive.csv", log.t, log.odom, r32)
    d_bag = localize(LocalizeOptions(log=str(bag), particles=500, seed=4)).to_json()
    d_csv = localize(LocalizeOptions(log=str(csv), particles=500, seed=4)).to_json()
    est_bag, est_csv = np.asarray(d_bag["estimates"]), np.asarray(d_csv["estimates"])
    assert est_bag.shape == est_csv.shape == (log.t.size, 4)
    # the same scans and odometry: the same filter run (times offset by the bag's stamps)
    # until resampling amplifies the float32 beam angles of LaserScan (1e-7 rad apart)
    np.testing.assert_allclose(est_bag[:, 0] - est_bag[0, 0], est_csv[:, 0] - est_csv[0, 0],
                               atol=1e-6)  # fmt: skip
    np.testing.assert_allclose(est_bag[:20, 1:], est_csv[:20, 1:], atol=1e-4)


@pytest.mark.parametrize("chore", ["carry-bag", "find-and-bring", "follow-me", "lay-table"])
def test_task_on_a_bare_map_is_one_input_error(tmp_path, chore):
    from airis.core.occupancy_grid import grid_from_rectangles, write_map

    path = write_map(tmp_path / "bare.yaml", grid_from_rectangles((5.0, 5.0), 0.05, []))
    with pytest.raises(InputError, match="world 'bare'"):
        task(TaskOptions(chores=chore, world=str(path), episodes=1))

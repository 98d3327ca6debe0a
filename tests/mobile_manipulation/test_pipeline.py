"""The system contract of paper 01: Options validation, pipeline.run, Result, the shared
loop behind the Controller protocol, and the paper pairs' Eq. 22 gradient on the robot."""

import json

import numpy as np
import pytest

from airis.errors import InputError
from airis.mobile_manipulation.collision_pairs import CollisionPairs
from airis.mobile_manipulation.controllers.base import Command, Sensed
from airis.mobile_manipulation.loop import track
from airis.mobile_manipulation.options import Options, parse_start
from airis.mobile_manipulation.pipeline import run
from airis.mobile_manipulation.scenario import default_start, scenario
from tests.mobile_manipulation.cli_cases import ARC, ELLIPSE_START


@pytest.mark.parametrize(
    "kw, param",
    [
        ({"start": (np.nan,) * 10}, "start"),
        ({"start": (1e300,) + (0.0,) * 9}, "start"),
        ({"start": ()}, "start"),
        ({"objective": "speed"}, "objective"),
        ({"controller": "mpc"}, "controller"),
        ({"base": "tracked"}, "base"),
        ({"self_collision": "mesh"}, "self_collision"),
        ({"a_zpj": float("inf")}, "a_zpj"),
        ({"arm": "ur5", "self_collision": "paper"}, "self_collision"),
        ({"trajectory": " "}, "trajectory"),
    ],
)
def test_options_reject_bad_values_naming_the_field(kw, param):
    with pytest.raises(InputError) as err:
        Options(**kw)
    assert err.value.param == param


def test_parse_start():
    assert parse_start("1, 2,3") == (1.0, 2.0, 3.0)
    with pytest.raises(InputError, match="not numbers"):
        parse_start("1,x")


def test_start_outside_the_joint_limits_names_start():
    q = list(default_start("ellipse"))
    q[3] = 0.5  # the lift's limit is 0.25 m
    with pytest.raises(InputError, match="outside") as err:
        run(Options("ellipse", start=tuple(q)))
    assert err.value.param == "start"


def test_pipeline_on_a_tum_task_writes_the_run_folder(tmp_path):
    start = tuple(float(x) for x in ELLIPSE_START.split(","))
    res = run(Options(str(ARC), start=start))
    doc = res.to_json()
    assert res.feasible and doc["steps"] == 101 and doc["trajectory"] == "arc"
    assert doc["objective"] == "mm" and doc["controller"] == "paper"
    assert doc["max_position_error"] < 2e-3
    files = res.write(tmp_path / "run")
    assert {p.name for p in files} == {"config.json", "result.json", "joints.csv"}
    assert json.loads((tmp_path / "run" / "result.json").read_text()) == json.loads(json.dumps(doc))
    config = json.loads((tmp_path / "run" / "config.json").read_text())
    assert config["trajectory"] == str(ARC) and config["start"] == list(start)
    data = np.loadtxt(tmp_path / "run" / "joints.csv", delimiter=",", skiprows=1)
    assert data.shape == (101, 1 + 10 + 9)


class _Still:
    """A controller that commands zero inputs: the loop's contract on its own."""

    name = "still"
    pair_names = ("elbow",)

    def start(self, task, omega_a_max, omega_pa_max):
        self.n = 0

    def step(self, s: Sensed) -> Command:
        self.n += 1
        nu = 9
        return Command(np.zeros(nu), np.zeros(10), 0.0, 1.0, np.array([0.1]))

    def extra(self, steps):
        return {"calls": self.n}


def test_the_loop_runs_any_controller():
    sc = scenario("ellipse")
    ctrl = _Still()

    def measures(q):
        return 1.0, 1.0, np.zeros(10), np.zeros(10)

    res = track(sc.robot, sc.task, sc.q0, measures, 1.0, 1.0, ctrl)
    assert res.feasible and len(res.t) == len(sc.task.t)
    assert np.all(res.q == sc.q0) and res.extra == {"calls": len(sc.task.t) - 1}
    assert np.all(res.d_elbow[:-1] == 0.1) and np.isnan(res.d_wrist).all()
    assert res.position_error[-1] > 0.1  # standing still, the task runs away


def test_paper_pairs_gradient_matches_finite_differences():
    """Eq. 22 as the paper's law evaluates it: the elbow/wrist plane distances on the robot."""
    sc = scenario("ellipse")
    pairs = CollisionPairs(sc.robot, "paper", elbow_frame="link_3", wrist_frame="link_6",
                           elbow_height=0.5, wrist_front=0.37, wrist_check_height=10.0)  # fmt: skip
    q = sc.q0 + np.random.default_rng(2).normal(scale=0.05, size=10)
    h = 1e-6
    for j, (_, grad, active) in enumerate(pairs(q)):
        assert active
        fd = []
        for i in range(10):
            e = np.zeros(10)
            e[i] = h
            fd.append((pairs(q + e)[j][0] - pairs(q - e)[j][0]) / (2 * h))
        np.testing.assert_allclose(grad, fd, atol=1e-7)


def test_run_folder_with_plots_and_a_single_png(tmp_path):
    start = tuple(float(x) for x in ELLIPSE_START.split(","))
    res = run(Options(str(ARC), start=start, controller="qp"))
    names = {p.name for p in res.write(tmp_path / "run", plots=True)}
    assert names == {"config.json", "result.json", "joints.csv", "run.png", "replay.html"}
    assert [p.name for p in res.write_plots(tmp_path / "main.png")] == ["main.png"]
    assert res.to_json()["plots"] == [str(tmp_path / "main.png")]

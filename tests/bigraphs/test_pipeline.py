"""The system contract of paper 13: Options checks, ``pipeline.run`` (the one way to run),
``Result.to_json`` / ``write`` and the quick reproduce section."""

from __future__ import annotations

import json

import pytest

from airis.bigraphs.options import Options
from airis.bigraphs.pipeline import run
from airis.errors import InfeasibleError, InputError


@pytest.mark.parametrize(
    ("kwargs", "param"),
    [
        ({"max_states": 0}, "max_states"),
        ({"command": "plan", "n": 0}, "n"),
        ({"command": "plan", "l": -1}, "l"),
        ({"command": "plan", "strategy": "fastest"}, "strategy"),
        ({"command": "plan", "goal": " "}, "goal"),
        ({"command": "verify", "walk": ""}, "walk"),
        ({"command": "verify", "walk": " , "}, "walk"),
        ({"command": "verify", "max_time": -1}, "max_time"),
        ({"sync": "never"}, "sync"),
        ({"command": "run"}, "command"),
        ({"forbid": ("",)}, "forbid"),
    ],
)
def test_options_refuse_bad_values(kwargs, param):
    with pytest.raises(InputError) as info:
        Options(**kwargs)
    assert info.value.param == param


def test_options_intro_defaults_and_required_goal_and_walk():
    assert Options(command="plan").goal == "s2"
    assert Options(command="verify").walk == "f1,f4"
    with pytest.raises(InputError, match="--goal is required"):
        Options(model="example2", command="plan")
    with pytest.raises(InputError, match="--walk is required"):
        Options(model="example2", command="verify")


def test_explore_times_untraced_and_memory_only_when_asked():
    d = run(Options()).to_json()
    assert (d["states"], d["transitions"]) == (3, 4) and d["peak_memory_mb"] is None
    assert d["runtime_s"] > 0
    assert run(Options(memory=True)).to_json()["peak_memory_mb"] > 0


def test_plan_and_verify_results(tmp_path):
    plan = run(Options(command="plan", strategy="up-to-l", l=2))
    assert [w["labels"] for w in plan.to_json()["walks"]] == [["f3"], ["f1", "f4"], ["f2", "f4"]]
    written = {p.name for p in plan.write(tmp_path / "plan")}
    assert written == {"config.json", "result.json", "gantt.png"}
    assert json.loads((tmp_path / "plan" / "result.json").read_text())["count"] == 3
    ver = run(Options(model="example2", command="verify", walk="r1,r1,r2,r2"))
    assert ver.to_json()["ok"] and ver.requirement_error() is None
    names = {p.name for p in ver.write(tmp_path / "verify")}
    assert names == {"config.json", "result.json", "gantt.png", "states.png"}
    config = json.loads((tmp_path / "verify" / "config.json").read_text())
    assert config["command"] == "verify" and config["walk"] == "r1,r1,r2,r2"


def test_plan_without_walk_is_infeasible():
    with pytest.raises(InfeasibleError, match="no walk"):
        run(Options(model="example2", command="plan", goal="AT3.(B | B)", max_time=1))


def test_verify_forbidden_pattern_is_a_requirement_error():
    res = run(Options(model="example2", command="verify", walk="r1,r1,r2,r2",
                      forbid=("AT2.(B | B)",)))  # fmt: skip
    err = res.requirement_error()
    assert err is not None and "time 1" in str(err)


@pytest.mark.slow
def test_quick_section_keeps_the_summary_keys(tmp_path):
    from airis.bigraphs.reproduce import section

    s = section("quick", out=tmp_path)
    assert s.error is None and s.reduced and "warehouse3" in s.reduced[0]
    assert set(s.summary) >= {"intro", "table21_ok", "example1", "example2", "warehouse"}
    wh = s.summary["warehouse"]
    assert wh["first"]["lengths"] == [15] and wh["first"]["mission_times"] == [21]
    assert wh["max_time_20"]["lengths"] == [18] and "size3" not in wh
    assert all(s.summary["intro"].values()) and s.summary["table21_ok"]

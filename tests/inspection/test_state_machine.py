"""The nested task executive of paper 02 (Sec. 2.4, Fig. 10): airis.inspection.state_machine."""

from __future__ import annotations

import itertools
import json

import pytest

from airis.errors import InfeasibleError, InputError
from airis.inspection.state_machine import (
    CallbackState,
    RemappedUserdata,
    State,
    StateMachine,
    Step,
)


class Plan(State):
    """Fails (``aborted``) on the first ``fails`` attempts per goal, then plans."""

    outcomes = ("planned", "aborted")

    def __init__(self, fails: int):
        self.fails = fails
        self.calls: dict[str, int] = {}

    def execute(self, userdata):
        goal = userdata["goal"]
        self.calls[goal] = self.calls.get(goal, 0) + 1
        if self.calls[goal] <= self.fails:
            return "aborted"
        userdata["path"] = f"path to {goal}"
        return "planned"


def cb(outcomes, fn):
    return CallbackState(outcomes, fn)


def mission(plan_fails=1, plan_retries=2):
    """Fig. 10: main → navigation (plan, execute) → manipulation (cloud, waypoints, move)."""
    plan = Plan(plan_fails)
    navigation = StateMachine(
        outcomes=("arrived", "aborted"),
        states={
            "plan": Step(plan, {"planned": "execute", "aborted": "aborted"},
                         retries=plan_retries),
            "execute": Step(cb(("done",), lambda ud: ud.update(at=ud["goal"]) or "done"),
                            {"done": "arrived"}),
        },
    )  # fmt: skip

    def cloud(ud):
        ud["cloud"] = f"cloud of {ud['area']}"
        return "succeeded"

    def waypoints(ud):
        ud["waypoints"] = [ud["cloud"], "wp"]
        return "succeeded"

    def move(ud):
        ud["scanned"] = [*ud.get("scanned", []), ud["area"]]
        return "succeeded"

    manipulation = StateMachine(
        outcomes=("scanned", "aborted"),
        states={
            "point_cloud": Step(cb(("succeeded", "aborted"), cloud),
                                {"succeeded": "waypoint_generator", "aborted": "aborted"}),
            "waypoint_generator": Step(cb(("succeeded",), waypoints),
                                       {"succeeded": "executor"}),
            "executor": Step(cb(("succeeded", "aborted"), move),
                             {"succeeded": "scanned", "aborted": "aborted"}),
        },
    )  # fmt: skip

    def next_goal(ud):
        if not ud["goals"]:
            return "done"
        ud["pose_goal"], ud["scan_area"] = ud["goals"].pop(0)
        return "goal"

    main = StateMachine(
        outcomes=("succeeded", "failed"),
        states={
            "next_goal": Step(cb(("goal", "done"), next_goal),
                              {"goal": "navigation", "done": "succeeded"}),
            "navigation": Step(navigation, {"arrived": "manipulation", "aborted": "failed"},
                               remapping={"goal": "pose_goal", "path": "nav_path"}),
            "manipulation": Step(manipulation, {"scanned": "next_goal", "aborted": "failed"},
                                 remapping={"area": "scan_area"}),
        },
        initial="next_goal",
    )  # fmt: skip
    return main, plan


def fake_clock():
    ticks = itertools.count()
    return lambda: float(next(ticks))


def test_nested_machine_with_retries_and_remapping():
    main, plan = mission(plan_fails=1, plan_retries=2)
    ud = {"goals": [("g1", "a1"), ("g2", "a2")]}
    run = main.run(ud)
    assert run.outcome == "succeeded" and run.userdata is ud
    assert ud["scanned"] == ["a1", "a2"]
    assert ud["nav_path"] == "path to g2" and "path" not in ud  # written through the remapping
    assert ud["at"] == "g2" and ud["waypoints"] == ["cloud of a2", "wp"]
    assert plan.calls == {"g1": 2, "g2": 2}  # one retry per goal
    plans = [r for r in run.records if r["path"] == "main/navigation/plan" and r["event"] == "exit"]
    assert [(r["attempt"], r["outcome"]) for r in plans] == [(1, "aborted"), (2, "planned")] * 2


def test_retries_exhausted_propagate_the_outcome():
    main, plan = mission(plan_fails=5, plan_retries=2)
    run = main.run({"goals": [("g1", "a1")]})
    assert run.outcome == "failed" and plan.calls == {"g1": 3}
    exits = [r for r in run.records if r["event"] == "exit"]
    assert [r["outcome"] for r in exits if r["path"] == "main/navigation"] == ["aborted"]
    assert exits[-1] == {**exits[-1], "path": "main", "outcome": "failed"}


def test_jsonl_log_file_and_callable(tmp_path):
    main, _ = mission()
    lines: list[str] = []
    run = main.run({"goals": [("g1", "a1")]}, log=lines.append, clock=fake_clock())
    recs = [json.loads(line) for line in lines]
    assert recs == run.records
    # every entry has its exit, properly nested (a stack of open paths)
    stack = []
    for r in recs:
        if r["event"] == "enter":
            assert r["path"].rsplit("/", 1)[0] == (stack[-1] if stack else r["path"])
            stack.append(r["path"])
        else:
            assert stack.pop() == r["path"] and r["duration_s"] > 0
    assert stack == []
    paths = [r["path"] for r in recs if r["event"] == "enter"]
    assert paths[:5] == ["main", "main/next_goal", "main/navigation", "main/navigation/plan",
                         "main/navigation/plan"]  # fmt: skip
    assert "main/manipulation/waypoint_generator" in paths
    assert recs[0] == {"event": "enter", "path": "main", "state": "main", "attempt": 1,
                       "t_s": 1.0}  # fmt: skip
    ts = [r["t_s"] for r in recs]
    assert ts == sorted(ts)
    # the same run to a file: one JSON line per record
    main2, _ = mission()
    out = tmp_path / "log" / "mission.jsonl"
    run2 = main2.run({"goals": [("g1", "a1")]}, log=out, clock=fake_clock())
    assert [json.loads(x) for x in out.read_text().splitlines()] == run2.records == recs


def test_error_leaves_no_half_written_file(tmp_path):
    def boom(ud):
        raise RuntimeError("sensor lost")

    inner = StateMachine(("ok",), {"scan": Step(cb(("ok",), boom), {"ok": "ok"})})
    main = StateMachine(("done",), {"manipulation": Step(inner, {"ok": "done"})})
    out = tmp_path / "m.jsonl"
    out.write_text("old\n")
    lines: list[str] = []
    with pytest.raises(RuntimeError, match="sensor lost"):
        main.run({}, log=lines.append)
    errors = [json.loads(x) for x in lines if '"error"' in x]
    assert [e["path"] for e in errors] == ["main/manipulation/scan", "main/manipulation", "main"]
    assert all(e["outcome"] is None and "sensor lost" in e["error"] for e in errors)
    with pytest.raises(RuntimeError):
        main.run({}, log=out)
    assert out.read_text() == "old\n" and sorted(p.name for p in tmp_path.iterdir()) == ["m.jsonl"]


def test_execute_as_a_plain_state_and_loop_guard():
    main, _ = mission()
    assert main.execute({"goals": []}) == "succeeded"
    loop = StateMachine(
        ("never",),
        {"a": Step(cb(("again", "stop"), lambda ud: "again"), {"again": "a", "stop": "never"})},
        max_transitions=5,
    )
    with pytest.raises(InfeasibleError, match="more than 5"):
        loop.run()


def test_remapped_userdata_view():
    base = {"pose_goal": 1, "goal": "hidden", "other": 2}
    view = RemappedUserdata(base, {"goal": "pose_goal"})
    assert view["goal"] == 1 and view["other"] == 2
    assert sorted(view) == ["goal", "other"] and len(view) == 2
    view["goal"] = 3
    view["new"] = 4
    assert base == {"pose_goal": 3, "goal": "hidden", "other": 2, "new": 4}
    del view["goal"]
    assert "pose_goal" not in base


def ok(ud):
    return "ok"


@pytest.mark.parametrize(
    "build, match",
    [
        (lambda: StateMachine(("done",), {"a": Step(cb(("ok",), ok), {"ok": "b"})}),
         "unknown 'b'"),
        (lambda: StateMachine(("done",), {"a": Step(cb(("ok", "bad"), ok), {"ok": "done"})}),
         "'bad' has no transition"),
        (lambda: StateMachine(("done",), {"a": Step(cb(("ok",), ok), {"ok": "done", "x": "done"})}),
         "no outcome 'x'"),
        (lambda: StateMachine(("done",), {"a": Step(cb(("ok",), ok), {"ok": "done"}),
                                          "b": Step(cb(("ok",), ok), {"ok": "done"})}),
         "state 'b' is unreachable"),
        (lambda: StateMachine(("done", "failed"), {"a": Step(cb(("ok",), ok), {"ok": "done"})}),
         "outcome 'failed' is unreachable"),
        (lambda: StateMachine(("done",), {"a": Step(cb(("ok",), ok), {"ok": "done"})},
                              initial="z"),
         "initial state 'z'"),
        (lambda: StateMachine(("done",), {"a": Step(cb(("ok",), ok), {"ok": "done"}, retries=1)}),
         "retry outcome 'aborted'"),
        (lambda: StateMachine(("done",), {"a/b": Step(cb(("ok",), ok), {"ok": "done"})}),
         "without '/'"),
        (lambda: StateMachine(("a",), {"a": Step(cb(("ok",), ok), {"ok": "a"})}),
         "name of an outcome"),
        (lambda: StateMachine(("done",), {}), "at least one state"),
        (lambda: StateMachine((), {"a": Step(cb(("ok",), ok), {"ok": "done"})}), "non-empty"),
        (lambda: Step(cb(("ok",), ok), {"ok": "done"}, retries=-1), "non-negative"),
        (lambda: Step(object(), {"ok": "done"}), "outcomes and execute"),
        (lambda: cb(("ok", "ok"), ok), "unique"),
    ],
)  # fmt: skip
def test_invalid_machines_rejected(build, match):
    with pytest.raises(InputError, match=match):
        build()


def test_undeclared_outcome_at_run_time():
    sm = StateMachine(("done",), {"a": Step(cb(("ok",), lambda ud: "nope"), {"ok": "done"})})
    with pytest.raises(InputError, match="returned 'nope'"):
        sm.run()

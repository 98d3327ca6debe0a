"""``airis bigraph`` (paper 13): JSON keys of explore / plan / verify on the shipped models,
bad input (exit 2, file:line:column) and a model error (exit 1, one line)."""

from __future__ import annotations

import json
import re

import pytest
from typer.testing import CliRunner

from airis.cli.bigraph import app

runner = CliRunner()


def run(*args):
    return runner.invoke(app, list(args))


def test_explore_json():
    r = run("explore", "intro", "--json")
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert set(d) >= {"states", "transitions", "runtime_s", "peak_memory_mb"}
    assert (d["states"], d["transitions"]) == (3, 4)
    assert d["peak_memory_mb"] > 0


def test_explore_table():
    r = run("explore", "example2")
    assert r.exit_code == 0, r.output
    assert "transitions" in r.stdout


def test_plan_json():
    r = run("plan", "intro", "--goal", "s2", "--strategy", "up-to-l", "--l", "2", "--json")
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert set(d) >= {"walks", "count", "lengths", "strategy", "peak_memory_mb"}
    assert [(w["length"], w["mission_time"]) for w in d["walks"]] == [(1, 1), (2, 2), (2, 2)]
    assert d["walks"][0]["labels"] == ["f3"]


def test_plan_pattern_goal_and_table(tmp_path):
    png = tmp_path / "g.png"
    r = run("plan", "example2", "--goal", "AT3.(B | B)", "--strategy", "best-n", "--n", "2",
            "--gantt", str(png))  # fmt: skip
    assert r.exit_code == 0, r.output
    assert "f8" in r.stdout and png.stat().st_size > 5_000


def test_plan_no_walk_is_exit_1():
    r = run("plan", "example2", "--goal", "AT3.(B | B)", "--max-time", "1")
    assert r.exit_code == 1
    assert r.stderr.count("\n") == 1 and "no walk" in r.stderr


def test_verify_json_and_pictures(tmp_path):
    r = run("verify", "example2", "--walk", "r1,r1,r2,r2", "--json",
            "--gantt", str(tmp_path / "g.png"), "--states", str(tmp_path / "s.png"))  # fmt: skip
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["ok"] is True and d["mission_time"] == 2
    assert [s["sat"] for s in d["states_at_time"]] == [
        [[1, 0], [2, 0]],
        [[1, 1], [2, 1]],
        [[1, 2], [2, 2]],
    ]
    assert (tmp_path / "g.png").is_file() and (tmp_path / "s.png").is_file()


def test_verify_model_error_is_one_line_exit_1():
    r = run("verify", "example1", "--walk", "f1,f2")
    assert r.exit_code == 1
    assert r.stderr.count("\n") == 1
    assert "mov2" in r.stderr and "c1 = false" in r.stderr and "state at time 0" in r.stderr


def test_verify_forbidden_pattern_is_exit_1():
    r = run("verify", "example2", "--walk", "r1,r1,r2,r2", "--forbid", "AT2.(B | B)")
    assert r.exit_code == 1
    assert "forbidden" in r.stderr and "time 1" in r.stderr


def test_bad_model_is_exit_2_with_location(tmp_path):
    bad = tmp_path / "bad.big"
    bad.write_text("ctrl A = 0;\nbig s0 = A.(;\n")
    r = run("explore", str(bad))
    assert r.exit_code == 2
    assert re.search(re.escape(str(bad)) + r":2:\d+: ", r.stderr), r.stderr


def test_bad_inputs_are_exit_2():
    assert run("explore", "nosuchmodel").exit_code == 2
    r = run("plan", "intro", "--goal", "s2", "--strategy", "fastest")
    assert r.exit_code == 2 and "first-n" in r.stderr
    r = run("verify", "intro", "--walk", "f1,f3")
    assert r.exit_code == 2 and "s1" in r.stderr
    r = run("plan", "intro", "--goal", "Nope.(")
    assert r.exit_code == 2


@pytest.mark.slow
def test_plan_warehouse_with_max_time():
    goal = "MA{x}.(B | A | A | id) || DT1.OT1 || DT2.(OT2 | OT2)"
    r = run("plan", "warehouse", "--goal", goal, "--strategy", "best-n", "--max-time", "20",
            "--json")  # fmt: skip
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["lengths"] == [18] and d["min_mission_time"] <= 20 and d["count"] == 500


def test_every_command_runs_with_no_arguments():
    from airis.cli.main import app as main_app

    main_runner = CliRunner()
    for cmd in ("explore", "plan", "verify"):
        r = main_runner.invoke(main_app, ["bigraph", cmd])
        assert r.exit_code == 0, (cmd, r.output)
    r = main_runner.invoke(main_app, ["bigraph", "plan", "example2"])
    assert r.exit_code == 2 and "--goal is required" in r.stderr


def test_explore_no_memory_and_out(tmp_path):
    r = run("explore", "intro", "--json", "--no-memory", "--out", str(tmp_path / "run"))
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["peak_memory_mb"] is None  # the run time is never measured under tracemalloc
    saved = json.loads((tmp_path / "run" / "result.json").read_text())
    assert saved["states"] == d["states"] and (tmp_path / "run" / "tts.dot").is_file()


def test_output_paths_are_checked_before_the_work(tmp_path):
    (tmp_path / "adir").mkdir()
    r = run("verify", "example2", "--walk", "r1,r1,r2,r2", "--states", str(tmp_path / "adir"))
    assert r.exit_code == 2 and "--states" in r.stderr
    r = run("plan", "intro", "--gantt", str(tmp_path / "adir"))
    assert r.exit_code == 2 and "--gantt" in r.stderr
    r = run("explore", "intro", "--max-states", "0")
    assert r.exit_code == 2 and "--max-states" in r.stderr
    r = run("verify", "intro", "--walk", "")
    assert r.exit_code == 2 and "--walk" in r.stderr

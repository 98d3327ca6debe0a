"""``airis reproduce`` on a coarse grid: report and results are written, paper values shown."""

import json

import pytest
from typer.testing import CliRunner

from airis.cli.main import app
from airis.placement.paper import PAPER_TABLE2

runner = CliRunner()


def test_reproduce_one_run_coarse(tmp_path):
    out = tmp_path / "repro"
    r = runner.invoke(
        app,
        [
            "reproduce",
            "--runs",
            "B2",
            "--step",
            "0.09",
            "--executor",
            "inprocess",
            "--systems",
            "placement",
            "--out",
            str(out),
        ],
    )
    assert r.exit_code == 0, r.output
    html = (out / "report.html").read_text()
    res = json.loads((out / "results.json").read_text())
    b2 = res["placement"]["B2"]
    assert b2["paper"]["imp_A_B"] == PAPER_TABLE2["B2"][5]
    assert b2["ours"]["valid"] > 0 and b2["cmaes"]["candidates"] <= max(
        40, b2["ours"]["candidates"]
    )
    assert "Table 2" in html and "data:image/png;base64" in html
    assert f"{PAPER_TABLE2['B2'][1]:.4g}" in html


def test_reproduce_rejects_unknown_run(tmp_path):
    r = runner.invoke(app, ["reproduce", "--runs", "Q7", "--out", str(tmp_path / "x")])
    assert r.exit_code == 2 and "Q7" in r.stderr
    assert not (tmp_path / "x").exists()


@pytest.mark.slow
def test_reproduce_mobile_manipulation(tmp_path):
    out = tmp_path / "repro"
    r = runner.invoke(app, ["reproduce", "--systems", "mobile_manipulation", "--out", str(out)])
    assert r.exit_code == 0, r.output
    mm = json.loads((out / "results.json").read_text())["mobile_manipulation"]
    assert mm["lissajous"]["feasible"] and mm["ellipse"]["feasible"]
    assert not mm["lissajous_arm"]["feasible"]
    assert "Fig. 9" in (out / "report.html").read_text()


def test_reproduce_planning_few_trials(tmp_path):
    from airis.planning.paper import PAPER_TABLES

    out = tmp_path / "repro"
    r = runner.invoke(app, ["reproduce", "--systems", "planning", "--rrt-trials", "2",
                            "--out", str(out)])  # fmt: skip
    assert r.exit_code == 0, r.output
    html = (out / "report.html").read_text()
    res = json.loads((out / "results.json").read_text())
    assert set(res["planning"]) == {"map1", "map2", "map3", "map4"}
    for name, table in PAPER_TABLES.items():
        got = res["planning"][name]["methods"]
        assert got["midpoint_eps10"]["mean_length"] <= got["rrt"]["mean_length"]
        assert str(table["rrt"]["length_px"]) in html
    assert "OMPL" in html and (out / "figures" / "rrt_map4.png").is_file()

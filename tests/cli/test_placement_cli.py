"""CLI smoke and error-path tests for ``airis placement`` (run in-process via Typer)."""

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from airis.cli.main import app
from airis.core.trajectory import write_tum
from airis.placement.paths import Arc, CartesianPath
from airis.placement.scenarios import run_trajectory

runner = CliRunner()

SMALL = ["--region", "-0.1,0.35,-0.35,0.1,0.0,0.15", "--step", "0.09", "--executor", "inprocess"]


def test_json_keys_on_shipped_run():
    r = runner.invoke(app, ["placement", "--trajectory", "B2", *SMALL, "--json"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    for k in ("candidates", "valid", "best", "worst", "average_f_f", "imp_W_B", "imp_A_B"):
        assert k in d
    assert set(d["best"]) >= {"base", "f_f", "q_start", "wear"}
    assert set(d["worst"]) >= {"base", "f_f"}
    assert len(d["best"]["wear"]) == 6 and len(d["best"]["q_start"]) == 6
    assert d["valid"] >= 2 and d["best"]["f_f"] <= d["average_f_f"] <= d["worst"]["f_f"]


def test_table_output_and_plot(tmp_path):
    png = tmp_path / "h.png"
    r = runner.invoke(app, ["placement", "--trajectory", "B2", *SMALL, "--plot", str(png)])
    assert r.exit_code == 0, r.output
    assert "imp_A^B" in r.stdout and png.stat().st_size > 1000


def test_plot_folder_gets_heatmap_png(tmp_path):
    r = runner.invoke(
        app, ["placement", "--trajectory", "B2", *SMALL, "--plot", str(tmp_path / "f")]
    )
    assert r.exit_code == 0, r.output
    assert (tmp_path / "f" / "heatmap.png").stat().st_size > 1000


def test_user_tum_file_and_out_folder(tmp_path):
    traj = run_trajectory("E2")
    f = tmp_path / "mine.tum"
    write_tum(traj, f)
    out = tmp_path / "run"
    r = runner.invoke(
        app, ["placement", "--trajectory", str(f), *SMALL, "--out", str(out), "--json"]
    )
    assert r.exit_code == 0, r.output
    assert json.loads((out / "result.json").read_text())["trajectory"] == "mine"
    assert json.loads((out / "config.json").read_text())["step"] == 0.09


@pytest.mark.parametrize(
    "body, what",
    [
        ("0 0 0 0 0 0 0 1\n1 0 0 0 0 0 1\n", "columns"),
        ("0 0 0 0 0 0 0 1\n1 0 0 x 0 0 0 1\n", ":2"),
        ("0 0 0 0 0 0 0 1\n0 0 0 0 0 0 0 1\n", ":2"),
        ("0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 2\n", ":2"),
    ],
)
def test_malformed_tum_is_one_line_exit_2(tmp_path, body, what):
    f = tmp_path / "bad.tum"
    f.write_text(body)
    out = tmp_path / "out"
    r = runner.invoke(app, ["placement", "--trajectory", str(f), "--out", str(out)])
    assert r.exit_code == 2
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "bad.tum" in lines[0] and what in lines[0]
    assert "Traceback" not in r.output
    assert not out.exists()


def test_unreachable_trajectory_reports_reason_exit_1(tmp_path):
    # a horizontal circle of radius 1 m: no UR3 base can follow it
    path = CartesianPath([1.0, 0.0, 0.15], [1, 0, 0, 0], [Arc([0.0, 0.0, 0.15], 2 * np.pi)])
    far = path.sample(0.2)
    f = tmp_path / "far.tum"
    write_tum(far, f)
    r = runner.invoke(app, ["placement", "--trajectory", str(f), "--executor", "inprocess"])
    assert r.exit_code == 1
    assert "no valid base location" in r.stderr and "reach" in r.stderr
    assert len([ln for ln in r.stderr.splitlines() if ln.strip()]) == 1


def test_bad_options():
    r = runner.invoke(app, ["placement", "--region", "1,2,3"])
    assert r.exit_code == 2 and "--region" in r.stderr
    r = runner.invoke(app, ["placement", "--trajectory", "Z9"])
    assert r.exit_code == 2 and "A1" in r.stderr


def test_cmaes_search_runs():
    r = runner.invoke(
        app,
        [
            "placement",
            "--trajectory",
            "B2",
            "--search",
            "cmaes",
            "--budget",
            "60",
            "--executor",
            "inprocess",
            "--json",
        ],
    )
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["method"] == "cmaes" and d["candidates"] <= 60
    assert np.isfinite(d["best"]["f_f"])


def test_user_path_yaml_with_speed(tmp_path):
    f = tmp_path / "loop.yaml"
    f.write_text(
        "name: loop\nstart: {position: [0.1, 0.0, 0.15], orientation: [1, 0, 0, 0]}\n"
        "segments:\n  - arc: {center: [0.0, 0.0, 0.15], angle_deg: 360}\n"
    )
    r = runner.invoke(
        app, ["placement", "--trajectory", str(f), "--speed", "0.15", *SMALL, "--json"]
    )
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["trajectory"] == "loop" and d["valid"] > 0


@pytest.mark.slow
def test_ray_executor_matches_inprocess():
    base = [
        "placement",
        "--trajectory",
        "B2",
        "--region",
        "-0.1,0.35,-0.35,0.1,0.0,0.15",
        "--step",
        "0.09",
        "--json",
    ]
    a = json.loads(runner.invoke(app, [*base, "--executor", "inprocess"]).stdout)
    r = runner.invoke(app, [*base, "--executor", "ray"])
    assert r.exit_code == 0, r.output
    b = json.loads(r.stdout)
    assert a["best"] == b["best"] and a["valid"] == b["valid"]

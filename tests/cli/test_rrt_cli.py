"""``airis rrt``: JSON keys per method, paths valid by an independent check, user maps,
the OMPL baseline, plots, and bad input (exit 2) / exhausted budget (exit 1)."""

import json

import numpy as np
import pytest
from shapely.geometry import LineString, Polygon
from typer.testing import CliRunner

from airis.cli.main import app
from airis.planning.polygon_map import resolve_map

runner = CliRunner()


def independent_free(path, m) -> bool:
    polys = [Polygon(o) for o in m.obstacles]
    line = LineString(path)
    return not any(line.intersects(p) for p in polys)


def test_one_trial_json_has_every_method_and_valid_paths():
    r = runner.invoke(app, ["rrt", "--map", "map2", "--trials", "1", "--seed", "3", "--json"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    m = resolve_map("map2")
    for key in ("rrt", "post_triangular", "midpoint_eps50", "midpoint_eps30", "midpoint_eps10"):
        s = d[key]
        assert set(s) >= {"mean_length", "mean_time_ms", "mean_postprocess_ms", "success_rate",
                          "optimal_length", "path"}  # fmt: skip
        path = np.array(s["path"])
        np.testing.assert_allclose(path[0], m.start)
        np.testing.assert_allclose(path[-1], m.goal)
        assert independent_free(path, m)
        assert s["mean_length"] >= d["optimal_length"] - 1e-9
    lengths = [d[k]["mean_length"] for k in ("rrt", "midpoint_eps50", "midpoint_eps30",
                                             "midpoint_eps10")]  # fmt: skip
    assert lengths == sorted(lengths, reverse=True)


def test_user_map_with_plot(tmp_path):
    f = tmp_path / "m.yaml"
    f.write_text(
        "bounds: [0, 0, 100, 100]\n"
        "start: [5, 5]\n"
        "goal: [95, 95]\n"
        "obstacles:\n"
        "  - [[20, 0], [30, 0], [30, 80], [20, 80]]\n"
        "  - {circle: [65, 60], radius: 15}\n"
    )
    png = tmp_path / "p.png"
    r = runner.invoke(app, ["rrt", "--map", str(f), "--trials", "5", "--step", "5",
                            "--plot", str(png), "--json"])  # fmt: skip
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["trials"] == 5 and d["rrt"]["success_rate"] == 1.0 and "path" not in d["rrt"]
    assert png.stat().st_size > 10_000


def test_ompl_baseline_rows():
    pytest.importorskip("ompl")
    r = runner.invoke(app, ["rrt", "--map", "map3", "--trials", "1", "--baseline", "ompl",
                            "--ompl-time", "0.05", "--json"])  # fmt: skip
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    m = resolve_map("map3")
    for p in ("rrt", "rrtconnect", "rrtstar"):
        raw, simp = d[f"ompl_{p}"], d[f"ompl_{p}_simplified"]
        assert raw["success_rate"] == 1.0 and independent_free(np.array(simp["path"]), m)
        assert simp["mean_length"] <= raw["mean_length"] + 1e-9


@pytest.mark.parametrize(
    "text, what",
    [
        ("bounds: [0, 0, 10\n", "m.yaml"),  # malformed YAML
        ("bounds: [0, 0, 10, 10]\nstart: [5, 5]\ngoal: [9, 9]\n"
         "obstacles: [[[4, 4], [6, 4], [6, 6], [4, 6]]]\n", "start"),  # start in obstacle
        ("bounds: [0, 0, 10, 10]\nstart: [5, 5]\ngoal: [19, 9]\nobstacles: []\n", "goal"),
    ],
)  # fmt: skip
def test_bad_map_is_one_line_exit_2(tmp_path, text, what):
    f = tmp_path / "m.yaml"
    f.write_text(text)
    r = runner.invoke(app, ["rrt", "--map", str(f), "--trials", "1"])
    assert r.exit_code == 2, r.output
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and what in lines[0]


def test_unknown_map_and_bad_epsilon():
    r = runner.invoke(app, ["rrt", "--map", "map9"])
    assert r.exit_code == 2 and "map9" in r.stderr
    r = runner.invoke(app, ["rrt", "--epsilon", "a,b", "--trials", "1"])
    assert r.exit_code == 2 and "epsilon" in r.stderr


def test_exhausted_budget_is_exit_1_with_the_budget():
    r = runner.invoke(app, ["rrt", "--map", "map1", "--trials", "1", "--max-samples", "20"])
    assert r.exit_code == 1
    assert "20 samples" in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_plot_folder_out_folder_and_workers_give_the_same_json(tmp_path):
    base = ["rrt", "--map", "map3", "--trials", "4", "--seed", "2", "--json"]
    figs, run = tmp_path / "figs", tmp_path / "run"
    r = runner.invoke(app, [*base, "--plot", str(figs), "--out", str(run)])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["plot"] == str(figs / "paths.png")
    assert (figs / "paths.png").stat().st_size > 10_000
    assert json.loads((run / "result.json").read_text()) == d
    assert json.loads((run / "config.json").read_text())["trials"] == 4
    assert (run / "paths.png").is_file()
    r = runner.invoke(app, [*base, "--executor", "local", "--workers", "2"])
    assert r.exit_code == 0, r.output
    timing = {"mean_time_ms", "mean_postprocess_ms", "median_postprocess_ms"}

    def strip(doc):
        return {k: ({f: x for f, x in v.items() if f not in timing} if isinstance(v, dict) else v)
                for k, v in doc.items() if k != "plot"}  # fmt: skip

    assert strip(json.loads(r.stdout)) == strip(d)


def test_bowtie_obstacle_is_reported_as_self_intersecting(tmp_path):
    f = tmp_path / "m.yaml"
    f.write_text("bounds: [0, 0, 100, 100]\nstart: [5, 5]\ngoal: [95, 95]\n"
                 "obstacles:\n  - [[40, 40], [60, 60], [60, 40], [40, 60]]\n")  # fmt: skip
    r = runner.invoke(app, ["rrt", "--map", str(f), "--trials", "1"])
    assert r.exit_code == 2
    assert r.stderr.strip() == (
        f"error: {f}:5: obstacles[0]: polygon is not simple: it self-intersects at (50, 50)"
    )

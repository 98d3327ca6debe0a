"""The experiment of paper 06 (Tables 2-5) through ``pipeline.run``, its result and figure."""

from __future__ import annotations

import json

import numpy as np
import pytest

from airis.core.executor import LocalExecutor
from airis.errors import InfeasibleError, InputError
from airis.planning.options import Options
from airis.planning.paper import PAPER_TABLES
from airis.planning.pipeline import run
from airis.planning.plot import plot_paths
from airis.planning.polygon_map import resolve_map
from airis.planning.trials import METHODS
from tests.planning.maps import random_map

TIMINGS = ("mean_time_ms", "mean_postprocess_ms", "median_postprocess_ms")


def test_run_keys_stats_and_reproducible():
    a = run(Options(map="map2", trials=3, seed=5))
    b = run(Options(map=resolve_map("map2"), trials=3, seed=5))
    keys = ["rrt", "post_triangular", "midpoint_eps50", "midpoint_eps30", "midpoint_eps10"]
    assert list(a.methods) == keys
    assert set(keys) <= set(METHODS)
    for k in keys:
        assert a.methods[k].mean_length == b.methods[k].mean_length
        assert a.methods[k].success_rate == 1.0
        assert a.methods[k].path is None
    L = [a.methods[k].mean_length for k in keys]
    assert L[0] >= L[1] and L[0] >= L[2] >= L[3] >= L[4] >= a.optimal_length - 1e-9
    assert a.methods["rrt"].length_fraction_of_rrt == pytest.approx(1.0)
    assert a.methods["midpoint_eps10"].mean_postprocess_ms > 0
    json.dumps(a.to_json())


def test_single_trial_carries_paths():
    r = run(Options(map="map3", trials=1))
    p = np.array(r.methods["midpoint_eps10"].path)
    assert p.shape[1] == 2


def test_budget_failure_and_bad_arguments():
    m = random_map(1)
    with pytest.raises(InfeasibleError) as ei:
        run(Options(map=m, trials=2, step=1.0, max_samples=1))
    assert ei.value.reason == "budget"
    assert "1 samples" in str(ei.value)
    with pytest.raises(InputError, match="baseline"):
        Options(map=m, trials=1, baseline="foo")
    with pytest.raises(InputError, match="trials"):
        Options(map=m, trials=0)


def test_executor_gives_the_serial_result():
    """Trials through worker processes: the same statistics as the in-process run."""
    opts = Options(map="map1", trials=6, seed=3)
    serial = run(opts)
    with LocalExecutor(2) as ex:
        parallel = run(opts, executor=ex)

    def strip(res):
        rows = {k: s for k, s in res.to_json().items() if isinstance(s, dict) and "path" not in s}
        return {k: {f: v for f, v in s.items() if f not in TIMINGS} for k, s in rows.items()}

    assert strip(parallel) == strip(serial)
    assert parallel.rrt_samples_mean == serial.rrt_samples_mean
    np.testing.assert_array_equal(parallel.figure.tree.nodes, serial.figure.tree.nodes)


def test_progress_reports_every_trial():
    seen = []
    run(Options(map="map3", trials=4), progress=lambda s, d, t: seen.append((s, d, t)))
    assert ("trials", 4, 4) in seen and seen[0][0] == "map"


def test_result_json_and_run_folder(tmp_path):
    res = run(Options(map="map2", trials=2, seed=1))
    doc = res.to_json()
    assert doc["map"] == "map2" and doc["trials"] == 2 and doc["epsilons"] == [50.0, 30.0, 10.0]
    assert doc["options"] == {"step": 30.0, "max_samples": 20000, "goal_bias": 0.0,
                              "triangular_rewiring": False}  # fmt: skip
    assert doc["rrt"]["optimal_length"] == doc["optimal_length"] and "path" not in doc["rrt"]
    assert "plot" not in doc
    written = res.write(tmp_path / "run")
    assert {p.name for p in written} == {"config.json", "result.json", "paths.png"}
    config = json.loads((tmp_path / "run" / "config.json").read_text())
    assert config["map"] == "map2" and config["trials"] == 2
    assert json.loads((tmp_path / "run" / "result.json").read_text()) == json.loads(json.dumps(doc))
    plotted = res.with_plot(tmp_path / "fig.png")
    png = plotted.plot_path
    assert png.read_bytes()[:4] == b"\x89PNG" and plotted.to_json()["plot"] == str(png)
    assert "plot" not in res.to_json()


def test_paper_tables_complete():
    assert set(PAPER_TABLES) == {"map1", "map2", "map3", "map4"}
    assert PAPER_TABLES["map1"]["rrt"]["length_px"] == 1944
    assert PAPER_TABLES["map1"]["midpoint_eps10"]["length_pct"] == 62


def test_plot_writes_png(tmp_path):
    m = resolve_map("map2")
    from airis.planning.collision import MapCollision
    from airis.planning.rrt import RRTOptions, rrt_map
    from airis.planning.visibility import shortest_path

    r = rrt_map(m, RRTOptions(), np.random.default_rng(0), MapCollision(m))
    out = plot_paths(
        m,
        {"rrt": r.path},
        tmp_path / "f.png",
        tree=r.tree,
        optimum=shortest_path(m).path,
        title="map2",
    )
    assert out.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.slow
@pytest.mark.parametrize("name", ["map1", "map2", "map3", "map4"])
def test_must_show_figures(name):
    r = run(Options(map=name, trials=30, seed=0))
    e10 = r.methods["midpoint_eps10"]
    assert e10.fraction_of_optimum <= 1.10
    assert r.methods["rrt"].success_rate >= 0.9

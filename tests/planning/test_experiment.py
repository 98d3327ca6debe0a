"""The experiment of paper 06 (Tables 2-5) and the figure."""

from __future__ import annotations

import json

import numpy as np
import pytest

from airis.core.polygon_map import resolve_map
from airis.errors import InfeasibleError, InputError
from airis.planning.experiment import METHODS, run_trials
from airis.planning.paper import PAPER_TABLES
from airis.planning.plot import plot_paths
from airis.planning.rrt import RRTOptions
from tests.planning.maps import random_map


def test_run_trials_keys_stats_and_reproducible():
    m = resolve_map("map2")
    a = run_trials(m, trials=3, seed=5)
    b = run_trials(m, trials=3, seed=5)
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
    r = run_trials(resolve_map("map3"), trials=1)
    p = np.array(r.methods["midpoint_eps10"].path)
    assert p.shape[1] == 2


def test_budget_failure_and_bad_arguments():
    m = random_map(1)
    with pytest.raises(InfeasibleError) as ei:
        run_trials(m, trials=2, options=RRTOptions(step=1.0, max_samples=1))
    assert ei.value.reason == "budget"
    assert "1 samples" in str(ei.value)
    with pytest.raises(InputError, match="baseline"):
        run_trials(m, trials=1, baseline="foo")
    with pytest.raises(InputError, match="trials"):
        run_trials(m, trials=0)


def test_paper_tables_complete():
    assert set(PAPER_TABLES) == {"map1", "map2", "map3", "map4"}
    assert PAPER_TABLES["map1"]["rrt"]["length_px"] == 1944
    assert PAPER_TABLES["map1"]["midpoint_eps10"]["length_pct"] == 62


def test_plot_writes_png(tmp_path):
    m = resolve_map("map2")
    from airis.core.polygon_map import MapCollision
    from airis.planning.rrt import rrt_map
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
    r = run_trials(resolve_map(name), trials=30, seed=0)
    e10 = r.methods["midpoint_eps10"]
    assert e10.fraction_of_optimum <= 1.10
    assert r.methods["rrt"].success_rate >= 0.9

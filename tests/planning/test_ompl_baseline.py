"""The OMPL peer baseline of paper 06: exact collision geometry, reproducibility, simplification.

Paths are checked against an independent reference (shapely's LineString vs Polygon), not the
:class:`MapCollision` that OMPL itself was given.
"""

import numpy as np
import pytest

pytest.importorskip("ompl")

import shapely

from airis.errors import InputError
from airis.planning.collision import MapCollision
from airis.planning.ompl_baseline import OmplResult, ompl_plan, ompl_plan_profiled
from airis.planning.polygon_map import PolygonMap, circle_polygon
from airis.planning.postprocess import (
    midpoint_interpolation,
    path_length,
    post_triangular,
)


@pytest.fixture(scope="module")
def small_map() -> PolygonMap:
    """A wall with a gap at the top and a disc, start and goal on either side of the wall."""
    wall = np.array([[200.0, 0.0], [260.0, 0.0], [260.0, 420.0], [200.0, 420.0]])
    return PolygonMap(
        bounds=(0.0, 0.0, 600.0, 600.0),
        obstacles=(wall, circle_polygon((420.0, 250.0), 70.0), [[60, 450], [140, 450], [100, 520]]),
        start=np.array([40.0, 40.0]),
        goal=np.array([560.0, 60.0]),
        name="small",
    )


def shapely_free(m: PolygonMap, path: np.ndarray) -> bool:
    """Independent check: the polyline stays in the bounds and misses every closed obstacle."""
    line = shapely.LineString(path)
    box = shapely.box(*m.bounds)
    return box.covers(line) and not any(line.intersects(shapely.Polygon(o)) for o in m.obstacles)


def length(path: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())


@pytest.mark.parametrize("planner", ["rrt", "rrtconnect", "rrtstar"])
def test_paths_are_collision_free_and_connect_start_to_goal(small_map, planner):
    r = ompl_plan(small_map, planner, seed=3, time_limit=0.2)
    assert isinstance(r, OmplResult)
    assert r.success
    assert r.path.shape[1] == 2 and len(r.path) >= 3  # the straight line is blocked
    np.testing.assert_array_equal(r.path[0], small_map.start)
    np.testing.assert_array_equal(r.path[-1], small_map.goal)
    assert shapely_free(small_map, r.path)
    assert r.time_ms > 0 and r.simplify_ms == 0.0


def test_first_solution_edges_respect_the_range(small_map):
    r = ompl_plan(small_map, "rrt", seed=5, step=25.0)
    steps = np.linalg.norm(np.diff(r.path, axis=0), axis=1)
    assert steps.max() <= 25.0 + 1e-9


@pytest.mark.parametrize("planner", ["rrt", "rrtconnect"])
def test_seeded_runs_are_reproducible(small_map, planner):
    a = ompl_plan(small_map, planner, seed=11)
    b = ompl_plan(small_map, planner, seed=11)
    c = ompl_plan(small_map, planner, seed=12)
    np.testing.assert_array_equal(a.path, b.path)
    assert a.path.shape != c.path.shape or not np.array_equal(a.path, c.path)


@pytest.mark.parametrize("simplify", ["reduce_shortcut", "simplify_max"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_simplified_is_free_and_never_longer_than_raw(small_map, simplify, seed):
    raw = ompl_plan(small_map, "rrt", seed=seed)
    simp = ompl_plan(small_map, "rrt", seed=seed, simplify=simplify)
    assert simp.success and simp.simplify_ms > 0
    assert shapely_free(small_map, simp.path)
    np.testing.assert_array_equal(simp.path[[0, -1]], raw.path[[0, -1]])
    assert length(simp.path) <= length(raw.path) + 1e-9
    assert len(simp.path) < len(raw.path)


@pytest.mark.parametrize("planner", ["rrt", "rrtconnect"])
def test_our_postprocessing_of_an_ompl_path_is_free_and_not_longer(small_map, planner):
    col = MapCollision(small_map)
    raw = ompl_plan(small_map, planner, seed=7).path
    pruned = post_triangular(raw, col.segment_free)
    smooth = midpoint_interpolation(pruned, col.segment_free, 10.0)
    for p in (pruned, smooth):
        assert shapely_free(small_map, p)
        np.testing.assert_array_equal(p[[0, -1]], raw[[0, -1]])
    assert path_length(pruned) <= path_length(raw) + 1e-9
    assert path_length(smooth) <= path_length(raw) + 1e-9


def test_blocked_map_reports_failure_not_an_approximate_path():
    wall = np.array([[290.0, 0.0], [310.0, 0.0], [310.0, 600.0], [290.0, 600.0]])
    m = PolygonMap(
        (0.0, 0.0, 600.0, 600.0), (wall,), np.array([50.0, 300.0]), np.array([550.0, 300.0])
    )
    r = ompl_plan(m, "rrt", time_limit=0.05)
    assert not r.success
    assert r.path.shape == (0, 2)
    assert r.time_ms >= 40.0


def test_profile_counts_the_python_callbacks(small_map):
    r, prof = ompl_plan_profiled(small_map, "rrt", seed=3, simplify="reduce_shortcut")
    assert r.success
    assert prof.motion_checks > len(r.path)
    assert 0 < prof.callback_ms <= prof.total_ms
    assert 0 < prof.callback_fraction <= 1


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"planner": "prm"}, "rrt, rrtconnect, rrtstar"),
        ({"planner": "rrt", "simplify": "bspline"}, "none, reduce_shortcut, simplify_max"),
        ({"planner": "rrt", "step": 0.0}, "step"),
        ({"planner": "rrt", "time_limit": -1.0}, "time_limit"),
    ],
)
def test_bad_options_raise_input_error(small_map, kwargs, match):
    planner = kwargs.pop("planner")
    with pytest.raises(InputError, match=match):
        ompl_plan(small_map, planner, **kwargs)

"""Exact visibility-graph optimum (reference for paper 06)."""

from __future__ import annotations

import numpy as np
import pytest

from airis.errors import InfeasibleError
from airis.planning.collision import MapCollision
from airis.planning.polygon_map import PolygonMap, resolve_map
from airis.planning.visibility import shortest_path


def test_square_detour_known_answer():
    sq = np.array([[4, -2], [6, -2], [6, 2], [4, 2.0]])
    m = PolygonMap((-10, -10, 20, 10), (sq,), np.array([0.0, 0.0]), np.array([10.0, 0.0]))
    opt = shortest_path(m)
    assert opt.length == pytest.approx(2 * np.hypot(4, 2) + 2)
    assert len(opt.path) == 4


def test_straight_line_when_free():
    m = PolygonMap((0, 0, 10, 10), (), np.array([1.0, 1.0]), np.array([9.0, 9.0]))
    assert shortest_path(m).length == pytest.approx(np.hypot(8, 8))


def test_wall_touching_the_border_cannot_be_slipped_along():
    wall = np.array([[4, 0], [6, 0], [6, 8], [4, 8.0]])
    m = PolygonMap((0, 0, 10, 10), (wall,), np.array([1.0, 1.0]), np.array([9.0, 1.0]))
    opt = shortest_path(m)
    assert opt.length == pytest.approx(2 * np.hypot(3, 7) + 2)


def test_unreachable_goal():
    wall = np.array([[4, 0], [6, 0], [6, 10], [4, 10.0]])
    m = PolygonMap((0, 0, 10, 10), (wall,), np.array([1.0, 1.0]), np.array([9.0, 1.0]))
    with pytest.raises(InfeasibleError) as ei:
        shortest_path(m)
    assert ei.value.reason == "unreachable"


@pytest.mark.parametrize("name", ["map2", "map4"])
def test_optimum_lies_in_the_closure(name):
    m = resolve_map(name)
    opt = shortest_path(m)
    import shapely

    union = shapely.union_all([shapely.Polygon(o) for o in m.obstacles])
    # segments may run along obstacle edges but never through an interior
    for a, b in zip(opt.path[:-1], opt.path[1:], strict=True):
        assert not union.relate_pattern(shapely.LineString([a, b]), "T********")
    assert MapCollision(m).points_free(opt.path[[0, -1]]).all()

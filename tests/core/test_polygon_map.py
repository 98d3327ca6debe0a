"""Polygon maps: loader errors, circles, and segment checks vs an independent shapely reference."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from airis.core.polygon_map import (
    MAP_NAMES,
    MapCollision,
    PolygonMap,
    circle_polygon,
    dump_map,
    load_map,
    resolve_map,
)
from airis.errors import InputError

GOOD = """\
name: tiny
bounds: [0, 0, 100, 100]
start: [10, 10]
goal: [90, 90]
obstacles:
  - [[40, 40], [60, 40], [60, 60], [40, 60]]
  - {circle: [20, 80], radius: 8}
"""


def write(tmp_path, text, name="m.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_load_good_map_and_circle_is_a_50_gon(tmp_path):
    m = load_map(write(tmp_path, GOOD))
    assert m.name == "tiny"
    assert m.bounds == (0.0, 0.0, 100.0, 100.0)
    assert len(m.obstacles) == 2
    assert m.obstacles[1].shape == (50, 2)
    np.testing.assert_allclose(np.linalg.norm(m.obstacles[1] - [20, 80], axis=1), 8.0)


def test_circle_polygon_ccw_and_on_circle():
    p = circle_polygon([1.0, 2.0], 3.0)
    assert p.shape == (50, 2)
    assert shapely.Polygon(p).exterior.is_ccw
    np.testing.assert_allclose(np.linalg.norm(p - [1, 2], axis=1), 3.0)


def test_orientation_normalized_and_closing_vertex_dropped(tmp_path):
    text = GOOD.replace(
        "[[40, 40], [60, 40], [60, 60], [40, 60]]",
        "[[40, 40], [40, 60], [60, 60], [60, 40], [40, 40]]",
    )
    m = load_map(write(tmp_path, text))
    o = m.obstacles[0]
    assert o.shape == (4, 2)
    assert shapely.Polygon(o).exterior.is_ccw


def test_json_is_read_too(tmp_path):
    text = (
        '{"bounds": [0, 0, 10, 10], "start": [1, 1], "goal": [9, 9],'
        ' "obstacles": [[[4, 4], [6, 4], [5, 6]]]}'
    )
    m = load_map(write(tmp_path, text, "m.json"))
    assert len(m.obstacles) == 1


@pytest.mark.parametrize(
    ("old", "new", "msg", "line"),
    [
        ("name: tiny", "nmae: tiny", "unknown key", 1),
        ("start: [10, 10]", "start: [10, 10, 3]", "start", 3),
        ("start: [10, 10]", "start: [50, 50]", "inside or on obstacles[0]", 3),
        ("goal: [90, 90]", "goal: [190, 90]", "outside the bounds", 4),
        ("start: [10, 10]", "start: [40, 50]", "inside or on", 3),  # on the boundary
        ("[[40, 40], [60, 40], [60, 60], [40, 60]]", "[[40, 40], [60, 40]]", "at least 3", 6),
        (
            "[[40, 40], [60, 40], [60, 60], [40, 60]]",
            "[[40, 40], [80, 60], [60, 40], [40, 70]]",
            "not simple",
            6,
        ),
        (
            "[[40, 40], [60, 40], [60, 60], [40, 60]]",
            "[[40, 40], [50, 40], [60, 40]]",
            "zero area",
            6,
        ),
        ("radius: 8", "radius: -1", "radius", 7),
        ("radius: 8", "radius: 8, color: red", "unknown field", 7),
        ("[[40, 40], [60, 40], [60, 60], [40, 60]]", "[[40, x], [60, 40], [60, 60]]", "numbers", 6),
    ],
)
def test_loader_errors_name_file_and_line(tmp_path, old, new, msg, line):
    p = write(tmp_path, GOOD.replace(old, new))
    with pytest.raises(InputError) as ei:
        load_map(p)
    assert msg in str(ei.value)
    assert ei.value.path == p
    assert ei.value.line == line
    assert "\n" not in str(ei.value)


def test_malformed_yaml_and_missing_keys(tmp_path):
    with pytest.raises(InputError, match="invalid YAML") as ei:
        load_map(write(tmp_path, "bounds: [0, 0\nstart: ]"))
    assert ei.value.line is not None
    with pytest.raises(InputError, match="missing key"):
        load_map(write(tmp_path, "bounds: [0, 0, 1, 1]\nstart: [0, 0]\n"))
    with pytest.raises(InputError, match="mapping"):
        load_map(write(tmp_path, "- 1\n- 2\n"))
    with pytest.raises(InputError, match="duplicate key"):
        load_map(write(tmp_path, GOOD + "start: [1, 1]\n"))
    with pytest.raises(InputError, match="not found"):
        load_map(tmp_path / "nope.yaml")


def test_dump_round_trip(tmp_path):
    m = load_map(write(tmp_path, GOOD))
    out = dump_map(m, tmp_path / "out" / "m2.yaml")
    m2 = load_map(out)
    assert m2.bounds == m.bounds
    for a, b in zip(m.obstacles, m2.obstacles, strict=True):
        np.testing.assert_allclose(a, b)
    np.testing.assert_allclose(m2.start, m.start)


def test_shipped_maps_resolve():
    for name in MAP_NAMES:
        m = resolve_map(name)
        assert m.bounds == (0.0, 0.0, 600.0, 600.0)
        assert m.obstacles
    assert all(len(o) == 50 for o in resolve_map("map3").obstacles)
    with pytest.raises(InputError, match="map1, map2"):
        resolve_map("map9")


def test_programmatic_map_validation():
    with pytest.raises(ValueError, match="bounds"):
        PolygonMap((0, 0, -1, 1), (), np.zeros(2), np.ones(2) * 0.5)


def reference_free(m: PolygonMap, a, b) -> bool:
    """Independent reference: closed obstacles (shapely), closed bounds."""
    lo, hi = np.array(m.bounds[:2]), np.array(m.bounds[2:])
    if not (np.all(a >= lo) and np.all(a <= hi) and np.all(b >= lo) and np.all(b <= hi)):
        return False
    line = shapely.LineString([a, b]) if np.any(a != b) else shapely.Point(a)
    return not any(shapely.Polygon(o).intersects(line) for o in m.obstacles)


def random_scene(rng) -> PolygonMap:
    obs = [
        circle_polygon(rng.uniform(100, 500, 2), rng.uniform(10, 50), n=int(rng.integers(3, 12)))
        for _ in range(6)
    ]
    obs.append(np.array([[10, 10], [120, 10], [120, 120], [60, 50], [10, 120.0]]))  # non-convex
    obs.append(np.array([[300, 300], [360, 300], [360, 360], [300, 360.0]]))
    obs.append(np.array([[330, 330], [400, 330], [400, 400], [330, 400.0]]))  # overlaps
    return PolygonMap((0, 0, 600, 600), tuple(obs), np.array([0.0, 599.0]), np.array([599.0, 0.0]))


@pytest.mark.parametrize("scale", [5.0, 60.0, 400.0])
def test_segments_match_shapely_reference(scale):
    rng = np.random.default_rng(1)
    m = random_scene(rng)
    col = MapCollision(m)
    A = rng.uniform(-10, 610, (600, 2))
    B = A + rng.normal(0, scale, (600, 2))
    # exact touching cases: through vertices, along edges, from vertices
    V = np.concatenate(m.obstacles)
    A[:40] = V[rng.integers(0, len(V), 40)]
    B[40:80] = V[rng.integers(0, len(V), 40)]
    sq = m.obstacles[-2]
    A[80], B[80] = sq[0] - [10, 0], sq[1] + [10, 0]  # along an edge
    A[81], B[81] = sq[0] - [10, 10], sq[0] - [5, 5]  # stops short of a vertex
    A[82], B[82] = sq[0] + [5, 5], sq[0] + [10, 10]  # inside
    ref = np.array([reference_free(m, a, b) for a, b in zip(A, B, strict=True)])
    np.testing.assert_array_equal(col.segments_free(A, B), ref)
    np.testing.assert_array_equal([col.segment_free(a, b) for a, b in zip(A, B, strict=True)], ref)
    # the prefiltered batch path (large batches) agrees too
    big_A, big_B = np.tile(A, (20, 1)), np.tile(B, (20, 1))
    np.testing.assert_array_equal(col.segments_free(big_A, big_B), np.tile(ref, 20))


def test_points_free_and_path_free():
    rng = np.random.default_rng(2)
    m = random_scene(rng)
    col = MapCollision(m)
    P = rng.uniform(-10, 610, (800, 2))
    P[:30] = np.concatenate(m.obstacles)[:30]  # vertices are in collision
    union = shapely.union_all([shapely.Polygon(o) for o in m.obstacles])
    inb = np.all((P >= 0) & (P <= 600), axis=1)
    ref = inb & ~shapely.intersects(union, shapely.points(P))
    np.testing.assert_array_equal(col.points_free(P), ref)
    assert col.path_free(np.array([[0.0, 599.0], [0.0, 590.0]]))
    sq = m.obstacles[-2]
    assert not col.path_free(np.array([sq[0] - 20, sq[2] + 20]))


def test_single_segment_check_is_fast():
    import time

    m = resolve_map("map3")  # 550 edges
    col = MapCollision(m)
    rng = np.random.default_rng(0)
    A = rng.uniform(0, 600, (2000, 2))
    B = A + rng.normal(0, 30, (2000, 2))
    t0 = time.perf_counter()
    for a, b in zip(A, B, strict=True):
        col.segment_free(a, b)
    per = (time.perf_counter() - t0) / len(A)
    assert per < 50e-6


def test_grid_path_matches_shapely_on_odd_bounds_and_protruding_obstacles():
    # non-square bounds (partial border cells), obstacles leaving the bounds, border contact
    rng = np.random.default_rng(3)
    obs = [
        circle_polygon(rng.uniform(40, 260, 2), rng.uniform(8, 40), n=int(rng.integers(3, 50)))
        for _ in range(5)
    ]
    obs += [
        np.array([[-50, 100], [80, 100], [80, 115], [-50, 115.0]]),
        np.array([[280, -30], [340, -30], [340, 330], [280, 330.0]]),
        np.array([[120, 0], [150, 0], [150, 40], [120, 40.0]]),
    ]
    m = PolygonMap((0, 0, 300, 310), tuple(obs), np.array([1.0, 309.0]), np.array([2.0, 309.0]))
    col = MapCollision(m)
    A = rng.uniform(-5, 315, (1500, 2))
    B = A + rng.normal(0, 60, (1500, 2))
    V = np.concatenate(m.obstacles)
    A[:100] = V[rng.integers(0, len(V), 100)]
    A[100:200] = np.round(A[100:200] / 12.5) * 12.5  # on grid lines
    ref = [reference_free(m, a, b) for a, b in zip(A, B, strict=True)]
    np.testing.assert_array_equal([col.segment_free(a, b) for a, b in zip(A, B, strict=True)], ref)
    np.testing.assert_array_equal([col.point_free(a) for a in A], col.points_free(A))

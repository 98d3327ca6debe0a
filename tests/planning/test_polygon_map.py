"""Polygon maps: the loader and its errors, circles, the shipped maps."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from airis.errors import InputError
from airis.planning.polygon_map import (
    MAP_NAMES,
    PolygonMap,
    circle_polygon,
    dump_map,
    load_map,
    resolve_map,
)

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


@pytest.mark.parametrize(
    ("polygon", "where"),
    [
        ("[[40, 40], [60, 60], [60, 40], [40, 60]]", "(50, 50)"),  # a bowtie: zero signed area
        ("[[40, 40], [80, 60], [60, 40], [40, 70]]", "(55, 47.5)"),
    ],
)
def test_self_intersecting_polygon_names_the_crossing(tmp_path, polygon, where):
    p = write(tmp_path, GOOD.replace("[[40, 40], [60, 40], [60, 60], [40, 60]]", polygon))
    with pytest.raises(InputError) as ei:
        load_map(p)
    assert f"obstacles[0]: polygon is not simple: it self-intersects at {where}" in str(ei.value)
    assert "zero area" not in str(ei.value) and ei.value.line == 6


def test_unreadable_map_files_name_the_file(tmp_path):
    for name, data in [("bin.yaml", bytes(range(256))), ("empty.yaml", b"")]:
        (tmp_path / name).write_bytes(data)
        with pytest.raises(InputError) as ei:
            resolve_map(tmp_path / name)
        assert ei.value.path == tmp_path / name
    with pytest.raises(InputError, match="not found"):
        resolve_map(tmp_path / "missing.json")
    with pytest.raises(InputError, match="too large or too deeply nested"):
        load_map(write(tmp_path, "bounds: " + "[" * 100_000))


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

"""Zones YAMLs: a good file loads (polygons, heatmap rows y-up, scan, drawing order); each
malformed file raises one InputError naming the file, the entry and its line."""

from __future__ import annotations

import textwrap

import numpy as np
import pytest

from airis.core.occupancy_grid import grid_from_rectangles
from airis.errors import InputError
from airis.inspection.zones import ZONE_KINDS, Zones, read_zones

GOOD = """\
corridor:
  - [[0, 4], [10, 4], [10, 6], [0, 6]]
restricted:
  - [[0, 0], [10, 0], [10, 4], [0, 4]]
  - [[0, 6], [10, 6], [10, 8], [0, 8], [0, 6]]
station:
  - [[2, 2], [4, 2], [4, 4], [2, 4]]
prohibition:
  - [[7, 1], [9, 1], [8, 3]]
humans: {image: humans.pgm}
scan: {origin: [1, 5], points: [[3, 5], [3.5, 5.5]]}
"""
W, H = 20, 16  # heatmap / map cells at 0.5 m


def _pgm(path, pixels_top_first: np.ndarray) -> None:
    h, w = pixels_top_first.shape
    path.write_bytes(f"P5\n# heatmap\n{w} {h}\n255\n".encode() + pixels_top_first.tobytes())


def _files(tmp_path, text=GOOD, shape=(H, W)):
    img = np.zeros(shape, np.uint8)
    img[0, 3] = 255  # top row = highest y
    img[-1, 0] = 128
    _pgm(tmp_path / "humans.pgm", img)
    p = tmp_path / "zones.yaml"
    p.write_text(textwrap.dedent(text))
    return p


def _grid():
    return grid_from_rectangles((W * 0.5, H * 0.5), 0.5, [])


def test_good_file(tmp_path):
    z = read_zones(_files(tmp_path), _grid())
    assert [len(getattr(z, k)) for k in ZONE_KINDS] == [1, 2, 1, 1]
    assert z.restricted[1].shape == (4, 2)  # the closing vertex is dropped
    assert z.humans.shape == (H, W)
    assert z.humans[H - 1, 3] == 1.0 and z.humans[0, 0] == pytest.approx(128 / 255)
    assert z.humans.sum() == pytest.approx(1 + 128 / 255)
    np.testing.assert_allclose(z.scan.origin, [1, 5])
    np.testing.assert_allclose(z.scan.points, [[3, 5], [3.5, 5.5]])
    # later layers overwrite earlier ones; edges are outside
    kinds = z.kind_at([[5, 5], [5, 1], [3, 3], [8, 2], [11, 1], [5, 4]])
    assert kinds == ("corridor", "restricted", "station", "prohibition", "", "")
    with pytest.raises(ValueError, match=r"not writable|read-only"):
        z.corridor[0][0, 0] = 1.0


def test_minimal_and_no_grid(tmp_path):
    p = tmp_path / "z.yaml"
    p.write_text("station: [[[0, 0], [1, 0], [0, 1]]]\n")
    z = read_zones(p)
    assert z.corridor == () and z.humans is None and z.scan is None and len(z.station) == 1
    np.testing.assert_array_equal(Zones(station=([[0, 0], [1, 0], [0, 1]],)).station[0],
                                  z.station[0])  # fmt: skip
    with pytest.raises(ValueError, match=r"station\[0\]: the polygon is not simple"):
        Zones(station=([[0, 0], [1, 1], [1, 0], [0, 1]],))


@pytest.mark.parametrize(
    ("edit", "line", "words"),
    [
        (lambda s: s.replace("[[0, 4], [10, 4], [10, 6], [0, 6]]",
                             "[[0, 4], [10, 6], [10, 4], [0, 6]]"), 2,
         "corridor[0]: the polygon is not simple (self-intersection)"),
        (lambda s: s.replace("[[7, 1], [9, 1], [8, 3]]", "[[7, 1], [9, 1]]"), 9,
         "prohibition[0]: a polygon must be a list of >= 3 points"),
        (lambda s: s.replace("[[7, 1], [9, 1], [8, 3]]", "[[7, 1], [9, 1], [11, 1]]"), 9,
         "prohibition[0]: the polygon has zero area"),
        (lambda s: s.replace("[8, 3]", "[8, .nan]"), 9, "point 2 must be [x, y] finite"),
        (lambda s: s.replace("[8, 3]", "[8, 3, 1]"), 9, "point 2 must be [x, y]"),
        (lambda s: s.replace("station:", "stations:"), 7,
         "unknown key 'stations'; valid: corridor, restricted, station, prohibition"),
        (lambda s: s.replace("humans.pgm", "missing.pgm"), 10, "missing.pgm: file not found"),
        (lambda s: s.replace("image: humans.pgm", "file: humans.pgm"), 10,
         "humans: unknown key 'file'; valid: image"),
        (lambda s: s.replace("origin: [1, 5]", "origin: [1]"), 11,
         "scan: 'origin' must be a list of 2 numbers"),
        (lambda s: s.replace("[3.5, 5.5]", "[3.5]"), 11, "scan: points[1] must be [x, y]"),
        (lambda s: s.replace("humans.pgm}", "humans.pgm"), None, "invalid YAML"),
    ],
)  # fmt: skip
def test_errors_name_file_entry_and_line(tmp_path, edit, line, words):
    p = _files(tmp_path, edit(GOOD))
    with pytest.raises(InputError) as err:
        read_zones(p, _grid())
    assert words in str(err.value)
    assert err.value.path == p
    if line is not None:
        assert err.value.line == line


def test_heatmap_size_must_match_the_map(tmp_path):
    p = _files(tmp_path, shape=(H, W + 1))
    read_zones(p)  # without a map nothing to compare
    with pytest.raises(InputError, match=r"humans: the heatmap is 21 x 16 cells, the map 20 x 16"):
        read_zones(p, _grid())


def test_bad_heatmap_file(tmp_path):
    p = _files(tmp_path)
    (tmp_path / "humans.pgm").write_bytes(b"P6\n2 2\n255\n" + bytes(12))
    with pytest.raises(InputError, match=r"humans\.pgm: not a PGM") as err:
        read_zones(p, _grid())
    assert err.value.path == p and err.value.line == 10


def test_missing_zones_file(tmp_path):
    with pytest.raises(InputError, match="file not found") as err:
        read_zones(tmp_path / "nope.yaml")
    assert err.value.path == tmp_path / "nope.yaml"


def test_not_a_mapping(tmp_path):
    p = tmp_path / "z.yaml"
    p.write_text("- [[0, 0], [1, 0], [0, 1]]\n")
    with pytest.raises(InputError, match="a zones file must be a mapping"):
        read_zones(p)

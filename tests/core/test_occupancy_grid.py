"""occupancy_grid: map_server YAML + PGM read (P5, P2, maxval, negate, modes), map_saver
and costmap write round trips, the y-up frame, one-line errors naming the file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from airis.core.occupancy_grid import (
    OccupancyGrid,
    grid_from_rectangles,
    read_costmap,
    read_map,
    read_pgm,
    write_costmap,
    write_map,
)
from airis.errors import InputError

YAML = (
    "image: {image}\nresolution: 0.5\norigin: [-1.0, 2.0, 0.0]\nnegate: {negate}\n"
    "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
)


def write_yaml(tmp_path: Path, image: str = "m.pgm", negate: int = 0, extra: str = "") -> Path:
    p = tmp_path / "m.yaml"
    p.write_text(YAML.format(image=image, negate=negate) + extra, encoding="utf-8")
    return p


def p5(pixels: np.ndarray, maxval: int = 255) -> bytes:
    h, w = pixels.shape
    return f"P5\n# test\n{w} {h}\n{maxval}\n".encode() + pixels.astype(np.uint8).tobytes()


def test_hand_written_p2_top_row_is_highest_y(tmp_path):
    # 3 wide, 2 high; top row: occupied, free, unknown; bottom row: free, free, occupied
    (tmp_path / "m.pgm").write_text(
        "P2\n# a comment\n3 2\n255\n0 254 205\n# another\n255 254 0\n", encoding="ascii"
    )
    g = read_map(write_yaml(tmp_path))
    assert g.shape == (2, 3) and g.resolution == 0.5 and g.origin == (-1.0, 2.0, 0.0)
    assert g.occupancy.dtype == np.int8
    assert g.occupancy.tolist() == [[0, 0, 100], [100, 0, -1]]
    # the top-left pixel (occupied) is cell (0, 1): the highest y row
    top_left = g.world_to_cell([-1.0 + 0.25, 2.0 + 0.75])
    assert top_left.tolist() == [0, 1]
    assert g.occupancy[top_left[1], top_left[0]] == 100
    assert g.cell_center([0, 1]).tolist() == [-0.75, 2.75]


def test_p5_matches_p2_and_negate(tmp_path):
    rng = np.random.default_rng(0)
    pix = rng.integers(0, 256, (7, 9)).astype(np.uint8)
    (tmp_path / "m.pgm").write_bytes(p5(pix))
    g5 = read_map(write_yaml(tmp_path))
    body = "\n".join(" ".join(str(v) for v in row) for row in pix)
    (tmp_path / "m.pgm").write_text(f"P2\n9 7\n255\n{body}\n", encoding="ascii")
    g2 = read_map(write_yaml(tmp_path))
    np.testing.assert_array_equal(g5.occupancy, g2.occupancy)
    # reference: map_server's p = (255 - x) / 255, thresholds, top row = highest y
    p = (255.0 - pix[::-1]) / 255.0
    ref = np.where(p > 0.65, 100, np.where(p < 0.196, 0, -1))
    np.testing.assert_array_equal(g5.occupancy, ref)
    gn = read_map(write_yaml(tmp_path, negate=1))
    pn = pix[::-1] / 255.0
    np.testing.assert_array_equal(
        gn.occupancy, np.where(pn > 0.65, 100, np.where(pn < 0.196, 0, -1))
    )


def test_maxval_scales_to_255(tmp_path):
    pix = np.array([[0, 15, 8]], np.uint8)  # maxval 15: black, white, mid grey
    (tmp_path / "m.pgm").write_bytes(p5(pix, maxval=15))
    g = read_map(write_yaml(tmp_path))
    assert g.occupancy.tolist() == [[100, 0, -1]]
    # 16-bit P5 (big-endian)
    data = b"P5\n2 1\n1000\n" + np.array([0, 1000], ">u2").tobytes()
    (tmp_path / "m.pgm").write_bytes(data)
    assert read_map(write_yaml(tmp_path)).occupancy.tolist() == [[100, 0]]


def test_scale_and_raw_modes(tmp_path):
    pix = np.array([[0, 255, 180, 120, 100, 250]], np.uint8)
    (tmp_path / "m.pgm").write_bytes(p5(pix))
    g = read_map(write_yaml(tmp_path, extra="mode: scale\n"))
    p = (255.0 - pix[0]) / 255.0
    mid = 1 + np.floor(98 * (p - 0.196) / (0.65 - 0.196))
    ref = np.where(p > 0.65, 100, np.where(p < 0.196, 0, mid))
    assert g.occupancy[0].tolist() == ref.astype(int).tolist()
    assert set(g.occupancy[0, 2:5].tolist()) <= set(range(1, 100))
    raw = read_map(write_yaml(tmp_path, extra="mode: raw\n"))
    assert raw.occupancy[0].tolist() == [0, -1, -1, -1, 100, -1]


def test_write_map_round_trip_is_map_saver_trinary(tmp_path):
    occ = np.array([[0, 100, -1, 20], [30, 70, 0, 100]], np.int8)
    g = OccupancyGrid(occ, 0.05, (1.5, -2.0, 0.0))
    out = write_map(tmp_path / "sub" / "saved.yaml", g)
    assert out == tmp_path / "sub" / "saved.yaml"
    pix, maxval = read_pgm(tmp_path / "sub" / "saved.pgm")
    assert maxval == 255
    # map_saver: free (0..25) 254, occupied (>= 65) 0, else 205; top row = highest y
    assert pix.tolist() == [[205, 0, 254, 0], [254, 0, 205, 254]]
    back = read_map(out)
    assert back.origin == g.origin and back.resolution == g.resolution
    assert back.occupancy.tolist() == [[0, 100, -1, 0], [-1, 100, 0, 100]]
    # a trinary map survives exactly
    tri = OccupancyGrid(np.where(occ > 50, 100, np.where(occ < 0, -1, 0)), 0.05, g.origin)
    np.testing.assert_array_equal(
        read_map(write_map(tmp_path / "t.pgm", tri)).occupancy, tri.occupancy
    )
    assert (tmp_path / "t.yaml").is_file()


def test_write_costmap_round_trip(tmp_path):
    rng = np.random.default_rng(1)
    costs = rng.integers(0, 256, (6, 5)).astype(np.uint8)
    out = write_costmap(tmp_path / "c.pgm", costs, 0.05, (0.0, 0.0, 0.0))
    assert out == tmp_path / "c.yaml"
    assert "mode: raw" in out.read_text(encoding="utf-8")
    pix, _ = read_pgm(tmp_path / "c.pgm")
    np.testing.assert_array_equal(pix, costs[::-1])  # byte = cost, top row = highest y
    back = read_costmap(out)
    np.testing.assert_array_equal(back.costs, costs)
    assert back.resolution == 0.05 and back.origin == (0.0, 0.0, 0.0)
    # map_server's raw mode: costs 0..100 kept, others unknown
    occ = read_map(out).occupancy
    np.testing.assert_array_equal(occ, np.where(costs <= 100, costs.astype(int), -1))


def test_nothing_half_written_on_failure(tmp_path, monkeypatch):
    g = grid_from_rectangles((1.0, 1.0), 0.5)
    write_map(tmp_path / "m.yaml", g)
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    import airis.core.occupancy_grid as og

    # the YAML write fails after the PGM bytes went to their temporary file
    monkeypatch.setattr(og, "_yaml_text", lambda *a: 12345)
    with pytest.raises(TypeError):
        write_map(tmp_path / "m.yaml", grid_from_rectangles((2.0, 2.0), 0.5))
    after = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    assert after == before


def test_world_to_cell_and_cell_center():
    g = grid_from_rectangles((3.0, 2.0), 0.1, origin=(-1.0, 5.0, 0.0))
    assert g.shape == (20, 30) and g.width == 30 and g.height == 20
    assert g.size_xy == pytest.approx((3.0, 2.0))
    xy = np.array([[-1.0, 5.0], [-0.95, 5.05], [1.999, 6.999], [-1.01, 4.99]])
    assert g.world_to_cell(xy).tolist() == [[0, 0], [0, 0], [29, 19], [-1, -1]]
    assert g.inside(g.world_to_cell(xy)).tolist() == [True, True, True, False]
    ij = np.array([[0, 0], [29, 19], [3, 7]])
    np.testing.assert_allclose(
        g.cell_center(ij), [[-0.95, 5.05], [1.95, 6.95], [-0.65, 5.75]], atol=1e-12
    )
    np.testing.assert_array_equal(g.world_to_cell(g.cell_center(ij)), ij)


def test_grid_from_rectangles_covers_overlapped_cells():
    g = grid_from_rectangles((2.0, 1.0), 0.25, [(0.5, 0.0, 1.0, 0.25), (1.9, 0.9, 1.95, 5.0)])
    occ = g.occupancy
    assert occ.shape == (4, 8)
    assert np.argwhere(occ == 100).tolist() == [[0, 2], [0, 3], [3, 7]]


@pytest.mark.parametrize(
    ("yaml_extra", "image_bytes", "text"),
    [
        (None, None, "file not found"),
        (None, b"\x89PNG\r\n\x1a\n....", "not a PGM"),
        (None, b"P5\n3 x\n255\n", "bad PGM header"),
        (None, b"P5\n3 2\n0\n......", "maxval"),
        (None, b"P5\n3 2\n255\n\x00\x01", "truncated PGM"),
        (None, b"P2\n3 2\n255\n1 2 3 4\n", "truncated PGM"),
        (None, b"P2\n2 1\n100\n1 200\n", "> maxval"),
        ("mode: fancy\n", b"P5\n1 1\n255\n\x00", "mode must be one of"),
    ],
)
def test_image_errors_name_the_file(tmp_path, yaml_extra, image_bytes, text):
    if image_bytes is not None:
        (tmp_path / "m.pgm").write_bytes(image_bytes)
    y = write_yaml(tmp_path, extra=yaml_extra or "")
    with pytest.raises(InputError, match=text) as exc:
        read_map(y)
    assert exc.value.path in (tmp_path / "m.pgm", y)
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("image: m.pgm\nresolution: 0.5\n", "missing key"),
        (YAML.format(image="m.pgm", negate=0).replace("0.0]", "0.3]"), "yaw must be 0"),
        (YAML.format(image="m.pgm", negate=2), "negate must be 0 or 1"),
        (YAML.format(image="m.pgm", negate=0).replace("0.5", "-1"), "resolution"),
        (YAML.format(image="m.pgm", negate=0).replace("0.196", "0.9"), "free_thresh"),
        ("- a\n- b\n", "must be a mapping"),
        ("image: [unclosed\n", "malformed YAML"),
    ],
)
def test_yaml_errors_name_the_yaml(tmp_path, text, match):
    (tmp_path / "m.pgm").write_bytes(b"P5\n1 1\n255\n\x00")
    y = tmp_path / "m.yaml"
    y.write_text(text, encoding="utf-8")
    with pytest.raises(InputError, match=match) as exc:
        read_map(y)
    assert exc.value.path == y


def test_image_path_relative_to_the_yaml(tmp_path, monkeypatch):
    (tmp_path / "maps").mkdir()
    (tmp_path / "maps" / "m.pgm").write_bytes(b"P5\n1 1\n255\n\x00")
    y = write_yaml(tmp_path / "maps")
    monkeypatch.chdir(tmp_path)
    assert read_map(Path("maps") / y.name).occupancy.tolist() == [[100]]


def test_grid_validation():
    with pytest.raises(InputError, match="yaw"):
        OccupancyGrid(np.zeros((2, 2), np.int8), 0.1, (0.0, 0.0, 1.0))
    with pytest.raises(InputError, match="positive"):
        OccupancyGrid(np.zeros((2, 2), np.int8), 0.0)
    with pytest.raises(ValueError, match=r"-1\.\.100"):
        OccupancyGrid(np.full((2, 2), 101), 0.1)
    with pytest.raises(InputError, match=r"\.yaml"):
        write_map("out.txt", grid_from_rectangles((1.0, 1.0), 0.5))

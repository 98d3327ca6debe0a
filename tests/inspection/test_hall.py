"""The shipped halls: reproducible from their seeds, the layout rules of Sec. 3.1 / issue 13
(1200 × 1200 cells, a corridor tree, restricted tiles covering all the other floor), every
tuple's start and goal in a cell of its zone (checked with the core's polygon_mask), and
malformed hall files rejected with the file and line."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely import Polygon, box, unary_union

from airis.core.costmap import polygon_mask
from airis.core.io import data_path
from airis.errors import InputError
from airis.inspection.hall import GROUPS, HALLS, generate_hall, hall_yaml, load_hall, write_hall
from airis.inspection.metrics import path_length
from airis.inspection.reference import foot_point
from airis.inspection.zones import ZONE_KINDS

KIND = {"R": "restricted", "S": "station", "C": "corridor"}


@pytest.fixture(scope="module")
def halls():
    return {name: load_hall(name) for name in HALLS}


@pytest.mark.parametrize(
    "seed", [1, *(pytest.param(s, marks=pytest.mark.slow) for s in range(2, 11))]
)
def test_shipped_file_equals_generator(seed, tmp_path):
    text = data_path("inspection", f"hall{seed:02d}.yaml").read_text(encoding="utf-8")
    doc = generate_hall(seed)
    assert hall_yaml(doc) == text
    assert len(text.encode()) < 10_000
    out = write_hall(tmp_path / "h.yaml", doc)
    assert load_hall(out).tuples == load_hall(f"hall{seed:02d}").tuples


def _cell_kind(hall, xy) -> str:
    """The zone of the cell holding ``xy``, from polygon_mask on that one cell."""
    res = hall.grid.resolution
    corner = np.floor(np.asarray(xy) / res) * res
    kind = ""
    for k in ZONE_KINDS:
        for poly in getattr(hall.zones, k):
            if polygon_mask((1, 1), res, corner, poly)[0, 0]:
                kind = k
    return kind


def test_every_tuple_starts_and_ends_in_its_zone(halls):
    for name, hall in halls.items():
        assert [t.group for t in hall.tuples] == [g for g in GROUPS for _ in range(2)], name
        for t in hall.tuples:
            for xy, letter in ((t.start, t.group[0]), (t.goal, t.group[1])):
                ix, iy = np.floor(np.asarray(xy) / hall.grid.resolution).astype(int)
                assert hall.grid.occupancy[iy, ix] == 0, (name, t)
                assert _cell_kind(hall, xy) == KIND[letter], (name, t, xy)


def test_layout_rules(halls):
    for name, hall in halls.items():
        assert hall.grid.shape == (1200, 1200) and hall.grid.resolution == 0.05, name
        assert hall.grid.origin == (0.0, 0.0, 0.0)
        z = hall.zones
        # every coordinate on a cell boundary
        for k in ZONE_KINDS:
            for poly in getattr(z, k):
                assert np.allclose(poly / 0.05, np.round(poly / 0.05), atol=1e-9), (name, k)
        corridor = unary_union([Polygon(p) for p in z.corridor])
        restricted = unary_union([Polygon(p) for p in z.restricted])
        floor = box(0.5, 0.5, 59.5, 59.5)
        # restricted tiles all the floor the corridors leave, without covering them
        assert restricted.intersection(corridor).area < 1e-9, name
        assert abs(corridor.union(restricted).area - floor.area) < 1e-6, name
        assert sum(Polygon(p).area for p in z.restricted) == pytest.approx(restricted.area)
        for p in z.station:
            st = Polygon(p)
            assert st.distance(corridor) < 1e-9 and st.intersection(corridor).area < 1e-9, name
        for p in z.prohibition:
            assert Polygon(p).distance(corridor) >= 5.0 - 1e-9, name
        assert 3 <= len(z.station) and 2 <= len(z.prohibition)
        assert len(hall.axes) >= 4 and {a.width for a in hall.axes} <= {
            round(3 + 0.1 * i, 1) for i in range(21)
        }


def test_tuples_feet_and_reference_lengths(halls):
    lengths = []
    for name, hall in halls.items():
        g = hall.graph
        for t in hall.tuples:
            for xy, letter in ((t.start, t.group[0]), (t.goal, t.group[1])):
                foot = foot_point(g, xy)
                w = g.edges[foot.edge]["width"]
                # the foot on a straight part, >= width + 2 m from every node on its axis
                for node in g.nodes:
                    if g.degree[node] and math.dist(node, foot.xy) < w + 2 - 0.06:
                        on_axis = node[0] == foot.xy[0] or node[1] == foot.xy[1]
                        assert not on_axis, (name, t, node)
                d_side = foot.distance - w / 2
                if letter == "C":
                    assert foot.distance < 0.05, (name, t)
                else:
                    assert 1.0 <= d_side <= 4.1, (name, t, d_side)
            ref = hall.reference(t)
            np.testing.assert_allclose(ref[0], t.start)
            np.testing.assert_allclose(ref[-1], t.goal)
            lengths.append(path_length(ref))
    lengths = np.array(lengths)
    assert len(lengths) == 100
    assert lengths.min() >= 40 and lengths.max() <= 80
    assert 50 <= lengths.mean() <= 70  # the paper's mean: 62 m


def test_unknown_hall_name():
    with pytest.raises(InputError, match=r"unknown hall 'hall11'; valid: hall01\.\.hall10") as err:
        load_hall("hall11")
    assert err.value.param == "hall"


def _edited(tmp_path, old, new, count=1):
    text = data_path("inspection", "hall01.yaml").read_text(encoding="utf-8")
    assert old in text
    p = tmp_path / "bad.yaml"
    p.write_text(text.replace(old, new, count))
    return p, text


def _line_of(text, needle):
    return next(i for i, s in enumerate(text.splitlines(), 1) if needle in s)


def test_tuple_in_the_wrong_zone_or_a_wall(tmp_path):
    hall = load_hall("hall01")
    t = hall.tuples[4]  # an SC tuple: its goal is in a corridor
    old = f"goal: [{t.goal[0]:g}, {t.goal[1]:g}]"
    p, text = _edited(tmp_path, old, f"goal: [{t.start[0]:g}, {t.start[1]:g}]")
    with pytest.raises(InputError, match=r"tuples\[4\]: 'goal' .* must lie in a corridor cell "
                                         r"\(group SC\), its cell is station") as err:  # fmt: skip
        load_hall(p)
    assert err.value.path == p and err.value.line == _line_of(text, old)
    p, _ = _edited(tmp_path, old, "goal: [0.2, 30]")
    with pytest.raises(InputError, match=r"tuples\[4\]: 'goal' \[0.2, 30.0\] lies in a wall"):
        load_hall(p)
    p, _ = _edited(tmp_path, old, "goal: [61, 30]")
    with pytest.raises(InputError, match="lies outside the hall"):
        load_hall(p)


@pytest.mark.parametrize(
    ("old", "new", "words"),
    [
        ("group: RR", "group: XX", "tuples[0]: 'group' must be one of RR, SS, SC, CS, CC"),
        ("width: 4.7", "width: -1", "axes[0]: axis width must be > 0"),
        ("resolution: 0.05", "resolution: 0.07", "must be positive multiples of the resolution"),
        ("  - [0, 0, 60, 0.5]", "  - [0, 0, 60]", "walls[0]: a wall must be [x0, y0, x1, y1]"),
        ("name: hall01", "name: hall01\ncolour: red", "unknown key 'colour'"),
    ],
)
def test_malformed_hall_files(tmp_path, old, new, words):
    p, _ = _edited(tmp_path, old, new)
    with pytest.raises(InputError) as err:
        load_hall(p)
    assert words in str(err.value) and err.value.path == p


def test_corridor_graph_must_be_a_tree(tmp_path):
    text = data_path("inspection", "hall01.yaml").read_text(encoding="utf-8")
    first_axis = next(s for s in text.splitlines() if s.startswith("  - {from:"))
    p = tmp_path / "bad.yaml"
    p.write_text(
        text.replace(first_axis, first_axis + "\n  - {from: [3, 3], to: [3, 6], width: 3}")
    )
    with pytest.raises(InputError, match="axes: the corridor graph must be a tree") as err:
        load_hall(p)
    assert err.value.line == _line_of(text, "axes:") + 1

"""The world model: the shipped worlds load, every place is reachable from the hall /
corridor (A* checked against connected components of the inflated map), the clearance map
against brute force, free-pose sampling, and malformed world files rejected with the file,
the entry and its line."""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest
from scipy import ndimage

from airis.core.io import data_path
from airis.core.occupancy_grid import grid_from_rectangles
from airis.errors import InputError
from airis.service_robot.world import (
    ROBOT_RADIUS,
    Obj,
    Person,
    Place,
    Room,
    World,
    WorldError,
    load_world,
    point_in_polygon,
)

HUB = {"apartment": (5.25, 2.0), "nursing_home": (7.0, 5.0)}  # hall / corridor


@pytest.fixture(scope="module")
def worlds():
    return {n: load_world(n) for n in HUB}


def test_load_and_look_up(worlds):
    a, n = worlds["apartment"], worlds["nursing_home"]
    assert ROBOT_RADIUS == pytest.approx(0.27)
    assert a.place("dining_table").kind == "table" and a.place("dining_table").height == 0.75
    assert a.obj("coke_can").pose == (2.2, 2.3, 0.0) and a.obj("milk").pose is None
    assert [o.name for o in a.objects_on("kitchen_shelf")] == ["plate", "cup", "cereal_box",
                                                              "chips"]  # fmt: skip
    # living_shelf is full (capacity 1): the store-groceries "full shelf" case
    assert len(a.objects_on("living_shelf")) == a.place("living_shelf").capacity == 1
    assert a.room_at([1.0, 1.0]) == "kitchen" and a.room_at([2.0, 4.0]) == "hall"
    assert a.room_at([20.0, 1.0]) is None
    assert n.person("carla").posture == "fallen" and n.person("anna").bed == "bed_1"
    with pytest.raises(InputError, match="unknown place 'attic'; valid: hall_cabinet, ") as e:
        a.place("attic")
    assert e.value.param == "place"
    for w in worlds.values():
        for p in w.places:
            assert w.room_at(p.pose[:2]) == p.room
        for h in w.people:
            assert w.room_at(h.pose[:2]) == h.room


@pytest.mark.parametrize("name", list(HUB))
def test_every_place_reachable_from_the_hub(worlds, name):
    w = worlds[name]
    mask = w.free_mask()
    labels, _ = ndimage.label(mask, np.ones((3, 3)))  # 8-connected like the search

    def label(xy):
        ix, iy = w.grid.world_to_cell(xy)
        return labels[iy, ix]

    hub = label(HUB[name])
    assert hub != 0
    for p in w.places:
        assert w.reachable(HUB[name], p.name), p.name
        assert label(p.pose[:2]) == hub, p.name
    # and the people standing or fallen on the floor
    for h in w.people:
        if h.posture in ("standing", "fallen"):
            assert w.reachable(h.name, HUB[name]) == (label(h.pose[:2]) == hub), h.name
    # a point in a wall or beyond a clearance the doors do not pass
    assert not w.reachable(HUB[name], (0.05, 0.05))
    assert not w.reachable(HUB[name], w.places[-1].name, clearance=0.5)


def test_reachable_is_false_into_a_closed_room():
    grid = grid_from_rectangles((4.0, 2.0), 0.05, [(1.95, 0, 2.05, 2.0)])
    w = World("two", grid, rooms=(Room("a", [[0, 0], [2, 0], [2, 2], [0, 2]]),
                                  Room("b", [[2, 0], [4, 0], [4, 2], [2, 2]])))  # fmt: skip
    assert w.reachable((1.0, 1.0), (0.6, 1.4)) and not w.reachable((1.0, 1.0), (3.0, 1.0))
    assert w.room_at([3.0, 1.0]) == "b"


def test_clearance_map_against_brute_force(worlds):
    w = worlds["apartment"]
    g = w.grid
    rng = np.random.default_rng(3)
    iy_occ, ix_occ = np.nonzero(g.occupancy != 0)
    occ_xy = g.cell_center(np.stack([ix_occ, iy_occ], axis=1))
    for _ in range(50):
        ix, iy = rng.integers(g.width), rng.integers(g.height)
        c = g.cell_center([ix, iy])
        # the map's edge counts as non-free: the nearest cell centre beyond it
        edge = min(c[0], c[1], g.size_xy[0] - c[0], g.size_xy[1] - c[1]) + 0.5 * g.resolution
        ref = min(np.min(np.hypot(*(occ_xy - c).T)), edge)
        assert w.clearance_map[iy, ix] == pytest.approx(ref, abs=1e-12)


def test_random_free_pose(worlds):
    w = worlds["nursing_home"]
    rng = np.random.default_rng(7)
    poses = np.array([w.random_free_pose(rng) for _ in range(300)])
    cells = w.grid.world_to_cell(poses[:, :2])
    assert np.all(w.free_mask()[cells[:, 1], cells[:, 0]])
    assert np.all(w.clearance_map[cells[:, 1], cells[:, 0]] > ROBOT_RADIUS)
    assert np.all((poses[:, 2] >= -math.pi) & (poses[:, 2] < math.pi))
    assert len({w.room_at(p[:2]) for p in poses}) >= 6  # spread over the rooms
    again = np.random.default_rng(7)
    np.testing.assert_array_equal(w.random_free_pose(again), poses[0])
    in_room = [w.random_free_pose(rng, 0.3, room="room_3") for _ in range(50)]
    assert {w.room_at(p[:2]) for p in in_room} == {"room_3"}
    with pytest.raises(InputError, match="no free cell in room 'room_3' with clearance 3 m"):
        w.random_free_pose(rng, 3.0, room="room_3")


def test_point_in_polygon_against_shapely():
    from shapely import Polygon, contains_xy

    poly = np.array([[0, 0], [4, 0], [4, 1], [1, 1], [1, 3], [0, 3]], float)  # an L
    pts = np.random.default_rng(0).uniform(-1, 5, (2000, 2))
    ref = contains_xy(Polygon(poly), pts[:, 0], pts[:, 1])
    np.testing.assert_array_equal(point_in_polygon(poly, pts), ref)


def test_world_in_code_is_checked():
    grid = grid_from_rectangles((2.0, 2.0), 0.05, [(0, 0, 0.5, 0.5)])
    room = Room("r", [[0, 0], [2, 0], [2, 2], [0, 2]])
    ok = Place("t", "table", "r", (1.5, 1.5, 0.0), 0.7)
    World("w", grid, rooms=(room,), places=(ok,))
    with pytest.raises(WorldError, match=r"places\[0\]: pose \[0.2, 0.2\] lies in a wall"):
        World("w", grid, rooms=(room,), places=(Place("t", "table", "r", (0.2, 0.2, 0), 0.7),))
    with pytest.raises(WorldError, match=r"objects\[0\]: unknown place 'u'; valid: t"):
        World("w", grid, rooms=(room,), places=(ok,), objects=(Obj("o", "c", "u"),))
    with pytest.raises(WorldError, match=r"people\[0\]: name 't' is already used"):
        World("w", grid, rooms=(room,), places=(ok,),
              people=(Person("t", (1, 1, 0), "standing", "r"),))  # fmt: skip
    with pytest.raises(ValueError, match="'posture' must be one of standing, sitting, lying"):
        Person("p", (1, 1, 0), "crouching", "r")
    with pytest.raises(ValueError, match="'kind' must be one of bed, cabinet"):
        Place("t", "piano", "r", (1, 1, 0), 0.7)


# -- malformed files ---------------------------------------------------------------------


@pytest.fixture()
def copy(tmp_path):
    for f in ("apartment.yaml", "apartment_map.yaml", "apartment_map.pgm"):
        shutil.copy(data_path("service_robot", f), tmp_path / f)
    return tmp_path / "apartment.yaml"


def _edit(path, old, new):
    text = path.read_text(encoding="utf-8")
    assert text.count(old) == 1, old
    path.write_text(text.replace(old, new))
    return next(i for i, s in enumerate(text.splitlines(), 1) if old.split("\n")[0] in s)


BAD = [
    (
        "posture: sitting",
        "posture: crouching",
        "people[1]: 'posture' must be one of standing, sitting, lying, fallen, got 'crouching'",
    ),
    ("place: kitchen_table", "place: attic", "objects[10]: unknown place 'attic'; valid: "),
    (
        "pose: [5.25, 0.95, -1.570796327]",
        "pose: [5.25, 0.3, -1.570796327]",
        "places[0]: pose [5.25, 0.3] lies in a wall or an obstacle",
    ),
    (
        "pose: [3, 7.2, -1.570796327]",
        "pose: [3, 7.9, -1.570796327]",
        "people[0]: pose [3, 7.9] lies in a wall or an obstacle (a standing person needs a free",
    ),
    (
        "pose: [1.6, 7.4, -1.570796327]",
        "pose: [3.5, 6, -1.570796327]",
        "or a bed, sofa or chair footprint",
    ),
    (
        "pose: [8, 1.1, -1.570796327]",
        "pose: [12, 1.1, -1.570796327]",
        "places[4]: pose [12, 1.1] lies outside the map [0, 0, 10, 8] (size mismatch)",
    ),
    (
        "[[5.5, 4.6], [10, 4.6], [10, 8], [5.5, 8]]",
        "[[5.5, 4.6], [11, 4.6], [11, 8], [5.5, 8]]",
        "rooms[4]: room 'bedroom' leaves the map [0, 0, 10, 8] (size mismatch)",
    ),
    ("room: bathroom", "room: kitchen", "places[4]: pose [8, 1.1] lies outside room 'kitchen'"),
    (
        "{name: milk,",
        "{name: sofa,",
        "objects[2]: name 'sofa' is already used by one of the places",
    ),
    ("bed: bed}", "bed: sofa}", "people[2]: bed 'sofa' is not a place of kind bed; beds: bed"),
    ("kind: sink", "kind: piano", "places[4]: 'kind' must be one of bed, cabinet, chair"),
    ("height: 0.85", "height: -1", "places[4]: 'height' must be a finite number >= 0"),
    ("{name: apple,", "{colour: red, name: apple,", "objects[14]: unknown key 'colour'"),
    ("{name: user,", "{", "people[0]: missing 'name'"),
    (
        "place: dining_table",
        "place: living_shelf",
        "objects[14]: pose [3.5, 6] lies off the footprint of 'living_shelf'",
    ),
    (
        "place: nightstand}",
        "place: living_shelf}",
        "objects[15]: place 'living_shelf' holds at most 1 objects",
    ),
    (
        "footprint: [7.6, 0.15, 8.4, 0.65]",
        "footprint: [8.4, 0.15, 7.6, 0.65]",
        "places[4]: 'footprint' needs xmin < xmax and ymin < ymax",
    ),
]


@pytest.mark.parametrize(("old", "new", "words"), BAD)
def test_malformed_world_files(copy, old, new, words):
    line = _edit(copy, old, new)
    with pytest.raises(InputError) as err:
        load_world(copy)
    assert words in str(err.value)
    assert err.value.path == copy and err.value.line == line
    assert "\n" not in str(err.value)


def test_missing_or_bad_map(copy):
    (copy.parent / "apartment_map.yaml").unlink()
    with pytest.raises(InputError, match=r"map: .*apartment_map\.yaml: file not found") as err:
        load_world(copy)
    assert err.value.path == copy and err.value.line == 5
    line = _edit(copy, "map: apartment_map.yaml", "map: [1, 2]")
    with pytest.raises(InputError, match="'map' must name the map YAML") as err:
        load_world(copy)
    assert err.value.line == line


def test_missing_pgm_and_invalid_yaml(copy):
    (copy.parent / "apartment_map.pgm").unlink()
    with pytest.raises(InputError, match=r"map: .*apartment_map\.pgm: file not found"):
        load_world(copy)
    copy.write_text("name: x\nrooms: [\n")
    with pytest.raises(InputError, match="invalid YAML") as err:
        load_world(copy)
    assert err.value.path == copy
    copy.write_text("name: x\nmap: apartment_map.yaml\nfloors: 2\n")
    with pytest.raises(InputError, match="unknown key 'floors'; valid: name, note, map") as err:
        load_world(copy)
    assert err.value.line == 3


def test_a_bare_ros_map_is_a_world_without_rooms(tmp_path):
    from airis.core.occupancy_grid import grid_from_rectangles, write_map

    grid = grid_from_rectangles((3.0, 2.0), 0.05, [(1.0, 0.0, 1.2, 1.5)])
    path = write_map(tmp_path / "lab.yaml", grid)
    w = load_world(path)
    assert w.name == "lab" and w.rooms == () and w.places == ()
    assert (w.grid.occupancy == grid.occupancy).all()

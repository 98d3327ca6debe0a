"""The shipped worlds: byte-equal to the generator's output, 0.05 m cells, the sizes and rooms
of the brief, and every door 0.80-0.90 m wide measured on the grid (scanlines through the
doors, and independently a distance transform: discs of radius 0.40 m connect every room,
discs of 0.475 m, a door of 0.95 m, connect none)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from airis.core.io import data_path
from airis.core.occupancy_grid import read_map
from airis.errors import InputError
from airis.service_robot.world import WORLDS, load_world
from airis.service_robot.worlds import INNER_WALL, RESOLUTION, generate, write_world

ROOMS = {
    "apartment": {"kitchen", "living_room", "bedroom", "bathroom", "hall"},
    "nursing_home": {"corridor", "staff_room", "day_room", *(f"room_{i}" for i in range(1, 7))},
}


@pytest.mark.parametrize("name", WORLDS)
def test_shipped_files_equal_generator(name, tmp_path):
    out = write_world(tmp_path, name)
    files = sorted(p.name for p in tmp_path.iterdir())
    assert files == sorted([f"{name}.yaml", f"{name}_map.yaml", f"{name}_map.pgm"])
    for f in files:
        shipped = data_path("service_robot", f).read_bytes()
        assert (tmp_path / f).read_bytes() == shipped, f
        assert len(shipped) < 60_000
    assert load_world(out).grid.occupancy.tobytes() == generate(name).grid.occupancy.tobytes()


@pytest.mark.parametrize(("name", "size"), [("apartment", (10, 8)), ("nursing_home", (14, 10))])
def test_size_rooms_and_note(name, size):
    w = load_world(name)
    g = read_map(data_path("service_robot", f"{name}_map.yaml"))
    assert g.resolution == RESOLUTION == 0.05 and g.origin == (0.0, 0.0, 0.0)
    assert g.size_xy == pytest.approx(size)
    assert {r.name for r in w.rooms} == ROOMS[name]
    assert "reconstruction" in w.note
    # rooms tile the map: their areas (shoelace) sum to the map's
    area = 0.0
    for r in w.rooms:
        x, y = r.polygon.T
        area += 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    assert area == pytest.approx(size[0] * size[1])


def test_nursing_home_has_six_patient_rooms_with_a_bed_each():
    w = load_world("nursing_home")
    for i in range(1, 7):
        beds = [p for p in w.places if p.room == f"room_{i}" and p.kind == "bed"]
        assert len(beds) == 1
    assert sum(h.patient for h in w.people) == 6
    assert {h.posture for h in w.people if h.patient} == {"lying", "sitting", "fallen"}
    # one patient is away from her bed (the "missing" case of Sec. 3.3)
    away = [h for h in w.people if h.patient and w.place(h.bed).room != h.room]
    assert [h.name for h in away] == ["elena"]


def _run(line: np.ndarray, k: int) -> int:
    """Length of the run of True in ``line`` through index ``k``."""
    if not line[k]:
        return 0
    lo, hi = k, k
    while lo > 0 and line[lo - 1]:
        lo -= 1
    while hi < len(line) - 1 and line[hi + 1]:
        hi += 1
    return hi - lo + 1


@pytest.mark.parametrize("name", WORLDS)
def test_door_widths_by_scanline(name):
    lay = generate(name)
    g = lay.grid
    free = g.occupancy == 0
    n_inner = round(INNER_WALL / g.resolution)
    rooms = {r["name"] for r in lay.doc["rooms"]}
    assert len(lay.doors) == len(rooms) - 1  # every room but the hall/corridor has one door
    for d in lay.doors:
        assert 0.8 - 1e-9 <= d.width <= 0.9 + 1e-9 and set(d.rooms) <= rooms
        # the wall's centreline is a cell boundary; the cells either side of it and of the
        # gap's centre: every row (or column) of the wall shows the gap
        ix, iy = (round(v / g.resolution) for v in d.center)
        for k in range(-n_inner // 2, n_inner // 2):
            if d.along == "x":
                run = _run(free[iy + k, :], ix)
            else:
                run = _run(free[:, ix + k], iy)
            assert run * g.resolution == pytest.approx(d.width), (d, k)


@pytest.mark.parametrize("name", WORLDS)
def test_door_widths_by_distance_transform(name):
    """Without the door list: the free cells split in half (0.025 m), each kept when its
    centre is >= r from every occupied half cell's centre (EDT). A gap of w keeps at most
    w / 2 from its jambs, so r = 0.40 m passes doors >= 0.80 m and r = 0.475 m stops every
    door < 0.95 m: the first connects all rooms, the second none."""
    w = load_world(name)
    fine = np.kron(w.grid.occupancy == 0, np.ones((2, 2), bool))
    d = ndimage.distance_transform_edt(fine) * (0.5 * w.grid.resolution)
    iy, ix = np.indices(d.shape)
    xy = (np.stack([ix, iy], axis=-1) + 0.5) * (0.5 * w.grid.resolution)
    room = np.full(d.shape, -1)
    for k, r in enumerate(w.rooms):
        room[(room < 0) & r.contains(xy)] = k

    def rooms_in(mask, structure):
        labels, n = ndimage.label(mask, structure)
        return [set(np.unique(room[labels == j]).tolist()) for j in range(1, n + 1)]

    assert set(range(len(w.rooms))) in rooms_in(d >= 0.40 - 1e-9, None)
    assert all(len(v) == 1 for v in rooms_in(d >= 0.475 - 1e-9, np.ones((3, 3))))
    # the same measure sees a 0.75 m and a 0.95 m gap for what they are
    for width, passes in ((0.75, (False, False)), (0.8, (True, False)), (0.95, (True, True))):
        n = round(width / 0.025)
        wall = np.ones((40, 20 + n + 20), bool)
        wall[18:22, :20] = wall[18:22, 20 + n :] = False
        dd = ndimage.distance_transform_edt(wall) * 0.025
        for r, expect in zip((0.40, 0.475), passes, strict=True):
            labels, _ = ndimage.label(dd >= r - 1e-9)
            assert (labels[2, 20 + n // 2] == labels[-3, 20 + n // 2] != 0) == expect, width


def test_unknown_world_name():
    with pytest.raises(InputError, match="unknown world 'castle'; valid: apartment, nursing_home"):
        generate("castle")
    with pytest.raises(InputError, match="unknown world 'castle'"):
        load_world("castle")

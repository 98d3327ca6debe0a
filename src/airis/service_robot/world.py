"""The world of a CHARMIE chore (paper 03, Ribeiro et al., Secs. 3.1-3.5): a ROS
``map_server`` map and a world YAML naming its rooms, places, objects and people.

The paper's chores run in a domestic house and a nursing home (Secs. 3.1-3.5: groceries
carried from the entrance to a table, a drink brought from the kitchen to a user lying in
bed, patients checked lying / sitting / fallen / missing, groceries stored on shelves, a
table laid); its floor plans are not published, so the shipped ``apartment`` and
``nursing_home`` are our reconstructions (:mod:`airis.service_robot.worlds`). The format
is documented in ``data/service_robot/README.md``; in short, in the map frame (x east,
y north, metres, yaw counter-clockwise from +x in radians):

* ``map``: the map YAML, relative to the world file (read by
  :func:`airis.core.occupancy_grid.read_map`);
* ``rooms``: ``{name, polygon: [[x, y], ...]}``;
* ``places``: ``{name, kind, room, pose: [x, y, yaw], height, footprint?, capacity?}``:
  ``pose`` is where the robot stands to serve the place (facing it), on a free cell;
  ``height`` the surface height [m]; ``footprint`` ``[xmin, ymin, xmax, ymax]`` the
  furniture's rectangle (drawn occupied in the map); ``capacity`` how many objects it holds;
* ``objects``: ``{name, category, place, pose?: [x, y], height?}`` (``height`` defaults to
  the place's; ``pose`` inside the place's footprint);
* ``people``: ``{name, pose: [x, y, yaw], posture, room, patient?, bed?}``, posture one of
  :data:`POSTURES`; a standing or fallen person stands on a free cell, a sitting or lying
  one on a free cell or within the footprint of a bed, sofa or chair; ``bed`` is a
  patient's own bed (a place of kind ``bed``), whether or not they are in it.

:meth:`World.reachable` searches the map inflated by the robot's circumradius (half the
0.54 m across corners of Sec. 2.1.1) with :func:`airis.core.grid_search.grid_search`.

Example:
    >>> w = load_world("apartment")
    >>> w.place("kitchen_table").room, w.room_at([5.0, 1.0]), w.person("grandma").posture
    ('kitchen', 'hall', 'sitting')
    >>> w.reachable("hall_cabinet", "bed")
    True
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy import ndimage

from airis.core.grid_search import grid_search
from airis.core.io import shipped_or_path
from airis.core.occupancy_grid import OccupancyGrid, read_map
from airis.core.yaml_doc import YamlDoc, boolean, check_keys, number, vector
from airis.errors import InputError
from airis.service_robot.omni_base import ACROSS_CORNERS

__all__ = [
    "PLACE_KINDS",
    "POSTURES",
    "ROBOT_RADIUS",
    "WORLDS",
    "Obj",
    "Person",
    "Place",
    "Room",
    "World",
    "WorldError",
    "load_world",
    "point_in_polygon",
    "world_path",
]

#: the shipped worlds (``data/service_robot/<name>.yaml``)
WORLDS: tuple[str, ...] = ("apartment", "nursing_home")
#: a person's posture (Sec. 3.3, Fig. 20)
POSTURES: tuple[str, ...] = ("standing", "sitting", "lying", "fallen")
#: the kinds of place (furniture) a world may hold
PLACE_KINDS: tuple[str, ...] = ("bed", "cabinet", "chair", "counter", "shelf", "sink", "sofa",
                                "table")  # fmt: skip
#: places a person may sit or lie on
SEAT_KINDS: tuple[str, ...] = ("bed", "chair", "sofa")
#: the base's circumradius, half its 0.54 m across corners (Sec. 2.1.1) [m]
ROBOT_RADIUS: float = 0.5 * ACROSS_CORNERS

_TOP_KEYS = ("name", "note", "map", "rooms", "places", "objects", "people")
_SECTIONS = ("rooms", "places", "objects", "people")


class WorldError(ValueError):
    """An inconsistent world built in code: ``section[index]: message`` (the loader turns it
    into an :class:`~airis.errors.InputError` naming the file and line)."""

    def __init__(self, message: str, section: str, index: int):
        self.message, self.section, self.index = message, section, index
        super().__init__(f"{section}[{index}]: {message}")


def _name(v: Any, what: str = "name") -> str:
    if not isinstance(v, str) or not v.strip() or v != v.strip():
        raise ValueError(f"'{what}' must be non-empty text without outer spaces, got {v!r}")
    return v


def _pose(v: Any, sizes: tuple[int, ...] = (3,), what: str = "pose") -> tuple[float, ...]:
    a = np.asarray(v, dtype=float).reshape(-1)
    if a.size not in sizes or not np.all(np.isfinite(a)):
        want = " or ".join(map(str, sizes))
        raise ValueError(f"'{what}' must be {want} finite numbers, got {v!r}")
    return tuple(float(x) for x in a)


def point_in_polygon(polygon: ArrayLike, xy: ArrayLike) -> np.ndarray:
    """Whether points lie inside a polygon (even-odd rule; a point on an edge may fall on
    either side).

    Args:
        polygon: (N, 2) vertices [m].
        xy: (..., 2) points [m].

    Returns:
        (...) bool.

    Example:
        >>> point_in_polygon([[0, 0], [2, 0], [2, 1], [0, 1]], [[1, 0.5], [3, 0.5]]).tolist()
        [True, False]
    """
    poly = np.asarray(polygon, dtype=float)
    p = np.asarray(xy, dtype=float)
    x, y = p[..., 0, None], p[..., 1, None]
    x0, y0 = poly[:, 0], poly[:, 1]
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    straddle = (y0 > y) != (y1 > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_cross = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
    return np.count_nonzero(straddle & (x < x_cross), axis=-1) % 2 == 1


@dataclass(frozen=True, eq=False)
class Room:
    """A room: its ``name`` and ``polygon`` (N, 2) [m] in the map frame."""

    name: str
    polygon: np.ndarray

    def __post_init__(self):
        _name(self.name)
        poly = np.array(self.polygon, dtype=float)
        if poly.ndim != 2 or poly.shape[1] != 2 or len(poly) < 3 or not np.all(np.isfinite(poly)):
            raise ValueError("'polygon' must be a list of >= 3 finite points [x, y]")
        if len(poly) > 3 and np.array_equal(poly[0], poly[-1]):
            poly = poly[:-1]
        from shapely import Polygon

        shape = Polygon(poly)
        if not shape.is_valid or not shape.area > 0:
            raise ValueError("'polygon' must be simple with a non-zero area")
        poly.setflags(write=False)
        object.__setattr__(self, "polygon", poly)

    def contains(self, xy: ArrayLike) -> np.ndarray:
        """Whether points (..., 2) [m] lie in the room."""
        return point_in_polygon(self.polygon, xy)


@dataclass(frozen=True)
class Place:
    """A place the robot serves (a table, shelf, bed, ...).

    Attributes:
        name: unique name.
        kind: one of :data:`PLACE_KINDS`.
        room: the room it is in.
        pose: (x, y, yaw) where the robot stands to serve it, facing it [m, m, rad].
        height: its surface height [m] (>= 0).
        footprint: (xmin, ymin, xmax, ymax) of the furniture [m], or None.
        capacity: how many objects it holds, or None (unlimited).
    """

    name: str
    kind: str
    room: str
    pose: tuple[float, float, float]
    height: float
    footprint: tuple[float, float, float, float] | None = None
    capacity: int | None = None

    def __post_init__(self):
        _name(self.name)
        _name(self.room, "room")
        if self.kind not in PLACE_KINDS:
            raise ValueError(f"'kind' must be one of {', '.join(PLACE_KINDS)}, got {self.kind!r}")
        object.__setattr__(self, "pose", _pose(self.pose))
        h = self.height
        if isinstance(h, bool) or not isinstance(h, int | float) or not 0 <= h < math.inf:
            raise ValueError(f"'height' must be a finite number >= 0 [m], got {h!r}")
        object.__setattr__(self, "height", float(h))
        if self.footprint is not None:
            fp = _pose(self.footprint, (4,), "footprint")
            if not (fp[0] < fp[2] and fp[1] < fp[3]):
                raise ValueError(f"'footprint' needs xmin < xmax and ymin < ymax, got {fp}")
            object.__setattr__(self, "footprint", fp)
        c = self.capacity
        if c is not None and (isinstance(c, bool) or not isinstance(c, int) or c < 0):
            raise ValueError(f"'capacity' must be an integer >= 0, got {c!r}")

    def covers(self, xy: Sequence[float]) -> bool:
        """Whether the point ``xy`` [m] lies on the footprint (edges included)."""
        fp = self.footprint
        return fp is not None and fp[0] <= xy[0] <= fp[2] and fp[1] <= xy[1] <= fp[3]


@dataclass(frozen=True)
class Obj:
    """An object on a place.

    Attributes:
        name: unique name.
        category: its class (``drink``, ``tableware``, ...), free text.
        place: the place it lies on.
        pose: (x, y, yaw) on the place [m, m, rad], or None (anywhere on it).
        height: the height it stands at [m]; None: the place's height.
    """

    name: str
    category: str
    place: str
    pose: tuple[float, float, float] | None = None
    height: float | None = None

    def __post_init__(self):
        _name(self.name)
        _name(self.category, "category")
        _name(self.place, "place")
        if self.pose is not None:
            p = _pose(self.pose, (2, 3))
            object.__setattr__(self, "pose", p if len(p) == 3 else (*p, 0.0))
        h = self.height
        if h is not None:
            if isinstance(h, bool) or not isinstance(h, int | float) or not 0 <= h < math.inf:
                raise ValueError(f"'height' must be a finite number >= 0 [m], got {h!r}")
            object.__setattr__(self, "height", float(h))


@dataclass(frozen=True)
class Person:
    """A person in the world.

    Attributes:
        name: unique name.
        pose: (x, y, yaw) [m, m, rad].
        posture: one of :data:`POSTURES`.
        room: the room they are in.
        patient: whether they are a patient (the check-on-patients chore visits them).
        bed: their own bed (a place of kind ``bed``), or None.
    """

    name: str
    pose: tuple[float, float, float]
    posture: str
    room: str
    patient: bool = False
    bed: str | None = None

    def __post_init__(self):
        _name(self.name)
        _name(self.room, "room")
        object.__setattr__(self, "pose", _pose(self.pose))
        if self.posture not in POSTURES:
            raise ValueError(
                f"'posture' must be one of {', '.join(POSTURES)}, got {self.posture!r}"
            )
        if not isinstance(self.patient, bool):
            raise ValueError(f"'patient' must be true or false, got {self.patient!r}")
        if self.bed is not None:
            _name(self.bed, "bed")


@dataclass(frozen=True, eq=False)
class World:
    """A map and what it holds; consistent by construction (:class:`WorldError` otherwise).

    Attributes:
        name: the world's name.
        grid: the occupancy grid (free 0, occupied 100, unknown -1).
        rooms, places, objects, people: the entries, names unique across all four.
        note: free text (the shipped worlds say they are reconstructions).
        path: the world file it was read from, if any.
    """

    name: str
    grid: OccupancyGrid
    rooms: tuple[Room, ...] = ()
    places: tuple[Place, ...] = ()
    objects: tuple[Obj, ...] = ()
    people: tuple[Person, ...] = ()
    note: str = ""
    path: Path | None = field(default=None, compare=False)

    def __post_init__(self):
        for s in _SECTIONS:
            object.__setattr__(self, s, tuple(getattr(self, s)))
        _check(self)

    # -- lookups -----------------------------------------------------------------------
    def _find(self, section: str, name: str):
        for e in getattr(self, section):
            if e.name == name:
                return e
        valid = ", ".join(e.name for e in getattr(self, section))
        raise InputError(f"unknown {section[:-1]} {name!r}; valid: {valid}", param=section[:-1])

    def room(self, name: str) -> Room:
        """The room called ``name`` (InputError listing the valid names otherwise)."""
        return self._find("rooms", name)

    def place(self, name: str) -> Place:
        """The place called ``name`` (InputError listing the valid names otherwise)."""
        return self._find("places", name)

    def obj(self, name: str) -> Obj:
        """The object called ``name`` (InputError listing the valid names otherwise)."""
        return self._find("objects", name)

    def person(self, name: str) -> Person:
        """The person called ``name`` (InputError listing the valid names otherwise)."""
        return self._find("people", name)

    def room_at(self, xy: ArrayLike) -> str | None:
        """The first room (file order) whose polygon holds the point ``xy`` [m], or None."""
        for r in self.rooms:
            if r.contains(xy):
                return r.name
        return None

    def objects_on(self, place: str) -> tuple[Obj, ...]:
        """The objects lying on ``place``."""
        return tuple(o for o in self.objects if o.place == place)

    # -- free space --------------------------------------------------------------------
    @cached_property
    def clearance_map(self) -> np.ndarray:
        """(H, W) distance [m] from each cell's centre to the nearest non-free (occupied or
        unknown) cell's centre (Euclidean distance transform; 0 on non-free cells; the
        map's edge counts as non-free)."""
        free = np.pad(self.grid.occupancy == 0, 1)
        d = ndimage.distance_transform_edt(free)[1:-1, 1:-1] * self.grid.resolution
        d.setflags(write=False)
        return d

    def free_mask(self, clearance: float = ROBOT_RADIUS) -> np.ndarray:
        """(H, W) bool: cells a disc of radius ``clearance`` [m] centred on the cell centre
        keeps off every non-free cell (the inflated map's free cells): the nearest non-free
        cell centre is more than ``clearance + res / √2`` away (a cell's square reaches
        res / √2 from its centre along the diagonal)."""
        if not 0 <= clearance < math.inf:
            raise InputError(f"must be a finite number >= 0 [m], got {clearance!r}",
                             param="clearance")  # fmt: skip
        return self.clearance_map > clearance + self.grid.resolution / math.sqrt(2.0)

    def random_free_pose(
        self, rng: np.random.Generator, clearance: float = ROBOT_RADIUS, room: str | None = None
    ) -> np.ndarray:
        """A uniformly drawn cell of the inflated map (its centre) and a uniform yaw.

        Args:
            rng: the random generator.
            clearance: the disc radius that must stay off non-free cells [m].
            room: draw only from cells whose centre lies in this room.

        Returns:
            (3,) pose (x, y, yaw) [m, m, rad], yaw in [-π, π).

        Raises:
            InputError: no free cell (in the room) with this clearance, or an unknown room.
        """
        mask = self.free_mask(clearance)
        iy, ix = np.nonzero(mask)
        xy = self.grid.cell_center(np.stack([ix, iy], axis=1))
        if room is not None:
            keep = self.room(room).contains(xy)
            xy = xy[keep]
        if len(xy) == 0:
            where = "" if room is None else f" in room {room!r}"
            raise InputError(f"no free cell{where} with clearance {clearance:g} m",
                             param="clearance")  # fmt: skip
        k = rng.integers(len(xy))
        return np.array([xy[k, 0], xy[k, 1], rng.uniform(-math.pi, math.pi)])

    def _cell_of(self, a) -> tuple[int, int]:
        xy = self._xy(a)
        ij = self.grid.world_to_cell(xy)
        if not self.grid.inside(ij):
            raise InputError(f"{a!r} lies outside the map", param="xy")
        return int(ij[0]), int(ij[1])

    def _xy(self, a) -> np.ndarray:
        if isinstance(a, str):
            for section in ("places", "people"):
                for e in getattr(self, section):
                    if e.name == a:
                        return np.asarray(e.pose[:2])
            raise InputError(f"unknown place or person {a!r}", param="xy")
        return np.asarray(a, dtype=float).reshape(-1)[:2]

    def reachable(self, a, b, clearance: float = ROBOT_RADIUS) -> bool:
        """Whether the robot can drive from ``a`` to ``b`` on the map inflated by
        ``clearance`` (8-connected A* of :func:`airis.core.grid_search.grid_search`).

        Args:
            a, b: place or person names, or points (x, y) [m].
            clearance: the inflation radius [m] (default: the base's circumradius).

        Returns:
            False also when ``a`` or ``b`` is itself too close to an obstacle.
        """
        mask = self.free_mask(clearance)
        ca, cb = self._cell_of(a), self._cell_of(b)
        if not (mask[ca[1], ca[0]] and mask[cb[1], cb[0]]):
            return False
        costs = np.where(mask, 0, 254).astype(np.uint8)
        r = grid_search(costs, ca, cb, move_cost=1.0, connectivity=8, heuristic_weight=1.0)
        return bool(r.found)


def _check(w: World) -> None:
    """Raise :class:`WorldError` at the first inconsistency of ``w``."""
    g = w.grid
    sx, sy = g.size_xy
    ox, oy = g.origin[0], g.origin[1]
    seen: dict[str, str] = {}
    for s in _SECTIONS:
        for i, e in enumerate(getattr(w, s)):
            if e.name in seen:
                raise WorldError(f"name {e.name!r} is already used by one of the {seen[e.name]}",
                                 s, i)  # fmt: skip
            seen[e.name] = s
    rooms = {r.name: r for r in w.rooms}
    places = {p.name: p for p in w.places}
    for i, r in enumerate(w.rooms):
        lo, hi = r.polygon.min(axis=0), r.polygon.max(axis=0)
        if (
            lo[0] < ox - 1e-9
            or lo[1] < oy - 1e-9
            or hi[0] > ox + sx + 1e-9
            or hi[1] > oy + sy + 1e-9
        ):
            raise WorldError(f"room {r.name!r} leaves the map [{ox:g}, {oy:g}, {ox + sx:g}, "
                             f"{oy + sy:g}] (size mismatch)", "rooms", i)  # fmt: skip

    bounds = f"[{ox:g}, {oy:g}, {ox + sx:g}, {oy + sy:g}]"

    def cell(xy, section, i, what):
        ij = g.world_to_cell(xy[:2])
        if not g.inside(ij):
            msg = f"{what} [{xy[0]:g}, {xy[1]:g}] lies outside the map {bounds} (size mismatch)"
            raise WorldError(msg, section, i)
        return int(g.occupancy[ij[1], ij[0]])

    def in_room(e, section, i):
        if e.room not in rooms:
            raise WorldError(f"unknown room {e.room!r}; valid: {', '.join(rooms)}", section, i)
        if not rooms[e.room].contains(e.pose[:2]):
            raise WorldError(f"pose [{e.pose[0]:g}, {e.pose[1]:g}] lies outside room "
                             f"{e.room!r}", section, i)  # fmt: skip

    for i, p in enumerate(w.places):
        if cell(p.pose, "places", i, "pose") != 0:
            raise WorldError(f"pose [{p.pose[0]:g}, {p.pose[1]:g}] lies in a wall or an "
                             "obstacle (not a free cell)", "places", i)  # fmt: skip
        in_room(p, "places", i)
        if p.footprint is not None:
            cell(p.footprint[:2], "places", i, "footprint corner")
            cell(np.asarray(p.footprint[2:]) - 1e-9, "places", i, "footprint corner")
    count: dict[str, int] = {}
    for i, o in enumerate(w.objects):
        if o.place not in places:
            raise WorldError(f"unknown place {o.place!r}; valid: {', '.join(places)}",
                             "objects", i)  # fmt: skip
        p = places[o.place]
        if o.pose is not None and p.footprint is not None and not p.covers(o.pose):
            raise WorldError(f"pose [{o.pose[0]:g}, {o.pose[1]:g}] lies off the footprint of "
                             f"{p.name!r}", "objects", i)  # fmt: skip
        count[o.place] = count.get(o.place, 0) + 1
        if p.capacity is not None and count[o.place] > p.capacity:
            raise WorldError(f"place {p.name!r} holds at most {p.capacity} objects", "objects", i)
    for i, h in enumerate(w.people):
        v = cell(h.pose, "people", i, "pose")
        seated = h.posture in ("sitting", "lying") and any(
            p.kind in SEAT_KINDS and p.covers(h.pose) for p in w.places
        )
        if v != 0 and not seated:
            need = "a free cell"
            if h.posture in ("sitting", "lying"):
                need += " or a bed, sofa or chair footprint"
            msg = f"pose [{h.pose[0]:g}, {h.pose[1]:g}] lies in a wall or an obstacle"
            raise WorldError(f"{msg} (a {h.posture} person needs {need})", "people", i)
        in_room(h, "people", i)
        if h.bed is not None and (h.bed not in places or places[h.bed].kind != "bed"):
            beds = ", ".join(p.name for p in w.places if p.kind == "bed") or "none"
            raise WorldError(f"bed {h.bed!r} is not a place of kind bed; beds: {beds}",
                             "people", i)  # fmt: skip


# -- the YAML loader ------------------------------------------------------------------------


def world_path(name_or_path: str | Path) -> Path:
    """The YAML of a shipped world (:data:`WORLDS`) or a user's world file."""
    return shipped_or_path(name_or_path, WORLDS, "service_robot", "world")


def _text(entry: dict, key: str, default: str | None = None) -> str:
    if key not in entry:
        if default is not None:
            return default
        raise ValueError(f"missing '{key}'")
    return _name(entry[key], key)


def _room(e) -> Room:
    check_keys(e, ("name", "polygon"))
    name = _text(e, "name")
    v = e.get("polygon")
    if not isinstance(v, list) or len(v) < 3:
        raise ValueError("'polygon' must be a list of >= 3 points [x, y]")
    for j, p in enumerate(v):
        ok = isinstance(p, list) and len(p) == 2
        if not (ok and all(not isinstance(x, bool) and isinstance(x, int | float) for x in p)):
            raise ValueError(f"polygon[{j}] must be [x, y] numbers, got {p!r}")
    return Room(name, np.array(v, dtype=float))


def _place(e) -> Place:
    check_keys(e, ("name", "kind", "room", "pose", "height", "footprint", "capacity"))
    fp = tuple(vector(e, "footprint", (4,))) if "footprint" in e else None
    return Place(_text(e, "name"), _text(e, "kind"), _text(e, "room"),
                 tuple(vector(e, "pose", (3,))), number(e, "height"), fp,
                 e.get("capacity"))  # fmt: skip


def _obj(e) -> Obj:
    check_keys(e, ("name", "category", "place", "pose", "height"))
    pose = tuple(vector(e, "pose", (2, 3))) if "pose" in e else None
    height = number(e, "height") if "height" in e else None
    return Obj(_text(e, "name"), _text(e, "category"), _text(e, "place"), pose, height)


def _person(e) -> Person:
    check_keys(e, ("name", "pose", "posture", "room", "patient", "bed"))
    bed = _text(e, "bed") if "bed" in e else None
    return Person(_text(e, "name"), tuple(vector(e, "pose", (3,))), _text(e, "posture"),
                  _text(e, "room"), boolean(e, "patient", False), bed)  # fmt: skip


_PARSERS = {"rooms": _room, "places": _place, "objects": _obj, "people": _person}


def _is_map_yaml(path: Path) -> bool:
    """Whether ``path`` reads as a map_server YAML (an ``image:`` key, no ``map:``)."""
    import re

    try:
        text = path.read_text(errors="replace")
    except OSError:
        return False  # YamlDoc reports it
    return bool(re.search(r"^image\s*:", text, re.M)) and not re.search(r"^map\s*:", text, re.M)


def load_world(name_or_path: str | Path) -> World:
    """Load a shipped world by name (:data:`WORLDS`) or a world YAML and its map; a ROS
    map_server YAML (``image:``, ``resolution:``, ...) gives a world with only that map.

    Raises:
        InputError: one line naming the world file, the entry and its line: unreadable or
            invalid YAML, an unknown key, a missing or malformed map (its path in the
            message), a bad posture or kind, an unknown room / place / bed, a duplicate
            name, a place or person in a wall or outside the map or its room.
    """
    path = world_path(name_or_path)
    if _is_map_yaml(path):  # a bare ROS map_server YAML: a world with only its map
        return World(path.stem, read_map(path), note="a ROS map without rooms or places",
                     path=path)  # fmt: skip
    d = YamlDoc(path, _TOP_KEYS, what="a world")
    doc = d.data
    try:
        name = _text(doc, "name", path.stem)
        note = doc.get("note", "")
        if not isinstance(note, str):
            raise ValueError(f"'note' must be text, got {note!r}")
    except ValueError as exc:
        raise d.error(str(exc), "name" if "name" in str(exc) else "note") from None
    m = doc.get("map")
    if not isinstance(m, str) or not m.strip():
        raise d.error(f"'map' must name the map YAML (relative to this file), got {m!r}", "map")
    map_path = Path(m) if Path(m).is_absolute() else path.parent / m
    try:
        grid = read_map(map_path)
    except InputError as exc:
        raise d.error(f"map: {exc}", "map") from None
    parts: dict[str, tuple] = {}
    for s in _SECTIONS:
        items = doc.get(s)
        if items is None:
            parts[s] = ()
            continue
        if not isinstance(items, list):
            raise d.error(f"'{s}' must be a list", s)
        out = []
        for i, e in enumerate(items):
            try:
                out.append(_PARSERS[s](e))
            except ValueError as exc:
                raise d.error(f"{s}[{i}]: {exc}", s, i) from None
        parts[s] = tuple(out)
    try:
        return World(name, grid, note=note, path=path, **parts)
    except WorldError as exc:
        raise d.error(str(exc), exc.section, exc.index) from None

"""Planar polygon maps of paper 06 (Kang, Choi & Jung 2021, Sec. 4): the type, its file
format and the shipped maps.

A :class:`PolygonMap` is a rectangle of free space with polygonal obstacles, a start and a
goal. The paper's four 600×600 px maps exist only as figures (ERRATA 06), so the shipped
``map1`` ... ``map4`` in ``airis/data/planning`` are reconstructions with the described
character; circles are 50-gons, as in the paper's Map 3. Collision checks against a map:
:mod:`airis.planning.collision`.

File format (YAML, or JSON, which the same loader reads)::

    name: map3                       # optional
    bounds: [0, 0, 600, 600]         # xmin, ymin, xmax, ymax
    start: [30, 30]
    goal: [570, 570]
    obstacles:
      - [[100, 100], [200, 100], [200, 200], [100, 200]]   # vertices, either orientation
      - {circle: [300, 300], radius: 40}                    # becomes a 50-gon

Obstacles must be simple polygons: a self-intersecting one (a bowtie) is refused with
the point where its edges cross.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from airis.core.io import data_path, parse_errors, read_text
from airis.core.results import atomic_write
from airis.errors import InputError

#: number of vertices of a circle obstacle (the paper's Map 3 uses 50-gons)
CIRCLE_VERTICES = 50
#: names of the shipped maps (``resolve_map``)
MAP_NAMES = ("map1", "map2", "map3", "map4")
#: suffixes of map files (a missing file with one is reported as a missing file)
MAP_SUFFIXES = (".yaml", ".yml", ".json")

_KEYS = {"bounds", "obstacles", "start", "goal", "name", "description"}
_REQUIRED = ("bounds", "obstacles", "start", "goal")


def circle_polygon(center: Iterable[float], radius: float, n: int = CIRCLE_VERTICES) -> np.ndarray:
    """The regular ``n``-gon inscribed in a circle, counter-clockwise.

    Args:
        center: circle centre ``(x, y)``.
        radius: circle radius (> 0), in map units.
        n: number of vertices (>= 3).

    Returns:
        ``(n, 2)`` vertices, the first at angle 0.
    """
    c = np.asarray(center, dtype=float).reshape(2)
    if not radius > 0 or n < 3:
        raise ValueError(f"need radius > 0 and n >= 3, got radius={radius}, n={n}")
    a = np.linspace(0.0, 2.0 * math.pi, n, endpoint=False)
    return c + radius * np.stack([np.cos(a), np.sin(a)], axis=1)


def _signed_area(p: np.ndarray) -> float:
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _normalize_polygon(vertices: Any) -> np.ndarray:
    """Float ``(k, 2)`` CCW vertices with closing and repeated vertices dropped.

    Raises:
        ValueError: with a short message when the polygon is malformed.
    """
    try:
        p = np.asarray(vertices, dtype=float)
    except (TypeError, ValueError):
        raise ValueError("vertices must be numbers [[x, y], ...]") from None
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"vertices must be a list of [x, y] pairs, got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("vertices must be finite")
    keep = np.ones(len(p), dtype=bool)
    keep[1:] = np.any(p[1:] != p[:-1], axis=1)
    p = p[keep]
    if len(p) > 1 and np.all(p[-1] == p[0]):
        p = p[:-1]
    if len(p) < 3:
        raise ValueError(f"a polygon needs at least 3 distinct vertices, got {len(p)}")
    import shapely

    area = _signed_area(p)
    d = p[1:] - p[0]
    if np.all(d[:, 0] * d[0, 1] - d[:, 1] * d[0, 0] == 0.0):
        raise ValueError("polygon has zero area (all vertices on one line)")
    poly = shapely.Polygon(p)
    if area == 0.0 or not poly.is_valid:
        raise ValueError(f"polygon is not simple: {_invalid_reason(poly)}")
    if area < 0:
        p = p[::-1]
    return np.ascontiguousarray(p)


def _invalid_reason(poly) -> str:
    """Why shapely finds ``poly`` invalid, in words (``Self-intersection[5 5]`` → its
    edges cross at (5, 5))."""
    import re

    import shapely

    reason = shapely.is_valid_reason(poly)
    m = re.fullmatch(r"(?:Ring )?Self-intersection\[(\S+) (\S+)\]", reason)
    if m:
        x, y = (float(v) for v in m.groups())
        return f"it self-intersects at ({x:g}, {y:g})"
    return reason


def _point(value: Any, what: str) -> np.ndarray:
    try:
        p = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be [x, y] numbers") from None
    if p.shape != (2,) or not np.all(np.isfinite(p)):
        raise ValueError(f"{what} must be a finite [x, y] pair, got {value!r}")
    return p


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class PolygonMap:
    """A rectangular 2-D workspace with polygonal obstacles, a start and a goal.

    Attributes:
        bounds: ``(xmin, ymin, xmax, ymax)`` of the free rectangle [map units, px].
        obstacles: polygons, each ``(k, 2)`` counter-clockwise without a repeated closing
            vertex (inputs in either orientation, or closed, are normalized).
        start: ``(2,)`` start position.
        goal: ``(2,)`` goal position.
        name: label.

    Raises:
        ValueError: malformed values, a non-simple or zero-area polygon, or a start/goal
            outside the bounds or inside/on an obstacle (``load_map`` turns these into
            :class:`~airis.errors.InputError` naming the file).
    """

    bounds: tuple[float, float, float, float]
    obstacles: tuple[np.ndarray, ...]
    start: np.ndarray
    goal: np.ndarray
    name: str = ""

    def __post_init__(self) -> None:
        b = np.asarray(self.bounds, dtype=float).reshape(-1)
        if b.shape != (4,) or not np.all(np.isfinite(b)) or not (b[0] < b[2] and b[1] < b[3]):
            raise ValueError(
                f"bounds must be [xmin, ymin, xmax, ymax] with xmin < xmax, "
                f"ymin < ymax, got {self.bounds!r}"
            )
        object.__setattr__(self, "bounds", tuple(float(v) for v in b))
        polys = []
        for i, o in enumerate(self.obstacles):
            try:
                polys.append(_readonly(_normalize_polygon(o)))
            except ValueError as exc:
                raise ValueError(f"obstacles[{i}]: {exc}") from None
        object.__setattr__(self, "obstacles", tuple(polys))
        for what in ("start", "goal"):
            p = _point(getattr(self, what), what)
            if not (b[0] <= p[0] <= b[2] and b[1] <= p[1] <= b[3]):
                raise ValueError(f"{what} {p.tolist()} is outside the bounds {list(self.bounds)}")
            i = self._obstacle_containing(p, polys)
            if i is not None:
                raise ValueError(f"{what} {p.tolist()} is inside or on obstacles[{i}]")
            object.__setattr__(self, what, _readonly(p))
        object.__setattr__(self, "name", str(self.name))

    @staticmethod
    def _obstacle_containing(p: np.ndarray, polys: list[np.ndarray]) -> int | None:
        import shapely

        pt = shapely.Point(p)
        for i, poly in enumerate(polys):
            if shapely.Polygon(poly).intersects(pt):
                return i
        return None

    @property
    def n_edges(self) -> int:
        """Total number of obstacle edges."""
        return int(sum(len(o) for o in self.obstacles))

    def to_dict(self) -> dict:
        """Plain-type form (the file format, circles written as their polygons)."""
        return {
            "name": self.name,
            "bounds": list(self.bounds),
            "start": self.start.tolist(),
            "goal": self.goal.tolist(),
            "obstacles": [o.tolist() for o in self.obstacles],
        }


# --------------------------------------------------------------------------- file I/O


def _line_of(node: yaml.Node | None, *keys: str | int) -> int | None:
    """1-based line of the YAML node at ``keys`` (deepest one found)."""
    line = None if node is None else node.start_mark.line + 1
    for key in keys:
        nxt = None
        if isinstance(node, yaml.MappingNode):
            for k, v in node.value:
                if isinstance(k, yaml.ScalarNode) and k.value == key:
                    nxt = v
                    break
        elif isinstance(node, yaml.SequenceNode) and isinstance(key, int):
            if 0 <= key < len(node.value):
                nxt = node.value[key]
        if nxt is None:
            break
        node = nxt
        line = node.start_mark.line + 1
    return line


def _obstacle_from_entry(entry: Any) -> np.ndarray:
    if isinstance(entry, dict):
        extra = set(entry) - {"circle", "radius", "name"}
        if extra:
            raise ValueError(f"unknown field(s) {sorted(extra)}; valid: circle, radius, name")
        if "circle" not in entry or "radius" not in entry:
            raise ValueError("a circle needs 'circle: [cx, cy]' and 'radius: r'")
        center = _point(entry["circle"], "circle")
        r = entry["radius"]
        if (
            isinstance(r, bool)
            or not isinstance(r, int | float)
            or not (r > 0 and math.isfinite(r))
        ):
            raise ValueError(f"radius must be a positive number, got {r!r}")
        return circle_polygon(center, float(r))
    if not isinstance(entry, list):
        raise ValueError("an obstacle must be a list of [x, y] vertices or {circle, radius}")
    return _normalize_polygon(entry)


def load_map(path: str | Path) -> PolygonMap:
    """Read a map file (YAML or JSON, see the module docstring).

    Raises:
        InputError: unreadable file, malformed YAML, unknown or missing keys, wrong shapes,
            degenerate or non-simple polygons, start/goal outside the bounds or in an
            obstacle; the message names the file and, where known, the line.
    """
    path = Path(path)
    text = read_text(path)
    with parse_errors(path, "YAML"):  # anything else the parser raises: one line too
        try:
            doc = yaml.safe_load(text)
            root = yaml.compose(text, Loader=yaml.SafeLoader)
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            raise InputError(
                f"invalid YAML: {getattr(exc, 'problem', None) or exc}",
                path=path,
                line=None if mark is None else mark.line + 1,
            ) from None
    if not isinstance(doc, dict):
        raise InputError(
            "a map file must be a mapping with keys 'bounds', 'obstacles', 'start', 'goal'",
            path=path,
        )
    if isinstance(root, yaml.MappingNode):
        seen: set[str] = set()
        for k, _ in root.value:
            if k.value in seen:
                raise InputError(
                    f"duplicate key {k.value!r}", path=path, line=k.start_mark.line + 1
                )
            seen.add(k.value)
    unknown = set(doc) - _KEYS
    if unknown:
        key = sorted(map(str, unknown))[0]
        raise InputError(
            f"unknown key(s) {sorted(map(str, unknown))}; valid: {', '.join(sorted(_KEYS))}",
            path=path,
            line=_line_of(root, key),
        )
    missing = [k for k in _REQUIRED if k not in doc]
    if missing:
        raise InputError(f"missing key(s) {missing}", path=path)
    try:
        bounds = np.asarray(doc["bounds"], dtype=float).reshape(-1)
        if bounds.shape != (4,):
            raise ValueError
        start = _point(doc["start"], "start")
        goal = _point(doc["goal"], "goal")
    except (TypeError, ValueError) as exc:
        msg = str(exc) or "bounds must be [xmin, ymin, xmax, ymax]"
        key = "bounds" if "start" not in msg and "goal" not in msg else msg.split()[0]
        raise InputError(msg, path=path, line=_line_of(root, key)) from None
    entries = doc["obstacles"] if doc["obstacles"] is not None else []
    if not isinstance(entries, list):
        raise InputError("'obstacles' must be a list", path=path, line=_line_of(root, "obstacles"))
    polys = []
    for i, e in enumerate(entries):
        try:
            polys.append(_obstacle_from_entry(e))
        except (TypeError, ValueError) as exc:
            raise InputError(
                f"obstacles[{i}]: {exc}", path=path, line=_line_of(root, "obstacles", i)
            ) from None
    try:
        return PolygonMap(
            bounds=tuple(bounds.tolist()),
            obstacles=tuple(polys),
            start=start,
            goal=goal,
            name=str(doc.get("name") or path.stem),
        )
    except ValueError as exc:
        msg = str(exc)
        first = msg.split()[0] if msg else ""
        line = _line_of(root, first) if first in ("start", "goal") else _line_of(root, "bounds")
        raise InputError(msg, path=path, line=line) from None


def dump_map(m: PolygonMap, path: str | Path) -> Path:
    """Write ``m`` as a YAML map file atomically (circles are written as polygons)."""
    path = Path(path)
    d = m.to_dict()
    with atomic_write(path) as fh:
        yaml.safe_dump(d, fh, sort_keys=False, default_flow_style=None)
    return path


def resolve_map(name_or_path: str | Path) -> PolygonMap:
    """A shipped map by name (``map1`` ... ``map4``) or a map file by path.

    Raises:
        InputError: an unknown name, or a file that cannot be read or is malformed.
    """
    s = str(name_or_path)
    if s.lower() in MAP_NAMES:
        return load_map(data_path("planning", f"{s.lower()}.yaml"))
    p = Path(s)
    if not p.exists() and p.suffix.lower() not in MAP_SUFFIXES:
        raise InputError(
            f"unknown map {s!r}; choose one of {', '.join(MAP_NAMES)} or a .yaml/.json file",
            param="map",
        )
    return load_map(p)

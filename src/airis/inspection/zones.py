"""The zones file of paper 02 (Engemann et al., Sec. 2.1): the polygons of the zone layers
(Eqs. 1-2's neighbours in Fig. 3c), the human heatmap and a 2-D lidar scan.

A zones YAML holds, in the map frame (x east, y north, metres):

* ``corridor``, ``restricted``, ``station``, ``prohibition``: lists of polygons, each
  ``[[x, y], ...]`` with >= 3 finite vertices, simple and of non-zero area (a closing vertex
  equal to the first is dropped). The layers are drawn in this order, later ones over
  earlier ones (``ZONE_KINDS``);
* optional ``humans: {image: FILE.pgm}``: the workspace monitoring system's confidence
  heatmap with the map's geometry (same cells, PGM top row = highest y), confidence =
  value / maxval (byte / 255), path relative to the YAML (read by
  :func:`airis.core.occupancy_grid.read_pgm`);
* optional ``scan: {origin: [x, y], points: [[x, y], ...]}``: 2-D lidar hits and the
  sensor position (Eq. 2's M_Lidar).

Example:
    >>> import tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "z.yaml"
    >>> _ = f.write_text("corridor: [[[0, 0], [4, 0], [4, 2], [0, 2]]]\\n")
    >>> z = read_zones(f)
    >>> len(z.corridor), z.kind_at([[1, 1], [5, 5]])
    (1, ('corridor', ''))
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from airis.core.occupancy_grid import read_pgm
from airis.core.yaml_doc import YamlDoc, check_keys, entries, vector
from airis.errors import InputError

__all__ = ["ZONE_KINDS", "Scan", "Zones", "parse_polygon", "parse_zones", "read_zones"]

#: the zone layers in drawing order (later layers overwrite earlier ones)
ZONE_KINDS: tuple[str, ...] = ("corridor", "restricted", "station", "prohibition")
_TOP_KEYS = (*ZONE_KINDS, "humans", "scan")


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class Scan:
    """A 2-D lidar scan in the map frame: sensor ``origin`` (2,) and hit ``points`` (N, 2) [m]."""

    origin: np.ndarray
    points: np.ndarray

    def __post_init__(self) -> None:
        o = np.asarray(self.origin, dtype=float).reshape(-1)
        p = np.asarray(self.points, dtype=float).reshape(-1, 2)
        if o.shape != (2,) or not np.all(np.isfinite(o)) or not np.all(np.isfinite(p)):
            raise ValueError("scan origin and points must be finite [x, y]")
        object.__setattr__(self, "origin", _readonly(o))
        object.__setattr__(self, "points", _readonly(p))


@dataclass(frozen=True, eq=False)
class Zones:
    """The zone polygons (each (N, 2) [m]), the human heatmap and the scan of one map.

    Attributes:
        corridor, restricted, station, prohibition: the polygons of each zone layer.
        humans: (H, W) confidence in [0, 1], rows y-up (row 0 = lowest y), or None.
        scan: the lidar scan, or None.
        path: the file they were read from, if any.
    """

    corridor: tuple[np.ndarray, ...] = ()
    restricted: tuple[np.ndarray, ...] = ()
    station: tuple[np.ndarray, ...] = ()
    prohibition: tuple[np.ndarray, ...] = ()
    humans: np.ndarray | None = None
    scan: Scan | None = None
    path: Path | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        for kind in ZONE_KINDS:
            polys = []
            for i, poly in enumerate(getattr(self, kind)):
                try:
                    polys.append(_readonly(parse_polygon(np.asarray(poly, dtype=float).tolist())))
                except ValueError as exc:
                    raise ValueError(f"{kind}[{i}]: {exc}") from None
            object.__setattr__(self, kind, tuple(polys))
        if self.humans is not None:
            h = np.asarray(self.humans, dtype=float)
            if h.ndim != 2 or not np.all((h >= 0) & (h <= 1)):
                raise ValueError("humans must be an (H, W) array of confidences in [0, 1]")
            object.__setattr__(self, "humans", _readonly(h))

    def kind_at(self, xy: ArrayLike) -> tuple[str, ...]:
        """The zone drawn last at each point (``ZONE_KINDS`` order), ``""`` where none.

        Args:
            xy: (N, 2) or (2,) positions [m]; a point on a polygon's edge is outside it.
        """
        from shapely import Polygon, contains_xy

        p = np.asarray(xy, dtype=float).reshape(-1, 2)
        out = np.full(len(p), "", dtype=object)
        for kind in ZONE_KINDS:
            for poly in getattr(self, kind):
                out[contains_xy(Polygon(poly), p[:, 0], p[:, 1])] = kind
        return tuple(str(k) for k in out)


def parse_polygon(v: Any) -> np.ndarray:
    """A polygon entry ``[[x, y], ...]`` as an (N, 2) array [m].

    Raises:
        ValueError: not a list of >= 3 finite [x, y] pairs, self-intersecting or of zero area.
    """
    if not isinstance(v, list) or len(v) < 3:
        raise ValueError("a polygon must be a list of >= 3 points [x, y]")
    rows = []
    for j, p in enumerate(v):
        ok = isinstance(p, list | tuple) and len(p) == 2
        ok = ok and all(not isinstance(x, bool) and isinstance(x, int | float) for x in p)
        if not ok or not all(math.isfinite(x) for x in p):
            raise ValueError(f"point {j} must be [x, y] finite numbers, got {p!r}")
        rows.append([float(p[0]), float(p[1])])
    if len(rows) > 3 and rows[-1] == rows[0]:
        rows.pop()
    if len(rows) < 3:
        raise ValueError("a polygon must have >= 3 distinct vertices")
    pts = np.array(rows)
    if np.linalg.matrix_rank(pts - pts[0], tol=1e-12) < 2:
        raise ValueError("the polygon has zero area")
    from shapely import Polygon
    from shapely.validation import explain_validity

    shape = Polygon(rows)
    if not shape.is_valid:
        why = explain_validity(shape).split("[")[0].strip().lower()
        raise ValueError(f"the polygon is not simple ({why})")
    if not shape.area > 0:
        raise ValueError("the polygon has zero area")
    return pts


def parse_zones(d: YamlDoc, grid=None) -> Zones:
    """The zone sections of a parsed YAML document (a zones file or a hall file).

    Args:
        d: the parsed document.
        grid: the map (an ``OccupancyGrid``); the heatmap must match its size.

    Raises:
        InputError: one line naming the file, the entry and its line.
    """
    doc = d.data
    polys: dict[str, tuple[np.ndarray, ...]] = {}
    for kind in ZONE_KINDS:
        polys[kind] = entries(doc, d, kind, parse_polygon)
    humans = None
    if doc.get("humans") is not None:
        try:
            h = check_keys(doc["humans"], ("image",))
            if not isinstance(h.get("image"), str) or not h["image"].strip():
                raise ValueError("missing 'image' (a PGM heatmap file)")
        except ValueError as exc:
            raise d.error(f"humans: {exc}", "humans") from None
        image = Path(h["image"])
        if not image.is_absolute():
            image = d.path.parent / image
        try:
            pixels, maxval = read_pgm(image)
        except InputError as exc:
            raise d.error(f"humans: {image}: {exc.message}", "humans") from None
        humans = pixels[::-1].astype(float) / maxval  # PGM top row = highest y
        if grid is not None and humans.shape != tuple(grid.occupancy.shape):
            (hh, hw), (gh, gw) = humans.shape, grid.occupancy.shape
            raise d.error(f"humans: the heatmap is {hw} x {hh} cells, the map {gw} x {gh}",
                          "humans")  # fmt: skip
    scan = None
    if doc.get("scan") is not None:
        try:
            sc = check_keys(doc["scan"], ("origin", "points"))
            origin = vector(sc, "origin", (2,))
            pts = sc.get("points")
            if not isinstance(pts, list):
                raise ValueError("'points' must be a list of [x, y]")
            rows = []
            for j, p in enumerate(pts):
                ok = isinstance(p, list) and len(p) == 2
                ok = ok and all(not isinstance(x, bool) and isinstance(x, int | float) for x in p)
                if not ok or not all(math.isfinite(x) for x in p):
                    raise ValueError(f"points[{j}] must be [x, y] finite numbers, got {p!r}")
                rows.append(p)
            scan = Scan(origin, np.array(rows, dtype=float).reshape(-1, 2))
        except ValueError as exc:
            raise d.error(f"scan: {exc}", "scan") from None
    return Zones(**polys, humans=humans, scan=scan, path=d.path)


def read_zones(path: str | Path, grid=None) -> Zones:
    """Read a zones YAML (see the module docstring).

    Args:
        path: the zones file.
        grid: the map (an ``OccupancyGrid``); when given, the heatmap must match its size.

    Raises:
        InputError: unreadable file, invalid YAML, an unknown key, a bad polygon, a missing
            or malformed heatmap, a heatmap of another size than the map, a bad scan -- one
            line naming the file, the entry and its line.
    """
    d = YamlDoc(path, _TOP_KEYS, what="a zones file")
    return parse_zones(d, grid)

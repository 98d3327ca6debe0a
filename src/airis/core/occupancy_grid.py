"""Occupancy grids and the ROS ``map_server`` map format (YAML + PGM): the a-priori map G of
paper 02 (Engemann et al., Sec. 2.1), read by the static layer (Eq. 1), and the master
costmap written back in the same format.

Frame: the map frame is x east, y north (y-up), metres. ``occupancy[iy, ix]`` holds cell
(ix, iy), spanning ``origin + [ix, ix+1)·res × [iy, iy+1)·res``; row ``iy = 0`` is the lowest
y, so a PGM file's top row is array row ``H - 1`` (as ``map_server`` loads it).

Reading follows ROS 1 ``map_server`` (``image_loader.cpp``): with the pixel value ``x``
scaled to 0..255 by the file's ``maxval`` and ``negate`` applied first (``x → 255 - x``),
``p = (255 - x) / 255``; ``p > occupied_thresh`` → 100, ``p < free_thresh`` → 0, else -1
(``trinary``, the default) or ``1 + floor(98 · (p - free) / (occ - free))`` (``scale``).
``raw`` keeps the value itself (0..100; any other value becomes -1, unknown, as in
nav2's ``map_io``). Writing follows ``map_saver``: free (0..25) → 254, occupied (>= 65) → 0,
anything else → 205, with ``negate: 0, occupied_thresh: 0.65, free_thresh: 0.196``.
:func:`write_costmap` writes a costmap (byte = cost) with ``mode: raw``.

Example:
    >>> g = grid_from_rectangles((2.0, 1.0), 0.5, [(0.0, 0.0, 0.5, 1.0)])
    >>> g.shape, int(g.occupancy[0, 0]), int(g.occupancy[0, 1])
    ((2, 4), 100, 0)
    >>> g.world_to_cell([0.6, 0.9]).tolist(), g.cell_center([1, 1]).tolist()
    ([1, 1], [0.75, 0.75])
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np
import yaml
from numpy.typing import ArrayLike

from airis.core.checks import MAX_CELLS
from airis.core.io import parse_errors, read_bytes, read_text
from airis.core.results import atomic_write
from airis.errors import InputError

__all__ = [
    "CostmapFile",
    "OccupancyGrid",
    "grid_from_rectangles",
    "read_costmap",
    "read_map",
    "read_pgm",
    "write_costmap",
    "write_map",
]

MODES = ("trinary", "scale", "raw")
#: map_saver's pixel values and the thresholds it writes next to them
SAVER_FREE, SAVER_OCCUPIED, SAVER_UNKNOWN = 254, 0, 205
SAVER_FREE_MAX, SAVER_OCCUPIED_MIN = 25, 65
SAVER_OCCUPIED_THRESH, SAVER_FREE_THRESH = 0.65, 0.196


@dataclass(frozen=True)
class OccupancyGrid:
    """An occupancy grid in the map frame (y-up).

    Attributes:
        occupancy: (H, W) int8, ``occupancy[iy, ix]``, row 0 the lowest y: -1 unknown,
            0 free, 100 occupied, 1..99 partly occupied (``scale`` mode).
        resolution: cell size [m/cell].
        origin: (x, y, yaw) of cell (0, 0)'s lower-left corner [m, m, rad]; yaw must be 0.
    """

    occupancy: np.ndarray
    resolution: float
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self):
        occ = np.asarray(self.occupancy)
        if occ.ndim != 2 or occ.shape[0] == 0 or occ.shape[1] == 0:
            raise ValueError(f"occupancy must be a non-empty 2-D array, got shape {occ.shape}")
        if occ.dtype != np.int8:
            if occ.size and (occ.min() < -1 or occ.max() > 100):
                raise ValueError("occupancy values must be in -1..100")
            occ = occ.astype(np.int8)
        object.__setattr__(self, "occupancy", occ)
        res = self.resolution
        if isinstance(res, bool) or not isinstance(res, int | float) or not res > 0:
            raise InputError(f"must be a positive number, got {res!r}", param="resolution")
        if not math.isfinite(res):
            raise InputError(f"must be finite, got {res!r}", param="resolution")
        object.__setattr__(self, "resolution", float(res))
        origin = _origin(self.origin)
        object.__setattr__(self, "origin", origin)

    @property
    def shape(self) -> tuple[int, int]:
        """(H, W) in cells."""
        return self.occupancy.shape

    @property
    def height(self) -> int:
        """H, cells along y."""
        return self.occupancy.shape[0]

    @property
    def width(self) -> int:
        """W, cells along x."""
        return self.occupancy.shape[1]

    @property
    def size_xy(self) -> tuple[float, float]:
        """The map's extent (W · res, H · res) [m]."""
        return self.width * self.resolution, self.height * self.resolution

    def world_to_cell(self, xy: ArrayLike) -> np.ndarray:
        """The cells (ix, iy) holding map-frame points ``xy`` (..., 2) [m] (floor; no bounds
        check: see :meth:`inside`)."""
        xy = np.asarray(xy, float)
        rel = (xy - np.asarray(self.origin[:2])) / self.resolution
        return np.floor(rel).astype(np.int64)

    def cell_center(self, ij: ArrayLike) -> np.ndarray:
        """Map-frame centres (..., 2) [m] of cells ``ij`` = (ix, iy)."""
        ij = np.asarray(ij, float)
        return np.asarray(self.origin[:2]) + (ij + 0.5) * self.resolution

    def inside(self, ij: ArrayLike) -> np.ndarray:
        """Whether cells ``ij`` (..., 2) = (ix, iy) lie in the map."""
        ij = np.asarray(ij)
        ix, iy = ij[..., 0], ij[..., 1]
        return (ix >= 0) & (ix < self.width) & (iy >= 0) & (iy < self.height)


class CostmapFile(NamedTuple):
    """A costmap read back by :func:`read_costmap`.

    Attributes:
        costs: (H, W) uint8 costs, rows y-up.
        resolution: [m/cell].
        origin: (x, y, yaw) [m, m, rad].
    """

    costs: np.ndarray
    resolution: float
    origin: tuple[float, float, float]


def _origin(origin, path: Path | None = None) -> tuple[float, float, float]:
    vals: tuple[float, ...] = ()
    if isinstance(origin, list | tuple | np.ndarray):
        try:
            vals = tuple(float(v) for v in origin)
        except (TypeError, ValueError):
            vals = ()
    if len(vals) != 3 or not all(math.isfinite(v) for v in vals):
        raise InputError(f"origin must be [x, y, yaw], got {origin!r}", path, param="origin")
    if vals[2] != 0.0:
        raise InputError(
            f"origin yaw must be 0 (rotated maps are not supported), got {vals[2]:g}",
            path,
            param="origin",
        )
    return vals


_TOKEN = re.compile(rb"(?:\s|#[^\n\r]*[\n\r]?)*(\S+)")


def read_pgm(path: str | Path) -> tuple[np.ndarray, int]:
    """The pixels of a binary (P5) or plain (P2) PGM file, as stored (top row first).

    Returns:
        ((H, W) uint8 or uint16 pixel values, maxval).

    Raises:
        InputError: missing, not a PGM, a bad header, values above maxval or truncated data,
            naming the file.
    """
    path = Path(path)
    data = read_bytes(path)
    magic = data[:2]
    if magic not in (b"P5", b"P2"):
        raise InputError("not a PGM image (expected magic P5 or P2)", path)
    pos = 2
    header = []
    for name in ("width", "height", "maxval"):
        m = _TOKEN.match(data, pos)
        if m is None:
            raise InputError(f"bad PGM header: missing {name}", path)
        tok = m.group(1)
        if not tok.isdigit():
            raise InputError(f"bad PGM header: {name} is {tok[:20]!r}, not a number", path)
        header.append(int(tok))
        pos = m.end()
    width, height, maxval = header
    if width < 1 or height < 1:
        raise InputError(f"bad PGM header: size {width} x {height}", path)
    if width * height > MAX_CELLS:
        raise InputError(f"PGM too large: {width} x {height} pixels", path)
    if not 1 <= maxval <= 65535:
        raise InputError(f"bad PGM header: maxval {maxval} not in 1..65535", path)
    n = width * height
    dtype = np.uint8 if maxval < 256 else np.dtype(">u2")
    if magic == b"P5":
        if pos >= len(data) or not data[pos : pos + 1].isspace():
            raise InputError("bad PGM header: no white space before the pixel data", path)
        pos += 1
        nbytes = n * np.dtype(dtype).itemsize
        if len(data) - pos < nbytes:
            raise InputError(
                f"truncated PGM: {len(data) - pos} bytes of pixel data, expected {nbytes}", path
            )
        pixels = np.frombuffer(data, dtype, count=n, offset=pos)
    else:
        body = re.sub(rb"#[^\n\r]*", b" ", data[pos:]).split()
        if len(body) < n:
            raise InputError(f"truncated PGM: {len(body)} pixel values, expected {n}", path)
        try:
            pixels = np.array([int(t) for t in body[:n]], np.int64)
        except ValueError:
            raise InputError("bad PGM pixel data: not an integer", path) from None
        if pixels.min() < 0:
            raise InputError("bad PGM pixel data: negative value", path)
    if pixels.max() > maxval:
        raise InputError(f"bad PGM pixel data: value {int(pixels.max())} > maxval {maxval}", path)
    out_dtype = np.uint8 if maxval < 256 else np.uint16
    return pixels.astype(out_dtype).reshape(height, width), maxval


def _to_255(pixels: np.ndarray, maxval: int) -> np.ndarray:
    """Pixel values scaled to 0..255 (float)."""
    p = pixels.astype(float)
    return p if maxval == 255 else p * (255.0 / maxval)


def _map_yaml(yaml_path: Path) -> dict:
    text = read_text(yaml_path)
    with parse_errors(yaml_path, "YAML"):
        doc = yaml.safe_load(text)
    if not isinstance(doc, dict):
        raise InputError("map YAML must be a mapping (image, resolution, origin, ...)", yaml_path)
    return doc


def _number(doc: dict, key: str, path: Path, lo: float, hi: float) -> float:
    v = doc[key]
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise InputError(f"{key} must be a number, got {v!r}", path)
    if not lo <= v <= hi:
        raise InputError(f"{key} must be in [{lo:g}, {hi:g}], got {v:g}", path)
    return float(v)


REQUIRED = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh")


def _header(yaml_path: Path) -> tuple[dict, Path, float, tuple[float, float, float]]:
    doc = _map_yaml(yaml_path)
    missing = [k for k in REQUIRED if k not in doc]
    if missing:
        raise InputError(
            f"missing key(s) {', '.join(missing)}; needs {', '.join(REQUIRED)}", yaml_path
        )
    image = doc["image"]
    if not isinstance(image, str) or not image.strip():
        raise InputError(f"image must be a file name, got {image!r}", yaml_path)
    image_path = Path(image)
    if not image_path.is_absolute():
        image_path = yaml_path.parent / image_path
    res = doc["resolution"]
    if isinstance(res, bool) or not isinstance(res, int | float) or not (0 < res < math.inf):
        raise InputError(f"resolution must be a positive number, got {res!r}", yaml_path)
    origin = _origin(doc["origin"], yaml_path)
    return doc, image_path, float(res), origin


def read_map(yaml_path: str | Path) -> OccupancyGrid:
    """Read a ROS ``map_server`` map: its YAML and the PGM image it names.

    Args:
        yaml_path: the YAML (``image`` relative to its folder, ``resolution``, ``origin``,
            ``negate``, ``occupied_thresh``, ``free_thresh``, optional ``mode``).

    Returns:
        The grid, rows y-up (the image's top row is the highest y).

    Raises:
        InputError: unreadable or malformed YAML, a missing key, yaw ≠ 0, a bad threshold or
            mode, a missing or malformed image; one line naming the file.
    """
    yaml_path = Path(yaml_path)
    doc, image_path, res, origin = _header(yaml_path)
    negate = doc["negate"]
    if negate not in (0, 1) or isinstance(negate, float):
        raise InputError(f"negate must be 0 or 1, got {negate!r}", yaml_path)
    occ_th = _number(doc, "occupied_thresh", yaml_path, 0.0, 1.0)
    free_th = _number(doc, "free_thresh", yaml_path, 0.0, 1.0)
    if not free_th < occ_th:
        raise InputError(
            f"free_thresh ({free_th:g}) must be below occupied_thresh ({occ_th:g})", yaml_path
        )
    mode = doc.get("mode", "trinary")
    if mode not in MODES:
        raise InputError(f"mode must be one of {', '.join(MODES)}, got {mode!r}", yaml_path)
    pixels, maxval = read_pgm(image_path)
    x = _to_255(pixels[::-1], maxval)  # top image row = highest y
    if negate:
        x = 255.0 - x
    if mode == "raw":
        v = np.rint(x)
        occ = np.where(v <= 100, v, -1).astype(np.int8)
    else:
        p = (255.0 - x) / 255.0
        if mode == "trinary":
            mid = np.full(p.shape, -1.0)
        else:
            mid = 1.0 + np.floor(98.0 * (p - free_th) / (occ_th - free_th))
        occ = np.where(p > occ_th, 100.0, np.where(p < free_th, 0.0, mid)).astype(np.int8)
    return OccupancyGrid(occ, res, origin)


def read_costmap(yaml_path: str | Path) -> CostmapFile:
    """Read a costmap written by :func:`write_costmap` (or any ``mode: raw`` map): the bytes
    as costs, rows y-up.

    Raises:
        InputError: as :func:`read_map`, or a mode other than ``raw``.
    """
    yaml_path = Path(yaml_path)
    doc, image_path, res, origin = _header(yaml_path)
    if doc.get("mode") != "raw":
        raise InputError(f"a costmap needs mode: raw, got {doc.get('mode')!r}", yaml_path)
    pixels, maxval = read_pgm(image_path)
    costs = np.rint(_to_255(pixels[::-1], maxval)).astype(np.uint8)
    return CostmapFile(np.ascontiguousarray(costs), res, origin)


def _pgm_bytes(pixels_top_first: np.ndarray, comment: str) -> bytes:
    h, w = pixels_top_first.shape
    head = f"P5\n# {comment}\n{w} {h}\n255\n".encode("ascii")
    return head + np.ascontiguousarray(pixels_top_first, np.uint8).tobytes()


def _paths(path: str | Path) -> tuple[Path, Path]:
    """(yaml, pgm): ``path`` may name either; the other sits next to it, same stem."""
    path = Path(path)
    if path.suffix.lower() == ".pgm":
        return path.with_suffix(".yaml"), path
    if path.suffix.lower() not in (".yaml", ".yml"):
        raise InputError("map output must end in .yaml, .yml or .pgm", path)
    return path, path.with_suffix(".pgm")


def _yaml_text(image: str, resolution: float, origin, mode: str) -> str:
    o = ", ".join(repr(float(v)) for v in origin)
    return (
        f"image: {image}\n"
        f"mode: {mode}\n"
        f"resolution: {float(resolution)!r}\n"
        f"origin: [{o}]\n"
        f"negate: 0\n"
        f"occupied_thresh: {SAVER_OCCUPIED_THRESH}\n"
        f"free_thresh: {SAVER_FREE_THRESH}\n"
    )


def _write_pair(yaml_path: Path, pgm_path: Path, pgm: bytes, text: str) -> None:
    """Both files or neither: each goes to a temporary file first, replaced on success."""
    with atomic_write(pgm_path, "wb") as fp, atomic_write(yaml_path) as fy:
        fp.write(pgm)
        fy.write(text)


def write_map(yaml_path: str | Path, grid: OccupancyGrid) -> Path:
    """Write ``grid`` as ``map_saver`` does: a trinary P5 PGM (free 254, occupied 0, unknown
    205) and its YAML, same stem, side by side; atomically.

    Args:
        yaml_path: the YAML to write (or the PGM: the YAML then sits next to it).
        grid: the grid; values 0..25 are written free, >= 65 occupied, others unknown.

    Returns:
        The YAML path.
    """
    yaml_path, pgm_path = _paths(yaml_path)
    occ = grid.occupancy
    pix = np.full(occ.shape, SAVER_UNKNOWN, np.uint8)
    pix[(occ >= 0) & (occ <= SAVER_FREE_MAX)] = SAVER_FREE
    pix[occ >= SAVER_OCCUPIED_MIN] = SAVER_OCCUPIED
    pgm = _pgm_bytes(pix[::-1], f"airis map, {grid.resolution:g} m/cell")
    text = _yaml_text(pgm_path.name, grid.resolution, grid.origin, "trinary")
    _write_pair(yaml_path, pgm_path, pgm, text)
    return yaml_path


def write_costmap(
    yaml_path: str | Path,
    costs: np.ndarray,
    resolution: float,
    origin: Sequence[float] = (0.0, 0.0, 0.0),
) -> Path:
    """Write a costmap as a P5 PGM (byte = cost) with a ``mode: raw`` YAML; atomically.

    Args:
        yaml_path: the YAML to write (or the PGM: the YAML then sits next to it).
        costs: (H, W) uint8 costs, rows y-up.
        resolution: [m/cell].
        origin: (x, y, yaw) of cell (0, 0)'s lower-left corner [m, m, rad]; yaw 0.

    Returns:
        The YAML path.
    """
    costs = np.asarray(costs)
    if costs.ndim != 2 or costs.dtype != np.uint8 or costs.size == 0:
        raise ValueError(
            f"costs must be a non-empty 2-D uint8 array, got {costs.dtype} {costs.shape}"
        )
    if isinstance(resolution, bool) or not (0 < float(resolution) < math.inf):
        raise InputError(f"must be a positive number, got {resolution!r}", param="resolution")
    origin = _origin(tuple(origin) if len(origin) == 3 else (*origin, 0.0))
    yaml_path, pgm_path = _paths(yaml_path)
    pgm = _pgm_bytes(costs[::-1], f"airis costmap, byte = cost, {float(resolution):g} m/cell")
    text = _yaml_text(pgm_path.name, resolution, origin, "raw")
    _write_pair(yaml_path, pgm_path, pgm, text)
    return yaml_path


def _count(extent: float, resolution: float) -> int:
    n = extent / resolution
    k = round(n)
    return int(k) if abs(n - k) < 1e-9 * max(1.0, n) else math.ceil(n)


def grid_from_rectangles(
    size_xy: Sequence[float],
    resolution: float,
    occupied_rects: Iterable[Sequence[float]] = (),
    origin: Sequence[float] = (0.0, 0.0, 0.0),
) -> OccupancyGrid:
    """A free grid with occupied axis-aligned rectangles (walls, pillars).

    Args:
        size_xy: the map's extent (sx, sy) [m]; cells: sx / res, rounded up.
        resolution: [m/cell].
        occupied_rects: (xmin, ymin, xmax, ymax) [m] in the map frame; every cell the
            rectangle covers with positive area is occupied (clipped to the map).
        origin: (x, y, yaw) of cell (0, 0)'s lower-left corner [m, m, rad]; yaw 0.

    Returns:
        The grid: 0 free, 100 occupied.
    """
    if isinstance(resolution, bool) or not (0 < float(resolution) < math.inf):
        raise InputError(f"must be a positive number, got {resolution!r}", param="resolution")
    res = float(resolution)
    origin = _origin(tuple(origin) if len(origin) == 3 else (*origin, 0.0))
    sx, sy = (float(v) for v in size_xy)
    if not (0 < sx < math.inf and 0 < sy < math.inf):
        raise InputError(f"must be two positive sizes [m], got {tuple(size_xy)}", param="size_xy")
    w, h = _count(sx, res), _count(sy, res)
    if w * h > MAX_CELLS:
        raise InputError(f"{w} x {h} cells is too many (max {MAX_CELLS})", param="size_xy")
    occ = np.zeros((h, w), np.int8)
    for k, rect in enumerate(occupied_rects):
        vals = [float(v) for v in rect]
        if len(vals) != 4 or not all(math.isfinite(v) for v in vals):
            raise InputError(f"rectangle {k} must be (xmin, ymin, xmax, ymax)", param="rects")
        x0, x1 = sorted((vals[0], vals[2]))
        y0, y1 = sorted((vals[1], vals[3]))
        ix0 = max(0, math.floor((x0 - origin[0]) / res + 1e-9))
        ix1 = min(w, math.ceil((x1 - origin[0]) / res - 1e-9))
        iy0 = max(0, math.floor((y0 - origin[1]) / res + 1e-9))
        iy1 = min(h, math.ceil((y1 - origin[1]) / res - 1e-9))
        if ix1 > ix0 and iy1 > iy0:
            occ[iy0:iy1, ix0:ix1] = 100
    return OccupancyGrid(occ, res, origin)

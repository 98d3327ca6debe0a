"""Point clouds as numpy structured arrays: PCD and PLY files, voxel downsampling.

A lidar point cloud is a structured array; the simulator and the SLAM front end use
:data:`POINT_DTYPE` (``x y z intensity ring time``, ``time`` in seconds after the
sweep's stamp), but the readers keep whatever fields a file holds, named as in the
file. :func:`xyz` takes the coordinates of any such array.

Formats:
    * PCD v0.7 (PCL): ``DATA ascii``, ``binary`` and ``binary_compressed`` (LZF,
      field-major), any ``SIZE``/``TYPE``/``COUNT``; ``COUNT > 1`` fields become
      sub-array fields, PCL padding fields named ``_`` are dropped.
    * PLY: ``ascii``, ``binary_little_endian`` and ``binary_big_endian``; the
      ``vertex`` element with any scalar properties (elements after it, such as faces,
      are ignored; elements before it must have only scalar properties).

:func:`voxel_downsample` keeps one point per cubic voxel (centroid or first point);
the voxel map of the scan-to-map matcher uses the same integer keys
(:func:`voxel_keys`, ``floor(p / voxel)``). No paper equation is implemented here.
"""

from __future__ import annotations

import logging
import re
from pathlib import Path
from typing import Literal

import numpy as np

from airis.core.io import read_bytes
from airis.core.results import atomic_write
from airis.errors import InputError

__all__ = [
    "POINT_DTYPE",
    "read_cloud",
    "read_pcd",
    "read_ply",
    "voxel_downsample",
    "voxel_keys",
    "write_cloud",
    "write_pcd",
    "write_ply",
    "xyz",
]

logger = logging.getLogger(__name__)

#: The lidar point layout shared by the simulator, the bags and the SLAM front end.
POINT_DTYPE = np.dtype(
    [
        ("x", "<f4"),
        ("y", "<f4"),
        ("z", "<f4"),
        ("intensity", "<f4"),
        ("ring", "<u2"),
        ("time", "<f4"),
    ]
)

_PCD_TYPES = {("F", 4): "f4", ("F", 8): "f8"} | {
    (k, s): f"{'i' if k == 'I' else 'u'}{s}" for k in "IU" for s in (1, 2, 4, 8)
}
_PLY_TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1",
    "short": "i2", "int16": "i2", "ushort": "u2", "uint16": "u2",
    "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
}  # fmt: skip
_PLY_NAMES = {"i1": "char", "u1": "uchar", "i2": "short", "u2": "ushort", "i4": "int"}
_PLY_NAMES |= {"u4": "uint", "f4": "float", "f8": "double"}


def xyz(points: np.ndarray, path: str | Path | None = None) -> np.ndarray:
    """The coordinates of a structured point array (N, 3) float64 [m].

    A plain (N, 3) array is accepted too.

    Raises:
        InputError: the array has no ``x``/``y``/``z`` fields (naming ``path`` if given).
    """
    if points.dtype.names is None:
        a = np.asarray(points, dtype=float)
        if a.ndim != 2 or a.shape[1] != 3:
            raise ValueError(f"expected a structured array or (N, 3), got {a.shape}")
        return a
    if not {"x", "y", "z"} <= set(points.dtype.names):
        raise InputError("the point cloud has no x/y/z fields", path)
    out = np.empty((points.shape[0], 3))
    for k, name in enumerate("xyz"):
        out[:, k] = points[name]
    return out


def _check_xyz(points: np.ndarray, path: Path) -> np.ndarray:
    names = points.dtype.names or ()
    if not {"x", "y", "z"} <= set(names):
        raise InputError("the point cloud has no x/y/z fields", path)
    return points


# --------------------------------------------------------------------------- PCD


def _lzf_decompress(src: bytes, size: int) -> bytes:
    """LZF decompression (the liblzf format PCL's ``binary_compressed`` uses)."""
    out = bytearray()
    i, n = 0, len(src)
    while i < n:
        ctrl = src[i]
        i += 1
        if ctrl < 32:  # literal run of ctrl + 1 bytes
            if i + ctrl + 1 > n:
                raise ValueError("truncated literal run")
            out += src[i : i + ctrl + 1]
            i += ctrl + 1
            continue
        length = ctrl >> 5
        if length == 7:
            length += src[i]
            i += 1
        ref = len(out) - ((ctrl & 0x1F) << 8) - src[i] - 1
        i += 1
        if ref < 0:
            raise ValueError("back reference before the start")
        length += 2
        if ref + length <= len(out):
            out += out[ref : ref + length]
        else:  # overlapping copy repeats the last bytes
            for k in range(length):
                out.append(out[ref + k])
    if len(out) != size:
        raise ValueError(f"decompressed {len(out)} bytes, expected {size}")
    return bytes(out)


def _unique_names(names: list[str]) -> list[str]:
    out: list[str] = []
    for k, name in enumerate(names):
        out.append(f"_pad{k}" if name == "_" or name in out else name)
    return out


def read_pcd(path: str | Path) -> np.ndarray:
    """Read a PCD file (v0.7; ascii, binary or binary_compressed).

    Args:
        path: the file.

    Returns:
        A structured array (N,) with the file's fields (little-endian), named as in the
        file; padding fields ``_`` are dropped.

    Raises:
        InputError: missing, malformed header (naming the line), truncated data, or
            no ``x``/``y``/``z`` fields.
    """
    path = Path(path)
    data = read_bytes(path)
    header: dict[str, list[str]] = {}
    where: dict[str, int] = {}  # header key -> 1-based line
    pos = 0
    lineno = 0
    while True:
        end = data.find(b"\n", pos)
        if end < 0:
            raise InputError("malformed pcd header: no DATA line", path, lineno + 1)
        lineno += 1
        try:
            line = data[pos:end].decode("ascii").strip()
        except UnicodeDecodeError:
            raise InputError("malformed pcd header: binary data", path, lineno) from None
        pos = end + 1
        if not line or line.startswith("#"):
            continue
        key, *values = line.split()
        key = key.upper()
        if key not in {"VERSION", "FIELDS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT"} | {
            "VIEWPOINT",
            "POINTS",
            "DATA",
        }:
            raise InputError(f"malformed pcd header: unknown key {key!r}", path, lineno)
        header[key] = values
        where[key] = lineno
        if key == "DATA":
            break
    names = header.get("FIELDS", [])
    nf = len(names)
    if nf == 0:
        raise InputError("malformed pcd header: no FIELDS", path, lineno)
    sizes = header.get("SIZE", [])
    types = [t.upper() for t in header.get("TYPE", [])]
    counts = header.get("COUNT", ["1"] * nf)
    for key, vals in (("SIZE", sizes), ("TYPE", types), ("COUNT", counts)):
        if len(vals) != nf:
            raise InputError(
                f"malformed pcd header: {key} has {len(vals)} values for {nf} fields",
                path,
                where.get(key, lineno),
            )
    try:
        sizes_i = [int(s) for s in sizes]
        counts_i = [int(c) for c in counts]
        width = int(header.get("WIDTH", ["-1"])[0])
        height = int(header.get("HEIGHT", ["1"])[0])
        n = int(header["POINTS"][0]) if "POINTS" in header else width * height
    except (ValueError, IndexError):
        raise InputError(
            "malformed pcd header: non-integer SIZE/COUNT/WIDTH/HEIGHT/POINTS", path
        ) from None
    if n < 0 or any(c < 1 for c in counts_i):
        raise InputError("malformed pcd header: negative point count or COUNT < 1", path)
    formats = []
    for name, t, s, c in zip(names, types, sizes_i, counts_i, strict=True):
        if (t, s) not in _PCD_TYPES:
            raise InputError(
                f"malformed pcd header: field {name!r} has TYPE {t} SIZE {s}",
                path,
                where.get("TYPE"),
            )
        fmt = "<" + _PCD_TYPES[t, s]
        formats.append(fmt if c == 1 else (fmt, (c,)))
    unique = _unique_names(names)
    dtype = np.dtype({"names": unique, "formats": formats})
    kind = (header["DATA"] or [""])[0].lower()
    body = data[pos:]
    if kind == "ascii":
        points = _pcd_ascii(body, dtype, n, sum(counts_i), path, lineno)
    elif kind == "binary":
        if len(body) < n * dtype.itemsize:
            raise InputError(
                f"truncated pcd data: {len(body)} bytes for {n} points of {dtype.itemsize}", path
            )
        points = np.frombuffer(body, dtype=dtype, count=n).copy()
    elif kind == "binary_compressed":
        points = _pcd_compressed(body, dtype, n, path)
    else:
        raise InputError(f"malformed pcd header: unknown DATA {kind!r}", path, lineno)
    keep = [u for u, name in zip(unique, names, strict=True) if not u.startswith("_pad")]
    if len(keep) != len(unique):
        points = np.ascontiguousarray(points[keep])
        points = points.astype(np.dtype([(k, points.dtype[k]) for k in keep]))
    logger.debug("read %d points from %s", n, path)
    return _check_xyz(points, path)


def _pcd_ascii(
    body: bytes, dtype: np.dtype, n: int, per_point: int, path: Path, header_lines: int
) -> np.ndarray:
    text = body.decode("ascii", errors="replace")
    try:
        values = np.array(text.split(), dtype=float)
    except ValueError:
        bad = next(t for t in text.split() if not _is_number(t))
        raise InputError(f"non-numeric value {bad!r} in pcd data", path) from None
    if values.size != n * per_point:
        lines = text.split("\n")
        for k, line in enumerate(lines):
            cnt = len(line.split())
            if cnt and cnt != per_point:
                raise InputError(
                    f"expected {per_point} values, got {cnt}", path, header_lines + k + 1
                )
        got = sum(1 for line in lines if line.strip())
        raise InputError(f"expected {n} points, got {got}", path)
    table = values.reshape(n, per_point)
    out = np.empty(n, dtype=dtype)
    col = 0
    for name in dtype.names:
        sub = dtype[name].shape
        c = int(np.prod(sub)) if sub else 1
        out[name] = table[:, col : col + c].reshape((n, *sub))
        col += c
    return out


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def _pcd_compressed(body: bytes, dtype: np.dtype, n: int, path: Path) -> np.ndarray:
    if len(body) < 8:
        raise InputError("truncated pcd data: no compressed sizes", path)
    csize, usize = np.frombuffer(body[:8], dtype="<u4")
    if len(body) < 8 + int(csize):
        raise InputError(f"truncated pcd data: {len(body) - 8} of {csize} compressed bytes", path)
    if int(usize) != n * dtype.itemsize:
        raise InputError(f"pcd data holds {usize} bytes, expected {n * dtype.itemsize}", path)
    try:
        raw = _lzf_decompress(body[8 : 8 + int(csize)], int(usize))
    except (ValueError, IndexError) as exc:
        raise InputError(f"corrupt binary_compressed pcd data: {exc}", path) from None
    out = np.empty(n, dtype=dtype)
    offset = 0
    for name in dtype.names:  # field-major: all values of one field, then the next
        field = dtype[name]
        count = n * (field.itemsize // field.base.itemsize)
        values = np.frombuffer(raw, dtype=field.base, count=count, offset=offset)
        out[name] = values.reshape((n, *field.shape))
        offset += n * field.itemsize
    return out


def _pcd_field(dt: np.dtype, name: str) -> tuple[str, int, int]:
    base = dt.base
    kind = {"f": "F", "i": "I", "u": "U"}.get(base.kind)
    if kind is None or (kind == "F" and base.itemsize not in (4, 8)):
        raise ValueError(f"field {name!r} has unsupported type {dt}")
    count = int(np.prod(dt.shape)) if dt.shape else 1
    return kind, base.itemsize, count


def write_pcd(path: str | Path, points: np.ndarray, *, binary: bool = True) -> Path:
    """Write a structured point array as a PCD v0.7 file, atomically.

    Args:
        path: the output file (its folder is created).
        points: structured array (N,) with numeric (optionally sub-array) fields.
        binary: ``DATA binary`` (exact) or ``DATA ascii`` (round-trip precision).

    Returns:
        ``path``.
    """
    path = Path(path)
    names = points.dtype.names
    if not names:
        raise ValueError("points must be a structured array")
    specs = [_pcd_field(points.dtype[name], name) for name in names]
    n = points.shape[0]
    head = [
        "# .PCD v0.7 - Point Cloud Data file format",
        "VERSION 0.7",
        "FIELDS " + " ".join(names),
        "SIZE " + " ".join(str(s[1]) for s in specs),
        "TYPE " + " ".join(s[0] for s in specs),
        "COUNT " + " ".join(str(s[2]) for s in specs),
        f"WIDTH {n}",
        "HEIGHT 1",
        "VIEWPOINT 0 0 0 1 0 0 0",
        f"POINTS {n}",
        f"DATA {'binary' if binary else 'ascii'}",
    ]
    header = ("\n".join(head) + "\n").encode("ascii")
    packed = np.dtype(
        [
            (name, points.dtype[name].base.newbyteorder("<"), points.dtype[name].shape)
            for name in names
        ]
    )
    arr = np.ascontiguousarray(points.astype(packed))
    with atomic_write(path, "wb") as fh:
        fh.write(header)
        if binary:
            fh.write(arr.tobytes())
        else:
            fh.write(_ascii_rows(arr).encode("ascii"))
    logger.debug("wrote %d points to %s", n, path)
    return path


def _ascii_rows(arr: np.ndarray) -> str:
    """Rows of an ascii PCD/PLY body: floats with round-trip precision."""
    cols: list[np.ndarray] = []
    for name in arr.dtype.names:
        v = arr[name].reshape(arr.shape[0], -1)
        if v.dtype.kind == "f":
            fmt = "%.9g" if v.dtype.itemsize == 4 else "%.17g"  # round-trip precision
            cols.extend(np.char.mod(fmt, c) for c in v.T)
        else:
            cols.extend(c.astype(str) for c in v.T)
    if arr.shape[0] == 0:
        return ""
    table = np.stack(cols, axis=1).astype(str)
    return "\n".join(" ".join(row) for row in table.tolist()) + "\n"


# --------------------------------------------------------------------------- PLY


def read_ply(path: str | Path) -> np.ndarray:
    """Read the ``vertex`` element of a PLY file (ascii or binary, either endianness).

    Returns:
        A structured array (N,) with the vertex properties, named as in the file.

    Raises:
        InputError: missing, malformed header (naming the line), truncated data, or
            no ``x``/``y``/``z`` properties.
    """
    path = Path(path)
    data = read_bytes(path)
    if not data.startswith(b"ply"):
        raise InputError("not a ply file (no 'ply' magic)", path, 1)
    pos, lineno = 0, 0
    fmt = ""
    elements: list[list] = []  # [name, count, [(prop, dtype or None for list)]]
    while True:
        end = data.find(b"\n", pos)
        if end < 0:
            raise InputError("malformed ply header: no end_header", path, lineno + 1)
        lineno += 1
        line = data[pos:end].decode("ascii", errors="replace").strip()
        pos = end + 1
        words = line.split()
        if not words or words[0] in {"ply", "comment", "obj_info"}:
            continue
        if words[0] == "end_header":
            break
        if words[0] == "format" and len(words) >= 2:
            fmt = words[1]
        elif words[0] == "element" and len(words) == 3 and re.fullmatch(r"\d+", words[2]):
            elements.append([words[1], int(words[2]), []])
        elif words[0] == "property" and elements and len(words) == 3 and words[1] in _PLY_TYPES:
            elements[-1][2].append((words[2], _PLY_TYPES[words[1]]))
        elif words[0] == "property" and elements and len(words) == 5 and words[1] == "list":
            elements[-1][2].append((words[4], None))
        else:
            raise InputError(f"malformed ply header: {line!r}", path, lineno)
    if fmt not in {"ascii", "binary_little_endian", "binary_big_endian"}:
        raise InputError(f"malformed ply header: unknown format {fmt!r}", path)
    names = [e[0] for e in elements]
    if "vertex" not in names:
        raise InputError("ply file has no vertex element", path)
    vi = names.index("vertex")
    for e in elements[: vi + 1]:
        if any(t is None for _, t in e[2]):
            raise InputError(f"ply element {e[0]!r} before or in vertex has list properties", path)
    _, n, props = elements[vi]
    if fmt == "ascii":
        lines = data[pos:].decode("ascii", errors="replace").split("\n")
        skip = sum(e[1] for e in elements[:vi])
        rows = lines[skip : skip + n]
        if len(rows) < n or (n and not rows[-1].strip()):
            raise InputError(f"truncated ply data: fewer than {n} vertices", path)
        try:
            table = np.array(" ".join(rows).split(), dtype=float)
        except ValueError:
            raise InputError("non-numeric value in ply vertex data", path) from None
        if table.size != n * len(props):
            raise InputError(f"expected {len(props)} values per vertex", path)
        table = table.reshape(n, len(props))
        out = np.empty(n, dtype=[(p, "<" + t) for p, t in props])
        for k, (p, _) in enumerate(props):
            out[p] = table[:, k]
    else:
        endian = "<" if fmt == "binary_little_endian" else ">"
        skip = sum(e[1] * sum(np.dtype(t).itemsize for _, t in e[2]) for e in elements[:vi])
        dt = np.dtype([(p, endian + t) for p, t in props])
        if len(data) - pos - skip < n * dt.itemsize:
            raise InputError(f"truncated ply data: fewer than {n} vertices", path)
        raw = np.frombuffer(data, dtype=dt, count=n, offset=pos + skip)
        out = raw.astype([(p, "<" + t) for p, t in props])
    logger.debug("read %d vertices from %s", n, path)
    return _check_xyz(out, path)


def write_ply(path: str | Path, points: np.ndarray, *, binary: bool = True) -> Path:
    """Write a structured point array as the vertex element of a PLY file, atomically.

    Args:
        path: the output file (its folder is created).
        points: structured array (N,) with scalar numeric fields (no int64/uint64).
        binary: ``binary_little_endian`` or ``ascii``.

    Returns:
        ``path``.
    """
    path = Path(path)
    names = points.dtype.names
    if not names:
        raise ValueError("points must be a structured array")
    props = []
    for name in names:
        dt = points.dtype[name]
        key = dt.base.str[1:]
        if dt.shape or key not in _PLY_NAMES:
            raise ValueError(f"field {name!r} of type {dt} cannot be written to ply")
        props.append((name, key))
    n = points.shape[0]
    head = ["ply", f"format {'binary_little_endian' if binary else 'ascii'} 1.0"]
    head += [f"element vertex {n}"] + [f"property {_PLY_NAMES[t]} {p}" for p, t in props]
    head += ["end_header"]
    arr = np.ascontiguousarray(points.astype([(p, "<" + t) for p, t in props]))
    with atomic_write(path, "wb") as fh:
        fh.write(("\n".join(head) + "\n").encode("ascii"))
        fh.write(arr.tobytes() if binary else _ascii_rows(arr).encode("ascii"))
    return path


# --------------------------------------------------------------------------- dispatch


def read_cloud(path: str | Path) -> np.ndarray:
    """Read a ``.pcd`` or ``.ply`` point cloud (by suffix)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".pcd":
        return read_pcd(path)
    if suffix == ".ply":
        return read_ply(path)
    raise InputError(f"unknown point cloud format {suffix!r} (expected .pcd or .ply)", path)


def write_cloud(path: str | Path, points: np.ndarray) -> Path:
    """Write a ``.pcd`` or ``.ply`` point cloud (by suffix, binary)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".pcd":
        return write_pcd(path, points)
    if suffix == ".ply":
        return write_ply(path, points)
    raise InputError(f"unknown point cloud format {suffix!r} (expected .pcd or .ply)", path)


# --------------------------------------------------------------------------- voxels


def voxel_keys(points_xyz: np.ndarray, voxel: float) -> np.ndarray:
    """Integer voxel indices ``floor(p / voxel)`` (N, 3) int64 of points (N, 3) [m]."""
    if not voxel > 0.0:
        raise ValueError(f"voxel must be > 0, got {voxel}")
    return np.floor(np.asarray(points_xyz, dtype=float) / voxel).astype(np.int64)


def _packed(keys: np.ndarray) -> np.ndarray:
    """One int64 per key row, order-preserving (lexicographic x, y, z)."""
    lo = keys.min(axis=0)
    span = keys.max(axis=0) - lo + 1
    if float(span[0]) * float(span[1]) * float(span[2]) < 2.0**62:
        k = keys - lo
        return (k[:, 0] * span[1] + k[:, 1]) * span[2] + k[:, 2]
    return np.unique(keys, axis=0, return_inverse=True)[1].ravel()


def voxel_downsample(
    points_xyz: np.ndarray,
    voxel: float,
    *,
    mode: Literal["centroid", "first"] = "centroid",
) -> np.ndarray:
    """One point per occupied voxel of edge ``voxel`` [m].

    Args:
        points_xyz: points (N, 3) [m].
        voxel: voxel edge length [m], > 0.
        mode: ``"centroid"`` (mean of the voxel's points) or ``"first"`` (the first
            point that falls into the voxel, in input order).

    Returns:
        (M, 3) float64, one row per voxel, ordered by voxel key (x, then y, then z).
    """
    p = np.asarray(points_xyz, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points_xyz must have shape (N, 3), got {p.shape}")
    if p.shape[0] == 0:
        return np.zeros((0, 3))
    keys = _packed(voxel_keys(p, voxel))
    _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    if mode == "first":
        return p[first]
    if mode != "centroid":
        raise ValueError(f"mode must be 'centroid' or 'first', got {mode!r}")
    counts = np.bincount(inverse)
    out = np.empty((first.size, 3))
    for k in range(3):
        out[:, k] = np.bincount(inverse, weights=p[:, k]) / counts
    return out

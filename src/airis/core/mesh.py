"""Triangle meshes from users' files (STL, OBJ, PLY) through trimesh, checked so that a bad
file is one line naming it: an STL is refused when it is not whole (a binary STL is
exactly 84 + 50 bytes per facet, an ASCII one runs from ``solid`` to ``endsolid``), a file
without facets (a point cloud) or with non-finite vertices is refused, degenerate facets
are dropped and a closed mesh gets outward normals.

Example:
    >>> import io, trimesh
    >>> box = trimesh.creation.box()
    >>> data = trimesh.exchange.stl.export_stl(box)
    >>> check_stl(data, "box.stl") is None
    True
"""

from __future__ import annotations

import io
import logging
from pathlib import Path

import numpy as np
import trimesh

from airis.core.io import parse_errors, read_bytes
from airis.errors import InputError

log = logging.getLogger(__name__)

#: the mesh formats :func:`read_mesh` reads
MESH_SUFFIXES: tuple[str, ...] = (".stl", ".obj", ".ply")


def check_stl(data: bytes, path: str | Path) -> None:
    """Refuse what is not a whole STL file, before a parser sees it.

    Raises:
        InputError: neither a binary STL of 84 + 50·count bytes nor UTF-8 text from
            ``solid`` to ``endsolid``.
    """
    if len(data) >= 84 and len(data) == 84 + 50 * int.from_bytes(data[80:84], "little"):
        return
    head = data.lstrip()[:5].lower()
    if head != b"solid" or b"\x00" in data:
        raise InputError("not an STL file: a binary STL needs 84 + 50 bytes per facet, an "
                         "ASCII STL starts with 'solid'", path=path)  # fmt: skip
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(f"not an ASCII STL file (bad byte at {exc.start})", path=path) from None
    lines = [ln for ln in text.splitlines() if ln.strip()]
    if not lines[-1].strip().lower().startswith("endsolid"):
        raise InputError("truncated ASCII STL file: it does not end with 'endsolid'", path=path)


def _one_mesh(loaded) -> trimesh.Trimesh:
    """One mesh from what trimesh returns (a scene's meshes concatenated)."""
    if isinstance(loaded, trimesh.Scene):
        geoms = [g for g in loaded.geometry.values() if isinstance(g, trimesh.Trimesh)]
        loaded = trimesh.util.concatenate(geoms) if geoms else trimesh.Trimesh()
    return loaded if isinstance(loaded, trimesh.Trimesh) else trimesh.Trimesh()


def read_mesh(
    path: str | Path,
    *,
    suffixes: tuple[str, ...] = MESH_SUFFIXES,
    min_face_area: float = 1e-12,
    param: str | None = None,
) -> trimesh.Trimesh:
    """Read a triangle mesh.

    Args:
        path: an STL (ASCII or binary), OBJ or PLY file.
        suffixes: the formats accepted (by file suffix).
        min_face_area: facets with a smaller area are dropped as degenerate [unit²].
        param: the option the path came from (named in the error).

    Returns:
        The mesh with merged vertices and without degenerate facets; a closed mesh has
        its normals turned outward.

    Raises:
        InputError: an unknown suffix, a missing, unreadable, truncated or empty file, no
            facets, non-finite vertices or only degenerate facets; the message names the
            file.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in suffixes:
        raise InputError(f"unknown mesh format {suffix or '(none)'!r}; expected a "
                         f"{', '.join(suffixes)} file", path, param=param)  # fmt: skip
    data = read_bytes(path)
    if suffix == ".stl":
        check_stl(data, path)
    what = f"{suffix[1:].upper()} file"
    with parse_errors(path, what), np.errstate(all="ignore"):
        raw = _one_mesh(trimesh.load(io.BytesIO(data), file_type=suffix[1:], process=False))
    if len(raw.faces) == 0:
        raise InputError(f"no facets found in the {what} (not a mesh)", path, param=param)
    if not np.all(np.isfinite(raw.vertices)):
        bad = int((~np.isfinite(raw.vertices)).any(axis=1).sum())
        raise InputError(f"the {what} has {bad} non-finite (NaN/inf) vertices", path,
                         param=param)  # fmt: skip
    mesh = trimesh.Trimesh(raw.vertices, raw.faces, process=True)
    keep = mesh.area_faces > min_face_area
    if not np.any(keep):
        raise InputError(f"the {what} holds only degenerate (zero-area) facets", path,
                         param=param)  # fmt: skip
    if not np.all(keep):
        log.info("%s: dropping %d degenerate facets", path, int((~keep).sum()))
        mesh.update_faces(keep)
        mesh.remove_unreferenced_vertices()
    if mesh.is_watertight and mesh.is_winding_consistent and mesh.volume < 0.0:
        log.info("%s: closed mesh with inward normals, inverting", path)
        mesh.invert()
    return mesh

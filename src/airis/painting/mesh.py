"""STL input and region selection for paper 04 (Wang et al., Appl. Sci. 12, 7219, 2022).

Sec. 2.1 reads the object as an ASCII STL file; :func:`load_mesh` reads ASCII and binary
STL (through trimesh), merges shared vertices, drops zero-area facets and makes a
closed mesh's normals point outward. Sec. 6.1 paints "the part of the car roof where z
coordinates are larger than 1000 mm"; :class:`RegionSpec` and :func:`select_faces`
generalise that selection (z above a threshold, an axis-aligned box, or facets whose
normal lies within an angle of +z). A facet belongs to the region when its centroid
satisfies the criterion. Units: mm and rad.
"""

from __future__ import annotations

import logging
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import trimesh

from airis.core.io import data_path
from airis.core.mesh import read_mesh
from airis.errors import InputError

log = logging.getLogger(__name__)

#: facets with an area below this are dropped as degenerate [mm²]
MIN_FACE_AREA = 1e-9


def car_stl_path() -> Path:
    """The shipped synthetic car body (see :mod:`airis.painting.car`)."""
    return data_path("painting", "car.stl")


def load_mesh(source: str | Path) -> trimesh.Trimesh:
    """Read an STL mesh in mm (:func:`airis.core.mesh.read_mesh`).

    Args:
        source: ``"car"`` for the shipped car body, or the path of an ASCII or binary
            STL file.

    Returns:
        The mesh with merged vertices and without zero-area facets; a closed mesh has
        its normals turned outward.

    Raises:
        InputError: the file is missing, unreadable, not an STL file (or a truncated
            one), empty, has non-finite vertex coordinates, or holds only degenerate
            facets; the message names the file.
    """
    path = car_stl_path() if str(source) == "car" else Path(source)
    if not path.exists():
        raise InputError("no such file (expected an STL file or 'car')", path=path)
    return read_mesh(path, suffixes=(".stl",), min_face_area=MIN_FACE_AREA)


RegionKind = Literal["z_above", "box", "normal"]
_KINDS = ("z_above", "box", "normal")


@dataclass(frozen=True)
class RegionSpec:
    """Which facets to paint; a facet is in when its centroid satisfies the criterion.

    Attributes:
        kind: ``"z_above"`` (centroid z > ``z_min``), ``"box"`` (centroid inside the
            axis-aligned box ``lower`` ... ``upper``), or ``"normal"`` (facet normal
            within ``max_angle`` of +z).
        z_min: threshold [mm] for ``"z_above"``.
        lower: box corner with the smallest coordinates [mm] for ``"box"``.
        upper: box corner with the largest coordinates [mm] for ``"box"``.
        max_angle: largest angle between the facet normal and +z [rad] for ``"normal"``.
    """

    kind: RegionKind
    z_min: float | None = None
    lower: tuple[float, float, float] | None = None
    upper: tuple[float, float, float] | None = None
    max_angle: float | None = None

    def __post_init__(self) -> None:
        if self.kind not in _KINDS:
            raise InputError(
                f"unknown region kind {self.kind!r}; choose one of {_KINDS}", param="region"
            )
        if self.kind == "z_above":
            if self.z_min is None or not math.isfinite(self.z_min):
                raise InputError("z>Z needs a finite Z [mm]", param="region")
        elif self.kind == "box":
            if self.lower is None or self.upper is None:
                raise InputError("box needs lower and upper corners [mm]", param="region")
            lo, hi = np.asarray(self.lower, float), np.asarray(self.upper, float)
            if lo.shape != (3,) or hi.shape != (3,) or not np.all(np.isfinite([lo, hi])):
                raise InputError("box corners must be 3 finite numbers each", param="region")
            if np.any(lo > hi):
                raise InputError("box needs x0 <= x1, y0 <= y1 and z0 <= z1", param="region")
        elif self.max_angle is None or not 0.0 <= self.max_angle <= math.pi:
            raise InputError("normal:DEG needs an angle between 0 and 180 degrees", param="region")

    def __str__(self) -> str:
        """The region in the text form :func:`parse_region` reads."""
        if self.kind == "z_above":
            return f"z>{self.z_min:g}"
        if self.kind == "box":
            return "box:" + ",".join(f"{v:g}" for v in (*self.lower, *self.upper))
        return f"normal:{math.degrees(self.max_angle):g}"


#: the paper's roof selection (Sec. 6.1): facets above z = 1000 mm; on the shipped car
#: (greenhouse base at exactly 1000 mm) it selects greenhouse, screens and roof
DEFAULT_ROOF = RegionSpec("z_above", z_min=1000.0)

_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_REGION_HELP = "expected 'z>Z', 'box:x0,y0,z0,x1,y1,z1' (mm) or 'normal:DEG'"


def parse_region(text: str) -> RegionSpec:
    """Parse a region string from the command line.

    Args:
        text: ``"z>1000"`` (centroid z above 1000 mm), ``"box:x0,y0,z0,x1,y1,z1"`` (mm),
            or ``"normal:30"`` (facet normals within 30 degrees of +z).

    Returns:
        The region.

    Raises:
        InputError: the text matches none of the forms.
    """
    t = text.strip().lower().replace(" ", "")
    if m := re.fullmatch(rf"z>({_NUM})", t):
        return RegionSpec("z_above", z_min=float(m.group(1)))
    if m := re.fullmatch(rf"box:({_NUM}(?:,{_NUM}){{5}})", t):
        v = [float(s) for s in m.group(1).split(",")]
        return RegionSpec("box", lower=(v[0], v[1], v[2]), upper=(v[3], v[4], v[5]))
    if m := re.fullmatch(rf"normal:({_NUM})", t):
        return RegionSpec("normal", max_angle=math.radians(float(m.group(1))))
    raise InputError(f"bad region {text!r}; {_REGION_HELP}", param="region")


def select_faces(mesh: trimesh.Trimesh, spec: RegionSpec) -> np.ndarray:
    """Indices of the facets in the region (sorted).

    Args:
        mesh: the object.
        spec: the region.

    Returns:
        (K,) int array of face indices, K >= 1.

    Raises:
        InputError: the region selects no faces.
    """
    c = mesh.triangles_center
    if spec.kind == "z_above":
        inside = c[:, 2] > spec.z_min
    elif spec.kind == "box":
        inside = np.all((c >= np.asarray(spec.lower)) & (c <= np.asarray(spec.upper)), axis=1)
    else:
        cos_a = np.clip(mesh.face_normals[:, 2], -1.0, 1.0)
        inside = cos_a >= math.cos(spec.max_angle) - 1e-12
    faces = np.flatnonzero(inside)
    if len(faces) == 0:
        lo, hi = mesh.bounds
        raise InputError(
            f"the region selects no faces ({spec}); the mesh spans "
            f"x {lo[0]:.0f}..{hi[0]:.0f}, y {lo[1]:.0f}..{hi[1]:.0f}, "
            f"z {lo[2]:.0f}..{hi[2]:.0f} mm"
        )
    return faces

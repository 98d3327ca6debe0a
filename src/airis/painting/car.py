"""A synthetic car body for paper 04 (Wang et al., Appl. Sci. 12, 7219, 2022).

The paper paints the roof of a car given as an STL file (Fig. 21) that is not published.
:func:`make_car_mesh` builds a reconstruction: a closed, outward-oriented triangle mesh
of a crossover-sized body (lower body, bonnet, boot, windscreen, rear window,
greenhouse and roof; no wheels, no mirrors), deterministic, in millimetres.

Frame: ground plane z = 0, x forward (the nose at +x), y to the left, the body's
bounding box centred on the z axis. The paper does not place the car explicitly; its
Table 2 circle centres suggest a platform frame with the long axis along y and the roof
in the positive quadrant, a transform the platform planner applies if it needs one.

Dimensions: length 4800, width 2000, roof crown 1600 above ground, ground clearance
220. The greenhouse starts at z = 1000 exactly (the paper's roof selection "z > 1000
mm", Sec. 6.1), so :data:`airis.painting.mesh.DEFAULT_ROOF` selects the greenhouse and
roof; its envelope in the xy-plane is about 2635 x 1959 mm (the paper's Fig. 26
rectangle) and its height 600 mm, just under the 602 mm working-cylinder height of
Eq. 13, as the paper's projection onto the xy-plane (Sec. 5.1) assumes.

Construction: a loft of 25 cross-sections (stations along x). Every section has the
same 36-point closed profile in (y, z): a fixed lower body (scaled to a plan-view taper
towards the ends) and an upper part that blends, with a smoothstep weight s(x), between
a cambered bonnet/boot top (s = 0) and the greenhouse (s = 1); the blend zones are the
windscreen (900 mm) and the rear window (600 mm). The two end sections are closed by
planar fans. The shipped ``airis/data/painting/car.stl`` was written by
``python -c "from airis.painting.car import write_car_stl; write_car_stl(path)"``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

from airis.core.results import atomic_write

LENGTH = 4800.0  #: body length [mm]
HALF_WIDTH = 1000.0  #: half the body width [mm]
GREENHOUSE_BASE_Z = 1000.0  #: height where the greenhouse (side glass) starts [mm]
ROOF_Z = 1600.0  #: roof crown above the ground [mm]

_WINDSCREEN = (520.0, 1370.0)  #: s = 1 at the first x, s = 0 at the second [mm]
_REAR_WINDOW = (-800.0, -1390.0)  #: s = 1 at the first x, s = 0 at the second [mm]
#: stations along x [mm] (nose at +x): boot, rear window, cabin, windscreen, bonnet
_STATIONS = (
    -2400.0, -2340.0, -2150.0, -1800.0,
    *np.linspace(_REAR_WINDOW[1], _REAR_WINDOW[0], 7).tolist(),
    -360.0, 80.0,
    *np.linspace(_WINDSCREEN[0], _WINDSCREEN[1], 8).tolist(),
    1750.0, 2150.0, 2340.0, 2400.0,
)  # fmt: skip

# Half profiles (y >= 0) as (y, z) for a full-width section; the lower body runs from
# the bottom centre to the shoulder start, the upper part from there to the crown.
_LOWER = np.array(
    [[0.0, 220.0], [600.0, 220.0], [900.0, 225.0], [975.0, 260.0], [1000.0, 330.0],
     [1000.0, 620.0], [1000.0, 900.0]]
)  # fmt: skip
_CABIN = np.array(
    [[995.0, 950.0], [987.0, 980.0], [979.5, GREENHOUSE_BASE_Z], [930.0, 1125.0],
     [880.0, 1250.0], [830.0, 1375.0], [780.0, 1500.0], [740.0, 1545.0], [660.0, 1575.0],
     [500.0, 1592.0], [250.0, 1599.0], [0.0, ROOF_Z]]
)  # fmt: skip
_HOOD_Y = np.array([995.0, 980.0, 955.0, 880.0, 800.0, 720.0, 640.0, 540.0, 420.0, 290.0,
                    150.0, 0.0])  # fmt: skip
_HOOD_RISE = 75.0  #: camber of the bonnet/boot above the shoulder start [mm]


def _smoothstep(t: np.ndarray) -> np.ndarray:
    t = np.clip(t, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def _blend(x: float) -> float:
    """Greenhouse weight s(x): 1 in the cabin, 0 over bonnet and boot."""
    front = (_WINDSCREEN[1] - x) / (_WINDSCREEN[1] - _WINDSCREEN[0])
    rear = (x - _REAR_WINDOW[1]) / (_REAR_WINDOW[0] - _REAR_WINDOW[1])
    return float(_smoothstep(np.array(min(front, rear))))


def _section(x: float) -> np.ndarray:
    """Closed profile (M, 2) in (y, z) at station ``x``, counter-clockwise seen from +x."""
    u = abs(x) / (LENGTH / 2.0)
    w = np.sqrt(1.0 - 0.35 * u**6)  # plan-view taper (y scale)
    end = _smoothstep(np.array((u - 0.8) / 0.2))  # 0 in the middle, 1 at the tips
    z_bottom = 220.0 + 80.0 * float(end)  # approach/departure angle
    z_shoulder = 900.0 - 100.0 * float(end)  # bonnet drops towards the nose
    lower = _LOWER.copy()
    lower[:, 0] *= w
    lower[:, 1] = z_bottom + (lower[:, 1] - 220.0) * (z_shoulder - z_bottom) / (900.0 - 220.0)
    y_hood = _HOOD_Y * w
    z_hood = z_shoulder + _HOOD_RISE * np.sqrt(1.0 - (_HOOD_Y / HALF_WIDTH) ** 6)
    hood = np.column_stack([y_hood, z_hood])
    cabin = _CABIN.copy()
    cabin[:, 0] *= w
    s = _blend(x)
    upper = (1.0 - s) * hood + s * cabin
    half = np.vstack([lower, upper])  # bottom centre ... crown, y >= 0
    # full loop: right side (y < 0) from the crown down to the bottom, then the left side
    right = half[::-1].copy()
    right[:, 0] *= -1.0
    return np.vstack([right[:-1], half[:-1]])  # crown and bottom centre appear once each


def make_car_mesh() -> trimesh.Trimesh:
    """The synthetic car body (closed, outward normals, mm, ground z = 0).

    Returns:
        A watertight :class:`trimesh.Trimesh` with 1800 faces (902 vertices).
    """
    sections = [_section(x) for x in _STATIONS]
    m = len(sections[0])
    n = len(sections)
    verts = [
        np.column_stack([np.full(m, x), sec]) for x, sec in zip(_STATIONS, sections, strict=True)
    ]
    caps = [v.mean(axis=0) for v in (verts[0], verts[-1])]
    vertices = np.vstack([*verts, *caps])
    j = np.arange(m)
    jn = (j + 1) % m
    faces = []
    for i in range(n - 1):
        a, b = i * m + j, i * m + jn
        c, d = (i + 1) * m + jn, (i + 1) * m + j
        faces.append(np.column_stack([a, b, c]))
        faces.append(np.column_stack([a, c, d]))
    rear_c, front_c = n * m, n * m + 1
    faces.append(np.column_stack([np.full(m, rear_c), jn, j]))
    faces.append(np.column_stack([np.full(m, front_c), (n - 1) * m + j, (n - 1) * m + jn]))
    mesh = trimesh.Trimesh(vertices=vertices, faces=np.vstack(faces), process=False)
    if mesh.volume < 0.0:  # orientation is fixed by construction; keep it outward regardless
        mesh.invert()
    return mesh


def write_car_stl(path: str | Path) -> Path:
    """Write :func:`make_car_mesh` as a compact ASCII STL (vertices to 0.01 mm).

    Args:
        path: output file.

    Returns:
        The path written.
    """
    mesh = make_car_mesh()
    tri = np.round(mesh.triangles, 2)
    normals = mesh.face_normals
    lines = ["solid airis_car"]
    for t, nrm in zip(tri, normals, strict=True):
        lines.append(f"facet normal {nrm[0]:.6f} {nrm[1]:.6f} {nrm[2]:.6f}")
        lines.append("outer loop")
        lines.extend(f"vertex {v[0]:.2f} {v[1]:.2f} {v[2]:.2f}" for v in t)
        lines.append("endloop")
        lines.append("endfacet")
    lines.append("endsolid airis_car")
    path = Path(path)
    with atomic_write(path) as fh:
        fh.write("\n".join(lines) + "\n")
    return path

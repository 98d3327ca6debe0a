"""Spray painting of large objects — Wang et al., "An Algorithm for Painting Large Objects
Based on a Nine-Axis UR5 Robotic Manipulator", Appl. Sci. 12, 7219 (2022); paper 04.

Modules:
    * :mod:`airis.painting.mesh`: STL input (Sec. 2.1) and the region to paint
      (Sec. 6.1's roof, z > 1000 mm);
    * :mod:`airis.painting.car`: the synthetic car body shipped as
      ``airis/data/painting/car.stl`` (the paper's car is not published);
    * :mod:`airis.painting.surface`: triangle filling (Sec. 2.2, Eqs. 1-3) and target
      normals (Sec. 2.3: facet normals, PCA over k-d-tree neighbourhoods, Eq. 4);
    * :mod:`airis.painting.poses`: target frames by Rodrigues' formula (Eq. 5);
    * :mod:`airis.painting.coverage`: spray spacing (Eq. 6) and compression (Eq. 7);
    * :mod:`airis.painting.deposition`: film thickness of a spray program (beyond the
      paper);
    * :mod:`airis.painting.nine_axis`: the nine-axis robot, Eq. 8 with Table 1's DH as
      printed; :mod:`airis.painting.ik`: the analytic IK (the standard UR closed form,
      ERRATA 04) and the choice of the closest solution; :mod:`airis.painting.sqp`: the
      SQP of Eqs. 20-22 for the non-recommended region;
    * :mod:`airis.painting.workspace`: the largest inscribed cylinder (Eq. 13);
    * :mod:`airis.painting.platform`: envelope rectangle, circle cover (Eq. 30), partition
      search and platform-stop order (exact enumeration);
    * :mod:`airis.painting.tours`: the spray-order solvers behind one protocol: the paper's
      GA (OX, roulette, elitism, Eq. 31), OR-Tools, nearest neighbour + 2-opt;
    * the system contract: :mod:`airis.painting.options` (:class:`Options`),
      :mod:`airis.painting.pipeline` (:func:`run`, the stages end to end),
      :mod:`airis.painting.result` (:class:`Result`: JSON, program CSV, run folder),
      :mod:`airis.painting.plot` and :mod:`airis.painting.reproduce` (``airis reproduce``).

ERRATA 04 choices: the subdivision stop test is the minimum altitude (Eqs. 1 and 3
differ by a factor of 4); Eq. 5's "rᵀ×r" is r rᵀ with r normalized, a = ±n0 handled;
Eq. 6 offers the exact lens overlap (default, d = 49.2 mm for r = 50, p = 0.4) and the
printed formula (d = 64.1 mm). Units: mm and rad.
"""

from airis.painting.car import make_car_mesh, write_car_stl
from airis.painting.coverage import (
    Compressed,
    compress,
    default_h_min,
    lattice_pitch,
    overlap_ratio,
    spacing,
)
from airis.painting.deposition import Thickness, dwell_from_speed, thickness_map
from airis.painting.mesh import (
    DEFAULT_ROOF,
    RegionSpec,
    car_stl_path,
    load_mesh,
    parse_region,
    select_faces,
)
from airis.painting.options import Options
from airis.painting.pipeline import run, run_on_mesh
from airis.painting.poses import rotation_between, spray_frames
from airis.painting.result import PROGRAM_COLUMNS, Result
from airis.painting.surface import (
    SurfacePoints,
    fill_triangles,
    min_altitude,
    orient_outward,
    subdivide,
    vertex_normals_pca,
)

__all__ = [
    "DEFAULT_ROOF",
    "PROGRAM_COLUMNS",
    "Compressed",
    "Options",
    "RegionSpec",
    "Result",
    "SurfacePoints",
    "Thickness",
    "car_stl_path",
    "compress",
    "default_h_min",
    "dwell_from_speed",
    "fill_triangles",
    "lattice_pitch",
    "load_mesh",
    "make_car_mesh",
    "min_altitude",
    "orient_outward",
    "overlap_ratio",
    "parse_region",
    "rotation_between",
    "run",
    "run_on_mesh",
    "select_faces",
    "spacing",
    "spray_frames",
    "subdivide",
    "thickness_map",
    "vertex_normals_pca",
    "write_car_stl",
]

"""Sampling-based path planning (paper 06: Kang, Choi & Jung 2021, "A Method of Enhancing
Rapidly-Exploring Random Tree Robot Path Planning Using Midpoint Interpolation").

RRT (Algorithms 1-2), post triangular processing and midpoint interpolation (Algorithms
3-5), the exact visibility-graph optimum for reference, the experiment of Tables 2-5 and
its figures (Figs. 9-12).

The system's face: :class:`~airis.planning.options.Options`,
:func:`~airis.planning.pipeline.run` → :class:`~airis.planning.result.Result`,
:func:`~airis.planning.reproduce.section`. Maps: :mod:`airis.planning.polygon_map`;
collision checks: :mod:`airis.planning.collision`; one trial and the statistics:
:mod:`airis.planning.trials`.

ERRATA 06 (see :mod:`airis.planning.paper`): Algorithm 1 never checks ``q_new → q_goal``
(we do) and the experiments keep the first complete path; Map 1's RRT length is 1944
(the text says 1994); Map 3's time is 133 % in Table 4 (the text: +16 %); the maps exist
only as figures and are reconstructed.
"""

from airis.planning.collision import MapCollision
from airis.planning.options import Options
from airis.planning.paper import PAPER_TABLES
from airis.planning.pipeline import run
from airis.planning.polygon_map import PolygonMap, load_map, resolve_map
from airis.planning.postprocess import (
    midpoint_interpolation,
    midpoint_interpolation_sweep,
    path_length,
    post_triangular,
    triangle_altitude,
)
from airis.planning.result import Result
from airis.planning.rrt import RRTOptions, RRTResult, Tree, rrt, rrt_map
from airis.planning.trials import METHODS, MethodStats
from airis.planning.visibility import OptimalPath, shortest_path

__all__ = [
    "METHODS",
    "PAPER_TABLES",
    "MapCollision",
    "MethodStats",
    "OptimalPath",
    "Options",
    "PolygonMap",
    "RRTOptions",
    "RRTResult",
    "Result",
    "Tree",
    "load_map",
    "midpoint_interpolation",
    "midpoint_interpolation_sweep",
    "path_length",
    "post_triangular",
    "resolve_map",
    "rrt",
    "rrt_map",
    "run",
    "shortest_path",
    "triangle_altitude",
]

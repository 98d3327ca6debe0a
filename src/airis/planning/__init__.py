"""Sampling-based path planning (paper 06: Kang, Choi & Jung 2021, "A Method of Enhancing
Rapidly-Exploring Random Tree Robot Path Planning Using Midpoint Interpolation").

RRT (Algorithms 1-2), post triangular processing and midpoint interpolation (Algorithms
3-5), the exact visibility-graph optimum for reference, the experiment of Tables 2-5 and
its figures. Maps: :mod:`airis.core.polygon_map`.
"""

from airis.planning.experiment import METHODS, MethodStats, TrialsResult, run_trials
from airis.planning.paper import PAPER_TABLES
from airis.planning.postprocess import (
    midpoint_interpolation,
    midpoint_interpolation_sweep,
    path_length,
    post_triangular,
    triangle_altitude,
)
from airis.planning.rrt import RRTOptions, RRTResult, Tree, rrt, rrt_map
from airis.planning.visibility import OptimalPath, shortest_path

__all__ = [
    "METHODS",
    "PAPER_TABLES",
    "MethodStats",
    "OptimalPath",
    "RRTOptions",
    "RRTResult",
    "Tree",
    "TrialsResult",
    "midpoint_interpolation",
    "midpoint_interpolation_sweep",
    "path_length",
    "post_triangular",
    "rrt",
    "rrt_map",
    "run_trials",
    "shortest_path",
    "triangle_altitude",
]

"""Robot-assisted inspection of wind-turbine blades with an autonomous mobile manipulator,
paper 02 of the book: Engemann, Cönen, Dawar, Du & Kallweit (2021), "A Robot-Assisted
Large-Scale Inspection of Wind Turbine Blades in Manufacturing Using an Autonomous Mobile
Manipulator".

What is implemented, by the paper's sections and equations:

* Sec. 2.1, Eqs. 1-2, Fig. 3: the layered zone costmap -- static layer, corridor /
  restricted / station / prohibition zones, guard rail, human and obstacle layers,
  inflation (:mod:`airis.inspection.layers` over :mod:`airis.core.costmap`, maps through
  :mod:`airis.core.occupancy_grid`, zones YAML :mod:`airis.inspection.zones`);
* Sec. 2.2, Eqs. 3-4, Algorithm 1: A*, Dijkstra, A*_zone and Dijkstra_zone, the right-hand
  driving cells applied during expansion (:mod:`airis.inspection.lane_rule`,
  :mod:`airis.inspection.planners`, the kernel :mod:`airis.core.grid_search`);
* Sec. 3.1, Eq. 5, Tables 1-2, Figs. 11-12: ten seeded synthetic halls with ten start-goal
  tuples each, generated right-hand references and aMSE (:mod:`airis.inspection.hall`,
  :mod:`airis.inspection.reference`, :mod:`airis.inspection.metrics`,
  :mod:`airis.inspection.evaluation`), peers in :mod:`airis.inspection.peer`;
* Sec. 2.3.1-2.3.2, Figs. 7-8: RGB-D clouds, voxel down-sampling and a smoothing B-spline
  surface, grid waypoints shifted along the normal with z = −normal
  (:mod:`airis.inspection.camera`, :mod:`airis.inspection.surface`,
  :mod:`airis.inspection.waypoints`), judged on the true mesh
  (:mod:`airis.inspection.accuracy`);
* Sec. 2.3.3, Algorithm 2: Christofides' tour, then 2-opt/Or-opt, LKH-3 as the peer
  (:mod:`airis.core.tours`);
* Sec. 2.3.4, 3.2, Eq. 6, Algorithm 3, Figs. 14-15: the UR5 workspace analysis, the
  segmentation into subsegments and the platform poses (:mod:`airis.inspection.workspace`,
  :mod:`airis.inspection.segmentation`), the blade-tip mould (:mod:`airis.inspection.mould`)
  and the UR5 program (:mod:`airis.inspection.program`);
* Sec. 2.4, Fig. 10: the nested state machine of the mission
  (:mod:`airis.inspection.state_machine`, :mod:`airis.inspection.mission`,
  :mod:`airis.inspection.workshop`).

ERRATA 02's choices: Algorithm 1's handedness is pinned in the y-up map frame (the printed
indices are left-hand there, kept as ``algorithm1="printed"``) and its missing else is read
as "cells outside the corridor use Eq. 3"; Ω_mv = 50 (ROS global_planner's neutral cost),
0.05 m cells, Euclidean edges for Christofides, the waypoint x axis along the grid rows;
aMSE is reported in m². Eq. 4's M_Corridor is read as the cost of a step into a corridor
cell (M + Ω_mv), so a lane step costs 15 (``lane_cost``; 2.5, the costmap value alone,
makes the lanes almost free and Dijkstra_zone follows them around whole blocks). The halls
and their references are generated, the paper's are not published.
"""

"""Robot placement for minimum joint wear — Kot et al., "Method for Robot Manipulator
Joint Wear Reduction by Finding the Optimal Robot Placement in a Robotic Cell",
Appl. Sci. 11, 5398 (2021); paper 12 of the book.

Implements:
    * Eq. 4 (W_j = Σ|τ_i ω_i|Δt), Eq. 5 (w_j = W_j / (τ_mj ω_mj)), Eqs. 6-8 (A, σ,
      f_f = A/2 + σ/2) and Eqs. 9-10 (imp_W^B, imp_A^B) in :mod:`airis.placement.wear`;
    * the candidate evaluation (IK along the path, limits, collision, RNEA) in
      :mod:`airis.placement.evaluate`;
    * the exhaustive 3-D grid (Sec. 2.2, s = 0.03 m) and a CMA-ES search (the
      Discussion's suggestion of a global optimizer) in :mod:`airis.placement.search`;
    * the ten runs A1 ... E2 (:mod:`airis.placement.scenarios`) and the Table 2
      reproduction (:mod:`airis.placement.reproduce`);
    * the system contract: the run's parameters (:mod:`airis.placement.options`), the
      one way to run it (:mod:`airis.placement.pipeline`) and its outcome
      (:mod:`airis.placement.result`);
    * what only placement uses: the cell YAML (:mod:`airis.placement.cell`), the coal
      collision world (:mod:`airis.placement.collision`), line/arc/dwell tool paths
      (:mod:`airis.placement.paths`), IK branch tracking and joint-limit fitting
      (:mod:`airis.placement.branches`) and the MuJoCo inverse-dynamics cross-check
      (:mod:`airis.placement.validation`).

ERRATA 12 choices: w_j uses the paper's Table 1 ratings for the UR3
(56/56/28/12/12/12 N·m, π/π/π/2π/2π/2π rad/s), not the URDF's effort limits; the range of
imp_W^B is Table 2's 51.0-80.3 % (the Discussion's 54 % contradicts it); the paper's
trajectories exist only in Fig. 3, so the shipped paths are our own.

Choices where the paper is silent (all named options): the IK is analytic and every
continuous branch is evaluated, keeping the least-wear valid one (the paper used
CoppeliaSim's seeded pseudo-inverse IK); sampling step ``dt`` = 0.01 s and peak tool
acceleration 1 m/s² for the shipped paths; joint velocities and accelerations by
second-order finite differences; the velocity-limit check uses the ratings' ω_m
(``velocity_limits="ratings"``, or ``"urdf"``); Δt in Eq. 4 are trapezoidal weights;
gravity −9.81 m/s² along base z; the base is upright, its axes parallel to the world's.
"""

from airis.placement.evaluate import (
    CandidateResult,
    PlacementEvaluator,
    PlacementOptions,
    PlacementProblem,
    Reason,
)
from airis.placement.search import PlacementResult, Region, cmaes_search, grid_search
from airis.placement.wear import RATINGS, JointRatings, improvement, joint_work, wear_score

__all__ = [
    "RATINGS",
    "CandidateResult",
    "JointRatings",
    "PlacementEvaluator",
    "PlacementOptions",
    "PlacementProblem",
    "PlacementResult",
    "Reason",
    "Region",
    "cmaes_search",
    "grid_search",
    "improvement",
    "joint_work",
    "wear_score",
]

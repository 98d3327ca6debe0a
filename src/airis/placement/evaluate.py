"""Evaluation of one candidate base location: IK, validity checks, dynamics, wear.

For a base position p (base axes parallel to the world's) the evaluator

1. rejects p when the base origin is inside an obstacle or the mount link (``base_link``)
   intersects one (resting on the table top is allowed), and at once when a wrist point
   of the path is beyond the arm's reach bound (a sound necessary condition for the UR
   geometry, see :func:`wrist_reach_bound`), or when IK fails on every 8th sample;
2. solves the analytic UR IK for every sample (all 8 solutions, vectorized);
3. follows every solution of the first sample along the path, always taking the
   nearest solution (:func:`airis.placement.branches.track_branches`); a branch that must
   jump more than ``continuity_factor · ω_lim · Δt`` in one step is discontinuous
   (it passes a singularity) and is rejected as a velocity-limit violation;
4. for each continuous branch: shifts joints by 2πk into the position limits,
   differentiates q twice (:mod:`airis.core.differentiation`), checks |q̇| ≤ ω_lim,
   checks collisions (robot-cell and self) on every 8th sample — a hit there is a real
   collision — and for the survivors computes τ by RNEA (gravity −9.81 m/s² along base
   z) and the wear score (Eqs. 4-8);
5. checks the surviving branches for collision at the remaining samples (spaced by
   ``collision_resolution`` in joint space) in order of increasing f_f and keeps the
   first collision-free one: the least-wear valid branch.

The paper used CoppeliaSim's seeded pseudo-inverse IK, i.e. one branch per location;
evaluating every continuous branch and keeping the least-wear one is our choice (the
integrator would program the robot in that configuration).
"""

from __future__ import annotations

import hashlib
import logging
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Literal

import numpy as np

from airis.core.checks import require_choice, require_finite
from airis.core.differentiation import velocity_acceleration
from airis.core.executor import worker_cache
from airis.core.robot import RobotModel, collision_exclusions_srdf, example_robot_urdf, load_urdf
from airis.core.trajectory import PoseTrajectory
from airis.core.ur_ik import URKinematics
from airis.placement.branches import limit_fit, track_branches
from airis.placement.cell import Cell
from airis.placement.collision import CollisionChecker, CollisionHit
from airis.placement.wear import JointRatings, WearScore, joint_work, wear_score

logger = logging.getLogger(__name__)


class Reason(StrEnum):
    """Why a candidate is invalid, from loosest to tightest: a candidate that fails a later
    reason passed the earlier ones on some branch (the base-in-obstacle test, checked first
    because it is cheap, counts as a collision)."""

    REACH = "reach"
    JOINT_LIMIT = "joint_limit"
    VELOCITY_LIMIT = "velocity_limit"
    COLLISION = "collision"


REASON_TEXT = {
    Reason.REACH: "reach",
    Reason.JOINT_LIMIT: "joint limit",
    Reason.VELOCITY_LIMIT: "velocity limit",
    Reason.COLLISION: "collision",
}


@dataclass(frozen=True)
class PlacementOptions:
    """Options of the evaluation; the paper leaves all of these unstated.

    Attributes:
        velocity_limits: ``"ratings"`` checks |q̇| against the ratings' ω_m (Table 1 for
            the UR3), ``"urdf"`` against the URDF's velocity limits.
        continuity_factor: a branch step larger than this × ω_lim × Δt is a discontinuity.
        self_collision: also check link-link collisions.
        gravity: magnitude of gravity along −z of the base [m/s²].
        collision_resolution: collisions are checked at the samples of a branch spaced so
            that no joint moves more than this between two checked samples (plus at most
            one sample step; every sample where the joints move faster) [rad]; 0 checks
            every sample. As OMPL's "longest valid segment", the resolution is a joint-space
            distance, not a sample count; 0.01 rad moves no point of a UR3 more than about
            5 mm (MoveIt's default, 0.5 % of the joint-space extent, is about 0.15 rad).
    """

    velocity_limits: Literal["ratings", "urdf"] = "ratings"
    continuity_factor: float = 2.0
    self_collision: bool = True
    gravity: float = 9.81
    collision_resolution: float = 0.01

    def __post_init__(self) -> None:
        require_finite("collision_resolution", self.collision_resolution, lo=0.0)
        require_choice("velocity_limits", self.velocity_limits, ("ratings", "urdf"))
        require_finite("continuity_factor", self.continuity_factor, lo=1.0, lo_open=True)
        require_finite("gravity", self.gravity, lo=0.0)


@dataclass(frozen=True)
class PlacementProblem:
    """Everything a worker needs to evaluate candidates (picklable).

    Attributes:
        robot: robot name (``ur3``, ``ur5``, ``ur10``): the UR family of the analytic IK.
        trajectory: T_world_tool0 over time.
        cell: obstacles in the world frame.
        ratings: τ_m, ω_m of Eq. 5.
        options: evaluation options.
        urdf: URDF path (default: example-robot-data's ``<robot>_robot.urdf``).
        tool_frame: frame the trajectory prescribes.
    """

    robot: str
    trajectory: PoseTrajectory
    cell: Cell
    ratings: JointRatings
    options: PlacementOptions = field(default_factory=PlacementOptions)
    urdf: str | None = None
    tool_frame: str = "tool0"

    def key(self) -> str:
        """A stable hash identifying this problem (for per-worker caches)."""
        h = hashlib.sha1()
        h.update(repr((self.robot, self.urdf, self.tool_frame, self.options)).encode())
        h.update(repr(self.cell.to_dict()).encode())
        for a in (
            self.trajectory.t,
            self.trajectory.positions,
            self.trajectory.quaternions,
            self.ratings.torque,
            self.ratings.velocity,
        ):
            h.update(np.ascontiguousarray(a).tobytes())
        return h.hexdigest()

    def urdf_path(self) -> str:
        return self.urdf or str(example_robot_urdf(self.robot))


@dataclass(frozen=True)
class CandidateResult:
    """Outcome for one base location.

    Attributes:
        base: base position in the world [m].
        valid: whether some branch passes every check.
        reason: the tightest check that failed (None when valid).
        detail: a short human-readable explanation of the failure.
        f_f: fitness (Eq. 8) of the least-wear valid branch (nan if invalid).
        A: mean relative wear (Eq. 6).
        sigma: std of relative wear (Eq. 7).
        wear: w_j (Eq. 5) per joint.
        work: W_j (Eq. 4) per joint [J].
        q_start: joint vector at t = 0 of the chosen branch [rad].
        branches: number of continuous IK branches followed.
        valid_branches: number of branches within position and velocity limits and free of
            collision at the coarse samples (every 8th); the full collision check runs
            lazily, only until the least-wear collision-free branch is found.
        max_velocity_ratio: max_j,i |q̇_ij| / ω_lim,j on the chosen branch.
        max_torque_ratio: max_j,i |τ_ij| / τ_m,j on the chosen branch (reported, not a check).
        reach_fraction: fraction of samples with an IK solution (for penalties).
    """

    base: np.ndarray
    valid: bool
    reason: Reason | None = None
    detail: str = ""
    f_f: float = float("nan")
    A: float = float("nan")
    sigma: float = float("nan")
    wear: np.ndarray = field(default_factory=lambda: np.full(6, np.nan))
    work: np.ndarray = field(default_factory=lambda: np.full(6, np.nan))
    q_start: np.ndarray = field(default_factory=lambda: np.full(6, np.nan))
    branches: int = 0
    valid_branches: int = 0
    max_velocity_ratio: float = float("nan")
    max_torque_ratio: float = float("nan")
    reach_fraction: float = 0.0


@dataclass(frozen=True)
class JointTrace:
    """Joint-space time series of a chosen branch (for plots like the paper's Fig. 8).

    Attributes:
        t: time [s]; q, qd, qdd: joint position [rad], velocity [rad/s], acceleration
        [rad/s²]; tau: joint torque [N·m]; all (N, 6).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray


def wrist_reach_bound(kin: URKinematics) -> float:
    """Upper bound on |o_5 − o_1| for a UR arm [m].

    o_1 is the shoulder point (0, 0, d1) of the DH base, o_5 the wrist point (origin of
    DH frame 5, at d6 behind the flange along its z axis). Joints 2-4 are parallel, so
    o_5 − o_1 = (planar part of length ≤ |a2| + |a3| + d5) + d4 along the joint-2 axis.
    """
    return float(np.hypot(abs(kin.a2) + abs(kin.a3) + abs(kin.d5), abs(kin.d4)))


def collision_samples(q: np.ndarray, resolution: float) -> np.ndarray:
    """Indices of the samples of a joint path (N, n) at which to check collisions [-].

    Between two consecutive returned indices a < b the accumulated max-joint motion
    Σ_i max_j |q_{i+1,j} − q_{i,j}| is at most ``resolution`` plus one sample step, so no
    joint moves farther than that between checks; the first and last samples are always
    included. ``resolution`` = 0 returns every sample.
    """
    n = len(q)
    if resolution <= 0 or n <= 2:
        return np.arange(n)
    cum = np.r_[0.0, np.cumsum(np.abs(np.diff(q, axis=0)).max(axis=1))]
    marks = np.arange(0.0, cum[-1] + resolution, resolution)
    idx = np.searchsorted(cum, marks, side="right") - 1
    return np.unique(np.r_[0, idx, n - 1])


def _hull_vertices(points: np.ndarray) -> np.ndarray:
    """Vertices of the convex hull of points (N, 3); all points if degenerate (flat)."""
    from scipy.spatial import ConvexHull, QhullError

    try:
        return points[ConvexHull(points, qhull_options="QJ").vertices]
    except (QhullError, ValueError):
        return points


class PlacementEvaluator:
    """Evaluates base locations for one problem; build once per worker process."""

    def __init__(self, problem: PlacementProblem):
        self.problem = problem
        urdf = problem.urdf_path()
        self.robot: RobotModel = load_urdf(urdf, name=problem.robot, with_collision=False)
        self.robot.set_gravity(np.array([0.0, 0.0, -problem.options.gravity]))
        self.kin = URKinematics.from_robot(self.robot, problem.robot, tool_frame=problem.tool_frame)
        self.checker = CollisionChecker.from_urdf(
            urdf,
            problem.cell.obstacles,
            self_collision=problem.options.self_collision,
            srdf=collision_exclusions_srdf(problem.robot),
        )
        traj = problem.trajectory
        self.t = np.asarray(traj.t, dtype=float)
        self.T_world_tool = traj.matrices()
        ratings = problem.ratings
        if problem.options.velocity_limits == "ratings":
            self.omega_lim = np.asarray(ratings.velocity, dtype=float)
        else:
            self.omega_lim = self.robot.limits.velocity.copy()
        self.lower = self.robot.limits.lower
        self.upper = self.robot.limits.upper
        dt_max = float(np.max(np.diff(self.t)))
        self.max_step = problem.options.continuity_factor * self.omega_lim * dt_max
        # Wrist points o_5 in the world, for the reach bound: T_world_dh5 = T_world_tool ·
        # inv(T_flange_tool) · Tz(−d6).
        T_world_flange = self.T_world_tool @ np.linalg.inv(self.kin.T_flange_tool)
        o5_dh = T_world_flange[:, :3, 3] - self.kin.d6 * T_world_flange[:, :3, 2]
        # o_1 in the base frame: T_base_dh · (0, 0, d1).
        self.o1_base = (self.kin.T_base_dh @ np.array([0.0, 0.0, self.kin.d1, 1.0]))[:3]
        self.o5_world = o5_dh
        self.o5_hull = _hull_vertices(o5_dh)
        hull = self.o5_hull
        # extreme hull vertices along the axes and the diagonals, and a bounding sphere
        dirs = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1], [1, 1, -1], [1, -1, 1],
                         [-1, 1, 1]], dtype=float)  # fmt: skip
        proj = hull @ dirs.T
        self._extreme = np.unique(np.r_[proj.argmin(axis=0), proj.argmax(axis=0)])
        centre = (hull.min(axis=0) + hull.max(axis=0)) / 2
        self._sphere = (centre, float(np.linalg.norm(hull - centre, axis=1).max()))
        self.reach = wrist_reach_bound(self.kin) + 1e-9
        # samples for the early reach test (every 8th and the last)
        self.probe = np.unique(np.r_[np.arange(0, len(self.t), 8), len(self.t) - 1])

    # -- helpers ---------------------------------------------------------------------
    def within_reach_bound(self, bases: np.ndarray) -> np.ndarray:
        """Vectorized necessary reach test for many base positions (M, 3) → (M,) bool.

        The farthest wrist point from any base lies on the convex hull of the wrist
        points, so only the hull vertices are tested (exact, not an approximation).
        """
        bases = np.atleast_2d(bases)
        shoulder = bases + self.o1_base
        V = self.o5_hull
        r2 = self.reach**2
        # Exact shortcuts before the full test: beyond reach of one extreme vertex is
        # out (the same squared distances as the full test's), within reach of the
        # hull's bounding sphere is in (with a margin for rounding); the rest is tested
        # against every vertex.
        d2 = ((V[self._extreme][None, :, :] - shoulder[:, None, :]) ** 2).sum(axis=2)
        out = d2.max(axis=1) <= r2
        centre, radius = self._sphere
        inside = np.linalg.norm(shoulder - centre, axis=1) + radius <= self.reach - 1e-9
        rest = np.flatnonzero(out & ~inside)
        for k in range(0, len(rest), 4096):
            idx = rest[k : k + 4096]
            d2 = ((V[None, :, :] - shoulder[idx, None, :]) ** 2).sum(axis=2)
            out[idx] = d2.max(axis=1) <= r2
        return out

    def _solve(self, base: np.ndarray) -> np.ndarray:
        T = self.T_world_tool.copy()
        T[:, :3, 3] -= base
        return self.kin.ik(T)

    # -- main ------------------------------------------------------------------------
    def evaluate(self, base, *, trace: bool = False):
        """Evaluate one base position (3,) [m]; returns CandidateResult (and JointTrace)."""
        base = np.asarray(base, dtype=float).reshape(3)
        res, tr = self._evaluate(base, trace)
        return (res, tr) if trace else res

    def _evaluate(self, base: np.ndarray, trace: bool):
        fail = {"base": base, "valid": False}
        inside = self.checker.base_inside(base)
        if inside is not None:
            return CandidateResult(
                **fail, reason=Reason.COLLISION, detail=f"base inside obstacle {inside!r}"
            ), None
        hit_base = self.checker.mount_collision(base)
        if hit_base is not None:
            return CandidateResult(
                **fail,
                reason=Reason.COLLISION,
                detail=f"{self.checker.mount_link} intersects obstacle {hit_base!r}",
            ), None
        if not self.within_reach_bound(base[None])[0]:
            return CandidateResult(
                **fail, reason=Reason.REACH, detail="path beyond the arm's reach"
            ), None
        # early reject on a strided subset of the samples, then the full IK
        T = self.T_world_tool[self.probe].copy()
        T[:, :3, 3] -= base
        probe_ok = ~np.isnan(self.kin.ik(T)[..., 0])
        if not probe_ok.any(axis=1).all():
            i = int(self.probe[np.argmin(probe_ok.any(axis=1))])
            return CandidateResult(
                **fail,
                reason=Reason.REACH,
                detail=f"no IK solution at t = {self.t[i]:.3f} s",
                reach_fraction=float(probe_ok.any(axis=1).mean()),
            ), None
        sols = self._solve(base)
        ok = ~np.isnan(sols[..., 0])
        reachable = ok.any(axis=1)
        reach_fraction = float(reachable.mean())
        if not reachable.all():
            i = int(np.argmin(reachable))
            return CandidateResult(
                **fail,
                reason=Reason.REACH,
                detail=f"no IK solution at t = {self.t[i]:.3f} s",
                reach_fraction=reach_fraction,
            ), None
        bs = track_branches(sols, self.max_step)
        # The tightest failure so far: (reason, detail, closeness) — for velocity the
        # smallest overshoot wins, so the message names the nearest-to-valid branch.
        worst, detail, v_best = Reason.REACH, "every IK branch breaks (singularity)", np.inf
        broken = bs.broken_at[bs.broken_at >= 0]
        if len(broken):
            worst = Reason.VELOCITY_LIMIT
            t_break = self.t[int(broken.max())]
            detail = f"IK branch discontinuous at t = {t_break:.3f} s (singularity)"
        candidates: list[tuple[WearScore, np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []
        hit: CollisionHit | None = None
        branches = bs.continuous
        for q_path in branches:
            fit = limit_fit(q_path, self.lower, self.upper)
            if fit.q is None:
                if worst == Reason.REACH:
                    worst = Reason.JOINT_LIMIT
                    detail = f"joint {fit.failed_joint + 1} cannot stay within its position limits"
                continue
            q = fit.q
            qd, qdd = velocity_acceleration(self.t, q)
            ratio = np.abs(qd) / self.omega_lim
            vmax = float(ratio.max())
            if vmax > 1.0 + 1e-9:
                if worst != Reason.COLLISION and vmax < v_best:
                    v_best = vmax
                    j = int(np.argmax(ratio.max(axis=0)))
                    worst = Reason.VELOCITY_LIMIT
                    detail = (
                        f"joint {j + 1} needs {vmax:.3f}x its velocity limit "
                        f"({self.omega_lim[j]:.3f} rad/s)"
                    )
                continue
            # Coarse collision pass on every 8th sample: a hit there is a real collision,
            # so the branch is dropped before its (more costly) dynamics.
            coarse = self.checker.first_collision(q[self.probe], base)
            if coarse is not None:
                hit = hit or coarse._replace(sample=int(self.probe[coarse.sample]))
                continue
            tau = self.robot.rnea_batch(q, qd, qdd)
            score = wear_score(joint_work(tau, qd, self.t), self.problem.ratings)
            candidates.append((score, q, qd, qdd, tau))
        n_branches = len(branches)

        def failed(hit: CollisionHit | None) -> tuple[CandidateResult, None]:
            reason, text = worst, detail
            if hit is not None:  # collision is the last check: the tightest reason
                reason = Reason.COLLISION
                text = f"{hit.first} hits {hit.second} at t = {self.t[hit.sample]:.3f} s"
            return CandidateResult(
                **fail,
                reason=reason,
                detail=text,
                branches=n_branches,
                reach_fraction=reach_fraction,
            ), None

        if not candidates:
            return failed(hit)
        # Collision last, lazily, in order of increasing f_f.
        candidates.sort(key=lambda c: c[0].f_f)
        chosen = None
        for c in candidates:
            # the probe samples passed the coarse check already
            rest = np.setdiff1d(
                collision_samples(c[1], self.problem.options.collision_resolution),
                self.probe,
                assume_unique=True,
            )
            hit_c = None
            if len(rest):
                hit_c = self.checker.first_collision(c[1][rest], base)
            if hit_c is not None:
                hit_c = hit_c._replace(sample=int(rest[hit_c.sample]))
            if hit_c is None:
                chosen = c
                break
            hit = hit or hit_c
        if chosen is None:
            return failed(hit)
        score, q, qd, qdd, tau = chosen
        result = CandidateResult(
            base=base,
            valid=True,
            f_f=score.f_f,
            A=score.A,
            sigma=score.sigma,
            wear=score.w,
            work=score.w * self.problem.ratings.torque * self.problem.ratings.velocity,
            q_start=q[0].copy(),
            branches=n_branches,
            valid_branches=len(candidates),
            max_velocity_ratio=float((np.abs(qd) / self.omega_lim).max()),
            max_torque_ratio=float((np.abs(tau) / self.problem.ratings.torque).max()),
            reach_fraction=reach_fraction,
        )
        tr = JointTrace(self.t, q, qd, qdd, tau) if trace else None
        return result, tr


def evaluator_for(problem: PlacementProblem) -> PlacementEvaluator:
    """The per-process cached evaluator of ``problem``."""
    return worker_cache(("placement", problem.key()), lambda: PlacementEvaluator(problem))


def evaluate_bases(problem: PlacementProblem, bases: np.ndarray) -> list[CandidateResult]:
    """Evaluate many base positions (M, 3); a top-level function for executors."""
    ev = evaluator_for(problem)
    return [ev.evaluate(b) for b in np.atleast_2d(bases)]

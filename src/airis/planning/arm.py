"""Joint-space demonstration for paper 06 (Kang, Choi & Jung 2021): the post-processor is generic.

Post-triangular pruning and midpoint interpolation (Algorithms 3-5) only need waypoints and an
edge check, so they work unchanged in the configuration space of a planar N-link arm. This module
plans with :func:`~airis.planning.rrt.rrt` in joint space and smooths the joint path.

Choices:
    * Arm: a planar serial chain, joint angles relative to the previous link, link ``i`` from
      joint ``i`` to joint ``i + 1``; no self-collision (links may cross in the plane).
    * Workspace: the polygon obstacles and bounds of a :class:`PolygonMap`, checked by
      :class:`MapCollision` with each link as a line segment (a link leaving the bounds collides).
    * Edge check in joint space: configurations are interpolated linearly with a joint step of at
      most ``resolution`` [rad] (default 0.01) and all links of all intermediate configurations
      go to one vectorized :meth:`MapCollision.segments_free` call. Between checked
      configurations a point of the arm at distance ``r_j`` from joint ``j`` moves at most
      ``Σ_j |Δq_j| r_j``, so no point is farther than ``δ = resolution / 2 · Σ_j R_j`` from its
      place in the nearest checked configuration (``R_j``: the links' length beyond joint ``j``;
      2.5 px for the default arm). The checked links are tested against the obstacles grown
      by ``δ`` (shapely mitre buffer, which contains the round one) and bounds shrunk by ``δ``,
      which makes the check conservative: an accepted edge is free for every intermediate
      configuration, not only the sampled ones. Single configurations (:meth:`configs_free`)
      are checked against the true obstacles.
    * Lengths: Euclidean length of the joint path [rad]; ε of the midpoint interpolation is a
      joint-space distance too (default 0.05 rad).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from airis.errors import InfeasibleError, InputError
from airis.planning.collision import MapCollision
from airis.planning.polygon_map import PolygonMap, circle_polygon
from airis.planning.postprocess import midpoint_interpolation, path_length, post_triangular
from airis.planning.rrt import RRTOptions, RRTResult, rrt


@dataclass(frozen=True)
class PlanarArm:
    """A planar serial arm of revolute joints.

    Attributes:
        lengths: link lengths [workspace units], one per joint.
        base: position of the first joint in the workspace.
    """

    lengths: tuple[float, ...]
    base: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        lengths = tuple(float(v) for v in self.lengths)
        if not lengths or not all(math.isfinite(v) and v > 0 for v in lengths):
            raise InputError(f"arm link lengths must be positive, got {self.lengths}")
        base = tuple(float(v) for v in self.base)
        if len(base) != 2 or not all(math.isfinite(v) for v in base):
            raise InputError(f"arm base must be a finite (x, y), got {self.base}")
        object.__setattr__(self, "lengths", lengths)
        object.__setattr__(self, "base", base)

    @property
    def dof(self) -> int:
        """Number of joints."""
        return len(self.lengths)

    @property
    def reach(self) -> float:
        """Distance from the base to the fully stretched tip."""
        return float(sum(self.lengths))

    def joint_positions(self, q: np.ndarray) -> np.ndarray:
        """Forward kinematics of every joint and the tip.

        Args:
            q: (..., dof) joint angles [rad].

        Returns:
            (..., dof + 1, 2) positions of joint 0 (the base), ..., joint dof - 1 and the tip.
        """
        q = np.asarray(q, dtype=float)
        if q.shape[-1] != self.dof:
            raise ValueError(f"expected {self.dof} joint angles, got shape {q.shape}")
        theta = np.cumsum(q, axis=-1)  # absolute link angles
        L = np.asarray(self.lengths)
        steps = np.stack([L * np.cos(theta), L * np.sin(theta)], axis=-1)  # (..., dof, 2)
        zero = np.zeros((*q.shape[:-1], 1, 2))
        return np.asarray(self.base) + np.concatenate([zero, np.cumsum(steps, axis=-2)], axis=-2)

    def links(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Link segments: (..., dof, 2) start points and (..., dof, 2) end points."""
        P = self.joint_positions(q)
        return P[..., :-1, :], P[..., 1:, :]


@dataclass(frozen=True)
class ArmProblem:
    """A joint-space planning problem for a :class:`PlanarArm` among polygon obstacles.

    Attributes:
        arm: the arm.
        workspace: bounds and obstacles (its own start/goal are not used).
        q_start: (dof,) start configuration [rad].
        q_goal: (dof,) goal configuration [rad].
        lower: (dof,) lower joint limits [rad].
        upper: (dof,) upper joint limits [rad].
        resolution: largest joint step between checked configurations on an edge [rad].
    """

    arm: PlanarArm
    workspace: PolygonMap
    q_start: np.ndarray
    q_goal: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    resolution: float = 0.01
    collision: MapCollision = field(init=False, repr=False, compare=False)
    swept_collision: MapCollision = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        n = self.arm.dof
        for name in ("q_start", "q_goal", "lower", "upper"):
            v = np.array(getattr(self, name), dtype=float)
            if v.shape != (n,) or not np.all(np.isfinite(v)):
                raise InputError(f"{name} must be {n} finite joint values, got {v.tolist()}")
            v.setflags(write=False)
            object.__setattr__(self, name, v)
        if not np.all(self.lower < self.upper):
            raise InputError(f"joint limits need lower < upper, got {self.lower} and {self.upper}")
        if not (math.isfinite(self.resolution) and self.resolution > 0):
            raise InputError(f"resolution must be positive [rad], got {self.resolution}")
        object.__setattr__(self, "collision", MapCollision(self.workspace))
        object.__setattr__(self, "swept_collision", _grown(self.workspace, self.margin))
        for name in ("q_start", "q_goal"):
            q = getattr(self, name)
            if np.any(q < self.lower) or np.any(q > self.upper):
                raise InputError(f"{name} {q.tolist()} is outside the joint limits")
            if not self.configs_free(q[None])[0]:
                raise InputError(f"{name} {q.tolist()} puts the arm in collision")
            if not self.segment_free(q, q):
                raise InputError(
                    f"{name} {q.tolist()} leaves the arm closer than the edge check's margin "
                    f"{self.margin:.3g} to an obstacle or the bounds; use a finer resolution"
                )

    @property
    def margin(self) -> float:
        """δ: how far an arm point can be from the nearest checked configuration on an edge."""
        beyond = np.cumsum(np.asarray(self.arm.lengths)[::-1])  # R_j, link length beyond joint j
        return 0.5 * self.resolution * float(beyond.sum())

    def configs_free(self, Q: np.ndarray) -> np.ndarray:
        """(m,) bool: configurations of (m, dof) ``Q`` whose links are all collision-free."""
        Q = np.asarray(Q, dtype=float).reshape(-1, self.arm.dof)
        A, B = self.arm.links(Q)
        free = self.collision.segments_free(A.reshape(-1, 2), B.reshape(-1, 2))
        return np.asarray(free, dtype=bool).reshape(len(Q), self.arm.dof).all(axis=1)

    def edge_configs(self, qa: np.ndarray, qb: np.ndarray) -> np.ndarray:
        """(k, dof) configurations along the joint-space edge, at most ``resolution`` apart."""
        qa, qb = np.asarray(qa, dtype=float), np.asarray(qb, dtype=float)
        n = max(1, math.ceil(float(np.max(np.abs(qb - qa))) / self.resolution))
        t = np.arange(n + 1) / n
        return qa + t[:, None] * (qb - qa)

    def segment_free(self, qa: np.ndarray, qb: np.ndarray) -> bool:
        """Whether the straight joint-space edge from ``qa`` to ``qb`` is collision-free.

        All intermediate configurations are checked in one vectorized call.
        """
        Q = self.edge_configs(qa, qb)
        A, B = self.arm.links(Q)
        free = self.swept_collision.segments_free(A.reshape(-1, 2), B.reshape(-1, 2))
        return bool(np.all(free))

    def segments_free(self, QA: np.ndarray, QB: np.ndarray) -> np.ndarray:
        """(N,) bool: :meth:`segment_free` of each edge ``QA[i] → QB[i]``, in one call.

        The intermediate configurations of all edges are checked in one vectorized call.
        """
        n_dof = self.arm.dof
        QA = np.asarray(QA, dtype=float).reshape(-1, n_dof)
        QB = np.asarray(QB, dtype=float).reshape(-1, n_dof)
        if QA.shape != QB.shape:
            raise ValueError(f"QA and QB must have the same shape, got {QA.shape}, {QB.shape}")
        if len(QA) == 0:
            return np.zeros(0, dtype=bool)
        D = QB - QA
        steps = np.maximum(1, np.ceil(np.abs(D).max(axis=1) / self.resolution)).astype(np.int64)
        counts = steps + 1  # configurations per edge, both ends included
        edge = np.repeat(np.arange(len(QA)), counts)
        first = np.cumsum(counts) - counts
        t = (np.arange(int(counts.sum())) - first[edge]) / steps[edge]
        Q = QA[edge] + t[:, None] * D[edge]
        A, B = self.arm.links(Q)
        free = self.swept_collision.segments_free(A.reshape(-1, 2), B.reshape(-1, 2))
        free = np.asarray(free, dtype=bool).reshape(len(Q), n_dof).all(axis=1)
        return np.logical_and.reduceat(free, first)


@dataclass(frozen=True)
class _GrownWorkspace:
    """Bounds and obstacles, the two fields :class:`MapCollision` reads from a map."""

    bounds: tuple[float, float, float, float]
    obstacles: tuple[np.ndarray, ...]


def _grown(m: PolygonMap, delta: float) -> MapCollision:
    """Collision checks against obstacles grown by ``delta`` and bounds shrunk by ``delta``.

    A grown obstacle is the exterior of shapely's mitre buffer (it contains the Minkowski sum
    with the disc of radius ``delta``; filling holes only adds obstacle). A PolygonMap is not
    built, since the grown obstacles may cover its start or goal.
    """
    import shapely

    d = delta * (1.0 + 1e-9) + 1e-9  # stay outside the exact buffer despite rounding
    grown = []
    for poly in m.obstacles:
        g = shapely.Polygon(poly).buffer(d, join_style="mitre", mitre_limit=2.0)
        ring = np.asarray(g.exterior.coords)[:-1]  # drop the closing vertex
        grown.append(ring)
    xmin, ymin, xmax, ymax = m.bounds
    bounds = (xmin + d, ymin + d, xmax - d, ymax - d)
    return MapCollision(_GrownWorkspace(bounds, tuple(grown)))  # type: ignore[arg-type]


def default_arm_problem() -> ArmProblem:
    """A 3-link arm in a cluttered 600 x 600 workspace.

    The arm starts stretched to the right and must swing its shoulder through the top to reach a
    goal on the upper left; a block above the base stops the stretched arm, so it has to fold its
    elbow on the way. The straight joint-space path collides; the joint limits [-π, π] rule out
    going the other way round.
    """
    box = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    obstacles = (
        np.array([300.0, 455.0]) + box * [35.0, 25.0],  # above the base, out of link 1's reach
        np.array([300.0, 140.0]) + box * [35.0, 25.0],  # below the base
        circle_polygon((470.0, 450.0), 35.0),
        circle_polygon((130.0, 180.0), 30.0),
        np.array([[60.0, 520.0], [140.0, 520.0], [140.0, 570.0], [60.0, 570.0]]),
    )
    arm = PlanarArm(lengths=(110.0, 90.0, 70.0), base=(300.0, 300.0))
    q_start = np.array([0.0, 0.0, 0.0])
    q_goal = np.array([2.7, 0.4, 0.3])
    tips = arm.joint_positions(np.stack([q_start, q_goal]))[:, -1]
    workspace = PolygonMap(
        bounds=(0.0, 0.0, 600.0, 600.0),
        obstacles=obstacles,
        start=tips[0],
        goal=tips[1],
        name="arm3",
    )
    lim = np.full(3, np.pi)
    return ArmProblem(arm, workspace, q_start, q_goal, -lim, lim)


@dataclass(frozen=True)
class ArmPlan:
    """Result of :func:`plan_arm`; paths are (k, dof) joint waypoints [rad].

    Attributes:
        raw: the RRT path.
        pruned: ``raw`` after post-triangular pruning alone (Algorithms 3-4).
        smoothed: ``raw`` after post-triangular processing with midpoint interpolation
            (Algorithms 3-5, the paper's method).
        raw_length: joint-space length of ``raw`` [rad].
        pruned_length: joint-space length of ``pruned`` [rad].
        smoothed_length: joint-space length of ``smoothed`` [rad].
        rrt: the RRT's own result (samples, nodes, time).
        post_ms: wall time of the midpoint interpolation that made ``smoothed`` [ms].
    """

    raw: np.ndarray = field(repr=False)
    pruned: np.ndarray = field(repr=False)
    smoothed: np.ndarray = field(repr=False)
    raw_length: float
    pruned_length: float
    smoothed_length: float
    rrt: RRTResult = field(repr=False)
    post_ms: float


def plan_arm(
    problem: ArmProblem,
    options: RRTOptions | None = None,
    rng: np.random.Generator | None = None,
    *,
    epsilon: float = 0.05,
) -> ArmPlan:
    """RRT in joint space, then post-triangular pruning and midpoint interpolation.

    Both post-processors start from the raw RRT path; the edge checks of the post-processing
    are batched through :meth:`ArmProblem.segments_free`.

    Args:
        problem: the arm problem.
        options: RRT options; default step 0.3 rad and 20000 samples.
        rng: random generator; default ``np.random.default_rng(0)``.
        epsilon: ε of the midpoint interpolation (triangle height threshold) [rad].

    Returns:
        The raw, pruned and smoothed joint paths with their lengths.

    Raises:
        InfeasibleError: the RRT found no path within its sample budget.
    """
    options = RRTOptions(step=0.3) if options is None else options
    rng = np.random.default_rng(0) if rng is None else rng
    res = rrt(
        problem.q_start,
        problem.q_goal,
        problem.lower,
        problem.upper,
        problem.segment_free,
        options,
        rng,
    )
    if not res.success:
        raise InfeasibleError(
            f"rrt found no joint-space path in {options.max_samples} samples", reason="samples"
        )
    raw = np.asarray(res.path, dtype=float)
    sf, batch = problem.segment_free, problem.segments_free
    pruned = np.asarray(post_triangular(raw, sf, segments_free=batch), dtype=float)
    t0 = time.perf_counter()
    smoothed = np.asarray(midpoint_interpolation(raw, sf, epsilon, segments_free=batch))
    post_ms = 1e3 * (time.perf_counter() - t0)
    return ArmPlan(
        raw,
        pruned,
        smoothed,
        float(path_length(raw)),
        float(path_length(pruned)),
        float(path_length(smoothed)),
        res,
        post_ms,
    )


def plot_arm(problem: ArmProblem, plan: ArmPlan, out: str | Path, *, frames: int = 25) -> Path:
    """Save a PNG: the arm along the raw and the smoothed path, and the joint angles.

    Args:
        problem: the arm problem.
        plan: a result of :func:`plan_arm`.
        out: the PNG file to write.
        frames: arm poses drawn per path.

    Returns:
        The path of the written file.
    """
    from matplotlib.patches import Polygon as MplPolygon

    from airis.core.plotting import pyplot, save_png

    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(15, 5))
    xmin, ymin, xmax, ymax = problem.workspace.bounds
    for ax, path, title in (
        (axes[0], plan.raw, f"RRT ({plan.raw_length:.2f} rad)"),
        (axes[1], plan.smoothed, f"post-processed ({plan.smoothed_length:.2f} rad)"),
    ):
        for poly in problem.workspace.obstacles:
            ax.add_patch(MplPolygon(poly, closed=True, color="0.4"))
        Q = _resample(path, frames)
        P = problem.arm.joint_positions(Q)
        for i, pose in enumerate(P):
            c = plt.cm.viridis(i / max(1, len(P) - 1))
            ax.plot(pose[:, 0], pose[:, 1], "-o", color=c, ms=2, lw=1.5, alpha=0.8)
        tip = problem.arm.joint_positions(_resample(path, 400))[:, -1]
        ax.plot(tip[:, 0], tip[:, 1], "k--", lw=0.8)
        ax.set_xlim(xmin, xmax)
        ax.set_ylim(ymin, ymax)
        ax.set_aspect("equal")
        ax.set_title(title)
    for path, style, label in ((plan.raw, "--", "RRT"), (plan.smoothed, "-", "post-processed")):
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
        for j in range(path.shape[1]):
            axes[2].plot(s, path[:, j], style, color=f"C{j}", label=f"{label} q{j + 1}")
    axes[2].set_xlabel("joint-space arc length [rad]")
    axes[2].set_ylabel("joint angle [rad]")
    axes[2].legend(fontsize=7)
    fig.tight_layout()
    return save_png(fig, out, dpi=110, tight=False)


def _resample(path: np.ndarray, n: int) -> np.ndarray:
    """``n`` configurations equally spaced in joint-space arc length along ``path``."""
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    t = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(t, s, path[:, j]) for j in range(path.shape[1])], axis=1)

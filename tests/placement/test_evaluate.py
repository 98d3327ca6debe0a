"""PlacementEvaluator and the searches against independent references.

What each group compares against:

* the chosen branch: Pinocchio FK of ``tool0`` on a freshly built model vs the prescribed
  poses (quaternions turned into matrices by SciPy); the URDF's ``<limit>`` tags read with
  ElementTree; the paper's Table 1 ratings typed in here; ``np.gradient`` (the documented
  scheme itself, so this one only checks the wiring; the scheme is checked on exact
  quadratics in tests/core/test_differentiation.py); a Python loop
  over ``pinocchio.rnea``; Eqs. 4-8 written out here; a collision world built here from
  the URDF with coal primitives and checked sample by sample with
  ``pinocchio.computeCollisions``; MuJoCo's inverse dynamics;
* the least-wear claim: every IK branch (enumerated with the same analytic IK and
  tracking as the evaluator, so branch counts are a self-check, but the set is checked
  complete by a numerical IK from random seeds) scored and collision-checked with the
  references above;
* the reasons: geometric bounds computed from the URDF / DH data, and the references
  above applied to every branch;
* the searches: a hand-enumerated lattice, other executors, repeated seeded runs and an
  evaluation-counting executor.
"""

from __future__ import annotations

import itertools
import json
import time
import xml.etree.ElementTree as ET
from functools import cache
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from airis.core.executor import InProcessExecutor, LocalExecutor
from airis.core.robot import collision_exclusions_srdf, example_robot_urdf, load_urdf
from airis.core.trajectory import PoseTrajectory
from airis.core.ur_ik import URKinematics
from airis.errors import InfeasibleError
from airis.placement.branches import limit_fit, track_branches
from airis.placement.cell import Cell, default_cell
from airis.placement.collision import Box, CollisionChecker, Mesh
from airis.placement.evaluate import PlacementEvaluator, PlacementProblem, Reason, evaluator_for
from airis.placement.paths import load_path_spec
from airis.placement.scenarios import path_file, run_trajectory
from airis.placement.search import Region, cmaes_search, grid_points, grid_search
from airis.placement.wear import ratings_for

UR3 = example_robot_urdf("ur3")
UR3_LIMITED = UR3.parent / "ur3_joint_limited_robot.urdf"
#: ``package://example-robot-data/...`` resolves against this folder (``share``).
PACKAGE_DIR = UR3.parents[4]

# Kot et al. 2021, Table 1 (UR3), typed in independently of airis.placement.wear.
TABLE1_TORQUE = np.array([56.0, 56.0, 28.0, 12.0, 12.0, 12.0])
TABLE1_OMEGA = np.array([np.pi, np.pi, np.pi, 2 * np.pi, 2 * np.pi, 2 * np.pi])
# The published UR3 DH lengths [m] (Universal Robots' DH table).
UR3_D4, UR3_D6 = 0.11235, 0.0819

SMALL_REGION = "-0.1,0.35,-0.35,0.1,0.0,0.15"


# ----------------------------------------------------------------------------------------
# independent references
# ----------------------------------------------------------------------------------------
def world_tool_poses(traj: PoseTrajectory) -> np.ndarray:
    """T_world_tool (N, 4, 4) from positions and xyzw quaternions, via SciPy."""
    T = np.tile(np.eye(4), (traj.n, 1, 1))
    T[:, :3, :3] = Rotation.from_quat(np.asarray(traj.quaternions)).as_matrix()
    T[:, :3, 3] = traj.positions
    return T


@cache
def fresh_model(urdf: str) -> pin.Model:
    model = pin.buildModelFromUrdf(urdf)
    model.gravity.linear = np.array([0.0, 0.0, -9.81])
    return model


def fk_tool0(urdf: Path, q: np.ndarray) -> np.ndarray:
    """Pinocchio FK of tool0 in the URDF root frame, one sample at a time (N, 4, 4)."""
    model = fresh_model(str(urdf))
    data = model.createData()
    fid = model.getFrameId("tool0")
    out = np.empty((len(q), 4, 4))
    for i, qi in enumerate(q):
        pin.framesForwardKinematics(model, data, qi)
        out[i] = data.oMf[fid].homogeneous
    return out


def rnea_loop(urdf: Path, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
    model = fresh_model(str(urdf))
    data = model.createData()
    return np.array([pin.rnea(model, data, *row).copy() for row in zip(q, qd, qdd, strict=True)])


def urdf_position_limits(urdf: Path) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) of the six arm joints, read from the URDF's <limit> tags."""
    names = [
        "shoulder_pan_joint",
        "shoulder_lift_joint",
        "elbow_joint",
        "wrist_1_joint",
        "wrist_2_joint",
        "wrist_3_joint",
    ]
    joints = {j.get("name"): j for j in ET.parse(urdf).getroot().findall("joint")}
    lim = [joints[n].find("limit") for n in names]
    return (
        np.array([float(e.get("lower")) for e in lim]),
        np.array([float(e.get("upper")) for e in lim]),
    )


def wear_by_hand(t: np.ndarray, tau: np.ndarray, qd: np.ndarray) -> dict:
    """Eqs. 4-8 of the paper with trapezoidal Δt, written out loop by loop."""
    n, nj = tau.shape
    dt = np.empty(n)
    for i in range(n):
        if i == 0:
            dt[i] = (t[1] - t[0]) / 2
        elif i == n - 1:
            dt[i] = (t[-1] - t[-2]) / 2
        else:
            dt[i] = (t[i + 1] - t[i - 1]) / 2
    W = np.array([sum(abs(tau[i, j] * qd[i, j]) * dt[i] for i in range(n)) for j in range(nj)])
    w = W / (TABLE1_TORQUE * TABLE1_OMEGA)
    A = sum(w) / nj
    sigma = (sum((wj - A) ** 2 for wj in w) / nj) ** 0.5
    return {"W": W, "w": w, "A": A, "sigma": sigma, "f_f": 0.5 * A + 0.5 * sigma}


def gradient_derivatives(t: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    qd = np.gradient(q, t, axis=0, edge_order=2)
    return qd, np.gradient(qd, t, axis=0, edge_order=2)


class CollisionWorld:
    """The robot (translation root joint) and box obstacles, checked per sample.

    Pairs, as documented in airis.placement.collision but rebuilt here: robot links (except the
    mount link ``base_link``) against every obstacle; link pairs whose joints are neither
    equal nor parent/child, minus the SRDF's ``disable_collisions`` and minus the pairs
    already in contact at q = 0.
    """

    def __init__(self, urdf: Path, boxes: list[tuple[str, list, list]]):
        self.model = pin.buildModelFromUrdf(str(urdf), pin.JointModelTranslation())
        self.geom = pin.buildGeomFromUrdf(
            self.model, str(urdf), pin.GeometryType.COLLISION, package_dirs=[str(PACKAGE_DIR)]
        )
        objs = self.geom.geometryObjects
        n = len(objs)
        link = [self.model.frames[g.parentFrame].name for g in objs]
        joint = [g.parentJoint for g in objs]
        parent = list(self.model.parents)
        srdf = ET.parse(collision_exclusions_srdf("ur3")).getroot()
        off = {frozenset((e.get("link1"), e.get("link2"))) for e in srdf.iter("disable_collisions")}
        for i in range(n):
            for j in range(i + 1, n):
                if joint[i] == joint[j] or parent[joint[i]] == joint[j]:
                    continue
                if parent[joint[j]] == joint[i] or frozenset((link[i], link[j])) in off:
                    continue
                self.geom.addCollisionPair(pin.CollisionPair(i, j))
        data, gdata = self.model.createData(), pin.GeometryData(self.geom)
        pin.computeCollisions(self.model, data, self.geom, gdata, np.zeros(self.model.nq), False)
        touching = [
            self.geom.collisionPairs[k]
            for k, r in enumerate(gdata.collisionResults)
            if r.isCollision()
        ]
        for pair in touching:
            self.geom.removeCollisionPair(pair)
        for name, center, size in boxes:
            gid = self.geom.addGeometryObject(
                pin.GeometryObject(
                    f"obstacle:{name}", 0, 0, pin.SE3(np.eye(3), np.array(center)), coal.Box(*size)
                )
            )
            for i in range(n):
                if link[i] != "base_link":
                    self.geom.addCollisionPair(pin.CollisionPair(i, gid))
        self.data = self.model.createData()
        self.gdata = pin.GeometryData(self.geom)

    @property
    def pair_names(self) -> set[tuple[str, str]]:
        o = self.geom.geometryObjects
        return {(o[p.first].name, o[p.second].name) for p in self.geom.collisionPairs}

    def hits(self, q: np.ndarray, base, *, first_only: bool = False) -> list[tuple[int, str, str]]:
        """(sample, geometry, geometry) for every colliding pair of every sample."""
        o = self.geom.geometryObjects
        out = []
        for i, qi in enumerate(np.atleast_2d(q)):
            full = np.concatenate([np.asarray(base, dtype=float), qi])
            pin.computeCollisions(self.model, self.data, self.geom, self.gdata, full, False)
            for pair, r in zip(self.geom.collisionPairs, self.gdata.collisionResults, strict=True):
                if r.isCollision():
                    out.append((i, o[pair.first].name, o[pair.second].name))
            if first_only and out:
                break
        return out


def table_world(extra: list[tuple[str, list, list]] = ()) -> CollisionWorld:
    # the default cell: a 3 m x 3 m table, 0.75 m high, top at z = 0
    return CollisionWorld(UR3, [("table", [0.0, 0.0, -0.375], [3.0, 3.0, 0.75]), *extra])


def all_branches(urdf: Path, traj: PoseTrajectory, base) -> list[np.ndarray]:
    """Every continuous IK branch (unwrapped, not limit-shifted) from the analytic IK."""
    kin = URKinematics.from_robot(load_urdf(urdf, with_collision=False), "ur3")
    T = world_tool_poses(traj)
    T[:, :3, 3] -= np.asarray(base, dtype=float)
    step = 2.0 * TABLE1_OMEGA * float(np.max(np.diff(traj.t)))  # continuity_factor 2
    return list(track_branches(kin.ik(T), step).continuous)


def numerical_ik(urdf: Path, T_target: np.ndarray, seeds: int, rng) -> list[np.ndarray]:
    """Converged Levenberg-Marquardt solutions of FK(q) = T_target from random seeds."""
    model = fresh_model(str(urdf))
    data = model.createData()
    fid = model.getFrameId("tool0")
    target = pin.SE3(T_target[:3, :3], T_target[:3, 3])

    def residual(q):
        pin.framesForwardKinematics(model, data, q)
        return pin.log6(target.actInv(data.oMf[fid])).vector

    out = []
    for _ in range(seeds):
        sol = least_squares(residual, rng.uniform(-np.pi, np.pi, 6), method="lm", xtol=1e-15)
        if np.abs(residual(sol.x)).max() < 1e-10:
            out.append(sol.x)
    return out


def wrap(x):
    return (np.asarray(x) + np.pi) % (2 * np.pi) - np.pi


def fits_in(q_path: np.ndarray, lo: np.ndarray, hi: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Per joint: some whole-turn shift puts the whole path in [lo, hi] (brute force)."""
    ok = np.zeros(q_path.shape[1], dtype=bool)
    for k in range(-4, 5):
        s = q_path + 2 * np.pi * k
        ok |= np.all((s >= lo - tol) & (s <= hi + tol), axis=0)
    return ok


def problem_for(traj, cell=None, urdf=None) -> PlacementProblem:
    return PlacementProblem(
        "ur3",
        traj,
        cell or default_cell(),
        ratings_for("ur3"),
        urdf=None if urdf is None else str(urdf),
    )


def warped_a1() -> PoseTrajectory:
    """Run A1 with non-uniform time stamps: a smooth monotone warp t -> t + a sin(2πt/T)."""
    traj = run_trajectory("A1")
    t = np.asarray(traj.t)
    T = t[-1]
    tw = t + 0.12 * T / (2 * np.pi) * np.sin(2 * np.pi * t / T)
    assert np.all(np.diff(tw) > 0) and np.ptp(np.diff(tw)) > 0.002
    return PoseTrajectory(tw, traj.positions, traj.quaternions, "A1-warped")


@cache
def evaluator(run: str) -> PlacementEvaluator:
    traj = warped_a1() if run == "A1-warped" else run_trajectory(run)
    return PlacementEvaluator(problem_for(traj))


# ----------------------------------------------------------------------------------------
# the chosen branch of valid candidates
# ----------------------------------------------------------------------------------------
@pytest.fixture(scope="module", params=["A1", "B2", "A1-warped"])
def case(request):
    """A run and three valid lattice bases (seeded choice among grid_points(0.09)).

    ``A1-warped`` is A1 on a non-uniform time grid, where the trapezoidal Δt_i differ.
    """
    run = request.param
    ev = evaluator(run)
    pts, _ = grid_points(ev.problem, 0.09)
    rng = np.random.default_rng(20240611)
    chosen = []
    for i in rng.permutation(len(pts)):
        res, tr = ev.evaluate(pts[i], trace=True)
        if res.valid:
            chosen.append((pts[i], res, tr))
        if len(chosen) == 3:
            break
    assert len(chosen) == 3
    return run, ev.problem.trajectory, chosen


def test_trace_reproduces_the_prescribed_tool_poses(case):
    _, traj, chosen = case
    T_world = world_tool_poses(traj)
    for base, _, tr in chosen:
        np.testing.assert_array_equal(tr.t, traj.t)
        T_base = T_world.copy()
        T_base[:, :3, 3] -= base
        T_fk = fk_tool0(UR3, tr.q)
        np.testing.assert_allclose(T_fk[:, :3, 3], T_base[:, :3, 3], rtol=0, atol=1e-9)
        np.testing.assert_allclose(T_fk[:, :3, :3], T_base[:, :3, :3], rtol=0, atol=1e-9)


def test_trace_respects_position_limits_and_rated_velocities(case):
    _, _, chosen = case
    lo, hi = urdf_position_limits(UR3)
    for _, res, tr in chosen:
        assert np.all(tr.q >= lo - 1e-9) and np.all(tr.q <= hi + 1e-9)
        assert np.all(np.abs(tr.qd) <= TABLE1_OMEGA * (1 + 1e-9))
        ratio = np.abs(tr.qd) / TABLE1_OMEGA
        assert res.max_velocity_ratio == pytest.approx(ratio.max(), rel=1e-12)
        np.testing.assert_array_equal(res.q_start, tr.q[0])


def test_trace_derivatives_are_second_order_finite_differences(case):
    _, traj, chosen = case
    for _, _, tr in chosen:
        qd, qdd = gradient_derivatives(np.asarray(traj.t), tr.q)
        np.testing.assert_allclose(tr.qd, qd, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(tr.qdd, qdd, rtol=1e-12, atol=1e-9)


def test_trace_torque_is_rnea_with_gravity(case):
    _, _, chosen = case
    for _, res, tr in chosen:
        tau = rnea_loop(UR3, tr.q, tr.qd, tr.qdd)
        np.testing.assert_allclose(tr.tau, tau, rtol=0, atol=1e-9 * max(1.0, np.abs(tau).max()))
        ratio = float((np.abs(tau) / TABLE1_TORQUE).max())
        assert res.max_torque_ratio == pytest.approx(ratio, rel=1e-12)


def test_wear_numbers_are_eqs_4_to_8(case):
    _, traj, chosen = case
    t = np.asarray(traj.t)
    for _, res, tr in chosen:
        qd, qdd = gradient_derivatives(t, tr.q)
        ref = wear_by_hand(t, rnea_loop(UR3, tr.q, qd, qdd), qd)
        np.testing.assert_allclose(res.work, ref["W"], rtol=1e-12, atol=0)
        np.testing.assert_allclose(res.wear, ref["w"], rtol=1e-12, atol=0)
        assert res.A == pytest.approx(ref["A"], rel=1e-12)
        assert res.sigma == pytest.approx(ref["sigma"], rel=1e-12)
        assert res.f_f == pytest.approx(ref["f_f"], rel=1e-12)


def test_chosen_configurations_are_collision_free(case):
    _, _, chosen = case
    world = table_world()
    checker = CollisionChecker.from_urdf(
        UR3, default_cell().obstacles, srdf=collision_exclusions_srdf("ur3")
    )
    rng = np.random.default_rng(7)
    for base, _, tr in chosen:
        # the library's batch over every sample, and the independent loop on a subsample
        assert not checker.in_collision(tr.q, base).any()
        sub = np.sort(rng.choice(len(tr.q), size=min(100, len(tr.q)), replace=False))
        assert world.hits(tr.q[sub], base) == []


def test_collision_references_see_collisions():
    """Positive controls: both checkers report a known table hit and a known self hit."""
    world = table_world()
    checker = CollisionChecker.from_urdf(
        UR3, default_cell().obstacles, srdf=collision_exclusions_srdf("ur3")
    )
    assert world.pair_names == set(checker.pair_names)
    # shoulder lift pointing the upper arm straight down into the table
    q_table = np.array([0.0, np.pi / 2, 0.0, 0.0, 0.0, 0.0])
    # elbow folded back onto the upper arm and base
    q_self = np.array([0.0, -np.pi / 2, 3.0, 0.0, 0.0, 0.0])
    base = np.array([0.0, 0.0, 0.0])
    lifted = np.array([0.0, 0.0, 1.0])  # in the air: only self collisions possible
    hits = world.hits(q_table, base)
    assert any(h[2] == "obstacle:table" for h in hits)
    assert checker.in_collision(q_table, base).all()
    hit = checker.first_collision(q_table[None], base)
    assert hit is not None and (hit.first, hit.second) in {(a, b) for _, a, b in hits}
    hits = world.hits(q_self, lifted)
    assert hits and all(not h[2].startswith("obstacle:") for h in hits)
    assert checker.in_collision(q_self, lifted).all()


def test_the_ik_branch_set_is_complete():
    """Every solution a numerical IK finds from random seeds is one of the analytic ones."""
    traj = run_trajectory("A1")
    base = np.array([0.09, -0.36, 0.18])
    T = world_tool_poses(traj)[0]
    T[:3, 3] -= base
    kin = URKinematics.from_robot(load_urdf(UR3, with_collision=False), "ur3")
    analytic = kin.ik(T[None])[0]
    analytic = analytic[~np.isnan(analytic[:, 0])]
    found = numerical_ik(UR3, T, 40, np.random.default_rng(3))
    assert len(found) >= 20
    for q in found:
        assert np.abs(wrap(analytic - q)).max(axis=1).min() < 1e-6
    # and conversely every analytic solution was met by some seed
    for qa in analytic:
        assert min(np.abs(wrap(qa - q)).max() for q in found) < 1e-6


def test_chosen_branch_has_the_least_wear_among_valid_branches(case):
    _, traj, chosen = case
    t = np.asarray(traj.t)
    lo, hi = urdf_position_limits(UR3)
    world = table_world()
    T_world = world_tool_poses(traj)
    for base, res, _ in chosen:
        scores = []
        branches = all_branches(UR3, traj, base)
        assert len(branches) == res.branches
        for path in branches:
            T_base = T_world.copy()
            T_base[:, :3, 3] -= base
            np.testing.assert_allclose(fk_tool0(UR3, path[::16]), T_base[::16], atol=1e-9)
            fit = limit_fit(path, lo, hi)
            if fit.q is None:
                assert not fits_in(path, lo, hi).all()
                continue
            qd, qdd = gradient_derivatives(t, fit.q)
            if np.any(np.abs(qd) > TABLE1_OMEGA * (1 + 1e-9)):
                continue
            if world.hits(fit.q, base, first_only=True):
                continue
            scores.append(wear_by_hand(t, rnea_loop(UR3, fit.q, qd, qdd), qd)["f_f"])
        assert len(scores) >= 2, "the claim needs several valid branches to compare"
        assert res.f_f == pytest.approx(min(scores), rel=1e-12)
        assert all(s >= res.f_f * (1 - 1e-12) for s in scores)


def test_torque_matches_mujoco_along_a_placement():
    pytest.importorskip("mujoco")
    from airis.placement.validation import mujoco_inverse_dynamics

    ev = evaluator("A1")
    res, tr = ev.evaluate([0.09, -0.36, 0.18], trace=True)
    assert res.valid
    k = slice(None, None, 4)
    tau_mj = mujoco_inverse_dynamics(str(UR3), tr.q[k], tr.qd[k], tr.qdd[k])
    tol = 1e-6 * np.maximum(1.0, np.abs(tau_mj))
    assert np.all(np.abs(tr.tau[k] - tau_mj) <= tol)


def test_valid_branches_counts_branches_within_position_and_velocity_limits():
    ev = evaluator("A1")
    base = np.array([-0.27, -0.09, 0.0])
    res = ev.evaluate(base)
    t = np.asarray(ev.problem.trajectory.t)
    lo, hi = urdf_position_limits(UR3)
    within = 0
    for path in all_branches(UR3, ev.problem.trajectory, base):
        q = limit_fit(path, lo, hi).q
        if q is not None and np.all(np.abs(gradient_derivatives(t, q)[0]) <= TABLE1_OMEGA):
            within += 1
    # valid_branches also drops branches that hit at the coarse collision samples
    assert res.valid and within == 4
    assert 1 <= res.valid_branches <= within


# ----------------------------------------------------------------------------------------
# reasons
# ----------------------------------------------------------------------------------------
def chain_length_bound(urdf: Path) -> float:
    """Σ |joint origin offsets| from the root to tool0: a bound on |p_tool0| (triangle)."""
    joints = {j.find("child").get("link"): j for j in ET.parse(urdf).getroot().findall("joint")}
    total, link = 0.0, "tool0"
    while link in joints:
        j = joints[link]
        origin = j.find("origin")
        if origin is not None:
            total += float(np.linalg.norm([float(v) for v in origin.get("xyz").split()]))
        link = j.find("parent").get("link")
    return total


def test_far_base_is_rejected_for_reach():
    traj = run_trajectory("A1")
    base = np.array([2.0, 0.0, 0.1])
    nearest = np.linalg.norm(np.asarray(traj.positions) - base, axis=1).min()
    assert chain_length_bound(UR3) < nearest  # no configuration reaches any path point
    res = evaluator("A1").evaluate(base)
    assert not res.valid and res.reason is Reason.REACH


def test_base_inside_the_table_is_no_candidate_and_collides():
    ev = evaluator("A1")
    region = Region(np.array([-0.2, -0.2, -0.3]), np.array([0.2, 0.2, 0.1]))
    pts, excluded = grid_points(ev.problem, 0.1, region)
    # by hand: x, y in {-0.2, ..., 0.2}, z in {-0.3, ..., 0.1}; the table is z in (-0.75, 0)
    xs = np.arange(-2, 3) * 0.1
    lattice = np.array([(x, y, z) for x in xs for y in xs for z in np.arange(-3, 2) * 0.1])
    keep = lattice[:, 2] > -1e-9
    assert excluded == int((~keep).sum()) == 75
    np.testing.assert_allclose(np.sort(pts, axis=0), np.sort(lattice[keep], axis=0), atol=1e-12)
    assert len(pts) == 50
    res = ev.evaluate([0.09, -0.27, -0.2])
    assert not res.valid and res.reason is Reason.COLLISION
    assert "inside" in res.detail and "table" in res.detail


def test_obstacle_over_the_path_is_a_collision_naming_it():
    traj = run_trajectory("A1")
    base = np.array([0.09, -0.36, 0.18])
    assert evaluator("A1").evaluate(base).valid
    # a roof 3 cm above the highest tool position (z = 0.20) over the whole path: the
    # wrist links, which stand ~8 cm above the downward-pointing tool, must enter it
    center, size = [0.125, 0.0, 0.4], [0.6, 0.4, 0.34]
    cell = Cell((*default_cell().obstacles, Box("roof", center, size)), name="roof")
    res = PlacementEvaluator(problem_for(traj, cell)).evaluate(base)
    assert not res.valid and res.reason is Reason.COLLISION
    assert "roof" in res.detail
    world = table_world([("roof", center, size)])
    lo, hi = urdf_position_limits(UR3)
    branches = all_branches(UR3, traj, base)
    assert branches
    for path in branches:
        q = limit_fit(path, lo, hi).q
        assert q is not None
        hits = world.hits(q[::4], base)
        assert any(h[2] == "obstacle:roof" for h in hits)


def test_fast_circle_violates_velocity_where_slow_one_is_valid():
    base = np.array([-0.27, 0.18, 0.09])
    slow = run_trajectory("B1")
    assert PlacementEvaluator(problem_for(slow)).evaluate(base).valid
    fast = load_path_spec(path_file("B")).sample(2.0)
    res = PlacementEvaluator(problem_for(fast)).evaluate(base)
    assert not res.valid and res.reason is Reason.VELOCITY_LIMIT
    # independently: every in-limit branch exceeds some rated velocity; the detail names
    # the branch closest to valid (smallest overshoot)
    lo, hi = urdf_position_limits(UR3)
    t = np.asarray(fast.t)
    overshoot = []
    for path in all_branches(UR3, fast, base):
        q = limit_fit(path, lo, hi).q
        if q is None:
            continue
        ratio = np.abs(np.gradient(q, t, axis=0, edge_order=2)) / TABLE1_OMEGA
        overshoot.append((ratio.max(), int(np.argmax(ratio.max(axis=0))) + 1))
    assert overshoot and all(v > 1.0 for v, _ in overshoot)
    v, joint = min(overshoot)
    assert f"joint {joint} needs {v:.3f}x" in res.detail


def test_wrist_centre_geometry_behind_the_reach_rules():
    """Random configurations (Pinocchio FK): the wrist centre never comes closer than d4 to
    the joint-1 axis (why the B circle, 0.1 m off axis, cannot be centred on the base) and
    never farther than hypot(|a2| + |a3| + d5, d4) from the shoulder (the reach bound)."""
    rng = np.random.default_rng(11)
    q = rng.uniform(-np.pi, np.pi, (300, 6))
    T = fk_tool0(UR3, q)
    wrist = T[:, :3, 3] - UR3_D6 * T[:, :3, 2]  # DH wrist centre: d6 behind the flange
    assert np.hypot(wrist[:, 0], wrist[:, 1]).min() >= UR3_D4 - 1e-9
    bound = np.hypot(0.24365 + 0.21325 + 0.08535, UR3_D4)
    shoulder = np.array([0.0, 0.0, 0.1519])
    assert np.linalg.norm(wrist - shoulder, axis=1).max() <= bound + 1e-9


@pytest.mark.parametrize("run", ["A1", "B1"])  # a vertical and a horizontal planar path
def test_reach_prefilter_is_exact_against_brute_force(run):
    ev = evaluator(run)
    T = world_tool_poses(ev.problem.trajectory)
    wrist = T[:, :3, 3] - UR3_D6 * T[:, :3, 2]
    bound = np.hypot(0.24365 + 0.21325 + 0.08535, UR3_D4) + 1e-9
    rng = np.random.default_rng(2)
    bases = wrist.mean(axis=0) + rng.uniform(-0.6, 0.6, (4000, 3))
    shoulder = bases + np.array([0.0, 0.0, 0.1519])
    far = np.sqrt(((wrist[None] - shoulder[:, None]) ** 2).sum(axis=2)).max(axis=1)
    brute = far <= bound
    assert 0.05 < brute.mean() < 0.95
    np.testing.assert_array_equal(ev.within_reach_bound(bases), brute)


def test_joint_limited_ur3_on_the_circle():
    """B circle (centre (0, 0, 0.15), r = 0.1 m, tool pointing down), all joints ±π.

    Finding: the base right under the centre, (0, 0, 0), is rejected for REACH before the
    joint limits matter: the wrist centres lie 0.1 m from the joint-1 axis, inside the
    d4 = 0.112 m cylinder no UR3 wrist centre can enter (checked above), so joint 1
    never gets to turn 2π. A base where the limits are the binding reason is
    (-0.18, 0.12, 0.36): the circle spans the azimuth where joint 1 passes ±π, so no
    whole-turn shift fits it into [-π, π]; with the ±2π URDF the same base is valid.
    """
    traj = run_trajectory("B1")
    # the circle's wrist centres: 0.1 m from the z axis, tool z pointing straight down
    T = world_tool_poses(traj)
    np.testing.assert_allclose(np.hypot(T[:, 0, 3], T[:, 1, 3]), 0.1, atol=1e-12)
    np.testing.assert_allclose(T[:, :3, 2], np.tile([0, 0, -1.0], (traj.n, 1)), atol=1e-12)
    limited = PlacementEvaluator(problem_for(traj, urdf=UR3_LIMITED))
    res = limited.evaluate([0.0, 0.0, 0.0])
    assert not res.valid and res.reason is Reason.REACH

    base = np.array([-0.18, 0.12, 0.36])
    res = limited.evaluate(base)
    assert not res.valid and res.reason is Reason.JOINT_LIMIT
    assert "joint 1" in res.detail
    lo, hi = urdf_position_limits(UR3_LIMITED)
    np.testing.assert_allclose(lo, -np.pi, atol=1e-10)
    np.testing.assert_allclose(hi, np.pi, atol=1e-10)
    branches = all_branches(UR3_LIMITED, traj, base)
    assert len(branches) == res.branches > 0
    # the branch set is complete at t = 0 (numerical IK), and every branch has a joint that
    # no whole-turn shift fits into ±π, joint 1 for at least one branch
    T0 = T[0].copy()
    T0[:3, 3] -= base
    for q in numerical_ik(UR3_LIMITED, T0, 30, np.random.default_rng(5)):
        assert min(np.abs(wrap(b[0] - q)).max() for b in branches) < 1e-6
    fits = [fits_in(b, lo, hi) for b in branches]
    assert all(not f.all() for f in fits)
    assert any(not f[0] for f in fits)
    free = PlacementEvaluator(problem_for(traj, urdf=UR3)).evaluate(base)
    assert free.valid


def cube_stl(path: Path, half: float) -> Path:
    """An ASCII STL cube of half edge ``half`` [m] centred on its origin."""
    v = np.array(list(itertools.product([-half, half], repeat=3)))
    lines = ["solid cube"]
    for axis in range(3):
        for side in (-half, half):
            a, b, c, d = (i for i in range(8) if v[i, axis] == side)
            for tri in ((a, b, d), (a, d, c)):
                lines += ["facet normal 0 0 0", " outer loop"]
                lines += [f"  vertex {v[i, 0]} {v[i, 1]} {v[i, 2]}" for i in tri]
                lines += [" endloop", "endfacet"]
    path.write_text("\n".join([*lines, "endsolid cube", ""]))
    return path


@pytest.fixture
def mesh_problems(tmp_path):
    """A1 with a 1 cm mesh cube 0.93 m up (out of reach) at scale 1, and the same cube
    at scale 140 (1.4 m edge, bottom face at z = 0.23 m across the whole workspace)."""
    stl = cube_stl(tmp_path / "cube.stl", 0.005)
    traj = run_trajectory("A1")
    out = []
    for scale in (1.0, 140.0):
        part = Mesh("part", stl, [0.125, 0.0, 0.93], scale)
        out.append(problem_for(traj, Cell((*default_cell().obstacles, part), name="mesh")))
    return out


MESH_BASE = np.array([0.09, -0.36, 0.18])


def test_mesh_scale_changes_the_outcome(mesh_problems):
    small, big = mesh_problems
    assert PlacementEvaluator(small).evaluate(MESH_BASE).valid
    res = PlacementEvaluator(big).evaluate(MESH_BASE)
    assert res.reason is Reason.COLLISION and "part" in res.detail


def test_worker_cache_tells_mesh_scales_apart(mesh_problems):
    small, big = mesh_problems
    assert evaluator_for(small).evaluate(MESH_BASE).valid
    assert small.key() != big.key()
    assert evaluator_for(big).evaluate(MESH_BASE).reason is Reason.COLLISION


# ----------------------------------------------------------------------------------------
# invariance
# ----------------------------------------------------------------------------------------
PROPERTY_BASES = {
    "A1": [(0.09, -0.36, 0.18), (0.0, 0.27, 0.0), (0.45, -0.09, 0.0), (0.18, 0.0, 0.09)],
}


@cache
def untranslated_refs():
    ev = evaluator("A1")
    return tuple(ev.evaluate(b) for b in PROPERTY_BASES["A1"])


@settings(max_examples=6, deadline=None)
@given(
    dx=st.floats(-0.3, 0.3, allow_nan=False),
    dy=st.floats(-0.3, 0.3, allow_nan=False),
)
def test_translating_path_and_base_together_changes_nothing(dx, dy):
    refs = untranslated_refs()
    traj = run_trajectory("A1")
    d = np.array([dx, dy, 0.0])
    moved = PoseTrajectory(traj.t, np.asarray(traj.positions) + d, traj.quaternions, "moved")
    ev = PlacementEvaluator(problem_for(moved))
    for b, ref in zip(PROPERTY_BASES["A1"], refs, strict=True):
        res = ev.evaluate(np.array(b) + d)
        assert res.valid == ref.valid and res.reason == ref.reason
        if ref.valid:
            assert res.f_f == pytest.approx(ref.f_f, rel=1e-9, abs=0)


def test_property_bases_cover_each_outcome():
    assert {r.reason for r in untranslated_refs()} == {None, Reason.COLLISION, Reason.REACH}


# ----------------------------------------------------------------------------------------
# searches
# ----------------------------------------------------------------------------------------
def fingerprint(result) -> list[tuple]:
    return [
        (
            r.base.tobytes(),
            r.valid,
            r.reason,
            np.float64(r.f_f).tobytes(),
            np.asarray(r.wear).tobytes(),
        )
        for r in result.results
    ]


@cache
def small_grid_reference():
    problem = evaluator("B2").problem
    return grid_search(
        problem, step=0.09, region=Region.parse(SMALL_REGION), executor=InProcessExecutor()
    )


def test_small_grid_is_the_hand_lattice_and_summary_is_consistent():
    ref = small_grid_reference()
    ks = {
        "x": np.arange(-1, 4),  # -0.09 ... 0.27 within [-0.1, 0.35]
        "y": np.arange(-3, 2),  # -0.27 ... 0.09 within [-0.35, 0.1]
        "z": np.arange(0, 2),  # 0, 0.09 within [0, 0.15]
    }
    lattice = {
        (round(i * 0.09, 9), round(j * 0.09, 9), round(k * 0.09, 9))
        for i in ks["x"]
        for j in ks["y"]
        for k in ks["z"]
    }
    got = {tuple(np.round(r.base, 9)) for r in ref.results}
    assert got == lattice and ref.candidates == 50 and ref.excluded == 0
    valid = [r for r in ref.results if r.valid]
    d = json.loads(json.dumps(ref.to_dict()))
    best = min(r.f_f for r in valid)
    worst = max(r.f_f for r in valid)
    mean = sum(r.f_f for r in valid) / len(valid)
    assert d["valid"] == len(valid) >= 2
    assert d["best"]["f_f"] == best and d["worst"]["f_f"] == worst
    assert d["imp_W_B"] == pytest.approx(100 * (1 - best / worst), rel=1e-12)
    assert d["imp_A_B"] == pytest.approx(100 * (1 - best / mean), rel=1e-12)
    assert sum(d["invalid_reasons"].values()) == 50 - len(valid)


def test_grid_with_local_workers_is_bitwise_the_in_process_grid():
    # about 2.5 s on 2 cores (spawning the two workers), so not marked slow
    ref = small_grid_reference()
    with LocalExecutor(2) as ex:
        got = grid_search(
            evaluator("B2").problem, step=0.09, region=Region.parse(SMALL_REGION), executor=ex
        )
    assert fingerprint(got) == fingerprint(ref)


@pytest.mark.slow
def test_grid_on_ray_is_bitwise_the_in_process_grid():
    pytest.importorskip("ray")
    from airis.core.executor import RayExecutor

    ref = small_grid_reference()
    with RayExecutor(num_cpus=2) as ex:
        got = grid_search(
            evaluator("B2").problem, step=0.09, region=Region.parse(SMALL_REGION), executor=ex
        )
    assert fingerprint(got) == fingerprint(ref)


class CountingExecutor(InProcessExecutor):
    """Counts the candidate locations handed to it (items are chunks of bases)."""

    def __init__(self):
        super().__init__()
        self.evaluated = 0

    def map(self, fn, items, **kwargs):
        items = list(items)
        self.evaluated += sum(len(chunk) for chunk in items)
        return super().map(fn, items, **kwargs)


def test_cmaes_is_reproducible_and_within_budget():
    problem = evaluator("B2").problem
    region = Region.parse("-0.4,0.4,-0.4,0.4,0.0,0.4")
    runs = []
    for seed in (3, 3, 4):
        ex = CountingExecutor()
        t0 = time.perf_counter()
        res = cmaes_search(problem, step=0.09, region=region, budget=48, seed=seed, executor=ex)
        assert time.perf_counter() - t0 < 20
        assert ex.evaluated == res.candidates == len(res.results) <= 48
        bases = np.array([r.base for r in res.results])
        assert np.all(bases >= region.lo - 1e-12) and np.all(bases <= region.hi + 1e-12)
        runs.append(res)
    a, b, c = runs
    np.testing.assert_array_equal(a.best.base, b.best.base)
    assert a.best.f_f == b.best.f_f
    assert fingerprint(a) == fingerprint(b)
    assert fingerprint(a) != fingerprint(c)  # the seed matters


def far_problem() -> PlacementProblem:
    traj = run_trajectory("A1")
    # ten times larger: 2.5 m between the two ends of the transfer
    far = PoseTrajectory(traj.t, np.asarray(traj.positions) * 10.0, traj.quaternions, "far")
    return problem_for(far)


def test_grid_search_out_of_reach_is_infeasible():
    problem = far_problem()
    ends = np.asarray(problem.trajectory.positions)
    span = np.linalg.norm(ends[:, None] - ends[None], axis=2).max()
    assert span > 2 * chain_length_bound(UR3)  # no base reaches both ends
    with pytest.raises(InfeasibleError) as err:
        grid_search(problem, step=0.09)
    assert "no valid base location" in str(err.value) and err.value.reason == "reach"
    # and with an explicit region, where every candidate is evaluated and rejected
    with pytest.raises(InfeasibleError) as err:
        grid_search(problem, step=0.25, region=Region.parse("0,2.5,-0.5,0.5,0,1"))
    assert "no valid base location" in str(err.value) and err.value.reason == "reach"
    assert "reach" in str(err.value)

"""The IK/FK peer of issue 14: roboticstoolbox-python's ``DHRobot`` from Table 1.

Paper 03 (Ribeiro et al., CHARMIE), Sec. 2.1.3, Table 1: the same standard DH table as
:func:`airis.service_robot.arm.arm_table` (metres, radians, offsets 0, +90°, +90°, −26.6°,
0 on the joint variable, limits ±``joint_limit``), turned row by row into
``roboticstoolbox.RevoluteDH(d, a, alpha, offset, qlim)``. The peer's FK must equal
:meth:`~airis.service_robot.arm.Arm.fk` (Pinocchio) to 1e-12 (issue 14, "Must show").

IK comparison (ours; the paper has no IK): FK-made position targets from seeded uniform
joint draws within the limits, solved by :meth:`Arm.ik` (position only) and by the peer's
``ikine_LM`` (Chan's damping, mask ``[1, 1, 1, 0, 0, 0]``: position only, the same task;
``tol = ½ tol_m²`` since its residual is ``E = ½ eᵀe``; ``q0 = 0`` first, then its own
seeded random restarts). A solve succeeds when the position error, re-measured with our
FK, is ≤ ``tol_m`` [m] and the joints are within the limits. Timings are wall-clock per
solve (``time.perf_counter``), both in this process. The forearm-axis form of our IK has no
counterpart here (the peer's orientation mask weights angle-axis components in the base
frame, not "z_5 only"), so the comparison is position only.

Needs roboticstoolbox-python (the ``service_robot`` extra), imported when the peer is built.

Example (needs the extra)::

    robot = peer_robot()
    cmp = compare_ik(n=100, seed=0)
    cmp.ours_success_rate, cmp.peer_success_rate
"""

from __future__ import annotations

import functools
import logging
import math
import time
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from airis.core.checks import require_finite, require_int, require_seed
from airis.service_robot.arm import Arm, arm_table

logger = logging.getLogger(__name__)

__all__ = [
    "FKAgreement",
    "IKComparison",
    "PeerSolve",
    "compare_ik",
    "fk_agreement",
    "peer_fk",
    "peer_ik",
    "peer_robot",
]


def _rtb() -> Any:
    try:
        import roboticstoolbox as rtb
    except ImportError as exc:  # pragma: no cover - the extra is installed in CI
        raise ImportError(
            "the arm peer needs roboticstoolbox-python: pip install airis[service_robot]"
        ) from exc
    return rtb


@functools.cache
def peer_robot(joint_limit: float = math.pi / 2) -> Any:
    """The ``roboticstoolbox.DHRobot`` of Table 1 (shared per joint limit).

    Args:
        joint_limit: symmetric joint limit [rad], as :class:`~airis.service_robot.arm.Arm`.

    Raises:
        ImportError: roboticstoolbox-python is missing (names the ``service_robot`` extra).
    """
    rtb = _rtb()
    links = [
        rtb.RevoluteDH(
            d=row.d, a=row.a, alpha=row.alpha, offset=row.theta, qlim=[row.lower, row.upper]
        )
        for row in arm_table(joint_limit).rows
    ]
    return rtb.DHRobot(links, name="charmie_arm_rtb")


def peer_fk(q: ArrayLike, joint_limit: float = math.pi / 2) -> np.ndarray:
    """The peer's ``T_0_5(q)`` (4, 4) [m] for joint variables ``q`` (5,) [rad]."""
    return np.asarray(peer_robot(joint_limit).fkine(np.asarray(q, float)).A, float)


class PeerSolve(NamedTuple):
    """One peer IK answer.

    Attributes:
        q: joint variables (5,) [rad] (the last iterate if it failed).
        success: position error ≤ ``tol_m`` by our FK, within the limits.
        position_error_m: distance of the DH frame-5 origin from the target [m].
        seconds: wall-clock time of the solve [s].
        searches: the peer's restarts used.
    """

    q: np.ndarray
    success: bool
    position_error_m: float
    seconds: float
    searches: int


def _target_pose(target: np.ndarray) -> np.ndarray:
    t = np.eye(4)
    t[:3, 3] = target
    return t


def peer_ik(
    target: ArrayLike,
    *,
    arm: Arm | None = None,
    tol_m: float = 1e-9,
    ilimit: int = 200,
    slimit: int = 12,
    seed: int = 0,
) -> PeerSolve:
    """The peer's ``ikine_LM`` on a position target (module docstring).

    Args:
        target: DH frame-5 origin in DH frame 0 (3,) [m].
        arm: our arm (its joint limit and FK re-measure the answer; default ``Arm()``).
        tol_m: success tolerance on the position [m].
        ilimit: iterations per search.
        slimit: searches (``q0 = 0`` first, then random restarts).
        seed: seed of the peer's restarts.
    """
    arm = arm or Arm()
    require_finite("tol_m", tol_m, lo=0.0, lo_open=True)
    require_int("ilimit", ilimit, lo=1)
    require_int("slimit", slimit, lo=1)
    require_seed(seed)
    p_t = np.asarray(target, float).reshape(3)
    robot = peer_robot(arm.joint_limit)
    t0 = time.perf_counter()
    sol = robot.ikine_LM(
        _target_pose(p_t),
        q0=np.zeros(5),
        ilimit=ilimit,
        slimit=slimit,
        tol=0.5 * tol_m**2,
        mask=[1, 1, 1, 0, 0, 0],
        joint_limits=True,
        seed=seed,
    )
    seconds = time.perf_counter() - t0
    q = np.asarray(sol.q, float).reshape(5)
    err = float(np.linalg.norm(arm.position(q) - p_t))
    inside = bool(np.all(np.abs(q) <= arm.joint_limit + 1e-12))
    return PeerSolve(q, bool(err <= tol_m and inside), err, seconds, int(sol.searches))


class FKAgreement(NamedTuple):
    """FK of ours vs the peer: ``n`` random ``q``, ``max_abs_diff`` over the 4 × 4 entries."""

    n: int
    max_abs_diff: float


def fk_agreement(n: int = 1000, seed: int = 0, arm: Arm | None = None) -> FKAgreement:
    """Largest |T_ours − T_peer| entry over ``n`` uniform ``q`` within ±π [rad] (seeded)."""
    arm = arm or Arm()
    require_int("n", n, lo=1)
    rng = np.random.default_rng(require_seed(seed))
    worst = 0.0
    for q in rng.uniform(-math.pi, math.pi, (n, 5)):
        worst = max(worst, float(np.abs(arm.fk(q) - peer_fk(q, arm.joint_limit)).max()))
    return FKAgreement(n, worst)


class IKComparison(NamedTuple):
    """Ours vs the peer on the same FK-made position targets (module docstring).

    Attributes:
        n: number of targets.
        tol_m: success tolerance [m].
        ours_success_rate: fraction of targets our IK reached.
        peer_success_rate: fraction the peer reached.
        ours_mean_time_s: mean wall-clock time per solve, ours [s].
        peer_mean_time_s: the same for the peer [s].
        ours_median_time_s: median time per solve, ours [s].
        peer_median_time_s: the same for the peer [s].
        ours_max_error_m: largest position error of ours over all targets [m].
        peer_max_error_m: the same for the peer [m].
    """

    n: int
    tol_m: float
    ours_success_rate: float
    peer_success_rate: float
    ours_mean_time_s: float
    peer_mean_time_s: float
    ours_median_time_s: float
    peer_median_time_s: float
    ours_max_error_m: float
    peer_max_error_m: float


def compare_ik(
    n: int = 200,
    seed: int = 0,
    *,
    arm: Arm | None = None,
    tol_m: float = 1e-9,
    slimit: int = 12,
) -> IKComparison:
    """Solve ``n`` FK-made targets with ours and the peer (module docstring).

    Args:
        n: number of targets (joint draws uniform within the limits, seeded).
        seed: seed of the draws; target ``i`` uses seed ``i`` in both solvers' restarts.
        arm: our arm (default ``Arm(position_tol=tol_m)``).
        tol_m: success tolerance [m], for both.
        slimit: the peer's searches (ours: ``arm.starts``).
    """
    require_int("n", n, lo=1)
    arm = arm or Arm(position_tol=tol_m)
    rng = np.random.default_rng(require_seed(seed))
    lim = arm.joint_limit
    targets = [arm.position(q) for q in rng.uniform(-lim, lim, (n, 5))]
    peer_robot(lim)  # built (and imported) outside the timings
    ours_t, peer_t, ours_e, peer_e = [], [], [], []
    ours_ok = peer_ok = 0
    for i, p in enumerate(targets):
        t0 = time.perf_counter()
        res = arm.ik(p, seed=i)
        ours_t.append(time.perf_counter() - t0)
        err = float(np.linalg.norm(arm.position(res.q) - p))
        ours_e.append(err)
        ours_ok += int(err <= tol_m)
        ps = peer_ik(p, arm=arm, tol_m=tol_m, slimit=slimit, seed=i)
        peer_t.append(ps.seconds)
        peer_e.append(ps.position_error_m)
        peer_ok += int(ps.success)
    out = IKComparison(
        n,
        float(tol_m),
        ours_ok / n,
        peer_ok / n,
        float(np.mean(ours_t)),
        float(np.mean(peer_t)),
        float(np.median(ours_t)),
        float(np.median(peer_t)),
        float(max(ours_e)),
        float(max(peer_e)),
    )
    logger.info("ik comparison: %s", out)
    return out

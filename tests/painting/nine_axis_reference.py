"""Independent references for the nine-axis robot's tests (paper 04, Eq. 8): the chain
written out as a product of 4×4 matrices (Eq. 10 links, correct Rot signs) and Pinocchio's
model of the same DH table (via airis.core.dh.build_model)."""

from __future__ import annotations

import math

import numpy as np

from airis.painting import nine_axis

PI = math.pi


# ----- independent reference: Eq. 8 as a product of 4×4 matrices -------------------------
def trans(x: float, y: float, z: float) -> np.ndarray:
    t = np.eye(4)
    t[:3, 3] = (x, y, z)
    return t


def rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def dh_link(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """Eq. 10 (standard DH link), element by element."""
    ct, st_, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st_ * ca, st_ * sa, a * ct],
            [st_, ct * ca, -ct * sa, a * st_],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


TABLE1 = [  # (d [mm], a [mm], alpha [rad]) as printed in Table 1, θ offsets 0
    (89.2, 0.0, PI / 2),
    (0.0, 425.0, 0.0),
    (0.0, 392.3, 0.0),
    (109.2, 0.0, PI / 2),
    (94.7, 0.0, -PI / 2),
    (82.3, 0.0, 0.0),
]


def eq8(platform: np.ndarray, q: np.ndarray) -> np.ndarray:
    """T = Trans(t) · Rot(x, π) · Π T_i(q_i) · T_tool · T_dis."""
    t = trans(*platform) @ rot_x(PI)
    for (d, a, alpha), qi in zip(TABLE1, q, strict=True):
        t = t @ dh_link(qi, d, a, alpha)
    return t @ trans(5.5, 94.5, 165.5) @ trans(0.0, 0.0, 113.0)


def pin_pose(platform: np.ndarray, q: np.ndarray, frame: str = "tool") -> np.ndarray:
    t = nine_axis.arm_model().fk(q, frame)
    t[:3, 3] += platform
    return t


def wrap(x: np.ndarray) -> np.ndarray:
    return (np.asarray(x) + PI) % (2 * PI) - PI


def random_configs(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    return rng.uniform(-PI, PI, (n, 6)), rng.uniform(-1500.0, 1500.0, (n, 3))

"""Tests of airis.core.dh: the DH builder against independent references.

References used: the closed-form DH link matrix (paper 04, Eq. 10, with the correct signs),
hand-derived poses, finite differences, the example-robot-data UR URDFs and the DH tables
of papers 01, 03 and 04.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from airis.core.dh import (
    DEFAULT_LINK_INERTIA,
    DEFAULT_LINK_MASS,
    UR_DH_TABLES,
    DHRow,
    DHTable,
    build_model,
    dh_transform,
)
from airis.core.robot import load_example_robot
from airis.errors import InputError
from airis.mobile_manipulation.mobile_manipulator import itri_dh_table as paper01_table

PI = math.pi


# ----- independent helpers ---------------------------------------------------------------
def closed_form_standard(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    """Standard DH link matrix written out element by element (paper 04, Eq. 10)."""
    ct, st_, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st_ * ca, st_ * sa, a * ct],
            [st_, ct * ca, -ct * sa, a * st_],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def closed_form_modified(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    """Craig's modified DH link matrix written out element by element."""
    ct, st_, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st_, 0.0, a],
            [st_ * ca, ct * ca, -sa, -sa * d],
            [st_ * sa, ct * sa, ca, ca * d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def random_rigid(rng: np.random.Generator) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = pin.exp3(rng.normal(size=3))
    t[:3, 3] = rng.normal(size=3)
    return t


def rot_x(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def trans(x: float, y: float, z: float) -> np.ndarray:
    t = np.eye(4)
    t[:3, 3] = (x, y, z)
    return t


def quat_to_matrix(w: float, x: float, y: float, z: float) -> np.ndarray:
    n = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def random_table(rng: np.random.Generator, n: int, convention: str) -> DHTable:
    rows = [
        DHRow(
            a=rng.uniform(-1, 1),
            alpha=rng.uniform(-PI, PI),
            d=rng.uniform(-1, 1),
            theta=rng.uniform(-PI, PI),
            joint=str(rng.choice(["revolute", "prismatic"])),
        )
        for _ in range(n)
    ]
    return DHTable(rows=rows, convention=convention)  # type: ignore[arg-type]


finite = st.floats(-1.0, 1.0, allow_nan=False)
angle = st.floats(-PI, PI, allow_nan=False)
row_st = st.builds(
    DHRow,
    a=finite,
    alpha=angle,
    d=finite,
    theta=angle,
    joint=st.sampled_from(["revolute", "prismatic"]),
)


@st.composite
def table_and_q(draw):
    rows = draw(st.lists(row_st, min_size=1, max_size=8))
    conv = draw(st.sampled_from(["standard", "modified"]))
    q = draw(st.lists(st.floats(-PI, PI, allow_nan=False), min_size=len(rows), max_size=len(rows)))
    return DHTable(rows=rows, convention=conv), np.array(q)


# ----- the DH formula itself ---------------------------------------------------------------
def test_dh_transform_matches_closed_forms():
    rng = np.random.default_rng(0)
    for _ in range(100):
        a, d = rng.normal(size=2)
        alpha, theta = rng.uniform(-PI, PI, 2)
        std = dh_transform(a, alpha, d, theta, "standard")
        mod = dh_transform(a, alpha, d, theta, "modified")
        assert np.allclose(std, closed_form_standard(a, alpha, d, theta), atol=1e-15)
        assert np.allclose(mod, closed_form_modified(a, alpha, d, theta), atol=1e-15)


def test_offsets_and_joint_variables_by_hand():
    # revolute: θ = q + offset; a = 1 along the rotated x axis
    t = DHTable(rows=[DHRow(a=1.0, alpha=0.0, d=0.2, theta=PI / 2)])
    robot = build_model(t)
    assert np.allclose(robot.fk(np.zeros(1), "tool")[:3, 3], [0.0, 1.0, 0.2], atol=1e-15)
    assert np.allclose(robot.fk(np.array([PI / 2]), "tool")[:3, 3], [-1.0, 0.0, 0.2], atol=1e-15)
    # prismatic: d = q + offset
    t = DHTable(rows=[DHRow(a=0.3, alpha=0.0, d=0.5, theta=0.0, joint="prismatic")])
    robot = build_model(t)
    assert np.allclose(robot.fk(np.zeros(1), "tool")[:3, 3], [0.3, 0.0, 0.5], atol=1e-15)
    assert np.allclose(robot.fk(np.array([0.2]), "tool")[:3, 3], [0.3, 0.0, 0.7], atol=1e-15)
    # modified: Rx(α) Tx(a) first, so the joint rotates about the translated axis
    t = DHTable(rows=[DHRow(a=1.0, alpha=PI / 2, d=0.4, theta=0.0)], convention="modified")
    robot = build_model(t)
    for q in (0.0, 0.7, -2.0):
        # Rx(π/2) maps z_1 to −y_0: the flange sits at (1, 0, 0) − 0.4·y_0 for every q
        assert np.allclose(robot.fk(np.array([q]), "tool")[:3, 3], [1.0, -0.4, 0.0], atol=1e-15)
    # prismatic joint axis: standard moves along z_{i-1}, modified along z_i
    t = DHTable(rows=[DHRow(a=0.0, alpha=PI / 2, d=0.0, theta=0.0, joint="prismatic")] * 2)
    tm = DHTable(rows=t.rows, convention="modified")
    q = np.array([0.0, 0.5])
    assert np.allclose(build_model(t).fk(q, "tool")[:3, 3], [0.0, -0.5, 0.0], atol=1e-15)
    assert np.allclose(build_model(tm).fk(q, "tool")[:3, 3], [0.0, 0.0, -0.5], atol=1e-15)


def test_standard_equals_modified_after_reindexing():
    """A standard table rewritten in Craig's form gives the same chain (plus a tool)."""
    rng = np.random.default_rng(1)
    for _ in range(10):
        std = random_table(rng, 6, "standard")
        prev = [(0.0, 0.0)] + [(r.a, r.alpha) for r in std.rows[:-1]]
        mod_rows = [
            DHRow(a=pa, alpha=pal, d=r.d, theta=r.theta, joint=r.joint)
            for (pa, pal), r in zip(prev, std.rows, strict=True)
        ]
        mod = DHTable(rows=mod_rows, convention="modified")
        last = std.rows[-1]
        tool = dh_transform(last.a, 0.0, 0.0, 0.0) @ rot_x(last.alpha)
        q = rng.uniform(-PI, PI, 6)
        assert np.allclose(std.fk(q), mod.fk(q, tool=tool), atol=1e-12)
        assert np.allclose(
            build_model(std).fk(q, "tool"), build_model(mod, tool=tool).fk(q, "tool")
        )


# ----- builder vs DHTable.fk ---------------------------------------------------------------
@settings(max_examples=60, deadline=None)
@given(table_and_q())
def test_build_model_fk_matches_table_fk(tq):
    table, q = tq
    robot = build_model(table)
    assert np.abs(robot.fk(q, "tool") - table.fk(q)).max() <= 1e-12
    frames = table.frames(q)
    for i in range(table.n + 1):
        assert np.abs(robot.fk(q, f"link_{i}") - frames[i]).max() <= 1e-12


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_build_model_with_base_and_tool_seeded(convention):
    rng = np.random.default_rng(42)
    for n in (1, 3, 7):
        table = random_table(rng, n, convention)
        base, tool = random_rigid(rng), random_rigid(rng)
        robot = build_model(table, base=base, tool=tool)
        assert robot.nq == n and robot.nv == n
        assert robot.joint_names == [f"joint_{i + 1}" for i in range(n)]
        for _ in range(20):
            q = rng.uniform(-PI, PI, n)
            ref = base @ table.fk(q) @ tool
            assert np.abs(robot.fk(q, "tool") - ref).max() <= 1e-12
            assert np.abs(table.fk(q, base=base, tool=tool) - ref).max() <= 1e-15
            assert np.abs(robot.fk(q, "link_0") - base).max() <= 1e-15


def test_joint_types_in_model():
    rows = [
        DHRow(a=0.1, alpha=0.2, d=0.3, theta=0.4),
        DHRow(a=0.1, alpha=0.2, d=0.3, theta=0.4, joint="prismatic"),
    ]
    robot = build_model(DHTable(rows=rows))
    assert robot.model.joints[1].shortname() == "JointModelRZ"
    assert robot.model.joints[2].shortname() == "JointModelPZ"


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_frame_jacobian_matches_finite_differences(convention):
    rng = np.random.default_rng(7)
    h = 1e-6
    tables = [random_table(rng, 6, convention) for _ in range(4)]
    if convention == "standard":
        tables.append(UR_DH_TABLES["ur5"])
    for table in tables:
        base, tool = random_rigid(rng), random_rigid(rng)
        robot = build_model(table, base=base, tool=tool)
        for _ in range(5):
            q = rng.uniform(-PI, PI, table.n)
            jac = robot.jacobian(q, "tool", "local_world_aligned")
            t0 = table.fk(q, base=base, tool=tool)
            fd = np.empty((6, table.n))
            for j in range(table.n):
                e = np.zeros(table.n)
                e[j] = h
                tp = table.fk(q + e, base=base, tool=tool)
                tm = table.fk(q - e, base=base, tool=tool)
                fd[:3, j] = (tp[:3, 3] - tm[:3, 3]) / (2 * h)
                w = (tp[:3, :3] - tm[:3, :3]) / (2 * h) @ t0[:3, :3].T
                fd[3:, j] = (w[2, 1], w[0, 2], w[1, 0])
            assert np.abs(jac - fd).max() <= 1e-6


# ----- limits and inertias -----------------------------------------------------------------
def test_limits_carried_into_model():
    rows = [
        DHRow(
            a=0.0, alpha=PI / 2, d=0.1, theta=0.0, lower=-1.0, upper=2.0, velocity=3.0, effort=4.0
        ),
        DHRow(a=0.2, alpha=0.0, d=0.0, theta=0.0, joint="prismatic", lower=0.0, upper=0.25),
        DHRow(a=0.2, alpha=0.0, d=0.0, theta=0.0),
    ]
    robot = build_model(DHTable(rows=rows))
    m = robot.model
    big = np.finfo(float).max
    assert np.array_equal(m.lowerPositionLimit, [-1.0, 0.0, -big])
    assert np.array_equal(m.upperPositionLimit, [2.0, 0.25, big])
    assert np.array_equal(m.velocityLimit, [3.0, big, big])
    assert np.array_equal(m.effortLimit, [4.0, big, big])
    assert np.array_equal(robot.limits.lower, [-1.0, 0.0, -big])
    lo, hi, vel, eff = DHTable(rows=rows).limits()
    inf = np.inf
    assert np.array_equal(lo, [-1.0, 0.0, -inf]) and np.array_equal(hi, [2.0, 0.25, inf])
    assert np.array_equal(vel, [3.0, inf, inf]) and np.array_equal(eff, [4.0, inf, inf])


def test_inertias_carried_into_model():
    rng = np.random.default_rng(3)
    rows = []
    for i in range(5):
        r = pin.exp3(rng.normal(size=3))
        inertia = r @ np.diag(rng.uniform(0.5, 1.0, 3) * 0.01) @ r.T
        rows.append(
            DHRow(
                a=rng.uniform(-0.5, 0.5),
                alpha=rng.uniform(-PI, PI),
                d=rng.uniform(-0.5, 0.5),
                theta=rng.uniform(-PI, PI),
                joint="prismatic" if i == 2 else "revolute",
                mass=rng.uniform(0.5, 5.0),
                com=rng.normal(size=3) * 0.1,
                inertia=inertia,
            )
        )
    rows.append(DHRow(a=0.1, alpha=0.0, d=0.0, theta=0.0))  # default inertial data
    for convention in ("standard", "modified"):
        table = DHTable(rows=rows, convention=convention)
        base = random_rigid(rng)
        robot = build_model(table, base=base)
        q = rng.uniform(-PI, PI, table.n)
        frames = table.frames(q)
        data = robot.model.createData()
        pin.forwardKinematics(robot.model, data, q)
        masses = [DEFAULT_LINK_MASS if r.mass is None else r.mass for r in rows]
        com_sum = np.zeros(3)
        for i, r in enumerate(rows):
            t = base @ frames[i + 1]
            com_link = np.zeros(3) if r.com is None else np.array(r.com)
            com_sum += masses[i] * (t[:3, :3] @ com_link + t[:3, 3])
            world = data.oMi[i + 1].act(robot.model.inertias[i + 1])
            inertia_link = DEFAULT_LINK_INERTIA if r.inertia is None else np.array(r.inertia)
            assert world.mass == pytest.approx(masses[i], rel=1e-14)
            assert np.allclose(world.inertia, t[:3, :3] @ inertia_link @ t[:3, :3].T, atol=1e-14)
        com = pin.centerOfMass(robot.model, data, q)
        assert np.allclose(com, com_sum / sum(masses), atol=1e-13)


def test_default_inertia_keeps_mass_matrix_positive_definite():
    robot = build_model(UR_DH_TABLES["ur3"])
    q = np.random.default_rng(0).uniform(-PI, PI, 6)
    mass = pin.crba(robot.model, robot.data, q)
    mass = np.triu(mass) + np.triu(mass, 1).T
    assert np.linalg.eigvalsh(mass).min() > 0.0
    assert robot.model.inertias[1].mass == DEFAULT_LINK_MASS


# ----- published UR tables vs the URDFs ---------------------------------------------------
@pytest.mark.parametrize("name", ["ur3", "ur5", "ur10"])
def test_ur_dh_table_matches_urdf(name):
    """The published UR DH table and example-robot-data's URDF describe the same arm.

    ``T_urdf(q) = B · T_dh(q) · C`` with constant B and C. B is the URDF's ``base`` frame
    (``base_link`` turned by π about z, UR's controller base frame); C is found at q = 0 and
    turns out to be the identity (``tool0`` is the DH flange).
    """
    urdf = load_example_robot(name, with_collision=False)
    table = UR_DH_TABLES[name]
    dh = build_model(table)
    assert urdf.joint_names == dh.joint_names == table.joint_names
    q0 = np.zeros(6)
    b = urdf.fk(q0, "base")
    c = np.linalg.inv(b @ table.fk(q0)) @ urdf.fk(q0, "tool0")
    assert np.allclose(b[:3, :3], np.diag([-1.0, -1.0, 1.0]), atol=1e-9)
    assert np.allclose(c, np.eye(4), atol=1e-9)
    rng = np.random.default_rng(11)
    worst = 0.0
    for _ in range(200):
        q = rng.uniform(-2 * PI, 2 * PI, 6)
        ref = urdf.fk(q, "tool0")
        worst = max(worst, np.abs(b @ table.fk(q) @ c - ref).max())
        worst = max(worst, np.abs(b @ dh.fk(q, "tool") @ c - ref).max())
    assert worst <= 1e-9


def test_ur_tables_are_read_only_and_limited():
    with pytest.raises(TypeError):
        UR_DH_TABLES["ur3"] = UR_DH_TABLES["ur5"]  # type: ignore[index]
    ur3 = build_model(UR_DH_TABLES["ur3"])
    # paper 12, Table 1
    assert np.allclose(ur3.limits.effort, [56, 56, 28, 12, 12, 12])
    assert np.allclose(ur3.limits.velocity, [PI, PI, PI, 2 * PI, 2 * PI, 2 * PI])
    assert np.allclose(ur3.limits.upper, 2 * PI)


# ----- tables from the papers ---------------------------------------------------------------
#: (x_p, y_p, θ_p, z_pj, P_0, Q_0 as (w, x, y, z)) of Sections 5.4 and 5.5 of paper 01.
PAPER01_STARTS = [
    (-0.1, -0.13, -PI / 2, 0.2, (-0.009, -0.6491, 0.9884), (0.0, 0.0, 1.0, 0.0)),
    (-1.3, 0.56, 0.0, 0.24, (-0.781, 0.669, 1.028), (0.0, 0.7071, -0.7071, 0.0)),
]
PAPER01_QA = np.deg2rad([0.0, -80.0, 110.0, -120.0, -90.0, 0.0])


@pytest.mark.parametrize("start", PAPER01_STARTS)
def test_paper01_table1_start_pose(start):
    """Paper 01's printed start poses, with the known Table 1 discrepancy (ERRATA.md).

    Orientation and height match the printed pose; the horizontal position is off by
    ~6 cm with the printed a = −0.049 for z_pj and within 2 cm with a = +0.011.
    """
    xp, yp, thp, zpj, p0, q0 = start
    q = np.concatenate([[thp, zpj], PAPER01_QA])
    base = trans(xp, yp, 0.0)
    printed = build_model(paper01_table(), base=base)
    assert printed.nq == 8
    assert np.allclose(printed.limits.upper[1], 0.25) and printed.limits.velocity[1] == 0.025
    t = printed.fk(q, "tool")
    assert np.abs(t[:3, :3] - quat_to_matrix(*q0)).max() < 1e-4
    assert abs(t[2, 3] - p0[2]) < 3.5e-3
    assert 0.05 < np.linalg.norm(t[:2, 3] - p0[:2]) < 0.07
    fixed = build_model(paper01_table(a_zpj=0.011), base=base).fk(q, "tool")
    assert np.linalg.norm(fixed[:3, 3] - p0) < 0.02


def test_paper04_table1_ur5_zero_pose_and_mount():
    """Paper 04 Table 1 (UR5, mm, positive a). No configuration is stated in the paper, so
    check q = 0 against the hand-derived pose, and the mount of Eq. 12."""
    d1, a2, a3, d4, d5, d6 = 0.0892, 0.425, 0.3923, 0.1092, 0.0947, 0.0823
    params = [
        (0, PI / 2, d1),
        (a2, 0, 0),
        (a3, 0, 0),
        (0, PI / 2, d4),
        (0, -PI / 2, d5),
        (0, 0, d6),
    ]
    rows = [
        DHRow(a=a, alpha=al, d=d, theta=0.0, lower=-2 * PI, upper=2 * PI) for a, al, d in params
    ]
    table = DHTable(rows=rows, name="paper04_ur5")
    robot = build_model(table)
    t = robot.fk(np.zeros(6), "tool")
    assert np.allclose(t[:3, 3], [a2 + a3, -(d4 + d6), d1 - d5], atol=1e-15)
    assert np.allclose(t[:3, :3], [[1, 0, 0], [0, 0, -1], [0, 1, 0]], atol=1e-15)
    # Eq. 12: the arm hangs from the platform, T = Trans(x, y, z) Rot(x, π) Π T_i T_tool
    mount = trans(0.3, -0.2, 1.5) @ rot_x(PI)
    t_tool = trans(0.0, 0.0, 0.113)
    hung = build_model(table, base=mount, tool=t_tool)
    q = np.random.default_rng(4).uniform(-PI, PI, 6)
    assert np.allclose(hung.fk(q, "tool"), mount @ table.fk(q) @ t_tool, atol=1e-12)


def test_paper03_charmie_offsets():
    """Paper 03 Table 1 (CHARMIE arm, deg and mm): q = 0 means θ = the printed offsets."""
    printed = [  # θ offset [deg], d [mm], l = a [mm], α [deg]
        (0.0, 0.00, 40.02, -90.0),
        (90.0, 66.10, 0.00, 90.0),
        (90.0, 287.83, 31.04, 90.0),
        (-26.6, 0.00, 0.00, -90.0),
        (0.0, 283.03, 59.74, 0.0),
    ]
    rows = [
        DHRow(a=l * 1e-3, alpha=math.radians(al), d=d * 1e-3, theta=math.radians(th))
        for th, d, l, al in printed
    ]
    robot = build_model(DHTable(rows=rows, name="charmie_arm"))
    rng = np.random.default_rng(5)
    for q in [np.zeros(5), *rng.uniform(-PI, PI, (5, 5))]:
        ref = np.eye(4)
        for (th, d, l, al), qi in zip(printed, q, strict=True):
            ref = ref @ closed_form_standard(
                l * 1e-3, math.radians(al), d * 1e-3, math.radians(th) + qi
            )
        assert np.abs(robot.fk(q, "tool") - ref).max() <= 1e-12


# ----- validation ------------------------------------------------------------------------
@pytest.mark.parametrize(
    "kwargs",
    [
        {"a": float("nan")},
        {"d": float("inf")},
        {"a": "x"},
        {"joint": "spherical"},
        {"lower": 1.0, "upper": 0.0},
        {"velocity": -1.0},
        {"effort": -1.0},
        {"mass": -1.0},
        {"com": (0.0, 0.0, 0.0)},
        {"mass": 1.0, "com": (0.0, 0.0)},
        {"mass": 1.0, "inertia": np.eye(2)},
        {"mass": 1.0, "inertia": [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]},
        {"mass": 1.0, "inertia": np.diag([1.0, -1.0, 1.0])},
        {"mass": 1.0, "inertia": np.diag([1.0, 1.0, 3.0])},
        {"name": ""},
    ],
)
def test_row_validation(kwargs):
    base = {"a": 0.0, "alpha": 0.0, "d": 0.0, "theta": 0.0}
    with pytest.raises(InputError):
        DHRow(**{**base, **kwargs})


def test_row_normalizes_and_compares():
    r1 = DHRow(a=1, alpha=0, d=0, theta=0, mass=1.0, com=np.array([0, 0, 0.1]), inertia=np.eye(3))
    r2 = DHRow(a=1.0, alpha=0.0, d=0.0, theta=0.0, mass=1.0, com=(0, 0, 0.1), inertia=np.eye(3))
    assert r1 == r2 and hash(r1) == hash(r2)
    assert r1.com == (0.0, 0.0, 0.1)


def test_table_and_build_validation():
    row = DHRow(a=0.0, alpha=0.0, d=0.0, theta=0.0)
    with pytest.raises(InputError):
        DHTable(rows=[])
    with pytest.raises(InputError):
        DHTable(rows=[row], convention="craig")  # type: ignore[arg-type]
    with pytest.raises(InputError):
        DHTable(rows=[row, "x"])  # type: ignore[list-item]
    with pytest.raises(InputError):
        DHTable(rows=[DHRow(a=0, alpha=0, d=0, theta=0, name="j")] * 2)
    with pytest.raises(InputError):
        DHTable(rows=[DHRow(a=0, alpha=0, d=0, theta=0, name="tool")])
    table = DHTable(rows=[row, row])
    with pytest.raises(InputError):
        table.fk(np.zeros(3))
    with pytest.raises(InputError):
        table.fk(np.array([0.0, np.nan]))
    with pytest.raises(InputError):
        build_model(table, tool=np.diag([1.0, 1.0, 2.0, 1.0]))
    with pytest.raises(InputError):
        build_model(table, base=np.eye(3))
    with pytest.raises(InputError):
        build_model(table, base=np.diag([1.0, 1.0, -1.0, 1.0]))

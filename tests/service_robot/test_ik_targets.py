"""Tests of airis.service_robot.ik_targets (the ik CLI's target CSV and its solutions).

References: FK-made targets (the answer is re-measured with the arm's FK), hand-written
malformed files (each error names the file and the line), the reach bound.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from airis.errors import InputError
from airis.service_robot.arm import Arm
from airis.service_robot.ik_targets import (
    IKTarget,
    SolveJob,
    read_targets,
    solve_job,
    solve_targets,
)


@pytest.fixture(scope="module")
def arm() -> Arm:
    return Arm()


def write(tmp_path, text, name="t.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_read_position_and_axis(tmp_path):
    p = write(tmp_path, "x,y,z\n0.1,0.2,0.3\n\n-0.1, 0, 0.25\n")
    ts = read_targets(p)
    assert [t.position for t in ts] == [(0.1, 0.2, 0.3), (-0.1, 0.0, 0.25)]
    assert all(t.axis is None for t in ts)
    p = write(tmp_path, "ax,ay,az,x,y,z\n0,0,2,0.1,0.2,0.3\n3,4,0,0,0,0.5\n")
    ts = read_targets(p)
    assert ts[0].position == (0.1, 0.2, 0.3) and ts[0].axis == (0.0, 0.0, 1.0)
    assert ts[1].axis == pytest.approx((0.6, 0.8, 0.0), abs=1e-15)


@pytest.mark.parametrize(
    ("text", "line", "match"),
    [
        ("x,y\n0,0\n", 1, "bad header"),
        ("x,y,z,ax\n0,0,0,1\n", 1, "bad header"),
        ("x,y,z,w\n0,0,0,1\n", 1, "bad header"),
        ("x,x,z\n0,0,0\n", 1, "bad header"),
        ("x,y,z\n0,0,0\n0,0\n", 3, "2 values, expected 3"),
        ("x,y,z\n0,0,0,1\n", 2, "4 values"),
        ("x,y,z\n0,a,0\n", 2, "number"),
        ("x,y,z\n0,nan,0\n", 2, "finite"),
        ("x,y,z\n0,inf,0\n", 2, "finite"),
        ("x,y,z,ax,ay,az\n0.1,0,0,0,0,0\n", 2, "zero vector"),
        ("x,y,z\n", None, "no target rows"),
    ],
)
def test_bad_files_one_line(tmp_path, text, line, match):
    p = write(tmp_path, text)
    with pytest.raises(InputError, match=match) as err:
        read_targets(p)
    msg = str(err.value)
    assert "\n" not in msg and "t.csv" in msg
    assert err.value.line == line


def test_missing_and_empty_file(tmp_path):
    with pytest.raises(InputError):
        read_targets(tmp_path / "none.csv")
    with pytest.raises(InputError):
        read_targets(write(tmp_path, "\n\n"))


def test_target_value_checks():
    with pytest.raises(InputError):
        IKTarget((0.0, 0.0, math.nan))
    with pytest.raises(InputError):
        IKTarget((0.0, 0.0, 0.1), (0.0, 0.0, 0.0))


def test_solve_fk_made_targets_round_trip(arm, tmp_path):
    rng = np.random.default_rng(31)
    qs = rng.uniform(-math.pi / 2, math.pi / 2, (30, 5))
    rows = ["x,y,z,ax,ay,az"]
    for q in qs[:15]:
        t = arm.fk(q)
        rows.append(",".join(repr(float(v)) for v in (*t[:3, 3], *(3.0 * t[:3, 2]))))
    p = write(tmp_path, "\n".join(rows) + "\n")
    # the default 50 starts (12 missed about 1 % of FK-made targets with the axis)
    sols = solve_targets(Arm(), read_targets(p))
    for q, s in zip(qs[:15], sols, strict=True):
        t_ref, t_got = arm.fk(q), arm.fk(np.array(s.q))
        assert s.reachable and s.position_error_m <= 1e-9
        assert np.linalg.norm(t_got[:3, 3] - t_ref[:3, 3]) <= 1e-9
        assert np.linalg.norm(t_got[:3, 2] - t_ref[:3, 2]) <= 1e-9
        assert s.target == tuple(t_ref[:3, 3].tolist())
    pos = [IKTarget(tuple(arm.position(q))) for q in qs[15:]]
    for t, s in zip(pos, solve_targets(arm, pos, seed=7), strict=True):
        assert s.reachable and np.linalg.norm(arm.position(np.array(s.q)) - t.position) <= 1e-9
        assert all(abs(v) <= math.pi / 2 + 1e-15 for v in s.q)


def test_unreachable_flagged_and_json_ready(arm):
    far = IKTarget((arm.reach + 0.1, 0.0, 0.0))
    near = IKTarget(tuple(arm.position(np.zeros(5))))
    a, b = solve_targets(arm, [far, near])
    assert not a.reachable and a.position_error_m >= 0.1 - 1e-9
    assert b.reachable
    d = a._asdict()
    assert isinstance(d["q"], tuple) and all(isinstance(v, float) for v in d["q"])
    assert isinstance(d["reachable"], bool) and isinstance(d["position_error_m"], float)


def test_seeded_and_map_independent(arm):
    rng = np.random.default_rng(32)
    ts = [IKTarget(tuple(arm.position(q))) for q in rng.uniform(-1.5, 1.5, (6, 5))]
    a = solve_targets(arm, ts, seed=3)
    b = solve_targets(arm, ts, seed=3, map_fn=lambda f, xs: [f(x) for x in reversed(xs)][::-1])
    assert a == b
    assert solve_job(SolveJob(arm, ts[2], 5)) == a[2]

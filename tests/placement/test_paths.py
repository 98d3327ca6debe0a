"""Tests for airis.placement.paths (path primitives, timing, sampling, spec files)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from airis.core.differentiation import derivative
from airis.core.geometry import quat_angle_between
from airis.errors import InputError
from airis.placement.paths import (
    Arc,
    CartesianPath,
    Dwell,
    Line,
    RestToRestProfile,
    load_path_spec,
)

DOWN = np.array([1.0, 0.0, 0.0, 0.0])  # tool z pointing down

STADIUM = """\
name: stadium
description: two half circles joined by lines, tangent everywhere
start: {position: [0.0, 0.3, 0.1], orientation: [1, 0, 0, 0]}
segments:
  - line: {to: [0.1, 0.3, 0.1]}
  - arc: {center: [0.1, 0.25, 0.1], angle_deg: -180, axis: [0, 0, 1]}
  - line: {to: [0.0, 0.2, 0.1]}
  - arc: {center: [0.0, 0.25, 0.1], angle_deg: -180}
"""
STADIUM_LENGTH = 0.1 + 0.05 * math.pi + 0.1 + 0.05 * math.pi


def _dist_to_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    u = np.clip((p - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
    return np.linalg.norm(p - (a + u[:, None] * (b - a)), axis=1)


def _dist_to_circle(p: np.ndarray, c: np.ndarray, axis: np.ndarray, r: float) -> np.ndarray:
    w = p - c
    axial = w @ axis
    radial = np.linalg.norm(w - axial[:, None] * axis, axis=1)
    return np.hypot(axial, radial - r)


def _write(tmp_path: Path, text: str, name: str = "spec.yaml") -> Path:
    f = tmp_path / name
    f.write_text(text)
    return f


# --------------------------------------------------------------------------- profile


def test_profile_cruise_case_is_analytic() -> None:
    prof = RestToRestProfile.plan(1.0, speed=0.2, accel=0.5)
    ramp = math.pi * 0.2 / (2 * 0.5)
    assert prof.peak_speed == 0.2
    assert prof.ramp_time == pytest.approx(ramp)
    assert prof.duration == pytest.approx(2 * ramp + (1.0 - 0.2 * ramp) / 0.2)
    t = np.linspace(0.0, prof.duration, 20001)
    assert prof.position(prof.duration) == 1.0
    assert prof.position(0.0) == 0.0
    np.testing.assert_allclose(prof.velocity(np.array([0.0, prof.duration])), 0.0, atol=1e-15)
    np.testing.assert_allclose(prof.acceleration(np.array([0.0, prof.duration])), 0.0, atol=1e-12)
    assert np.max(prof.acceleration(t)) == pytest.approx(0.5, rel=1e-6)
    assert np.min(prof.acceleration(t)) == pytest.approx(-0.5, rel=1e-6)
    assert np.max(prof.velocity(t)) <= 0.2
    # position, velocity and acceleration are consistent
    np.testing.assert_allclose(derivative(t, prof.position(t)), prof.velocity(t), atol=1e-7)
    np.testing.assert_allclose(derivative(t, prof.velocity(t)), prof.acceleration(t), atol=1e-4)


def test_profile_short_distance_lowers_cruise_speed() -> None:
    prof = RestToRestProfile.plan(0.01, speed=1.0, accel=1.0)
    v = math.sqrt(2 * 1.0 * 0.01 / math.pi)
    assert prof.peak_speed == pytest.approx(v)
    assert prof.cruise_time == 0.0
    assert prof.duration == pytest.approx(2 * math.pi * v / 2)
    t = np.linspace(0.0, prof.duration, 5001)
    assert np.max(prof.acceleration(t)) == pytest.approx(1.0, rel=1e-6)
    assert prof.position(prof.duration) == 0.01


@settings(max_examples=60, deadline=None)
@given(
    distance=st.floats(1e-6, 10.0),
    speed=st.floats(1e-3, 5.0),
    accel=st.floats(1e-2, 50.0),
)
def test_property_profile_invariants(distance: float, speed: float, accel: float) -> None:
    prof = RestToRestProfile.plan(distance, speed, accel)
    t = np.linspace(0.0, prof.duration, 2001)
    s = prof.position(t)
    assert s[-1] == distance
    assert np.all(np.diff(s) >= -1e-12 * distance)
    assert np.max(prof.velocity(t)) <= speed * (1 + 1e-12)
    assert np.max(np.abs(prof.acceleration(t))) <= accel * (1 + 1e-9)
    assert prof.duration >= distance / speed * (1 - 1e-12)


# --------------------------------------------------------------------------- sampling


def test_line_starts_ends_at_rest_and_respects_speed_and_accel() -> None:
    path = CartesianPath([0.0, 0.0, 0.0], DOWN, [Line([0.5, 0.0, 0.0])])
    traj = path.sample(speed=0.2, dt=0.002, accel=1.0)
    speed = traj.tool_speed()
    assert speed[0] < 1e-3 * 0.2 and speed[-1] < 1e-3 * 0.2
    assert np.max(speed) <= 0.2 * (1 + 1e-9)
    assert np.max(speed) == pytest.approx(0.2, rel=1e-9)
    accel = derivative(traj.t, speed)
    assert np.max(np.abs(accel)) == pytest.approx(1.0, rel=0.03)
    np.testing.assert_array_equal(traj.positions[0], [0, 0, 0])
    np.testing.assert_array_equal(traj.positions[-1], [0.5, 0, 0])
    np.testing.assert_array_equal(traj.quaternions, np.tile(DOWN, (traj.n, 1)))


def test_time_grid_is_uniform_with_exact_final_sample() -> None:
    path = CartesianPath([0.0, 0.0, 0.0], DOWN, [Line([0.3, 0.1, 0.0])])
    traj = path.sample(speed=0.1, dt=0.01, accel=0.7)
    total = RestToRestProfile.plan(math.hypot(0.3, 0.1), 0.1, 0.7).duration
    assert traj.t[-1] == total
    k = np.arange(traj.n - 1)
    np.testing.assert_array_equal(traj.t[:-1], k * 0.01)
    assert 0.0 < traj.t[-1] - traj.t[-2] <= 0.01 + 1e-15


def test_stadium_spec_samples_lie_on_primitives_and_close(tmp_path: Path) -> None:
    path = load_path_spec(_write(tmp_path, STADIUM))
    assert path.name == "stadium"
    assert path.description.startswith("two half circles")
    assert path.length == pytest.approx(STADIUM_LENGTH, rel=1e-14)
    traj = path.sample(speed=0.1, dt=0.005, accel=1.0)
    p = traj.positions
    z = np.array([0.0, 0.0, 1.0])
    dists = np.stack(
        [
            _dist_to_segment(p, np.array([0.0, 0.3, 0.1]), np.array([0.1, 0.3, 0.1])),
            _dist_to_circle(p, np.array([0.1, 0.25, 0.1]), z, 0.05),
            _dist_to_segment(p, np.array([0.1, 0.2, 0.1]), np.array([0.0, 0.2, 0.1])),
            _dist_to_circle(p, np.array([0.0, 0.25, 0.1]), z, 0.05),
        ]
    )
    # arcs are half circles: keep each to its own side
    dists[1, p[:, 0] < 0.1 - 1e-12] = np.inf
    dists[3, p[:, 0] > 1e-12] = np.inf
    # every sample lies on its primitive, and the primitives are visited in order
    k = 0
    for i in range(traj.n):
        while dists[k, i] >= 1e-9:
            k += 1
            assert k < 4, f"sample {i} at {p[i]} is off the path"
    # the loop is tangent everywhere: one run, so the speed only stops at the ends
    speed = traj.tool_speed()
    assert np.max(speed) <= 0.1 * (1 + 1e-9)
    ramp = math.pi * 0.1 / (2 * 1.0)
    cruise = (traj.t >= ramp) & (traj.t <= traj.t[-1] - ramp)
    assert np.min(speed[cruise]) > 0.1 * (1 - 1e-3)
    np.testing.assert_allclose(p[-1], p[0], atol=1e-12)
    assert traj.path_length == pytest.approx(STADIUM_LENGTH, rel=1e-4)
    tangential = derivative(traj.t, speed)
    assert np.max(np.abs(tangential)) == pytest.approx(1.0, rel=0.05)


def test_total_length_matches_analytic() -> None:
    segments = [
        Line([0.2, 0.0, 0.0]),
        Arc([0.2, 0.1, 0.0], angle=math.pi / 2),  # r = 0.1, ends at (0.3, 0.1, 0)
        Arc([0.3, 0.1, -0.05], angle=-2.5, axis=[0.0, 1.0, 0.0]),  # r = 0.05
        Line([0.0, 0.0, 0.0]),
    ]
    path = CartesianPath([0.0, 0.0, 0.0], DOWN, segments)
    end_of_arcs = np.array([0.3 + 0.05 * math.sin(-2.5), 0.1, -0.05 + 0.05 * math.cos(-2.5)])
    expected = 0.2 + 0.1 * math.pi / 2 + 0.05 * 2.5 + np.linalg.norm(end_of_arcs)
    assert path.length == pytest.approx(expected, rel=1e-14)
    traj = path.sample(speed=0.1, dt=0.002)
    assert traj.path_length == pytest.approx(expected, rel=1e-5)
    np.testing.assert_array_equal(traj.positions[-1], [0.0, 0.0, 0.0])


def test_corners_force_zero_speed_and_collinear_joints_do_not() -> None:
    corner = CartesianPath([0.0, 0.0, 0.0], DOWN, [Line([0.2, 0.0, 0.0]), Line([0.2, 0.2, 0.0])])
    straight = CartesianPath([0.0, 0.0, 0.0], DOWN, [Line([0.2, 0.0, 0.0]), Line([0.4, 0.0, 0.0])])
    kw = {"speed": 0.1, "dt": 0.002, "accel": 1.0}
    one = RestToRestProfile.plan(0.2, 0.1, 1.0).duration
    tc = corner.sample(**kw)
    ts = straight.sample(**kw)
    assert tc.duration == pytest.approx(2 * one, rel=1e-12)
    assert ts.duration == pytest.approx(RestToRestProfile.plan(0.4, 0.1, 1.0).duration)
    i = np.argmin(np.linalg.norm(tc.positions - [0.2, 0.0, 0.0], axis=1))
    assert abs(tc.t[i] - one) <= kw["dt"]
    assert tc.tool_speed()[i] < 0.01 * kw["speed"]
    j = np.argmin(np.linalg.norm(ts.positions - [0.2, 0.0, 0.0], axis=1))
    assert ts.tool_speed()[j] == pytest.approx(0.1, rel=1e-9)


def test_line_into_tangent_arc_is_one_run_and_non_tangent_arc_stops() -> None:
    smooth = CartesianPath([0, 0, 0], DOWN, [Line([0.1, 0, 0]), Arc([0.1, 0.05, 0], math.pi)])
    cusp = CartesianPath([0, 0, 0], DOWN, [Line([0.1, 0, 0]), Arc([0.1, 0.05, 0], -math.pi)])
    length = 0.1 + 0.05 * math.pi
    assert smooth.length == pytest.approx(length) and cusp.length == pytest.approx(length)
    kw = {"speed": 0.1, "dt": 0.01, "accel": 1.0}
    assert smooth.sample(**kw).duration == pytest.approx(
        RestToRestProfile.plan(length, 0.1, 1.0).duration
    )
    assert cusp.sample(**kw).duration == pytest.approx(
        RestToRestProfile.plan(0.1, 0.1, 1.0).duration
        + RestToRestProfile.plan(0.05 * math.pi, 0.1, 1.0).duration
    )


def test_arc_about_tilted_axis_with_axial_offset() -> None:
    axis = np.array([1.0, 1.0, 0.0]) / math.sqrt(2)
    center = np.array([0.0, 0.0, 0.0])
    start = np.array([0.1, 0.1, 0.2])  # 0.1414 m along the axis, 0.2 m off it
    path = CartesianPath(start, DOWN, [Arc(center, 1.5, axis)])
    assert path.length == pytest.approx(0.2 * 1.5)
    traj = path.sample(speed=0.05, dt=0.01)
    circle_center = center + (start @ axis) * axis
    assert np.max(_dist_to_circle(traj.positions, circle_center, axis, 0.2)) < 1e-9
    # right-hand rule: positive angle about the axis
    v0 = traj.positions[1] - traj.positions[0]
    assert np.cross(start - circle_center, v0) @ axis > 0


def test_orientation_follows_arc_length_and_pure_turn_uses_angular_speed() -> None:
    target = np.array([0.0, 0.0, math.sin(0.5), math.cos(0.5)])  # 1 rad about z
    path = CartesianPath(
        [0, 0, 0],
        [0.0, 0.0, 0.0, 1.0],
        [Line([0.2, 0, 0], orientation_to=target), Line([0.2, 0, 0], orientation_to=-DOWN)],
    )
    traj = path.sample(speed=0.1, dt=0.005, accel=1.0, angular_speed=0.5, angular_accel=2.0)
    move = traj.positions[:, 0] < 0.2
    ident = np.array([0.0, 0.0, 0.0, 1.0])
    angle = quat_angle_between(ident, traj.quaternions[move])
    np.testing.assert_allclose(angle, traj.positions[move, 0] / 0.2 * 1.0, atol=1e-9)
    # pure turn: position held, angle pi/2 ... from target to DOWN
    t_move = RestToRestProfile.plan(0.2, 0.1, 1.0).duration
    turn_angle = float(quat_angle_between(target, DOWN))
    t_turn = RestToRestProfile.plan(turn_angle, 0.5, 2.0).duration
    assert traj.duration == pytest.approx(t_move + t_turn, rel=1e-12)
    later = traj.t > t_move
    np.testing.assert_array_equal(traj.positions[later], np.tile([0.2, 0, 0], (later.sum(), 1)))
    assert quat_angle_between(traj.quaternions[-1], DOWN) < 1e-12
    # quaternion signs stay continuous and the angular rate stays under the limit
    assert np.all(np.sum(traj.quaternions[1:] * traj.quaternions[:-1], axis=1) > 0)
    steps = quat_angle_between(traj.quaternions[1:], traj.quaternions[:-1])[later[1:]]
    assert np.max(steps / np.diff(traj.t)[later[1:]]) <= 0.5 * (1 + 1e-9)


def test_dwell_holds_the_pose() -> None:
    path = CartesianPath(
        [0, 0, 0], DOWN, [Line([0.1, 0, 0]), Dwell(0.5), Dwell(0.0), Line([0.1, 0.1, 0])]
    )
    one = RestToRestProfile.plan(0.1, 0.1, 1.0).duration
    traj = path.sample(speed=0.1, dt=0.01, accel=1.0)
    assert traj.duration == pytest.approx(2 * one + 0.5, rel=1e-12)
    held = (traj.t >= one) & (traj.t <= one + 0.5)
    assert held.sum() >= 49
    np.testing.assert_array_equal(traj.positions[held], np.tile([0.1, 0, 0], (held.sum(), 1)))


def test_path_construction_errors() -> None:
    with pytest.raises(ValueError, match="zero length and no orientation change"):
        CartesianPath([0, 0, 0], DOWN, [Line([0, 0, 0])])
    with pytest.raises(ValueError, match="zero radius"):
        CartesianPath([0, 0, 0], DOWN, [Arc([0, 0, 1], 1.0)])
    with pytest.raises(ValueError):
        CartesianPath([0, 0, 0], DOWN, [])
    with pytest.raises(ValueError):
        Arc([0, 0, 0], 0.0)
    with pytest.raises(ValueError):
        Arc([0, 0, 0], 1.0, axis=[0, 0, 2])
    with pytest.raises(ValueError):
        Dwell(-1.0)
    with pytest.raises(TypeError):
        CartesianPath([0, 0, 0], DOWN, ["line"])  # type: ignore[list-item]


@pytest.mark.parametrize(
    "kwargs", [{"speed": 0.0}, {"speed": 0.1, "dt": -1}, {"speed": 0.1, "accel": math.inf}]
)
def test_sample_rejects_bad_options(kwargs: dict) -> None:
    path = CartesianPath([0, 0, 0], DOWN, [Line([0.1, 0, 0])])
    with pytest.raises(InputError, match="must be a positive number"):
        path.sample(**kwargs)


def test_sample_rejects_timeless_path() -> None:
    with pytest.raises(InputError, match="takes no time"):
        CartesianPath([0, 0, 0], DOWN, [Dwell(0.0)]).sample(0.1)


@st.composite
def polylines(draw: st.DrawFn) -> np.ndarray:
    seed = draw(st.integers(0, 2**32 - 1))
    n = draw(st.integers(1, 6))
    rng = np.random.default_rng(seed)
    steps = rng.normal(size=(n, 3)) * rng.uniform(0.01, 0.3, size=(n, 1))
    if draw(st.booleans()):
        steps[: n // 2 + 1] = steps[0]  # some collinear joints
    return np.vstack([np.zeros(3), np.cumsum(steps, axis=0)])


@settings(max_examples=30, deadline=None)
@given(points=polylines(), speed=st.floats(0.05, 0.5), accel=st.floats(0.2, 5.0))
def test_property_polyline_monotone_and_speed_bound(
    points: np.ndarray, speed: float, accel: float
) -> None:
    path = CartesianPath(points[0], DOWN, [Line(p) for p in points[1:]])
    seg_len = np.linalg.norm(np.diff(points, axis=0), axis=1)
    assert path.length == pytest.approx(seg_len.sum(), rel=1e-12)
    traj = path.sample(speed=speed, dt=0.01, accel=accel)
    assert np.max(traj.tool_speed()) <= speed * (1 + 1e-9)
    assert traj.duration >= seg_len.sum() / speed
    np.testing.assert_array_equal(traj.positions[0], points[0])
    np.testing.assert_array_equal(traj.positions[-1], points[-1])
    # every sample lies on the polyline, with arc-length coordinate non-decreasing
    a, d = points[:-1], np.diff(points, axis=0)
    w = traj.positions[:, None, :] - a
    u = np.clip(np.einsum("nkj,kj->nk", w, d) / seg_len**2, 0.0, 1.0)
    off = np.linalg.norm(w - u[..., None] * d, axis=2)
    coord = np.where(off < 1e-9, np.concatenate([[0.0], np.cumsum(seg_len)[:-1]]) + u * seg_len, -1)
    s_prev = 0.0
    for i, candidates in enumerate(coord):
        ahead = candidates[candidates >= s_prev - 1e-9]
        assert ahead.size, f"sample {i} at {traj.positions[i]} is off the path or moves back"
        s_prev = float(ahead.min())


# --------------------------------------------------------------------------- spec files


def test_brief_example_spec_loads(tmp_path: Path) -> None:
    text = """\
name: A
description: free text
start: {position: [0.0, 0.3, 0.1], orientation: [1, 0, 0, 0]}
segments:
  - line: {to: [0.1, 0.3, 0.1]}
  - arc: {center: [0.1, 0.25, 0.1], angle_deg: 180, axis: [0, 0, 1]}
  - line: {to: [0.0, 0.2, 0.1], orientation_to: [1, 0, 0, 0]}
  - dwell: {duration: 0.5}
"""
    path = load_path_spec(_write(tmp_path, text))
    assert path.length == pytest.approx(0.2 + 0.05 * math.pi)
    np.testing.assert_allclose(path.end_position, [0.0, 0.2, 0.1], atol=1e-15)
    traj = path.sample(speed=0.05)
    assert traj.name == "A"
    np.testing.assert_allclose(traj.positions[-1], [0.0, 0.2, 0.1], atol=1e-15)


def test_spec_defaults_name_and_normalises_near_unit_vectors(tmp_path: Path) -> None:
    text = """\
start: {position: [0, 0, 0], orientation: [0, 0, 0, 1.0004]}
segments:
  - line: {to: [0.1, 0, 0]}
  - arc: {center: [0.1, 0.1, 0], angle_rad: 1.0, axis: [0, 0, 0.9995]}
"""
    path = load_path_spec(_write(tmp_path, text, "my_path.yaml"))
    assert path.name == "my_path"
    assert np.linalg.norm(path.start_orientation) == pytest.approx(1.0, abs=1e-15)
    arc = path.segments[1]
    assert isinstance(arc, Arc)
    assert np.linalg.norm(arc.axis) == pytest.approx(1.0, abs=1e-15)


HEAD = "start: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}\nsegments:\n"


@pytest.mark.parametrize(
    ("segments", "line", "phrase"),
    [
        ("  - spline: {to: [1, 0, 0]}\n", 3, "segments[0]: unknown segment type 'spline'"),
        ("  - line: {to: [1, 0, 0]}\n  - circle: {}\n", 4, "valid: line, arc, dwell"),
        ("  - line: {to: [1, 0]}\n", 3, "segments[0] (line) to: expected 3 numbers, got 2"),
        ("  - line: {to: [1, 0, x]}\n", 3, "expected finite numbers"),
        ("  - line: {to: [1, 0, 0], speed: 2}\n", 3, "unknown key 'speed'"),
        ("  - line: {orientation_to: [0, 0, 0, 1]}\n", 3, "missing 'to'"),
        (
            "  - line: {to: [1, 0, 0]}\n  - line: {to: [2, 0, 0], orientation_to: [0, 0, 0, 2]}\n",
            4,
            "segments[1] (line) orientation_to: expected a unit vector, got norm 2",
        ),
        (
            "  - line: {to: [1, 0, 0]}\n"
            "  - arc: {center: [1, 1, 0], angle_deg: 90, axis: [0, 0, 2]}\n",
            4,
            "segments[1] (arc) axis: expected a unit vector, got norm 2",
        ),
        (
            "  - line: {to: [1, 0, 0]}\n  - arc: {center: [1, 0, 5], angle_deg: 90}\n",
            4,
            "segments[1] (arc): zero radius",
        ),
        ("  - arc: {center: [1, 0, 0]}\n", 3, "exactly one of 'angle_deg'"),
        ("  - arc: {center: [1, 0, 0], angle_deg: 0}\n", 3, "non-zero"),
        ("  - dwell: {duration: -1}\n", 3, "segments[0] (dwell): duration must be >= 0"),
        ("  - dwell: {duration: true}\n", 3, "expected a finite number"),
        ("  - line: {to: [0, 0, 0]}\n", 3, "zero length and no orientation change"),
        ("  - [1, 2]\n", 3, "segments[0]: expected a mapping with one key"),
        ("  - line: {to: [1, 0, 0]}\n    arc: {center: [0, 0, 0]}\n", 3, "one key"),
    ],
)
def test_malformed_segment_names_file_index_and_line(
    tmp_path: Path, segments: str, line: int, phrase: str
) -> None:
    f = _write(tmp_path, HEAD + segments)
    with pytest.raises(InputError) as info:
        load_path_spec(f)
    assert info.value.path == f
    assert info.value.line == line
    assert str(info.value).startswith(f"{f}:{line}: ")
    assert phrase in str(info.value)


@pytest.mark.parametrize(
    ("text", "phrase"),
    [
        ("- 1\n- 2\n", "spec: expected a mapping"),
        ("segments: [{line: {to: [1, 0, 0]}}]\n", "start: missing"),
        ("start: {position: [0, 0, 0]}\nsegments: []\n", "start.orientation: missing"),
        (HEAD.replace("[0, 0, 0, 1]", "[0, 0, 1]"), "start.orientation: expected 4 numbers"),
        ("start: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}\n", "segments: expected"),
        (HEAD + "  - line: {to: [1, 0, 0]}\nspeed: 3\n", "unknown key 'speed'"),
        (HEAD + "  - line: {to: [1, 0, 0]\n", "invalid YAML"),
        ("name: [1]\n" + HEAD + "  - line: {to: [1, 0, 0]}\n", "name: expected text"),
    ],
)
def test_malformed_spec_top_level(tmp_path: Path, text: str, phrase: str) -> None:
    f = _write(tmp_path, text)
    with pytest.raises(InputError) as info:
        load_path_spec(f)
    assert info.value.path == f
    assert phrase in str(info.value)


def test_missing_spec_file(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="file not found"):
        load_path_spec(tmp_path / "nope.yaml")

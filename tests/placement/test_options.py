"""Options of a placement run: every bad value is refused with its parameter named,
before any file is read or anything allocated."""

import pytest

from airis.errors import InputError
from airis.placement.options import MAX_GRID_POINTS, Options, grid_size, trajectory_kind


def test_defaults_are_the_papers():
    o = Options()
    assert (o.robot, o.trajectory, o.step, o.search, o.velocity_limits) == (
        "ur3",
        "A1",
        0.03,
        "grid",
        "ratings",
    )


@pytest.mark.parametrize(
    ("kwargs", "param"),
    [
        ({"seed": -1}, "seed"),
        ({"step": float("nan")}, "step"),
        ({"step": 0.0}, "step"),
        ({"step": 1e300}, "step"),
        ({"dt": float("inf")}, "dt"),
        ({"dt": -0.01}, "dt"),
        ({"accel": 1e300}, "accel"),
        ({"speed": 0.0, "trajectory": "p.yaml"}, "speed"),
        ({"speed": 0.1}, "speed"),  # a run fixes its speed
        ({"dt": 0.01, "trajectory": "x.tum"}, "dt"),
        ({"budget": 0}, "budget"),
        ({"budget": 10**12}, "budget"),
        ({"robot": "ur7"}, "robot"),
        ({"search": "pso"}, "search"),
        ({"velocity_limits": "fast"}, "velocity_limits"),
        ({"trajectory": "Z9"}, "trajectory"),
        ({"region": (0, 1, 0, 1)}, "region"),
        ({"region": (1, 0, 0, 1, 0, 1)}, "region"),
        ({"region": (0, float("nan"), 0, 1, 0, 1)}, "region"),
        ({"region": (-1e300, 1e300, -1, 1, 0, 1)}, "region"),
        ({"region": (-1, 1, -1, 1, 0, 1), "step": 0.001}, "region"),
        ({"collision_resolution": -1.0}, "collision_resolution"),
        ({"continuity_factor": 1.0}, "continuity_factor"),
    ],
)
def test_bad_values_name_their_parameter(kwargs, param):
    with pytest.raises(InputError) as exc:
        Options(**kwargs)
    assert exc.value.param == param


def test_grid_size_counts_lattice_points_and_flat_axes():
    assert grid_size((0, 0, 0), (0.09, 0.09, 0.09), 0.03) == 64
    assert grid_size((0, 0, 0.05), (0.09, 0.09, 0.05), 0.03) == 16  # a plane keeps one value
    assert grid_size((-1e300,) * 3, (1e300,) * 3, 0.03) > MAX_GRID_POINTS


def test_trajectory_kind(tmp_path):
    assert trajectory_kind("B2") == "run"
    assert trajectory_kind("path.YML") == "yaml"
    assert trajectory_kind("x.tum") == "tum"
    (tmp_path / "noext").write_text("0 0 0 0 0 0 0 1\n")
    assert trajectory_kind(str(tmp_path / "noext")) == "tum"

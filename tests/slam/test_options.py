"""The options of ``airis slam``: every field validated, named errors."""

from __future__ import annotations

import pytest

from airis.errors import InputError
from airis.slam.options import (
    METHODS,
    EstimatorOptions,
    Options,
    SimOptions,
    Topics,
    parse_methods,
)


def test_defaults_are_valid_and_run_every_method():
    o = Options()
    assert o.methods == METHODS
    assert o.scene == "corridor" and o.gps == "factor"
    assert o.simulation == SimOptions(scene="corridor", seed=0, x_imu=-0.063)


def test_methods_parse_in_order_without_duplicates():
    assert parse_methods(" single, hsdlio,single ") == ("single", "hsdlio")
    with pytest.raises(InputError, match="loam") as e:
        parse_methods("hsdlio,loam")
    assert e.value.param == "methods"
    with pytest.raises(InputError, match="no method"):
        parse_methods(" , ")


def test_topics_parse_keeps_defaults_for_empty_parts():
    t = Topics.parse("/a,,/imu")
    assert (t.lidar1, t.lidar2, t.imu, t.gps) == ("/a", Topics().lidar2, "/imu", Topics().gps)
    with pytest.raises(InputError) as e:
        Topics.parse("a,b")
    assert e.value.param == "topics"


@pytest.mark.parametrize(
    ("kwargs", "param"),
    [
        ({"gps": "maybe"}, "gps"),
        ({"seed": -1}, "seed"),
        ({"duration": 0.0}, "duration"),
        ({"duration": float("nan")}, "duration"),
        ({"x_imu": float("inf")}, "x_imu"),
        ({"bag": " "}, "bag"),
        ({"fail_ate_fraction": 0.0}, "fail_ate_fraction"),
    ],
)
def test_bad_run_options_name_their_field(kwargs, param):
    with pytest.raises(InputError) as e:
        Options(**kwargs)
    assert e.value.param == param


@pytest.mark.parametrize(
    ("kwargs", "param"),
    [
        ({"window_s": 0.0}, "window_s"),
        ({"segment_theta_deg": 0.0}, "segment_theta_deg"),
        ({"min_cluster": 0}, "min_cluster"),
        ({"curvature": "cubic"}, "curvature"),
        ({"edge_threshold": -1.0}, "edge_threshold"),
        ({"degeneracy_threshold": 2.0}, "degeneracy_threshold"),
        ({"zero_velocity_updates": "yes"}, "zero_velocity_updates"),
    ],
)
def test_bad_estimator_options_name_their_field(kwargs, param):
    with pytest.raises(InputError) as e:
        EstimatorOptions(**kwargs)
    assert e.value.param == param


@pytest.mark.parametrize(
    ("kwargs", "param"),
    [
        ({"pcd_every": -1}, "pcd_every"),
        ({"arrival_min": 0.05, "arrival_max": 0.01}, "arrival_max"),
        ({"lidar2_delay": 0.1}, "lidar2_delay"),
        ({"scene": ""}, "scene"),
    ],
)
def test_bad_simulation_options_name_their_field(kwargs, param):
    with pytest.raises(InputError) as e:
        SimOptions(**kwargs)
    assert e.value.param == param

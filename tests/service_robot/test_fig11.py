"""Fig. 11 recomputed: the field is Eq. 5's sum, its stable headings are its zero
crossings with negative slope, and the printed σ_i repels more widely than the team's."""

from __future__ import annotations

import math

import numpy as np
import pytest

from airis.errors import InputError
from airis.service_robot.dynamical_system import heading_rate, wrap_angle
from airis.service_robot.fig11 import SCENES, scene_field, stable_headings


@pytest.mark.parametrize("scene", SCENES)
@pytest.mark.parametrize("sigma", ["team", "printed"])
def test_field_is_eq5_sum_and_matches_the_controller(scene, sigma):
    f = scene_field(scene, sigma, samples=361)
    np.testing.assert_allclose(f.field, f.attractor + f.each.sum(axis=0), atol=1e-12)
    # the controller's own Eq. 5 at a few headings (independent code path)
    for k in range(0, 361, 37):
        ref, _ = heading_rate(float(f.phi[k]), f.repellers, f.psi_target, 1.5)
        assert f.field[k] == pytest.approx(ref, abs=1e-12)
    assert f.stable.size >= 1
    for s in f.stable:  # a stable fixed point: dφ/dt ≈ 0 with negative slope
        val, slope = heading_rate(float(s), f.repellers, f.psi_target, 1.5)
        assert abs(val) < 0.05 and slope < 0
    # the chosen heading is one of the stable ones
    gaps = np.abs(np.asarray(wrap_angle(f.stable - f.chosen_heading)))
    assert gaps.min() < 0.02


def test_printed_sigma_is_wider():
    a, b = scene_field("a", "team"), scene_field("a", "printed")
    assert (b.repellers.sigma >= a.repellers.sigma - 1e-12).all()
    assert (b.repellers.sigma > a.repellers.sigma).any()


def test_obstacles_push_the_heading_away_from_the_target():
    f = scene_field("a")
    assert f.psi_target == 0.0
    assert abs(f.chosen_heading) > math.radians(5)  # the disc ahead deflects it
    assert 0.0 < f.v_des <= 0.5


def test_stable_headings_of_a_sine():
    phi = -math.pi + 2 * math.pi * np.arange(720) / 720
    s = stable_headings(phi, -np.sin(phi - 0.3))
    np.testing.assert_allclose(s, [0.3], atol=1e-4)


def test_bad_scene():
    with pytest.raises(InputError, match="scene"):
        scene_field("c")

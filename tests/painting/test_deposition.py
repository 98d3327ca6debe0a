"""Film thickness model (beyond paper 04)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from airis.errors import InputError
from airis.painting.deposition import dwell_from_speed, thickness_map


def _plane(half: float, step: float, z: float = 0.0, tilt: float = 0.0):
    g = np.arange(-half, half + 1e-9, step)
    x, y = np.meshgrid(g, g)
    pts = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
    c, s = math.cos(tilt), math.sin(tilt)
    R = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    pts = pts @ R.T + [0, 0, z]
    n = np.tile(R[:, 2], (len(pts), 1))
    return pts, n


@pytest.mark.parametrize("model", ["gaussian", "beta"])
@pytest.mark.parametrize("z, tilt", [(0.0, 0.0), (-40.0, 0.0), (0.0, 0.5)])
def test_single_spray_integrates_to_the_deposited_volume(model, z, tilt):
    step = 1.0
    pts, n = _plane(400.0, step, z, tilt)
    th = thickness_map(
        [[0, 0, 0.0]],
        [[0, 0, 1.0]],
        pts,
        n,
        50.0,
        model=model,
        dwell=2.0,
        rate=0.5,
        cutoff=8.0,
    )
    volume = th.values.sum() * step * step / 1000.0  # µm·mm² -> mm³
    assert volume == pytest.approx(2.0 * 0.5, rel=2e-3)


def test_footprint_on_the_reference_plane():
    pts, n = _plane(120.0, 2.0)
    th = thickness_map([[0, 0, 0.0]], [[0, 0, 1.0]], pts, n, 50.0, model="beta", beta=2.0)
    peak = 2.0 / (math.pi * 50.0**2) * 1000.0  # β/(πr²) in µm per mm³
    assert th.max == pytest.approx(peak, rel=1e-9)
    r = np.linalg.norm(pts[:, :2], axis=1)
    assert np.all(th.values[r >= 50.0] == 0.0)
    inside = r < 50.0
    assert np.allclose(th.values[inside], peak * (1 - (r[inside] / 50) ** 2), rtol=1e-9)


def test_uniform_grid_gives_low_cv():
    pts, n = _plane(300.0, 5.0)
    g = np.arange(-450.0, 451.0, 28.0)
    tx, ty = np.meshgrid(g, g)
    targets = np.column_stack([tx.ravel(), ty.ravel(), np.zeros(tx.size)])
    th = thickness_map(targets, np.tile([0, 0, 1.0], (len(targets), 1)), pts, n, 50.0)
    assert th.cv < 0.01
    sparse = np.column_stack([tx.ravel(), ty.ravel(), np.zeros(tx.size)])[::7]
    th2 = thickness_map(sparse, np.tile([0, 0, 1.0], (len(sparse), 1)), pts, n, 50.0)
    assert th2.cv > 5 * th.cv


def test_thickness_falls_with_standoff_and_incidence():
    pts, n = _plane(2.0, 1.0)  # a small patch under the gun
    tgt, tn = [[0, 0, 0.0]], [[0, 0, 1.0]]
    peaks = [thickness_map(tgt, tn, pts, n, 50.0, standoff=h).max for h in (80, 113, 150, 200)]
    assert np.all(np.diff(peaks) < 0)
    assert peaks[2] / peaks[1] == pytest.approx((113 / 150) ** 2, rel=0.01)
    # same gun, the sample surface turned away from the spray: cos γ
    center = np.zeros((1, 3))
    vals = []
    for ang in (0.0, 0.3, 0.6, 1.0, 1.5):
        m = np.array([[math.sin(ang), 0.0, math.cos(ang)]])
        vals.append(thickness_map(tgt, tn, center, m, 50.0).max)
    assert np.all(np.diff(vals) < 0)
    assert vals[2] / vals[0] == pytest.approx(math.cos(0.6), rel=1e-9)
    back = thickness_map(tgt, tn, center, [[0, 0, -1.0]], 50.0)
    assert back.max == 0.0


def test_dwell_and_errors():
    assert dwell_from_speed(28.0, 200.0) == pytest.approx(0.14)
    with pytest.raises(InputError):
        dwell_from_speed(28.0, 0.0)
    p = np.zeros((1, 3))
    with pytest.raises(InputError):
        thickness_map(p, [[0, 0, 1.0]], p, [[0, 0, 1.0]], 50.0, model="cone")
    with pytest.raises(InputError):
        thickness_map(p, [[0, 0, 1.0]], p, [[0, 0, 1.0]], -1.0)
    with pytest.raises(InputError):
        thickness_map(p, [[0, 0, 1.0]], p, [[0, 0, 1.0]], 50.0, dwell=-1.0)

"""Spray spacing (Eq. 6, ERRATA 04) and compression (Eq. 7) of paper 04."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from airis.errors import InputError
from airis.painting.coverage import (
    compress,
    default_h_min,
    lattice_pitch,
    overlap_ratio,
    spacing,
)


def test_eq6_oracles_from_errata():
    assert spacing(50.0, 0.4) == pytest.approx(49.2, abs=0.05)
    assert spacing(50.0, 0.4, "printed") == pytest.approx(64.1, abs=0.05)


def test_exact_overlap_is_the_lens_area():
    r, d = 50.0, 49.2
    rng = np.random.default_rng(0)
    pts = rng.uniform(-r, r, (400_000, 2))
    in_a = np.sum(pts**2, axis=1) <= r * r
    in_b = np.sum((pts - [d, 0.0]) ** 2, axis=1) <= r * r
    mc = (in_a & in_b).sum() / in_a.sum()
    assert overlap_ratio(d, r) == pytest.approx(mc, abs=0.005)


@pytest.mark.parametrize("formula", ["exact", "printed"])
def test_overlap_falls_monotonically(formula):
    d = np.linspace(0.0, 100.0, 501)
    p = np.array([overlap_ratio(x, 50.0, formula) for x in d])
    assert p[0] == pytest.approx(1.0) and p[-1] == pytest.approx(0.0, abs=1e-12)
    assert np.all(np.diff(p) < 0)


@pytest.mark.parametrize("args", [(0.0, 0.4), (-5.0, 0.4), (50.0, 0.0), (50.0, 1.0), (50.0, 1.5)])
def test_spacing_rejects(args):
    with pytest.raises(InputError):
        spacing(*args)
    with pytest.raises(InputError):
        spacing(50.0, 0.4, "other")  # type: ignore[arg-type]


def test_lattice_pitch():
    assert lattice_pitch(49.2) == 28  # floor(49.2 / √3)
    assert default_h_min(49.2) == 14.0
    with pytest.raises(InputError):
        lattice_pitch(1.5)


def _check(points, normals, d, representative):
    c = compress(points, normals, d, representative=representative)
    k = c.pitch
    # every original point maps to exactly one compressed point
    assert c.label.shape == (len(points),)
    allm = np.sort(np.concatenate(c.members))
    assert np.array_equal(allm, np.arange(len(points)))
    for j, mem in enumerate(c.members):
        assert np.all(c.label[mem] == j)
    # members share one Eq. 7 lattice cell
    cells = np.round(points / k)
    for mem in c.members:
        assert np.all(cells[mem] == cells[mem[0]])
    dist = np.linalg.norm(points - c.points[c.label], axis=1)
    # lattice point: within half the cell diagonal k√3/2 ≤ d/2; member: within k√3 ≤ d
    bound = k * math.sqrt(3.0) / 2.0 if representative == "lattice" else k * math.sqrt(3.0)
    assert np.all(dist <= bound + 1e-9)
    assert bound <= (d / 2.0 if representative == "lattice" else d) + 1e-12
    assert np.allclose(np.linalg.norm(c.normals, axis=1), 1.0)
    return c


@given(
    pts=arrays(
        np.float64, st.tuples(st.integers(1, 200), st.just(3)), elements=st.floats(-500, 500)
    ),
    d=st.floats(2.0, 120.0),
    rep=st.sampled_from(["member", "lattice"]),
)
@settings(max_examples=60, deadline=None)
def test_compression_properties(pts, d, rep):
    rng = np.random.default_rng(len(pts))
    n = rng.normal(size=pts.shape)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    _check(pts, n, d, rep)


def test_compression_of_a_plane():
    g = np.arange(0.0, 500.0, 2.0)
    x, y = np.meshgrid(g, g)
    pts = np.column_stack([x.ravel(), y.ravel(), np.full(x.size, 0.3)])
    n = np.tile([0.0, 0.0, 1.0], (len(pts), 1))
    c = _check(pts, n, 49.2, "member")
    assert np.allclose(c.points[:, 2], 0.3)  # members stay on the surface
    assert np.allclose(c.normals, [0, 0, 1])
    spacing_xy = np.diff(np.unique(np.round(c.points[:, 0])))
    assert np.all(np.abs(spacing_xy[1:-1] - 28.0) <= 2.0)  # one target per 28 mm cell
    assert len(c.points) == len(np.unique(np.round(pts[:, :2] / 28.0), axis=0))
    lat = compress(pts, n, 49.2, representative="lattice")
    assert np.allclose(lat.points % 28.0, 0.0)


def test_compress_rejects():
    p = np.zeros((3, 3))
    with pytest.raises(InputError):
        compress(p, np.ones((2, 3)), 49.2)
    with pytest.raises(InputError):
        compress(p, np.ones((3, 3)), 1.0)
    with pytest.raises(InputError):
        compress(p, np.ones((3, 3)), 49.2, representative="mean")  # type: ignore[arg-type]

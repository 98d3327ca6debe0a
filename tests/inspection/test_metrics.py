"""aMSE (Eq. 5) and path length against brute-force references: the reference polyline
sampled densely, the nearest sample taken per position."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from airis.inspection import metrics
from airis.inspection.metrics import amse, distance_to_polyline, path_length


def _dense(polyline: np.ndarray, step: float) -> np.ndarray:
    pts = [polyline[:1]]
    for a, b in itertools.pairwise(polyline):
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
        t = np.linspace(0.0, 1.0, n + 1)[1:, None]
        pts.append(a + t * (b - a))
    return np.concatenate(pts)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_amse_matches_dense_sampling(seed):
    rng = np.random.default_rng(seed)
    ref = np.cumsum(rng.normal(0.0, 3.0, (6, 2)), axis=0)
    path = ref[0] + rng.uniform(-5, 15, (100, 2))
    step = 1e-3
    dense = _dense(ref, step)
    d2 = np.min(((path[:, None, :] - dense[None]) ** 2).sum(-1), axis=1)
    brute = d2.mean()
    ours = amse(path, ref)
    # the dense nearest sample is at most step/2 farther than the polyline
    assert ours <= brute + 1e-12
    assert brute - ours <= step * np.sqrt(d2.max()) + step**2
    assert ours > 0.1


def test_distance_chunked_equals_unchunked(monkeypatch):
    rng = np.random.default_rng(3)
    ref = rng.uniform(0, 10, (9, 2))
    pts = rng.uniform(0, 10, (500, 2))
    full = distance_to_polyline(pts, ref)
    monkeypatch.setattr(metrics, "_CHUNK", 17)
    np.testing.assert_allclose(distance_to_polyline(pts, ref), full, rtol=0, atol=1e-12)


def test_simple_values():
    ref = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]]
    # on the reference: 0; beside it at 0.5 m: 0.25 m²; beyond its end: to the end point
    assert amse(ref, ref) == 0.0
    assert amse([[5.0, 0.5], [10.5, 5.0]], ref) == pytest.approx(0.25)
    assert amse([[13.0, 14.0]], ref) == pytest.approx(25.0)
    assert amse([[1.0, 1.0]], [[0.0, 0.0]]) == pytest.approx(2.0)  # a one-point reference
    # a repeated reference vertex (zero-length segment) is harmless
    assert amse([[5.0, 2.0]], [[0, 0], [0, 0], [10, 0]]) == pytest.approx(4.0)
    assert path_length(ref) == pytest.approx(20.0)
    assert path_length([[1.0, 2.0]]) == 0.0


@pytest.mark.parametrize(
    "bad", [np.zeros((0, 2)), np.zeros((3, 3)), np.array([[0.0, np.nan]]), np.zeros(4)]
)
def test_bad_arrays_raise(bad):
    with pytest.raises(ValueError, match="path_xy"):
        amse(bad, [[0, 0], [1, 0]])

"""Adaptive time synchronization (paper Sec. 3.3.2): stamps only, arrival order ignored."""

from __future__ import annotations

import numpy as np
import pytest

from airis.errors import InputError
from airis.slam.sync import Synchronizer, synchronize


def _streams(rng, n=60, offset=0.037, drop=(7, 31), jitter=2e-4):
    t1 = 100.0 + 0.1 * np.arange(n) + rng.normal(0.0, jitter, n)
    t2 = t1 + offset + rng.normal(0.0, jitter, n)
    keep = np.setdiff1d(np.arange(n), drop)  # L2 dropouts: those L1 sweeps get None
    return t1, t2[keep], keep


def _brute(t1, t2, max_offset):
    """Mutual nearest neighbours by an O(N M) double loop (the reference)."""
    out = []
    for i, a in enumerate(t1):
        d = np.abs(t2 - a)
        j = int(np.argmin(d))
        back = int(np.argmin(np.abs(t1 - t2[j])))
        out.append((i, j if back == i and d[j] <= max_offset else None))
    return out


def test_pairs_match_bruteforce_and_offset():
    rng = np.random.default_rng(0)
    t1, t2, keep = _streams(rng)
    pairs, off = synchronize(t1, t2)
    assert pairs == _brute(t1, t2, 0.05)
    assert [i for i, _ in pairs] == list(range(t1.size))  # every L1 sweep exactly once
    assert pairs[7] == (7, None) and pairs[31] == (31, None)
    matched = [(i, j) for i, j in pairs if j is not None]
    assert len(matched) == t2.size
    assert all(keep[j] == i for i, j in matched)
    assert abs(off - 0.037) < 1e-3


def test_max_offset_rejects_far_partner():
    pairs, off = synchronize([0.0, 1.0], [0.2, 1.01], max_offset=0.05)
    assert pairs == [(0, None), (1, 0 + 1)]
    assert off == pytest.approx(0.01)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_online_ignores_arrival_order(seed):
    rng = np.random.default_rng(seed)
    t1, t2, _ = _streams(rng, n=80)
    msgs = [(0, t, i) for i, t in enumerate(t1)] + [(1, t, j) for j, t in enumerate(t2)]
    arrival = np.array([t + rng.uniform(0.005, 0.040) for _, t, _ in msgs])
    sync = Synchronizer(max_offset=0.05)
    out = []
    for k in np.argsort(arrival):
        out += sync.push(*msgs[k])
    n_before_flush = len(out)
    out += sync.flush()
    assert n_before_flush >= t1.size - 2  # online: nearly everything is emitted before flush
    got = [(p.payload1, p.payload2) for p in out]
    ref, off = synchronize(t1, t2)
    assert got == ref
    assert abs(sync.offset_s - 0.037) < 1e-3
    assert abs(sync.offset_s - off) < 1e-12


def test_bad_stamps():
    with pytest.raises(InputError, match="increasing"):
        synchronize([0.0, 0.0], [0.1])
    with pytest.raises(InputError, match="max_offset"):
        synchronize([0.0], [0.1], max_offset=0.0)
    with pytest.raises(InputError, match="topic"):
        Synchronizer().push(2, 0.0)

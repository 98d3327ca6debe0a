"""Adaptive time synchronization of the two lidars (paper Sec. 3.3.2, Figs. 4-5).

The paper pairs the horizontal lidar's sweeps (queue PL_P, topic 0, "L1") with the vertical
lidar's (queue PV_P, topic 1, "L2") like ROS ``message_filters`` ApproximateTime with two
queues: the latest head of the queues is the pivot and it is matched with the message of the
other queue whose stamp is nearest. The output depends on the **stamps only**, never on the
arrival order. The constant offset between the lidars is then the median of the matched
differences ``stamp2 - stamp1``.

Choices (the paper gives no formula):

* A pair (i, j) is a *mutual nearest* match: j is the L2 stamp nearest to L1 stamp i, i is the
  L1 stamp nearest to L2 stamp j, and ``|stamp2_j - stamp1_i| <= max_offset``. Ties go to the
  earlier stamp. For regular 10 Hz streams with a constant offset this is what ApproximateTime
  outputs, and it is a pure function of the two stamp sets.
* Every L1 sweep is output exactly once (the issue: one pose per synchronised pair, no skipped
  sweeps); an L1 sweep without a partner gets ``j = None`` and is processed by L1 alone.
* :class:`Synchronizer` is the online form: fed in arrival order, it emits an L1 sweep once
  both queues hold a stamp later than ``stamp1 + 2 * max_offset`` (plus ``max_lateness``),
  when no later arrival can change its match; :meth:`Synchronizer.flush` emits the rest at the
  end. Its pairs equal :func:`synchronize`'s on the same stamps whatever the arrival order,
  provided each topic's own messages arrive no more than ``max_lateness`` out of stamp order.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from airis.errors import InputError

__all__ = ["SyncedPair", "Synchronizer", "synchronize"]


def _check_stamps(name: str, stamps) -> np.ndarray:
    t = np.asarray(stamps, dtype=np.float64).reshape(-1)
    if not np.all(np.isfinite(t)):
        raise InputError("stamps must be finite", param=name)
    if t.size > 1 and np.any(np.diff(t) <= 0.0):
        raise InputError("stamps must be strictly increasing", param=name)
    return t


def _nearest(sorted_t: np.ndarray, query: np.ndarray) -> np.ndarray:
    """Index of the nearest element of ``sorted_t`` to each query (ties to the earlier one)."""
    n = sorted_t.size
    k = np.searchsorted(sorted_t, query, side="left")
    lo = np.clip(k - 1, 0, n - 1)
    hi = np.clip(k, 0, n - 1)
    take_lo = np.abs(query - sorted_t[lo]) <= np.abs(sorted_t[hi] - query)
    return np.where(take_lo, lo, hi)


def _mutual_pairs(t1: np.ndarray, t2: np.ndarray, max_offset: float) -> np.ndarray:
    """For each L1 stamp, the index of its mutual-nearest L2 stamp within max_offset, else -1."""
    out = np.full(t1.size, -1, dtype=np.int64)
    if t1.size == 0 or t2.size == 0:
        return out
    j = _nearest(t2, t1)
    back = _nearest(t1, t2[j])
    ok = (back == np.arange(t1.size)) & (np.abs(t2[j] - t1) <= max_offset)
    out[ok] = j[ok]
    return out


def synchronize(
    stamps1, stamps2, *, max_offset: float = 0.05
) -> tuple[list[tuple[int, int | None]], float]:
    """Pair L1 sweeps with L2 sweeps by their stamps (Sec. 3.3.2).

    Args:
        stamps1: (N,) strictly increasing L1 stamps [s].
        stamps2: (M,) strictly increasing L2 stamps [s].
        max_offset: largest accepted ``|stamp2 - stamp1|`` of a pair [s].

    Returns:
        ``(pairs, offset_s)``: ``pairs[i] = (i, j)`` for every L1 sweep i in order, j the
        matched L2 index or None; ``offset_s`` the median of ``stamp2_j - stamp1_i`` over the
        matches (nan when there is none).
    """
    if not (np.isfinite(max_offset) and max_offset > 0):
        raise InputError("max_offset must be > 0", param="max_offset")
    t1 = _check_stamps("stamps1", stamps1)
    t2 = _check_stamps("stamps2", stamps2)
    j = _mutual_pairs(t1, t2, float(max_offset))
    pairs = [(i, None if jj < 0 else int(jj)) for i, jj in enumerate(j.tolist())]
    m = j >= 0
    offset = float(np.median(t2[j[m]] - t1[m])) if m.any() else float("nan")
    return pairs, offset


class SyncedPair(NamedTuple):
    """One synchronised output: an L1 sweep and its L2 partner (or None)."""

    stamp1: float
    payload1: Any
    stamp2: float | None
    payload2: Any


@dataclass
class _Msg:
    stamp: float
    payload: Any


class Synchronizer:
    """Online adaptive time synchronization fed in arrival order (Sec. 3.3.2).

    Args:
        max_offset: largest accepted ``|stamp2 - stamp1|`` of a pair [s].
        max_lateness: how far out of stamp order one topic's own messages may arrive [s].

    Example:
        >>> s = Synchronizer()
        >>> s.push(0, 0.0, "a") + s.push(1, 0.037, "b") + s.push(0, 0.1, "c")
        []
        >>> s.push(1, 0.137, "d") + s.push(0, 0.2, "e") + s.push(1, 0.237, "f")
        [SyncedPair(stamp1=0.0, payload1='a', stamp2=0.037, payload2='b')]
    """

    def __init__(self, *, max_offset: float = 0.05, max_lateness: float = 0.0):
        if not (np.isfinite(max_offset) and max_offset > 0):
            raise InputError("max_offset must be > 0", param="max_offset")
        if not (np.isfinite(max_lateness) and max_lateness >= 0):
            raise InputError("max_lateness must be >= 0", param="max_lateness")
        self.max_offset = float(max_offset)
        self.max_lateness = float(max_lateness)
        self._q: tuple[list[_Msg], list[_Msg]] = ([], [])  # sorted by stamp
        self._done1: list[float] = []  # stamps of emitted L1 sweeps still in the look-back
        self._watermark = [-np.inf, -np.inf]
        self._deltas: list[float] = []

    @property
    def offset_s(self) -> float:
        """Median of the matched ``stamp2 - stamp1`` so far [s] (nan before the first match)."""
        return float(np.median(self._deltas)) if self._deltas else float("nan")

    def push(self, topic: int, stamp: float, payload: Any = None) -> list[SyncedPair]:
        """Insert one message; return the L1 sweeps that became final, in stamp order."""
        if topic not in (0, 1):
            raise InputError(f"topic index must be 0 or 1, got {topic!r}", param="topic")
        stamp = float(stamp)
        if not np.isfinite(stamp):
            raise InputError("stamp must be finite", param="stamp")
        q = self._q[topic]
        keys = [m.stamp for m in q]
        k = bisect.bisect_left(keys, stamp)
        if (k < len(q) and q[k].stamp == stamp) or (topic == 0 and stamp in self._done1):
            raise InputError(f"duplicate stamp {stamp} on topic {topic}", param="stamp")
        q.insert(k, _Msg(stamp, payload))
        self._watermark[topic] = max(self._watermark[topic], stamp)
        horizon = min(self._watermark) - self.max_lateness - 2.0 * self.max_offset
        return self._emit(lambda t: t < horizon)

    def flush(self) -> list[SyncedPair]:
        """Emit every pending L1 sweep (end of the stream)."""
        return self._emit(lambda t: True)

    def _emit(self, ready) -> list[SyncedPair]:
        q1, q2 = self._q
        out: list[SyncedPair] = []
        while q1 and ready(q1[0].stamp):
            m1 = q1[0]
            # every stamp that can influence m1's match is known: decide on the buffered window
            t1 = np.array(self._done1 + [m.stamp for m in q1])
            t2 = np.array([m.stamp for m in q2])
            i = len(self._done1)
            j = int(_mutual_pairs(t1[i : i + 1], t2, self.max_offset)[0]) if t2.size else -1
            if j >= 0 and int(_nearest(t1, t2[j : j + 1])[0]) != i:
                j = -1
            if j >= 0:
                m2 = q2[j]  # stays queued: the mutual test keeps it from matching twice
                self._deltas.append(m2.stamp - m1.stamp)
                out.append(SyncedPair(m1.stamp, m1.payload, m2.stamp, m2.payload))
            else:
                out.append(SyncedPair(m1.stamp, m1.payload, None, None))
            q1.pop(0)
            self._done1.append(m1.stamp)
            # forget what can no longer be anyone's nearest neighbour
            keep = m1.stamp - 2.0 * self.max_offset
            self._done1 = [t for t in self._done1 if t >= keep]
            while q2 and q2[0].stamp < keep:
                q2.pop(0)
        return out

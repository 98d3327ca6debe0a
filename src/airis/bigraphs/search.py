"""The walk search of Table 22 (Cybulski & Zieliński, paper 13, Sec. 3.4): the six
strategies (:class:`Strategy`) in :func:`find_walks`, on a compact array form of ``M_K^t``
(one row per mission course: state, SAT times and ids, parent row, transition) whose columns
are capped at ``N`` courses per state after every multiplication ``M_K^{t+1} = M_K^t · M_F``
("first N" / "best N", by ``E``), searched up to ``L`` steps.

Choices where the paper is silent: a course that reaches a goal state is harvested and not
extended further (trs-ssp's ``forceNoIdling``); within a column of ``M_K^{t+1}`` the order is
the convolution's (source state, then transition function, then course), which "first N"
keeps; "best N" sorts by ``E`` (descending, ties in that order). The mission-time limit ``T``
prunes courses during the search (times never decrease along a walk, so a pruned course has
no admissible extension); forbidden patterns are checked on the scenario states at every time
``d`` built by the verification phases (Sec. 3.3.2), and "first" strategies continue to longer
walks when every walk of the first length is rejected.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from typing import TYPE_CHECKING, Any

import numpy as np

from airis.bigraphs.goals import goal_states
from airis.bigraphs.statespace import Sync, TransitionFunction, n_objects, transition_functions
from airis.bigraphs.verify import verify_walk
from airis.bigraphs.walks import Walk, walk_from_functions
from airis.errors import AirisError, InputError

if TYPE_CHECKING:
    from airis.bigraphs.tts import TTS

log = logging.getLogger(__name__)


class PlanningError(AirisError):
    """The walk search cannot go on (for instance an unlimited strategy outgrows memory)."""


class Strategy(StrEnum):
    """Walk-finding strategies of Table 22 (the CLI strings)."""

    FIRST = "first"  #: All first found: every walk of the shortest length
    FIRST_N = "first-n"  #: First N found: the shortest, columns capped by first N
    BEST_N = "best-n"  #: First N best found: the shortest, columns capped by best N (E)
    UP_TO_L = "up-to-l"  #: All up to a certain length
    FIRST_N_UP_TO_L = "first-n-up-to-l"  #: First N up to a certain length
    BEST_N_UP_TO_L = "best-n-up-to-l"  #: Best N up to a certain length

    @property
    def capped(self) -> bool:
        return self in (Strategy.FIRST_N, Strategy.BEST_N, Strategy.FIRST_N_UP_TO_L,
                        Strategy.BEST_N_UP_TO_L)  # fmt: skip

    @property
    def best(self) -> bool:
        return self in (Strategy.BEST_N, Strategy.BEST_N_UP_TO_L)

    @property
    def up_to_length(self) -> bool:
        return self in (Strategy.UP_TO_L, Strategy.FIRST_N_UP_TO_L, Strategy.BEST_N_UP_TO_L)

    @property
    def title(self) -> str:
        """The strategy's name in Table 22."""
        return _TITLES[self]


_TITLES = {
    Strategy.FIRST: "All first found",
    Strategy.FIRST_N: "First N found",
    Strategy.BEST_N: "First N best found",
    Strategy.UP_TO_L: "All up to a certain length",
    Strategy.FIRST_N_UP_TO_L: "First N up to a certain length",
    Strategy.BEST_N_UP_TO_L: "Best N up to a certain length",
}


def parse_strategy(name: str | Strategy) -> Strategy:
    """The :class:`Strategy` named ``name``; :class:`InputError` lists the valid names."""
    try:
        return Strategy(name)
    except ValueError:
        valid = ", ".join(s.value for s in Strategy)
        raise InputError(f"unknown strategy {name!r}; valid: {valid}") from None


# ----------------------------------------------------------------------------------------
# The capped convolution search (Table 22)


class _Layer:
    """``M_K^t`` as arrays: one row per mission course, rows grouped by state.

    Only the frontier keeps ``state`` and ``times``; earlier layers keep ``parent`` (row of
    the layer before) and ``tf`` (transition function) for rebuilding walks.
    """

    __slots__ = ("parent", "state", "tf", "times")

    def __init__(self, state, times, parent, tf) -> None:
        self.state, self.times, self.parent, self.tf = state, times, parent, tf

    def __len__(self) -> int:
        return int(self.parent.shape[0])

    def take(self, idx: np.ndarray) -> _Layer:
        return _Layer(None if self.state is None else self.state[idx],
                      None if self.times is None else self.times[:, idx],
                      self.parent[idx], self.tf[idx])  # fmt: skip

    @staticmethod
    def concat(parts: list[_Layer]) -> _Layer:
        if len(parts) == 1:
            return parts[0]
        return _Layer(np.concatenate([p.state for p in parts]),
                      np.concatenate([p.times for p in parts], axis=1),
                      np.concatenate([p.parent for p in parts]),
                      np.concatenate([p.tf for p in parts]))  # fmt: skip

    def retire(self) -> None:
        """Drop what only the frontier needs."""
        self.state = self.times = None

    def nbytes(self) -> int:
        return sum(getattr(self, s).nbytes for s in self.__slots__ if getattr(self, s) is not None)


def _scores(times: np.ndarray) -> np.ndarray:
    """``E`` for every course of a times array ``(n_o, K)`` (0 where ``t_max = 0``)."""
    if times.shape[0] == 0:
        return np.zeros(times.shape[1])
    tmax = times[0].astype(np.float64)
    total = tmax.copy()
    for row in times[1:]:
        np.maximum(tmax, row, out=tmax)
        total += row
    return np.divide(total, tmax, out=np.zeros_like(total), where=tmax > 0)


def _truncate(layer: _Layer, n: int | None, best: bool) -> _Layer:
    """Group rows by state (stable) and keep the first / best ``n`` of every group."""
    if len(layer) == 0:
        return layer
    if best:
        # one stable sort on "state ascending, E descending" (E lies in [0, n_o])
        span = layer.times.shape[0] + 2.0
        key = layer.state * span + (span - 1.0 - _scores(layer.times))
        order = np.argsort(key, kind="stable")
    else:
        order = np.argsort(layer.state, kind="stable")
    if n is not None:
        st = layer.state[order]
        first = np.r_[0, np.flatnonzero(st[1:] != st[:-1]) + 1]
        group_start = np.repeat(first, np.diff(np.r_[first, len(st)]))
        order = order[(np.arange(len(st)) - group_start) < n]
    return layer.take(order)


@dataclass
class SearchStats:
    """What a search did: steps taken, courses kept per step, memory of the kept layers."""

    steps: int = 0
    courses: list[int] = field(default_factory=list)
    layer_bytes: int = 0
    harvested: int = 0
    rejected: int = 0
    pairs: int = 0


class _Search:
    """Iterates ``M_K^{t+1} = M_K^t · M_F`` on arrays, capping every column.

    Convolution pairs (course, transition function) are made in blocks of about ``chunk``
    in the convolution's order; with "first N" a block skips the functions whose target
    column is already full, since later courses of a full column are cut anyway.
    """

    def __init__(
        self,
        functions: Sequence[TransitionFunction],
        n_states: int,
        n_obj: int,
        *,
        n: int | None,
        best: bool,
        sync: Sync,
        max_time: int | None,
        goals: set[int],
        chunk: int = 1 << 16,
        max_rows: int = 20_000_000,
        max_steps: int = 64,
    ) -> None:
        self.fs = list(functions)
        self.n_states, self.n_obj = n_states, n_obj
        self.n, self.best, self.sync, self.max_time = n, best, sync, max_time
        self.chunk, self.max_rows = chunk, max_rows
        t = len(self.fs)
        # transitions in convolution order: by source state, then by TTS order
        self.order = np.array(sorted(range(t), key=lambda k: (self.fs[k].src, k)), dtype=np.int64)
        self.src = np.array([f.src for f in self.fs], dtype=np.int64)
        self.dst = np.array([f.dst for f in self.fs], dtype=np.int32)
        max_dur = max((f.duration for f in self.fs), default=0)
        self.tdtype = np.int16 if max_dur * max_steps < np.iinfo(np.int16).max else np.int32
        self.dur = np.array([f.duration for f in self.fs], dtype=self.tdtype)
        # perm[j, k]: source position of destination position j under transition k
        self.perm = np.array([f.perm for f in self.fs], dtype=np.intp).reshape(t, n_obj).T.copy()
        mask = np.zeros((n_obj, t), dtype=bool)
        amask = np.zeros((n_obj, t), dtype=bool)
        for k, f in enumerate(self.fs):
            mask[list(f.involved), k] = True
            amask[list(f.agents or ()), k] = True
        self.mask, self.amask = mask, amask
        self.goal = np.zeros(n_states, dtype=bool)
        self.goal[list(goals)] = True
        self.layers: list[_Layer] = [
            _Layer(np.zeros(1, np.int32), np.zeros((n_obj, 1), self.tdtype),
                   np.full(1, -1, np.int32), np.full(1, -1, np.int32))
        ]  # fmt: skip
        self.stats = SearchStats(courses=[1])

    def _empty(self) -> _Layer:
        return _Layer(np.zeros(0, np.int32), np.zeros((self.n_obj, 0), self.tdtype),
                      np.zeros(0, np.int32), np.zeros(0, np.int32))  # fmt: skip

    def expand(self) -> _Layer:
        """One multiplication; returns the goal rows (removed from the new layer)."""
        cur = self.layers[-1]
        counts = np.bincount(cur.state, minlength=self.n_states).astype(np.int64)
        starts = np.r_[0, np.cumsum(counts)[:-1]]
        order = self.order[counts[self.src[self.order]] > 0]
        first_n = self.n is not None and not self.best
        filled = np.zeros(self.n_states, dtype=np.int64)
        parts: list[_Layer] = []
        pending = 0
        acc: _Layer | None = None
        k = 0
        while k < len(order):
            if first_n:
                order = np.concatenate([order[:k], order[k:][filled[self.dst[order[k:]]] < self.n]])
                if k >= len(order):
                    break
            per_t = counts[self.src[order[k:]]]
            csum = np.cumsum(per_t)
            stop = k + max(1, int(np.searchsorted(csum, self.chunk, side="right")))
            block, cnt = order[k:stop], per_t[: stop - k]
            k = stop
            total = int(cnt.sum())
            pt = np.repeat(block, cnt)
            within = np.arange(total) - np.repeat(np.cumsum(cnt) - cnt, cnt)
            rows = starts[self.src[pt]] + within
            self.stats.pairs += total
            new = self._apply(cur, rows, pt)
            if len(new) == 0:
                continue
            if self.n is not None:
                new = _truncate(new, self.n, self.best)  # cut within the block first
            parts.append(new)
            pending += len(new)
            if first_n:
                filled += np.bincount(new.state, minlength=self.n_states)
            if pending > 4 * self.chunk:
                acc = self._merge(acc, parts)
                parts, pending = [], 0
        layer = self._merge(acc, parts) if (parts or acc is not None) else self._empty()
        at_goal = self.goal[layer.state]
        goal_rows = layer.take(np.flatnonzero(at_goal))
        cur.retire()
        self.layers.append(layer.take(np.flatnonzero(~at_goal)))
        self.stats.steps += 1
        self.stats.courses.append(len(layer))
        return goal_rows

    def _merge(self, acc: _Layer | None, parts: list[_Layer]) -> _Layer:
        layer = _Layer.concat(([acc] if acc is not None else []) + parts)
        if self.n is not None:
            return _truncate(layer, self.n, self.best)
        if len(layer) > self.max_rows:
            raise PlanningError(
                f"more than {self.max_rows} mission courses after {len(self.layers)} steps;"
                " use a capped strategy (first-n, best-n, ...)"
            )
        return _truncate(layer, None, False)

    def _apply(self, cur: _Layer, rows: np.ndarray, pt: np.ndarray) -> _Layer:
        """``f(c, t)`` for every pair (course ``rows[i]``, function ``pt[i]``), row-wise."""
        n_pairs = len(rows)
        times = cur.times[:, rows]  # (n_o, P)
        keep = np.ones(n_pairs, dtype=bool)
        if self.n_obj:
            mask = self.mask[:, pt]
            # the participants that must be at the start time
            must = mask if self.sync == "equal" else self.amask[:, pt]
            big = np.iinfo(self.tdtype).max
            tmax = np.full(n_pairs, -1, dtype=self.tdtype)
            tmin = np.full(n_pairs, big, dtype=self.tdtype)
            for j in range(self.n_obj):
                col = times[j]
                np.maximum(tmax, np.where(mask[j], col, -1), out=tmax)
                np.minimum(tmin, np.where(must[j], col, big), out=tmin)
            if self.sync != "wait":
                keep = (tmin == tmax) | (tmin == big)  # Table 4's f3: 0 unless one time z
            end = (np.maximum(tmax, 0) + self.dur[pt]).astype(self.tdtype)
            new = np.where(mask, end[None, :], times)
            out = np.empty_like(new)
            cols = np.arange(n_pairs)
            for j in range(self.n_obj):
                out[j] = new[self.perm[j, pt], cols]
            times = out
            if self.max_time is not None:
                tm = times[0].copy()
                for row in times[1:]:
                    np.maximum(tm, row, out=tm)
                keep &= tm <= self.max_time
        idx = np.flatnonzero(keep)
        return _Layer(self.dst[pt[idx]], times[:, idx], rows[idx].astype(np.int32),
                      pt[idx].astype(np.int32))  # fmt: skip

    def prune(self) -> None:
        """Drop rows of earlier layers that no kept course descends from."""
        for k in range(len(self.layers) - 1, 0, -1):
            child, par = self.layers[k], self.layers[k - 1]
            live = np.zeros(len(par), dtype=bool)
            live[child.parent] = True
            if live.all():
                break
            idx = np.flatnonzero(live)
            remap = np.full(len(par), -1, dtype=np.int32)
            remap[idx] = np.arange(len(idx), dtype=np.int32)
            child.parent = remap[child.parent]
            self.layers[k - 1] = par.take(idx)

    def walks(self, goal_rows: _Layer) -> list[Walk]:
        """Rebuild the walks ending in ``goal_rows`` (courses of the step just made)."""
        if len(goal_rows) == 0:
            return []
        length = len(self.layers) - 1
        tf = np.empty((len(goal_rows), length), dtype=np.int64)
        tf[:, -1] = goal_rows.tf
        idx = goal_rows.parent.astype(np.int64)
        for k in range(length - 1, 0, -1):
            lay = self.layers[k]
            tf[:, k - 1] = lay.tf[idx]
            idx = lay.parent[idx].astype(np.int64)
        return [walk_from_functions([self.fs[j] for j in row], self.n_obj, self.sync)
                for row in tf.tolist()]  # fmt: skip

    def layer_bytes(self) -> int:
        return sum(lay.nbytes() for lay in self.layers)


def find_walks(
    tts: TTS,
    goal: Any,
    strategy: str | Strategy = Strategy.FIRST,
    *,
    n: int = 500,
    l: int = 50,
    max_time: int | None = None,
    forbidden: Sequence[Callable[[Any], bool]] = (),
    sync: Sync = "agents",
    brs: Any = None,
    stats: SearchStats | None = None,
    max_rows: int = 20_000_000,
) -> list[Walk]:
    """Walks from state 0 to a goal state with one of Table 22's strategies.

    Args:
        tts: the tracking transition system.
        goal: goal states (set of ids), a predicate or pattern (see :func:`goal_states`).
        strategy: a :class:`Strategy` or its CLI string.
        n: ``N``, the most mission courses kept per state after every multiplication
            (capped strategies; the most walks returned per length).
        l: ``L``, the most steps searched (the maximum walk length).
        max_time: ``T``, the longest admissible mission time (non-functional requirement,
            Sec. 3.3.1); ``None`` for no limit.
        forbidden: predicates on scenario states; a walk whose scenario contains a state at
            some time ``d`` satisfying one is rejected (Sec. 3.3.2). Needs the verification
            phases, so the rules: ``brs`` or ``tts.brs``.
        sync: ``"agents"`` (cooperating agents at one time, passive objects wait),
            ``"equal"`` (every participant at one time) or ``"wait"`` (start at the latest
            participant's time); see the module docstring.
        brs: the reactive system, for ``forbidden``.
        stats: filled with what the search did, if given.
        max_rows: safety limit on the courses of one step for unlimited strategies.

    Returns:
        The walks, by length, in column order (by ``E`` for best strategies). "First"
        strategies return those of the shortest admissible length only.

    Raises:
        InputError: bad ``n``, ``l``, ``max_time`` or goal.
        PlanningError: an unlimited strategy exceeds ``max_rows`` courses.
    """
    strat = parse_strategy(strategy)
    if n < 1:
        raise InputError(f"n must be at least 1, got {n}")
    if l < 0:
        raise InputError(f"l must be at least 0, got {l}")
    if max_time is not None and max_time < 0:
        raise InputError(f"max time must be at least 0, got {max_time}")
    goals = goal_states(tts, goal, brs)
    fs = transition_functions(tts)
    n_obj = n_objects(tts)
    accept = _acceptor(tts, forbidden, brs)
    st = stats if stats is not None else SearchStats()
    found: list[Walk] = []
    if 0 in goals:
        w = walk_from_functions([], n_obj, sync)
        if accept(w):
            found.append(w)
            if not strat.up_to_length:
                return found
    if not goals:
        return found
    search = _Search(fs, len(tts.states), n_obj, n=n if strat.capped else None,
                     best=strat.best, sync=sync, max_time=max_time, goals=goals,
                     max_rows=max_rows, max_steps=l)  # fmt: skip
    for _ in range(l):
        goal_rows = search.expand()
        if len(goal_rows):
            if strat.capped and len(goal_rows) > n:
                goal_rows = goal_rows.take(_best_rows(goal_rows, n, strat.best))
            walks = search.walks(goal_rows)
            ok = [w for w in walks if accept(w)]
            st.harvested += len(walks)
            st.rejected += len(walks) - len(ok)
            found.extend(ok)
            if ok and not strat.up_to_length:
                break
        if len(search.layers[-1]) == 0:
            break
        search.prune()
        st.layer_bytes = max(st.layer_bytes, search.layer_bytes())
    st.steps, st.courses = search.stats.steps, search.stats.courses
    st.pairs = search.stats.pairs
    log.debug("find_walks %s: %d steps, %d walks", strat, st.steps, len(found))
    return found


def _best_rows(rows: _Layer, n: int, best: bool) -> np.ndarray:
    """The ``n`` rows kept when several goal states together have more than ``n`` courses."""
    if best:
        return np.lexsort((np.arange(len(rows)), -_scores(rows.times)))[:n]
    return np.arange(n)


def _acceptor(tts: TTS, forbidden: Sequence[Callable[[Any], bool]], brs: Any) -> Callable:
    if not forbidden:
        return lambda w: True
    model = brs if brs is not None else getattr(tts, "brs", None)
    if model is None:
        raise ValueError("forbidden patterns need the reactive system (brs=...)")

    def accept(w: Walk) -> bool:
        v = verify_walk(model, tts, w, forbidden=forbidden, stop_at_violation=True)
        failure = v.error
        if failure is not None:
            raise failure  # the model is incorrect (Sec. 3.1): not a matter of this walk
        return v.ok

    return accept

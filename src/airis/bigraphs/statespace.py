"""The state space of a tracking transition system (Cybulski & Zieliński, paper 13, Sec. 2.3)
and the matrix algebra of its walk generation (Sec. 2.4).

The state space ``SS = (S, E, L, I, C, T, M_f)`` is held as:

* a **SAT configuration** ``i ∈ I`` is a tuple ``((object id, time), ...)``. Position ``k`` of
  the tuple is the ``k``-th mission object of the state (its vertex order), so a transition
  permutes the tuple the way its residue function permutes the object vertices, exactly as
  Table 4's ``f1(⟨(a, x), (b, y)⟩) = ⟨(b, y), (a, x + 2)⟩`` does. :func:`sat_by_id` gives the
  id-ordered view that Sec. 2.5 (Tables 16, 18) prints;
* a **mission course** ``c ∈ C = (I × 2^H) ∪ {0}`` is a :class:`Course`; the course ``0`` is
  ``None`` and a series ``K_s^t = c_1 + ... + c_m`` is a list (``0`` is the empty list);
* a **transition (mission progress) function** ``f ∈ T`` (Table 4) is a
  :class:`TransitionFunction`: ``f(c, t)`` permutes the SAT configuration and adds ``ΔT`` to
  the times of the objects taking part. Following Table 4's ``f3`` and assumption 5 of
  Sec. 2.3 ("all participants start cooperation at the same moment"), a function whose
  agents are at different times returns ``0``. ``sync`` says how passive objects join:
  ``"agents"`` (default) -- an action starts at the time of its agents, which must all be at
  that time, and a passive object that is earlier waits for them (it is not controlled and
  does nothing meanwhile; an agent can only wait through a rule such as ``stay``);
  ``"equal"`` -- every participant, passive ones too, must be at the same time (trs-ssp's
  literal rule; the shipped warehouse has no walk under it, since its objects sit in the
  warehouse at time 0 until a robot arrives); ``"wait"`` -- the action starts at the latest
  participant's time, agents included. The three agree on the paper's examples (Table 4 has
  agents only; Example 1's fix still needs its wait rule). ``f_null`` is an empty cell of
  ``M_F``;
* ``M_F^t`` (:func:`transition_matrix`), ``M_K^0`` (:func:`initial_matrix`), the convolution
  ``K_s^t ∘ F_{i,j}`` and the multiplication ``M_K^{t+1} = M_K^t · M_F^t`` (:func:`step`) of
  Sec. 2.4, symbolically, for small systems and the paper's worked example (the search of
  :mod:`airis.bigraphs.search` does the same on arrays);
* the evaluation function ``E(i) = Σ_{(o, t) ∈ i} t / t_max`` of Sec. 3.4 (Table 21),
  :func:`evaluate`.

ERRATA 13 choices: course histories ``H`` name transition functions (``f1_1``), not rules
(:meth:`Course.history` and :meth:`Course.rule_history` give both); ``E(i) = 0`` when
``t_max = 0`` (no object engaged yet, so no engagement to reward).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

if TYPE_CHECKING:
    from airis.bigraphs.tts import TTS

SAT = tuple[tuple[int, int], ...]
Sync = Literal["agents", "equal", "wait"]
SYNC_MODES: tuple[str, ...] = ("agents", "equal", "wait")

# ----------------------------------------------------------------------------------------
# SAT configurations, mission courses, transition functions (Sec. 2.3, Table 4)


def initial_sat(n_objects: int) -> SAT:
    """``((1, 0), ..., (n_o, 0))``: every object starts the mission at time 0 (Sec. 2.4)."""
    return tuple((k + 1, 0) for k in range(n_objects))


def sat_by_id(sat: SAT) -> SAT:
    """The SAT configuration ordered by object id (the form Tables 16 and 18 print)."""
    return tuple(sorted(sat))


def sat_time(sat: SAT) -> int:
    """Mission time of a SAT configuration: the latest object time (0 for no objects)."""
    return max((t for _, t in sat), default=0)


def evaluate(item: Any) -> float:
    """The evaluation function of Sec. 3.4: ``E(i) = Σ_{(o_id, t) ∈ i} t / t_max``.

    ``t_max`` is the largest engagement of any object. ERRATA 13: ``E`` is undefined for
    ``t_max = 0``; we return 0 (nothing engaged). ``item`` is a SAT configuration, a
    :class:`Course` or a :class:`~airis.bigraphs.walks.Walk` (scored by its final SAT
    configuration).

    Example (Table 21):
        >>> evaluate(((1, 2), (2, 4), (3, 0)))
        1.5
    """
    if isinstance(item, Course):
        sat = item.sat
    elif isinstance(item, tuple):
        sat = item
    else:  # a Walk: its final SAT configuration
        sat = item.sat[-1]
    t_max = sat_time(sat)
    if t_max <= 0:
        return 0.0
    return float(sum(t for _, t in sat)) / float(t_max)


@dataclass(frozen=True)
class TransitionFunction:
    """A mission progress function ``f_i`` of Table 4, one per TTS transition.

    Args:
        index: the transition's index in ``TTS.transitions``.
        label: the function's name (``f1``, ``f2``, ...).
        rule: the reaction rule of the transition.
        src: source state (row of ``M_F``).
        dst: destination state (column of ``M_F``).
        perm: ``perm[j]`` is the SAT position of the source state whose object sits at
            position ``j`` of the destination state (the residue function on objects).
        involved: SAT positions (0-based, in the source state) of the objects taking part.
        duration: ``ΔT`` of the action, in time units.
        agents: the positions in ``involved`` that are agents (``None``: all of them).
    """

    index: int
    label: str
    rule: str
    src: int
    dst: int
    perm: tuple[int, ...]
    involved: tuple[int, ...]
    duration: int
    agents: tuple[int, ...] | None = None

    def __post_init__(self) -> None:
        if self.agents is None:
            object.__setattr__(self, "agents", tuple(self.involved))
        if not set(self.agents) <= set(self.involved):
            raise ValueError(f"{self.label}: agents {self.agents} not among {self.involved}")
        if sorted(self.perm) != list(range(len(self.perm))):
            raise ValueError(f"{self.label}: perm {self.perm} is not a permutation")
        if any(not 0 <= k < len(self.perm) for k in self.involved):
            raise ValueError(f"{self.label}: involved {self.involved} out of range")
        if self.duration < 0:
            raise ValueError(f"{self.label}: negative duration {self.duration}")

    def apply_sat(self, sat: SAT, sync: Sync = "agents") -> SAT | None:
        """The SAT part of ``f(c, t)``; ``None`` is the course 0 (participants not in sync)."""
        if len(sat) != len(self.perm):
            raise ValueError(f"{self.label}: SAT of {len(sat)} objects, expected {len(self.perm)}")
        times = [t for _, t in sat]
        start = 0
        if self.involved:
            ts = [times[k] for k in self.involved]
            start = max(ts)
            if sync == "equal" and min(ts) != start:
                return None  # Table 4, f3: 0 unless all participants are at the same time z
            if sync == "agents" and any(times[k] != start for k in self.agents):
                return None  # the agents must be at the start; passive objects may wait
        new = list(sat)
        for k in self.involved:
            new[k] = (sat[k][0], start + self.duration)
        return tuple(new[p] for p in self.perm)

    def __call__(self, c: Course | None, t: int, sync: Sync = "agents") -> Course | None:
        """``f(c, t)``: the course after this function as the ``t + 1``-th action (Table 4)."""
        if c is None:
            return None
        sat = self.apply_sat(c.sat, sync)
        if sat is None:
            return None
        return Course(sat, (*c.steps, (self, t + 1)))

    def objects(self, sat: SAT) -> tuple[int, ...]:
        """Ids of the objects taking part when applied to ``sat`` (sorted)."""
        return tuple(sorted(sat[k][0] for k in self.involved))


@dataclass(frozen=True)
class Course:
    """A mission course ``[i, H] ∈ C`` (Sec. 2.3): a SAT configuration and its history.

    ``steps`` holds ``(transition function, t)`` pairs; ``H = {l_t}`` is :meth:`history`.
    """

    sat: SAT
    steps: tuple[tuple[TransitionFunction, int], ...] = ()

    def history(self) -> frozenset[str]:
        """``H`` with transition-function labels (ERRATA 13), e.g. ``{'f1_1', 'f4_2'}``."""
        return frozenset(f"{f.label}_{t}" for f, t in self.steps)

    def rule_history(self) -> frozenset[str]:
        """``H`` with rule names, as Sec. 2.4 prints it, e.g. ``{'r1_1', 'r1_2'}``."""
        return frozenset(f"{f.rule}_{t}" for f, t in self.steps)

    def __str__(self) -> str:
        sat = ", ".join(f"({o},{t})" for o, t in self.sat)
        hist = ", ".join(sorted(self.history(), key=lambda s: (int(s.rsplit("_", 1)[1]), s)))
        return f"[⟨{sat}⟩, {{{hist}}}]"


@dataclass(frozen=True)
class TransitionMatrix:
    """``M_F^t`` of Sec. 2.4: cell ``(i, j)`` is ``F_{i,j} = Σ_{k ∈ T_{i,j}} f_k``.

    An empty cell is ``f_null``. The matrix does not depend on ``t`` (the functions take
    ``t`` as an argument), as in the paper's example.
    """

    n_states: int
    functions: tuple[TransitionFunction, ...]
    cells: dict[tuple[int, int], tuple[TransitionFunction, ...]] = field(repr=False)

    def __getitem__(self, ij: tuple[int, int]) -> tuple[TransitionFunction, ...]:
        return self.cells.get(ij, ())

    def symbolic(self) -> list[list[str]]:
        """The matrix as the paper prints it: ``'f1 + f2'``, ``'f_null'``."""
        return [
            [" + ".join(f.label for f in self[i, j]) or "f_null" for j in range(self.n_states)]
            for i in range(self.n_states)
        ]


def make_matrix(n_states: int, functions: Iterable[TransitionFunction]) -> TransitionMatrix:
    """``M_F`` from a list of transition functions (in the TTS's order)."""
    fs = tuple(functions)
    cells: dict[tuple[int, int], list[TransitionFunction]] = {}
    for f in fs:
        if not (0 <= f.src < n_states and 0 <= f.dst < n_states):
            raise ValueError(f"{f.label}: states {f.src}->{f.dst} outside 0..{n_states - 1}")
        cells.setdefault((f.src, f.dst), []).append(f)
    return TransitionMatrix(n_states, fs, {k: tuple(v) for k, v in cells.items()})


# ----------------------------------------------------------------------------------------
# From the engine's tracking transition system


def n_objects(tts: TTS) -> int:
    """Number of mission objects ``n_o`` (agents and passive objects)."""
    return len(tts.objects)


def transition_functions(tts: TTS) -> list[TransitionFunction]:
    """One :class:`TransitionFunction` per TTS transition, in the TTS's order.

    The permutation comes from each transition's residue restricted to mission objects; the
    participants are the transition's ``objects``; ``ΔT`` is its ``duration``.
    """
    cached = getattr(tts, "_airis_transition_functions", None)
    if cached is not None:
        return cached
    out = [_function_of(tts, k, tr) for k, tr in enumerate(tts.transitions)]
    try:
        object.__setattr__(tts, "_airis_transition_functions", out)
    except (AttributeError, TypeError):  # pragma: no cover - slotted stand-ins
        pass
    return out


def _function_of(tts: TTS, k: int, tr: Any) -> TransitionFunction:
    perm = getattr(tr, "perm", None)
    if perm is None:
        perm = _object_permutation(tts, tr)
    return TransitionFunction(
        index=k,
        label=str(tr.label),
        rule=str(tr.rule),
        src=int(tr.src),
        dst=int(tr.dst),
        perm=tuple(int(p) for p in perm),
        involved=tuple(sorted(int(o) - 1 for o in tr.objects)),
        duration=int(tr.duration),
        agents=tuple(sorted(int(a) - 1 for a in getattr(tr, "agents", tr.objects))),
    )


def _object_permutation(tts: TTS, tr: Any) -> tuple[int, ...]:
    """``perm[j]``: source SAT position of the object at destination SAT position ``j``.

    From the transition's ``object_map`` (source object id -> destination object id), or
    else from its residue restricted to the mission-object vertices of both states.
    """
    n_o = n_objects(tts)
    omap = getattr(tr, "object_map", None)
    if omap:
        perm = [0] * n_o
        for a, b in omap.items():
            perm[int(b) - 1] = int(a) - 1
        return tuple(perm)
    src_obj = object_vertices(tts, tr.src)
    dst_obj = object_vertices(tts, tr.dst)
    pos = {v: k for k, v in enumerate(src_obj)}
    res = tr.residue
    return tuple(pos[res[v]] for v in dst_obj)


def object_vertices(tts: TTS, state: int) -> list[int]:
    """The vertices of ``state`` that are mission objects, in SAT order (vertex order)."""
    fn = getattr(tts, "mission_nodes", None) or getattr(tts, "object_vertices", None)
    if fn is None:
        raise ValueError("the TTS does not expose its mission-object vertices")
    return list(fn(state))


def transition_matrix(tts: TTS) -> TransitionMatrix:
    """``M_F`` of the TTS (Sec. 2.4)."""
    return make_matrix(len(tts.states), transition_functions(tts))


def initial_matrix(tts_or_states: TTS | int, n_obj: int | None = None) -> list[list[Course]]:
    """``M_K^0 = [[⟨(1,0), ..., (n_o,0)⟩, ∅] 0 ... 0]``: the initial state is state 0."""
    if isinstance(tts_or_states, int):
        n_states = tts_or_states
        if n_obj is None:
            raise ValueError("n_obj is required with a number of states")
    else:
        n_states = len(tts_or_states.states)
        n_obj = n_objects(tts_or_states) if n_obj is None else n_obj
    mk: list[list[Course]] = [[] for _ in range(n_states)]
    mk[0] = [Course(initial_sat(n_obj))]
    return mk


def convolve(
    series: Sequence[Course], fs: Sequence[TransitionFunction], t: int, sync: Sync = "agents"
) -> list[Course]:
    """``K_s^t ∘ F_{i,j}(x, t) = Σ_{k ∈ T_{i,j}} Σ_l f_k(c_l, t)`` (Sec. 2.4); 0s dropped."""
    out = []
    for f in fs:
        for c in series:
            r = f(c, t, sync)
            if r is not None:
                out.append(r)
    return out


def step(
    mk: Sequence[Sequence[Course]], mf: TransitionMatrix, t: int, sync: Sync = "agents"
) -> list[list[Course]]:
    """``M_K^{t+1} = M_K^t · M_F^t``: ``K_s^{t+1} = Σ_k K_k^t ∘ F_{k,s}(x, t)`` (Sec. 2.4)."""
    n = mf.n_states
    if len(mk) != n:
        raise ValueError(f"M_K has {len(mk)} columns, M_F {n}")
    return [
        [c for k in range(n) if mk[k] and mf[k, s] for c in convolve(mk[k], mf[k, s], t, sync)]
        for s in range(n)
    ]


def format_matrix(mk: Sequence[Sequence[Course]]) -> list[str]:
    """Each ``K_s`` as the paper prints it (``0`` for the empty series)."""
    return [" + ".join(str(c) for c in col) if col else "0" for col in mk]

"""CHARMIE's chores as ``transitions`` state machines (paper 03, Ribeiro et al., Sec. 3;
issue 14 item 7), run over randomised episodes.

The chores (CLI names, hyphenated; the speech intents of
:data:`airis.service_robot.speech.CHORES` are the same words with ``_``):

* ``carry-bag`` (Sec. 3.1, :mod:`.carry_bag`), ``find-and-bring`` (Sec. 3.2,
  :mod:`.find_and_bring`), ``check-patients`` (Sec. 3.3, :mod:`.check_patients`, in the
  ``nursing_home`` by default), ``store-groceries`` and ``clean-up`` (Sec. 3.4,
  :mod:`.store_groceries`, :mod:`.clean_up`, sharing :mod:`.tidy`), ``follow-me`` and
  ``lay-table`` (Sec. 3.5, :mod:`.follow_me`, :mod:`.lay_table`).

:func:`run_chore` runs one episode of a frozen :class:`ChoreJob` (chore, world, seed,
perception rates): the episode's randomisation and every perception draw come from
``numpy.random.default_rng(seed)``, so the same job gives the same :class:`Episode`; it is
a top-level function of a small picklable value, for
:func:`airis.core.executor.make_executor`'s ``map``. An episode succeeds when the chore
ends as its ground truth demands (e.g. ``too_heavy`` for a 0.45 kg bag, ``missing`` for
an empty bed: the right call is a success) and no move collided. :func:`summarize` gives
the CLI's per-chore figures, :func:`mermaid` the machine's Mermaid state diagram
(``transitions``' ``mermaid`` graph engine, no graphviz). ERRATA 03: the paper reports no
chore numbers; success, collisions and times are ours (:mod:`.base` lists the durations).

Example:
    >>> ep = run_chore(ChoreJob("check-patients", seed=1))
    >>> ep.success, ep.states[0], ep.states[-1]
    (True, 'listen', 'done')
    >>> "estimate_pose" in mermaid("check-patients")
    True
"""

from __future__ import annotations

import functools
import logging
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

from airis.core.checks import require_choice, require_seed
from airis.errors import InputError
from airis.service_robot.chores.base import Chore, GridMover, Move, Mover
from airis.service_robot.chores.carry_bag import CarryBag
from airis.service_robot.chores.check_patients import CheckPatients
from airis.service_robot.chores.clean_up import CleanUp
from airis.service_robot.chores.find_and_bring import FindAndBring
from airis.service_robot.chores.follow_me import FollowMe
from airis.service_robot.chores.lay_table import LayTable
from airis.service_robot.chores.store_groceries import StoreGroceries
from airis.service_robot.perception import Perception, PerceptionRates
from airis.service_robot.world import World, load_world

logger = logging.getLogger(__name__)

__all__ = [
    "CHORES",
    "MOVERS",
    "ChoreJob",
    "ChoreSummary",
    "Episode",
    "GridMover",
    "Move",
    "Mover",
    "chore_class",
    "mermaid",
    "run_chore",
    "summarize",
]

_CLASSES: tuple[type[Chore], ...] = (CarryBag, FindAndBring, CheckPatients, StoreGroceries,
                                     CleanUp, FollowMe, LayTable)  # fmt: skip
#: the chores' CLI names, in the paper's order
CHORES: tuple[str, ...] = tuple(c.NAME for c in _CLASSES)
#: how a chore's drives are simulated (:class:`ChoreJob`)
MOVERS: tuple[str, ...] = ("grid", "sim")
_BY_NAME = {c.NAME: c for c in _CLASSES}


def chore_class(name: str) -> type[Chore]:
    """The :class:`~.base.Chore` subclass of a chore name (InputError listing them)."""
    return _BY_NAME[require_choice("chore", name, CHORES)]


@dataclass(frozen=True)
class ChoreJob:
    """One episode to run.

    Attributes:
        chore: one of :data:`CHORES`.
        world: a shipped world's name or a world YAML's path; ``""`` the chore's default
            (``nursing_home`` for ``check-patients``, else ``apartment``).
        seed: the episode's seed (>= 0).
        rates: the perception rates.
        mover: ``grid`` (:class:`~.base.GridMover`: A* routes driven at cruise speed,
            collision-free by construction) or ``sim`` (:class:`~.sim_mover.SimMover`:
            every drive a closed-loop DS navigation trial with walking people).
        people: walking people in each drive of the ``sim`` mover.
    """

    chore: str
    world: str = ""
    seed: int = 0
    rates: PerceptionRates = field(default_factory=PerceptionRates)
    mover: str = "grid"
    people: int = 2

    def __post_init__(self) -> None:
        require_choice("chore", self.chore, CHORES)
        require_choice("mover", self.mover, MOVERS)
        object.__setattr__(self, "seed", require_seed(self.seed))
        if not isinstance(self.world, str | Path):
            raise InputError(f"must be a world name or path, got {self.world!r}", param="world")
        if not isinstance(self.rates, PerceptionRates):
            raise ValueError("rates must be a PerceptionRates")


class Episode(NamedTuple):
    """One episode's result (JSON-ready: str, bool, float, lists of str).

    Attributes:
        chore: the chore's name.
        world: the world's name.
        seed: the seed.
        success: ended as the ground truth demands, without a collision.
        collided: a move collided.
        time_s: simulated time, driving and actions [s].
        path_length_m: distance driven [m].
        outcome: the chore's outcome (e.g. ``handed_over``; check-patients: per-room calls
            joined by ``,``); ``failed`` after an abort.
        expected: the outcome the ground truth demands.
        states: every state entered, in order (the initial one first).
        branches: branch outcomes, in order (e.g. ``emergency``, ``replan``).
        reason: why it failed (``""`` otherwise).
    """

    chore: str
    world: str
    seed: int
    success: bool
    collided: bool
    time_s: float
    path_length_m: float
    outcome: str
    expected: str
    states: list[str]
    branches: list[str]
    reason: str


class ChoreSummary(NamedTuple):
    """Figures over a chore's episodes (the CLI's ``task`` output).

    Attributes:
        chore: the chore's name.
        episodes: how many.
        success_rate: fraction that succeeded.
        collisions: episodes with a collision.
        mean_time_s: mean simulated time [s].
        states: how many episodes entered each state (every state of the machine listed).
        branches: how many times each branch outcome happened.
    """

    chore: str
    episodes: int
    success_rate: float
    collisions: int
    mean_time_s: float
    states: dict[str, int]
    branches: dict[str, int]


@functools.lru_cache(maxsize=8)
def _world(name: str) -> World:
    return load_world(name)


@functools.lru_cache(maxsize=8)
def _default_mover(world: World, kind: str = "grid", people: int = 2) -> Mover:
    if kind == "sim":
        from airis.service_robot.chores.sim_mover import SimMover

        return SimMover(world, people=people)
    return GridMover(world)


def run_chore(job: ChoreJob, mover: Mover | None = None) -> Episode:
    """Run one episode of ``job.chore``.

    Args:
        job: the :class:`ChoreJob`.
        mover: drives the robot (default: :class:`~.base.GridMover` on the job's world).

    Returns:
        The :class:`Episode`.

    Raises:
        InputError: an unknown chore or world, or a world lacking what the chore needs.
    """
    cls = chore_class(job.chore)
    world = _world(str(job.world or cls.DEFAULT_WORLD))
    rng = np.random.default_rng(job.seed)
    chore = cls(
        world,
        rng,
        Perception(job.rates, rng),
        mover or _default_mover(world, job.mover, job.people),
    )
    states = chore.run()
    success = chore.state == "done" and chore.succeeded() and not chore.collided
    logger.debug("%s seed %d: %s (%s)", job.chore, job.seed, chore.outcome, chore.reason)
    return Episode(job.chore, world.name, job.seed, bool(success), bool(chore.collided),
                   float(chore.time_s), float(chore.path_length_m),
                   chore.outcome or chore.state, chore.expected, states, list(chore.branches),
                   chore.reason)  # fmt: skip


def summarize(episodes: Sequence[Episode]) -> ChoreSummary:
    """The figures of one chore's episodes.

    Raises:
        InputError: no episodes, or episodes of different chores.
    """
    if not episodes:
        raise InputError("no episodes to summarize", param="episodes")
    names = {e.chore for e in episodes}
    if len(names) != 1:
        raise InputError(f"episodes of several chores: {', '.join(sorted(names))}",
                         param="episodes")  # fmt: skip
    name = names.pop()
    counts = dict.fromkeys(chore_class(name).STATES, 0)
    for e in episodes:
        for s in set(e.states):
            counts[s] += 1
    branches = Counter(b for e in episodes for b in e.branches)
    return ChoreSummary(name, len(episodes), float(np.mean([e.success for e in episodes])),
                        int(sum(e.collided for e in episodes)),
                        float(np.mean([e.time_s for e in episodes])), counts,
                        dict(sorted(branches.items())))  # fmt: skip


def mermaid(name: str) -> str:
    """The chore's state machine as a Mermaid ``stateDiagram-v2`` (text)."""
    from transitions.extensions import GraphMachine

    cls = chore_class(name)
    states, trans = cls.machine_spec()

    class _Model:
        pass

    model = _Model()
    GraphMachine(model=model, states=states, transitions=trans, initial=cls.INITIAL,
                 auto_transitions=False, graph_engine="mermaid", title=name)  # fmt: skip
    return model.get_graph().draw(None)

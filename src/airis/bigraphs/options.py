"""The parameters of one bigraph run (paper 13): which model, which command (explore the
tracking transition system, plan walks to a goal, verify a walk) and that command's
parameters, validated before any work starts.

Example:
    >>> Options(command="plan").goal  # intro's default goal: the state of two agents in B
    's2'
    >>> Options(max_states=0)
    Traceback (most recent call last):
    ...
    airis.errors.InputError: max_states: must be >= 1, got 0
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from airis.bigraphs.search import Strategy
from airis.bigraphs.statespace import SYNC_MODES, Sync
from airis.core.checks import require_choice, require_int
from airis.errors import InputError

Command = Literal["explore", "plan", "verify"]
COMMANDS: tuple[str, ...] = ("explore", "plan", "verify")

#: the most states an exploration may build (warehouse3 has 5765; each state is a bigraph)
MAX_STATES = 10_000_000
#: the longest walk searched (``L``) and the most courses kept per state (``N``)
MAX_LENGTH = 10_000
MAX_N = 10_000_000

#: intro's defaults (the paper's worked example): the goal s2 and the walk f1, f4 (Table 4)
INTRO_GOAL = "s2"
INTRO_WALK = "f1,f4"


@dataclass(frozen=True)
class Options:
    """One run of ``airis bigraph explore|plan|verify``.

    Attributes:
        model: a shipped model name (``intro``, ``warehouse``, ...) or a ``.big`` file.
        command: ``explore`` (build the TTS, Sec. 2.2), ``plan`` (walks to ``goal`` with a
            strategy of Table 22) or ``verify`` (the four phases of Sec. 2.5 on ``walk``).
        max_states: stop exploring beyond this many states (the TTS is then truncated).
        goal: plan: a bigraph name of the model, an expression, or ``s<id>`` (intro: s2).
        strategy: plan: one of Table 22's strategies (``first``, ``first-n``, ``best-n``,
            ``up-to-l``, ``first-n-up-to-l``, ``best-n-up-to-l``).
        n: plan: ``N``, the courses kept per state and step (capped strategies).
        l: plan: ``L``, the longest walk searched.
        max_time: plan, verify: ``T``, the longest admissible mission time (Sec. 3.3.1).
        forbid: plan, verify: forbidden patterns (bigraph names or expressions, Sec. 3.3.2).
        sync: how the participants of an action meet in time: ``agents`` (cooperating
            agents at one time, passive objects wait), ``equal`` (every participant at one
            time, Table 4's f3) or ``wait`` (start at the latest participant's time).
        walk: verify: comma-separated transition functions or rule names (intro: f1,f4).
        show: plan: walks listed in the table.
        memory: explore, plan: also measure the peak memory (tracemalloc) in a second,
            traced run; the reported run times always come from the untraced run.
        gantt: plan, verify: write the Gantt chart PNG of the (first) walk here.
        states_png: verify: write the states at each time ``d`` here (PNG).
    """

    model: str = "intro"
    command: Command = "explore"
    max_states: int = 100_000
    goal: str | None = None
    strategy: str = "first"
    n: int = 500
    l: int = 50
    max_time: int | None = None
    forbid: tuple[str, ...] = ()
    sync: Sync = "agents"
    walk: str | None = None
    show: int = 10
    memory: bool = False
    gantt: Path | None = None
    states_png: Path | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        require_choice("command", self.command, COMMANDS)
        if not str(self.model).strip():
            raise InputError("no model given", param="model")
        require_int("max_states", self.max_states, lo=1, hi=MAX_STATES)
        require_choice("strategy", str(self.strategy), [s.value for s in Strategy])
        require_int("n", self.n, lo=1, hi=MAX_N)
        require_int("l", self.l, lo=0, hi=MAX_LENGTH)
        if self.max_time is not None:
            require_int("max_time", self.max_time, lo=0, hi=2**31 - 1)
        require_choice("sync", self.sync, SYNC_MODES)
        require_int("show", self.show, lo=0)
        set_(self, "forbid", tuple(self.forbid))
        for k, f in enumerate(self.forbid):
            if not str(f).strip():
                raise InputError(f"pattern {k + 1} is empty", param="forbid")
        intro = str(self.model) == "intro"
        if self.command == "plan":
            if self.goal is None:
                if not intro:
                    raise InputError("--goal is required: a bigraph name of the model, an "
                                     "expression, or s<id>")  # fmt: skip
                set_(self, "goal", INTRO_GOAL)
            elif not self.goal.strip():
                raise InputError("is empty: give a bigraph name of the model, an expression, "
                                 "or s<id>", param="goal")  # fmt: skip
        if self.command == "verify":
            if self.walk is None:
                if not intro:
                    raise InputError("--walk is required: transition functions (f1,f4) or "
                                     "rule names")  # fmt: skip
                set_(self, "walk", INTRO_WALK)
            elif not [w for w in self.walk.split(",") if w.strip()]:
                raise InputError("is empty: give transition functions (f1,f4) or rule names",
                                 param="walk")  # fmt: skip
        for name in ("gantt", "states_png"):
            value = getattr(self, name)
            if value is not None:
                set_(self, name, Path(value))

    @property
    def strategy_enum(self) -> Strategy:
        return Strategy(self.strategy)

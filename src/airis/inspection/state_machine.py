"""The task executive of paper 02 (Engemann et al., Sec. 2.4, Fig. 10): a small SMACH-like
nested state machine.

The inspection is a long-running task run by a *main* state machine with two nested ones,
*navigation* (path planning, path execution) and *manipulation* (point-cloud executor,
waypoint generator, manipulation executor), triggered in turn for every navigation goal and
local scan area. The paper uses SMACH (Bohren & Cousins, 2010); this module keeps the SMACH
semantics that Fig. 10 needs, without ROS:

* a :class:`State` has named ``outcomes`` and ``execute(userdata) -> outcome``;
* a :class:`StateMachine` is a state: named states, each with transitions
  ``{outcome: next state | one of the machine's own outcomes}``, an initial state, and the
  machine's outcome is the own outcome a transition reaches (so machines nest);
* userdata is one mutable mapping shared down the nesting; a state may see it through a
  remapping ``{state's key: parent's key}`` (SMACH's ``remapping``, for reads and writes);
* retries: a state that returns its ``retry_outcome`` (default ``"aborted"``) runs again, up
  to ``retries`` more times, before that outcome follows its transition (not in SMACH: the
  paper's long-running task needs re-planning after a failed move);
* a JSON-lines log: one line per state entry and exit, with the state's path
  (``"main/navigation/plan"``), attempt, outcome and times (see :meth:`StateMachine.run`).

A machine is checked when it is built (:class:`~airis.errors.InputError`): the initial state
exists, every outcome of every state has a transition, transitions name only the state's
outcomes and lead to a state or an own outcome, every state and every own outcome is
reachable from the initial state, and names are unique and contain no ``/``.

Example:
    >>> def count(ud):
    ...     ud["n"] += 1
    ...     return "enough" if ud["n"] >= 3 else "again"
    >>> sm = StateMachine(
    ...     outcomes=("done",),
    ...     states={"count": Step(CallbackState(("again", "enough"), count),
    ...                           {"again": "count", "enough": "done"})},
    ... )
    >>> run = sm.run({"n": 0})
    >>> run.outcome, run.userdata["n"], [r["path"] for r in run.records][:2]
    ('done', 3, ['main', 'main/count'])
"""

from __future__ import annotations

import json
import logging
import time
from collections.abc import Callable, Iterator, Mapping, MutableMapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, NamedTuple

from airis.core.results import atomic_write, to_jsonable
from airis.errors import InfeasibleError, InputError

__all__ = [
    "RETRY_OUTCOME",
    "CallbackState",
    "RemappedUserdata",
    "Run",
    "State",
    "StateMachine",
    "Step",
]

logger = logging.getLogger(__name__)

#: the outcome that triggers a retry unless a step names another
RETRY_OUTCOME = "aborted"


class State:
    """One state: named outcomes and an ``execute`` that returns one of them.

    Subclasses set ``outcomes`` (a tuple of names) and override :meth:`execute`. Any object
    with these two members works as a state (duck typing, as in SMACH).
    """

    outcomes: tuple[str, ...]

    def execute(self, userdata: MutableMapping[str, Any]) -> str:
        """Do the state's work on ``userdata``; return one of :attr:`outcomes`."""
        raise NotImplementedError


@dataclass(frozen=True)
class CallbackState(State):
    """A state from a function ``fn(userdata) -> outcome`` (SMACH's ``CBState``).

    Attributes:
        outcomes: the outcomes ``fn`` may return.
        fn: the work.
    """

    outcomes: tuple[str, ...]
    fn: Callable[[MutableMapping[str, Any]], str]

    def __post_init__(self) -> None:
        object.__setattr__(self, "outcomes", _names("outcomes", self.outcomes))

    def execute(self, userdata: MutableMapping[str, Any]) -> str:
        return self.fn(userdata)


@dataclass(frozen=True)
class Step:
    """A state inside a machine, with where each of its outcomes leads.

    Attributes:
        state: the state (a :class:`State`, a :class:`StateMachine` or any object with
            ``outcomes`` and ``execute``).
        transitions: ``{outcome: next state name | the machine's own outcome}``, one entry
            per outcome of ``state``.
        remapping: ``{state's userdata key: parent's key}`` (keys not listed pass through).
        retries: extra attempts when the state returns ``retry_outcome`` (0: none).
        retry_outcome: the outcome that triggers a retry.
    """

    state: Any
    transitions: Mapping[str, str]
    remapping: Mapping[str, str] = field(default_factory=dict)
    retries: int = 0
    retry_outcome: str = RETRY_OUTCOME

    def __post_init__(self) -> None:
        if not hasattr(self.state, "outcomes") or not callable(
            getattr(self.state, "execute", None)
        ):
            raise InputError("state must have outcomes and execute(userdata)", param="state")
        _names("outcomes", self.state.outcomes)
        for k, v in dict(self.transitions).items():
            if not isinstance(k, str) or not isinstance(v, str):
                raise InputError("transitions must map outcome names to names", param="transitions")
        for k, v in dict(self.remapping).items():
            if not isinstance(k, str) or not isinstance(v, str) or not k or not v:
                raise InputError("remapping must map keys to keys (strings)", param="remapping")
        if isinstance(self.retries, bool) or not isinstance(self.retries, int) or self.retries < 0:
            raise InputError(
                f"must be a non-negative integer, got {self.retries!r}", param="retries"
            )
        object.__setattr__(self, "transitions", MappingProxyType(dict(self.transitions)))
        object.__setattr__(self, "remapping", MappingProxyType(dict(self.remapping)))


class Run(NamedTuple):
    """What :meth:`StateMachine.run` returns.

    Attributes:
        outcome: the machine's outcome.
        userdata: the userdata after the run (the mapping that was passed in).
        records: the log records, in order (the JSON lines as dicts).
    """

    outcome: str
    userdata: MutableMapping[str, Any]
    records: list[dict[str, Any]]


class RemappedUserdata(MutableMapping[str, Any]):
    """A view of ``base`` in which key ``k`` reads and writes ``base[remapping.get(k, k)]``."""

    def __init__(self, base: MutableMapping[str, Any], remapping: Mapping[str, str]):
        self._base = base
        self._map = dict(remapping)
        self._inverse = {v: k for k, v in self._map.items()}

    def __getitem__(self, key: str) -> Any:
        return self._base[self._map.get(key, key)]

    def __setitem__(self, key: str, value: Any) -> None:
        self._base[self._map.get(key, key)] = value

    def __delitem__(self, key: str) -> None:
        del self._base[self._map.get(key, key)]

    def __iter__(self) -> Iterator[str]:
        for k in self._base:
            if k in self._inverse:
                yield self._inverse[k]
            elif k not in self._map:  # a remapped key hides the parent's key of that name
                yield k

    def __len__(self) -> int:
        return sum(1 for _ in self)


class _Log:
    """The records of one run: kept, streamed to ``sink``, timed from the run's start."""

    def __init__(self, sink: Callable[[str], None] | None, clock: Callable[[], float]):
        self.sink = sink
        self.clock = clock
        self.t0 = clock()
        self.records: list[dict[str, Any]] = []

    def emit(self, record: dict[str, Any]) -> None:
        self.records.append(record)
        if self.sink is not None:
            self.sink(json.dumps(to_jsonable(record)))


class StateMachine(State):
    """A state made of states (SMACH's ``StateMachine``); see the module text.

    Args:
        outcomes: the machine's own outcomes.
        states: ``{name: Step}`` in order; names must be unique, non-empty, without ``/``
            and differ from the own outcomes.
        initial: the initial state (default: the first of ``states``).
        name: the path name of a machine run on its own (nested ones take their step's name).
        max_transitions: a guard against endless loops: more transitions in one execution
            raise :class:`~airis.errors.InfeasibleError` (None: no guard).

    Raises:
        InputError: an invalid machine (see the module text).
    """

    def __init__(
        self,
        outcomes: Sequence[str],
        states: Mapping[str, Step],
        initial: str | None = None,
        *,
        name: str = "main",
        max_transitions: int | None = 100_000,
    ):
        self.outcomes = _names("outcomes", outcomes)
        self.name = _label(name, "name")
        if not states:
            raise InputError("a state machine needs at least one state", param="states")
        for key, step in states.items():
            _label(key, "states")
            if not isinstance(step, Step):
                raise InputError(f"state {key!r} must be given as a Step", param="states")
            if key in self.outcomes:
                raise InputError(f"state {key!r} has the name of an outcome", param="states")
        self.states: Mapping[str, Step] = MappingProxyType(dict(states))
        self.initial = next(iter(self.states)) if initial is None else initial
        if self.initial not in self.states:
            raise InputError(
                f"initial state {self.initial!r} is not one of {', '.join(self.states)}",
                param="initial",
            )
        if max_transitions is not None and max_transitions < 1:
            raise InputError(f"must be positive, got {max_transitions}", param="max_transitions")
        self.max_transitions = max_transitions
        self._validate()

    def _validate(self) -> None:
        targets = set(self.states) | set(self.outcomes)
        for key, step in self.states.items():
            outs = tuple(step.state.outcomes)
            unknown = sorted(set(step.transitions) - set(outs))
            if unknown:
                raise InputError(
                    f"state {key!r} has no outcome {unknown[0]!r} (outcomes: {', '.join(outs)})",
                    param="transitions",
                )
            missing = [o for o in outs if o not in step.transitions]
            if missing:
                raise InputError(
                    f"state {key!r}: outcome {missing[0]!r} has no transition", param="transitions"
                )
            for o, t in step.transitions.items():
                if t not in targets:
                    raise InputError(
                        f"state {key!r}: outcome {o!r} leads to unknown {t!r} (states and "
                        f"outcomes: {', '.join([*self.states, *self.outcomes])})",
                        param="transitions",
                    )
            if step.retries and step.retry_outcome not in outs:
                raise InputError(
                    f"state {key!r}: retry outcome {step.retry_outcome!r} is not one of its "
                    f"outcomes ({', '.join(outs)})",
                    param="retry_outcome",
                )
        seen, todo = {self.initial}, [self.initial]
        while todo:  # reachability from the initial state
            for t in self.states[todo.pop()].transitions.values():
                if t not in seen:
                    seen.add(t)
                    if t in self.states:
                        todo.append(t)
        for what, names in (("state", self.states), ("outcome", self.outcomes)):
            lost = [k for k in names if k not in seen]
            if lost:
                raise InputError(
                    f"{what} {lost[0]!r} is unreachable from {self.initial!r}", param="transitions"
                )

    def execute(self, userdata: MutableMapping[str, Any]) -> str:
        """Run the machine on ``userdata`` without a log; returns its outcome."""
        return self._step(self, userdata, self.name, 1, _Log(None, time.perf_counter))

    def run(
        self,
        userdata: MutableMapping[str, Any] | None = None,
        *,
        log: Callable[[str], None] | str | Path | None = None,
        clock: Callable[[], float] = time.perf_counter,
    ) -> Run:
        """Run the machine as the top level and keep its log.

        Records (one JSON line each): ``{"event": "enter", "path", "state", "attempt",
        "t_s"}`` on entry and ``{"event": "exit", "path", "state", "attempt", "outcome",
        "t_s", "duration_s"}`` on exit; ``t_s`` [s] counts from the run's start,
        ``duration_s`` [s] is the attempt's wall time. A state that raises gets an exit
        record with ``"outcome": null`` and ``"error"``, so does every machine around it,
        and the exception propagates.

        Args:
            userdata: the shared userdata (changed in place; default: a new dict).
            log: a callable that gets each JSON line as it happens, or a file path: the
                lines are written there atomically after the run (nothing is written when
                the run raises).
            clock: the wall clock [s] (tests pass a fake one).

        Returns:
            :class:`Run`: the outcome, the userdata and the records.
        """
        ud: MutableMapping[str, Any] = {} if userdata is None else userdata
        sink = log if callable(log) else None
        book = _Log(sink, clock)
        outcome = self._step(self, ud, self.name, 1, book)
        if log is not None and not callable(log):
            with atomic_write(Path(log)) as fh:
                for rec in book.records:
                    fh.write(json.dumps(to_jsonable(rec)) + "\n")
        return Run(outcome, ud, book.records)

    def _execute(self, userdata: MutableMapping[str, Any], path: str, log: _Log) -> str:
        """The machine's loop: state after state until an own outcome."""
        current = self.initial
        transitions = 0
        while True:
            step = self.states[current]
            ud = RemappedUserdata(userdata, step.remapping) if step.remapping else userdata
            attempt = 1
            while True:
                outcome = self._step(step.state, ud, f"{path}/{current}", attempt, log)
                if outcome == step.retry_outcome and attempt <= step.retries:
                    logger.info("%s/%s: %s, retry %d", path, current, outcome, attempt)
                    attempt += 1
                    continue
                break
            target = step.transitions[outcome]
            if target in self.outcomes:
                return target
            transitions += 1
            if self.max_transitions is not None and transitions > self.max_transitions:
                raise InfeasibleError(
                    f"state machine {path} made more than {self.max_transitions} transitions",
                    reason="max_transitions",
                )
            current = target

    @staticmethod
    def _step(state: Any, userdata: MutableMapping[str, Any], path: str, attempt: int, log: _Log):
        """One attempt of one state, between its enter and exit records."""
        label = path.rsplit("/", 1)[-1]
        t_in = log.clock()
        log.emit(
            {"event": "enter", "path": path, "state": label, "attempt": attempt,
             "t_s": t_in - log.t0}
        )  # fmt: skip
        exit_rec: dict[str, Any] = {"event": "exit", "path": path, "state": label,
                                    "attempt": attempt}  # fmt: skip
        try:
            if isinstance(state, StateMachine):
                outcome = state._execute(userdata, path, log)
            else:
                outcome = state.execute(userdata)
        except BaseException as exc:
            t_out = log.clock()
            log.emit(
                {**exit_rec, "outcome": None, "t_s": t_out - log.t0, "duration_s": t_out - t_in,
                 "error": f"{type(exc).__name__}: {exc}"}
            )  # fmt: skip
            raise
        t_out = log.clock()
        log.emit(
            {**exit_rec, "outcome": outcome, "t_s": t_out - log.t0, "duration_s": t_out - t_in}
        )
        if outcome not in state.outcomes:
            raise InputError(
                f"state {path} returned {outcome!r}, not one of {', '.join(state.outcomes)}",
                param="outcome",
            )
        return outcome


def _names(what: str, names: Sequence[str]) -> tuple[str, ...]:
    """``names`` as a non-empty tuple of unique non-empty strings."""
    if isinstance(names, str):
        raise InputError(f"must be a list of names, not the string {names!r}", param=what)
    out = tuple(names)
    if not out or not all(isinstance(n, str) and n for n in out):
        raise InputError("must be a non-empty list of non-empty names", param=what)
    if len(set(out)) != len(out):
        raise InputError(f"names must be unique, got {', '.join(out)}", param=what)
    return out


def _label(name: str, what: str) -> str:
    """A state name: a non-empty string without ``/`` (the path separator)."""
    if not isinstance(name, str) or not name or "/" in name:
        raise InputError(f"state names must be non-empty and without '/', got {name!r}", param=what)
    return name

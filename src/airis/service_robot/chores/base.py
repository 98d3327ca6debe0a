"""What every CHARMIE chore shares (paper 03, Ribeiro et al., Sec. 3): the mover, the
episode's bookkeeping, the arm and hand checks, and the state-machine driver.

A chore is a ``transitions`` state machine (issue 14 item 7): its class lists ``STATES``,
``TRANSITIONS`` ``(trigger, source, dest)`` and ``FINAL`` states; each non-final state
``s`` has a handler ``do_s()`` that acts on the episode (moves, looks, grasps, speaks) and
returns the trigger to fire. :meth:`Chore.run` drives the machine from ``INITIAL`` to a
final state, recording every state entered. A ``MachineError`` (a handler firing a trigger
its state lacks) is a programmer error.

Movement goes through a :class:`Mover` (``mover(start_xy, goal_xy, seed, obstacles=()) ->
Move``); :class:`GridMover` is the default: an 8-connected A* route
(:func:`airis.core.grid_search.grid_search`) on the world's inflated free cells
(:meth:`~airis.service_robot.world.World.free_mask`), driven at 0.4 m/s; it never collides
by construction and fails when the goal is unreachable. ``obstacles`` are axis-aligned
rectangles ``(xmin, ymin, xmax, ymax)`` [m] that have appeared in the world (follow-me's
barrier, Sec. 3.5), inflated by the robot's circumradius before the search.

Manipulation (ours; Sec. 2.1.3 gives no grasp planner): the robot stands at a place's
serving pose (0.45 m in front of the furniture, facing it); the grasp point lies
:data:`SURFACE_REACH` ahead of the base centre, in front of the shoulder, :data:`ABOVE`
over the surface. It is reachable when
:meth:`~airis.service_robot.arm.Arm.whole_body_ik` reaches it (the lift adapting to the
height); an object on the floor is approached to :data:`FLOOR_REACH`. The hand closes with
:func:`~airis.service_robot.hand.grasp` around the object's cylindrical grip
(:data:`GRIP_RADIUS`), which raises for a payload over 0.4 kg. Action durations
(:data:`DURATIONS`) are ours: the paper times no chore.
"""

from __future__ import annotations

import functools
import logging
import math
from collections.abc import Callable, Sequence
from typing import ClassVar, NamedTuple, Protocol

import numpy as np
from scipy import ndimage
from transitions import Machine

from airis.core.checks import require_finite
from airis.core.grid_search import grid_search
from airis.errors import InfeasibleError
from airis.service_robot import hand
from airis.service_robot.arm import DEFAULT_MOUNT_XY, Arm
from airis.service_robot.perception import Perception, vote
from airis.service_robot.speech import Vocabulary, confirm_reply, parse
from airis.service_robot.world import ROBOT_RADIUS, World

logger = logging.getLogger(__name__)

__all__ = [
    "ABOVE",
    "DURATIONS",
    "FLOOR_REACH",
    "GRIP_RADIUS",
    "SPEED",
    "SURFACE_REACH",
    "Chore",
    "GridMover",
    "Move",
    "Mover",
    "Rect",
]

#: the default mover's cruise speed [m/s] (ours)
SPEED: float = 0.4
#: grasp point ahead of the base centre at a serving pose (0.45 m stand-off + 0.10 m) [m]
SURFACE_REACH: float = 0.55
#: grasp point ahead of the base centre for an object on the floor [m]
FLOOR_REACH: float = 0.40
#: grasp point above the surface [m]
ABOVE: float = 0.05
#: the cylindrical grip the hand closes on, per object category [m] (ours; the hand's can
#: model closes on radii about 0.033-0.05 m)
GRIP_RADIUS: dict[str, float] = {"drink": 0.033, "bag": 0.035, "tableware": 0.04}
_DEFAULT_GRIP = 0.04
#: how long each action takes [s] (ours)
DURATIONS: dict[str, float] = {
    "look": 0.5,
    "grasp": 8.0,
    "place": 6.0,
    "speak": 3.0,
    "hand_over": 5.0,
    "wait": 20.0,
}

Rect = tuple[float, float, float, float]


class Move(NamedTuple):
    """One drive from a start to a goal.

    Attributes:
        success: the goal was reached.
        collided: the robot touched an obstacle or a person on the way.
        time_s: time taken [s].
        path_length_m: distance driven [m].
    """

    success: bool
    collided: bool
    time_s: float
    path_length_m: float


class Mover(Protocol):
    """Drives the robot: ``mover(start_xy, goal_xy, seed, obstacles=()) -> Move``."""

    def __call__(
        self, start_xy: np.ndarray, goal_xy: np.ndarray, seed: int, obstacles: Sequence[Rect] = ()
    ) -> Move: ...


class GridMover:
    """The default mover: A* on the inflated map, the route driven at ``speed``.

    Args:
        world: the world.
        speed: cruise speed [m/s].
        clearance: inflation radius [m] (default: the base's circumradius).
    """

    def __init__(self, world: World, speed: float = SPEED, clearance: float = ROBOT_RADIUS):
        self.world = world
        self.speed = require_finite("speed", speed, lo=0.0, lo_open=True)
        self.clearance = require_finite("clearance", clearance, lo=0.0)
        self.mask = world.free_mask(self.clearance)
        self._costs = np.where(self.mask, 0, 254).astype(np.uint8)

    def blocked_by(self, obstacles: Sequence[Rect]) -> np.ndarray:
        """(H, W) bool: cells whose centre lies within ``clearance`` (+ half a cell
        diagonal) of any rectangle."""
        g = self.world.grid
        h, w = self.mask.shape
        xs = g.origin[0] + (np.arange(w) + 0.5) * g.resolution
        ys = g.origin[1] + (np.arange(h) + 0.5) * g.resolution
        out = np.zeros((h, w), bool)
        r = self.clearance + g.resolution / math.sqrt(2.0)
        for x0, y0, x1, y1 in obstacles:
            dx = np.maximum(np.maximum(x0 - xs, xs - x1), 0.0)
            dy = np.maximum(np.maximum(y0 - ys, ys - y1), 0.0)
            out |= np.hypot(dy[:, None], dx[None, :]) <= r
        return out

    def __call__(
        self,
        start_xy: np.ndarray,
        goal_xy: np.ndarray,
        seed: int = 0,
        obstacles: Sequence[Rect] = (),
    ) -> Move:
        """Drive from ``start_xy`` to ``goal_xy`` [m] (``seed`` unused: the route is
        deterministic); fails (``success`` False, no time) when either end is off the
        inflated free cells or no route exists."""
        g = self.world.grid
        a, b = np.asarray(start_xy, float)[:2], np.asarray(goal_xy, float)[:2]
        costs = self._costs
        if obstacles:
            costs = costs.copy()
            costs[self.blocked_by(obstacles)] = 254
        ca, cb = g.world_to_cell(a), g.world_to_cell(b)
        for c in (ca, cb):
            if not g.inside(c) or costs[c[1], c[0]] >= 250:
                return Move(False, False, 0.0, 0.0)
        r = grid_search(costs, tuple(ca), tuple(cb), move_cost=1.0, connectivity=8,
                        heuristic_weight=1.0)  # fmt: skip
        if not r.found:
            return Move(False, False, 0.0, 0.0)
        pts = g.cell_center(r.path)
        pts = np.vstack([a, pts, b])
        length = float(np.sum(np.hypot(*np.diff(pts, axis=0).T)))
        return Move(True, False, length / self.speed, length)


@functools.cache
def _arm() -> Arm:
    return Arm()


@functools.lru_cache(maxsize=256)
def reachable(forward: float, height: float) -> bool:
    """Whether the arm reaches a point ``forward`` [m] ahead of the base centre, in front of
    the shoulder, at ``height`` [m] (:meth:`~airis.service_robot.arm.Arm.whole_body_ik`)."""
    target = [forward, DEFAULT_MOUNT_XY[1], height]
    return bool(_arm().whole_body_ik(target, [0.0, 0.0, 0.0]).arm.reachable)


@functools.lru_cache(maxsize=64)
def _closes(radius: float) -> bool:
    return bool(hand.grasp(radius).success)


def grasp_outcome(category: str, mass: float, height: float, floor: bool = False) -> str:
    """``"ok"``, ``"too_heavy"`` (:func:`~airis.service_robot.hand.grasp` refuses the
    payload), ``"unreachable"`` (whole-body IK fails) or ``"slipped"`` (the hand does not
    close around the grip)."""
    radius = GRIP_RADIUS.get(category, _DEFAULT_GRIP)
    if mass > hand.MAX_PAYLOAD:
        try:
            hand.grasp(radius, mass)  # raises before closing the hand
        except InfeasibleError:
            return "too_heavy"
    forward = FLOOR_REACH if floor else SURFACE_REACH
    if not reachable(round(forward, 3), round(height + ABOVE, 3)):
        return "unreachable"
    return "ok" if _closes(radius) else "slipped"


@functools.lru_cache(maxsize=8)
def _reach_cells(world: World) -> tuple[np.ndarray, np.ndarray]:
    """The largest 8-connected component of the inflated free cells: (H, W) bool and its
    cell centres (N, 2) [m]."""
    mask = world.free_mask()
    lab, n = ndimage.label(mask, structure=np.ones((3, 3)))
    if n == 0:
        return mask, np.zeros((0, 2))
    sizes = np.bincount(lab.ravel())[1:]
    keep = lab == (1 + int(np.argmax(sizes)))
    iy, ix = np.nonzero(keep)
    return keep, world.grid.cell_center(np.stack([ix, iy], axis=1))


def stand_near(world: World, xy: Sequence[float], min_distance: float = 0.0) -> np.ndarray:
    """The free cell centre (largest component of the inflated map) nearest to ``xy`` at
    least ``min_distance`` [m] away (x, y) [m]."""
    _, centers = _reach_cells(world)
    d = np.hypot(*(centers - np.asarray(xy, float)[:2]).T)
    d = np.where(d >= min_distance, d, np.inf)
    return centers[int(np.argmin(d))].copy()


def random_stand(world: World, rng: np.random.Generator, room: str | None = None) -> np.ndarray:
    """A uniformly drawn free cell centre of the largest component (in ``room``) (x, y)."""
    _, centers = _reach_cells(world)
    if room is not None:
        centers = centers[world.room(room).contains(centers)]
    return centers[int(rng.integers(len(centers)))].copy()


@functools.lru_cache(maxsize=8)
def vocabulary(world: World) -> Vocabulary:
    """The speech keywords of a world: its people, rooms, objects and places (``_`` read as
    a space)."""

    def words(items):
        return tuple(dict.fromkeys(e.name.replace("_", " ") for e in items))

    return Vocabulary(words(world.people), words(world.rooms), words(world.objects),
                      words(world.places))  # fmt: skip


class Chore:
    """One episode of a chore: subclasses set the class attributes, :meth:`setup` (the
    episode's randomisation and expected outcome) and the ``do_<state>`` handlers.

    Args:
        world: the world.
        rng: the episode's seeded generator.
        perception: the oracle (drawing from ``rng``).
        mover: see :class:`Mover`.
    """

    NAME: ClassVar[str] = ""
    INTENT: ClassVar[str] = ""
    DEFAULT_WORLD: ClassVar[str] = "apartment"
    STATES: ClassVar[tuple[str, ...]] = ()
    TRANSITIONS: ClassVar[tuple[tuple[str, str, str], ...]] = ()
    INITIAL: ClassVar[str] = "listen"
    FINAL: ClassVar[tuple[str, ...]] = ("done", "failed")
    #: states whose handler may fire ``abort`` (a failed move or grasp) → ``failed``
    ABORTABLE: ClassVar[tuple[str, ...]] = ()
    MAX_STEPS: ClassVar[int] = 2000

    @classmethod
    def machine_spec(cls) -> tuple[list[str], list[dict]]:
        """The machine's states and transitions (``abort`` edges added)."""
        trans = [{"trigger": t, "source": s, "dest": d} for t, s, d in cls.TRANSITIONS]
        trans += [{"trigger": "abort", "source": s, "dest": "failed"} for s in cls.ABORTABLE]
        return list(cls.STATES), trans

    def __init__(self, world: World, rng: np.random.Generator, perception: Perception,
                 mover: Mover):  # fmt: skip
        self.world, self.rng, self.see, self.mover = world, rng, perception, mover
        self.time_s = 0.0
        self.path_length_m = 0.0
        self.collided = False
        self.obstacles: list[Rect] = []
        self.branches: list[str] = []
        self.said: list[str] = []
        self.reason = ""
        self.outcome = ""
        self.expected = ""
        self.xy = np.zeros(2)
        self.setup()

    # -- to override ---------------------------------------------------------------------
    def setup(self) -> None:
        """Draw the episode (sets ``self.xy``, the ground truth and ``self.expected``)."""
        raise NotImplementedError

    def request(self) -> str:
        """The user's sentence that starts the chore."""
        raise NotImplementedError

    def succeeded(self) -> bool:
        """The chore ended as the ground truth demands."""
        return self.outcome == self.expected

    # -- actions -------------------------------------------------------------------------
    def go(self, goal_xy: Sequence[float]) -> bool:
        """Drive to ``goal_xy`` [m] with the mover; False (``reason`` set) when it fails."""
        goal = np.asarray(goal_xy, float)[:2]
        m = self.mover(self.xy.copy(), goal, int(self.rng.integers(2**31)), tuple(self.obstacles))
        self.time_s += m.time_s
        self.path_length_m += m.path_length_m
        self.collided |= bool(m.collided)
        if not m.success:
            self.reason = f"move to [{goal[0]:.2f}, {goal[1]:.2f}] failed"
            return False
        self.xy = goal.copy()
        return True

    def go_place(self, place: str) -> bool:
        """Drive to a place's serving pose."""
        return self.go(self.world.place(place).pose[:2])

    def wait(self, what: str = "wait", times: int = 1) -> None:
        """Spend :data:`DURATIONS` ``[what]`` ``times`` times."""
        self.time_s += DURATIONS[what] * times

    def say(self, text: str) -> None:
        """Speak a sentence (logged and timed)."""
        self.said.append(text)
        self.wait("speak")

    def looked(self, looks: int) -> None:
        """Spend the time of ``looks`` looks."""
        self.wait("look", looks)

    def decide(self, look: Callable, margin: int | None = None):
        """:func:`~airis.service_robot.perception.vote` on ``look``, timed; the value."""
        v = vote(look) if margin is None else vote(look, margin=margin)
        self.looked(v.looks)
        return v.value

    def grasp(self, category: str, mass: float, height: float, floor: bool = False) -> str:
        """Pick an object (timed): see :func:`grasp_outcome`."""
        self.wait("grasp")
        return grasp_outcome(category, mass, height, floor)

    def place_on(self, height: float) -> bool:
        """Put the held object down at ``height`` [m] (timed); whether the arm reaches."""
        self.wait("place")
        return reachable(round(SURFACE_REACH, 3), round(height + ABOVE, 3))

    def branch(self, name: str) -> None:
        """Record a branch outcome."""
        self.branches.append(name)

    # -- the driver ----------------------------------------------------------------------
    def do_listen(self) -> str:
        """Hear the request (:func:`~airis.service_robot.speech.parse`), ask back
        (:func:`~airis.service_robot.speech.confirmation`) and read the answer."""
        for _ in range(2):
            p = parse(self.request(), vocabulary(self.world))
            self.wait("speak")
            if p.intent == self.INTENT:
                self.say(p.confirm)
                if confirm_reply("yes, please"):
                    return "heard"
            self.say("Sorry, could you repeat that?")
        self.reason = f"request misheard as {p.intent!r}"
        return "abort"

    def run(self) -> list[str]:
        """Drive the machine to a final state; the states entered, in order."""
        states, trans = self.machine_spec()
        clash = sorted({t["trigger"] for t in trans if hasattr(self, t["trigger"])})
        if clash:
            raise ValueError(f"{self.NAME}: triggers {clash} shadow attributes")
        Machine(model=self, states=states, transitions=trans, initial=self.INITIAL,
                auto_transitions=False)  # fmt: skip
        visited = [self.state]
        for _ in range(self.MAX_STEPS):
            if self.state in self.FINAL:
                break
            self.trigger(getattr(self, f"do_{self.state}")())
            visited.append(self.state)
        else:
            self.reason = self.reason or "step limit reached"
        self.outcome = self.outcome or ("failed" if self.state == "failed" else self.outcome)
        return visited

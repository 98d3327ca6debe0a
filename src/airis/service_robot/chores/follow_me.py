"""Follow me (paper 03, Ribeiro et al., Sec. 3.5, Fig. 21).

The user asks CHARMIE to follow them to another room; the robot locks on the user and
follows their route leg by leg (:data:`LEG` metres, looking for the user at each leg;
a vote that misses the user starts a second one, ``search_user``).
In some episodes an insuperable barrier (Fig. 21e, a cardboard wall :data:`BARRIER`
across the route, appearing once the user has passed) blocks the next leg: the robot
stops (``blocked``), plans an alternative route on the map with the barrier
(``replan``) and rejoins the user beyond it. Losing the user (every look in a vote misses)
ends the chore (``lost``).

Randomised per episode (ours): the user's start (a free cell of a room), the destination
(a place in another room), a barrier (1/2; placed where a detour exists, else none).
"""

from __future__ import annotations

import numpy as np

from airis.core.grid_search import grid_search
from airis.errors import InputError
from airis.service_robot.chores.base import Chore, GridMover, random_stand, stand_near

__all__ = ["BARRIER", "LEG", "FollowMe"]

#: leg length along the user's route [m]
LEG: float = 1.0
#: barrier size across and along the route [m]
BARRIER: tuple[float, float] = (1.0, 0.1)


class FollowMe(Chore):
    """Sec. 3.5's first chore; outcome ``arrived`` (or ``lost``)."""

    NAME = "follow-me"
    INTENT = "follow_me"
    STATES = ("listen", "lock_user", "follow", "search_user", "blocked", "replan", "arrived",
              "lost", "done", "failed")  # fmt: skip
    TRANSITIONS = (
        ("heard", "listen", "lock_user"),
        ("locked", "lock_user", "follow"),
        ("not_seen", "lock_user", "lost"),
        ("step", "follow", "follow"),
        ("wall_ahead", "follow", "blocked"),
        ("stopped", "blocked", "replan"),
        ("rejoined", "replan", "follow"),
        ("there", "follow", "arrived"),
        ("user_missed", "follow", "search_user"),
        ("refound", "search_user", "follow"),
        ("user_lost", "search_user", "lost"),
        ("end", "arrived", "done"),
        ("end", "lost", "done"),
    )
    ABORTABLE = ("listen", "follow", "replan")

    def setup(self) -> None:
        w, rng = self.world, self.rng
        if len({p.room for p in w.places}) < 2:
            raise InputError(f"world {w.name!r} needs places in two rooms to follow a user "
                             "between", param="world")  # fmt: skip
        grid_mover = GridMover(w)
        rooms = sorted({p.room for p in w.places})
        for _ in range(50):
            start = random_stand(w, rng)
            here = w.room_at(start)
            others = [p for p in w.places if p.room != here]
            dest = others[int(rng.integers(len(others)))]
            route = self._route(grid_mover, start, np.asarray(dest.pose[:2]))
            if route is not None and len(route) > 2:
                break
        self.rooms = rooms
        self.dest = dest
        s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(route, axis=0).T))])
        marks = np.arange(LEG, s[-1], LEG)
        idx = [int(np.searchsorted(s, m)) for m in marks] + [len(route) - 1]
        self.waypoints = [route[i] for i in dict.fromkeys(idx)]
        self.arc = [float(s[i]) for i in dict.fromkeys(idx)]
        self.xy = stand_near(w, start, 0.0)
        self.user_xy = self.waypoints[0]
        self.k = -1  # the waypoint the robot is at (-1: the start)
        self.barrier = None
        self.barrier_at = np.inf
        if rng.random() < 0.5:
            self._place_barrier(grid_mover, route, s)
        self.expected = "arrived"

    @staticmethod
    def _route(mover: GridMover, a: np.ndarray, b: np.ndarray) -> np.ndarray | None:
        g = mover.world.grid
        ca, cb = g.world_to_cell(a), g.world_to_cell(b)
        if not (mover.mask[ca[1], ca[0]] and mover.mask[cb[1], cb[0]]):
            return None
        r = grid_search(mover._costs, tuple(ca), tuple(cb), move_cost=1.0, connectivity=8,
                        heuristic_weight=1.0)  # fmt: skip
        return g.cell_center(r.path) if r.found else None

    def _place_barrier(self, mover: GridMover, route: np.ndarray, s: np.ndarray) -> None:
        rng = self.rng
        total = s[-1]
        if total < 4.0:
            return
        for _ in range(8):
            sb = float(rng.uniform(0.3, 0.7) * total)
            i = int(np.searchsorted(s, sb))
            j0, j1 = max(i - 3, 0), min(i + 3, len(route) - 1)
            d = route[j1] - route[j0]
            c = route[i]
            across, along = BARRIER
            if abs(d[0]) >= abs(d[1]):  # route runs along x: the wall runs along y
                rect = (c[0] - along / 2, c[1] - across / 2, c[0] + along / 2, c[1] + across / 2)
            else:
                rect = (c[0] - across / 2, c[1] - along / 2, c[0] + across / 2, c[1] + along / 2)
            blocked = mover.blocked_by([rect])
            # waypoints before it must be clear, the first one after it reachable around it
            before = [k for k, a in enumerate(self.arc) if a <= sb - 1.5]
            after = [k for k, a in enumerate(self.arc) if a >= sb + 1.0]
            if not before or not after:
                continue
            cells = [
                mover.world.grid.world_to_cell(self.waypoints[k]) for k in (before[-1], after[0])
            ]
            if any(blocked[c[1], c[0]] for c in cells):
                continue
            m = mover([*self.waypoints[before[-1]]], self.waypoints[after[0]], 0, [rect])
            if m.success:
                self.barrier, self.barrier_at = rect, sb
                self.appear_k, self.rejoin_k = before[-1], after[0]
                return

    def request(self) -> str:
        return f"CHARMIE, follow me to the {self.dest.room.replace('_', ' ')}"

    def do_lock_user(self) -> str:
        if self.decide(lambda: self.see.person_visible(True)):
            return "locked"
        self.outcome = "lost"
        return "not_seen"

    def do_follow(self) -> str:
        if self.k >= len(self.waypoints) - 1:
            return "there"
        if self.barrier is not None and self.k == self.appear_k and not self.obstacles:
            self.obstacles.append(self.barrier)  # the user has passed; the wall is up
            return "wall_ahead"
        if not self.decide(lambda: self.see.person_visible(True)):
            return "user_missed"
        self.k = min(self.k + 1, len(self.waypoints) - 1)
        return "step" if self.go(self.waypoints[self.k]) else "abort"

    def do_search_user(self) -> str:
        self.branch("search_user")
        if self.decide(lambda: self.see.person_visible(True)):
            return "refound"
        self.outcome = "lost"
        return "user_lost"

    def do_blocked(self) -> str:
        self.branch("blocked")
        self.wait("look", 2)
        return "stopped"

    def do_replan(self) -> str:
        self.branch("replan")
        self.k = self.rejoin_k
        return "rejoined" if self.go(self.waypoints[self.k]) else "abort"

    def do_arrived(self) -> str:
        self.outcome = "arrived"
        self.branch("arrived")
        return "end"

    def do_lost(self) -> str:
        self.branch("lost")
        self.say("I lost you.")
        return "end"

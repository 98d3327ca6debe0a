"""What "store the groceries" and "clean up the room" share (paper 03, Ribeiro et al.,
Sec. 3.4): survey, pick, store at the object's known place, ask about unknown objects,
put back and tell at a full shelf.

The robot surveys its spots (places, or the floor) with repeated looks
(:meth:`~airis.service_robot.perception.Perception.survey`), queues the objects out of
place and, for each: picks it (a false detection leaves nothing to grasp), asks the user
where an object it does not know goes (``ask_user``; Sec. 3.4 also records it for
training), drives to the object's place, looks whether the place is full (repeated looks)
and stores it, or returns it to where it came from and tells the user (``put_back``).
When the queue is empty it surveys again (up to :data:`PASSES` passes) and stops when a
pass finds nothing new. The episode succeeds when no object out of place is left behind
and every full/not-full call was right.

A place is full (ours) when it holds its ``capacity`` of objects or, drawn per episode,
with probability :data:`P_FULL`.
"""

from __future__ import annotations

import numpy as np

from airis.service_robot.chores.base import Chore, stand_near

__all__ = ["PASSES", "P_FULL", "UNKNOWN", "Tidy"]

#: probability that a place is drawn full for the episode (ours)
P_FULL: float = 0.12
#: the most survey passes
PASSES: int = 3
#: the name and category of the object the robot does not know
UNKNOWN: str = "unknown_object"
#: place kinds objects are stored on
STORAGE: tuple[str, ...] = ("cabinet", "counter", "shelf", "table")


class Tidy(Chore):
    """The shared machine; subclasses draw the scene in :meth:`setup` (``spots``, ``items``,
    ``loc``) and call :meth:`_finish_setup`."""

    STATES = ("listen", "survey", "next_item", "pick", "ask_user", "go_home", "check_shelf",
              "place_item", "put_back", "tell_user", "done", "failed")  # fmt: skip
    TRANSITIONS = (
        ("heard", "listen", "survey"),
        ("surveyed", "survey", "next_item"),
        ("finished", "survey", "done"),
        ("take", "next_item", "pick"),
        ("resurvey", "next_item", "survey"),
        ("finished", "next_item", "done"),
        ("unknown", "pick", "ask_user"),
        ("known", "pick", "go_home"),
        ("missed", "pick", "next_item"),
        ("answered", "ask_user", "go_home"),
        ("arrived", "go_home", "check_shelf"),
        ("space", "check_shelf", "place_item"),
        ("full", "check_shelf", "put_back"),
        ("stored", "place_item", "next_item"),
        ("returned", "put_back", "tell_user"),
        ("told", "tell_user", "next_item"),
    )
    ABORTABLE = ("listen", "survey", "pick", "go_home", "place_item", "put_back")

    # -- scene ---------------------------------------------------------------------------
    def _finish_setup(self) -> None:
        """Common draws after ``spots`` (list of place names or ``"floor"``), ``homes``
        (object → place; unknown objects absent), ``loc`` (object → place name or
        ``"floor"``), ``floor_xy`` (object → (x, y)), ``categories`` and ``masses`` are set."""
        w, rng = self.world, self.rng
        storage = [p.name for p in w.places if p.kind in STORAGE]
        self.drawn_full = {p: bool(rng.random() < P_FULL) for p in storage}
        self.answer = {}
        for name in self.loc:
            if name not in self.homes:
                free = [p for p in storage if not self.drawn_full[p]] or storage
                self.answer[name] = free[int(rng.integers(len(free)))]
        self.database = sorted(self.homes)
        self.queue: list[str] = []
        self.handled: set[str] = set()
        self.passes = 0
        self.errors: list[str] = []
        self.held = ""
        self.seen_at: dict[str, str] = {}
        self.expected = "tidied"

    def _full(self, place: str) -> bool:
        cap = self.world.place(place).capacity
        count = sum(1 for v in self.loc.values() if v == place)
        return self.drawn_full.get(place, False) or (cap is not None and count >= cap)

    def _target(self, name: str) -> str:
        return self.homes.get(name) or self.answer[name]

    def _out_of_place(self, name: str) -> bool:
        return name in self.loc and self.loc[name] != self._target(name)

    def _stand(self, spot: str, name: str | None = None) -> np.ndarray:
        if spot == "floor":
            xy = self.floor_xy.get(name, self.floor_view) if name else self.floor_view
            return stand_near(self.world, xy, 0.4 if name else 0.0)
        return np.asarray(self.world.place(spot).pose[:2])

    def _height(self, spot: str) -> float:
        return 0.0 if spot == "floor" else self.world.place(spot).height

    def succeeded(self) -> bool:
        left = [n for n in self.loc if self._out_of_place(n) and n not in self.handled]
        return self.outcome == "tidied" and not self.errors and not left

    # -- handlers ------------------------------------------------------------------------
    def do_survey(self) -> str:
        self.passes += 1
        new = []
        candidates = set(self.database) | {UNKNOWN}
        for spot in self.spots:
            if not self.go(self._stand(spot)):
                return "abort"
            here = {n for n, v in self.loc.items() if v == spot}
            s = self.see.survey(here, candidates)
            self.looked(s.looks)
            for n in sorted(s.found):
                known_home = self.homes.get(n)
                if n in self.handled or n in self.queue or known_home == spot:
                    continue
                new.append((n, spot))
        self.queue += [n for n, _ in new]
        self.seen_at.update(dict(new))
        if not new:
            self.outcome = "tidied"
            return "finished"
        return "surveyed"

    def do_next_item(self) -> str:
        if self.queue:
            self.current = self.queue.pop(0)
            self.src = self.seen_at[self.current]
            return "take"
        if self.passes >= PASSES:
            self.outcome = "tidied"
            return "finished"
        return "resurvey"

    def do_pick(self) -> str:
        n, spot = self.current, self.src
        if not self.go(self._stand(spot, n if spot == "floor" else None)):
            return "abort"
        if self.loc.get(n) != spot:  # a false detection: nothing there
            self.wait("grasp")
            self.branch("false_detection")
            return "missed"
        g = self.grasp(self.categories[n], self.masses[n], self._height(spot), spot == "floor")
        if g != "ok":
            self.reason = f"grasp {n}: {g}"
            return "abort"
        self.loc[n] = "hand"
        self.held = n
        return "known" if n in self.homes else "unknown"

    def do_ask_user(self) -> str:
        self.say("I do not know this object: where should I put it?")
        self.wait("speak")  # the user's answer
        self.branch("ask_user")
        return "answered"

    def do_go_home(self) -> str:
        return "arrived" if self.go_place(self._target(self.held)) else "abort"

    def do_check_shelf(self) -> str:
        place = self._target(self.held)
        truth = self._full(place)
        seen = self.decide(lambda: self.see.full(truth))
        if seen != truth:
            self.errors.append(f"{place} judged {'full' if seen else 'free'}")
        return "full" if seen else "space"

    def do_place_item(self) -> str:
        place = self._target(self.held)
        if not self.place_on(self._height(place)):
            self.reason = f"cannot reach {place}"
            return "abort"
        self.loc[self.held] = place
        self.handled.add(self.held)
        self.branch("stored")
        return "stored"

    def do_put_back(self) -> str:
        n, spot = self.held, self.src
        if not self.go(self._stand(spot, n if spot == "floor" else None)):
            return "abort"
        self.wait("place")
        self.loc[n] = spot
        self.handled.add(n)
        self.branch("put_back")
        return "returned"

    def do_tell_user(self) -> str:
        self.say(f"The {self._target(self.held).replace('_', ' ')} is full: I put the "
                 f"{self.held.replace('_', ' ')} back.")  # fmt: skip
        return "told"

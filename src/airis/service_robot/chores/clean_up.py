"""Clean up the room (paper 03, Ribeiro et al., Sec. 3.4): CHARMIE surveys a room's
places and its floor, and takes every object that is out of place to its known place,
adapting the lift to each place's height (the floor included); unknown objects → ask,
full place → put back and tell (the machine is :class:`~airis.service_robot.chores.tidy.
Tidy`'s).

Randomised per episode (ours): the room (one with two or more storage places), 2-4 of the
world's objects (no bags) moved out of place onto the room's places or its floor (2/5,
a free cell of the room), an unknown object (1/4), the full places, masses U(0.05, 0.38)
kg.
"""

from __future__ import annotations

from airis.errors import InputError
from airis.service_robot.chores.base import random_stand
from airis.service_robot.chores.tidy import STORAGE, UNKNOWN, Tidy

__all__ = ["CleanUp"]


class CleanUp(Tidy):
    """Sec. 3.4's second variation; outcome ``tidied``."""

    NAME = "clean-up"
    INTENT = "clean_up"

    def setup(self) -> None:
        w, rng = self.world, self.rng
        by_room: dict[str, list[str]] = {}
        for p in w.places:
            by_room.setdefault(p.room, []).append(p.name)
        rooms = [r for r, ps in by_room.items() if len(ps) >= 2]
        if not rooms:
            raise InputError(f"world {w.name!r} has no room with two places", param="world")
        self.room = rooms[int(rng.integers(len(rooms)))]
        places = by_room[self.room]
        movable = [o for o in w.objects if o.category != "bag"]
        self.homes = {o.name: o.place for o in movable}
        self.categories = {o.name: o.category for o in movable}
        self.loc = {o.name: o.place for o in movable}
        self.floor_xy = {}
        n = int(rng.integers(2, 5))
        names = [o.name for o in movable]
        for i in rng.choice(len(names), size=min(n, len(names)), replace=False):
            self._scatter(names[int(i)], places)
        if rng.random() < 0.25:
            self.categories[UNKNOWN] = "unknown"
            self._scatter(UNKNOWN, places)
        self.masses = {k: float(rng.uniform(0.05, 0.38)) for k in self.loc}
        self.floor_view = random_stand(w, rng, self.room)
        self.spots = [*places, "floor"]
        self.xy = random_stand(w, rng)
        self._finish_setup()

    def _scatter(self, name: str, places: list[str]) -> None:
        rng = self.rng
        options = [p for p in places if p != self.homes.get(name)]
        options = [p for p in options if self.world.place(p).kind in (*STORAGE, "sofa", "bed")]
        if rng.random() < 0.4 or not options:
            self.loc[name] = "floor"
            self.floor_xy[name] = random_stand(self.world, rng, self.room)
        else:
            self.loc[name] = options[int(rng.integers(len(options)))]

    def request(self) -> str:
        return f"CHARMIE, please clean up the {self.room.replace('_', ' ')}"

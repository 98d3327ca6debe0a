"""Store the groceries (paper 03, Ribeiro et al., Sec. 3.4): the bags have been unloaded
on the kitchen table; CHARMIE stores every object at its known place, asks where an object
it does not know goes, and returns an object to the table and tells the user when its
shelf is full (the machine is :class:`~airis.service_robot.chores.tidy.Tidy`'s).

Randomised per episode (ours): 3-5 of the world's food and drink objects on the arrival
table (a table of the kitchen, else the first table), each stored where the world puts it;
an unknown object among them (3/10), the full places (:data:`~airis.service_robot.chores.
tidy.P_FULL`), masses U(0.05, 0.38) kg.
"""

from __future__ import annotations

from airis.errors import InputError
from airis.service_robot.chores.base import random_stand
from airis.service_robot.chores.tidy import UNKNOWN, Tidy

__all__ = ["GROCERY_CATEGORIES", "StoreGroceries"]

#: object categories that count as groceries
GROCERY_CATEGORIES: tuple[str, ...] = ("drink", "food", "fruit")


class StoreGroceries(Tidy):
    """Sec. 3.4's first variation; outcome ``tidied``."""

    NAME = "store-groceries"
    INTENT = "store_groceries"

    def setup(self) -> None:
        w, rng = self.world, self.rng
        tables = [p for p in w.places if p.kind == "table"]
        if not tables:
            raise InputError(f"world {w.name!r} has no table for the groceries", param="world")
        kitchen = [p for p in tables if p.room == "kitchen"]
        self.table = (kitchen or tables)[0].name
        goods = [o for o in w.objects if o.category in GROCERY_CATEGORIES]
        goods = [o for o in goods if o.place != self.table] or goods
        n = int(min(len(goods), rng.integers(3, 6)))
        pick = rng.choice(len(goods), size=n, replace=False)
        self.homes = {goods[i].name: goods[i].place for i in sorted(pick)}
        self.loc = dict.fromkeys(self.homes, self.table)
        self.categories = {goods[i].name: goods[i].category for i in sorted(pick)}
        if rng.random() < 0.3:
            self.loc[UNKNOWN] = self.table
            self.categories[UNKNOWN] = "unknown"
        self.masses = {k: float(rng.uniform(0.05, 0.38)) for k in self.loc}
        self.spots = [self.table]
        self.floor_xy = {}
        self.xy = random_stand(w, rng, w.place(self.table).room)
        self._finish_setup()

    def request(self) -> str:
        return "CHARMIE, please store the groceries"

"""Lay the table (paper 03, Ribeiro et al., Sec. 3.5): a collaborative chore.

CHARMIE knows a setting needs five items (:data:`ITEMS`: a plate, a fork, a spoon, a
knife and a cup). It surveys the table (repeated looks per setting slot), says which items
it will bring, reports the items the human forgot on a setting they started, and brings
only what is missing, one item per trip, from where the world keeps that item.

Randomised per episode (ours): the table (the living room's table, else the first
table), 1-4 settings, each untouched by the human (3/10: the robot lays all five), laid
complete (2/5) or laid with one item forgotten (3/10). The episode succeeds when every
setting ends complete with no item twice and the forgotten items were reported exactly.
"""

from __future__ import annotations

from airis.errors import InputError
from airis.service_robot.chores.base import Chore, random_stand

__all__ = ["ITEMS", "LayTable"]

#: the items of one setting (Sec. 3.5)
ITEMS: tuple[str, ...] = ("plate", "fork", "spoon", "knife", "cup")
#: looks' lead before a slot is trusted (a wrong call costs a duplicate or a gap)
_MARGIN = 4


class LayTable(Chore):
    """Sec. 3.5's second chore; outcome ``laid``."""

    NAME = "lay-table"
    INTENT = "lay_table"
    STATES = ("listen", "survey_table", "announce", "report_forgotten", "next_item",
              "fetch", "bring", "done", "failed")  # fmt: skip
    TRANSITIONS = (
        ("heard", "listen", "survey_table"),
        ("surveyed", "survey_table", "announce"),
        ("forgotten", "announce", "report_forgotten"),
        ("none_forgotten", "announce", "next_item"),
        ("reported", "report_forgotten", "next_item"),
        ("take", "next_item", "fetch"),
        ("all_laid", "next_item", "done"),
        ("picked", "fetch", "bring"),
        ("put_down", "bring", "next_item"),
    )
    ABORTABLE = ("listen", "survey_table", "fetch", "bring")

    def setup(self) -> None:
        w, rng = self.world, self.rng
        tables = [p for p in w.places if p.kind == "table"]
        if not tables:
            raise InputError(f"world {w.name!r} has no table to lay", param="world")
        living = [p for p in tables if p.room == "living_room"]
        self.table = (living or tables)[0]
        self.store = {}
        for item in ITEMS:
            src = [o.place for o in w.objects if o.name == item]
            src = src or [o.place for o in w.objects if o.category == "tableware"]
            if not src:
                raise InputError(f"world {w.name!r} keeps no {item}", param="world")
            self.store[item] = src[0]
        n = int(rng.integers(1, 5))
        self.laid: set[str] = set()  # slots "s<k>:<item>" on the table
        self.forgot: set[str] = set()
        for k in range(n):
            u = rng.random()
            if u < 0.3:
                continue
            items = list(ITEMS)
            if u >= 0.7:
                gone = items.pop(int(rng.integers(len(items))))
                self.forgot.add(f"s{k}:{gone}")
            self.laid |= {f"s{k}:{i}" for i in items}
        self.slots = [f"s{k}:{i}" for k in range(n) for i in ITEMS]
        self.xy = random_stand(w, rng)
        self.todo: list[str] = []
        self.told_forgotten: set[str] = set()
        self.duplicates = 0
        self.expected = "laid"

    def request(self) -> str:
        return "CHARMIE, help me lay the table"

    def do_survey_table(self) -> str:
        if not self.go_place(self.table.name):
            return "abort"
        s = self.see.survey(self.laid, self.slots, margin=_MARGIN)
        self.looked(s.looks)
        self.todo = [x for x in self.slots if x not in s.found]
        started = {x.split(":")[0] for x in s.found}
        self.seen_forgotten = {x for x in self.todo if x.split(":")[0] in started}
        return "surveyed"

    def do_announce(self) -> str:
        items = sorted({x.split(":")[1] for x in self.todo})
        self.say("I will bring: " + (", ".join(items) or "nothing") + ".")
        return "forgotten" if self.seen_forgotten else "none_forgotten"

    def do_report_forgotten(self) -> str:
        self.told_forgotten = set(self.seen_forgotten)
        self.say("You forgot: " + ", ".join(sorted(self.told_forgotten)) + ".")
        self.branch("forgotten_reported")
        return "reported"

    def do_next_item(self) -> str:
        if not self.todo:
            self.outcome = "laid"
            return "all_laid"
        self.current = self.todo.pop(0)
        return "take"

    def do_fetch(self) -> str:
        item = self.current.split(":")[1]
        place = self.world.place(self.store[item])
        if not self.go_place(place.name):
            return "abort"
        g = self.grasp("tableware", 0.2, place.height)
        if g != "ok":
            self.reason = f"grasp {item}: {g}"
            return "abort"
        return "picked"

    def do_bring(self) -> str:
        if not self.go_place(self.table.name) or not self.place_on(self.table.height):
            return "abort"
        if self.current in self.laid:
            self.duplicates += 1
        self.laid.add(self.current)
        self.branch(f"brought_{self.current.split(':')[1]}")
        return "put_down"

    def succeeded(self) -> bool:
        return (self.outcome == "laid" and self.laid >= set(self.slots) and not self.duplicates
                and self.told_forgotten == self.forgot)  # fmt: skip

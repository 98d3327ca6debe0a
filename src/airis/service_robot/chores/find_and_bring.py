"""Can you find this item and bring it to me (paper 03, Ribeiro et al., Sec. 3.2, Fig. 18).

The user (lying in bed in the paper's example) calls CHARMIE; the robot comes, sees the
user's posture, hears which object to bring and either where it is (a place) or only the
room. With a place it goes straight there; otherwise, or when the object is not seen there,
it searches the room's places, open surfaces first (counters, tables, shelves, then
cabinets; a second pass over all of them before giving up), picks the object up, returns,
offers it and hands it over. With the object in none of the room's places it tells the
user (outcome ``not_found``).

Randomised per episode (ours): the user (a person of the world), the object (not a bag),
the place it lies on (a counter, table, shelf or cabinet of its room), whether the user
names the place (1/2), whether the object is missing altogether (1/20), its mass U(0.05,
0.38) kg.
"""

from __future__ import annotations

from airis.errors import InputError
from airis.service_robot.chores.base import Chore, random_stand, stand_near

__all__ = ["FindAndBring"]

#: search order of place kinds (Sec. 3.2: "starting with open spaces like the counters,
#: tables and open shelves")
SEARCH_ORDER: tuple[str, ...] = ("counter", "table", "shelf", "cabinet")


class FindAndBring(Chore):
    """Sec. 3.2's chore; outcomes ``delivered``, ``not_found``."""

    NAME = "find-and-bring"
    INTENT = "find_and_bring"
    INITIAL = "come_to_user"
    STATES = ("come_to_user", "listen", "go_to_place", "search", "look", "pick",
              "return_to_user", "hand_over", "report_missing", "done", "failed")  # fmt: skip
    TRANSITIONS = (
        ("arrived", "come_to_user", "listen"),
        ("direct", "listen", "go_to_place"),
        ("search_room", "listen", "search"),
        ("there", "go_to_place", "look"),
        ("next", "search", "look"),
        ("exhausted", "search", "report_missing"),
        ("seen", "look", "pick"),
        ("unseen", "look", "search"),
        ("picked", "pick", "return_to_user"),
        ("missed", "pick", "search"),
        ("back", "return_to_user", "hand_over"),
        ("given", "hand_over", "done"),
        ("told", "report_missing", "done"),
    )
    ABORTABLE = ("come_to_user", "listen", "go_to_place", "search", "pick", "return_to_user",
                 "report_missing")  # fmt: skip

    def setup(self) -> None:
        w, rng = self.world, self.rng
        if not w.people or not any(o.category != "bag" for o in w.objects):
            raise InputError(f"world {w.name!r} needs a person and an object to find",
                             param="world")  # fmt: skip
        self.user = w.people[int(rng.integers(len(w.people)))]
        kinds = set(SEARCH_ORDER)
        items = [o for o in w.objects if o.category != "bag"]
        rooms = {p.room for p in w.places if p.kind in kinds}
        items = [o for o in items if w.place(o.place).room in rooms] or items
        self.target = items[int(rng.integers(len(items)))]
        self.room = w.place(self.target.place).room
        room_places = [p for p in w.places if p.room == self.room and p.kind in kinds]
        self.true_place = room_places[int(rng.integers(len(room_places)))].name
        self.stated = bool(rng.random() < 0.5)
        self.missing = bool(rng.random() < 0.05)
        if self.missing:
            self.true_place = None
        self.told_place = self.true_place if self.stated and not self.missing else None
        if self.stated and self.missing:
            self.told_place = room_places[int(rng.integers(len(room_places)))].name
        self.mass = float(rng.uniform(0.05, 0.38))
        self.queue = sorted(room_places, key=lambda p: SEARCH_ORDER.index(p.kind))
        self.queue = [p.name for p in self.queue]
        self.room_places = tuple(self.queue)
        self.second_pass = False
        self.xy = random_stand(w, rng)
        self.expected = "not_found" if self.missing else "delivered"
        self.current = ""

    def request(self) -> str:
        obj = self.target.name.replace("_", " ")
        if self.told_place:
            return f"CHARMIE, bring me the {obj} from the {self.told_place.replace('_', ' ')}"
        return f"CHARMIE, bring me the {obj} from the {self.room.replace('_', ' ')}"

    def _user_xy(self):
        return stand_near(self.world, self.user.pose[:2], 0.6)

    def do_come_to_user(self) -> str:
        if not self.go(self._user_xy()):
            return "abort"
        covered = False
        posture = self.decide(lambda: self.see.posture(self.user.posture, covered))
        self.branch(f"user_{posture}")
        return "arrived"

    def do_listen(self) -> str:
        if super().do_listen() == "abort":
            return "abort"
        if self.told_place:
            self.current = self.told_place
            self.queue.remove(self.told_place)
            self.branch("place_given")
            return "direct"
        self.branch("room_search")
        return "search_room"

    def do_go_to_place(self) -> str:
        return "there" if self.go_place(self.current) else "abort"

    def do_search(self) -> str:
        if not self.queue and not self.second_pass:  # look again before giving up
            self.second_pass = True
            self.queue = list(self.room_places)
        if not self.queue:
            return "exhausted"
        self.current = self.queue.pop(0)
        return "next" if self.go_place(self.current) else "abort"

    def do_look(self) -> str:
        here = {self.target.name} if self.current == self.true_place else set()
        found = self.see.survey(here, {self.target.name})
        self.looked(found.looks)
        return "seen" if self.target.name in found.found else "unseen"

    def do_pick(self) -> str:
        if self.current != self.true_place:  # a false positive: nothing to grasp
            self.branch("false_detection")
            self.wait("grasp")
            return "missed"
        g = self.grasp(self.target.category, self.mass, self.world.place(self.current).height)
        if g != "ok":
            self.reason = f"grasp: {g}"
            return "abort"
        return "picked"

    def do_return_to_user(self) -> str:
        return "back" if self.go(self._user_xy()) else "abort"

    def do_hand_over(self) -> str:
        self.say(f"Here is the {self.target.name.replace('_', ' ')}. Please take it.")
        self.wait("hand_over")
        self.say("Are you feeling better? Do you need anything else?")
        self.outcome = "delivered"
        self.branch("delivered")
        return "given"

    def do_report_missing(self) -> str:
        if not self.go(self._user_xy()):
            return "abort"
        self.say(f"I could not find the {self.target.name.replace('_', ' ')}.")
        self.outcome = "not_found"
        self.branch("not_found")
        return "told"

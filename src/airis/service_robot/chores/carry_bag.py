"""Help me carry this bag (paper 03, Ribeiro et al., Sec. 3.1, Fig. 19).

The user at the entrance asks CHARMIE to carry a bag to a place, optionally to another
user there; the robot takes the bag in its hand (the arm's force confirms it: here
:func:`~airis.service_robot.hand.grasp`'s payload check, 0.4 kg), drives to the place and
either hands the bag over (asking whether the recipient is available, waiting while not)
or, with nobody to receive it, looks for an empty spot on the table; with no open space it
waits for the user to say where (outcome ``no_space``). It then returns to the first user.

Randomised per episode (ours): the destination (a table or counter), whether a recipient
is named (1/2) and present (4/5) and busy (3/10, for 1-3 asks), whether the table is full
(3/20), the bag's mass U(0.1, 0.45) kg (over 0.4 kg the robot refuses: ``too_heavy``).
"""

from __future__ import annotations

from airis.errors import InputError
from airis.service_robot.chores.base import Chore, random_stand, stand_near

__all__ = ["CarryBag"]


class CarryBag(Chore):
    """Sec. 3.1's chore; outcomes ``handed_over``, ``placed_on_table``, ``no_space``,
    ``too_heavy``."""

    NAME = "carry-bag"
    INTENT = "carry_bag"
    STATES = ("listen", "receive_bag", "navigate", "find_recipient", "offer", "wait_busy",
              "hand_over", "find_spot", "place_bag", "wait_for_user", "return_to_user",
              "done", "failed")  # fmt: skip
    TRANSITIONS = (
        ("heard", "listen", "receive_bag"),
        ("holding", "receive_bag", "navigate"),
        ("heavy", "receive_bag", "done"),
        ("to_user", "navigate", "find_recipient"),
        ("to_table", "navigate", "find_spot"),
        ("found", "find_recipient", "offer"),
        ("absent", "find_recipient", "find_spot"),
        ("busy", "offer", "wait_busy"),
        ("again", "wait_busy", "offer"),
        ("available", "offer", "hand_over"),
        ("given", "hand_over", "return_to_user"),
        ("space", "find_spot", "place_bag"),
        ("full", "find_spot", "wait_for_user"),
        ("placed", "place_bag", "return_to_user"),
        ("told", "wait_for_user", "return_to_user"),
        ("back", "return_to_user", "done"),
    )
    ABORTABLE = ("listen", "receive_bag", "navigate", "offer", "place_bag", "return_to_user")

    def setup(self) -> None:
        w, rng = self.world, self.rng
        dests = [p for p in w.places if p.kind in ("table", "counter")]
        if not dests or not w.people:
            raise InputError(f"world {w.name!r} needs a table or counter and a person to "
                             "carry a bag", param="world")  # fmt: skip
        self.dest = dests[int(rng.integers(len(dests)))]
        others = [h for h in w.people if h.posture == "standing"] or list(w.people)
        self.user = others[0]
        names = [h.name for h in w.people if h.name != self.user.name] or ["Alice"]
        self.recipient = names[int(rng.integers(len(names)))] if rng.random() < 0.5 else None
        self.present = self.recipient is not None and rng.random() < 0.8
        self.busy_for = int(rng.integers(1, 4)) if rng.random() < 0.3 else 0
        self.table_full = bool(rng.random() < 0.15)
        self.mass = float(rng.uniform(0.1, 0.45))
        self.start = stand_near(w, self.user.pose[:2], 0.6)
        self.xy = self.start.copy()
        if self.present:
            self.recipient_xy = random_stand(w, rng, self.dest.room)
        if self.mass > 0.4:
            self.expected = "too_heavy"
        elif self.present:
            self.expected = "handed_over"
        else:
            self.expected = "no_space" if self.table_full else "placed_on_table"

    def request(self) -> str:
        place = self.dest.name.replace("_", " ")
        to = f" and give it to {self.recipient.replace('_', ' ')}" if self.recipient else ""
        return f"CHARMIE, please carry this bag to the {place}{to}"

    def do_receive_bag(self) -> str:
        self.say("Please put the bag in my hand.")
        g = self.grasp("bag", self.mass, self.dest.height)
        if g == "too_heavy":
            self.say("Sorry, this bag is too heavy for me.")
            self.outcome = "too_heavy"
            self.branch("too_heavy")
            return "heavy"
        if g != "ok":
            self.reason = f"bag grasp: {g}"
            return "abort"
        return "holding"

    def do_navigate(self) -> str:
        if not self.go_place(self.dest.name):
            return "abort"
        return "to_user" if self.recipient else "to_table"

    def do_find_recipient(self) -> str:
        if self.decide(lambda: self.see.person_visible(self.present)):
            self.branch("recipient_found")
            return "found"
        self.branch("recipient_absent")
        return "absent"

    def do_offer(self) -> str:
        if not self.go(stand_near(self.world, self.recipient_xy, 0.6)):
            return "abort"
        self.say(f"{self.recipient}, are you available to take the bag?")
        if self.busy_for > 0:
            self.busy_for -= 1
            self.branch("recipient_busy")
            return "busy"
        return "available"

    def do_wait_busy(self) -> str:
        self.wait("wait")
        return "again"

    def do_hand_over(self) -> str:
        self.say("Please take the bag.")
        self.wait("hand_over")
        self.outcome = "handed_over"
        self.branch("handed_over")
        return "given"

    def do_find_spot(self) -> str:
        if not self.go_place(self.dest.name):
            return "abort"
        return "full" if self.decide(lambda: self.see.full(self.table_full)) else "space"

    def do_place_bag(self) -> str:
        if not self.place_on(self.dest.height):
            self.reason = "cannot reach the table"
            return "abort"
        self.outcome = "placed_on_table"
        self.branch("placed_on_table")
        return "placed"

    def do_wait_for_user(self) -> str:
        self.say("There is no room on the table: where should I put the bag?")
        self.outcome = "no_space"
        self.branch("no_space")
        return "told"

    def do_return_to_user(self) -> str:
        if not self.go(self.start):
            return "abort"
        self.say("Are there more bags to carry?")
        return "back"

"""Check on the patients (paper 03, Ribeiro et al., Sec. 3.3, Fig. 20).

CHARMIE patrols the patient rooms; in each it estimates the patient's pose (looking
again until one answer leads, :func:`~airis.service_robot.perception.vote`):

* lying in bed (uncovered, covered to the waist, or covered to the neck, whose pose is
  often lost): leave quietly (``ok``);
* no pose: check the bed's height variation (``bed_height_check``): occupied → ``ok``
  (sleeping under the covers), empty → warn the staff a patient may be ``missing``;
* sitting on the bed (or standing): summon a healthcare professional (``call_staff``);
* fallen beside the bed: an ``emergency`` message to all professionals at once.

Then it reports to the staff. Randomised per episode (ours), per patient: lying 0.55
(covers none / waist / neck, 1/3 each), sitting 0.15, fallen 0.15 (beside the bed),
missing 0.15. The episode succeeds when every room's call matches its patient.
"""

from __future__ import annotations

from airis.errors import InputError
from airis.service_robot.chores.base import Chore, stand_near

__all__ = ["CASES", "CheckPatients"]

#: a patient's case and its probability (ours)
CASES: tuple[tuple[str, float], ...] = (("lying", 0.55), ("sitting", 0.15), ("fallen", 0.15),
                                        ("missing", 0.15))  # fmt: skip
_EXPECT = {"lying": "ok", "sitting": "call_staff", "fallen": "emergency", "missing": "missing"}


class CheckPatients(Chore):
    """Sec. 3.3's chore; per-room outcomes ``ok``, ``call_staff``, ``emergency``,
    ``missing`` (the episode's outcome is their list, joined by ``,``)."""

    NAME = "check-patients"
    INTENT = "check_patients"
    DEFAULT_WORLD = "nursing_home"
    STATES = ("listen", "next_room", "estimate_pose", "bed_height_check", "leave_quietly",
              "call_staff", "emergency", "missing_alert", "report", "done", "failed")  # fmt: skip
    TRANSITIONS = (
        ("heard", "listen", "next_room"),
        ("entered", "next_room", "estimate_pose"),
        ("all_checked", "next_room", "report"),
        ("lying", "estimate_pose", "leave_quietly"),
        ("sitting", "estimate_pose", "call_staff"),
        ("fallen", "estimate_pose", "emergency"),
        ("pose_lost", "estimate_pose", "bed_height_check"),
        ("occupied", "bed_height_check", "leave_quietly"),
        ("empty", "bed_height_check", "missing_alert"),
        ("left", "leave_quietly", "next_room"),
        ("called", "call_staff", "next_room"),
        ("alerted", "emergency", "next_room"),
        ("warned", "missing_alert", "next_room"),
        ("reported", "report", "done"),
    )
    ABORTABLE = ("listen", "next_room", "report")

    def setup(self) -> None:
        w, rng = self.world, self.rng
        self.patients = [h for h in w.people if h.patient and h.bed is not None]
        if not self.patients:
            raise InputError(f"world {w.name!r} has no patient with a bed", param="world")
        staff = [h for h in w.people if not h.patient]
        self.staff_xy = stand_near(w, (staff[0] if staff else self.patients[0]).pose[:2], 0.6)
        names, probs = zip(*CASES, strict=True)
        self.truth: list[tuple[str, bool]] = []  # (case, covered to the neck)
        for _ in self.patients:
            case = names[int(rng.choice(len(names), p=probs))]
            covered = case == "lying" and int(rng.integers(3)) == 2
            self.truth.append((case, covered))
        self.queue = list(range(len(self.patients)))
        self.calls: list[str] = []
        self.k = -1
        self.xy = self.staff_xy.copy()
        self.expected = ",".join(_EXPECT[c] for c, _ in self.truth)

    def request(self) -> str:
        return "CHARMIE, please check on the patients"

    def _call(self, name: str) -> str:
        self.calls.append(name)
        self.branch(name)
        return name

    def do_next_room(self) -> str:
        if not self.queue:
            return "all_checked"
        self.k = self.queue.pop(0)
        bed = self.world.place(self.patients[self.k].bed)
        return "entered" if self.go(bed.pose[:2]) else "abort"

    def do_estimate_pose(self) -> str:
        case, covered = self.truth[self.k]
        truth = None if case == "missing" else case
        posture = self.decide(lambda: self.see.posture(truth, covered))
        if posture is None:
            return "pose_lost"
        if posture == "standing":
            return "sitting"  # out of bed at night: summon help, no emergency
        return posture

    def do_bed_height_check(self) -> str:
        self.branch("bed_height_check")
        case, _ = self.truth[self.k]
        occupied = self.decide(lambda: self.see.bed_occupied(case != "missing"))
        return "occupied" if occupied else "empty"

    def do_leave_quietly(self) -> str:
        self._call("ok")
        return "left"

    def do_call_staff(self) -> str:
        self.say(f"{self.patients[self.k].name} needs help: please come to the room.")
        self._call("call_staff")
        return "called"

    def do_emergency(self) -> str:
        self.say(f"Emergency: {self.patients[self.k].name} has fallen!")
        self._call("emergency")
        return "alerted"

    def do_missing_alert(self) -> str:
        self.say(f"Warning: {self.patients[self.k].name} is not in bed and may be missing.")
        self._call("missing")
        return "warned"

    def do_report(self) -> str:
        if not self.go(self.staff_xy):
            return "abort"
        self.say("Patrol finished.")
        self.outcome = ",".join(self.calls)
        return "reported"

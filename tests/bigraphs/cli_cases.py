"""The contract cases of ``airis bigraph`` (see :mod:`tests.cli.contract`): the explore
command is the default; plan and verify's own flags (``--gantt``, ``--states``, ``--walk``,
``--goal``) are EXTRA_CASES with their command."""

from __future__ import annotations

from airis.bigraphs.parser import model_path
from tests.cli.contract import READ_ONLY, Case, FileInput

COMMAND = ["bigraph", "explore"]
POSITIONAL = ["intro"]
QUICK_ARGS: list[str] = []
SEEDED = False
TIMING_KEYS = ["states_per_s", "explore_s", "plan_s", "peak_memory_mb"]
FILE_FLAGS = {"": FileInput(".big", sample=model_path("intro"))}
#: integers only: a value typer cannot read as an integer is refused by typer itself
NUMBER_FLAGS = {"--max-states": ["nan", "inf", "1e300", "0", "-1", "100000000000"]}
OUTPUT_DIRS = ["--out"]
OUTPUT_FILES: dict[str, str] = {}

PLAN = ["bigraph", "plan"]
VERIFY = ["bigraph", "verify"]


def _output_file_cases(command: list[str], flag: str, extra: list[str]) -> list[Case]:
    name = f"{command[1]}-{flag.lstrip('-')}"
    return [
        Case(f"{name}-read-only", command=command, args=[*extra, flag, str(READ_ONLY / "x.png")],
             needles=[flag]),
        Case(f"{name}-is-a-folder", command=command, setup=lambda t: (t / "adir").mkdir(),
             args=[*extra, flag, "{tmp}/adir"], needles=[flag]),
        Case(f"{name}-in-a-file", command=command, files={"afile": b"x"},
             args=[*extra, flag, "{tmp}/afile/x.png"], needles=[flag]),
    ]  # fmt: skip


EXTRA_CASES = [
    Case("unknown-model", positional=["nosuchmodel"], needles=["nosuchmodel"]),
    Case("verify-empty-walk", command=VERIFY, args=["--walk", ""], needles=["--walk"]),
    Case("verify-comma-walk", command=VERIFY, args=["--walk", " , "], needles=["--walk"]),
    Case("verify-unknown-walk", command=VERIFY, args=["--walk", "f99"], needles=["f99"]),
    Case("verify-bad-sync", command=VERIFY, args=["--sync", "never"], needles=["--sync"]),
    Case("verify-max-time=-1", command=VERIFY, args=["--max-time=-1"], needles=["--max-time"]),
    Case("verify-binary-model", command=VERIFY, positional=["{tmp}/b.big"], args=["--walk", "f1"],
         files={"b.big": bytes(range(256))}, needles=["b.big"]),
    Case("plan-empty-goal", command=PLAN, args=["--goal", ""], needles=["--goal"]),
    Case("plan-bad-goal", command=PLAN, args=["--goal", "Nope.("], needles=["Nope.("]),
    Case("plan-bad-strategy", command=PLAN, args=["--strategy", "fastest"],
         needles=["--strategy", "first-n"]),
    Case("plan-n=0", command=PLAN, args=["--n", "0"], needles=["--n"]),
    Case("plan-l=-1", command=PLAN, args=["--l=-1"], needles=["--l"]),
    Case("plan-show=-1", command=PLAN, args=["--show=-1"], needles=["--show"]),
    Case("plan-max-states=0", command=PLAN, args=["--max-states", "0"], needles=["--max-states"]),
    Case("plan-empty-forbid", command=PLAN, args=["--forbid", ""], needles=["--forbid"]),
    Case("plan-unknown-forbid", command=PLAN, args=["--forbid", "Nope.("], needles=["Nope.("]),
    Case("plan-no-walk", command=PLAN, positional=["example2"],
         args=["--goal", "AT3.(B | B)", "--max-time", "1"], exit_code=1, needles=["no walk"]),
    Case("verify-model-error", command=VERIFY, positional=["example1"], args=["--walk", "f1,f2"],
         exit_code=1, needles=["c1 = false"]),
    Case("plan-goal-required", command=PLAN, positional=["example2"], needles=["--goal"]),
    Case("plan-out-read-only", command=PLAN, args=["--out", str(READ_ONLY / "run")],
         needles=["--out"]),
    Case("verify-out-is-a-file", command=VERIFY, files={"afile": b"x"},
         args=["--out", "{tmp}/afile"], needles=["--out"]),
    *_output_file_cases(PLAN, "--gantt", []),
    *_output_file_cases(VERIFY, "--gantt", []),
    *_output_file_cases(VERIFY, "--states", []),
]  # fmt: skip

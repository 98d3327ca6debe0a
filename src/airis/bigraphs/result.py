"""What one bigraph run produced: the JSON document ``--json`` prints, and the run folder
(``config.json``, ``result.json`` and the artifacts: the TTS as Graphviz DOT for explore,
the Gantt chart of the (first) walk for plan and verify, the states at each time ``d`` for
verify)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from airis.bigraphs.options import Options
from airis.bigraphs.tts import TTS, to_dot
from airis.bigraphs.verify import RequirementError, Verification
from airis.bigraphs.walks import Walk
from airis.core.system import write_run_dir


@dataclass
class Result:
    """The outcome of :func:`airis.bigraphs.pipeline.run`.

    Attributes:
        options: the options of the run.
        data: the JSON document (the keys of ``airis bigraph <command> --json``).
        tts: the explored tracking transition system.
        walks: plan: the walks found; verify: the verified walk.
        verification: verify: the four phases' outcome.
    """

    options: Options
    data: dict[str, Any]
    tts: TTS
    walks: list[Walk] = field(default_factory=list)
    verification: Verification | None = None

    def to_json(self) -> dict[str, Any]:
        """Exactly what ``--json`` prints."""
        return self.data

    @property
    def violations(self) -> list:
        """verify: the broken non-functional requirements (empty otherwise)."""
        return [] if self.verification is None else list(self.verification.violations)

    def requirement_error(self) -> RequirementError | None:
        """verify: the error the CLI exits 1 with when a requirement is broken."""
        v = self.violations
        return RequirementError(v) if v else None

    def plot_gantt(self, path: str | Path) -> Path | None:
        """The Gantt chart of the (first) walk (plan, verify); ``None`` without a walk."""
        if not self.walks:
            return None
        from airis.bigraphs.gantt import plot_gantt

        return plot_gantt(self.walks[0], self.tts, path)

    def plot_states(self, path: str | Path) -> Path | None:
        """verify: the scenario states at each time ``d`` (Table 18)."""
        if self.verification is None:
            return None
        from airis.bigraphs.gantt import plot_states

        return plot_states(self.verification.states_at_time, path)

    def artifacts(self, folder: Path) -> list[Path]:
        """Write the run's artifacts into ``folder``; returns their paths."""
        out: list[Path] = []
        if self.options.command == "explore":
            dot = folder / "tts.dot"
            dot.write_text(to_dot(self.tts), encoding="utf-8")
            out.append(dot)
        else:
            gantt = self.plot_gantt(folder / "gantt.png")
            if gantt is not None:
                out.append(gantt)
            states = self.plot_states(folder / "states.png")
            if states is not None:
                out.append(states)
        return out

    def write(self, run_dir: str | Path) -> list[Path]:
        """Write ``config.json``, ``result.json`` and the artifacts into ``run_dir``."""
        return write_run_dir(run_dir, config=self.options, result=self.data,
                             artifacts=self.artifacts)  # fmt: skip

"""The one progress display of the CLI, fed by the pipelines' ``progress(stage, done, total)``.

On a terminal it is a transient rich bar on stderr. Off a terminal (CI, a log file) it
prints nothing, or, with ``log_lines=True`` (``airis reproduce``), one line per stage
when it starts and when it ends, so a long run is never silent.
"""

from __future__ import annotations

import time
from types import TracebackType
from typing import Self

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn


def progress_bar(console: Console, *, quiet: bool = False) -> Progress:
    """A transient progress bar on ``console``; disabled when ``quiet`` or not a terminal."""
    return Progress(
        "[progress.description]{task.description}",
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=console,
        transient=True,
        disable=quiet or not console.is_terminal,
    )


class StageProgress:
    """A :data:`airis.core.system.Progress` callback that drives one bar per system.

    Use as a context manager and pass the object itself as the pipeline's ``progress``::

        with StageProgress("rrt", quiet=json_) as prog:
            result = pipeline.run(options, progress=prog)
    """

    def __init__(self, label: str, *, quiet: bool = False, log_lines: bool = False):
        self.label = label
        self.console = Console(stderr=True)
        self.log_lines = log_lines and not self.console.is_terminal
        self._bar = progress_bar(self.console, quiet=quiet)
        self._task = None
        self._stage: str | None = None
        self._t0 = self._t_stage = time.perf_counter()

    def __enter__(self) -> Self:
        self._bar.__enter__()
        self._task = self._bar.add_task(self.label, total=None)
        self._t0 = time.perf_counter()
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self._end_stage()
        self._bar.__exit__(exc_type, exc, tb)

    def _line(self, text: str) -> None:
        self.console.print(f"airis {self.label}: {text}", markup=False, highlight=False)

    def _end_stage(self) -> None:
        if self.log_lines and self._stage is not None:
            self._line(f"{self._stage} done in {time.perf_counter() - self._t_stage:.1f} s")
        self._stage = None

    def __call__(self, stage: str, done: int, total: int | None) -> None:
        if stage != self._stage:
            self._end_stage()
            self._stage = stage
            self._t_stage = time.perf_counter()
            if self.log_lines:
                self._line(f"{stage} ...")
        if self._task is not None:
            self._bar.update(
                self._task, description=f"{self.label} {stage}", completed=done, total=total
            )

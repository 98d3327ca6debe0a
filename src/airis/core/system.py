"""The system contract: the face every airis system shows, whatever its paper.

Each system package ``airis.<system>`` has

* ``options.py``: a frozen, validated ``Options`` dataclass (every paper choice named;
  invalid values raise :class:`~airis.errors.InputError` with ``param=`` the field);
* ``pipeline.py``: ``run(options, progress=None) -> Result``, the paper's steps top to
  bottom;
* ``result.py``: ``Result.to_json()`` (exactly what ``--json`` prints) and
  ``Result.write(run_dir)`` (``config.json``, ``result.json`` and the artifacts, through
  :func:`write_run_dir`);
* ``reproduce.py``: ``section(budget, executor, out, progress=None, **params) -> Section``,
  the system's part of ``airis reproduce``;

and one entry in :mod:`airis.systems`. Independent trials, candidates and sweeps go
through :mod:`airis.core.executor`.

This module holds the types the contract shares: :data:`Budget`, :data:`Progress`,
:class:`Section` and :func:`write_run_dir`.
"""

from __future__ import annotations

import dataclasses
import shutil
import tempfile
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from airis.core.report import Report
from airis.core.results import to_jsonable, write_json

#: ``quick``: the reduced reproduction (``airis reproduce``, minutes); ``full``: the papers'
#: scale (``airis reproduce --full``).
Budget = Literal["quick", "full"]
BUDGETS: tuple[str, ...] = ("quick", "full")

#: ``progress(stage, done, total)``: a pipeline's report of how far it is; ``total`` is
#: ``None`` when unknown. The CLI turns it into a progress bar (or log lines off a terminal).
Progress = Callable[[str, int, "int | None"], None]


def no_progress(stage: str, done: int, total: int | None) -> None:
    """The :data:`Progress` that reports nothing."""


@dataclass
class Section:
    """One system's part of the ``airis reproduce`` report.

    Attributes:
        system: registry name (``"placement"``).
        title: the heading (paper number and system).
        budget: ``quick`` or ``full``.
        reduced: what the quick budget reduces against the paper (empty for ``full``).
        body: the report blocks (tables, notes, plots) of this section.
        summary: what goes into ``results.json`` under ``system``.
        error: the error line when the system failed; the report shows it in red.
        elapsed_s: wall time of the section [s].
    """

    system: str
    title: str
    budget: str = "quick"
    reduced: list[str] = field(default_factory=list)
    body: Report = field(default_factory=lambda: Report(""))
    summary: dict[str, Any] = field(default_factory=dict)
    error: str | None = None
    elapsed_s: float = 0.0


def options_json(options: Any) -> dict[str, Any]:
    """``config.json`` content of an ``Options`` dataclass (nested values converted)."""
    if dataclasses.is_dataclass(options) and not isinstance(options, type):
        return to_jsonable(options)
    return to_jsonable(dict(options))


def write_run_dir(
    run_dir: str | Path,
    *,
    config: Mapping[str, Any] | Any,
    result: Mapping[str, Any],
    artifacts: Callable[[Path], list[Path]] | None = None,
) -> list[Path]:
    """Write a run folder: ``config.json``, ``result.json`` and the artifacts.

    Everything is written into a hidden staging folder inside ``run_dir`` first and moved
    into place (file by file, so an existing folder keeps other files) only when all of it
    succeeded: a failing run leaves nothing half-written (and no ``run_dir`` it created).

    Args:
        run_dir: the run folder (created if missing).
        config: the options used (a dataclass or a mapping).
        result: the result JSON (``Result.to_json()``).
        artifacts: writes the system's files into the folder it is given and returns
            their paths (plots, CSV programs, trajectories).

    Returns:
        The paths written, in ``run_dir``.
    """
    run_dir = Path(run_dir)
    created = not run_dir.exists()
    run_dir.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=".airis-stage-", dir=run_dir))
    try:
        write_json(stage / "config.json", options_json(config))
        write_json(stage / "result.json", result)
        if artifacts is not None:
            artifacts(stage)
        written = []
        for src in sorted(stage.rglob("*")):
            if src.is_file():
                dst = run_dir / src.relative_to(stage)
                dst.parent.mkdir(parents=True, exist_ok=True)
                src.replace(dst)
                written.append(dst)
        return written
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        if created:
            shutil.rmtree(run_dir, ignore_errors=True)
        raise
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def render_section(report: Report, section: Section) -> None:
    """Append ``section`` to ``report``: heading, the quick budget's reductions, the body,
    or the error in red when the system failed."""
    report.heading(section.title)
    status = "failed" if section.error else "ok"
    report.paragraph(
        f"budget: {section.budget} · {section.elapsed_s:.1f} s · {status}",
    )
    if section.reduced:
        report.paragraph(
            "Reduced against the paper (run airis reproduce --full for the paper's scale): "
            + "; ".join(section.reduced),
            note=True,
        )
    if section.error:
        report.error(section.error)
    report.blocks.extend(section.body.blocks)

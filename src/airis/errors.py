"""The airis exception hierarchy.

Every error a user can cause (bad file, bad option, infeasible task) derives from
:class:`AirisError`. The CLI turns an ``AirisError`` into one line on stderr and a
non-zero exit code; any other exception is a bug and keeps its traceback.
"""

from __future__ import annotations

from pathlib import Path


class AirisError(Exception):
    """Root of all airis errors. ``exit_code`` is what the CLI exits with."""

    exit_code: int = 1


class InputError(AirisError):
    """Malformed user input (file contents, option values). CLI exit code 2.

    Args:
        message: what is wrong, in short lowercase words.
        path: the offending file, if any.
        line: 1-based line number in ``path``, if known.
        param: the offending parameter (an ``Options`` field name such as ``"seed"``);
            the CLI shows it as its flag (``--seed``).
    """

    exit_code = 2

    def __init__(
        self,
        message: str,
        path: str | Path | None = None,
        line: int | None = None,
        *,
        param: str | None = None,
    ):
        self.message = message
        self.path = None if path is None else Path(path)
        self.line = line
        self.param = param
        where = ""
        if self.path is not None:
            where = f"{self.path}"
            if line is not None:
                where += f":{line}"
            where += ": "
        if param is not None:
            where += f"{param}: "
        super().__init__(f"{where}{message}")

    def for_flag(self, flag: str) -> str:
        """The message with the parameter shown as the CLI flag ``flag``."""
        where = (
            ""
            if self.path is None
            else f"{self.path}" + (f":{self.line}" if self.line is not None else "") + ": "
        )
        return f"{where}{flag}: {self.message}"


class RobotModelError(AirisError):
    """A robot model cannot be built or does not fit the requested use."""


class InfeasibleError(AirisError):
    """The task cannot be done (unreachable target, no valid placement, ...).

    Args:
        message: the reason.
        reason: a short machine-readable reason key (e.g. ``"reach"``).
    """

    exit_code = 1

    def __init__(self, message: str, reason: str | None = None):
        self.reason = reason
        super().__init__(message)

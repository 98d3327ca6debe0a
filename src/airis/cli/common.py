"""What every ``airis`` command shares: the common options, their checks, error handling
and output.

The shared options mean the same everywhere:

* ``--json``: print only the result JSON on stdout (``Result.to_json()``);
* ``--out DIR``: a run folder with ``config.json``, ``result.json`` and the artifacts;
* ``--plot DIR``: the system's PNGs in DIR; a path ending in ``.png`` writes the one main
  figure there;
* ``--seed N``: N >= 0;
* ``--workers/--executor/--address``: where independent candidates and trials run.

Every output path is checked before any work starts (:func:`check_out_dir`,
:func:`check_plot`, :func:`check_output_file`), so a run never fails at its end for want
of a writable folder. :func:`handle_errors` turns an :class:`~airis.errors.AirisError`
into one ``error: ...`` line on stderr and its exit code, showing a parameter named by the
library as its flag.
"""

from __future__ import annotations

import stat
import tempfile
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from enum import StrEnum
from functools import wraps
from pathlib import Path
from typing import Annotated, Any

import typer

from airis.errors import AirisError, InputError


class ExecutorKind(StrEnum):
    local = "local"
    ray = "ray"
    inprocess = "inprocess"


JsonOpt = Annotated[bool, typer.Option("--json", help="print only the result JSON on stdout")]
OutOpt = Annotated[
    Path | None,
    typer.Option("--out", help="run folder: config.json, result.json and the artifacts"),
]
PlotOpt = Annotated[
    Path | None,
    typer.Option("--plot", help="folder for the PNG figures (a path ending in .png: the main one)"),
]
SeedOpt = Annotated[int, typer.Option("--seed", help="random seed (>= 0)")]
WorkersOpt = Annotated[
    int | None, typer.Option("--workers", help="local worker processes; all cores when not given")
]
ExecutorOpt = Annotated[
    ExecutorKind, typer.Option("--executor", help="where to run candidates: local, ray, inprocess")
]
AddressOpt = Annotated[
    str | None, typer.Option("--address", help="Ray cluster address (with --executor ray)")
]


def flag_name(param: str) -> str:
    """The CLI flag of a library parameter name: ``max_samples`` → ``--max-samples``."""
    return param if param.startswith("-") else "--" + param.replace("_", "-")


def error_line(exc: AirisError, flags: Mapping[str, str] | None = None) -> str:
    """The one-line message of ``exc``, a named parameter shown as its flag."""
    if isinstance(exc, InputError) and exc.param is not None:
        flag = (flags or {}).get(exc.param, flag_name(exc.param))
        return exc.for_flag(flag)
    return str(exc)


def handle_errors(fn: Callable | None = None, *, flags: Mapping[str, str] | None = None):
    """Decorator: an AirisError becomes ``error: <message>`` on stderr and its exit code.

    Args:
        flags: parameter name → flag, where the flag is not ``--`` + the name with dashes.
    """

    def deco(f: Callable) -> Callable:
        @wraps(f)
        def wrapper(*args, **kwargs):
            try:
                return f(*args, **kwargs)
            except AirisError as exc:
                typer.echo(f"error: {error_line(exc, flags)}", err=True)
                raise typer.Exit(exc.exit_code) from None

        return wrapper

    return deco(fn) if fn is not None else deco


# ----- output paths ------------------------------------------------------------------------


def _kind(path: Path, flag: str) -> str:
    """``missing``, ``dir`` or ``file`` (anything else that exists), without a traceback
    on a path we may not look into."""
    try:
        st = path.stat()
    except FileNotFoundError:
        return "missing"
    except NotADirectoryError:
        raise InputError(f"{flag}: a part of the path is a file, not a folder", path=path) from None
    except OSError as exc:
        raise InputError(f"{flag}: cannot access ({exc.strerror or exc})", path=path) from None
    return "dir" if stat.S_ISDIR(st.st_mode) else "file"


def _writable_dir(folder: Path, flag: str, target: Path) -> None:
    """The nearest existing ancestor of ``folder`` must be a folder we can create files in."""
    probe = folder
    while _kind(probe, flag) == "missing":
        if probe.parent == probe:
            break
        probe = probe.parent
    if _kind(probe, flag) != "dir":
        raise InputError(f"{flag}: {probe} is a file, not a folder", path=target)
    try:  # a real probe: os.access is wrong for root and for read-only mounts
        with tempfile.TemporaryFile(dir=probe):
            pass
    except OSError as exc:
        raise InputError(
            f"{flag}: cannot write in {probe} ({exc.strerror or exc})", path=target
        ) from None


def check_out_dir(path: Path | None, flag: str = "--out") -> Path | None:
    """A run folder: missing (it will be created) or an existing writable folder."""
    if path is None:
        return None
    if _kind(path, flag) == "file":
        raise InputError(f"{flag} must be a folder, not a file", path=path)
    _writable_dir(path, flag, path)
    return path


def check_output_file(
    path: Path | None, flag: str, *, suffixes: tuple[str, ...] = ()
) -> Path | None:
    """An output file: not a folder, in a folder we can write (created if missing)."""
    if path is None:
        return None
    if _kind(path, flag) == "dir":
        raise InputError(f"{flag} must be a file, not a folder", path=path)
    if suffixes and path.suffix.lower() not in suffixes:
        raise InputError(f"{flag} must end in {' or '.join(suffixes)}", path=path)
    _writable_dir(path.parent, flag, path)
    return path


#: image suffixes ``--plot`` refuses (it writes PNG only)
_OTHER_IMAGES = (".jpg", ".jpeg", ".svg", ".pdf", ".gif", ".bmp", ".tif", ".tiff", ".eps", ".webp")


@dataclass(frozen=True)
class PlotTarget:
    """Where ``--plot`` writes: a folder for all figures, or one PNG for the main one."""

    path: Path

    @property
    def single(self) -> bool:
        from airis.core.plotting import single_figure

        return single_figure(self.path)

    def file(self, name: str) -> Path:
        """The path of figure ``name`` (``"heatmap.png"``); the single file if one was given."""
        return self.path if self.single else self.path / name


def check_plot(path: Path | None, flag: str = "--plot") -> PlotTarget | None:
    """``--plot``: a folder (created if missing) or a path ending in ``.png``."""
    if path is None:
        return None
    if path.suffix.lower() in _OTHER_IMAGES:
        raise InputError(f"{flag} writes PNG figures: give a folder or a .png file", path=path)
    target = PlotTarget(path)
    if target.single:
        check_output_file(path, flag)
    else:
        check_out_dir(path, flag)
    return target


# ----- output ------------------------------------------------------------------------------


def emit_json(data: Any) -> None:
    """Print ``data`` as the JSON document on stdout (nothing else goes to stdout)."""
    from airis.core.results import dumps

    typer.echo(dumps(data))


def check_positive_workers(workers: int | None) -> int | None:
    """``--workers``: None (all cores) or >= 1."""
    if workers is not None and workers < 1:
        raise InputError(f"--workers must be >= 1, got {workers}")
    return workers


def executor_for(kind: ExecutorKind | str, workers: int | None, address: str | None):
    """The core executor named by ``--executor/--workers/--address`` (checked first)."""
    from airis.core.executor import make_executor

    check_positive_workers(workers)
    if address is not None and str(kind) != "ray":
        raise InputError("--address needs --executor ray")
    if workers not in (None, 1) and str(kind) == "inprocess":
        raise InputError("--workers needs --executor local or ray (inprocess runs one at a time)")
    return make_executor(str(kind), workers=workers, address=address)


__all__ = [
    "AddressOpt",
    "ExecutorKind",
    "ExecutorOpt",
    "JsonOpt",
    "OutOpt",
    "PlotOpt",
    "PlotTarget",
    "SeedOpt",
    "WorkersOpt",
    "check_out_dir",
    "check_output_file",
    "check_plot",
    "check_positive_workers",
    "emit_json",
    "error_line",
    "executor_for",
    "flag_name",
    "handle_errors",
]

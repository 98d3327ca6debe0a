"""The ``airis`` command line: one Typer app, one sub-command per registered system.

The commands come from the registry (:mod:`airis.systems`): each done system names its
CLI module, which defines ``command`` (one command) or ``app`` (a group of commands).
Heavy imports happen inside the commands so ``airis --help`` starts fast. Any
:class:`airis.AirisError` becomes one line on stderr and its exit code (1 infeasible,
2 bad input); other exceptions are bugs and keep their traceback.
"""

from __future__ import annotations

import importlib
import sys
from typing import Annotated

import typer
from typer.core import TyperGroup

from airis import __version__
from airis.cli.common import handle_errors
from airis.systems import SYSTEMS, registered


def _epilog() -> str:
    lines = ["Systems (paper, command, status):"]
    for s in SYSTEMS:
        cmd = f"airis {s.command}" if s.command else "-"
        lines.append(f"  {s.paper}  {cmd:<26} {s.status:<8} {s.title}")
    return "\n\n".join(["\b\n" + "\n".join(lines)])


class _OneLineErrors(TyperGroup):
    """The root command group: a usage error (unknown flag, bad choice, a word where a
    number is expected) is one ``error: ...`` line and exit 2, like every airis error,
    instead of click's three-line usage block."""

    def main(self, *args, standalone_mode: bool = True, **kwargs):
        if not standalone_mode:
            return super().main(*args, standalone_mode=False, **kwargs)
        try:
            rv = super().main(*args, standalone_mode=False, **kwargs)
        except typer.Abort:
            typer.echo("error: aborted", err=True)
            sys.exit(1)
        except typer.TyperException as exc:  # click's ClickException and UsageError
            message = exc.format_message() if hasattr(exc, "format_message") else str(exc)
            if type(exc).__name__ == "NoArgsIsHelpError":  # a bare group: show its help
                typer.echo(message)
                sys.exit(0)
            typer.echo(f"error: {' '.join(message.split())}", err=True)
            sys.exit(getattr(exc, "exit_code", 2))
        sys.exit(rv if isinstance(rv, int) else 0)


app = typer.Typer(
    name="airis",
    cls=_OneLineErrors,
    help="Industrial robotics and intelligent systems: run and reproduce the book's methods.",
    epilog=_epilog(),
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"airis {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool,
        typer.Option(
            "--version", callback=_version, is_eager=True, help="print the version and exit"
        ),
    ] = False,
) -> None:
    """Industrial robotics and intelligent systems: run and reproduce the book's methods."""


def _register() -> None:
    for info in registered():
        mod = importlib.import_module(f"airis.cli.{info.cli_module}")
        sub = getattr(mod, "app", None)
        if isinstance(sub, typer.Typer):
            app.add_typer(sub, name=info.command)
            continue
        fn = mod.command
        flags = getattr(mod, "FLAGS", None)
        app.command(info.command, help=mod.__doc__)(handle_errors(fn, flags=flags))
    from airis.cli import reproduce

    app.command("reproduce", help=reproduce.__doc__)(
        handle_errors(reproduce.reproduce, flags=reproduce.FLAGS)
    )


_register()


def main() -> None:
    """Console-script entry point."""
    from airis.core.executor import tune_malloc

    tune_malloc()  # in-process evaluation benefits as much as the workers do
    app(prog_name="airis")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

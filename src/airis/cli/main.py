"""The ``airis`` command line: one Typer app, one sub-command per system.

Heavy imports happen inside the commands so ``airis --help`` starts fast. Any
:class:`airis.AirisError` becomes one line on stderr and its exit code (1 infeasible,
2 bad input); other exceptions are bugs and keep their traceback.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from functools import wraps

import typer

from airis.errors import AirisError

app = typer.Typer(
    name="airis",
    help="Industrial robotics and intelligent systems: run and reproduce the book's methods.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


def handle_errors(fn: Callable) -> Callable:
    """Decorator: AirisError → ``error: <message>`` on stderr and exit with its code."""

    @wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except AirisError as exc:
            typer.echo(f"error: {exc}", err=True)
            raise typer.Exit(exc.exit_code) from None

    return wrapper


def _register() -> None:
    from airis.cli import bigraph, mobile_manipulator, paint, placement, reproduce, rrt

    app.command("placement", help=placement.__doc__)(handle_errors(placement.placement))
    app.command("mobile-manipulator", help=mobile_manipulator.__doc__)(
        handle_errors(mobile_manipulator.mobile_manipulator)
    )
    app.command("rrt", help=rrt.__doc__)(handle_errors(rrt.rrt))
    app.command("paint", help=paint.__doc__)(handle_errors(paint.paint))
    app.add_typer(bigraph.app, name="bigraph")
    app.command("reproduce", help=reproduce.__doc__)(handle_errors(reproduce.reproduce))


_register()


def main() -> None:
    """Console-script entry point."""
    from airis.core.executor import tune_malloc

    tune_malloc()  # in-process evaluation benefits as much as the workers do
    app(prog_name="airis")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

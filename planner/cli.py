"""The ``sensorless`` command line.

Each group of sub-commands lives in :mod:`planner.commands` and registers
itself on the shared Typer app through a ``register(app)`` function. Heavy
imports happen inside the commands, so ``sensorless --help`` stays fast.

Exit codes: 0 success, 1 no plan / verification found a violation,
2 bad input (one line on stderr naming the file, field and reason).
"""
from __future__ import annotations

import importlib
import os
import sys

import typer

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="Sensorless manipulation by pushing: guaranteed primitives and plans.")

_COMMAND_MODULES = ("sketch", "plan", "verify")

for _name in _COMMAND_MODULES:
    try:
        _mod = importlib.import_module(f"planner.commands.{_name}")
    except ModuleNotFoundError as exc:  # a command group not yet present in this build
        if exc.name != f"planner.commands.{_name}":
            raise
        continue
    _mod.register(app)


def main(argv=None) -> int:
    """Console entry point: run the app, turning bad input into one line and exit code 2."""
    from primitives.errors import InputError

    # the command line draws to files only: matplotlib's file backend unless the user chose one
    os.environ.setdefault("MPLBACKEND", "Agg")

    try:
        rv = app(args=argv, standalone_mode=False)
        if isinstance(rv, int) and not isinstance(rv, bool):  # typer.Exit(code) is returned, not raised
            return rv
    except InputError as exc:
        typer.echo(f"error: {exc}", err=True)
        return 2
    except typer.Exit as exc:
        return exc.exit_code
    except SystemExit as exc:  # pragma: no cover - raised by click for --help etc.
        return int(exc.code or 0)
    except Exception as exc:  # click usage errors and friends
        import click

        try:  # recent typer vendors its own copy of click
            from typer._click import exceptions as _typer_click_exc
        except ImportError:  # pragma: no cover
            _typer_click_exc = click.exceptions
        if isinstance(exc, (click.exceptions.ClickException, _typer_click_exc.ClickException)):
            exc.show()
            return 2
        if isinstance(exc, (click.exceptions.Abort, _typer_click_exc.Abort)):
            return 1
        raise
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

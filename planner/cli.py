"""The ``sensorless`` command line.

Each group of sub-commands lives in :mod:`planner.commands` and registers
itself on the shared Typer app through a ``register(app)`` function. Heavy
imports happen inside the commands, so ``sensorless --help`` stays fast.

Exit codes
----------
======  =====================================================================
``0``   success
``1``   no plan within the limits, or ``verify`` found a violation
``2``   bad input: one line on stderr naming the file, the field and the reason
        (also a usage error, an unwritable output path, a resource limit of
        :mod:`planner.limits`)
``3``   internal failure: one line on stderr; ``--debug`` prints the traceback
``130`` interrupted (Ctrl-C)
======  =====================================================================

``--debug`` may stand anywhere before a ``--``; it also lets warnings through
(they are silenced otherwise).
"""
from __future__ import annotations

import importlib
import sys

import typer

__all__ = ["app", "main", "EXIT_OK", "EXIT_FAILED", "EXIT_INPUT", "EXIT_INTERNAL", "EXIT_INTERRUPTED"]

EXIT_OK = 0
EXIT_FAILED = 1
EXIT_INPUT = 2
EXIT_INTERNAL = 3
EXIT_INTERRUPTED = 130

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  rich_markup_mode=None,
                  help="Sensorless manipulation by pushing: guaranteed primitives and plans. "
                       "Exit codes: 0 success, 1 no plan or a violation, 2 bad input, 3 internal failure.")


def _version(value: bool):
    if value:
        from importlib.metadata import PackageNotFoundError, version

        try:
            v = version("sensorless")
        except PackageNotFoundError:  # pragma: no cover - running from a source tree
            v = "unknown"
        typer.echo(f"sensorless {v}")
        raise typer.Exit(0)


@app.callback()
def _root(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                 help="print the version and exit"),
    debug: bool = typer.Option(False, "--debug", help="print the traceback of an internal failure, and warnings"),
):
    """Sensorless manipulation by pushing: guaranteed primitives and plans."""


_COMMAND_MODULES = ("sketch", "plan", "verify")

for _name in _COMMAND_MODULES:
    try:
        _mod = importlib.import_module(f"planner.commands.{_name}")
    except ModuleNotFoundError as exc:  # a command group not yet present in this build
        if exc.name != f"planner.commands.{_name}":
            raise
        continue
    _mod.register(app)


def _classes(name: str) -> tuple[type, ...]:
    """Exception class ``name`` from click and from the copy of click that recent typer vendors."""
    out = []
    for modname in ("click.exceptions", "typer._click.exceptions", "typer.exceptions", "typer"):
        try:
            mod = importlib.import_module(modname)
        except ImportError:
            continue
        cls = getattr(mod, name, None)
        if isinstance(cls, type) and issubclass(cls, BaseException) and cls not in out:
            out.append(cls)
    return tuple(out)


def _err(line: str) -> None:
    try:
        sys.stderr.write(line.rstrip("\n").replace("\n", " ") + "\n")
        sys.stderr.flush()
    except (OSError, ValueError):  # pragma: no cover - stderr closed
        pass


def _usage_line(exc) -> str:
    ctx = getattr(exc, "ctx", None)
    cmd = ctx.command_path if ctx is not None else "sensorless"
    msg = exc.format_message() if hasattr(exc, "format_message") else str(exc)
    msg = " ".join(msg.split())
    return f"error: {msg} (see '{cmd} --help')"


def _split_debug(argv: list[str]) -> tuple[list[str], bool]:
    """Remove ``--debug`` from anywhere before ``--``."""
    if "--" in argv:
        i = argv.index("--")
        head, tail = argv[:i], argv[i:]
    else:
        head, tail = argv, []
    debug = "--debug" in head
    return [a for a in head if a != "--debug"] + tail, debug


def _run(argv: list[str]) -> int:
    rv = app(args=argv, standalone_mode=False, prog_name="sensorless")
    if isinstance(rv, int) and not isinstance(rv, bool):  # typer.Exit(code) is returned, not raised
        return rv
    return EXIT_OK


def main(argv=None) -> int:
    """Console entry point: run the app; bad input is one line and exit 2, an internal failure one line and exit 3.

    Examples
    --------
    A missing file is bad input: one line on stderr
    (``error: no/such/file.toml: (file): no such file``) and exit code 2.

    >>> main(["validate", "no/such/file.toml"])
    2
    """
    import os
    import warnings

    from primitives.errors import InputError

    # the command line draws to files only: matplotlib's file backend unless the user chose one
    os.environ.setdefault("MPLBACKEND", "Agg")
    argv, debug = _split_debug(list(sys.argv[1:] if argv is None else argv))
    click_exc = _classes("ClickException")
    aborts = _classes("Abort")
    exits = _classes("Exit")
    with warnings.catch_warnings():
        if not debug:
            warnings.simplefilter("ignore")
        try:
            return _run(argv)
        except InputError as exc:
            _err(f"error: {exc}")
            return EXIT_INPUT
        except SystemExit as exc:  # the commands end with SystemExit(code); click for --help
            code = exc.code
            return code if isinstance(code, int) else (EXIT_OK if code is None else EXIT_INPUT)
        except KeyboardInterrupt:
            _err("interrupted")
            return EXIT_INTERRUPTED
        except BrokenPipeError:  # the reader went away (e.g. piped into head)
            return EXIT_FAILED
        except Exception as exc:
            if exits and isinstance(exc, exits):
                return int(getattr(exc, "exit_code", 0) or 0)
            if click_exc and isinstance(exc, click_exc):
                _err(_usage_line(exc))
                return EXIT_INPUT
            if aborts and isinstance(exc, aborts):
                _err("interrupted")
                return EXIT_INTERRUPTED
            return _internal(exc, debug)


def _internal(exc: BaseException, debug: bool) -> int:
    if debug:
        import traceback

        traceback.print_exception(type(exc), exc, exc.__traceback__, file=sys.stderr)
    what = "out of memory" if isinstance(exc, MemoryError) else f"{type(exc).__name__}: {exc}"
    what = " ".join(str(what).split())
    if len(what) > 300:
        what = what[:297] + "..."
    hint = "" if debug else " (run with --debug for the traceback)"
    _err(f"internal error: {what}{hint}")
    return EXIT_INTERNAL


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

"""The ``serialdyn`` command. Each subcommand lives in ``serialdyn.commands.<name>`` and exposes
``register(subparsers)``, which adds its parser and sets ``func(args) -> int``.

No input ends in a traceback: user errors print ``serialdyn COMMAND: error: ...`` (exit 2), Ctrl-C
and SIGTERM print ``interrupted; DIR unchanged`` (exit 130 and 143), and an unexpected exception a
short message; ``--debug`` (anywhere before ``--``) or ``SERIALDYN_DEBUG=1`` shows its traceback.
"""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys
import threading
import warnings

from serialdyn import __version__

COMMANDS = ("ttr", "invdyn", "check", "weld", "symbolic", "opcount", "report", "track", "sweep")

DEBUG_ENV = "SERIALDYN_DEBUG"


class CommandError(Exception):
    """A user error: printed as ``serialdyn: error: ...`` with exit status 2, never a traceback."""


class _Terminated(BaseException):
    """SIGTERM (or SIGHUP), raised where the program is, as Ctrl-C raises KeyboardInterrupt."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def build_parser(commands: tuple[str, ...] = COMMANDS) -> argparse.ArgumentParser:
    """The parser with the subcommands ``commands`` registered (each imports its module)."""
    parser = argparse.ArgumentParser(
        prog="serialdyn",
        description="Kinematics and dynamics of serial robots by the recursive matrix method.",
    )
    parser.add_argument("--version", action="version", version=f"serialdyn {__version__}")
    parser.add_argument("--quiet", action="store_true",
                        help="no progress bars or wait messages (they show only on a terminal anyway)")
    parser.add_argument("--debug", action="store_true",
                        help="show the traceback of an unexpected error (may also follow the command)")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in commands:
        importlib.import_module(f"serialdyn.commands.{name}").register(sub)
    return parser


def _split_debug(argv: list[str]) -> tuple[list[str], bool]:
    end = argv.index("--") if "--" in argv else len(argv)
    debug = "--debug" in argv[:end]
    return [a for i, a in enumerate(argv) if i >= end or a != "--debug"], debug


def _raise_terminated(signum, _frame):
    raise _Terminated(signum)


def _out_note(args: argparse.Namespace | None) -> str:
    from serialdyn.io.output import was_replaced

    out = getattr(args, "out", None)
    if out is None or str(out) == "":
        return "interrupted"
    if was_replaced(out):
        return f"interrupted; {out} already holds the new result"
    return f"interrupted; {out} unchanged"


def _unexpected(exc: BaseException) -> tuple[str, int]:
    """A short message and exit status for an exception no command turned into an error."""
    from serialdyn.io import DescriptionError
    from serialdyn.io.output import OutputError
    from serialdyn.model import ModelError
    from serialdyn.resources import ResourceError

    if isinstance(exc, (DescriptionError, ModelError, OutputError, ResourceError)):
        return f"error: {exc}", 2
    if isinstance(exc, MemoryError):
        return ("error: out of memory; reduce the number of samples (--samples, --rate, a faster seam "
                "speed or a shorter seam)"), 1
    if isinstance(exc, RecursionError):
        return "error: the input is nested or chained too deeply to process (Python recursion limit)", 1
    if isinstance(exc, FloatingPointError):
        return f"error: a non-finite value arose ({exc}); check the input values for extremes", 1
    if isinstance(exc, OSError):
        name = exc.filename if getattr(exc, "filename", None) else ""
        return f"error: {name + ': ' if name else ''}{exc.strerror or exc}", 1
    return f"internal error: {type(exc).__name__}: {exc}"[:500] + " (run again with --debug for the traceback)", 1


KNOWN_WARNINGS = {
    "Creating legend with loc=\"best\" can be slow": "matplotlib took long to place a legend on a long "
    "series; the figure is complete",
}
"""Warnings of the libraries serialdyn uses that users meet, and what they mean for the results."""


def _show_warning(prog: str):
    """A ``warnings.showwarning`` on one line: serialdyn's own notes as they are, a library's warning
    with the library's name and what it means for the results."""

    def show(message, category, filename, lineno, file=None, line=None):
        from serialdyn.io.errors import DescriptionWarning

        if issubclass(category, DescriptionWarning):
            print(f"{prog}: note: {message}", file=file or sys.stderr)
            return
        text = str(message)
        source = filename.replace("\\", "/").split("/site-packages/")[-1].split("/")[0]
        meaning = next((m for k, m in KNOWN_WARNINGS.items() if k in text), None)
        note = meaning or "reported by a library serialdyn uses; the results are computed all the same"
        print(f"{prog}: note: {source} warns: {text} ({note})", file=file or sys.stderr)

    return show


def main(argv: list[str] | None = None) -> int:
    """Run the command line ``argv`` (default ``sys.argv[1:]``); returns the exit status."""
    with warnings.catch_warnings():
        from serialdyn.io.errors import DescriptionWarning

        warnings.simplefilter("always", DescriptionWarning)
        # An overflow inside NumPy says nothing a user can act on: every result is checked for
        # non-finite values (serialdyn.finite.guard), whose error names the inputs at fault.
        warnings.filterwarnings("ignore", r"(overflow|invalid value|divide by zero) encountered", RuntimeWarning)
        first = next((a for a in (sys.argv[1:] if argv is None else argv) if not a.startswith("-")), "")
        warnings.showwarning = _show_warning(f"serialdyn {first}" if first in COMMANDS else "serialdyn")
        return _main(argv)


def _main(argv: list[str] | None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    argv, debug = _split_debug(argv)
    debug = debug or os.environ.get(DEBUG_ENV, "") not in ("", "0")
    handlers = {}
    if threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGTERM, getattr(signal, "SIGHUP", None)):
            if sig is not None:
                handlers[sig] = signal.signal(sig, _raise_terminated)
    args = None
    prog = "serialdyn"
    try:
        # Naming a command imports that command's module alone; anything else (help, a typo) needs all.
        first = next((a for a in argv if not a.startswith("-")), None)
        parser = build_parser((first,) if first in COMMANDS else COMMANDS)
        args = parser.parse_args(argv)
        prog = f"serialdyn {args.command}"
        if args.quiet:
            from serialdyn.progress import set_quiet

            set_quiet()
        return int(args.func(args) or 0)
    except CommandError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{prog}: {_out_note(args)}", file=sys.stderr)
        return 130
    except _Terminated as exc:
        print(f"{prog}: {_out_note(args)}", file=sys.stderr)
        return 128 + exc.signum
    except BrokenPipeError:
        # The reader of stdout went away (``| head``): stop quietly, as the Unix tools do.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141
    except SystemExit:
        raise
    except Exception as exc:
        if debug:
            raise
        message, status = _unexpected(exc)
        print(f"{prog}: {message}", file=sys.stderr)
        return status
    finally:
        for sig, old in handlers.items():
            signal.signal(sig, old)


if __name__ == "__main__":
    sys.exit(main())

"""The ``serialdyn`` command. Each subcommand lives in ``serialdyn.commands.<name>`` and exposes
``register(subparsers)``, which adds its parser and sets ``func(args) -> int``."""

from __future__ import annotations

import argparse
import importlib
import sys
import warnings

from serialdyn import __version__

COMMANDS = ("ttr", "invdyn", "check", "weld", "symbolic", "opcount", "report", "track", "sweep")


class CommandError(Exception):
    """A user error: printed as ``serialdyn: error: ...`` with exit status 2, never a traceback."""


def build_parser(commands: tuple[str, ...] = COMMANDS) -> argparse.ArgumentParser:
    """The parser with the subcommands ``commands`` registered (each imports its module)."""
    parser = argparse.ArgumentParser(
        prog="serialdyn",
        description="Kinematics and dynamics of serial robots by the recursive matrix method.",
    )
    parser.add_argument("--version", action="version", version=f"serialdyn {__version__}")
    parser.add_argument("--quiet", action="store_true",
                        help="no progress bars or wait messages (they show only on a terminal anyway)")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in commands:
        importlib.import_module(f"serialdyn.commands.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    # Naming a command imports that command's module alone; anything else (help, a typo) needs all.
    first = next((a for a in argv if not a.startswith("-")), None)
    parser = build_parser((first,) if first in COMMANDS else COMMANDS)
    args = parser.parse_args(argv)
    if args.quiet:
        from serialdyn.progress import set_quiet

        set_quiet()
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _explained(args.command)
            return int(args.func(args) or 0)
    except CommandError as exc:
        print(f"serialdyn {args.command}: error: {exc}", file=sys.stderr)
        return 2


KNOWN_WARNINGS = {
    "Creating legend with loc=\"best\" can be slow": "matplotlib took long to place a legend on a long "
    "series; the figure is complete",
}
"""Warnings of the libraries serialdyn uses that users meet, and what they mean for the results."""


def _explained(command: str):
    """A ``warnings.showwarning`` that says which library warned and what it means, on one line."""

    def show(message, category, filename, lineno, file=None, line=None) -> None:
        text = str(message)
        source = filename.replace("\\", "/").split("/site-packages/")[-1].split("/")[0]
        meaning = next((m for k, m in KNOWN_WARNINGS.items() if k in text), None)
        note = meaning or "reported by a library serialdyn uses; the results are computed all the same"
        print(f"serialdyn {command}: note: {source} warns: {text} ({note})", file=file or sys.stderr)

    return show


if __name__ == "__main__":
    sys.exit(main())

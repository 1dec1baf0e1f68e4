"""The ``serialdyn`` command. Each subcommand lives in ``serialdyn.commands.<name>`` and exposes
``register(subparsers)``, which adds its parser and sets ``func(args) -> int``."""

from __future__ import annotations

import argparse
import importlib
import sys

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
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in commands:
        importlib.import_module(f"serialdyn.commands.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    # Naming a command imports that command's module alone; anything else (help, a typo) needs all.
    parser = build_parser((argv[0],) if argv and argv[0] in COMMANDS else COMMANDS)
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except CommandError as exc:
        print(f"serialdyn {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())

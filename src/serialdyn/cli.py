"""The ``serialdyn`` command. Each subcommand lives in ``serialdyn.commands.<name>`` and exposes
``register(subparsers)``, which adds its parser and sets ``func(args) -> int``."""

from __future__ import annotations

import argparse
import importlib
import sys

from serialdyn import __version__

COMMANDS = ("ttr", "invdyn", "check", "weld", "symbolic", "opcount")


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
        return int(args.func(args) or 0)
    except CommandError as exc:
        print(f"serialdyn {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())

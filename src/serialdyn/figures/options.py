"""The command-line option of the figures' formats, shared by the commands that draw figures."""

from __future__ import annotations

import argparse

from serialdyn.figures.formats import DEFAULT_FORMATS, FORMATS, parse_formats


def _formats(text: str) -> tuple[str, ...]:
    try:
        return parse_formats(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_formats_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("--formats", type=_formats, default=DEFAULT_FORMATS, metavar="FMT,...",
                   help=f"figure file formats, any of {', '.join(FORMATS)} (default {','.join(DEFAULT_FORMATS)})")

"""The ROBOT argument shared by the commands: a description file or a built-in name, with the
URDF options that choose the chain."""

from __future__ import annotations

import argparse

from serialdyn.cli import CommandError
from serialdyn.io import DescriptionError, load_robot
from serialdyn.model import ModelError, Robot
from serialdyn.robots import robot_names


def add_robot_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("robot", metavar="ROBOT",
                        help="a .toml (native or DH), .urdf or .csv (DH) description, or a robot name "
                             f"({', '.join(robot_names())}; the last ones need example-robot-data)")
    parser.add_argument("--tip", metavar="LINK", help="URDF: the link that ends the chain (robots by name have a "
                                                      "default)")
    parser.add_argument("--lock", action="append", default=[], metavar="JOINT=VALUE",
                        help="URDF: hold a joint at a value (rad or m); repeat for several joints")


def robot_from_args(args: argparse.Namespace) -> Robot:
    """The robot named by ``args.robot``, ``args.tip`` and ``args.lock``; user errors as CommandError."""
    lock = parse_locks(args.lock)
    try:
        return load_robot(args.robot, tip=args.tip, lock=lock or None)
    except (DescriptionError, ModelError, OSError) as exc:
        raise CommandError(str(exc)) from None


def parse_locks(items: list[str]) -> dict[str, float]:
    locks: dict[str, float] = {}
    for item in items:
        name, eq, value = item.partition("=")
        try:
            if not eq or not name.strip():
                raise ValueError
            locks[name.strip()] = float(value)
        except ValueError:
            raise CommandError(f"--lock {item!r}: expected JOINT=VALUE, e.g. --lock panda_finger_joint1=0") from None
    return locks

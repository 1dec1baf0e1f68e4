"""``serialdyn invdyn ROBOT --motion MOTION.csv --out OUT.csv``: actuator forces along a motion."""

from __future__ import annotations

import argparse
from pathlib import Path

from serialdyn.cli import CommandError
from serialdyn.commands._robot import add_robot_arguments, robot_from_args
from serialdyn.dynamics import AUTO, METHODS, Method, inverse_dynamics
from serialdyn.finite import NonFiniteError
from serialdyn.io import DescriptionError
from serialdyn.io.motion_csv import read_motion_csv, sample_line
from serialdyn.io.output import OutputError, output_path
from serialdyn.io.tables import FORMATS
from serialdyn.motion import MotionError
from serialdyn.resources import ResourceError


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "invdyn",
        help="actuator forces and torques along a joint motion (inverse dynamics)",
        description="Inverse dynamics of a serial robot along a sampled joint motion. MOTION.csv has a header "
                    "row 't, q1..qn, dq1..dqn, ddq1..ddqn' (or the robot's joint names: 't, phi32, dphi32, "
                    "ddphi32'), SI units; a wider table, such as the ttr.csv of 'serialdyn ttr' or the "
                    "joints.csv of 'serialdyn weld', is read by its column names. OUT.csv gets 't [s]' and the "
                    "robot's actuators with their units ('f10 [N]', 'm32 [N m]'; a URDF robot's joint names), "
                    "in the joint order of the description.",
    )
    add_robot_arguments(parser)
    parser.add_argument("--motion", required=True, type=Path, metavar="MOTION.csv", help="the joint motion")
    parser.add_argument("--method", choices=[*(m.value for m in METHODS), AUTO], default=Method.VIRTUAL_POWERS.value,
                        help="inverse-dynamics method (default: %(default)s; auto: the fastest available)")
    parser.add_argument("--out", required=True, type=output_path, metavar="OUT.csv", help="where to write the forces")
    parser.add_argument("--format", choices=FORMATS, default="csv", dest="table_format",
                        help="table format of OUT (default %(default)s)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    robot = robot_from_args(args)
    try:
        motion = read_motion_csv(args.motion, robot)
    except (DescriptionError, MotionError) as exc:
        raise CommandError(str(exc)) from None
    try:
        forces = inverse_dynamics(robot, motion, args.method)
    except NonFiniteError as exc:
        line = sample_line(args.motion, exc.sample)
        raise CommandError(str(exc.located(f"{args.motion}:{line}" if line else str(args.motion)))) from None
    except (FloatingPointError, ResourceError) as exc:
        raise CommandError(str(exc)) from None
    try:
        forces.write(args.out, args.table_format)
    except OutputError as exc:
        raise CommandError(str(exc)) from None
    except OSError as exc:
        raise CommandError(f"{args.out}: cannot write: {exc.strerror or exc}") from None
    return 0

"""``serialdyn check ROBOT``: every method and every installed engine on random states, compared.

The paper states that Newton-Euler, Lagrange and virtual powers give the same forces; this command
makes the claim checkable for any robot. It draws random joint states, evaluates the actuator
forces Q by each method in :data:`serialdyn.dynamics.METHODS` and by each installed oracle
(Pinocchio, MuJoCo), and the mass matrix M and bias forces h by the recursion, Lagrange and the
oracles, then prints the largest disagreement of every pair. It exits with status 1 when a pair
disagrees by more than :data:`CHECK_RTOL`.
"""

from __future__ import annotations

import argparse
import importlib
import itertools
import math
from dataclasses import dataclass

import numpy as np

from serialdyn.cli import CommandError
from serialdyn.commands._robot import add_robot_arguments, robot_from_args
from serialdyn.dynamics import METHODS, Method
from serialdyn.dynamics.forward import bias_forces, mass_matrix
from serialdyn.model import JointType, Robot
from serialdyn.motion import Motion
from serialdyn.oracles import ORACLES, NotApplicable
from serialdyn.resources import SYMBOLIC_MAX_JOINTS
from serialdyn.tolerance import robot_scales

CHECK_RTOL = 1e-10
"""Largest disagreement accepted, relative to the quantity's largest |value| plus the robot's own
scale of it (:func:`serialdyn.tolerance.robot_scales`): ``|a - b| <= CHECK_RTOL (max|a| + floor)``.
The floor keeps rounding on a quantity that is exactly zero from counting as 100 %."""

DEFAULT_SAMPLES = 100

PRISMATIC_RANGE = 1.0
"""Half-range, m, of random prismatic positions when the joint has no stroke limits."""

RATE_SCALE = 2.0
"""Standard deviation of random rates (m/s, rad/s) and accelerations (x 5) without limits."""


@dataclass(frozen=True)
class Comparison:
    """The largest disagreement between two sources of one quantity.

    Attributes
    ----------
    quantity : str
        ``Q`` (actuator forces, N or N m), ``M`` (mass matrix) or ``h`` (bias forces).
    first, second : str
        The two sources (a method or an engine).
    abs_err : float
        Largest ``|a - b|`` over samples and entries, in the quantity's units.
    rel_err : float
        ``abs_err`` over the largest ``|a|`` or ``|b|``.
    floor : float
        The robot's scale of the quantity (same units), the absolute part of the tolerance.
    scale : float
        The largest ``|a|`` or ``|b|``, the relative part.
    """

    quantity: str
    first: str
    second: str
    abs_err: float
    rel_err: float
    floor: float = 0.0
    scale: float = 0.0

    @property
    def tolerance(self) -> float:
        """Largest ``abs_err`` accepted: relative and absolute terms."""
        return CHECK_RTOL * (self.scale + self.floor)

    @property
    def ok(self) -> bool:
        return self.abs_err <= self.tolerance


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "check",
        help="compare every dynamics method and installed engine on random states",
        description=(
            "Evaluate the actuator forces by every inverse-dynamics method and every installed engine "
            "(Pinocchio, MuJoCo), and the mass matrix and bias forces, on random joint states; print "
            f"the largest disagreement of each pair; exit with status 1 above a relative {CHECK_RTOL:g}."
        ),
    )
    add_robot_arguments(parser)
    parser.add_argument("--samples", type=int, default=DEFAULT_SAMPLES, metavar="N",
                        help=f"number of random states (default {DEFAULT_SAMPLES})")
    parser.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the random states (default 0)")
    parser.set_defaults(func=run)


def random_states(robot: Robot, samples: int, seed: int) -> Motion:
    """Random positions within the stroke limits (else a turn or +-1 m), rates and accelerations."""
    rng = np.random.default_rng(seed)
    q = np.empty((samples, robot.n))
    dq = np.empty((samples, robot.n))
    for j, body in enumerate(robot.bodies):
        if math.isfinite(body.q_min) and math.isfinite(body.q_max):
            low, high = body.q_min, body.q_max
        elif body.joint is JointType.REVOLUTE:
            low, high = -math.pi, math.pi
        else:
            low, high = -PRISMATIC_RANGE, PRISMATIC_RANGE
        q[:, j] = rng.uniform(low, high, samples)
        rate = body.dq_max if math.isfinite(body.dq_max) else RATE_SCALE
        dq[:, j] = rng.uniform(-rate, rate, samples)
    ddq = rng.normal(scale=5.0 * RATE_SCALE, size=(samples, robot.n))
    return Motion(np.arange(samples, dtype=float), q, dq, ddq)


def compare(quantity: str, values: dict[str, np.ndarray], floor: float = 0.0) -> list[Comparison]:
    """Every pair of sources of one quantity, in the order given; ``floor`` is the robot's scale of it."""
    out = []
    for (a, x), (b, y) in itertools.combinations(values.items(), 2):
        err = float(np.abs(x - y).max())
        scale = max(float(np.abs(x).max()), float(np.abs(y).max()))
        out.append(Comparison(quantity, a, b, err, err / scale if scale > 0 else math.inf if err else 0.0,
                              floor, scale))
    return out


def evaluate(robot: Robot, motion: Motion) -> tuple[list[Comparison], list[str]]:
    """The comparisons, and a line for each source that could not be evaluated and why."""
    skipped: list[str] = []
    forces: dict[str, np.ndarray] = {}
    masses: dict[str, np.ndarray] = {Method.NEWTON_EULER.value: mass_matrix(robot, motion.q)}
    biases: dict[str, np.ndarray] = {Method.NEWTON_EULER.value: bias_forces(robot, motion.q, motion.dq)}
    for method, function in METHODS.items():
        if method is Method.LAGRANGE and robot.n > lagrange_module().MAX_JOINTS:
            skipped.append(f"{method.value}: derived for at most {lagrange_module().MAX_JOINTS} joints, "
                           f"the robot has {robot.n}")
            continue
        if method is Method.GENERATED and robot.n > SYMBOLIC_MAX_JOINTS:
            skipped.append(f"{method.value}: the symbolic derivation is limited to {SYMBOLIC_MAX_JOINTS} joints, "
                           f"the robot has {robot.n}")
            continue
        forces[method.value] = function(robot, motion).Q
        if method is Method.LAGRANGE:
            model = lagrange_module().lagrange_model(robot)
            masses[method.value], biases[method.value] = model.terms(motion.q, motion.dq)
    for oracle in ORACLES:
        if not oracle.installed:
            skipped.append(f"{oracle.name}: not installed (Python module {oracle.module!r})")
            continue
        try:
            engine = oracle.build(robot)
        except NotApplicable as exc:
            skipped.append(f"{oracle.name}: {exc}")
            continue
        forces[oracle.name] = engine.inverse_dynamics(motion.q, motion.dq, motion.ddq)
        masses[oracle.name] = engine.mass_matrix(motion.q)
        biases[oracle.name] = engine.bias_forces(motion.q, motion.dq)
    floors = robot_scales(robot, motion.dq, motion.ddq, PRISMATIC_RANGE)
    comparisons = (compare("Q", forces, floors.Q) + compare("M", masses, floors.M)
                   + compare("h", biases, floors.h))
    return comparisons, skipped


def run(args: argparse.Namespace) -> int:
    if args.samples < 1:
        raise CommandError(f"--samples must be at least 1, got {args.samples}")
    if not 0 <= args.seed < 2**128:
        raise CommandError(f"--seed: expected a whole number from 0 to 2**128 - 1, got {args.seed}")
    robot = robot_from_args(args)
    motion = random_states(robot, args.samples, args.seed)
    comparisons, skipped = evaluate(robot, motion)
    print(f"robot {robot.name!r}: {robot.n} joints ({', '.join(robot.joint_names)}); "
          f"{args.samples} random states, seed {args.seed}")
    print(f"tolerance: largest |a - b| over samples and entries <= {CHECK_RTOL:g} x (largest |a| or |b| + the "
          "robot's scale of the quantity: mass x g x reach for forces, mass x reach^2 for M)")
    print("Q: actuator forces, M: mass matrix, h: Coriolis, centrifugal and gravity forces")
    print()
    width = max(len(c.first) for c in comparisons) if comparisons else 0
    width2 = max(len(c.second) for c in comparisons) if comparisons else 0
    print(f"{'':3}{'first':<{width}}  {'second':<{width2}}  {'max abs':>10}  {'max rel':>10}  {'tolerance':>10}")
    for c in comparisons:
        print(f"{c.quantity:<3}{c.first:<{width}}  {c.second:<{width2}}  {c.abs_err:10.3e}  {c.rel_err:10.3e}  "
              f"{c.tolerance:10.3e}  {'ok' if c.ok else 'FAIL'}")
    for line in skipped:
        print(f"not evaluated: {line}")
    failed = [c for c in comparisons if not c.ok]
    print()
    if failed:
        print(f"FAIL: {len(failed)} of {len(comparisons)} pairs disagree by more than their tolerance")
        return 1
    print(f"ok: all {len(comparisons)} pairs agree within their tolerance")
    return 0


def lagrange_module():
    """``serialdyn.dynamics.lagrange``, imported when first needed (it brings in SymPy)."""
    return importlib.import_module("serialdyn.dynamics.lagrange")

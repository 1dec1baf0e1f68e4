"""The recursion on symbols: closed forms against the paper and an independent Lagrange derivation,
the symbolic path against the numeric one, and the printed forms."""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import re

import numpy as np
import pytest
import sympy

from serialdyn import symbolic as S
from serialdyn.cli import CommandError
from serialdyn.closed_form import robot_document
from serialdyn.dynamics.powers import virtual_powers
from serialdyn.jacobians import point_jacobian_0
from serialdyn.kinematics import point_kinematics
from serialdyn.model import Robot
from serialdyn.motion import Motion
from serialdyn.robots.ttr import TTRParameters, ttr_motion, ttr_robot
from serialdyn.robots.ttr.symbolic import ttr_document, ttr_motion_law, ttr_symbolic_model, ttr_symbols
from tests.chains import random_robot
from tests.helpers import RTOL_ROUNDING, assert_rel_close


@pytest.fixture(scope="module")
def ttr():
    model = ttr_symbolic_model()
    return model, S.model_forms(model)


def _random_state(rng, n, samples=7):
    return Motion(np.arange(samples, dtype=float), rng.normal(size=(samples, n)), rng.normal(size=(samples, n)),
                  rng.normal(size=(samples, n)))


def _evaluate(exprs, symbols, values, motion):
    """Evaluate expressions of (q, dq, ddq) with parameter values, sample by sample."""
    fn = sympy.lambdify(symbols, [sympy.sympify(e).xreplace(values) for e in exprs], "numpy")
    cols = [*motion.q.T, *motion.dq.T, *motion.ddq.T]
    return np.column_stack([np.broadcast_to(np.asarray(v, dtype=float), motion.samples) for v in fn(*cols)])


def test_ttr_forms_reduce_to_the_paper(ttr):
    model, forms = ttr
    s = ttr_symbols()
    phi = model.q[2]
    dphi = model.dq[2]
    dd10, dd21, ddphi = model.ddq
    half = s["m3"] * s["l3"] / 2
    paper = (
        (s["m1"] + s["m2"] + s["m3"]) * dd10 - half * (ddphi * sympy.cos(phi) - dphi**2 * sympy.sin(phi)),
        (s["m2"] + s["m3"]) * dd21,
        s["J3"] * ddphi + half * (s["g"] * sympy.sin(phi) - dd10 * sympy.cos(phi)),
    )
    assert all(forms.simplified) and not forms.intermediates
    for name, mine, theirs in zip(forms.names, forms.expressions, paper, strict=True):
        assert sympy.simplify(mine - theirs) == 0, name


def test_ttr_forms_equal_an_independent_lagrange_derivation(ttr):
    """T and V of the three bodies written from the paper's geometry (eq. 10, C = O3 + r3G / 2)."""
    model, forms = ttr
    s = ttr_symbols()
    t = sympy.Symbol("t")
    lam10, lam21, phi = (sympy.Function(n)(t) for n in ("L10", "L21", "PHI"))
    l3, m3 = s["l3"], s["m3"]
    centre = sympy.Matrix([lam10 - l3 / 2 * sympy.sin(phi), lam21 + s["l2"], s["l1"] - l3 / 2 * sympy.cos(phi)])
    v_c = centre.diff(t)
    kinetic = (s["m1"] * lam10.diff(t) ** 2 / 2 + s["m2"] * (lam10.diff(t) ** 2 + lam21.diff(t) ** 2) / 2
               + m3 * v_c.dot(v_c) / 2 + (s["J3"] - m3 * l3**2 / 4) * phi.diff(t) ** 2 / 2)
    potential = m3 * s["g"] * centre[2]
    lagrangian = kinetic - potential
    coords = (lam10, lam21, phi)
    replace = {}
    for c, dq, ddq in zip(coords, model.dq, model.ddq, strict=True):
        replace[c.diff(t, 2)] = ddq
        replace[c.diff(t)] = dq
    for c, q in zip(coords, model.q, strict=True):
        replace[c] = q
    for j, c in enumerate(coords):
        q_j = (lagrangian.diff(c.diff(t)).diff(t) - lagrangian.diff(c)).subs(replace)
        assert sympy.simplify(sympy.expand(forms.expressions[j] - q_j)) == 0, forms.names[j]


def test_ttr_symbolic_bodies_are_those_of_ttr_robot():
    params = TTRParameters(l1=0.8, l2=0.2, l3=0.3, m1=2.0, m2=1.2, m3=0.9, J3=0.04, g=9.7)
    model = ttr_symbolic_model(params)
    robot = ttr_robot(params)
    values = model.values()

    def num(x):
        return np.array(sympy.Matrix(x).xreplace(values), dtype=float)

    for sb, b in zip(model.bodies, robot.bodies, strict=True):
        assert sb.joint == b.joint and sb.joint_name == b.joint_name
        for attr in ("rotation", "offset", "com", "inertia"):
            np.testing.assert_array_equal(num(getattr(sb, attr)).reshape(getattr(b, attr).shape), getattr(b, attr))
        assert float(sympy.sympify(sb.mass).xreplace(values)) == b.mass
    np.testing.assert_array_equal(num(model.gravity).ravel(), robot.gravity)


def test_motion_forms_along_the_paper_motion_match_the_recursion(ttr):
    model, forms = ttr
    params = TTRParameters()
    law = ttr_motion_law(params)
    along = S.motion_forms(model, law, forms)
    values = {**model.values(), **{p.symbol: p.value for p in law.parameters}}
    motion = ttr_motion(params, samples=101)
    fn = sympy.lambdify(law.t, [e.xreplace(values) for e in along.expressions], "numpy")
    got = np.column_stack([np.broadcast_to(v, motion.samples) for v in fn(motion.t)])
    assert_rel_close(got, virtual_powers(ttr_robot(params), motion).Q, RTOL_ROUNDING, "forces of t")


@pytest.mark.parametrize(("n", "joints", "seed"), [(1, "R", 1), (2, "PR", 2), (3, None, 3)])
def test_symbolic_parameters_reproduce_the_numeric_recursion(n, joints, seed):
    """Every constant a symbol, then its value substituted: the numeric forces, Jacobian and tip."""
    rng = np.random.default_rng(seed)
    robot = random_robot(rng, n, joints)
    model = S.symbolic_model(robot, "all")
    assert len(model.parameters) == len(S._robot_parameters(robot))
    motion = _random_state(rng, n)
    got = _evaluate(model.forces, model.joint_symbols, model.values(), motion)
    assert_rel_close(got, virtual_powers(robot, motion).Q, RTOL_ROUNDING, "forces")
    tip = robot.tip_point.name
    jac = model.jacobian(tip)
    got_j = _evaluate(list(jac), model.joint_symbols, model.values(), motion).reshape(motion.samples, 6, n)
    assert_rel_close(got_j, point_jacobian_0(robot, motion), RTOL_ROUNDING, "Jacobian")
    pos = _evaluate(list(model.point(tip).position_0), model.joint_symbols, model.values(), motion)
    assert_rel_close(pos, point_kinematics(robot, motion).position_0, RTOL_ROUNDING, "tip position")


def test_symbol_choice_by_group_and_name():
    robot = random_robot(np.random.default_rng(4), 2, "RP")
    inertial = {p.symbol.name for p in S.symbolic_model(robot, "inertial").parameters}
    assert inertial and all(re.fullmatch(r"(m|c|I)\d.*", n) for n in inertial)
    assert {p.symbol.name for p in S.symbolic_model(robot, ["m1", "gravity"]).parameters} == {"m1", "g0x", "g0y", "g0z"}
    assert S.symbolic_model(robot).parameters == ()
    with pytest.raises(S.SymbolError, match="unknown parameter or group 'mass'"):
        S.symbolic_model(robot, ["mass"])


def _rows(text: str, comment: str) -> list[tuple[str, str]]:
    rows = []
    for line in text.splitlines():
        if not line or line.startswith(comment) or line.startswith("\\begin") or line.startswith("\\end"):
            continue
        head, _, rhs = line.partition("&=" if comment == "%" else "=")
        rows.append((head.strip(), rhs.strip().removesuffix("\\\\").strip()))
    return rows


def _balanced(tex: str) -> bool:
    depth = 0
    for ch in tex:
        depth += {"{": 1, "}": -1}.get(ch, 0)
        if depth < 0:
            return False
    return depth == 0 and tex.count(r"\left") == tex.count(r"\right")


@pytest.mark.parametrize("symbols", [None, ["none"]])
def test_latex_round_trips_through_the_python_form(symbols):
    """Each LaTeX equation is well formed and is what SymPy prints for the Python form read back."""
    tex = ttr_document("latex", symbols)
    py = ttr_document("python", symbols)
    model = ttr_symbolic_model(symbols=symbols or "all")
    law = ttr_motion_law(symbols=symbols or "all")
    names = {**model.latex_names, **law.latex_names}
    local = {s.name: s for s in (*model.joint_symbols, *ttr_symbols().values(), law.t)}
    tex_rows, py_rows = _rows(tex, "%"), _rows(py, "#")
    assert len(tex_rows) == len(py_rows) == 6
    for (head, rhs_tex), (name, rhs_py) in zip(tex_rows, py_rows, strict=True):
        assert _balanced(rhs_tex), head
        back = sympy.sympify(rhs_py, locals=local)
        assert sympy.latex(back, symbol_names=names) == rhs_tex, name


def test_markdown_names_the_parameters_and_gives_one_equation_per_actuator():
    text = ttr_document("markdown")
    for p in ("l_{3}", "m_{3}", "J_{3}", r"\varphi_{32}^{*}"):
        assert f"| ${p}$ |" in text
    for head in ("f_{10} =", "f_{21} =", "m_{32} =", "f_{10}(t) =", "m_{32}(t) ="):
        assert text.count(head) == 1, head
    assert "f10 = " in text and "λ10''" in text


def _parser():
    parser = argparse.ArgumentParser(prog="serialdyn")
    sub = parser.add_subparsers(dest="command", required=True)
    for name in ("symbolic", "opcount"):
        importlib.import_module(f"serialdyn.commands.{name}").register(sub)
    return parser


def test_symbolic_command_prints_the_ttr_forms(capsys):
    args = _parser().parse_args(["symbolic", "ttr", "--python"])
    assert args.func(args) == 0
    out = capsys.readouterr().out
    assert out.count("\nf10 = ") == 1 and "m32_t = " in out


def test_symbolic_command_rejects_an_unknown_robot():
    args = _parser().parse_args(["symbolic", "no-such-robot"])
    with pytest.raises(CommandError, match="no-such-robot"):
        args.func(args)


def _named(robot: Robot, joints: tuple[str, ...], actuators: tuple[str, ...] = ()) -> Robot:
    bodies = tuple(dataclasses.replace(b, joint_name=j) for b, j in zip(robot.bodies, joints, strict=True))
    return dataclasses.replace(robot, bodies=bodies, actuators=actuators)


GENERAL_CHAINS = {
    # The joint names q1, q2 are also the actuators' names: the joint symbols must differ from them.
    "unnamed actuators": lambda r: r,
    # URDF-style joint names (not plain identifiers) and actuators named apart from the joints.
    "named actuators": lambda r: _named(r, ("shoulder_joint", "slide-joint"), ("shoulder motor", "lambda")),
    "actuators named like other joints": lambda r: _named(r, ("a", "b"), ("b", "a")),
}


@pytest.mark.parametrize("chain", GENERAL_CHAINS)
@pytest.mark.parametrize("fmt", ["markdown", "latex", "python"])
def test_robot_document_for_a_general_chain_names_the_forces_by_the_actuators(fmt, chain):
    robot = GENERAL_CHAINS[chain](random_robot(np.random.default_rng(5), 2, "RP"))
    text = robot_document(robot, fmt)
    model = S.symbolic_model(robot)
    assert model.force_names == robot.actuator_names
    names = {"latex": [h for h in model.force_heads], "python": [S.python_name(a) for a in robot.actuator_names],
             "markdown": [f"**{a}**" for a in robot.actuator_names]}[fmt]
    assert all(name in text for name in names) and "Q1" not in text
    if fmt == "latex":
        assert _balanced(text)
    # The joint symbols are names of their own: no force is written in a joint's symbol.
    symbols = {s.name for s in model.joint_symbols}
    assert not symbols & {S.python_name(a) for a in robot.actuator_names}
    if fmt == "python":
        # The Python form, intermediates included, evaluates to the recursion's forces.
        local = {s.name: s for s in model.joint_symbols}
        env: dict = {}
        for line in text.splitlines()[1:]:
            name, _, rhs = line.partition(" = ")
            env[name] = sympy.sympify(rhs, locals={**local, **env})
        motion = _random_state(np.random.default_rng(0), 2)
        got = _evaluate([env[S.python_name(a)] for a in robot.actuator_names], model.joint_symbols, {}, motion)
        ref = virtual_powers(robot, motion).Q
        # Numbers are printed to 6 digits.
        assert_rel_close(got, ref, 1e-4, "printed forces")


def test_an_actuator_named_as_a_parameter_symbol_is_refused():
    robot = _named(random_robot(np.random.default_rng(5), 2, "RP"), ("q1", "q2"), ("m1", "f2"))
    assert S.symbolic_model(robot).force_names == ("m1", "f2")
    with pytest.raises(S.SymbolError, match="actuator 'm1' of robot 'random2' has the name of the parameter m1"):
        S.symbolic_model(robot, "inertial")

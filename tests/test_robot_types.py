"""One home per robot: the TTR robot's numeric and symbolic models from its one body table, and the
capabilities that general code asks for, recognised from the robot's structure whatever its source."""

from __future__ import annotations

import ast
import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest
import sympy

from serialdyn.dynamics import virtual_powers
from serialdyn.ik import PointTarget
from serialdyn.io import load_robot
from serialdyn.model import BodyPoint, Robot, inertia_about_origin
from serialdyn.robots import capabilities
from serialdyn.robots.ttr import FORCE_NAMES, TTRParameters, body_table, ttr_motion, ttr_robot
from serialdyn.robots.ttr.symbolic import ttr_symbolic_model
from tests.helpers import RTOL_ROUNDING, assert_rel_close
from tests.weld_robots import ur5_like

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "serialdyn"
PARAMS = TTRParameters(l1=0.8, l2=0.12, l3=0.2, m1=3.0, m2=2.0, m3=1.25, J3=0.02, g=9.8)


def _numbers(x) -> np.ndarray:
    return np.array(x, dtype=float)


@pytest.mark.parametrize("params", [TTRParameters(), PARAMS], ids=["paper", "other"])
def test_symbolic_bodies_with_values_substituted_are_the_numeric_bodies(params):
    model = ttr_symbolic_model(params, "all")
    values = model.values()
    robot = ttr_robot(params)
    assert [p.symbol.name for p in model.parameters] == ["l1", "l2", "l3", "m1", "m2", "m3", "J3", "g"]

    def value(x):
        return _numbers(sympy.Matrix(x).xreplace(values)) if isinstance(x, tuple) else float(sympy.sympify(x)
                                                                                             .xreplace(values))

    for sym, num in zip(model.bodies, robot.bodies, strict=True):
        assert (sym.name, sym.joint, sym.joint_name) == (num.name, num.joint, num.joint_name)
        np.testing.assert_array_equal(_numbers(sym.rotation), num.rotation)
        for field in ("offset", "com", "inertia"):
            np.testing.assert_allclose(value(getattr(sym, field)).reshape(getattr(num, field).shape),
                                       getattr(num, field), rtol=RTOL_ROUNDING, atol=0.0, err_msg=field)
        assert value(sym.mass) == pytest.approx(num.mass, rel=RTOL_ROUNDING)
    np.testing.assert_allclose(value(model.gravity).ravel(), robot.gravity, rtol=RTOL_ROUNDING)
    for p in robot.points:
        body, position = model.points[p.name]
        assert body == p.body
        np.testing.assert_allclose(value(position).ravel(), p.position, rtol=RTOL_ROUNDING, atol=0.0)


def test_symbolic_forces_of_the_table_are_the_numeric_forces():
    model = ttr_symbolic_model(PARAMS, "none")
    motion = ttr_motion(PARAMS, samples=41)
    fn = sympy.lambdify(model.joint_symbols, list(model.forces), "numpy")
    columns = [*motion.q.T, *motion.dq.T, *motion.ddq.T]
    symbolic = np.column_stack([np.broadcast_to(np.asarray(f, dtype=float), motion.t.shape) for f in fn(*columns)])
    assert_rel_close(symbolic, virtual_powers(ttr_robot(PARAMS), motion).Q, RTOL_ROUNDING, "f10, f21, m32")


def test_the_table_takes_numbers_and_symbols_alike():
    v = {n: sympy.Symbol(n) for n in ("l1", "l2", "l3", "m1", "m2", "m3", "J3")}
    rows = body_table(v)
    assert rows[1].offset[0] == -v["l1"] and rows[2].com[1] == -v["l3"] / 2 and rows[2].inertia[2][2] == v["J3"]


@pytest.mark.parametrize("source", ["ttr", str(ROOT / "examples" / "ttr.toml")], ids=["built-in", "ttr.toml"])
def test_a_ttr_robot_is_recognised_whatever_its_source(source):
    offer = capabilities(load_robot(source))
    assert offer is not None and offer.kind == "ttr"
    assert offer.parameters == TTRParameters()
    assert offer.seam_point == "O3" and offer.actuator_names == FORCE_NAMES
    assert offer.symbolic_documents is not None and offer.time_kernel is not None
    assert "l1" in offer.symbolic_parameters and "phi_star" in offer.symbolic_parameters


def test_the_closed_form_ik_is_offered_for_o3_only_and_follows_eq_9():
    robot = ttr_robot(PARAMS)
    offer = capabilities(robot)
    assert offer.ik_solver(BodyPoint("G", 2, np.array([0.0, -PARAMS.l3, 0.0]))) is None
    o3 = BodyPoint("O3", 2, np.zeros(3))
    assert offer.ik_solver(o3, orientation=True) is None
    solve = offer.ik_solver(o3)
    t = np.linspace(0.0, 1.0, 5)
    pos = np.column_stack([0.1 * t, PARAMS.l2 + 0.05 * t**2, np.full_like(t, PARAMS.l1)])
    vel = np.column_stack([np.full_like(t, 0.1), 0.1 * t, np.zeros_like(t)])
    acc = np.column_stack([np.zeros_like(t), np.full_like(t, 0.1), np.zeros_like(t)])
    solution = solve(PointTarget(t, pos, vel, acc))
    np.testing.assert_array_equal(solution.motion.q[:, 0], pos[:, 0])
    np.testing.assert_allclose(solution.motion.q[:, 1], pos[:, 1] - PARAMS.l2, rtol=0, atol=1e-15)
    assert solution.method == "closed form (eq. 9)"


def test_same_geometry_other_masses_keeps_the_ik_but_not_the_papers_notation():
    robot = ttr_robot(PARAMS)
    com = np.array([0.01, -0.07, 0.0])
    arm = dataclasses.replace(robot.bodies[2], com=com,
                              inertia=inertia_about_origin(PARAMS.m3, com, 1e-3 * np.eye(3)))
    other = Robot("welder", (*robot.bodies[:2], arm), gravity=robot.gravity)
    offer = capabilities(other)
    assert offer is not None and offer.kind == "ttr"
    assert (offer.parameters.l1, offer.parameters.l2) == (PARAMS.l1, PARAMS.l2)
    assert offer.ik_solver(BodyPoint("O3", 2, np.zeros(3))) is not None
    assert offer.symbolic_documents is None and offer.time_kernel is None


def test_other_chains_have_no_capabilities():
    assert capabilities(ur5_like()) is None
    robot = ttr_robot()
    turned = dataclasses.replace(robot.bodies[2], rotation=np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0],
                                                                     [0.0, 0.0, 1.0]]))
    assert capabilities(Robot("turned", (*robot.bodies[:2], turned))) is None


def test_urdf_ur5_has_no_capabilities():
    from tests.test_io_urdf import UR5, robot_data

    assert capabilities(load_robot(robot_data(UR5))) is None


def code_without_docstrings(path) -> str:
    """The module's source with its docstrings (where the examples may take any robot) blanked."""
    text = path.read_text()
    lines = text.splitlines()
    for node in ast.walk(ast.parse(text)):
        body = getattr(node, "body", None)
        if isinstance(body, list) and body and isinstance(body[0], ast.Expr) \
                and isinstance(body[0].value, ast.Constant) and isinstance(body[0].value.value, str):
            for k in range(body[0].lineno - 1, body[0].end_lineno):
                lines[k] = ""
    return "\n".join(lines)


def test_general_modules_name_no_robot():
    """The general modules' code asks the robot what it offers; only their examples may name one."""
    word = re.compile(r"\bttr\b|TTR|robots\.ttr")
    for module in ("symbolic.py", "codegen.py", "ik.py"):
        found = [line for line in code_without_docstrings(SRC / module).splitlines() if word.search(line)]
        assert not found, f"{module} names the TTR robot: {found[:3]}"

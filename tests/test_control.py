"""The closed loop against physics and design: exact tracking, forward dynamics, second-order
responses, energy, MuJoCo as the plant, and the seam-correction loop's designed response."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from serialdyn.control import (
    DEFAULT,
    Actuators,
    Controller,
    Deviation,
    Encoders,
    Friction,
    Mismatch,
    SeamCorrection,
    SeamSensor,
    ToolForce,
    prepare,
    simulate,
    track,
)
from serialdyn.control.plant import Scratch, plant_rhs
from serialdyn.dynamics.kernel import Kernel, robot_tables
from serialdyn.figures import legends_over_data, overlapping_texts
from serialdyn.io import load_robot
from serialdyn.model import Robot
from serialdyn.robots.random import random_chain
from serialdyn.robots.ttr import TTRParameters, ttr_closed_form_forces, ttr_motion_at, ttr_robot, ttr_tip_closed_form

SEAMS = Path(__file__).parents[1] / "examples" / "seams"
PAPER = SEAMS / "paper.toml"

TOOL_ATOL = 1e-6
"""m: the issue's bound on the tool's error with an exact model, no disturbance, fine control."""

REPRODUCE_ATOL = 1e-8
"""m or rad: forward dynamics driven by the inverse-dynamics forces of a motion gives it back."""

DESIGN_RTOL = 0.05
"""Overshoot and settling time against the designed second-order values."""

ENERGY_RTOL = 1e-8
"""Drift of the kinetic energy of a free chain with solve_ivp at rtol 1e-11 over 2 s."""

MUJOCO_ATOL = 1e-9
"""m or rad: MuJoCo's RK4 and serialdyn's on the same steps, round-off and the accumulation of it."""

EXACT = DEFAULT.replace(mismatch=Mismatch(), deviations=(), encoders=Encoders(),
                        seam_sensor=SeamSensor(noise=0.0), title="exact")


def _ideal(robot: Robot) -> Actuators:
    return Actuators.ideal(robot.n)


def test_exact_model_without_disturbance_keeps_the_tool_on_the_seam():
    for sc in (EXACT.replace(actuators=_ideal(ttr_robot())),
               EXACT.replace(actuators=_ideal(ttr_robot()), integrator="DOP853", rtol=1e-10, atol=1e-13,
                             controller=Controller(rate=250.0), seam_sensor=SeamSensor(rate=250.0, noise=0.0))):
        r = track("ttr", PAPER, sc)
        assert r.t[-1] == pytest.approx(8.0)
        err = np.linalg.norm(r.tool - r.seam_programmed, axis=1).max()
        assert err <= TOOL_ATOL, f"{sc.integrator}: tool error {err:.3g} m"
        assert np.abs(r.deviation).max() <= TOOL_ATOL
        # the electrode tip G, which weaves with phi32, too (eq. 10)
        tip = ttr_tip_closed_form(TTRParameters(), r.q) - ttr_tip_closed_form(TTRParameters(), r.q_prog)
        assert np.linalg.norm(tip, axis=1).max() <= TOOL_ATOL


def test_forward_dynamics_of_the_inverse_dynamics_forces_gives_the_motion_back():
    params = TTRParameters()
    robot = ttr_robot(params)
    n = robot.n
    chain = robot_tables(robot)
    zeros = np.zeros(n)
    scratch = Scratch(n).arrays
    no_force = np.zeros(3)

    def rhs(t, y):
        m = ttr_motion_at(params, np.array([t]))
        Q = ttr_closed_form_forces(params, m).Q[0]
        dy = np.empty_like(y)
        assert plant_rhs(chain, zeros, zeros, 1.0, zeros, Q, Q, 0.0, no_force, 0, np.zeros(3), y, dy, *scratch)
        return dy

    t = np.linspace(0.0, 8.0, 81)
    m = ttr_motion_at(params, t)
    sol = solve_ivp(rhs, (0.0, 8.0), np.concatenate([m.q[0], m.dq[0]]), method="DOP853", rtol=1e-13,
                    atol=1e-15, t_eval=t)
    assert sol.success
    err = np.abs(sol.y[:n].T - m.q).max()
    assert err <= REPRODUCE_ATOL, f"joint error {err:.3g}"
    assert np.abs(sol.y[n:].T - m.dq).max() <= REPRODUCE_ATOL


def _second_order(t: np.ndarray, wn: float, zeta: float) -> np.ndarray:
    """Free response from x(0) = 1, x'(0) = 0 of x'' + 2 zeta wn x' + wn^2 x = 0."""
    wd = wn * math.sqrt(1 - zeta**2)
    return np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * t))


def _settling(t: np.ndarray, x: np.ndarray, band: float = 0.02) -> float:
    out = np.flatnonzero(np.abs(x) > band)
    return float(t[out[-1] + 1])


@pytest.mark.parametrize("zeta", [0.5, 0.7])
def test_computed_torque_joint_errors_follow_the_designed_second_order_response(zeta):
    wn = 10.0
    offset = (1e-3, -2e-3, 0.01)
    sc = EXACT.replace(controller=Controller("computed-torque", 1000.0, wn, zeta), correction=SeamCorrection(0.0),
                       initial_offset=offset, actuators=_ideal(ttr_robot()))
    r = track("ttr", PAPER, sc)
    design = _second_order(r.t, wn, zeta)
    overshoot = math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2))
    for j in range(3):
        x = (r.q_ref[:, j] - r.q[:, j]) / (r.q_ref[0, j] - r.q[0, j])
        assert -x.min() == pytest.approx(overshoot, rel=DESIGN_RTOL), r.robot.joint_names[j]
        assert -design.min() == pytest.approx(overshoot, rel=1e-3)
        assert _settling(r.t, x) == pytest.approx(_settling(r.t, design), rel=DESIGN_RTOL)


def test_an_unactuated_chain_without_gravity_conserves_its_energy():
    rng = np.random.default_rng(5)
    base = random_chain(rng, 4)
    robot = dataclasses.replace(base, gravity=np.zeros(3))
    n = robot.n
    chain = robot_tables(robot)
    zeros = np.zeros(n)
    scratch = Scratch(n).arrays
    kern = Kernel(robot)

    def rhs(_t, y):
        dy = np.empty_like(y)
        assert plant_rhs(chain, zeros, zeros, 1.0, zeros, zeros, zeros, 0.0, np.zeros(3), 0, np.zeros(3), y, dy,
                         *scratch)
        return dy

    def energy(y):
        M, _ = kern.mass_and_bias(y[:n], y[n:])
        return 0.5 * y[n:] @ M @ y[n:]

    y0 = np.concatenate([rng.uniform(-1, 1, n), rng.uniform(-2, 2, n)])
    sol = solve_ivp(rhs, (0.0, 2.0), y0, method="DOP853", rtol=1e-11, atol=1e-13, dense_output=True)
    assert sol.success
    e0 = energy(y0)
    drift = max(abs(energy(sol.sol(t)) - e0) for t in np.linspace(0, 2, 41)) / e0
    assert drift <= ENERGY_RTOL, f"relative energy drift {drift:.3g}"
    assert np.abs(sol.y[n:, -1] - y0[n:]).max() > 0.01  # it did move


@pytest.mark.parametrize("controller", ["computed-torque", "pd-gravity", "pid"])
def test_mujoco_as_the_plant_gives_the_same_closed_loop(controller):
    pytest.importorskip("mujoco")
    sc = DEFAULT.replace(actuators=_ideal(ttr_robot()), encoders=Encoders(),
                         controller=dataclasses.replace(DEFAULT.controller, kind=controller),
                         mismatch=Mismatch(mass=0.1, inertia=-0.05, com=0.05), payload=0.3)
    p = prepare("ttr", PAPER, sc)
    ours = simulate(p)
    theirs = simulate(p, plant="mujoco")
    assert np.abs(ours.q - theirs.q).max() <= MUJOCO_ATOL
    assert np.abs(ours.dq - theirs.dq).max() <= MUJOCO_ATOL * 100
    assert np.abs(ours.deviation - theirs.deviation).max() <= MUJOCO_ATOL
    # the loop was exercised: the shift moved the tool by millimetres
    assert ours.peak_deviation > 1e-3


def test_mujoco_as_the_plant_of_a_six_joint_arm():
    pytest.importorskip("mujoco")
    from tests.test_io_urdf import UR5, robot_data

    robot = load_robot(robot_data(UR5))
    sc = DEFAULT.replace(actuators=_ideal(robot), encoders=Encoders(), mismatch=Mismatch(mass=0.1, com=-0.05))
    p = prepare(robot, SEAMS / "line_zigzag.toml", sc)
    ours, theirs = simulate(p), simulate(p, plant="mujoco")
    assert np.abs(ours.q - theirs.q).max() <= MUJOCO_ATOL
    assert np.abs(ours.deviation - theirs.deviation).max() <= MUJOCO_ATOL
    assert ours.peak_deviation > 1e-3


def test_seam_shift_decays_as_the_correction_loop_is_designed():
    sc = DEFAULT.replace(mismatch=Mismatch(), seam_sensor=dataclasses.replace(DEFAULT.seam_sensor, noise=0.0),
                         encoders=Encoders())
    r = track("ttr", PAPER, sc)
    design = r.designed_deviation
    t0 = r.shift_times[0]
    assert t0 == pytest.approx(4.0)
    at = np.searchsorted(r.t, t0)
    # the error jumps by the shift...
    assert r.deviation[at, 0] == pytest.approx(-2e-3, rel=0.01)
    # ...and decays like the design, to a fraction of the shift set by the joint loop's own lag
    assert np.abs(r.deviation[:, 0] - design[:, 0]).max() <= 0.1 * 2e-3
    assert r.settling_time() == pytest.approx(r.designed_settling_time, rel=0.1)
    assert abs(r.deviation[-1, 0]) <= 1e-5


@pytest.mark.parametrize("controller", ["pd-gravity", "pid"])
def test_the_other_controllers_bring_the_tool_back_after_the_shift(controller):
    sc = DEFAULT.replace(controller=dataclasses.replace(DEFAULT.controller, kind=controller))
    r = track("ttr", PAPER, sc)
    assert r.peak_deviation == pytest.approx(2e-3, rel=0.05)
    assert r.settling_time() < 1.0
    assert np.abs(r.deviation[-500:]).max() < 0.1e-3


def test_saturation_friction_lag_and_tool_force_are_reported_and_integrators_agree():
    acts = Actuators(np.array([3.0, 200.0, 0.5]), np.array([0.005, 0.001, 0.001]))
    sc = DEFAULT.replace(actuators=acts, friction=Friction(np.array([2.0, 2.0, 0.01]), np.array([0.5, 0.5, 0.002])),
                         tool_force=ToolForce(np.array([0.0, 0.0, -1.0]), -2.0, 1.0),
                         deviations=(Deviation("ramp", 1e-3, 2.0, duration=0.5),
                                     Deviation("sine", 0.3e-3, 5.0, "binormal", frequency=2.0)))
    rk4 = track("ttr", PAPER, sc.replace(substeps=2))
    assert rk4.saturation_time[0] > 0
    assert np.all(np.abs(rk4.command) <= acts.limit + 1e-12)
    assert np.array_equal(rk4.saturated[:, 0], np.isclose(np.abs(rk4.command[:, 0]), 3.0))
    # the applied force lags the command by the actuators' time constant
    assert np.abs(rk4.applied - rk4.command).max() > 0
    dop = track("ttr", PAPER, sc.replace(integrator="DOP853", rtol=1e-10, atol=1e-12))
    assert np.abs(rk4.q - dop.q).max() <= 1e-6
    assert rk4.driving_energy.sum() > 0


def test_joint_limit_crossings_are_reported_with_their_time():
    free = track("ttr", PAPER, DEFAULT)
    # a stroke end that the programmed motion stays within and the corrected one crosses
    over = free.q.max(axis=0) - free.q_prog.max(axis=0)
    j = int(np.argmax(over))
    assert over[j] > 1e-4
    limit = free.q_prog[:, j].max() + 0.5 * over[j]
    base = ttr_robot()
    bodies = list(base.bodies)
    bodies[j] = dataclasses.replace(bodies[j], q_max=limit)
    r = track(dataclasses.replace(base, bodies=tuple(bodies)), PAPER, DEFAULT)
    (crossing,) = r.limits
    assert crossing.joint == base.joint_names[j]
    assert crossing.t == free.t[np.flatnonzero(free.q[:, j] > limit)[0]]
    assert crossing.t > r.shift_times[0]
    assert crossing.limit == limit


def test_noise_is_seeded():
    a = track("ttr", PAPER, DEFAULT)
    b = track("ttr", PAPER, DEFAULT)
    c = track("ttr", PAPER, DEFAULT.replace(seed=1))
    assert np.array_equal(a.q, b.q)
    assert not np.array_equal(a.q, c.q)
    assert "settles in" in repr(a) and len(repr(a)) < 200
    assert a._repr_markdown_().startswith("# Seam tracking")
    figures = a.plot()
    assert sorted(figures) == ["deviation", "forces", "path"]
    for name, fig in figures.items():
        assert overlapping_texts(fig) == [], name
        assert legends_over_data(fig) == [], name
        assert "robot ttr, computed-torque at 1000 Hz" in " ".join(fig.get_suptitle().split())
    labels = [" ".join(ax.get_ylabel().split()) for ax in figures["forces"].axes]
    assert labels == ["f10 [N]", "f21 [N]", "m32 [N m]"]


def test_the_correction_is_rate_limited():
    limit = 0.004
    sc = DEFAULT.replace(correction=SeamCorrection(0.1, limit))
    r = track("ttr", PAPER, sc)
    speed = np.linalg.norm(np.diff(r.correction, axis=0), axis=1) / r.dt
    assert speed.max() <= limit * (1 + 1e-9)
    assert speed.max() >= 0.99 * limit
    # at 4 mm/s the 2 mm shift takes at least half a second to correct
    assert r.settling_time() > 0.45


def test_without_numba_the_same_code_runs_interpreted_with_the_same_result(tmp_path):
    import os
    import subprocess
    import sys

    script = tmp_path / "run.py"
    script.write_text(
        "import sys, numpy as np\n"
        "from serialdyn.control import DEFAULT, Controller, SeamSensor, track\n"
        "sc = DEFAULT.replace(controller=Controller(rate=100.0), seam_sensor=SeamSensor(rate=100.0))\n"
        f"np.save(sys.argv[1], track('ttr', {str(PAPER)!r}, sc).q)\n")
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
    res = subprocess.run([sys.executable, str(script), str(tmp_path / "q.npy")], env=env, capture_output=True,
                         text=True, timeout=600, check=False)
    assert res.returncode == 0, res.stderr
    sc = DEFAULT.replace(controller=Controller(rate=100.0), seam_sensor=SeamSensor(rate=100.0))
    assert np.abs(np.load(tmp_path / "q.npy") - track("ttr", PAPER, sc).q).max() <= 1e-12

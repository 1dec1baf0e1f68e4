"""Inverse dynamics by the principle of virtual powers, eq. (20)-(21) of the seed paper.

Each body k contributes the wrench of its inertia forces minus its weight, reduced at O_k in frame
k (eq. 21, generalised to a body of any shape):

.. math::
    F_{k0} = m_k\\left[\\gamma_{k0} + (\\tilde\\omega_{k0}^2 + \\tilde\\varepsilon_{k0}) r_k^C
        - a_{k0}\\,g_0\\right],\\qquad
    M_{k0} = m_k \\tilde r_k^C (\\gamma_{k0} - a_{k0} g_0) + \\hat J_k \\varepsilon_{k0}
        + \\tilde\\omega_{k0} \\hat J_k \\omega_{k0},

with ``g_0`` the gravity vector in T0 (the paper's ``-g u3``) and ``J^_k`` the inertia about O_k.
The virtual power of these wrenches and of the actuators vanishes for every virtual motion; the
virtual motion of joint j alone gives its actuator force (eq. 20):
``Q_j = u3 . sum_{k>=j} a_{kj}^T F_k0`` for a prismatic joint and
``Q_j = u3 . sum_{k>=j} a_{kj}^T (M_k0 + r~_{kj} F_k0)`` for a revolute one, accumulated from
the last body inwards as the paper's nested ``a_21^T a_32^T F_30``.
"""

from __future__ import annotations

import threading
import weakref
from collections.abc import Sequence
from typing import Any

import numpy as np

from serialdyn import _vec as V
from serialdyn.dynamics.common import JointForces, Method, check_finite
from serialdyn.kinematics import ChainState, chain_state
from serialdyn.model import JointType, Robot
from serialdyn.motion.core import Motion
from serialdyn.parallel import cpu_count, run_chunks

DEFAULT_CHUNK = 8192
"""Samples evaluated together: large enough to amortise Python overhead, small enough for cache."""


def body_wrenches(bodies: Sequence[Any], state: ChainState, gravity: Any) -> tuple[list[V.Vec], list[V.Vec]]:
    """The wrenches ``(F_k0, M_k0)`` of eq. (21), per body, in frame k (N and N m)."""
    forces: list[V.Vec] = []
    moments: list[V.Vec] = []
    g = V.as_vec(gravity)
    for k, body in enumerate(bodies):
        g = V.mat_vec(state.a_kk1[k], g)
        m = body.mass
        c = V.as_vec(body.com)
        inertia = V.as_mat(body.inertia)
        w, e = state.omega[k], state.epsilon[k]
        lin = V.vsub(state.gamma[k], g)
        acc_c = V.vadd(lin, V.vadd(V.cross(e, c), V.cross(w, V.cross(w, c))))
        forces.append(V.vscale(m, acc_c))
        moments.append(V.vadd(V.vscale(m, V.cross(c, lin)),
                              V.vadd(V.mat_vec(inertia, e), V.cross(w, V.mat_vec(inertia, w)))))
    return forces, moments


def virtual_powers_components(bodies: Sequence[Any], state: ChainState, gravity: Any) -> list:
    """Actuator forces and torques of eq. (20), one scalar per joint, from the recursion state."""
    forces, moments = body_wrenches(bodies, state, gravity)
    n = len(forces)
    q_out: list = [0] * n
    f_acc, m_acc = forces[-1], moments[-1]
    for k in range(n - 1, -1, -1):
        if k < n - 1:
            a = state.a_kk1[k + 1]
            f_back = V.mat_t_vec(a, f_acc)
            m_acc = V.vadd(moments[k], V.vadd(V.mat_t_vec(a, m_acc), V.cross(state.r_kk1[k + 1], f_back)))
            f_acc = V.vadd(forces[k], f_back)
        q_out[k] = f_acc[2] if state.joints[k] is JointType.PRISMATIC else m_acc[2]
    return q_out


_PROGRAMS: dict[int, tuple[weakref.ref, V.Program]] = {}


def _recorded(robot: Robot) -> V.Program | None:
    entry = _PROGRAMS.get(id(robot))
    return entry[1] if entry is not None and entry[0]() is robot else None


def _program(robot: Robot) -> V.Program:
    """Eq. (3)-(21) recorded once per robot on traced joint variables: the array operations left
    after the exact zeros and ones of its constant rotations, offsets and inertias are skipped,
    without the quantities the forces do not need (frame orientations and origins in T0,
    velocities of the origins)."""
    program = _recorded(robot)
    if program is None:
        tape = V.Tape()
        n = robot.n
        leaves = [tape.variable() for _ in range(3 * n)]
        state = chain_state(robot.bodies, leaves[:n], leaves[n:2 * n], leaves[2 * n:])
        program = tape.program(virtual_powers_components(robot.bodies, state, robot.gravity))
        key = id(robot)
        _PROGRAMS[key] = (weakref.ref(robot), program)
        weakref.finalize(robot, _PROGRAMS.pop, key, None)
    return program


def recorded_operations(robot: Robot) -> int:
    """Array operations per chunk of samples of the robot's recorded recursion (ufunc calls; each
    sine or cosine counts as one)."""
    return _program(robot).operations


def _direct(robot: Robot):
    """The recursion evaluated as it runs, for motions too short to repay recording it."""
    n = robot.n

    def evaluate(values):
        q, dq, ddq = values[:n], values[n:2 * n], values[2 * n:]
        return virtual_powers_components(robot.bodies, chain_state(robot.bodies, q, dq, ddq), robot.gravity)

    return evaluate


def virtual_powers(robot: Robot, motion: Motion, chunk: int = DEFAULT_CHUNK, threads: int | None = None) -> JointForces:
    """Actuator forces and torques along ``motion`` by virtual powers (eq. 20-21).

    Motions longer than one chunk run the robot's recorded recursion (see
    :class:`serialdyn._vec.Tape`), which performs the same operations on the same operands as
    the recursion itself and gives the same result bit for bit.

    Parameters
    ----------
    robot : Robot
    motion : Motion
        With ``motion.n == robot.n``.
    chunk : int
        Samples evaluated together; the result does not depend on it.
    threads : int, optional
        Threads that share the chunks (default: the CPUs available to the process); the result
        does not depend on it.

    Returns
    -------
    JointForces
        ``Q`` of shape (N, n), in N or N m.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> forces = virtual_powers(ttr_robot(), ttr_motion(samples=201))
    >>> forces.Q.shape, abs(forces.Q).max(axis=0).round(5)
    ((201, 3), array([0.05112, 0.03084, 0.04234]))
    """
    motion.require_joints(robot)
    if chunk < 1:
        raise ValueError(f"chunk must be a positive number of samples, got {chunk}")
    if threads is not None and threads < 1:
        raise ValueError(f"threads must be a positive number, got {threads}")
    samples, n = motion.samples, robot.n
    program = _recorded(robot) or (_program(robot) if samples > chunk else None)
    out = np.empty((samples, n))
    columns = (motion.q, motion.dq, motion.ddq)
    starts = range(0, samples, chunk)
    local = threading.local()

    def evaluate(start: int) -> None:
        stop = min(start + chunk, samples)
        values = [c[start:stop, k] for c in columns for k in range(n)]
        if program is None:
            # Contiguous like the recorded program's inputs, so that NumPy takes the same loops.
            results = _direct(robot)([np.ascontiguousarray(v) for v in values])
        else:
            bound = local.__dict__.setdefault("bound", {})
            if stop - start not in bound:
                bound[stop - start] = program.bind(stop - start)
            results = bound[stop - start](values)
        for j, value in enumerate(results):
            out[start:stop, j] = value

    run_chunks(evaluate, starts, cpu_count() if threads is None else threads)
    check_finite(out, robot.joint_names, motion.t, f"{robot.name}: virtual-powers force", robot=robot,
                 motion=motion)
    return JointForces.of(robot, motion.t, out, Method.VIRTUAL_POWERS.value)

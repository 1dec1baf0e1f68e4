"""The seed paper's case from Python: actuator forces of the TTR robot along the weld.

Run: python examples/ttr_forces.py
"""

import numpy as np

from serialdyn import body_kinematics, point_jacobian_0, singularities, virtual_powers
from serialdyn.robots.ttr import TTRParameters, ttr_closed_form_forces, ttr_motion, ttr_robot
from serialdyn.sizing import actuator_sizing

params = TTRParameters()  # the paper's numerical application, SI units
robot = ttr_robot(params)
motion = ttr_motion(params, span="quarter", weaving=True)  # 801 samples over 0..8 s

forces = virtual_powers(robot, motion)  # eq. 20-21; forces.Q has shape (801, 3): f10 [N], f21 [N], m32 [N m]
sizing = actuator_sizing(forces, motion)
for name, peak, rms in zip(forces.actuator_names, sizing.peak, sizing.rms, strict=True):
    print(f"{name:9s} peak {peak:.5f}  rms {rms:.5f}")

closed = ttr_closed_form_forces(params, motion).Q
print("largest difference to the closed form:", np.abs(forces.Q - closed).max())

kin = body_kinematics(robot, motion)  # a_k0, origins, omega, epsilon, v, gamma of each body
print("O3 at the end of the weld [m]:", kin.origin_0[-1, 2])

sing = singularities(point_jacobian_0(robot, motion, "G")[:, :3], motion.t)
print("singular instants [s]:", sing.instants)

"""The weld pipeline as a library: :func:`weld` follows a seam with a robot and returns a
:class:`WeldResult` with the motion, the actuator forces, their sizing and the diagnostics."""

from serialdyn.weld.pipeline import WeldError, joint_index, tool_point, weld
from serialdyn.weld.result import WeldResult

__all__ = ["WeldError", "WeldResult", "joint_index", "tool_point", "weld"]

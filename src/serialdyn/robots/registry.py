"""What a type of robot offers beyond the general algorithms, and how general code asks for it.

A robot type (the TTR robot of the seed paper, for instance) registers a recogniser in
:data:`serialdyn.robots.ROBOT_TYPES`: a function that reads a :class:`serialdyn.model.Robot` and
returns its :class:`Capabilities`, or None when the robot is not of that type. The recogniser looks
at the robot's structure, not at its name, so that a robot read from a description file is
recognised as well as a built-in one. General code (inverse kinematics, the symbolic command, the
weld pipeline) calls :func:`serialdyn.robots.capabilities` and uses what is offered; every field
is optional.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class Capabilities:
    """The offers of one robot, as recognised by its type.

    Attributes
    ----------
    kind : str
        Name of the robot type (``"ttr"``).
    parameters : object
        The type's parameters read from the robot (``TTRParameters`` for the TTR robot).
    seam_point : str or None
        The point that follows a seam by default (a robot point name or ``O<k>``); None: the tip.
    actuator_names : tuple of str or None
        Names of the actuator outputs, in joint order (``f10, f21, m32``).
    closed_form_ik : callable or None
        ``closed_form_ik(point, orientation) -> solve`` where ``solve(target) -> IKSolution`` is
        a closed-form inverse kinematics for that :class:`~serialdyn.model.BodyPoint` (with a held
        orientation when ``orientation``), or None where none applies.
    closed_form_ik_scope : str
        What the closed-form inverse kinematics covers, for error messages.
    symbolic_documents : callable or None
        ``symbolic_documents(symbols, digits, formats) -> {format: text}``: closed forms in the type's
        own notation, for each of ``formats`` (``"markdown"``, ``"latex"``, ``"python"``); ``symbols``
        is a list of parameter names or None for the type's default. Raises
        :class:`serialdyn.symbolic.SymbolError` for unknown names.
    symbolic_parameters : tuple of str
        The parameter names ``symbolic_documents`` accepts.
    time_kernel : callable or None
        ``time_kernel(weaving=True, directory=None) -> Kernel``: the actuator forces of the type's
        reference motion as one compiled closed form of time.
    notes : mapping of str to str
        Remarks for reports, by topic (``"tip_singularity"``).

    Examples
    --------
    >>> offer = Capabilities("slide", actuator_names=("f1",), notes={"tip_singularity": "never"})
    >>> offer.ik_solver("G") is None, offer.actuator_names
    (True, ('f1',))
    >>> from serialdyn.robots import capabilities
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> capabilities(ttr_robot()).seam_point
    'O3'
    """

    kind: str
    parameters: Any = None
    seam_point: str | None = None
    actuator_names: tuple[str, ...] | None = None
    closed_form_ik: Callable[..., Callable[..., Any] | None] | None = None
    closed_form_ik_scope: str = ""
    symbolic_documents: Callable[..., dict[str, str]] | None = None
    symbolic_parameters: tuple[str, ...] = ()
    time_kernel: Callable[..., Any] | None = None
    notes: Mapping[str, str] = field(default_factory=dict)

    def ik_solver(self, point, orientation: bool = False):
        """The closed-form solver for ``point`` (``solve(target) -> IKSolution``), or None."""
        return None if self.closed_form_ik is None else self.closed_form_ik(point, orientation)

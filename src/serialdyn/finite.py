"""The one guard against non-finite results: :func:`guard` finds the first NaN or infinity of a
result and names the quantity, the sample and its time, and the inputs that led to it.

Inputs are checked where they enter (finite, in range); a result can still overflow when finite
inputs are extreme together, a mass of 1e9 kg with an acceleration of 1e300 rad/s^2, a time law of a
microsecond. The guard then lists the inputs at the failing sample with the largest magnitudes,
each with where it came from (a parameter, a file and its line) when that is known: those are the
ones to reduce. A caller that knows more (the file a motion was read from) adds it with
:meth:`NonFiniteError.located`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np

SHOWN_INPUTS = 3
"""Inputs named in the message, the largest first."""

OVERFLOW_NEAR = 1e306
"""A product above this is within a factor 100 of the largest double (1.8e308): an input whose
product with the largest input reaches it is named beside it."""


@dataclass(frozen=True)
class Source:
    """An input of a computation, to trace a non-finite result back to.

    Attributes
    ----------
    name : str
        What it is, as the user wrote it: ``dphi32``, ``parameter m3``, ``mass of body 'l2'``.
    values : ndarray, shape (N,) or ()
        Its value at each sample (time first), or one value for all samples.
    unit : str
        SI unit of the values (``kg``, ``rad/s``).
    where : str
        Where it was given (``robot.urdf``, ``--speed``), or ``""``.

    Examples
    --------
    >>> import numpy as np
    >>> Source("dphi32", np.array([0.5, 2.0]), "rad/s").at(1)
    2.0
    """

    name: str
    values: np.ndarray
    unit: str = ""
    where: str = ""

    def at(self, sample: int) -> float:
        values = np.asarray(self.values, dtype=float)
        return float(values if values.ndim == 0 else values[sample])


class NonFiniteError(FloatingPointError):
    """A result with a NaN or an infinity, computed from finite inputs.

    Attributes
    ----------
    quantity : str
        The result (``ttr: virtual-powers force``).
    sample : int
        The first sample (0-based) with a non-finite value.
    t : float or None
        Its time, s.
    column : str
        The entry (``joint 'lambda10'``), or ``""``.
    culprits : tuple of str
        The largest inputs at that sample, as the message names them.

    Examples
    --------
    >>> import numpy as np
    >>> try:
    ...     guard(np.array([[np.nan]]), "force", columns=["joint 'j1'"])
    ... except NonFiniteError as exc:
    ...     print(exc.located("motion.csv:2"))
    motion.csv:2: force: non-finite value for joint 'j1' (nan) at sample 0, computed from finite inputs
    """

    def __init__(self, message: str, *, quantity: str, sample: int, t: float | None, column: str,
                 culprits: tuple[str, ...]):
        super().__init__(message)
        self.quantity, self.sample, self.t, self.column, self.culprits = quantity, sample, t, column, culprits

    def shifted(self, offset: int) -> NonFiniteError:
        """The same error for a chunk of samples that starts at sample ``offset`` of the whole run:
        its sample counted from the run's first.

        Examples
        --------
        >>> import numpy as np
        >>> try:
        ...     guard(np.array([[0.0], [np.nan]]), "force")
        ... except NonFiniteError as exc:
        ...     print(exc.shifted(1000))
        force: non-finite value (nan) at sample 1001, computed from finite inputs
        """
        sample = self.sample + offset
        message = str(self).replace(f" at sample {self.sample}", f" at sample {sample}", 1)
        return NonFiniteError(message, quantity=self.quantity, sample=sample, t=self.t, column=self.column,
                              culprits=self.culprits)

    def located(self, where: str) -> NonFiniteError:
        """The same error with ``where`` (``motion.csv:4``, the row of the failing sample) in front."""
        return NonFiniteError(f"{where}: {self}", quantity=self.quantity, sample=self.sample, t=self.t,
                              column=self.column, culprits=self.culprits)


def guard(values: np.ndarray, quantity: str, *, t: np.ndarray | None = None, columns: Sequence[str] = (),
          sources: Iterable[Source] | Callable[[], Iterable[Source]] = ()) -> None:
    """Raise :class:`NonFiniteError` at the first non-finite entry of ``values``, else nothing.

    Parameters
    ----------
    values : ndarray, shape (N, ...)
        The result, time first.
    quantity : str
        Its name in the message.
    t : ndarray, shape (N,), optional
        Time of each sample, s.
    columns : sequence of str, optional
        Names of the entries of a sample (flattened), e.g. ``joint 'j1'``.
    sources : iterable of Source, or a function returning one
        The inputs the result depends on (a function is called only when a value is not finite).

    Examples
    --------
    >>> import numpy as np
    >>> speed = Source("speed", np.array(1e200), "m/s", "--speed")
    >>> try:
    ...     guard(np.array([[1.0], [np.inf]]), "force", t=np.array([0.0, 0.5]), columns=["joint 'j1'"],
    ...           sources=[speed])
    ... except NonFiniteError as exc:
    ...     print(exc.sample, exc.t, exc.column, exc.culprits)
    1 0.5 joint 'j1' ('speed = 1e+200 m/s (--speed)',)
    """
    values = np.asarray(values)
    finite = np.isfinite(values)
    if finite.all():
        return
    index = tuple(int(i) for i in np.argwhere(~finite)[0])
    sample = index[0]
    flat = int(np.ravel_multi_index(index[1:], values.shape[1:])) if values.ndim > 1 else 0
    column = columns[flat] if flat < len(columns) else ""
    when = None if t is None else float(np.asarray(t)[sample])
    found = list(sources() if callable(sources) else sources)
    broken = [s for s in found if not math.isfinite(s.at(sample))]
    culprits = tuple(_describe(s, sample) for s in (broken[:SHOWN_INPUTS] or _largest(found, sample)))
    what = f"{quantity}: non-finite value" + (f" for {column}" if column else "") + f" ({float(values[index])!r})"
    what += f" at sample {sample}" + ("" if when is None else f" (t = {when!r} s)")
    if broken:
        what += "; non-finite input: " + ", ".join(culprits)
    else:
        what += ", computed from finite inputs"
        if culprits:
            what += "; the largest at that sample: " + ", ".join(culprits)
    raise NonFiniteError(what, quantity=quantity, sample=sample, t=when, column=column, culprits=culprits)


def _largest(sources: list[Source], sample: int) -> list[Source]:
    """The finite inputs of largest magnitude at ``sample`` (those that overflow first)."""
    ranked = sorted((s for s in sources if s.at(sample) != 0.0), key=lambda s: -abs(s.at(sample)))[:SHOWN_INPUTS]
    top = abs(ranked[0].at(sample)) if ranked else 0.0
    if top > 1.0:
        # Overflow takes a product of large values: the largest with itself, or with another one
        # that brings the product near the largest double.
        floor = min(math.sqrt(top), OVERFLOW_NEAR / top)
        ranked = [s for s in ranked if abs(s.at(sample)) >= floor]
    return ranked


def _describe(source: Source, sample: int) -> str:
    unit = f" {source.unit}" if source.unit else ""
    where = f" ({source.where})" if source.where else ""
    return f"{source.name} = {source.at(sample):.6g}{unit}{where}"


def robot_sources(robot) -> list[Source]:
    """The constants of ``robot`` that scale its dynamics: each body's mass, largest offset and
    centre-of-mass distance, largest inertia entry, and gravity.

    Examples
    --------
    >>> from serialdyn.robots import ttr_robot
    >>> [s.name for s in robot_sources(ttr_robot())][:3]
    ['gravity', "mass of body 'bar'", "offset of body 'bar'"]"""
    out = [Source("gravity", np.array(float(np.abs(robot.gravity).max())), "m/s^2")]
    for b in robot.bodies:
        what = f"body {b.name!r}"
        out += [Source(f"mass of {what}", np.array(b.mass), "kg"),
                Source(f"offset of {what}", np.array(float(np.abs(b.offset).max())), "m"),
                Source(f"centre of mass of {what}", np.array(float(np.abs(b.com).max())), "m"),
                Source(f"inertia of {what}", np.array(float(np.abs(b.inertia).max())), "kg m^2")]
    return out


def motion_sources(robot, motion) -> list[Source]:
    """The joint values, rates and accelerations of ``motion`` by the robot's joint names.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> [(s.name, s.unit) for s in motion_sources(ttr_robot(), ttr_motion(samples=3))][::3]
    [('lambda10', 'm'), ('dlambda10', 'm/s'), ('ddlambda10', 'm/s^2')]"""
    from serialdyn.model import joint_units

    units = joint_units(robot)
    out = []
    for order, (prefix, arr) in enumerate((("", motion.q), ("d", motion.dq), ("dd", motion.ddq))):
        rate = units.rate(order)
        out += [Source(f"{prefix}{name}", arr[:, j], rate[j]) for j, name in enumerate(robot.joint_names)]
    return out


def dynamics_sources(robot, motion) -> Callable[[], list[Source]]:
    """The inputs of a dynamics result along ``motion``: the motion and the robot's constants.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> sources = dynamics_sources(ttr_robot(), ttr_motion(samples=3))  # called only on a failure
    >>> len(sources())
    22"""
    return lambda: motion_sources(robot, motion) + robot_sources(robot)

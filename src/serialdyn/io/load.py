"""``load_robot``: one entry point for every description format."""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

from serialdyn.io.errors import DescriptionError
from serialdyn.model import Robot

SUFFIXES = (".toml", ".urdf", ".csv")
"""File types ``load_robot`` reads: native or DH TOML, URDF, DH CSV."""


def load_robot(spec: str | os.PathLike, *, tip: str | None = None, lock: Mapping[str, float] | None = None) -> Robot:
    """Read a robot description.

    Parameters
    ----------
    spec : str or path
        A ``.toml`` file (native format, or a DH table when it has a ``convention`` key), a ``.urdf``
        file, a ``.csv`` DH table, or a robot name (:func:`serialdyn.robots.robot_names`): a built-in
        model (``ttr``), a description shipped with serialdyn (``puma560``), or a robot of the
        ``example-robot-data`` package when it is installed (``ur5``, ``panda``).
    tip : str, optional
        URDF only: the link that ends the chain (a moving link, or a fixed link that becomes the
        robot's tip point). Needed when the tree branches; joints off the chain must be locked.
        An ``example-robot-data`` robot has a default (``tool0`` for the UR arms, the hand's tool
        centre point ``panda_hand_tcp`` for Panda).
    lock : mapping of str to float, optional
        URDF only: joints held at a value (rad or m), merged into their parent like fixed joints.
        Panda's fingers are locked at 0 by default.

    Returns
    -------
    Robot

    Raises
    ------
    DescriptionError
        For a missing or unreadable file and any malformed content, with the file and the line
        (TOML, CSV) or element (URDF).

    Examples
    --------
    >>> load_robot("ttr").actuator_names
    ('f10', 'f21', 'm32')
    >>> load_robot("examples/robots/puma560.toml").n
    6
    """
    text_spec = os.fspath(spec)
    path = Path(text_spec)
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        if isinstance(spec, str):
            named = _named(spec, tip, lock)
            if named is not None:
                return named
        from serialdyn.robots import robot_names

        names = ", ".join(robot_names())
        if not suffix:
            raise DescriptionError(f"not a file and not a robot name; robot names: {names}", file=text_spec)
        raise DescriptionError(f"unsupported file type {suffix!r}; expected one of {', '.join(SUFFIXES)} or a "
                               f"robot name ({names})", file=text_spec)
    if not path.is_file():
        raise DescriptionError("no such file", file=text_spec)
    if suffix != ".urdf" and (tip is not None or lock):
        raise DescriptionError("tip and lock apply to URDF files only", file=text_spec)
    if suffix == ".urdf":
        from serialdyn.io.urdf import load_urdf

        return load_urdf(path, tip=tip, lock=lock)
    if suffix == ".toml":
        from serialdyn.io._toml import read_toml

        source = read_toml(text_spec)
        if "convention" in source.data or "link" in source.data:
            from serialdyn.io.dh import load_dh_toml

            return load_dh_toml(text_spec, source)
        from serialdyn.io.native import load_native

        return load_native(text_spec, source)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as exc:
        raise DescriptionError(f"not UTF-8 text (byte {exc.start})", file=text_spec) from None
    except OSError as exc:
        raise DescriptionError(f"cannot read: {exc.strerror}", file=text_spec) from None
    from serialdyn.io.dh import load_dh_csv

    return load_dh_csv(text_spec, text)


def _named(name: str, tip: str | None, lock: Mapping[str, float] | None) -> Robot | None:
    """The robot of a name, or None when no robot has it."""
    from serialdyn import data
    from serialdyn.robots import BUILTIN, EXAMPLE_ROBOT_DATA, example_robot_data_file

    shipped = None if name in BUILTIN else data.path("robots", name)
    if name in BUILTIN or shipped is not None:
        if tip is not None or lock:
            raise DescriptionError("tip and lock apply to URDF files only", file=name)
        return BUILTIN[name]() if name in BUILTIN else load_robot(shipped)
    entry = EXAMPLE_ROBOT_DATA.get(name)
    if entry is None:
        return None
    path = example_robot_data_file(entry.urdf)
    if path is None:
        raise DescriptionError(f"robot {name!r} is a URDF of the example-robot-data package, which is not "
                               f"installed; install it with: pip install 'serialdyn[robots]'", file=name)
    from serialdyn.io.urdf import load_urdf

    return load_urdf(path, tip=entry.tip if tip is None else tip, lock=dict(entry.lock) if lock is None else lock)

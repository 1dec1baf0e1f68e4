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
        file, a ``.csv`` DH table, or the name of a built-in robot (``serialdyn.robots.BUILTIN``).
    tip : str, optional
        URDF only: the link that ends the chain (a moving link, or a fixed link that becomes the
        robot's tip point). Needed when the tree branches; joints off the chain must be locked.
    lock : mapping of str to float, optional
        URDF only: joints held at a value (rad or m), merged into their parent like fixed joints.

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
        from serialdyn.robots import BUILTIN

        if isinstance(spec, str) and spec in BUILTIN:
            if tip is not None or lock:
                raise DescriptionError("tip and lock apply to URDF files only", file=spec)
            return BUILTIN[spec]()
        if not suffix:
            raise DescriptionError(f"not a file and not a built-in robot; built-in robots: {', '.join(BUILTIN)}",
                                   file=text_spec)
        raise DescriptionError(f"unsupported file type {suffix!r}; expected one of {', '.join(SUFFIXES)} or a "
                               f"built-in robot name ({', '.join(BUILTIN)})", file=text_spec)
    if not path.is_file():
        raise DescriptionError("no such file", file=text_spec)
    if suffix != ".urdf" and (tip is not None or lock):
        raise DescriptionError("tip and lock apply to URDF files only", file=text_spec)
    if suffix == ".urdf":
        from serialdyn.io.urdf import load_urdf

        return load_urdf(path, tip=tip, lock=lock)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as exc:
        raise DescriptionError(f"not UTF-8 text (byte {exc.start})", file=text_spec) from None
    except OSError as exc:
        raise DescriptionError(f"cannot read: {exc.strerror}", file=text_spec) from None
    if suffix == ".csv":
        from serialdyn.io.dh import load_dh_csv

        return load_dh_csv(text_spec, text)
    from serialdyn.io import _toml

    source = _toml.Source(text_spec, text)
    if "convention" in source.data or "link" in source.data:
        from serialdyn.io.dh import load_dh_toml

        return load_dh_toml(text_spec, source)
    from serialdyn.io.native import load_native

    return load_native(text_spec, text, source)

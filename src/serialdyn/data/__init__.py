"""Files shipped with serialdyn, addressable by name: seam files (``seams/``) and robot
descriptions (``robots/``), all in TOML.

``serialdyn weld ttr --seam paper`` reads ``seams/paper.toml`` and ``serialdyn check puma560``
reads ``robots/puma560.toml`` from here, from any directory. In the repository, ``examples/seams``,
``examples/robots`` and ``examples/ttr.toml`` are links to these same files.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

KINDS = ("seams", "robots")
"""The kinds of shipped files, one folder each."""


def _folder(kind: str) -> Path:
    if kind not in KINDS:
        raise ValueError(f"unknown kind of data {kind!r}; expected one of {', '.join(KINDS)}")
    return Path(str(resources.files(__name__) / kind))


def names(kind: str) -> tuple[str, ...]:
    """The names of the shipped files of a kind (``"seams"`` or ``"robots"``), sorted.

    Examples
    --------
    >>> "paper" in names("seams") and "puma560" in names("robots")
    True
    """
    return tuple(sorted(p.stem for p in _folder(kind).glob("*.toml")))


def path(kind: str, name: str) -> Path | None:
    """The shipped file ``name`` (with or without ``.toml``) of a kind, or None if there is none."""
    stem = name[:-5] if name.endswith(".toml") else name
    if not stem or "/" in stem or "\\" in stem or stem.startswith("."):
        return None
    found = _folder(kind) / f"{stem}.toml"
    return found if found.is_file() else None

"""Files shipped with serialdyn, addressable by name: seam files (``seams/``), robot
descriptions (``robots/``), closed-loop tracking scenarios (``scenarios/``) and sweep studies
(``studies/``), all in TOML.

``serialdyn weld ttr --seam paper`` reads ``seams/paper.toml``, ``serialdyn check puma560``
reads ``robots/puma560.toml``, ``serialdyn track ttr --seam paper --scenario ttr_disturbed``
reads ``scenarios/ttr_disturbed.toml`` and ``serialdyn sweep ... --study ttr_weave_frequency``
reads ``studies/ttr_weave_frequency.toml`` from here, from any directory. In the repository,
``examples/seams``, ``examples/robots``, ``examples/scenarios``, ``examples/studies`` and
``examples/ttr.toml`` are links to these same files.
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

KINDS = ("seams", "robots", "scenarios", "studies")
"""The kinds of shipped files, one folder each."""


def _folder(kind: str) -> Path:
    if kind not in KINDS:
        raise ValueError(f"unknown kind of data {kind!r}; expected one of {', '.join(KINDS)}")
    return Path(str(resources.files(__name__) / kind))


def names(kind: str) -> tuple[str, ...]:
    """The names of the shipped files of a kind (one of :data:`KINDS`), sorted.

    Examples
    --------
    >>> "paper" in names("seams") and "puma560" in names("robots")
    True
    """
    return tuple(sorted(p.stem for p in _folder(kind).glob("*.toml")))


def path(kind: str, name: str) -> Path | None:
    """The shipped file ``name`` (with or without ``.toml``) of a kind, or None if there is none.

    Examples
    --------
    >>> path("scenarios", "ttr_disturbed").name
    'ttr_disturbed.toml'
    >>> path("studies", "no_such_study") is None
    True
    """
    stem = name[:-5] if name.endswith(".toml") else name
    if not stem or "/" in stem or "\\" in stem or stem.startswith("."):
        return None
    found = _folder(kind) / f"{stem}.toml"
    return found if found.is_file() else None


def find(kind: str, spec: str | os.PathLike) -> Path | None:
    """The file ``spec`` names: the file itself when it exists or ``spec`` has a folder part, else
    the shipped file of that name (``ttr_disturbed`` or ``ttr_disturbed.toml``), else None.

    A folder named like a shipped file (an output folder, say) does not hide it.

    Examples
    --------
    >>> find("studies", "ttr_weave_frequency").parent.name
    'studies'
    >>> find("scenarios", "some/where/mine.toml")
    PosixPath('some/where/mine.toml')
    >>> find("scenarios", "no_such_scenario") is None
    True
    """
    given = Path(spec)
    if given.is_file() or given.parent != Path("."):
        return given
    return path(kind, os.fspath(spec))

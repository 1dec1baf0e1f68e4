"""The located input errors: a file that cannot be used, with where and what was expected."""

from __future__ import annotations

import os


class InputError(ValueError):
    """An input file (or option) that cannot be used, with where and what was expected.

    The message reads ``FILE:LINE: ELEMENT: WHAT`` (the parts that are known), as a compiler
    reports an error, so that an editor can jump to it. Every reader of input files raises a
    subclass of it: :class:`DescriptionError` for robot descriptions and data files,
    :class:`serialdyn.motion.seamfile.SeamFileError` for seam files.

    Attributes
    ----------
    file : str or None
        Path of the file, as given.
    line : int or None
        1-based line of the offending key, table, row or XML element, when known.
    element : str or None
        The element: ``body 3 ('arm')``, ``[seam]``, ``joint 'elbow_joint'``, ``column 'dq2'``, or
        the command-line option that gave the value (``--speed``).
    what : str
        What is wrong and what was expected (after the key, when there is one: ``mass: expected a
        number, got the string 'heavy'``).

    Examples
    --------
    >>> err = InputError("mass: expected a number, got 'heavy'", file="arm.toml", line=3, element="body 2")
    >>> print(err)
    arm.toml:3: body 2: mass: expected a number, got 'heavy'
    >>> err.file, err.line, isinstance(err, ValueError)
    ('arm.toml', 3, True)
    """

    def __init__(self, what: str, *, file: str | os.PathLike | None = None, line: int | None = None,
                 element: str | None = None):
        self.what = what
        self.file = None if file is None else os.fspath(file)
        self.line = line
        self.element = element
        where = []
        if self.file is not None:
            where.append(self.file + (f":{line}" if line is not None else ""))
        parts = where + ([element] if element else []) + [what]
        super().__init__(": ".join(parts))


class DescriptionError(InputError):
    """A robot description or data file that cannot be used (see :class:`InputError`).

    Examples
    --------
    >>> err = DescriptionError("expected a number, got 'heavy'", file="arm.toml", line=3, element="body 2 ('arm')")
    >>> print(err)
    arm.toml:3: body 2 ('arm'): expected a number, got 'heavy'
    >>> from serialdyn.io import load_robot
    >>> try:
    ...     load_robot("examples/seams/paper.toml")
    ... except DescriptionError as exc:
    ...     print(exc.file, exc.line)
    examples/seams/paper.toml 9
    """


class DescriptionWarning(UserWarning):
    """Something a loader did on its own that the user should know: joints it locked, non-physical
    inertias it dropped because they change no joint force. The command prints it as a note."""

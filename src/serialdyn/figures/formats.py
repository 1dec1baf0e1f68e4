"""The file formats figures are written in (no matplotlib needed to parse them)."""

from __future__ import annotations

FORMATS = ("png", "svg", "pdf", "eps")
"""Formats :func:`serialdyn.figures.render` writes."""

DEFAULT_FORMATS = ("png", "svg")


def parse_formats(text: str) -> tuple[str, ...]:
    """``"png,svg,pdf"`` to ``("png", "svg", "pdf")``; raises ValueError naming the bad entry.

    Examples
    --------
    >>> parse_formats("png, SVG,png")
    ('png', 'svg')
    >>> try:
    ...     parse_formats("png,jpg")
    ... except ValueError as exc:
    ...     print(str(exc).split(";")[0])
    --formats 'png,jpg': 'jpg' is not a figure format
    """
    out: list[str] = []
    for item in text.split(","):
        fmt = item.strip().lower()
        if fmt not in FORMATS:
            raise ValueError(f"--formats {text!r}: {item.strip()!r} is not a figure format; expected a "
                             f"comma-separated list of {', '.join(FORMATS)}")
        if fmt not in out:
            out.append(fmt)
    return tuple(out)

"""Figures of the symbolic path: the operations per sample of the inverse dynamics
(:class:`serialdyn.opcounts.OpCountReport`) and the size of each closed form
(:class:`serialdyn.closed_form.SymbolicResult`)."""

from __future__ import annotations

import re
from collections import Counter

import numpy as np
from matplotlib.figure import Figure

from serialdyn.figures.core import case_title, color, new_figure

OPERATIONS = (("additions", "add"), ("multiplications", "mul"), ("divisions", "div"), ("negations", "neg"),
              ("trig", "sin/cos"))
"""The operation kinds of :class:`serialdyn.codegen.OpCount` drawn, with their labels."""

_INTERMEDIATE = re.compile(r"x_\d+\Z")


def opcount_figure(report) -> Figure:
    """Operations per sample by kind: the raw recursion, the generated kernel (where it was derived)
    and the published recursive Newton-Euler figures (multiplications and additions only), one group
    of horizontal bars per kind, each bar labelled with its count.

    Examples
    --------
    >>> from serialdyn.figures.symbolic import opcount_figure
    >>> from serialdyn.opcounts import opcount
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> fig = opcount_figure(opcount(ttr_robot()))
    >>> for bars in fig.axes[0].containers:  # add, mul, div, neg, sin/cos
    ...     print(bars.get_label(), [int(bar.get_width()) for bar in bars])
    raw recursion [19, 33, 0, 16, 2]
    generated kernel (CSE) [8, 15, 0, 1, 2]
    published RNE, n = 3 [345, 402]
    """
    mul, add = report.published
    series = [(label, [getattr(c, kind) for kind, _ in OPERATIONS])
              for label, c in (("raw recursion", report.recursion), ("generated kernel (CSE)", report.generated))
              if c is not None]
    # The published table gives multiplications and additions only: the other kinds get no bar.
    series.append((f"published RNE, n = {report.robot.n}", [add, mul, None, None, None]))
    fig = new_figure(6.4, 1.0 + 0.32 * len(OPERATIONS) * len(series))
    ax = fig.subplots()
    height = 0.8 / len(series)
    for k, (label, values) in enumerate(series):
        rows = [i for i, v in enumerate(values) if v is not None]
        y = np.array(rows) + (k - (len(series) - 1) / 2) * height
        bars = ax.barh(y, [values[i] for i in rows], height=height, color=color(k), label=label)
        ax.bar_label(bars, padding=2, fontsize="x-small")
    ax.set_yticks(range(len(OPERATIONS)), [label for _, label in OPERATIONS])
    ax.invert_yaxis()
    ax.set_xlabel("operations per sample")
    ax.margins(x=0.12)
    fig.legend(loc="outside lower center", ncols=len(series), fontsize="small")
    ax.grid(True, axis="x", alpha=0.3)
    kinds = Counter(b.joint.value for b in report.robot.bodies)
    case = f"{report.robot.name}: {report.robot.n} joints, " + ", ".join(f"{k} {kind}" for kind, k in kinds.items())
    if report.skipped:
        case += f"; {report.skipped}"
    case_title(fig, "Operations per sample of the inverse dynamics", case)
    return fig


def closed_form_sizes(python: str) -> list[tuple[str, list[tuple[str, int]], int, int]]:
    """The size of each equation of a closed-form document in its Python form (``# title`` lines, then
    ``name = expression`` lines; see :func:`serialdyn.symbolic.format_python`): per section, its title,
    ``(name, operations)`` for each force, and the count and total operations of its intermediate
    quantities ``x_i``. Operations are SymPy's ``count_ops`` of each right-hand side as written.

    Examples
    --------
    >>> from serialdyn.figures.symbolic import closed_form_sizes
    >>> closed_form_sizes("# forces\\nx_0 = sin(q)\\nf = 2*x_0 + dq**2\\ng = x_0\\n")
    [('forces', [('f', 3), ('g', 0)], 1, 1)]
    """
    import sympy

    sections: list[tuple[str, list[tuple[str, int]], int, int]] = []
    for line in python.splitlines():
        if line.startswith("#"):
            sections.append((line.lstrip("# ").strip(), [], 0, 0))
            continue
        name, sep, rhs = line.partition(" = ")
        if not sep:
            continue
        if not sections:
            sections.append(("", [], 0, 0))
        title, forces, count, ops = sections[-1]
        size = int(sympy.count_ops(sympy.sympify(rhs)))
        if _INTERMEDIATE.match(name):
            sections[-1] = (title, forces, count + 1, ops + size)
        else:
            forces.append((name, size))
    return sections


def closed_form_figure(result) -> Figure:
    """The size of each closed form of a :class:`~serialdyn.closed_form.SymbolicResult`: one horizontal
    bar per actuator force (operations of its right-hand side), and one per section for its
    intermediate quantities together, coloured by section (the model's forms, the forms along a
    motion law).

    Examples
    --------
    >>> from serialdyn.closed_form import symbolic
    >>> from serialdyn.figures.symbolic import closed_form_figure
    >>> ax = closed_form_figure(symbolic("ttr", symbols=["none"])).axes[0]
    >>> [t.get_text() for t in ax.get_yticklabels()][:3]
    ['f10', 'f21', 'm32']
    """
    sections = closed_form_sizes(result.python)
    labels, values, colors, first = [], [], [], []
    for k, (_, forces, count, ops) in enumerate(sections):
        first.append(len(labels))
        for name, size in forces:
            labels.append(name)
            values.append(size)
            colors.append(color(k))
        if count:
            labels.append(f"{count} intermediates")
            values.append(ops)
            colors.append(color(k))
    fig = new_figure(6.4, 1.3 + 0.3 * max(len(labels), 1))
    ax = fig.subplots()
    bars = ax.barh(range(len(values)), values, color=colors)
    ax.bar_label(bars, padding=2, fontsize="x-small")
    # One legend entry per section, on its first bar.
    for k, (title, *_rest) in enumerate(sections):
        if first[k] < len(bars):
            bars[first[k]].set_label(title or "closed forms")
    ax.set_yticks(range(len(labels)), labels, fontsize="small")
    ax.invert_yaxis()
    ax.set_xlabel("operations (SymPy count_ops of each right-hand side)")
    ax.margins(x=0.12)
    ax.grid(True, axis="x", alpha=0.3)
    if len(sections) > 1:
        fig.legend(loc="outside lower center", fontsize="small")
    case_title(fig, f"Closed forms of {result.robot}: size of each equation",
               f"{len(result.equations)} equations")
    return fig

"""The variants of a study: every combination (grid), a seeded random draw, or a seeded Latin hypercube.

A variant's id is its index in the design, which depends on the study file alone: the same file gives
the same variants with the same ids on any machine, so that a sweep can be resumed and a serial run
compared with a distributed one.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from serialdyn.studies.study import Design, Study, Variable


def variant_values(study: Study) -> list[dict[str, float | str]]:
    """``{variable: value}`` for every variant, in the order of their ids (0, 1, ...).

    A grid takes every combination of the variables' values, the last variable varying fastest; a
    random design draws ``samples`` variants, each variable uniformly within its range or among its
    listed values (``numpy.random.default_rng(seed)``); a Latin-hypercube design
    (``scipy.stats.qmc.LatinHypercube``, seeded) puts one variant in each of ``samples`` equal slices
    of every variable's range, a listed variable taking the value whose slice of [0, 1) holds the draw.

    Examples
    --------
    >>> from serialdyn.studies import load_study, parse_study
    >>> grid = variant_values(load_study("ttr_weave_frequency"))  # 12 frequencies x 2 masses
    >>> len(grid), grid[:2]
    (24, [{'weave.frequency': 0.25, 'ttr.m3': 1.5}, {'weave.frequency': 0.25, 'ttr.m3': 3.0}])
    >>> drawn = parse_study('[design]\\ntype = "random"\\nsamples = 5\\nseed = 3\\n'
    ...                     '[variables]\\nbase.x = { min = 0.0, max = 1.0 }\\n[objectives]\\nenergy = "min"\\n')
    >>> values = [v["base.x"] for v in variant_values(drawn)]
    >>> len(values), all(0.0 <= x <= 1.0 for x in values), values == [v["base.x"] for v in variant_values(drawn)]
    (5, True, True)
    """
    names = study.names
    if study.design is Design.GRID:
        return [dict(zip(names, combo, strict=True))
                for combo in itertools.product(*(v.grid() for v in study.variables))]
    n = study.samples
    d = len(study.variables)
    if study.design is Design.RANDOM:
        u = np.random.default_rng(study.seed).random((n, d))
    else:
        from scipy.stats import qmc

        u = qmc.LatinHypercube(d=d, seed=np.random.default_rng(study.seed)).random(n)
    return [{v.name: _scale(v, float(u[i, j])) for j, v in enumerate(study.variables)} for i in range(n)]


def _scale(v: Variable, u: float) -> float | str:
    """The value at ``u`` in [0, 1) of a variable's range or list."""
    if v.values is not None:
        return v.values[min(math.floor(u * len(v.values)), len(v.values) - 1)]
    return v.low + u * (v.high - v.low)


def count(study: Study) -> int:
    """Number of variants, without listing them."""
    if study.design is Design.GRID:
        return math.prod(len(v.grid()) for v in study.variables)
    return study.samples

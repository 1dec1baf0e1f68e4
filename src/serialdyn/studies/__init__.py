"""Design studies: parameter sweeps and robot placement for a seam, on Dask.

A study file (``docs/sweeps.md``) names variables (robot parameters, masses, payload, travel speed,
weave, base placement), a design (grid, seeded random, Latin hypercube), objectives and constraints;
:func:`sweep` solves the weld of every variant with the weld pipeline, on a Dask cluster, and returns
a :class:`SweepResult`: one row of metrics per variant, the best variants, the Pareto front, maps.
"""

from serialdyn.studies.dataset import DatasetError
from serialdyn.studies.design import variant_values
from serialdyn.studies.result import SweepResult
from serialdyn.studies.run import sweep
from serialdyn.studies.study import Study, StudyError, load_study, parse_study
from serialdyn.studies.variant import Metric, metrics

__all__ = ["DatasetError", "Metric", "Study", "StudyError", "SweepResult", "load_study", "metrics", "parse_study",
           "sweep", "variant_values"]

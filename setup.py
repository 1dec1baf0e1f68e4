"""The one build setting pyproject.toml cannot state: the folder of NumPy's C headers, which the
one-state extension (src/serialdyn/_onestate.c) includes. Everything else is in pyproject.toml."""

import numpy
from setuptools import Extension, setup

# Optional: where no C compiler is at hand the install goes on without it, and one-state calls
# take the checked Python path (serialdyn.dynamics.single), with the same results.
setup(ext_modules=[Extension("serialdyn._onestate", ["src/serialdyn/_onestate.c"],
                             include_dirs=[numpy.get_include()], optional=True)])

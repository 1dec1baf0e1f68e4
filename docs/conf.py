"""Sphinx configuration: the guides are Markdown (MyST), the API reference comes from the
numpydoc docstrings. ``make docs`` builds it with warnings as errors."""

from serialdyn import __version__

project = "serialdyn"
author = "serialdyn developers"
copyright = "serialdyn developers, BSD-3-Clause"
release = version = __version__

extensions = ["myst_parser", "numpydoc", "sphinx.ext.autodoc", "sphinx.ext.mathjax"]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "figures/*.md"]
myst_heading_anchors = 3

autodoc_member_order = "bysource"
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_xref_param_type = False
numpydoc_validation_checks = set()

html_theme = "alabaster"
html_static_path = []

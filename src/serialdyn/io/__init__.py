"""Reading robot descriptions and writing results.

``load_robot`` reads native TOML, DH tables (TOML or CSV), URDF and built-in names into a
:class:`serialdyn.model.Robot`; every malformed input raises :class:`DescriptionError` naming the
file and the line or element. The loaders use the standard library only (``tomllib``, ``csv``,
``xml.parsers.expat``) and are imported when first needed. Every TOML input (robots, seams, and
any other file) is read by :func:`read_toml`, whose errors are :class:`InputError` instances
located at the file, line and key.
"""

from serialdyn.io._toml import Document, Table, parse_toml, read_input_text, read_toml
from serialdyn.io.errors import DescriptionError, InputError
from serialdyn.io.load import SUFFIXES, load_robot

__all__ = ["SUFFIXES", "DescriptionError", "Document", "InputError", "Table", "load_robot", "parse_toml",
           "read_input_text", "read_toml"]

"""Every public function and class of the API reference has a numpydoc Examples section with at
least one doctest line (pytest runs them: ``--doctest-modules`` over src/serialdyn), and
docs/api.rst lists every public module."""

import importlib
import inspect
import pkgutil
import re
from pathlib import Path

import pytest

import serialdyn

ROOT = Path(__file__).resolve().parents[1]
API = (ROOT / "docs" / "api.rst").read_text()
DOCUMENTED = dict(re.findall(r"^\.\. automodule:: (\S+)\n((?:   :\S+:.*\n)*)", API, re.M))

# The modules whose public names all carry examples; the others of docs/api.rst are to follow.
WITH_EXAMPLES = (
    "serialdyn.sizing",
    "serialdyn.jacobians",
    "serialdyn.dynamics",
    "serialdyn.dynamics.forward",
    "serialdyn.dynamics.single",
    "serialdyn.weld",
    "serialdyn.robots.ttr.case",
    "serialdyn.opcounts",
    "serialdyn.io.motion_csv",
    "serialdyn.checks",
    "serialdyn.closed_form",
    "serialdyn.kinematics",
    "serialdyn.diagnostics",
    "serialdyn.oracles",
    "serialdyn.figures.reduce",
    "serialdyn.model",
    "serialdyn.motion",
    "serialdyn.motion.torch",
    "serialdyn.ik",
    "serialdyn.symbolic",
    "serialdyn.codegen",
    "serialdyn.control",
    "serialdyn.figures.symbolic",
    "serialdyn.tolerance",
    "serialdyn.progress",
    "serialdyn.resources",
    "serialdyn.streaming",
    "serialdyn.io",
    "serialdyn.io.output",
    "serialdyn.io.tables",
    "serialdyn.robots",
    "serialdyn.robots.ttr",
    "serialdyn.weld.process",
    "serialdyn.studies",
    "serialdyn.studies.study",
    "serialdyn.studies.variant",
    "serialdyn.studies.run",
    "serialdyn.studies.result",
    "serialdyn.figures.core",
    "serialdyn.figures.check",
    "serialdyn.figures.ttr",
    "serialdyn.figures.weld",
    "serialdyn.report.scene",
    "serialdyn.figures",
    "serialdyn.report",
    "serialdyn.dynamics.compiled",
    "serialdyn.finite",
    "serialdyn.weld.spin",
)

# Packages the reference documents through their package page, and private or internal parts.
NOT_DOCUMENTED_SEPARATELY = re.compile(
    r"\._|^serialdyn\.(commands|cli|parallel|data|__main__)|^serialdyn\.(control|studies|report|figures|io|motion|weld|"
    r"robots|dynamics)\.\w+$")


def public_names(module_name: str) -> list[str]:
    module = importlib.import_module(module_name)
    members = re.search(r":members:(.*)", DOCUMENTED.get(module_name, ""))
    if members and members.group(1).strip():
        return [name.strip() for name in members.group(1).split(",")]
    if hasattr(module, "__all__"):
        return list(module.__all__)
    return [name for name, obj in vars(module).items() if not name.startswith("_")
            and (inspect.isfunction(obj) or inspect.isclass(obj)) and obj.__module__ == module_name]


def has_examples(obj) -> bool:
    doc = inspect.getdoc(obj) or ""
    section = re.search(r"^Examples\n-+\n(.*)", doc, re.M | re.S)
    return bool(section) and ">>>" in section.group(1)


@pytest.mark.parametrize("module_name", WITH_EXAMPLES)
def test_every_public_function_and_class_has_a_doctest_example(module_name):
    assert module_name in DOCUMENTED, f"{module_name} is not in docs/api.rst"
    module = importlib.import_module(module_name)
    missing = [name for name in public_names(module_name)
               if (inspect.isfunction(getattr(module, name)) or inspect.isclass(getattr(module, name)))
               and not has_examples(getattr(module, name))]
    assert not missing, f"{module_name}: no Examples section with a doctest in {missing}"


def test_the_reference_lists_every_public_module():
    top = [info.name for info in pkgutil.iter_modules(serialdyn.__path__, "serialdyn.")
           if not info.name.rsplit(".", 1)[1].startswith("_") and not NOT_DOCUMENTED_SEPARATELY.search(info.name)]
    missing = [name for name in top if name not in DOCUMENTED]
    assert not missing, f"docs/api.rst does not list {missing}"

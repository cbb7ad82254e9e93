"""Docstring examples run against the installed package (so the docs cannot rot)."""

import doctest
import importlib
import pkgutil

import pytest

import clayflow

MODULES = sorted(m.name for m in pkgutil.walk_packages(clayflow.__path__, "clayflow.")
                 if not m.name.startswith(("clayflow.templates", "clayflow.potentials"))
                 and not m.name.endswith("__main__"))


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0, f"{result.failed} docstring example(s) failed in {name}"


def test_docstring_examples_exist():
    from clayflow.geometry import platelet

    assert doctest.testmod(platelet).attempted >= 1

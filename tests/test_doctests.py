"""Docstring examples run against the installed package (so the docs cannot rot)."""

import doctest
import importlib
import pkgutil

import pytest

import clayflow

MODULES = sorted(m.name for m in pkgutil.walk_packages(clayflow.__path__, "clayflow.")
                 if not m.name.startswith(("clayflow.templates", "clayflow.potentials"))
                 and not m.name.endswith("__main__"))


def _examples(name: str) -> list:
    return [t for t in doctest.DocTestFinder().find(importlib.import_module(name)) if t.examples]


#: the modules that have docstring examples (a module without any is not a passing test)
WITH_EXAMPLES = [name for name in MODULES if _examples(name)]


@pytest.mark.parametrize("name", WITH_EXAMPLES)
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name),
                             optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0, \
        f"{result.failed} of {result.attempted} docstring example(s) failed in {name}"


def test_the_public_layers_carry_examples():
    """Each layer a user scripts against shows at least one runnable example."""
    for layer in ("clayflow.geometry", "clayflow.laws", "clayflow.store", "clayflow.protocols",
                  "clayflow.scenes"):
        assert any(name.startswith(layer) for name in WITH_EXAMPLES), layer

"""Run every docstring example of the installed package, so the docs stay true."""

import doctest
import importlib
import pkgutil

import pytest

import delcheck

MODULES = sorted(
    name
    for _, name, _ in pkgutil.walk_packages(delcheck.__path__, prefix="delcheck.")
    if name != "delcheck.__main__"  # importing it runs the CLI
)


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE, verbose=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed in {name}"


def test_the_package_has_examples_to_run():
    attempted = sum(
        doctest.testmod(importlib.import_module(name), verbose=False, report=False).attempted for name in MODULES
    )
    assert attempted > 30

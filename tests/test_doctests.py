"""Every docstring example in ``src/airis`` runs and prints what it shows (STYLE: keep
docstrings short and true; doctest the examples)."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import airis

MODULES = sorted(m.name for m in pkgutil.walk_packages(airis.__path__, "airis."))


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    flags = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE
    result = doctest.testmod(module, optionflags=flags, report=False)
    assert result.failed == 0, f"{name}: {result.failed} of {result.attempted} examples fail"

"""The examples in the core's docstrings run and give what they show."""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = [
    "terrainkit",
    "terrainkit._format",
    "terrainkit.robot",
    "terrainkit.classify",
    "terrainkit.io",
    "terrainkit.problems",
    "terrainkit.validate",
    "terrainkit.datasets",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0
    assert result.failed == 0

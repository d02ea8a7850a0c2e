"""The examples in the planner's docstrings run and give what they show."""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = [
    "planner",
    "planner.actions",
    "planner.model",
    "planner.evaluation",
    "planner.schedules",
    "planner.registry",
    "planner.env",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0
    assert result.failed == 0

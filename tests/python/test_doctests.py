"""The examples in the docstrings of the installed package run as doctests."""

from __future__ import annotations

import doctest
import importlib

import matplotlib
import pytest

matplotlib.use("Agg")

MODULES = [
    "granet", "granet.records", "granet.plot", "granet.progress", "granet.strategies",
    "granet.sweeps", "granet.__main__",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name: str) -> None:
    module = importlib.import_module(name)
    flags = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE
    failures, tried = doctest.testmod(module, optionflags=flags, report=True)
    assert tried > 0, f"{name} has no examples"
    assert failures == 0

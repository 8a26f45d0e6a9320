"""The examples in the docstrings of the installed package run as doctests."""

from __future__ import annotations

import doctest
import importlib

import matplotlib
import pytest

import granet

matplotlib.use("Agg")

MODULES = [
    "granet", "granet._scene", "granet._result", "granet._problem", "granet._clusters",
    "granet.records", "granet.plot", "granet.progress", "granet.strategies",
    "granet.sweeps", "granet.__main__",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name: str) -> None:
    module = importlib.import_module(name)
    flags = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE
    # The examples of the private modules run as a user types them, with the package's names.
    names = {**vars(granet), "granet": granet} if name.startswith("granet._") else {
        "granet": granet}
    failures, tried = doctest.testmod(
        module, optionflags=flags, report=True, extraglobs=names
    )
    assert tried > 0, f"{name} has no examples"
    assert failures == 0

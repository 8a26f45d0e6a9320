"""Read-only numpy arrays for what a result hands out."""

from __future__ import annotations

from typing import Any

from numpy.typing import NDArray


def _frozen(array: NDArray[Any]) -> NDArray[Any]:
    array.flags.writeable = False
    return array

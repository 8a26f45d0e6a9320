"""The assembled QP read back from ``granet export`` archives (:func:`granet.load_problem`)."""

from __future__ import annotations

import dataclasses
import os
from typing import TYPE_CHECKING, Any, Mapping, Union

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from numpy.typing import NDArray


@dataclasses.dataclass(frozen=True)
class Problem:
    """The assembled, nondimensionalized QP of a scene (:meth:`Scene.problem`)."""

    R: Any
    """The interior columns of the rigidity matrix, ``scipy.sparse.csr_matrix`` (rows, 2 n)."""
    a: NDArray[np.float64]
    """The elongations the walls impose, per row, in units of ``length_scale``."""
    delta: NDArray[np.float64]
    """The scaled pre-stress per row."""
    kappa: float
    """The curvature ``min(s/d, 1)`` of the scaled objective."""
    length_scale: float
    """``s``, the largest wall displacement: the unit of ``a``, ``theta`` and ``z``."""
    d: float
    """The pre-stress scale."""
    edges: NDArray[np.int64]
    """The contact ``(i, j)`` of each row, shape (rows, 2)."""
    interior: NDArray[np.int64]
    """The particle of each pair of columns ``(2k, 2k + 1)``, shape (n,)."""


def _problem_from(raw: Mapping[str, Any]) -> Problem:
    """A :class:`Problem` from the core's arrays (the keys ``granet export`` writes)."""
    from scipy import sparse  # type: ignore[import-untyped,unused-ignore]

    shape = tuple(int(v) for v in np.asarray(raw["shape"]).reshape(-1))
    return Problem(
        R=sparse.csr_matrix((raw["values"], (raw["rows"], raw["cols"])), shape=shape),
        a=np.asarray(raw["a"], dtype=np.float64),
        delta=np.asarray(raw["delta"], dtype=np.float64),
        kappa=float(raw["kappa"]),
        length_scale=float(raw["length_scale"]),
        d=float(raw["d"]),
        edges=np.asarray(raw["edges"], dtype=np.int64).reshape(-1, 2),
        interior=np.asarray(raw["interior"], dtype=np.int64),
    )


def load_problem(path: Union[str, os.PathLike[str]]) -> Problem:
    """Read the archive ``granet export SCENE --out PATH`` writes, as :meth:`Scene.problem` gives it.

    Needs scipy.

    Examples
    --------
    >>> import tempfile, pathlib, subprocess, sys
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "problem.npz"
    >>> _ = subprocess.run([sys.executable, "-m", "granet", "export", "--out", str(out)],
    ...                    check=True, capture_output=True)
    >>> load_problem(out).R.shape == Scene.default().problem().R.shape
    True
    """
    name = os.fspath(path)
    try:
        with np.load(name) as archive:
            raw = {key: archive[key] for key in archive.files}
    except (OSError, ValueError) as e:
        raise OSError(f"{name}: {e}") from e
    expected = {"rows", "cols", "values", "shape", "a", "delta", "kappa", "length_scale", "d",
                "edges", "interior"}
    missing = sorted(expected - raw.keys())
    if missing:
        raise ValueError(f"{name}: not a granet problem, no {', '.join(missing)}")
    return _problem_from(raw)

"""Solid and broken contacts of a pre-stressed 2D granular packing.

granet implements the network model of granular statics of Ariyawansa, Berlyand and
Panchenko: disks form a contact graph; boundary groups of disks move rigidly; the interior
displacements minimize the pre-stressed spring energy
``Q = 1/2 d^-3 sum_e (t_e - d delta_e)^2`` subject to the linearized impenetrability
constraints ``t_e >= 0``; contacts with ``t_e = 0`` are solid-like, the others broken.

The numerics run in Rust (``granet._core``); this package converts to and from numpy. What
runs (each stage, each hypothesis check, the solvers' phases; every interior-point iteration and
clarabel's iteration table at ``DEBUG``) is told through :mod:`logging`, logger ``granet``, e.g.
``logging.basicConfig(); logging.getLogger("granet").setLevel("INFO")``.

Examples
--------
>>> import granet
>>> scene = granet.Scene.hex(8, 8, jitter=0.05, seed=3, shear=0.02, lift=0.02)
>>> result = scene.solve()
>>> result.status
<Status.OPTIMAL: 'optimal'>
>>> result.displacements.shape
(64, 2)
>>> int(result.solid.sum() + (result.states != "solid").sum()) == len(result.edges)
True
"""
from __future__ import annotations

from granet._clusters import Cluster, RigidClusters
from granet._core import (
    DEFAULT_SCENE,
    GeometryError,
    GranetError,
    InterpenetrationError,
    NumericalError,
    ParseError,
    SceneError,
    UnsupportedError,
    __version__,
)
from granet._errors import NotComputedError, UncertifiedWarning
from granet._problem import Problem, load_problem
from granet._result import Result
from granet._scene import Scene
from granet.records import (
    Certificate,
    Counts,
    FloppyModes,
    Form,
    FreeDirection,
    Hypotheses,
    Hypothesis,
    Kkt,
    LoadStep,
    Method,
    Motion,
    Percolation,
    Phase,
    PhaseEnd,
    PhaseKind,
    Reason,
    Route,
    Solver,
    Stage,
    State,
    Status,
    Theorem,
    result_schema,
)

__all__ = [
    "Certificate",
    "Cluster",
    "Counts",
    "DEFAULT_SCENE",
    "FloppyModes",
    "Form",
    "FreeDirection",
    "GeometryError",
    "GranetError",
    "Hypotheses",
    "Hypothesis",
    "InterpenetrationError",
    "Kkt",
    "LoadStep",
    "Method",
    "Motion",
    "NotComputedError",
    "NumericalError",
    "ParseError",
    "Percolation",
    "Phase",
    "PhaseEnd",
    "PhaseKind",
    "Problem",
    "Reason",
    "Result",
    "RigidClusters",
    "Route",
    "Scene",
    "SceneError",
    "Solver",
    "Stage",
    "State",
    "Status",
    "Theorem",
    "UncertifiedWarning",
    "UnsupportedError",
    "__version__",
    "load_problem",
    "plot",
    "plot_path",
    "plot_steps",
    "plot_save",
    "result_schema",
    "sweep",
]

from granet.plot import plot  # noqa: E402  (the function shadows the submodule's name)
from granet.plot import plot_path  # noqa: E402
from granet.plot import plot_steps  # noqa: E402
from granet.plot import save as plot_save  # noqa: E402
from granet.sweeps import sweep  # noqa: E402  (imports neither dask nor pandas until called)

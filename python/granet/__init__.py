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

import dataclasses
import json
import os
import re
import warnings
from typing import TYPE_CHECKING, Any, Mapping, Optional, Sequence, Union

import numpy as np

from granet import _core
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
from granet.records import (
    Certificate,
    Counts,
    FloppyModes,
    Form,
    Hypotheses,
    Hypothesis,
    Kkt,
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
)

if TYPE_CHECKING:  # pragma: no cover
    import networkx  # type: ignore[import-untyped,unused-ignore]
    import pandas  # type: ignore[import-untyped,unused-ignore]
    from numpy.typing import ArrayLike, NDArray

__all__ = [
    "Certificate",
    "Cluster",
    "Counts",
    "DEFAULT_SCENE",
    "FloppyModes",
    "Form",
    "GeometryError",
    "GranetError",
    "Hypotheses",
    "Hypothesis",
    "InterpenetrationError",
    "Kkt",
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
    "plot_save",
    "sweep",
]

Delta = Union[float, "ArrayLike", Mapping[str, Any], None]


class NotComputedError(GranetError, AttributeError):
    """An output the solve did not compute was read: the message says which ``[outputs]`` key
    or :meth:`Scene.solve` argument computes it. A ``ValueError``, and an ``AttributeError`` so
    that ``hasattr`` and ``getattr(result, name, None)`` tell whether it is there."""


class UncertifiedWarning(UserWarning):
    """A solve that asked for a certificate returned an answer without one: the contacts the
    interior point cannot decide are ``"undecided"`` (the message says why)."""


def _group_data(group: Mapping[str, Any], count: Optional[int]) -> dict[str, Any]:
    """A ``[[groups]]`` entry; a boolean mask of length N selects particles too."""
    data = dict(group)
    members = data.get("particles")
    if members is not None:
        ids = np.asarray(members)
        if ids.dtype == bool:
            if count is not None and ids.shape != (count,):
                raise SceneError(
                    f"groups ({data.get('name', '?')}): a boolean mask needs one entry per "
                    f"particle ({count}), got shape {ids.shape}"
                )
            ids = np.flatnonzero(ids)
        data["particles"] = ids
    return data


def _table(value: Any, argument: str, columns: Sequence[str], dtype: Any) -> NDArray[Any]:
    """An array_like argument, or a DataFrame with the named columns, as an array of shape
    (rows, len(columns)); a ``SceneError`` that names the argument otherwise."""
    shape = f"(N, {len(columns)}) ([{', '.join(columns)}] per row)"
    if hasattr(value, "columns") and hasattr(value, "to_numpy"):  # a pandas DataFrame
        missing = [c for c in columns if c not in value.columns]
        if missing:
            raise SceneError(
                f"{argument}: a DataFrame needs the columns {', '.join(columns)}; it has "
                f"{', '.join(map(str, value.columns)) or 'none'}"
            )
        value = value[list(columns)].to_numpy()
    if isinstance(value, (str, bytes, Mapping)):
        raise SceneError(f"{argument}: expected an array_like of shape {shape}, got a "
                         f"{type(value).__name__}")
    try:
        array = np.asarray(value, dtype=dtype)
    except (TypeError, ValueError) as e:
        raise SceneError(f"{argument}: expected an array_like of shape {shape}: {e}") from e
    if array.size == 0:  # the scene's own check names an empty packing
        array = array.reshape(0, len(columns))
    if array.ndim != 2 or array.shape[1] != len(columns):
        raise SceneError(f"{argument}: expected an array_like of shape {shape}, got shape "
                         f"{array.shape}")
    return array


def _ids(value: Any, argument: str, columns: Sequence[str]) -> NDArray[np.int64]:
    """Particle ids (edges) as int64: whole numbers only, named by `argument` otherwise."""
    array = _table(value, argument, columns, None)
    if array.dtype.kind == "b" or array.dtype.kind not in "iuf":
        raise SceneError(f"{argument}: particle ids are integers, got {array.dtype} values")
    if array.dtype.kind == "f":
        whole = np.isfinite(array) & (array == np.round(array))
        if not whole.all():
            k = int(np.flatnonzero(~whole.all(axis=1))[0])
            raise SceneError(f"{argument}[{k}]: {array[k].tolist()} are not particle ids")
    ids = array.astype(np.int64)
    negative = np.flatnonzero((ids < 0).any(axis=1))
    if len(negative):
        k = int(negative[0])
        raise SceneError(f"{argument}[{k}]: particle id {int(ids[k].min())} is negative")
    return ids


def _sections(
    d: Optional[float],
    delta: Delta,
    effects: Optional[Mapping[str, Any]],
    solve: Optional[Mapping[str, Any]],
    outputs: Optional[Mapping[str, Any]],
) -> dict[str, Any]:
    model: dict[str, Any] = {}
    if d is not None:
        model["d"] = d
    if delta is not None:
        model["delta"] = delta
    return {"model": model, "effects": effects, "solve": solve, "outputs": outputs}


class Scene:
    """A validated scene: particles, contact rule, boundary groups and their rigid motions,
    the model, the physics, solver settings and the outputs to compute.

    The scene has the schema of the scene file (TOML or JSON, see docs/reference.md);
    every constructor validates it in Rust and raises a :class:`GranetError` (a ``ValueError``)
    whose message names the field, particle or edge at fault. What needs the geometry
    (duplicate centres, ids out of range, crossing explicit edges, wall motions that make
    boundary particles interpenetrate) is checked when :meth:`check` or :meth:`solve` builds it.

    Construct with :meth:`from_file`, :meth:`from_toml`, :meth:`from_json`, :meth:`from_dict`,
    :meth:`from_arrays`, :meth:`hex` or :meth:`default`.

    Examples
    --------
    >>> scene = Scene.default()
    >>> scene.name
    'shear-box'
    >>> Scene.from_toml(scene.to_toml()) == scene
    True
    """

    __slots__ = ("_core", "_repr")

    def __init__(self, core: _core.Scene) -> None:
        if not isinstance(core, _core.Scene):
            raise TypeError("use Scene.from_file, Scene.from_arrays, Scene.hex, ... to make a Scene")
        self._core = core
        self._repr: Optional[str] = None

    # -- constructors -------------------------------------------------------------------------

    @classmethod
    def from_file(cls, path: Union[str, os.PathLike[str]]) -> Scene:
        """Read a scene file.

        Parameters
        ----------
        path : str or path-like
            A TOML file, or JSON when the name ends in ``.json``.

        Returns
        -------
        Scene

        Raises
        ------
        OSError
            When the file cannot be read.
        GranetError
            When the scene is invalid (a ``ValueError``).

        Examples
        --------
        >>> import pathlib, tempfile
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "box.toml"
        >>> Scene.default().write(path)
        >>> Scene.from_file(path) == Scene.default()
        True
        """
        return cls(_core.Scene.from_file(os.fspath(path)))

    @classmethod
    def from_toml(cls, text: str) -> Scene:
        """Parse the text of a TOML scene file.

        Examples
        --------
        >>> scene = Scene.from_toml('''
        ... [packing]
        ... generator = { kind = "hex", nx = 4, ny = 4, radius = 0.5 }
        ... [[groups]]
        ... side = "bottom"
        ... ''')
        >>> scene.solve().status
        <Status.OPTIMAL: 'optimal'>
        """
        return cls(_core.Scene.from_toml(text))

    @classmethod
    def from_json(cls, text: str) -> Scene:
        """Parse the text of a JSON scene file (the same schema as TOML).

        Examples
        --------
        >>> Scene.from_json(Scene.default().to_json()) == Scene.default()
        True
        """
        return cls(_core.Scene.from_json(text))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Scene:
        """Build a scene from plain data in the schema of the scene file.

        Values may be Python or numpy numbers and arrays; a key whose value is ``None`` counts
        as absent. Unknown keys are rejected, as in a file.

        Examples
        --------
        >>> scene = Scene.from_dict({
        ...     "packing": {"particles": [[0, 0, 0.5], [1, 0, 0.5], [0.5, 0.9, 0.5]]},
        ...     "groups": [{"particles": [0, 1]}],
        ... })
        >>> scene.solve().status
        <Status.OPTIMAL: 'optimal'>
        >>> Scene.from_dict({"packing": {"particles": [[0, 0, 1]]}, "colour": "red"})
        Traceback (most recent call last):
        ...
        granet.ParseError: cannot parse the scene as Python data: ... unknown field `colour`...
        """
        return cls(_core.Scene.from_data(data))

    @classmethod
    def default(cls) -> Scene:
        """The embedded default scene: a dilatant shear box of 16 x 16 jittered disks.

        Examples
        --------
        >>> Scene.default().to_toml() == Scene.from_toml(DEFAULT_SCENE).to_toml()
        True
        """
        return cls(_core.Scene.default())

    @classmethod
    def regular(
        cls,
        nx: int,
        ny: int,
        radius: float = 0.5,
        jitter: float = 0.05,
        seed: int = 0,
        d: float = 1e4,
    ) -> Scene:
        """A scene that satisfies every hypothesis of the paper by construction.

        A parallelogram of ``nx x ny`` disks on a triangular lattice whose sides are lattice
        lines, interior disks jittered, walls moving outward (``granet regular-scene``).

        Parameters
        ----------
        nx, ny : int
            Disks along the bottom side and rows (each >= 3).
        radius : float
            Disk radius.
        jitter : float
            Jitter of the interior disks as a fraction of the spacing (<= 0.1).
        seed : int
            Seed of the jitter and of the pre-stress.
        d : float
            The pre-stress scale.

        Examples
        --------
        >>> hypotheses = Scene.regular(6, 5).check()
        >>> all(h.holds for h in hypotheses.values())
        True
        """
        return cls(_core.Scene.regular(nx, ny, radius, jitter, seed, d))

    @classmethod
    def from_arrays(
        cls,
        particles: ArrayLike,
        groups: Sequence[Mapping[str, Any]] = (),
        d: Optional[float] = None,
        delta: Delta = None,
        *,
        rule: Optional[str] = None,
        edges: Optional[ArrayLike] = None,
        touch_tolerance: Optional[float] = None,
        name: Optional[str] = None,
        effects: Optional[Mapping[str, Any]] = None,
        solve: Optional[Mapping[str, Any]] = None,
        outputs: Optional[Mapping[str, Any]] = None,
    ) -> Scene:
        """Build a scene from arrays of particles.

        Parameters
        ----------
        particles : array_like of shape (N, 3), or DataFrame
            ``[x, y, radius]`` per particle (a list, tuple or numpy array; a pandas DataFrame
            with the columns ``x``, ``y`` and ``radius``); the row order gives the ids.
        groups : sequence of dict
            Boundary groups, each ``{"name": str, "particles": ids or boolean mask,
            "translate": (cx, cy), "rotate": alpha, "about": (x, y)}``; only ``particles`` is
            required. A group moves rigidly, ``u = c + alpha K (x - about)`` with
            ``K = [[0, 1], [-1, 0]]`` (``alpha > 0`` turns it clockwise); ``about`` defaults to
            the group's centroid. Particles in no group are interior.
        d : float, optional
            The pre-stress scale ``d > 0`` (default 1e4).
        delta : float, array_like of shape (E,), or dict, optional
            The relative pre-stress ``delta_e`` in ``[1/2, 1]``: one number, one per edge in
            canonical edge order, or ``{"uniform": [lo, hi], "seed": s}`` (the default is
            ``{"uniform": [0.5, 1.0], "seed": 0}``).
        rule : {"delaunay", "touching", "explicit"}, optional
            The contact rule; ``"explicit"`` when `edges` is given, else ``"delaunay"``.
        edges : array_like of shape (E, 2), or DataFrame, optional
            The contacts of the explicit rule (a DataFrame with the columns ``i`` and ``j``).
        touch_tolerance : float, optional
            The relative gap of the touching rule, ``|x_i - x_j| <= (a_i + a_j)(1 + tol)``.
        name : str, optional
            A name for reports.
        effects, solve, outputs : dict, optional
            The ``[effects]``, ``[solve]`` and ``[outputs]`` sections of the scene file.

        Returns
        -------
        Scene

        Raises
        ------
        GranetError
            For every invalid input, with a message that names it (a ``ValueError``).

        Examples
        --------
        Three disks in a row between two walls, the right wall pulled away:

        >>> import numpy as np
        >>> particles = np.array([[0, 0, 0.5], [1, 0, 0.5], [2, 0, 0.5],
        ...                       [1, 1, 0.5], [1, -1, 0.5]])
        >>> scene = Scene.from_arrays(
        ...     particles,
        ...     groups=[{"name": "left", "particles": [0]},
        ...             {"name": "right", "particles": [2], "translate": [0.1, 0]},
        ...             {"name": "top", "particles": [3]},
        ...             {"name": "bottom", "particles": [4]}],
        ...     edges=[[0, 1], [1, 2], [1, 3], [1, 4]], d=0.1, delta=0.5)
        >>> result = scene.solve()
        >>> bool(np.allclose(result.displacements[1], [0.05, 0.0]))
        True

        Bad input raises a ``ValueError`` that names it (errors of the geometry when it is
        built, by :meth:`check` or :meth:`solve`):

        >>> Scene.from_arrays([[0, 0, 0.5], [0, 0, 0.5]]).solve()
        Traceback (most recent call last):
        ...
        granet.GeometryError: particles 0 and 1 have the same centre (0, 0)
        >>> Scene.from_arrays([[0, 0], [1, 0]])
        Traceback (most recent call last):
        ...
        granet.SceneError: particles: expected an array_like of shape (N, 3) ([x, y, radius] per row), got shape (2, 2)

        A DataFrame with the columns ``x``, ``y`` and ``radius`` (other columns are ignored):

        >>> import pandas as pd
        >>> frame = pd.DataFrame({"x": [0.0, 1.0, 0.5], "y": [0.0, 0.0, 0.9],
        ...                       "radius": 0.5, "colour": "grey"})
        >>> Scene.from_arrays(frame, groups=[{"particles": [0, 1]}]).solve().status
        <Status.OPTIMAL: 'optimal'>
        """
        rows = _table(particles, "particles", ("x", "y", "radius"), np.float64)
        count = len(rows)
        if edges is not None:
            edges = _ids(edges, "edges", ("i", "j"))
        contacts: dict[str, Any] = {
            "rule": rule if rule is not None else ("explicit" if edges is not None else None),
            "edges": edges,
            "tolerance": touch_tolerance,
        }
        data = {
            "name": name,
            "packing": {"particles": rows},
            "contacts": contacts,
            "groups": [_group_data(g, count) for g in groups],
            **_sections(d, delta, effects, solve, outputs),
        }
        return cls.from_dict(data)

    @classmethod
    def hex(
        cls,
        nx: int,
        ny: int,
        radius: float = 0.5,
        jitter: float = 0.0,
        seed: int = 0,
        *,
        polydispersity: float = 0.0,
        shear: float = 0.0,
        lift: float = 0.0,
        groups: Optional[Sequence[Mapping[str, Any]]] = None,
        d: Optional[float] = None,
        delta: Delta = None,
        rule: Optional[str] = None,
        touch_tolerance: Optional[float] = None,
        name: Optional[str] = None,
        effects: Optional[Mapping[str, Any]] = None,
        solve: Optional[Mapping[str, Any]] = None,
        outputs: Optional[Mapping[str, Any]] = None,
    ) -> Scene:
        """A hexagonal packing of `ny` rows of `nx` disks in a shear box.

        Odd rows are shifted by half a spacing; the spacing is ``2 radius``; centres are jittered
        uniformly in a disk of radius ``jitter * spacing`` and radii drawn in
        ``radius * [1 - polydispersity, 1 + polydispersity]``, both from `seed`.

        Without `groups` the four sides are the boundary groups ``bottom`` (the first row,
        fixed), ``top`` (the last row, translated by ``(shear, lift)``), ``left`` and ``right``
        (the first and last disk of the other rows, translated by ``(shear/2, lift/2)``): the
        dilatant shear box of :meth:`default`. Lift at least ``|shear|`` keeps the corner
        contacts from being shortened (smaller lift can make the walls interpenetrate, an
        :class:`InterpenetrationError`).

        Parameters
        ----------
        nx, ny : int
            Disks per row and rows (each >= 2).
        radius : float
            Mean radius.
        jitter : float
            Centre jitter as a fraction of the spacing, in ``[0, 0.5)``.
        seed : int
            Seed of the jitter and the radii.
        polydispersity : float
            Relative spread of the radii, in ``[0, 1)``.
        shear, lift : float
            The top wall's translation; the side walls move by half of it.
        groups : sequence of dict, optional
            Boundary groups instead of the shear box, each with ``"side"`` (``"bottom"``,
            ``"top"``, ``"left"``, ``"right"``) or ``"particles"``, and the motion keys of
            :meth:`from_arrays`.
        d, delta, rule, touch_tolerance, name, effects, solve, outputs
            As in :meth:`from_arrays`.

        Returns
        -------
        Scene

        Examples
        --------
        >>> result = Scene.hex(6, 5, jitter=0.1, seed=7, shear=0.01, lift=0.01).solve()
        >>> result.group_names
        ['bottom', 'top', 'left', 'right']
        >>> result.displacements[result.group_of == 1][0].tolist()
        [0.01, 0.01]
        """
        if groups is not None and (shear != 0.0 or lift != 0.0):
            raise SceneError("groups: give either `groups` or the shear box's `shear` and `lift`")
        for key, value in (("nx", nx), ("ny", ny), ("seed", seed)):
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise SceneError(f"packing.generator.{key}: {value!r} is not a non-negative integer")
        try:
            reals = [float(v) for v in (radius, jitter, polydispersity, shear, lift)]
        except (TypeError, ValueError) as e:
            raise SceneError(f"packing.generator: {e}") from e
        # The one shear-box builder (granet::ShearBox) makes the packing and the walls.
        built = json.loads(_core.shear_box(nx, ny, reals[0], reals[1], seed, *reals[2:]))
        data = {
            "name": name,
            "packing": built["packing"],
            "contacts": {"rule": rule, "tolerance": touch_tolerance},
            "groups": built["groups"] if groups is None else [
                _group_data(g, nx * ny) for g in groups
            ],
            **_sections(d, delta, effects, solve, outputs),
        }
        return cls.from_dict(data)

    # -- conversions --------------------------------------------------------------------------

    def to_toml(self) -> str:
        """The scene as the text of a TOML scene file.

        Examples
        --------
        >>> print(Scene.hex(3, 3).to_toml())  # doctest: +ELLIPSIS
        [packing.generator]
        kind = "hex"
        nx = 3
        ...
        """
        return self._core.to_toml()

    def to_json(self) -> str:
        """The scene as the text of a JSON scene file."""
        return self._core.to_json()

    def to_dict(self) -> dict[str, Any]:
        """The scene as plain data (what :meth:`from_dict` reads).

        Examples
        --------
        >>> Scene.default().to_dict()["groups"][1]["translate"]
        [0.05, 0.05]
        """
        data: dict[str, Any] = json.loads(self._core.to_json())
        return data

    def write(self, path: Union[str, os.PathLike[str]]) -> None:
        """Write the scene file: JSON when the name ends in ``.json``, TOML otherwise."""
        path = os.fspath(path)
        text = self.to_json() if path.lower().endswith(".json") else self.to_toml()
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)

    @property
    def name(self) -> Optional[str]:
        """The scene's name, if any."""
        return self._core.name

    # -- computations -------------------------------------------------------------------------

    def check(self) -> Hypotheses:
        """Check the paper's hypotheses; the scene's QP is not solved (A1 decides feasibility).

        Returns
        -------
        Hypotheses
            One :class:`Hypothesis` per hypothesis, each with ``holds`` (True, False, or None:
            undecided, with the reason in ``detail``), ``witness`` and ``detail``.

        Examples
        --------
        >>> report = Scene.hex(5, 5, jitter=0.05, lift=0.01).check()
        >>> report.a1_feasible.holds
        True
        """
        report = json.loads(self._core.check().to_json())
        return Hypotheses._from(report["hypotheses"])

    def problem(self) -> "Problem":
        """The assembled, nondimensionalized QP, for other solvers.

        ``min 1/2 kappa |theta|^2 - delta . theta`` subject to ``theta = R z + a >= 0``, lengths
        in units of ``length_scale`` (the largest wall displacement): the problem granet solves,
        one row per contact with an interior end.

        Returns
        -------
        Problem
            ``R`` (a ``scipy.sparse.csr_matrix`` of shape (rows, 2 n)), ``a``, ``delta`` (per
            row), ``kappa``, ``length_scale``, ``d``, ``edges`` (the contact ``(i, j)`` of each
            row) and ``interior`` (the particle of each pair of columns). Needs scipy.

        Examples
        --------
        >>> p = Scene.default().problem()
        >>> p.R.shape[0] == len(p.a) == len(p.delta), p.R.shape[1] == 2 * len(p.interior)
        (True, True)
        """
        return _problem_from(self._core.problem())

    def solve(
        self,
        tolerance: Optional[float] = None,
        exact: Optional[bool] = None,
        solver: Optional[str] = None,
        progress: bool = False,
        time_limit: Optional[float] = None,
    ) -> Result:
        """Solve the scene; the GIL is released while the Rust core runs, and Ctrl-C stops it
        within about a second (KeyboardInterrupt).

        Parameters
        ----------
        tolerance : float, optional
            The solver's gap and feasibility tolerance, in ``[1e-14, 0.1]``; default: the
            scene's ``[solve] tolerance``.
        exact : bool, optional
            Certify the answer: every contact solid or broken, the answer the exact KKT point
            of the scene with its data moved by at most ``result.solver.certificate.epsilon``
            (relative); default: the scene's ``[solve] exact`` (``True``). ``False`` runs the
            interior point alone, for the accuracy-versus-time study.
        solver : {"auto", "clarabel", "ipm"}, optional
            The interior point of a solve with ``exact=False``: granet's own on the normal
            equations (``"ipm"``, faster), clarabel, or ``"auto"`` (granet's, then clarabel when
            it does not converge); default: the scene's ``[solve] solver`` (``"auto"``). Given
            without ``exact``, it means ``exact=False``.
        progress : bool
            Show a status line on stderr while the core runs: the stage and the latest solver
            message, such as the interior point's iteration and gap (tqdm when installed;
            :mod:`granet.progress`).
        time_limit : float, optional
            Seconds the solve may take (0: no limit); past it the result has the status
            ``"time_limit"`` and the best answer so far, uncertified (with
            ``UncertifiedWarning``); default: the scene's ``[solve] time_limit``.

        Returns
        -------
        Result
            With status ``"optimal"`` (or ``"time_limit"``: the best answer so far), or
            ``"infeasible"`` / ``"solver_failed"`` and a message (then it holds no solution
            arrays).

        Raises
        ------
        KeyboardInterrupt
            On Ctrl-C during the solve.

        Examples
        --------
        >>> result = Scene.default().solve(tolerance=1e-9)
        >>> result.status == "optimal", result.kkt.dual < 1e-6
        (True, True)
        >>> Scene.default().solve(tolerance=1.0)
        Traceback (most recent call last):
        ...
        granet.SceneError: solve.tolerance: 1 is outside [1e-14, 0.1]
        >>> Scene.default().solve().solver.certificate.verified
        True
        >>> Scene.default().solve(solver="ipm").solver.name
        <Method.IPM: 'ipm'>
        """
        if progress:
            from granet.progress import progress as status_line

            with status_line():
                core = self._core.solve(tolerance, exact, True, solver, time_limit)
        else:
            core = self._core.solve(tolerance, exact, True, solver, time_limit)
        result = Result(core, self)
        uncertified = core.uncertified
        if uncertified is not None:
            warnings.warn(uncertified, UncertifiedWarning, stacklevel=2)
        return result

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Scene):
            return NotImplemented
        return self._core == other._core

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        """The scene in one line: name, particles, boundary groups, contact rule and ``d``.

        Examples
        --------
        >>> Scene.hex(4, 3, lift=0.01)
        Scene(particles=12 (hex 4 x 3), groups=['bottom', 'top', 'left', 'right'], rule='delaunay', d=10000.0)
        """
        if self._repr is None:
            data = self.to_dict()
            packing = data["packing"]
            generator = packing.get("generator")
            if generator is not None:
                size = (f"{generator['nx'] * generator['ny']} ({generator['kind']} "
                        f"{generator['nx']} x {generator['ny']})")
            else:
                size = str(len(packing["particles"]))
            groups = [g.get("name") or g.get("side") or f"groups[{k}]"
                      for k, g in enumerate(data.get("groups", []))]
            name = f"name={self.name!r}, " if self.name is not None else ""
            self._repr = (f"Scene({name}particles={size}, groups={groups}, "
                          f"rule={data['contacts']['rule']!r}, d={float(data['model']['d'])!r})")
        return self._repr


def _frozen(array: NDArray[Any]) -> NDArray[Any]:
    array.flags.writeable = False
    return array


class Result:
    """What a solve computed, with numpy arrays in canonical edge order.

    Attributes are computed on first access and cached; arrays are read-only. The solution's
    arrays (``displacements`` and the per-contact ones) exist when the solve ended
    ``"optimal"`` (:attr:`solved`); otherwise reading them raises :class:`GranetError` with the
    reason, and the geometry (``centres``, ``edges``, ...) is still there.

    Examples
    --------
    >>> result = Scene.hex(6, 6, jitter=0.05, lift=0.02).solve()
    >>> result.edges.shape[1], result.edges.dtype
    (2, dtype('int64'))
    >>> bool((result.elongation[result.solid] < 1e-6).all())
    True
    >>> [stage.name for stage in result.stages][:2]
    ['build', 'assemble']
    """

    def __init__(self, core: _core.Outcome, scene: Scene) -> None:
        self._core = core
        self.scene = scene
        self._cache: dict[str, Any] = {}

    def _get(self, key: str, make: Any) -> Any:
        if key not in self._cache:
            self._cache[key] = make()
        return self._cache[key]

    @property
    def _meta(self) -> dict[str, Any]:
        meta: dict[str, Any] = self._get("meta", lambda: json.loads(self._core.meta_json()))
        return meta

    # -- the report ---------------------------------------------------------------------------

    @property
    def status(self) -> Status:
        """How the solve ended: :attr:`Status.OPTIMAL`, ``INFEASIBLE`` or ``SOLVER_FAILED``
        (equal to the JSON's word, ``"optimal"``, ...)."""
        return Status(self._core.status)

    @property
    def message(self) -> Optional[str]:
        """Why the solve did not end ``"optimal"``, else None."""
        message: Optional[str] = self._meta["message"]
        return message

    @property
    def energy(self) -> Optional[float]:
        """The energy ``Q`` of the minimizer, None without a solution."""
        energy: Optional[float] = self._meta["energy"]
        return energy

    @property
    def stages(self) -> tuple[Stage, ...]:
        """The stages that ran, in order (``build``, ``assemble``, ``solve``, ...), each with
        its seconds."""
        stages: tuple[Stage, ...] = self._get(
            "stages", lambda: tuple(Stage._from(s) for s in self._meta["stages"])
        )
        return stages

    def _missing(self, name: str, how: str) -> NotComputedError:
        """The error for an output this result does not hold: no solution, or not asked for."""
        if not self.solved:
            return NotComputedError(
                f"{name}: no solution, the solve ended {self.status.value!r}: {self.message}"
            )
        return NotComputedError(f"{name}: not computed; {how}")

    def _optional(self, name: str) -> Any:
        """The record `name` (``counts``, ``theorem``, ``hypotheses``, ``rigid_clusters``), or
        None when the result does not hold it."""
        try:
            return getattr(self, name)
        except NotComputedError:
            return None

    @property
    def theorem(self) -> Theorem:
        """The Theorem 5.1 check (``[outputs] theorem``, on by default).

        Raises
        ------
        NotComputedError
            Without a solution, with ``[outputs] theorem = false``, or without impenetrability
            (the theorem is about the constrained problem).
        """
        raw: Optional[dict[str, Any]] = self._meta["theorem"]
        if raw is None:
            impenetrable = self.scene.to_dict()["effects"]["impenetrability"]
            raise self._missing(
                "theorem",
                "set `[outputs] theorem = true` (outputs={'theorem': True})" if impenetrable
                else "the theorem is checked only with `[effects] impenetrability = true`",
            )
        theorem: Theorem = self._get("theorem", lambda: Theorem._from(raw))
        return theorem

    @property
    def warnings(self) -> list[str]:
        """Tolerances that decided something about the input, one message each (for example
        a boundary edge the walls shorten by less than the boundary-feasibility tolerance,
        accepted as unchanged and named)."""
        warnings: list[str] = self._meta["warnings"]
        return warnings

    @property
    def hypotheses(self) -> Hypotheses:
        """The hypotheses report (``[outputs] hypotheses``), with ``no_new_contacts`` when the
        solve found a solution.

        Raises
        ------
        NotComputedError
            When the scene did not ask for it.
        """
        raw: Optional[dict[str, Any]] = self._meta["hypotheses"]
        if raw is None:
            raise NotComputedError(
                "hypotheses: not computed; set `[outputs] hypotheses = true` "
                "(outputs={'hypotheses': True}), or call Scene.check()"
            )
        hypotheses: Hypotheses = self._get("hypotheses", lambda: Hypotheses._from(raw))
        return hypotheses

    @property
    def rigid_clusters(self) -> RigidClusters:
        """The rigid clusters of the solid network (``[outputs] rigid_clusters`` or
        ``percolates``).

        Raises
        ------
        NotComputedError
            Without a solution, or when the scene did not ask for them.
        """
        raw: Optional[dict[str, Any]] = self._meta.get("rigid_clusters")
        if raw is None:
            raise self._missing(
                "rigid_clusters",
                "set `[outputs] rigid_clusters = true` (outputs={'rigid_clusters': True})",
            )
        return self._get("rigid_clusters", lambda: RigidClusters._from(raw))  # type: ignore[no-any-return]

    @property
    def solver(self) -> Solver:
        """What the solver did: name, status, iterations, tolerance, KKT residuals, certificate
        and phases."""
        solver: Solver = self._get("solver", lambda: Solver._from(self._meta["solver"]))
        return solver

    @property
    def kkt(self) -> Kkt:
        """KKT residuals granet computed from the returned point: primal, dual, complementarity."""
        return self.solver.kkt

    @property
    def counts(self) -> Counts:
        """Counts of contact states: solid (stuck, sheared), broken, undecided, overlap.

        Raises
        ------
        NotComputedError
            Without a solution.
        """
        raw: Optional[dict[str, Any]] = self._meta["states"]
        if raw is None:
            raise self._missing("counts", "")
        counts: Counts = self._get("counts", lambda: Counts._from(raw))
        return counts

    @property
    def interior(self) -> int:
        """The number of interior (free) particles."""
        interior: int = self._meta["interior"]
        return interior

    # -- geometry -----------------------------------------------------------------------------

    @property
    def centres(self) -> NDArray[np.float64]:
        """Centres ``x_i``, shape (N, 2)."""
        return self._get("centres", lambda: _frozen(self._core.centres))  # type: ignore[no-any-return]

    @property
    def radii(self) -> NDArray[np.float64]:
        """Radii ``a_i``, shape (N,)."""
        return self._get("radii", lambda: _frozen(self._core.radii))  # type: ignore[no-any-return]

    @property
    def group_of(self) -> NDArray[np.int64]:
        """The index of each particle's boundary group in :attr:`group_names`, -1 if interior."""
        return self._get("group_of", lambda: _frozen(self._core.group_of))  # type: ignore[no-any-return]

    @property
    def group_names(self) -> list[str]:
        """The boundary groups' names, in scene order."""
        return list(self._core.group_names)

    @property
    def edges(self) -> NDArray[np.int64]:
        """The contacts ``(i, j)`` with ``i < j`` in canonical (lexicographic) order, (E, 2)."""
        return self._get("edges", lambda: _frozen(self._core.edges))  # type: ignore[no-any-return]

    @property
    def delta(self) -> NDArray[np.float64]:
        """The relative pre-stress ``delta_e`` per contact, shape (E,)."""
        return self._get("delta", lambda: _frozen(self._core.delta))  # type: ignore[no-any-return]

    # -- the solution -------------------------------------------------------------------------

    def _solved(self, key: str, make: Any) -> Any:
        def checked() -> Any:
            value = make()
            if value is None:
                raise GranetError(
                    f"{key}: no solution, the solve ended {self.status.value!r}: {self.message}"
                )
            return value

        return self._get(key, checked)

    def _array(self, key: str) -> Any:
        def make() -> Any:
            value = getattr(self._core, key)
            return None if value is None else _frozen(value)

        return self._solved(key, make)

    @property
    def solved(self) -> bool:
        """Whether the solve ended ``"optimal"``: only then are the solution's arrays there."""
        return self.status is Status.OPTIMAL

    @property
    def displacements(self) -> NDArray[np.float64]:
        """Displacements ``u_i`` of every particle, shape (N, 2); boundary ones as prescribed."""
        return self._array("displacements")  # type: ignore[no-any-return]

    @property
    def elongation(self) -> NDArray[np.float64]:
        """Elongations ``t_e = (u_j - u_i) . q_e``, shape (E,)."""
        return self._array("elongation")  # type: ignore[no-any-return]

    @property
    def reaction(self) -> NDArray[np.float64]:
        """Reactions ``mu_e = d^-3 lambda_e`` in energy units, shape (E,): the force chains."""
        return self._array("reaction")  # type: ignore[no-any-return]

    @property
    def margin(self) -> NDArray[np.float64]:
        """Decision margin of each contact state in decades (negative: solid side), (E,)."""
        return self._array("margin")  # type: ignore[no-any-return]

    @property
    def tangential(self) -> NDArray[np.float64]:
        """Tangential relative displacement ``(u_j - u_i) . q_e^perp``, shape (E,)."""
        return self._array("tangential")  # type: ignore[no-any-return]

    @property
    def states(self) -> NDArray[np.str_]:
        """The :class:`State` word of each contact (``"solid"``, ``"broken"``, ``"undecided"``,
        ``"overlap"``, ``"in_group"``), shape (E,)."""

        def make() -> Optional[NDArray[np.str_]]:
            states = self._core.states
            return None if states is None else _frozen(np.array(states, dtype=str))

        return self._solved("states", make)  # type: ignore[no-any-return]

    @property
    def solid(self) -> NDArray[np.bool_]:
        """Whether each contact is solid-like (its constraint active), shape (E,)."""
        return self._solved("solid", lambda: _frozen(self.states == "solid"))  # type: ignore[no-any-return]

    @property
    def motions(self) -> list[Optional[Motion]]:
        """:attr:`Motion.STUCK` or :attr:`Motion.SHEARED` per solid contact, None for the
        others."""

        def make() -> Optional[list[Optional[Motion]]]:
            motions = self._core.motions
            if motions is None:
                return None
            return [None if m is None else Motion(m) for m in motions]

        return self._solved("motions", make)  # type: ignore[no-any-return]

    def order_parameter(self, k: int) -> NDArray[np.float64]:
        """The order parameter ``rho(i, k)`` (Def. 6.2) of every particle.

        Parameters
        ----------
        k : int
            The hop radius of the ball around each particle.

        Returns
        -------
        numpy.ndarray, shape (N,)
            Solid edges over all edges among the particles within `k` hops of ``i`` (an edge
            counts when both ends are in the ball); NaN where the ball holds no edge.

        Examples
        --------
        >>> result = Scene.default().solve()
        >>> rho = result.order_parameter(1)
        >>> rho.shape, bool(((rho >= 0) & (rho <= 1)).all())
        ((256,), True)
        >>> result.order_parameter(-1)
        Traceback (most recent call last):
        ...
        granet.SceneError: order_parameter: k = -1 is not a non-negative integer (a hop radius)
        """
        if isinstance(k, (bool, np.bool_)) or not isinstance(k, (int, np.integer)) or k < 0:
            raise SceneError(
                f"order_parameter: k = {k!r} is not a non-negative integer (a hop radius)"
            )
        # a ball of more hops than particles is the whole connected component
        return self._core.order_parameter(min(int(k), len(self.radii)))

    # -- output -------------------------------------------------------------------------------

    def summary(self) -> str:
        """The short human summary the command line prints."""
        return self._core.summary()

    def to_json(self) -> str:
        """The result JSON (the schema of the command line's ``--out``)."""
        return self._core.to_json()

    def write(self, path: Union[str, os.PathLike[str]]) -> list[str]:
        """Write the answer for a particle viewer, the format by the extension (as
        ``granet run --write``): ``.vtu``/``.vtp`` (ParaView), ``.dump`` (with a ``.bonds.dump``
        of the contacts beside it), ``.data`` or ``.xyz`` (OVITO); docs/reference.md.

        Parameters
        ----------
        path : str or os.PathLike
            The file to write.

        Returns
        -------
        list of str
            The files written, `path` first.

        Raises
        ------
        GranetError
            (a ValueError) for an unknown extension, a path that cannot be written or a result
            without a solution; the message names the file.

        Examples
        --------
        >>> import pathlib, tempfile
        >>> out = pathlib.Path(tempfile.mkdtemp()) / "box.dump"
        >>> [pathlib.Path(f).name for f in Scene.hex(4, 4, lift=0.01).solve().write(out)]
        ['box.dump', 'box.bonds.dump']
        """
        return self._core.write(os.fspath(path))

    def to_networkx(self) -> networkx.Graph:
        """The contact network as a :class:`networkx.Graph` (networkx is imported here).

        Nodes carry ``pos``, ``radius``, ``group`` (name or None) and ``displacement``; edges
        carry ``delta`` and, with a solution, ``elongation``, ``reaction``, ``state`` and
        ``margin``. With rigid clusters, edges also carry ``cluster`` (None where none) and
        nodes ``clusters`` (a list) and ``rattler``.

        Examples
        --------
        >>> g = Scene.hex(4, 4, lift=0.01).solve().to_networkx()
        >>> g.number_of_nodes(), g.number_of_edges() > 0
        (16, True)
        """
        import networkx as nx  # type: ignore[import-untyped,unused-ignore]

        graph = nx.Graph(name=self.scene.name or "", status=self.status.value)
        names = self.group_names
        u = self.displacements if self.solved else None
        for i, (x, r, g) in enumerate(zip(self.centres, self.radii, self.group_of)):
            graph.add_node(
                i,
                pos=(float(x[0]), float(x[1])),
                radius=float(r),
                group=names[g] if g >= 0 else None,
                displacement=None if u is None else (float(u[i, 0]), float(u[i, 1])),
            )
        solved = self.solved
        if solved:
            states, theta, mu, margin = self.states, self.elongation, self.reaction, self.margin
        for e, (i, j) in enumerate(self.edges.tolist()):
            attributes: dict[str, Any] = {"delta": float(self.delta[e])}
            if solved:
                attributes.update(
                    state=str(states[e]),
                    elongation=float(theta[e]),
                    reaction=float(mu[e]),
                    margin=float(margin[e]),
                )
            graph.add_edge(i, j, **attributes)
        rc: Optional[RigidClusters] = self._optional("rigid_clusters")
        if rc is not None:
            rattlers = set(rc.rattlers.tolist())
            for i in graph.nodes:
                graph.nodes[i]["clusters"] = rc.particle_clusters[i]
                graph.nodes[i]["rattler"] = i in rattlers
            for e, (i, j) in enumerate(self.edges.tolist()):
                c = int(rc.contact_cluster[e])
                graph.edges[i, j]["cluster"] = None if c < 0 else c
        return graph

    # -- tables -------------------------------------------------------------------------------

    @property
    def path(self) -> dict[str, Any]:
        """The load path of ``[effects] geometry = "updated"``, one entry a step.

        Returns
        -------
        dict
            numpy arrays of one value a step: ``step``, ``fraction``, ``contacts``,
            ``solid``, ``broken``, ``undecided``, ``made``, ``lost``, ``energy`` (NaN where a
            step has no answer), ``area``, ``max_overlap``, ``linearization_error``,
            ``epsilon`` (NaN where uncertified), ``certified``, ``theorem_holds`` (NaN where
            undecided), ``symbolic_reused``, ``seconds``; ``stress`` of shape (K, 2, 2);
            ``wall_forces``, a dict from group name to an array of shape (K, 2); ``bands``
            and ``rattlers``, lists (one a step) of the step's bands (dicts) and rattler ids;
            ``status``, the steps' status words.

        Raises
        ------
        NotComputedError
            When the scene's geometry is ``"fixed"``.

        Examples
        --------
        >>> scene = Scene.hex(6, 6, lift=0.02, effects={"geometry": "updated", "steps": 3})
        >>> path = scene.solve().path
        >>> path["fraction"].tolist(), bool(path["certified"].all())
        ([0.3333333333333333, 0.6666666666666666, 1.0], True)
        >>> path["stress"].shape, sorted(path["wall_forces"])
        ((3, 2, 2), ['bottom', 'left', 'right', 'top'])
        """
        raw: Optional[list[dict[str, Any]]] = self._meta.get("path")
        if raw is None:
            raise NotComputedError(
                'path: not computed; set [effects] geometry = "updated" (with steps = K)'
            )

        def column(key: str, dtype: Any = float) -> NDArray[Any]:
            values = [np.nan if p[key] is None else p[key] for p in raw]
            return np.asarray(values, dtype=dtype)

        out: dict[str, Any] = {
            key: column(key, np.int64)
            for key in ("step", "contacts", "solid", "broken", "undecided", "made", "lost")
        }
        for key in ("fraction", "energy", "area", "max_overlap", "linearization_error",
                    "epsilon", "seconds", "theorem_holds"):
            out[key] = column(key)
        out["certified"] = column("certified", bool)
        out["symbolic_reused"] = column("symbolic_reused", bool)
        out["stress"] = np.asarray([p["stress"] for p in raw], dtype=float).reshape(-1, 2, 2)
        names = sorted({g for p in raw for g in p["wall_forces"]})
        out["wall_forces"] = {
            g: np.asarray([p["wall_forces"].get(g, [np.nan, np.nan]) for p in raw], dtype=float)
            for g in names
        }
        out["bands"] = [list(p.get("bands", [])) for p in raw]
        out["rattlers"] = [list(p.get("rattlers", [])) for p in raw]
        out["status"] = [p["status"] for p in raw]
        return out

    def _path_table(self, pd: Any) -> Any:
        path = self.path
        frame = pd.DataFrame({
            key: path[key]
            for key in ("step", "fraction", "contacts", "solid", "broken", "undecided", "made",
                        "lost", "energy", "area", "max_overlap", "linearization_error",
                        "certified", "epsilon", "symbolic_reused", "seconds")
        })
        frame["theorem_holds"] = pd.array(
            [None if np.isnan(v) else bool(v) for v in path["theorem_holds"]], dtype="boolean"
        )
        frame["sxx"] = path["stress"][:, 0, 0]
        frame["sxy"] = path["stress"][:, 0, 1]
        frame["syy"] = path["stress"][:, 1, 1]
        for g, f in path["wall_forces"].items():
            frame[f"fx_{g}"] = f[:, 0]
            frame[f"fy_{g}"] = f[:, 1]
        frame["bands"] = [len(b) for b in path["bands"]]
        frame["largest_band"] = [max((b["size"] for b in bs), default=0) for bs in path["bands"]]
        frame["status"] = pd.Categorical(path["status"])
        return frame

    def to_pandas(self, kind: str = "contacts") -> pandas.DataFrame:
        """The result as a table: one row per contact, or one row per particle.

        Parameters
        ----------
        kind : {"contacts", "particles", "path"}
            ``"contacts"``: a row per contact in canonical edge order (the row's index is the
            edge's), columns ``i``, ``j``, ``state``, ``motion``, ``elongation``, ``reaction``,
            ``tangential``, ``margin``, ``delta``, ``gap`` (the distance between the two disks'
            surfaces before the walls move), ``cluster`` (its rigid cluster, missing where none
            or when clusters were not computed), and of each end ``group_i``/``group_j`` (the
            boundary group's name, missing for an interior particle) and
            ``boundary_i``/``boundary_j`` (whether it is a wall particle). ``"particles"``: a
            row per particle id, columns ``id``, ``x``, ``y``, ``radius``, ``ux``, ``uy``,
            ``group``, ``interior``, ``cluster`` (the largest rigid cluster it is in, missing
            where none) and ``rattler`` (missing when clusters were not computed). ``"path"``
            (``[effects] geometry = "updated"``): a row per load step, the scalars of
            :attr:`path`, the stress as ``sxx``, ``sxy``, ``syy``, the wall forces as
            ``fx_GROUP``, ``fy_GROUP``, and ``bands``, ``largest_band`` (counts).

        Returns
        -------
        pandas.DataFrame
            Without a solution the solution's columns are missing values and the geometry is
            there. ``state``, ``motion`` and ``group`` are categoricals; ``cluster`` a nullable
            integer, ``rattler`` a nullable boolean.

        Raises
        ------
        ImportError
            Without pandas (``pip install granet[pandas]``).
        ValueError
            For another `kind`.

        Examples
        --------
        >>> result = Scene.hex(6, 6, lift=0.02, outputs={"rigid_clusters": True}).solve()
        >>> contacts = result.to_pandas()
        >>> len(contacts) == len(result.edges), int((contacts.state == "solid").sum()) == result.counts.solid
        (True, True)
        >>> contacts[["i", "j", "state", "group_i", "boundary_j"]].head(2)
           i  j     state group_i  boundary_j
        0  0  1  in_group  bottom        True
        1  0  6    broken  bottom        True
        >>> particles = result.to_pandas("particles")
        >>> particles.groupby("group", observed=True).size().to_dict()
        {'bottom': 6, 'top': 6, 'left': 4, 'right': 4}
        >>> int(particles.interior.sum()) == result.interior
        True
        """
        try:
            import pandas as pd
        except ImportError as e:
            raise ImportError(
                "Result.to_pandas needs pandas: pip install granet[pandas]"
            ) from e
        if kind == "contacts":
            return self._contacts_table(pd)
        if kind == "particles":
            return self._particles_table(pd)
        if kind == "path":
            return self._path_table(pd)
        raise ValueError(
            f"to_pandas: kind = {kind!r} is neither 'contacts', 'particles' nor 'path'"
        )

    def _solution(self, name: str, count: int) -> NDArray[Any]:
        """A solution array, or NaN without a solution."""
        if self.solved:
            return np.asarray(getattr(self, name))
        return np.full(count, np.nan)

    def _contacts_table(self, pd: Any) -> Any:
        edges, names, group_of = self.edges, self.group_names, self.group_of
        e = len(edges)
        groups = pd.Categorical.from_codes(group_of, categories=names) if names else None
        words = [w.value for w in State]
        if self.solved:
            states = pd.Categorical(self.states, categories=words)
            motions = pd.Categorical(
                [None if m is None else m.value for m in self.motions],
                categories=[m.value for m in Motion],
            )
        else:
            states = pd.Categorical([None] * e, categories=words)
            motions = pd.Categorical([None] * e, categories=[m.value for m in Motion])
        x, r = self.centres, self.radii
        gap = np.linalg.norm(x[edges[:, 1]] - x[edges[:, 0]], axis=1) - r[edges[:, 0]] - r[edges[:, 1]]
        rc: Optional[RigidClusters] = self._optional("rigid_clusters")
        cluster = pd.array(
            [pd.NA] * e if rc is None else [c if c >= 0 else pd.NA for c in rc.contact_cluster.tolist()],
            dtype="Int64",
        )

        def end(k: int) -> Any:
            if groups is None:
                return pd.Categorical([None] * e, categories=names)
            return groups[edges[:, k]]

        return pd.DataFrame({
            "i": edges[:, 0],
            "j": edges[:, 1],
            "state": states,
            "motion": motions,
            "elongation": self._solution("elongation", e),
            "reaction": self._solution("reaction", e),
            "tangential": self._solution("tangential", e),
            "margin": self._solution("margin", e),
            "delta": self.delta,
            "gap": gap,
            "cluster": cluster,
            "group_i": end(0),
            "group_j": end(1),
            "boundary_i": group_of[edges[:, 0]] >= 0,
            "boundary_j": group_of[edges[:, 1]] >= 0,
        })

    def _particles_table(self, pd: Any) -> Any:
        x, names, group_of = self.centres, self.group_names, self.group_of
        n = len(x)
        u = self.displacements if self.solved else np.full((n, 2), np.nan)
        rc: Optional[RigidClusters] = self._optional("rigid_clusters")
        if rc is None:
            cluster = pd.array([pd.NA] * n, dtype="Int64")
            rattler = pd.array([pd.NA] * n, dtype="boolean")
        else:
            # the clusters are numbered largest first: a hinge's smallest id is its largest
            cluster = pd.array([min(c) if c else pd.NA for c in rc.particle_clusters],
                               dtype="Int64")
            flags = np.zeros(n, dtype=bool)
            flags[rc.rattlers] = True
            rattler = pd.array(flags, dtype="boolean")
        return pd.DataFrame({
            "id": np.arange(n, dtype=np.int64),
            "x": x[:, 0],
            "y": x[:, 1],
            "radius": self.radii,
            "ux": u[:, 0],
            "uy": u[:, 1],
            "group": pd.Categorical.from_codes(group_of, categories=names) if names
            else pd.Categorical([None] * n),
            "interior": group_of < 0,
            "cluster": cluster,
            "rattler": rattler,
        })

    # -- notebooks ----------------------------------------------------------------------------

    def __repr__(self) -> str:
        """The result in one line: status, sizes, contact states and certificate.

        Examples
        --------
        >>> Scene.hex(6, 6, lift=0.02).solve()  # doctest: +ELLIPSIS
        Result(status='optimal', particles=36, interior=16, contacts=89, solid=..., broken=..., undecided=0, in_group=..., certificate=verified (epsilon ...))
        """
        head = (f"Result(status={self.status.value!r}, particles={len(self.radii)}, "
                f"interior={self.interior}, contacts={len(self.edges)}")
        if not self.solved:
            return f"{head}, message={self.message!r})"
        c = self.counts
        return (f"{head}, solid={c.solid}, broken={c.broken}, undecided={c.undecided}, "
                f"in_group={c.in_group}, certificate={self._certificate_words()})")

    def _certificate_words(self) -> str:
        certificate = self.solver.certificate
        if certificate.verified:
            return f"verified (epsilon {certificate.epsilon:.1e})"
        reason = certificate.reason.value if certificate.reason is not None else "no reason"
        return f"not verified ({reason})"

    _HTML_PICTURE_PARTICLES = 5000
    """Above this many particles ``_repr_html_`` leaves the picture out (its SVG would be
    megabytes)."""

    def _repr_html_(self) -> str:
        """A summary table and the picture of the network (SVG), for Jupyter."""
        import html

        rows: list[tuple[str, str]] = [
            ("status", self.status.value),
            ("particles", f"{len(self.radii)} ({self.interior} interior)"),
            ("contacts", str(len(self.edges))),
        ]
        if self.solved:
            c = self.counts
            rows += [
                ("solid / broken / undecided", f"{c.solid} / {c.broken} / {c.undecided}"),
                ("certificate", self._certificate_words()),
                ("energy", f"{self.energy:.6g}" if self.energy is not None else "-"),
            ]
            theorem: Optional[Theorem] = self._optional("theorem")
            if theorem is not None:
                rows.append(("Theorem 5.1", {True: "holds", False: "fails", None: "undecided"}
                             [theorem.holds]))
            rc: Optional[RigidClusters] = self._optional("rigid_clusters")
            if rc is not None:
                rows.append(("rigid clusters", f"{len(rc.clusters)} ({len(rc.rattlers)} "
                                               "rattlers)"))
        else:
            rows.append(("message", self.message or ""))
        table = "".join(
            f"<tr><th style='text-align:left'>{html.escape(k)}</th>"
            f"<td style='text-align:left'>{html.escape(v)}</td></tr>"
            for k, v in rows
        )
        title = html.escape(self.scene.name or "granet result")
        out = f"<div><b>{title}</b><table>{table}</table>"
        if len(self.radii) <= self._HTML_PICTURE_PARTICLES:
            # the picture scales to the cell: its viewBox keeps the aspect
            svg = re.sub(r'^<svg([^>]*?) width="[^"]*" height="[^"]*"', r'<svg\1 width="100%"',
                         self._core.svg(), count=1)
            out += f"<div style='max-width:480px'>{svg}</div>"
        else:
            out += (f"<p>(no picture above {self._HTML_PICTURE_PARTICLES} particles: "
                    "granet.plot(result))</p>")
        return out + "</div>"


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


@dataclasses.dataclass(frozen=True, repr=False)
class Cluster:
    """One rigid cluster of the solid network."""

    particles: NDArray[np.int64]
    """Its particles, ascending."""
    contacts: int
    """The solid contacts it holds."""
    groups: list[str]
    """The boundary groups it touches, in scene order."""

    def __repr__(self) -> str:
        return (f"Cluster(particles={len(self.particles)}, contacts={self.contacts}, "
                f"groups={self.groups})")


@dataclasses.dataclass(frozen=True, repr=False)
class RigidClusters:
    """The rigid clusters of a solution's solid network (``[outputs] rigid_clusters``): each
    boundary group one rigid body, the clusters by the (2,3) pebble game, largest first.

    Examples
    --------
    >>> scene = Scene.hex(8, 8, lift=0.02, outputs={"rigid_clusters": True})
    >>> rc = scene.solve().rigid_clusters
    >>> len(rc.rattlers), rc.floppy_modes.generic == rc.floppy_modes.numerical
    (0, True)
    >>> int((rc.contact_cluster >= 0).sum()) == sum(c.contacts for c in rc.clusters)
    True
    """

    clusters: list[Cluster]
    """The clusters; a cluster's id is its index here."""
    contact_cluster: NDArray[np.int64]
    """The cluster of each contact, shape (E,); -1 where none (not solid, or a rattler's)."""
    particle_clusters: list[list[int]]
    """The clusters of each particle (several at a hinge, none for a rattler)."""
    rattlers: NDArray[np.int64]
    """Interior disks without two non-collinear solid contacts to disks that are not rattlers."""
    floppy_modes: FloppyModes
    """``2n - rank`` of the solid rows: ``generic`` (pebble game), ``numerical`` (dense SVD,
    None on large scenes), ``unknowns`` and ``detail``."""
    percolates: Optional[Percolation]
    """For ``[outputs] percolates = [a, b]``: whether one cluster joins the two groups."""
    undecided_contacts: int
    """Undecided contacts (an uncertified answer), counted as not solid."""

    def __repr__(self) -> str:
        """A line of counts: the arrays are left out.

        Examples
        --------
        >>> Scene.hex(8, 8, lift=0.02, outputs={"rigid_clusters": True}).solve().rigid_clusters
        RigidClusters(clusters=..., largest=... particles, rattlers=0, floppy_modes=..., percolates=None)
        """
        largest = len(self.clusters[0].particles) if self.clusters else 0
        percolates = None if self.percolates is None else self.percolates.holds
        return (f"RigidClusters(clusters={len(self.clusters)}, largest={largest} particles, "
                f"rattlers={len(self.rattlers)}, floppy_modes={self.floppy_modes.generic}, "
                f"percolates={percolates})")

    @classmethod
    def _from(cls, raw: Mapping[str, Any]) -> RigidClusters:
        percolates = raw.get("percolates")
        return cls(
            clusters=[
                Cluster(
                    particles=_frozen(np.array(c["particles"], dtype=np.int64)),
                    contacts=int(c["contacts"]),
                    groups=list(c["groups"]),
                )
                for c in raw["clusters"]
            ],
            contact_cluster=_frozen(
                np.array([-1 if c is None else c for c in raw["contact_cluster"]], dtype=np.int64)
            ),
            particle_clusters=[list(p) for p in raw["particle_clusters"]],
            rattlers=_frozen(np.array(raw["rattlers"], dtype=np.int64)),
            floppy_modes=FloppyModes._from(raw["floppy_modes"]),
            percolates=None if percolates is None else Percolation._from(percolates),
            undecided_contacts=int(raw["undecided_contacts"]),
        )


from granet.plot import plot  # noqa: E402  (the function shadows the submodule's name)
from granet.plot import save as plot_save  # noqa: E402
from granet.sweeps import sweep  # noqa: E402  (imports neither dask nor pandas until called)

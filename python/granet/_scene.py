"""The scene: a packing, its walls and what to compute, as :class:`granet.Scene` builds it."""

from __future__ import annotations

import json
import os
from typing import TYPE_CHECKING, Any, Mapping, Optional, Sequence, Union
import warnings

import numpy as np

from granet import _core
from granet._core import SceneError
from granet._errors import UncertifiedWarning
from granet._problem import Problem, _problem_from
from granet._result import Result
from granet.records import Hypotheses

if TYPE_CHECKING:  # pragma: no cover
    from numpy.typing import ArrayLike, NDArray


Delta = Union[float, "ArrayLike", Mapping[str, Any], None]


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

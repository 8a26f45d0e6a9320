"""What a solve computed, as numpy arrays and typed records (:class:`granet.Result`)."""

from __future__ import annotations

import json
import os
import re
from typing import TYPE_CHECKING, Any, Optional, Union

import numpy as np

from granet import _core
from granet._arrays import _frozen
from granet._clusters import RigidClusters
from granet._core import GranetError, SceneError
from granet._errors import NotComputedError
from granet.records import (
    Counts,
    FreeDirection,
    Hypotheses,
    Kkt,
    LoadStep,
    Motion,
    Solver,
    Stage,
    State,
    Status,
    Theorem,
)

if TYPE_CHECKING:  # pragma: no cover
    import networkx  # type: ignore[import-untyped,unused-ignore]
    import pandas  # type: ignore[import-untyped,unused-ignore]
    from numpy.typing import NDArray

    from granet._scene import Scene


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
        message: Optional[str] = self._meta.get("message")
        return message

    @property
    def energy(self) -> Optional[float]:
        """The energy ``Q`` of the minimizer, None without a solution."""
        energy: Optional[float] = self._meta.get("energy")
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
        raw: Optional[dict[str, Any]] = self._meta.get("theorem")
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
        warnings: list[str] = self._meta.get("warnings", [])
        return warnings

    @property
    def steps(self) -> tuple[LoadStep, ...]:
        """One record per load step (``[effects] steps > 1``); empty for a single solve. The
        result's other fields are the last step's."""
        steps: tuple[LoadStep, ...] = self._get(
            "steps", lambda: tuple(LoadStep._from(s) for s in self._meta.get("steps") or ())
        )
        return steps

    @property
    def free_directions(self) -> tuple[FreeDirection, ...]:
        """The directions in which single interior particles move without changing any
        contact (no contact, one, or only collinear ones); the displacements along them are
        zero, the minimum-norm answer."""
        free: tuple[FreeDirection, ...] = self._get(
            "free_directions",
            lambda: tuple(FreeDirection._from(f) for f in self._meta.get("free_directions", ())),
        )
        return free

    @property
    def unique(self) -> Optional[bool]:
        """Whether the displacements are unique (rank R = 2n, Prop. 4.4); None without a
        solution."""
        unique: Optional[bool] = self._meta.get("unique")
        return unique

    @property
    def peak_memory_bytes(self) -> Optional[int]:
        """The process's peak resident memory at the end of the solve, in bytes (Linux only)."""
        peak: Optional[int] = self._meta.get("peak_memory_bytes")
        return peak

    @property
    def hypotheses(self) -> Hypotheses:
        """The hypotheses report (``[outputs] hypotheses``), with ``no_new_contacts`` when the
        solve found a solution.

        Raises
        ------
        NotComputedError
            When the scene did not ask for it.
        """
        raw: Optional[dict[str, Any]] = self._meta.get("hypotheses")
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
        raw: Optional[dict[str, Any]] = self._meta.get("states")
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
            ``epsilon`` (NaN where uncertified), ``factorizations`` (of the certification, NaN
            where none), ``certified``, ``theorem_holds`` (NaN where
            undecided), ``symbolic_reused``, ``seconds``; ``stress`` of shape (K, 2, 2);
            ``wall_forces``, a dict from group name to an array of shape (K, 2); ``bands``
            and ``rattlers``, lists (one a step) of the step's bands (dicts) and rattler ids;
            ``status``, the steps' status words; ``failed_hypotheses``, one list a step of
            the geometric hypotheses that fail at the step (``None`` unless
            ``[outputs] hypotheses``); ``percolates``, 1.0 where one rigid cluster joins the
            two groups of ``[outputs] percolates``, 0.0 where none does (NaN when not asked).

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
                    "epsilon", "seconds", "theorem_holds", "factorizations"):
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
        out["failed_hypotheses"] = [
            None if p.get("failed_hypotheses") is None else list(p["failed_hypotheses"])
            for p in raw
        ]
        out["percolates"] = np.asarray(
            [np.nan if p.get("percolates") is None else float(p["percolates"]) for p in raw]
        )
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
        frame["percolates"] = pd.array(
            [None if np.isnan(v) else bool(v) for v in path["percolates"]], dtype="boolean"
        )
        frame["failed_hypotheses"] = [
            None if f is None else ",".join(f) for f in path["failed_hypotheses"]
        ]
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

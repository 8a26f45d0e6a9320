"""The typed records of the result JSON (docs/reference.md): frozen dataclasses whose fields
are its keys, and enums whose values are its words.

Each enum is also a ``str`` equal to its JSON word (``Status.OPTIMAL == "optimal"``, and
``str`` and f-strings give the word). Keys a record does not know are ignored when it is read.
Numbers the JSON writes as ``null`` because they are infinite (residuals and backward errors of
a point that was not measured) are ``math.inf`` here.

Examples
--------
>>> import granet
>>> result = granet.Scene.hex(6, 6, lift=0.02).solve()
>>> result.status is granet.Status.OPTIMAL, result.status == "optimal"
(True, True)
>>> certificate = result.solver.certificate
>>> certificate.verified, certificate.method
(True, <Route.PROJECTION: 'projection'>)
>>> f"{result.solver.name}", result.counts.undecided
('exact', 0)
"""

from __future__ import annotations

import dataclasses
import enum
import json
import math
from typing import Any, Iterator, Mapping, Optional, Sequence

from granet import _core

__all__ = [
    "Certificate",
    "Counts",
    "FloppyModes",
    "FreeDirection",
    "Form",
    "Hypotheses",
    "Hypothesis",
    "Kkt",
    "LoadStep",
    "Method",
    "Motion",
    "Percolation",
    "Phase",
    "PhaseEnd",
    "PhaseKind",
    "Reason",
    "Route",
    "Solver",
    "Stage",
    "State",
    "Status",
    "Theorem",
    "result_schema",
]


class _Word(str, enum.Enum):
    """A word of the result JSON; ``str()`` and formatting give the word itself."""

    def __str__(self) -> str:
        return str.__str__(self)


class Status(_Word):
    """How a solve ended (``status``)."""

    OPTIMAL = "optimal"
    """A solution within tolerance."""
    INFEASIBLE = "infeasible"
    """The constraint set is empty: the walls cannot move so without interpenetration."""
    SOLVER_FAILED = "solver_failed"
    """The solver stopped without a solution."""
    NOT_SOLVED = "not_solved"
    """Nothing was solved (``granet check``)."""
    TIME_LIMIT = "time_limit"
    """``time_limit`` passed first: the best answer so far, uncertified."""
    INTERRUPTED = "interrupted"
    """The run was interrupted (Ctrl-C): the best answer so far, uncertified."""


class State(_Word):
    """The state of one contact (``contacts[].state``; :attr:`granet.Result.states`)."""

    SOLID = "solid"
    """``t_e = 0``: the constraint is active."""
    BROKEN = "broken"
    """``t_e > 0``: the contact opened."""
    UNDECIDED = "undecided"
    """An uncertified answer cannot tell."""
    OVERLAP = "overlap"
    """``t_e < 0``: the disks interpenetrate (only without impenetrability)."""
    IN_GROUP = "in_group"
    """Both disks belong to one boundary group: no constraint, neither solid nor broken."""


class Motion(_Word):
    """How the two disks of a solid contact move (``contacts[].motion``)."""

    STUCK = "stuck"
    """As one translation."""
    SHEARED = "sheared"
    """Sliding: the relative displacement is perpendicular to the contact and not zero."""


class Method(_Word):
    """The algorithm whose answer is returned (``solver.name``)."""

    EXACT = "exact"
    """granet's interior point with the certificate."""
    IPM = "ipm"
    """granet's interior point alone."""
    CLARABEL = "clarabel"
    """clarabel."""
    CHOLESKY = "cholesky"
    """One sparse Cholesky solve (no impenetrability)."""


class Form(_Word):
    """The form of the QP handed to clarabel (``solver.form``)."""

    LIFTED = "lifted"
    """Variables ``(z, theta)``."""
    REDUCED = "reduced"
    """Variables ``z`` only."""


class Route(_Word):
    """How a certified answer was found (``solver.certificate.method``)."""

    PROJECTION = "projection"
    """The projection of an interior point onto the optimal face."""
    WARM_PROJECTION = "warm_projection"
    """The projection of the previous load step's answer."""


class Reason(_Word):
    """Why an answer is not verified (``solver.certificate.reason``)."""

    NOT_ASKED = "not_asked"
    """No certificate was asked for (``exact=False``, or no impenetrability)."""
    TOLERANCE_NOT_REACHED = "tolerance_not_reached"
    """No projection reached the tolerance before the interior point stopped."""
    INTERIOR_POINT_FAILED = "interior_point_failed"
    """The interior point did not converge."""
    FACTORIZATION_FAILED = "factorization_failed"
    """A matrix of the projection did not factor."""
    STOPPED = "stopped"
    """The solve was stopped (time limit, interrupt) before a projection verified."""


class PhaseKind(_Word):
    """What one phase of a solve ran (``solver.phases[].kind``)."""

    INTERIOR_POINT = "interior_point"
    """granet's interior point."""
    RESCALED_INTERIOR_POINT = "rescaled_interior_point"
    """granet's interior point from the rescaled start, after the default one jammed."""
    PROJECTION = "projection"
    """A projection onto the optimal face and its certificate."""
    CLARABEL = "clarabel"
    """clarabel."""
    CHOLESKY = "cholesky"
    """One sparse Cholesky solve."""


class PhaseEnd(_Word):
    """How one phase of a solve ended (``solver.phases[].end``)."""

    DONE = "done"
    """Converged, verified or solved."""
    CAPPED = "capped"
    """Reached its iteration cap still making progress."""
    STALLED = "stalled"
    """Stalled by rounding."""
    JAMMED = "jammed"
    """Stalled far from the solution, the iterates against the boundary."""
    DIVERGED = "diverged"
    """The iterates diverged."""
    BREAKDOWN = "breakdown"
    """A factorization or a step failed."""
    NOT_VERIFIED = "not_verified"
    """A projection whose certificate did not reach the tolerance."""
    INFEASIBLE = "infeasible"
    """clarabel's certificate of primal infeasibility."""
    INACCURATE = "inaccurate"
    """clarabel ended with reduced accuracy."""
    FAILED = "failed"
    """clarabel or the Cholesky solve failed."""
    STOPPED = "stopped"
    """Stopped by the time limit or an interrupt."""


def _number(value: Any) -> float:
    """A JSON number; ``null`` (a number that is not finite) is ``inf``."""
    return math.inf if value is None else float(value)


def _present(raw: Mapping[str, Any], key: str) -> Optional[float]:
    """The number under an optional key: None when the key is absent, ``inf`` when null."""
    return _number(raw[key]) if key in raw else None


def _ints(values: Sequence[Any]) -> tuple[int, ...]:
    return tuple(int(v) for v in values)


@dataclasses.dataclass(frozen=True)
class Stage:
    """One stage of a run with its wall-clock time (``stages[]``)."""

    name: str
    """``build``, ``checks``, ``assemble``, ``solve``, ``solve.exact``, ``analysis``, ..."""
    seconds: float
    """Its seconds."""

    @classmethod
    def _from(cls, raw: Mapping[str, Any]) -> Stage:
        return cls(name=str(raw["name"]), seconds=float(raw["seconds"]))


@dataclasses.dataclass(frozen=True)
class Counts:
    """Counts of the contact states (``states``)."""

    solid: int
    """Solid-like contacts."""
    stuck: int
    """Of them, stuck."""
    sheared: int
    """Of them, sheared."""
    broken: int
    """Broken contacts."""
    undecided: int
    """Contacts an uncertified answer cannot decide."""
    overlap: int
    """Interpenetrating contacts (only without impenetrability)."""
    in_group: int
    """Contacts within one boundary group (not counted as solid or broken)."""

    @classmethod
    def _from(cls, raw: Mapping[str, Any]) -> Counts:
        return cls(
            solid=int(raw["solid"]),
            stuck=int(raw["stuck"]),
            sheared=int(raw["sheared"]),
            broken=int(raw["broken"]),
            undecided=int(raw["undecided"]),
            overlap=int(raw.get("overlap", 0)),
            in_group=int(raw.get("in_group", 0)),
        )


@dataclasses.dataclass(frozen=True)
class LoadStep:
    """One load step of ``[effects] steps`` (``steps[]``)."""

    step: int
    """The step, from 1."""
    fraction: float
    """The fraction of the wall motion applied."""
    seconds: float
    """Seconds of the step's solve."""
    solver: Method
    """The solver that answered the step."""
    iterations: int
    """Its interior-point iterations."""
    status: Status
    """How the step's solve ended."""
    factorizations: Optional[int] = None
    """Numeric factorizations of the certification (certified solves)."""
    verified: Optional[bool] = None
    """Whether the step's answer was verified (certified solves)."""
    epsilon: Optional[float] = None
    """The certificate's backward error (certified solves)."""
    active: Optional[int] = None
    """Solid rows of the certified answer (certified solves)."""

    @classmethod
    def _from(cls, raw: Mapping[str, Any]) -> LoadStep:
        return cls(
            step=int(raw["step"]),
            fraction=float(raw["fraction"]),
            seconds=float(raw["seconds"]),
            solver=Method(raw["solver"]),
            iterations=int(raw["iterations"]),
            status=Status(raw["status"]),
            factorizations=None if raw.get("factorizations") is None
            else int(raw["factorizations"]),
            verified=None if raw.get("verified") is None else bool(raw["verified"]),
            epsilon=_present(raw, "epsilon"),
            active=None if raw.get("active") is None else int(raw["active"]),
        )


@dataclasses.dataclass(frozen=True)
class FreeDirection:
    """A direction in which one interior particle moves without changing any contact
    (``free_directions[]``); its displacement along it is zero, the minimum-norm answer."""

    particle: int
    """The particle id."""
    direction: tuple[float, float]
    """The unit direction."""

    @classmethod
    def _from(cls, raw: Mapping[str, Any]) -> FreeDirection:
        x, y = raw["direction"]
        return cls(particle=int(raw["particle"]), direction=(float(x), float(y)))


@dataclasses.dataclass(frozen=True)
class Kkt:
    """KKT residuals granet computes from the returned point, relative (``solver.kkt``)."""

    primal: float
    """The most negative elongation, relative to the wall-motion scale (0 when none is)."""
    dual: float
    """The stationarity residual and the most negative multiplier, relative."""
    complementarity: float
    """``max_e |theta_e lambda_e|``, relative."""

    @classmethod
    def _from(cls, raw: Mapping[str, Any]) -> Kkt:
        return cls(
            primal=_number(raw["primal"]),
            dual=_number(raw["dual"]),
            complementarity=_number(raw["complementarity"]),
        )


@dataclasses.dataclass(frozen=True)
class Certificate:
    """The backward-error certificate of an answer (``solver.certificate``, docs/certificate.md)."""

    verified: bool
    """``epsilon <= tolerance``: the answer is the exact KKT point of the scene with its data
    moved by at most ``epsilon``."""
    epsilon: float
    """``epsilon``, the larger of :attr:`imposed` and :attr:`prestress`; ``inf`` when nothing
    was measured."""
    imposed: float
    """The change of the imposed elongations, relative to the largest wall displacement."""
    prestress: float
    """The change of the pre-stress, relative."""
    tolerance: float
    """The largest ``epsilon`` of a verified answer (1e-10)."""
    interior_point_iterations: int
    """Interior-point iterations before the certificate."""
    factorizations: int
    """Numeric factorizations of the projections and of the certificate."""
    active: int
    """Solid rows (the certified active set)."""
    unknowns: int
    """Unknowns ``2n``."""
    method: Optional[Route] = None
    """How the answer was found; None when no certificate was asked for."""
    reason: Optional[Reason] = None
    """Why it is not verified; None when it is."""

    @classmethod
    def _from(cls, raw: Mapping[str, Any]) -> Certificate:
        method, reason = raw.get("method"), raw.get("reason")
        return cls(
            verified=bool(raw["verified"]),
            epsilon=_number(raw["epsilon"]),
            imposed=_number(raw["imposed"]),
            prestress=_number(raw["prestress"]),
            tolerance=float(raw["tolerance"]),
            interior_point_iterations=int(raw["interior_point_iterations"]),
            factorizations=int(raw["factorizations"]),
            active=int(raw["active"]),
            unknowns=int(raw["unknowns"]),
            method=None if method is None else Route(method),
            reason=None if reason is None else Reason(reason),
        )


@dataclasses.dataclass(frozen=True)
class Phase:
    """One phase of a solve, as it ran (``solver.phases[]``)."""

    kind: PhaseKind
    """What ran."""
    end: PhaseEnd
    """How it ended."""
    iterations: int
    """Iterations (interior points, clarabel)."""
    factorizations: int
    """Numeric factorizations."""
    seconds: float
    """Its seconds."""
    gap: Optional[float] = None
    """The relative duality gap asked for (interior points) or reached (clarabel); None for
    the other phases."""
    epsilon: Optional[float] = None
    """The certificate's ``epsilon`` (projections; ``inf`` when nothing was measured); None
    for the other phases."""

    @classmethod
    def _from(cls, raw: Mapping[str, Any]) -> Phase:
        return cls(
            kind=PhaseKind(raw["kind"]),
            end=PhaseEnd(raw["end"]),
            iterations=int(raw["iterations"]),
            factorizations=int(raw["factorizations"]),
            seconds=float(raw["seconds"]),
            gap=_present(raw, "gap"),
            epsilon=_present(raw, "epsilon"),
        )


@dataclasses.dataclass(frozen=True)
class Solver:
    """What the solver did (``solver``)."""

    name: Method
    """The algorithm whose answer is returned."""
    status: str
    """The last phase's own words (clarabel's status, the certificate's verdict, ...)."""
    iterations: int
    """Interior-point iterations (clarabel's for clarabel)."""
    tolerance: float
    """The interior point's tolerance asked for."""
    kkt: Kkt
    """KKT residuals of the returned point."""
    length_scale: float
    """``s``, the largest wall displacement: the unit of the scaled problem."""
    certificate: Certificate
    """The certificate; not verified for the interior point alone."""
    phases: tuple[Phase, ...]
    """What ran, in order."""
    form: Optional[Form] = None
    """The form of the QP handed to clarabel; None for the other solvers."""

    @classmethod
    def _from(cls, raw: Mapping[str, Any]) -> Solver:
        form = raw.get("form")
        return cls(
            name=Method(raw["name"]),
            status=str(raw["status"]),
            iterations=int(raw["iterations"]),
            tolerance=float(raw["tolerance"]),
            kkt=Kkt._from(raw["kkt"]),
            length_scale=float(raw["length_scale"]),
            certificate=Certificate._from(raw["certificate"]),
            phases=tuple(Phase._from(p) for p in raw["phases"]),
            form=None if form is None else Form(form),
        )


@dataclasses.dataclass(frozen=True)
class Theorem:
    """The check of the conclusion of Theorem 5.1 (``theorem``)."""

    holds: Optional[bool]
    """Whether every interior disk has two solid, non-collinear contacts; None when undecided
    contacts leave some disk open."""
    violations: tuple[int, ...]
    """Interior ids without two solid, non-collinear contacts even counting every undecided
    contact as solid."""
    undecided: tuple[int, ...]
    """Interior ids whose verdict depends on undecided contacts."""
    collinearity_tolerance: float
    """``|q x q'|`` below this counts as collinear."""
    hypotheses_checked: bool
    """Whether the paper's hypotheses were checked in the same solve (``hypotheses=True``)."""
    failed_hypotheses: tuple[str, ...]
    """The checked hypotheses that fail, by name."""

    @classmethod
    def _from(cls, raw: Mapping[str, Any]) -> Theorem:
        holds = raw["holds"]
        return cls(
            holds=None if holds is None else bool(holds),
            violations=_ints(raw["violations"]),
            undecided=_ints(raw["undecided"]),
            collinearity_tolerance=float(raw["collinearity_tolerance"]),
            hypotheses_checked=bool(raw.get("hypotheses_checked", False)),
            failed_hypotheses=tuple(str(h) for h in raw.get("failed_hypotheses", ())),
        )


@dataclasses.dataclass(frozen=True)
class Hypothesis:
    """One hypothesis check, a verdict with its evidence (``hypotheses.<name>``)."""

    holds: Optional[bool]
    """True, False, or None (undecided, with the reason in :attr:`detail`)."""
    detail: str
    """What was decided and how."""
    witness: Any = None
    """A certificate for True where one exists, the vertices or edges at fault for False
    (plain JSON data, its keys per check in docs/model.md and typed in
    :func:`granet.result_schema`); None when there is none."""

    @classmethod
    def _from(cls, raw: Mapping[str, Any]) -> Hypothesis:
        holds = raw["holds"]
        return cls(
            holds=None if holds is None else bool(holds),
            detail=str(raw["detail"]),
            witness=raw.get("witness"),
        )


@dataclasses.dataclass(frozen=True)
class Hypotheses(Mapping[str, Hypothesis]):
    """The paper's hypotheses, one :class:`Hypothesis` each, a mapping by name (``hypotheses``).

    Examples
    --------
    >>> import granet
    >>> report = granet.Scene.regular(6, 5).check()
    >>> report.a1_feasible.holds, report["a1_feasible"] is report.a1_feasible
    (True, True)
    >>> all(h.holds for h in report.values()), "no_new_contacts" in report
    (True, False)
    """

    triangulation: Hypothesis
    """The contact graph triangulates a convex polygon, the boundary on its outer face."""
    delaunay: Hypothesis
    """The contact graph is the Delaunay graph of the centres."""
    sequential_triangles: Hypothesis
    """Def. 4.2(i)."""
    boundary_adjacency: Hypothesis
    """Def. 4.2(ii)."""
    cell_connected: Hypothesis
    """Def. 4.1."""
    anchored: Hypothesis
    """The greedy ``Gamma_max`` of Prop. 4.3 reaches every interior disk."""
    full_rank: Hypothesis
    """``rank R = 2n``."""
    a1_unconstrained_infeasible: Hypothesis
    """A1: the minimizer without impenetrability shortens some contact."""
    a1_feasible: Hypothesis
    """A1: the constraint set is not empty."""
    a3_gaps: Hypothesis
    """A3."""
    generic_prestress: Hypothesis
    """Eq. (5.16)."""
    no_new_contacts: Optional[Hypothesis] = None
    """After a solution: no two disks out of contact come to overlap; None without one."""

    @classmethod
    def _from(cls, raw: Mapping[str, Any]) -> Hypotheses:
        known = {f.name for f in dataclasses.fields(cls)}
        return cls(**{k: Hypothesis._from(v) for k, v in raw.items() if k in known})

    def __getitem__(self, name: str) -> Hypothesis:
        if name in _HYPOTHESES:
            value: Optional[Hypothesis] = getattr(self, name)
            if value is not None:
                return value
        raise KeyError(name)

    def __iter__(self) -> Iterator[str]:
        return (name for name in _HYPOTHESES if getattr(self, name) is not None)

    def __len__(self) -> int:
        return sum(1 for _ in self)


_HYPOTHESES = tuple(f.name for f in dataclasses.fields(Hypotheses))


@dataclasses.dataclass(frozen=True)
class FloppyModes:
    """``2n - rank`` of the solid rows of ``R`` (``rigid_clusters.floppy_modes``)."""

    unknowns: int
    """``2n``."""
    generic: int
    """For generic positions of the same graph (the pebble game)."""
    numerical: Optional[int]
    """At the actual positions (dense SVD); None on large scenes."""
    detail: str
    """What was computed, and whether the two differ."""

    @classmethod
    def _from(cls, raw: Mapping[str, Any]) -> FloppyModes:
        numerical = raw["numerical"]
        return cls(
            unknowns=int(raw["unknowns"]),
            generic=int(raw["generic"]),
            numerical=None if numerical is None else int(numerical),
            detail=str(raw["detail"]),
        )


@dataclasses.dataclass(frozen=True)
class Percolation:
    """Whether one rigid cluster joins two named groups (``rigid_clusters.percolates``)."""

    groups: tuple[str, str]
    """The two groups."""
    holds: bool
    """Whether a cluster touches both."""
    clusters: tuple[int, ...]
    """The clusters that do."""

    @classmethod
    def _from(cls, raw: Mapping[str, Any]) -> Percolation:
        first, second = raw["groups"]
        return cls(
            groups=(str(first), str(second)),
            holds=bool(raw["holds"]),
            clusters=_ints(raw["clusters"]),
        )


def result_schema() -> dict[str, Any]:
    """The JSON Schema of the result JSON, generated from the Rust types that write it
    (``granet schema`` prints the same): every key, whether it is always there, and every word.

    >>> schema = granet.records.result_schema()
    >>> sorted(schema["required"])
    ['edges', 'interior', 'particles', 'stages', 'status']
    >>> "in_group" in schema["$defs"]["StateCounts"]["properties"]
    True
    """
    schema: dict[str, Any] = json.loads(_core.RESULT_SCHEMA)
    return schema

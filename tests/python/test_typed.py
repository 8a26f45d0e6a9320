"""The typed records of a result: each is its record type, equals the result JSON key by key
(enums equal to its words), and has a field for every key of its JSON object, so that a key the
core adds and the records lack fails here."""

from __future__ import annotations

import dataclasses
import enum
import json
import math
import os
from typing import Any, Optional

import pytest

import granet

DATA = os.path.join(os.path.dirname(__file__), "data")

# The enums of the result JSON; test_schema.py holds their words against the schema.
ENUMS: tuple[type[enum.Enum], ...] = (
    granet.Status, granet.State, granet.Motion, granet.Method, granet.Form, granet.Route,
    granet.Reason, granet.PhaseKind, granet.PhaseEnd,
)


def plain(value: Any) -> Any:
    """A record as the JSON reads it: enums as their words, tuples as lists, ``inf`` as null,
    and the optional fields that are None left out (the JSON leaves those keys out)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        out = {}
        for f in dataclasses.fields(value):
            v = getattr(value, f.name)
            if v is None and f.default is None:
                continue
            out[f.name] = plain(v)
        return out
    if isinstance(value, enum.Enum):
        assert type(value.value) is str
        return value.value
    if isinstance(value, (tuple, list)):
        return [plain(v) for v in value]
    if isinstance(value, float) and math.isinf(value):
        return None
    return value


def assert_covers(record: type, obj: dict[str, Any]) -> None:
    """Every key of ``obj`` is a field of ``record``, and every field without a default a key."""
    fields = {f.name: f for f in dataclasses.fields(record)}
    missing = set(obj) - set(fields)
    assert not missing, f"{record.__name__} has no field for the JSON keys {sorted(missing)}"
    required = {n for n, f in fields.items() if f.default is dataclasses.MISSING}
    absent = required - set(obj)
    assert not absent, f"{record.__name__} needs {sorted(absent)}, which the JSON lacks"


def assert_report_covered(report: dict[str, Any]) -> None:
    """Every record's fields against its object of the result JSON."""
    for stage in report["stages"]:
        assert_covers(granet.Stage, stage)
    if report.get("states") is not None:
        assert_covers(granet.Counts, report["states"])
    if report.get("solver") is not None:
        solver = report["solver"]
        assert_covers(granet.Solver, solver)
        assert_covers(granet.Kkt, solver["kkt"])
        assert_covers(granet.Certificate, solver["certificate"])
        assert solver["phases"]
        for phase in solver["phases"]:
            assert_covers(granet.Phase, phase)
    if report.get("theorem") is not None:
        assert_covers(granet.Theorem, report["theorem"])
    if report.get("hypotheses") is not None:
        assert_covers(granet.Hypotheses, report["hypotheses"])
        for entry in report["hypotheses"].values():
            assert_covers(granet.Hypothesis, entry)
    if report.get("rigid_clusters") is not None:
        rc = report["rigid_clusters"]
        assert_covers(granet.RigidClusters, rc)
        assert_covers(granet.FloppyModes, rc["floppy_modes"])
        for cluster in rc["clusters"]:
            assert_covers(granet.Cluster, cluster)
        if "percolates" in rc:
            assert_covers(granet.Percolation, rc["percolates"])


def assert_records(result: granet.Result) -> dict[str, Any]:
    """The result's records are of their types and equal its JSON; returns the JSON."""
    report: dict[str, Any] = json.loads(result.to_json())
    assert_report_covered(report)
    assert type(result.status) is granet.Status and result.status == report["status"]
    stages = result.stages
    assert isinstance(stages, tuple) and all(type(s) is granet.Stage for s in stages)
    assert plain(stages) == report["stages"]
    solver = result.solver
    assert type(solver) is granet.Solver and type(solver.name) is granet.Method
    assert type(solver.kkt) is granet.Kkt and solver.kkt is result.kkt
    assert type(solver.certificate) is granet.Certificate
    assert all(type(p) is granet.Phase for p in solver.phases)
    assert all(type(p.kind) is granet.PhaseKind and type(p.end) is granet.PhaseEnd
               for p in solver.phases)
    assert solver.form is None or type(solver.form) is granet.Form
    c = solver.certificate
    assert c.method is None or type(c.method) is granet.Route
    assert c.reason is None or type(c.reason) is granet.Reason
    assert plain(solver) == report["solver"]
    if result.solved:
        assert type(result.counts) is granet.Counts
        assert plain(result.counts) == report["states"]
        assert {granet.State(s) for s in result.states} <= set(granet.State)
        contacts = report["contacts"]
        assert list(result.states) == [c["state"] for c in contacts]
        motions = result.motions
        assert all(m is None or type(m) is granet.Motion for m in motions)
        assert motions == [c.get("motion") for c in contacts]
    else:
        assert not hasattr(result, "counts") and "states" not in report
    if "theorem" in report:
        assert type(result.theorem) is granet.Theorem
        assert plain(result.theorem) == report["theorem"]
    else:
        with pytest.raises(granet.NotComputedError, match="theorem: "):
            result.theorem
    if "hypotheses" in report:
        hypotheses = result.hypotheses
        assert type(hypotheses) is granet.Hypotheses
        assert all(type(h) is granet.Hypothesis for h in hypotheses.values())
        assert sorted(hypotheses) == sorted(report["hypotheses"])
        assert plain(hypotheses) == report["hypotheses"]
    else:
        with pytest.raises(granet.NotComputedError, match=r"hypotheses = true"):
            result.hypotheses
    if "rigid_clusters" in report:
        assert type(result.rigid_clusters) is granet.RigidClusters
    else:
        assert not hasattr(result, "rigid_clusters")
    return report


def test_a_solved_scene() -> None:
    outputs = {"hypotheses": True, "rigid_clusters": True, "percolates": ["bottom", "top"]}
    scene = granet.Scene.hex(8, 8, jitter=0.05, shear=0.01, lift=0.02, outputs=outputs)
    result = scene.solve()
    report = assert_records(result)
    assert result.status is granet.Status.OPTIMAL
    assert result.solver.name is granet.Method.EXACT
    assert result.solver.certificate.method is granet.Route.PROJECTION
    assert result.solver.certificate.reason is None
    assert result.solver.form is None
    assert result.theorem is not None and result.theorem.holds is True
    hypotheses = result.hypotheses
    assert hypotheses is not None and hypotheses.no_new_contacts is not None
    assert hypotheses["no_new_contacts"] is hypotheses.no_new_contacts
    assert len(hypotheses) == len(report["hypotheses"]) == 12
    rc = result.rigid_clusters
    assert rc is not None
    assert type(rc.floppy_modes) is granet.FloppyModes
    assert plain(rc.floppy_modes) == report["rigid_clusters"]["floppy_modes"]
    assert type(rc.percolates) is granet.Percolation
    assert plain(rc.percolates) == report["rigid_clusters"]["percolates"]


def test_an_infeasible_scene(infeasible_scene: granet.Scene) -> None:
    result = infeasible_scene.solve()
    report = assert_records(result)
    assert result.status is granet.Status.INFEASIBLE and report["status"] == "infeasible"
    assert not result.solver.certificate.verified
    assert result.solver.certificate.reason is not None


def test_the_other_solvers() -> None:
    """clarabel (with its form), the interior point alone (nothing measured: ``inf``, null in
    the JSON), the Cholesky solve without impenetrability, and warm load steps."""
    scene = granet.Scene.hex(6, 6, jitter=0.05, lift=0.02)
    clarabel = scene.solve(solver="clarabel")
    assert_records(clarabel)
    assert clarabel.solver.name is granet.Method.CLARABEL
    assert clarabel.solver.form is granet.Form.LIFTED
    assert [p.kind for p in clarabel.solver.phases] == [granet.PhaseKind.CLARABEL]
    alone = scene.solve(exact=False)
    report = assert_records(alone)
    certificate = alone.solver.certificate
    assert certificate.reason is granet.Reason.NOT_ASKED and certificate.method is None
    assert certificate.epsilon == math.inf and report["solver"]["certificate"]["epsilon"] is None
    free = granet.Scene.hex(6, 6, jitter=0.05, lift=0.02, effects={"impenetrability": False})
    cholesky = free.solve()
    assert_records(cholesky)
    assert cholesky.solver.name is granet.Method.CHOLESKY
    assert cholesky.counts is not None and cholesky.counts.overlap > 0
    assert granet.State.OVERLAP in set(cholesky.states)
    stepped = granet.Scene.hex(6, 6, jitter=0.05, lift=0.02, effects={"steps": 3}).solve()
    assert_records(stepped)
    assert stepped.solver.certificate.method is granet.Route.WARM_PROJECTION


def test_an_uncertified_answer() -> None:
    scene = granet.Scene.from_file(os.path.join(DATA, "uncertified.toml"))
    with pytest.warns(granet.UncertifiedWarning):
        result = scene.solve()
    assert_records(result)
    assert result.solver.certificate.reason is granet.Reason.TOLERANCE_NOT_REACHED
    assert granet.PhaseEnd.NOT_VERIFIED in {p.end for p in result.solver.phases}
    assert result.counts is not None and result.counts.undecided > 0
    assert granet.State.UNDECIDED in set(result.states)


def test_a_check_report() -> None:
    scene = granet.Scene.hex(5, 5, jitter=0.05, lift=0.01)
    hypotheses = scene.check()
    report = json.loads(scene._core.check().to_json())
    assert_report_covered(report)
    assert granet.Status(report["status"]) is granet.Status.NOT_SOLVED
    assert type(hypotheses) is granet.Hypotheses
    assert list(hypotheses) == [f.name for f in dataclasses.fields(granet.Hypotheses)][:-1]
    assert sorted(hypotheses) == sorted(report["hypotheses"])
    assert plain(hypotheses) == report["hypotheses"]
    assert hypotheses.no_new_contacts is None and "no_new_contacts" not in hypotheses
    with pytest.raises(KeyError):
        hypotheses["no_new_contacts"]
    with pytest.raises(KeyError):
        hypotheses["A1"]


def test_the_enums_are_their_words() -> None:
    for kind in ENUMS:
        for member in kind:
            assert member == member.value and isinstance(member, str)
            assert str(member) == f"{member}" == member.value
            assert json.dumps(member) == json.dumps(member.value)
            assert kind(member.value) is member
    with pytest.raises(ValueError):
        granet.Status("solved")


def test_records_are_frozen_and_compare_by_value() -> None:
    a, b = granet.Scene.hex(5, 5, lift=0.01).solve(), granet.Scene.hex(5, 5, lift=0.01).solve()
    assert a.theorem == b.theorem and a.counts == b.counts
    assert hash(a.theorem) == hash(b.theorem)
    with pytest.raises(dataclasses.FrozenInstanceError):
        a.solver.certificate.verified = False  # type: ignore[misc]
    assert a.solver is a.solver


class _Newer:
    """A core whose result JSON has keys this package does not know, at every level."""

    def __init__(self, core: Any) -> None:
        self._core = core

    def __getattr__(self, name: str) -> Any:
        return getattr(self._core, name)

    def meta_json(self) -> str:
        def extend(value: Any) -> Any:
            if isinstance(value, dict):
                return {**{k: extend(v) for k, v in value.items()}, "added_later": [1, "x"]}
            if isinstance(value, list):
                return [extend(v) for v in value]
            return value

        meta = json.loads(self._core.meta_json())
        for key in ("stages", "states", "solver", "theorem", "rigid_clusters"):
            meta[key] = extend(meta[key])
        meta["hypotheses"] = {  # the witnesses are plain JSON data, kept as they are
            **{k: {**v, "added_later": 1} for k, v in meta["hypotheses"].items()},
            "a_later_hypothesis": {"holds": True, "detail": "", "added_later": 1},
        }
        return json.dumps(meta)


def test_keys_a_newer_core_adds_are_ignored() -> None:
    outputs = {"hypotheses": True, "rigid_clusters": True, "percolates": ["bottom", "top"]}
    scene = granet.Scene.hex(6, 6, jitter=0.05, lift=0.02, outputs=outputs)
    known = scene.solve()
    newer = granet.Result(_Newer(known._core), scene)  # type: ignore[arg-type]
    for name in ("stages", "counts", "solver", "theorem", "hypotheses"):
        assert getattr(newer, name) == getattr(known, name), name
    rc: Optional[granet.RigidClusters] = newer.rigid_clusters
    assert rc is not None and known.rigid_clusters is not None
    assert rc.floppy_modes == known.rigid_clusters.floppy_modes
    assert rc.percolates == known.rigid_clusters.percolates
    assert newer.hypotheses is not None and "a_later_hypothesis" not in newer.hypotheses

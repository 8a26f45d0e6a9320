"""The Python records against the schema of the result JSON that the Rust types generate: a key
or a word added in Rust fails here until the records (and the accessors of ``Result``) read it."""

from __future__ import annotations

import dataclasses
import enum
from typing import Any

import pytest

import granet

SCHEMA = granet.result_schema()
DEFS: dict[str, Any] = SCHEMA["$defs"]

# Each record type and the schema object it reads.
RECORDS: dict[type, str] = {
    granet.Stage: "Stage",
    granet.Counts: "StateCounts",
    granet.Kkt: "Kkt",
    granet.Certificate: "Certificate",
    granet.Phase: "Phase",
    granet.Solver: "SolverReport",
    granet.Theorem: "Theorem",
    granet.Hypothesis: "Check",
    granet.Hypotheses: "Hypotheses",
    granet.FloppyModes: "FloppyModes",
    granet.Percolation: "Percolation",
    granet.Cluster: "Cluster",
    granet.RigidClusters: "RigidClusters",
    granet.LoadStep: "LoadStep",
    granet.FreeDirection: "FreeDirection",
}

# Records Python reads as the dicts and arrays of ``Result.path``: the test below runs a path.
PATH_RECORDS = ("PathStep", "Band")

# Each enum and the schema's closed set of words it holds.
ENUMS: dict[type[enum.Enum], str] = {
    granet.Status: "Status",
    granet.State: "State",
    granet.Motion: "Motion",
    granet.Method: "Method",
    granet.Form: "QpForm",
    granet.Route: "Route",
    granet.Reason: "Unverified",
    granet.PhaseKind: "PhaseKind",
    granet.PhaseEnd: "PhaseEnd",
}

# Objects Python reads as arrays of ``Result`` rather than as records: each key and the
# attribute that holds it.
ARRAYS: dict[str, dict[str, str]] = {
    "Contact": {
        "i": "edges", "j": "edges", "elongation": "elongation", "reaction": "reaction",
        "state": "states", "motion": "motions", "tangential": "tangential", "margin": "margin",
    },
}

# Each key of the result JSON and the attribute of ``Result`` that holds it.
REPORT: dict[str, str] = {
    "name": "scene", "status": "status", "message": "message", "particles": "radii",
    "interior": "interior", "edges": "edges", "stages": "stages",
    "displacements": "displacements", "contacts": "states", "states": "counts",
    "energy": "energy", "solver": "solver", "theorem": "theorem", "hypotheses": "hypotheses",
    "order_parameter": "order_parameter", "rigid_clusters": "rigid_clusters",
    "unique": "unique", "free_directions": "free_directions",
    "peak_memory_bytes": "peak_memory_bytes", "steps": "steps", "warnings": "warnings",
    "path": "path",
}


def words(name: str) -> set[str]:
    """The closed set of words of a schema enum."""
    definition = DEFS[name]
    if "enum" in definition:
        return set(definition["enum"])
    return {v["const"] for v in definition["oneOf"]}


def test_every_schema_type_is_read_by_python() -> None:
    read = (set(RECORDS.values()) | set(ENUMS.values()) | set(ARRAYS) | set(PATH_RECORDS)
            | {"Hypothesis"})
    assert set(DEFS) == read, (
        f"schema types Python does not read: {sorted(set(DEFS) - read)}; "
        f"mapped but not in the schema: {sorted(read - set(DEFS))}"
    )


@pytest.mark.parametrize("record", list(RECORDS), ids=lambda r: r.__name__)
def test_record_fields_are_the_schema_keys(record: type) -> None:
    definition = DEFS[RECORDS[record]]
    keys = set(definition["properties"])
    fields = {f.name: f for f in dataclasses.fields(record)}
    assert set(fields) == keys, (
        f"{record.__name__}: fields the schema lacks {sorted(set(fields) - keys)}, "
        f"keys the record lacks {sorted(keys - set(fields))}"
    )
    required = set(definition.get("required", ()))
    defaulted = {n for n, f in fields.items()
                 if f.default is not dataclasses.MISSING
                 or f.default_factory is not dataclasses.MISSING}
    assert required.isdisjoint(defaulted), (
        f"{record.__name__}: always-present keys with a default {sorted(required & defaulted)}"
    )


@pytest.mark.parametrize("kind", list(ENUMS), ids=lambda e: e.__name__)
def test_enum_words_are_the_schema_words(kind: type[enum.Enum]) -> None:
    assert {m.value for m in kind} == words(ENUMS[kind])


def test_hypothesis_names_are_the_fields_of_hypotheses() -> None:
    names = words("Hypothesis")
    assert {f.name for f in dataclasses.fields(granet.Hypotheses)} == names
    assert set(DEFS["Hypotheses"]["properties"]) == names


@pytest.mark.parametrize("name", list(ARRAYS))
def test_array_keys_have_their_attribute(name: str) -> None:
    assert set(ARRAYS[name]) == set(DEFS[name]["properties"])
    for attribute in ARRAYS[name].values():
        assert hasattr(granet.Result, attribute), attribute


def test_every_report_key_has_its_attribute() -> None:
    assert set(REPORT) == set(SCHEMA["properties"])
    result = granet.Scene.hex(4, 4, lift=0.01).solve()
    for attribute in REPORT.values():
        assert attribute in dir(result), attribute


def test_a_result_reads_its_steps_and_free_directions() -> None:
    scene = granet.Scene.hex(6, 6, lift=0.02, effects={"steps": 3})
    result = scene.solve()
    assert [s.step for s in result.steps] == [1, 2, 3]
    assert all(type(s.solver) is granet.Method and type(s.status) is granet.Status
               for s in result.steps)
    assert result.steps[-1].fraction == 1.0 and result.steps[-1].verified
    assert result.unique is True and result.free_directions == ()
    assert granet.Scene.hex(6, 6, lift=0.02).solve().steps == ()


def test_the_path_holds_every_key_of_a_path_step() -> None:
    scene = granet.Scene.hex(
        6, 6, jitter=0.05, seed=1, lift=0.02, effects={"geometry": "updated", "steps": 2}
    )
    path = scene.solve().path
    assert set(path) == set(DEFS["PathStep"]["properties"])
    bands = [band for step in path["bands"] for band in step]
    assert bands, "the scene breaks contacts into bands"
    for band in bands:
        assert set(band) == set(DEFS["Band"]["properties"])

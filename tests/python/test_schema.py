"""The Python records against the schema of the result JSON that the Rust types generate: a key
or a word added in Rust fails here until the records (and the accessors of ``Result``) read it."""

from __future__ import annotations

import dataclasses
import enum
import json
from typing import Any

import jsonschema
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


def reachable(name: str) -> set[str]:
    """The schema types that the type `name` refers to, itself included."""
    seen: set[str] = set()
    todo = [name]
    while todo:
        current = todo.pop()
        if current in seen:
            continue
        seen.add(current)
        text = json.dumps(DEFS[current])
        todo += [d for d in DEFS if f'"#/$defs/{d}"' in text]
    return seen


# The witnesses of the checks, which Python keeps as the JSON data they are (`Hypothesis.witness`).
WITNESSES = reachable("Witness")


def test_every_schema_type_is_read_by_python() -> None:
    read = (set(RECORDS.values()) | set(ENUMS.values()) | set(ARRAYS) | set(PATH_RECORDS)
            | {"Hypothesis"} | WITNESSES)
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


def with_hypotheses(scene: granet.Scene) -> granet.Scene:
    """`scene` with its hypotheses checked in the result."""
    data = scene.to_dict()
    data.setdefault("outputs", {})["hypotheses"] = True
    return granet.Scene.from_dict(data)


# Scenes whose results between them hold every check's certificate and most kinds of failure:
# a regular scene (every hypothesis holds), hex boxes with indented sides (a boundary disk off the
# outer face, a lone boundary contact, a wide gap), a uniform-δ lattice (non-generic pre-stress),
# polydisperse disks joined by touching (not a triangulation, not Delaunay, floppy, unanchored),
# and an updated load path.
CONFORMING = {
    "regular": lambda: granet.Scene.regular(6, 5),
    "hex box": lambda: granet.Scene.hex(6, 6, jitter=0.05, lift=0.01),
    "uniform lattice": lambda: granet.Scene.hex(6, 6, lift=0.01, delta=1.0),
    "touching polydisperse": lambda: granet.Scene.hex(
        8, 8, polydispersity=0.1, jitter=0.1, seed=4, lift=0.01, rule="touching"),
    "load path": lambda: granet.Scene.hex(
        6, 6, lift=0.02, effects={"geometry": "updated", "steps": 3}),
}


@pytest.mark.parametrize("name", list(CONFORMING))
def test_results_conform_to_the_schema(name: str) -> None:
    report = json.loads(with_hypotheses(CONFORMING[name]()).solve().to_json())
    jsonschema.validate(report, SCHEMA)
    checks = report["hypotheses"].values()
    assert sum("witness" in c for c in checks) >= 9, report["hypotheses"]

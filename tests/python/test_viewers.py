"""The viewer files of ``Result.write`` (``granet run --write``) read back by the real readers:
OVITO's Python module for the LAMMPS and extended XYZ files, meshio and pyvista for VTK, with
every particle and contact and the values of the result JSON."""

from __future__ import annotations

import json
import pathlib
import subprocess
import sys
from typing import Any

import meshio  # type: ignore[import-untyped]
import numpy as np
import pytest
import pyvista
from ovito.io import import_file
from ovito.modifiers import LoadTrajectoryModifier

import granet

STATES = ["solid", "broken", "undecided", "overlap", "in_group"]
"""The number each file gives a state, from 1."""

BOND_COLUMNS = ["Particle Identifiers.1", "Particle Identifiers.2", "Bond Type", "Reaction",
                "Elongation", "Tangential"]
"""How the columns of the ``.bonds.dump`` file map to OVITO's bond properties."""


@pytest.fixture(scope="module")
def solved() -> tuple[granet.Result, dict[str, Any]]:
    result = granet.Scene.hex(6, 6, jitter=0.05, lift=0.02, name="box").solve()
    return result, json.loads(result.to_json())


def expected(solved: tuple[granet.Result, dict[str, Any]]) -> dict[str, Any]:
    result, report = solved
    contacts = report["contacts"]
    return {
        "centres": result.centres,
        "radii": result.radii,
        "u": np.array(report["displacements"]),
        "edges": np.array([[c["i"], c["j"]] for c in contacts]),
        "state": np.array([STATES.index(c["state"]) + 1 for c in contacts]),
        "reaction": np.array([c["reaction"] for c in contacts]),
        "elongation": np.array([c["elongation"] for c in contacts]),
        "tangential": np.array([c["tangential"] for c in contacts]),
    }


def test_meshio_reads_the_vtu_file(solved: Any, tmp_path: pathlib.Path) -> None:
    want = expected(solved)
    path = tmp_path / "net.vtu"
    assert solved[0].write(path) == [str(path)]
    mesh = meshio.read(path)
    n = len(want["radii"])
    np.testing.assert_array_equal(mesh.points[:, :2], want["centres"])
    np.testing.assert_array_equal(mesh.points[:, 2], np.zeros(n))
    np.testing.assert_array_equal(mesh.point_data["radius"], want["radii"])
    np.testing.assert_array_equal(mesh.point_data["displacement"][:, :2], want["u"])
    np.testing.assert_array_equal(mesh.cells_dict["line"], want["edges"])
    for name in ("state", "reaction", "elongation", "tangential"):
        np.testing.assert_array_equal(mesh.cell_data[name][0], want[name])
    # solid, broken and (between two disks of one wall) in_group: a certified answer
    assert set(want["state"]) <= {1, 2, 5}


@pytest.mark.parametrize("suffix", ["vtu", "vtp"])
def test_pyvista_reads_the_vtk_files(solved: Any, tmp_path: pathlib.Path, suffix: str) -> None:
    want = expected(solved)
    path = tmp_path / f"net.{suffix}"
    solved[0].write(path)
    mesh = pyvista.read(path)
    assert mesh.n_points == len(want["radii"]) and mesh.n_cells == len(want["edges"])
    np.testing.assert_array_equal(mesh.points[:, :2], want["centres"])
    np.testing.assert_array_equal(mesh.point_data["radius"], want["radii"])
    np.testing.assert_array_equal(mesh.point_data["displacement"][:, :2], want["u"])
    if suffix == "vtp":
        lines = mesh.lines.reshape(-1, 3)
        assert (lines[:, 0] == 2).all()
        np.testing.assert_array_equal(lines[:, 1:], want["edges"])
    else:
        np.testing.assert_array_equal(mesh.cells.reshape(-1, 3)[:, 1:], want["edges"])
    for name in ("state", "reaction", "elongation", "tangential"):
        np.testing.assert_array_equal(mesh.cell_data[name], want[name])


def same(actual: Any, desired: Any) -> None:
    """Equal up to the last bit of OVITO's own parsing of decimal text."""
    np.testing.assert_allclose(actual, desired, rtol=1e-15, atol=1e-300)


def by_id(values: Any, ids: Any) -> Any:
    """Values in particle order (OVITO keeps the file's order; ids count from 1)."""
    out = np.empty_like(values)
    out[np.asarray(ids) - 1] = values
    return out


def check_bonds(bonds: Any, ids: Any, want: dict[str, Any]) -> None:
    topology = np.sort(np.asarray(ids)[bonds.topology[...]] - 1, axis=1)
    np.testing.assert_array_equal(topology, want["edges"])
    np.testing.assert_array_equal(bonds["Bond Type"][...], want["state"])


def test_ovito_reads_the_data_file_with_the_contacts_as_bonds(
    solved: Any, tmp_path: pathlib.Path
) -> None:
    result, report = solved
    want = expected(solved)
    path = tmp_path / "net.data"
    result.write(path)
    data = import_file(str(path)).compute()
    particles = data.particles
    ids = particles["Particle Identifier"][...]
    same(by_id(particles.positions[...][:, :2], ids), want["centres"])
    same(by_id(particles["Radius"][...], ids), want["radii"])
    check_bonds(particles.bonds, ids, want)
    assert [t.name for t in particles.bonds.bond_types.types] == STATES
    names = ["interior", *result.group_names]
    assert [t.name for t in particles.particle_types.types] == names
    types = by_id(particles["Particle Type"][...], ids)
    np.testing.assert_array_equal(types, np.where(result.group_of >= 0, result.group_of + 2, 1))


def test_ovito_reads_the_dump_and_its_bonds(solved: Any, tmp_path: pathlib.Path) -> None:
    result, _ = solved
    want = expected(solved)
    dump = tmp_path / "net.dump"
    written = result.write(dump)
    assert written == [str(dump), str(tmp_path / "net.bonds.dump")]
    pipeline = import_file(str(dump))
    bonds = LoadTrajectoryModifier()
    bonds.source.load(written[1], columns=BOND_COLUMNS)
    pipeline.modifiers.append(bonds)
    data = pipeline.compute()
    particles = data.particles
    ids = particles["Particle Identifier"][...]
    same(by_id(particles.positions[...][:, :2], ids), want["centres"])
    same(by_id(particles["Radius"][...], ids), want["radii"])
    u = by_id(particles["Displacement"][...], ids)
    same(u[:, :2], want["u"])
    check_bonds(particles.bonds, ids, want)
    for name in ("reaction", "elongation", "tangential"):
        same(particles.bonds[name.capitalize()][...], want[name])


def test_ovito_reads_the_data_file_with_the_dump_and_bonds_as_trajectories(
    solved: Any, tmp_path: pathlib.Path
) -> None:
    """The layout the reference page describes: topology, then particles, then contacts."""
    result, _ = solved
    want = expected(solved)
    result.write(tmp_path / "net.data")
    dump, local = result.write(tmp_path / "net.dump")
    pipeline = import_file(str(tmp_path / "net.data"))
    particles_in_time = LoadTrajectoryModifier()
    particles_in_time.source.load(dump)
    bonds = LoadTrajectoryModifier()
    bonds.source.load(local, columns=BOND_COLUMNS)
    pipeline.modifiers.extend([particles_in_time, bonds])
    particles = pipeline.compute().particles
    ids = particles["Particle Identifier"][...]
    same(by_id(particles["Displacement"][...], ids)[:, :2], want["u"])
    check_bonds(particles.bonds, ids, want)
    same(particles.bonds["Reaction"][...], want["reaction"])
    # The bonds file brings its bond types by number: the data file's labels give way.
    assert sorted(t.id for t in particles.bonds.bond_types.types) == sorted(set(want["state"]))


def test_ovito_reads_the_extended_xyz_file(solved: Any, tmp_path: pathlib.Path) -> None:
    result, _ = solved
    want = expected(solved)
    path = tmp_path / "net.xyz"
    result.write(path)
    particles = import_file(str(path)).compute().particles
    ids = particles["Particle Identifier"][...]
    same(by_id(particles.positions[...][:, :2], ids), want["centres"])
    same(by_id(particles["Radius"][...], ids), want["radii"])
    same(by_id(particles["displacement"][...], ids)[:, :2], want["u"])
    names = {t.id: t.name for t in particles.particle_types.types}
    species = by_id(np.array([names[t] for t in particles["Particle Type"][...]]), ids)
    groups = ["interior", *result.group_names]
    np.testing.assert_array_equal(species, [groups[g + 1] for g in result.group_of])


def test_the_command_line_writes_what_python_writes(solved: Any, tmp_path: pathlib.Path) -> None:
    scene = tmp_path / "box.toml"
    scene.write_text(solved[0].scene.to_toml())
    done = subprocess.run(
        [sys.executable, "-m", "granet", "run", str(scene), "--write", str(tmp_path / "cli.vtu")],
        capture_output=True, text=True,
    )
    assert done.returncode == 0, done.stderr
    solved[0].write(tmp_path / "py.vtu")
    a, b = meshio.read(tmp_path / "cli.vtu"), meshio.read(tmp_path / "py.vtu")
    np.testing.assert_array_equal(a.cells_dict["line"], b.cells_dict["line"])
    np.testing.assert_array_equal(a.cell_data["state"][0], b.cell_data["state"][0])


def test_bad_paths_raise_value_errors_naming_the_file(solved: Any, tmp_path: pathlib.Path) -> None:
    result, _ = solved
    with pytest.raises(ValueError, match=r"net\.vtk: unknown viewer format"):
        result.write(tmp_path / "net.vtk")
    with pytest.raises(granet.GranetError, match=r"no_folder/net\.xyz"):
        result.write(tmp_path / "no_folder" / "net.xyz")
    (tmp_path / "taken.data").mkdir()
    with pytest.raises(ValueError, match=r"taken\.data"):
        result.write(tmp_path / "taken.data")

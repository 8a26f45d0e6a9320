"""arrays -> scene -> file -> scene gives the same scene and the same result."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import granet


def jittered_arrays() -> tuple[np.ndarray, list[dict[str, object]]]:
    hexed = granet.Scene.hex(6, 6, jitter=0.15, seed=11, polydispersity=0.2).solve()
    particles = np.column_stack([hexed.centres, hexed.radii])
    groups = [
        {"name": "floor", "particles": hexed.group_of == 0},
        {"name": "lid", "particles": hexed.group_of == 1, "translate": [0.01, 0.02],
         "rotate": -1e-3, "about": [2.5, 4.0]},
        {"name": "walls", "particles": np.flatnonzero(hexed.group_of >= 2),
         "translate": np.array([0.005, 0.01])},
    ]
    return particles, groups


def same_result(a: granet.Result, b: granet.Result) -> None:
    assert a.status == b.status == "optimal"
    np.testing.assert_array_equal(a.edges, b.edges)
    np.testing.assert_array_equal(a.displacements, b.displacements)
    np.testing.assert_array_equal(a.elongation, b.elongation)
    np.testing.assert_array_equal(a.reaction, b.reaction)
    np.testing.assert_array_equal(a.states, b.states)
    assert a.energy == b.energy


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_arrays_scene_file_scene(tmp_path: Path, suffix: str) -> None:
    particles, groups = jittered_arrays()
    scene = granet.Scene.from_arrays(particles, groups, d=5e3, delta={"uniform": [0.6, 0.9], "seed": 4},
                                     name="round-trip")
    path = tmp_path / f"scene{suffix}"
    scene.write(path)
    again = granet.Scene.from_file(path)
    assert again == scene
    assert again.name == "round-trip"
    same_result(scene.solve(), again.solve())
    np.testing.assert_array_equal(again.solve().centres, particles[:, :2])


# Particle 1 is held by two collinear contacts only: a free direction (docs/certificate.md,
# "Free directions"); the round trip is what is tested here.
@pytest.mark.filterwarnings("ignore::granet.UncertifiedWarning")
def test_explicit_edges_and_delta_list_round_trip(tmp_path: Path) -> None:
    particles = np.array([[0, 0, 0.5], [1, 0, 0.5], [0.5, 0.9, 0.5], [0.5, -0.9, 0.5],
                          [1.5, 0.9, 0.5]])
    edges = np.array([[0, 1], [0, 2], [1, 2], [0, 3], [1, 3], [2, 4], [1, 4]])
    scene = granet.Scene.from_arrays(
        particles, [{"particles": [0, 3, 4], "translate": [0.0, 0.01]}], edges=edges,
        delta=np.linspace(0.5, 1.0, len(edges)), d=10.0,
    )
    path = tmp_path / "explicit.toml"
    path.write_text(scene.to_toml())
    again = granet.Scene.from_file(path)
    assert again == scene
    same_result(scene.solve(), again.solve())
    np.testing.assert_array_equal(scene.solve().delta, np.linspace(0.5, 1.0, len(edges)))


def test_dict_round_trip() -> None:
    scene = granet.Scene.default()
    assert granet.Scene.from_dict(scene.to_dict()) == scene
    assert granet.Scene.from_json(scene.to_json()) == scene
    assert granet.Scene.from_toml(scene.to_toml()) == scene


def test_hex_reproduces_the_default_scene() -> None:
    default = granet.Scene.default().to_dict()
    hexed = granet.Scene.hex(
        16, 16, jitter=0.05, seed=0, shear=0.05, lift=0.05, name="shear-box",
        delta=default["model"]["delta"], d=default["model"]["d"], solve=default["solve"],
        outputs=default["outputs"],
    )
    assert hexed == granet.Scene.default()


def test_the_python_command_line_reads_what_scene_write_wrote(tmp_path: Path) -> None:
    from granet.__main__ import main

    path = tmp_path / "box.json"
    granet.Scene.hex(5, 5, lift=0.01).write(path)
    assert main(["run", str(path), "--out", str(tmp_path / "r.json")]) == 0
    assert '"status": "optimal"' in (tmp_path / "r.json").read_text()

"""Every bad input of the contract raises a ValueError whose message names what is wrong."""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pytest

import granet

# a unit rhombus: 0 and 1 on the x axis, 2 above, 3 below
RHOMBUS = [[0.0, 0.0, 0.5], [1.0, 0.0, 0.5], [0.5, 0.9, 0.5], [0.5, -0.9, 0.5]]
WALLS = [{"name": "base", "particles": [0, 1]}]


def arrays(**options: Any) -> Callable[[], Any]:
    options.setdefault("groups", WALLS)
    particles = options.pop("particles", RHOMBUS)
    return lambda: granet.Scene.from_arrays(particles, **options).solve()


CASES: dict[str, tuple[Callable[[], Any], type, str]] = {
    "nan_coordinate": (
        arrays(particles=[[0, math.nan, 0.5], [1, 0, 0.5]]),
        granet.SceneError,
        r"packing.particles\[0\] \(y\): NaN is not a finite number",
    ),
    "infinite_radius": (
        arrays(particles=[[0, 0, math.inf], [1, 0, 0.5]]),
        granet.SceneError,
        r"packing.particles\[0\] \(radius\): inf is not a finite number",
    ),
    "zero_radius": (
        arrays(particles=[[0, 0, 0.5], [1, 0, 0.0]]),
        granet.SceneError,
        r"particle 1: radius 0 is not positive",
    ),
    "negative_radius": (
        arrays(particles=[[0, 0, -0.5], [1, 0, 0.5]]),
        granet.SceneError,
        r"particle 0: radius -0.5 is not positive",
    ),
    "duplicate_centres": (
        arrays(particles=RHOMBUS + [[1.0, 0.0, 0.3]]),
        granet.GeometryError,
        r"particles 1 and 4 have the same centre \(1, 0\)",
    ),
    "group_id_out_of_range": (
        arrays(groups=[{"name": "base", "particles": [0, 9]}]),
        granet.SceneError,
        r"groups\[0\].particles \(base\): particle id 9 is out of range \(the packing has 4",
    ),
    "edge_id_out_of_range": (
        arrays(edges=[[0, 1], [1, 7]]),
        ValueError,
        r"7",
    ),
    "particle_in_two_groups": (
        arrays(groups=[{"name": "a", "particles": [0, 1]}, {"name": "b", "particles": [1]}]),
        granet.SceneError,
        r"particle 1 is in two groups: a and b",
    ),
    "crossing_edges": (
        arrays(edges=[[0, 1], [2, 3], [0, 2]]),
        granet.GeometryError,
        r"contacts.edges: edges \(.*\) and \(.*\) cross",
    ),
    "repeated_edge": (
        arrays(edges=[[0, 1], [0, 2], [1, 0]]),
        granet.GeometryError,
        r"contacts.edges: edge \(0, 1\) is given twice \(positions 0 and 2\)",
    ),
    "self_loop": (
        arrays(edges=[[0, 1], [2, 2]]),
        granet.GeometryError,
        r"contacts.edges\[1\]: edge \(2, 2\) joins a particle to itself",
    ),
    "delta_list_wrong_length": (
        arrays(delta=[0.5, 0.6, 0.7]),
        granet.SceneError,
        r"model.delta: the list has 3 values but the contact graph has 5 edges",
    ),
    "delta_list_below_half": (
        arrays(delta=[0.5, 0.6, 0.7, 0.4, 0.9]),
        granet.SceneError,
        r"model.delta\[3\] \(edge 3 in canonical order\): 0.4 is outside \[1/2, 1\]",
    ),
    "delta_not_numbers": (
        arrays(delta=["half"] * 5),
        granet.ParseError,
        r"model.delta: invalid type: string \"half\", expected f64",
    ),
    "delta_above_one": (
        arrays(delta=1.5),
        granet.SceneError,
        r"model.delta: 1.5 is outside \[1/2, 1\]",
    ),
    "delta_uniform_reversed": (
        arrays(delta={"uniform": [0.9, 0.6], "seed": 1}),
        granet.SceneError,
        r"model.delta.uniform: lo = 0.9 exceeds hi = 0.6",
    ),
    "interpenetrating_walls": (
        arrays(groups=[{"name": "l", "particles": [0]},
                       {"name": "r", "particles": [1], "translate": [-0.1, 0.0]}]),
        granet.InterpenetrationError,
        r"interpenetrate on 1 edge\(s\): \(0, 1\) shortened by 1.000e-1",
    ),
    "unknown_key_in_group": (
        arrays(groups=[{"name": "base", "particles": [0, 1], "colour": "red"}]),
        granet.ParseError,
        r"groups: unknown field `colour`",
    ),
    "unknown_key_at_top": (
        lambda: granet.Scene.from_dict({"packing": {"particles": RHOMBUS}, "modle": {"d": 1}}),
        granet.ParseError,
        r"unknown field `modle`, expected one of",
    ),
    "unknown_key_in_toml": (
        lambda: granet.Scene.from_toml("[packing]\nparticles = [[0, 0, 1]]\n[model]\nD = 1\n"),
        granet.ParseError,
        r"unknown field `D`",
    ),
    "particles_not_n_by_3": (
        arrays(particles=np.zeros((4, 2))),
        granet.SceneError,
        r"particles: expected an array_like of shape \(N, 3\) \(\[x, y, radius\] per row\), "
        r"got shape \(4, 2\)",
    ),
    "empty_packing": (
        arrays(particles=np.zeros((0, 3)), groups=[]),
        granet.SceneError,
        r"packing.particles: the list is empty",
    ),
    "non_positive_d": (
        arrays(d=0.0),
        granet.SceneError,
        r"model.d: 0 is not positive",
    ),
    "nan_translation": (
        arrays(groups=[{"name": "base", "particles": [0, 1], "translate": [math.nan, 0]}]),
        granet.SceneError,
        r"groups\[0\].translate \(base\): NaN is not a finite number",
    ),
    "unknown_rule": (
        arrays(rule="nearest"),
        granet.ParseError,
        r"contacts.rule: unknown variant `nearest`",
    ),
    "explicit_without_edges": (
        arrays(rule="explicit"),
        granet.SceneError,
        r"contacts.edges: rule = \"explicit\" needs an edge list",
    ),
    "float_particle_id": (
        arrays(groups=[{"name": "base", "particles": [0.0, 1.0]}]),
        granet.ParseError,
        r"groups.particles: invalid type: floating point `0.0`, expected i64",
    ),
    "not_scene_data": (
        arrays(groups=[{"name": "base", "particles": {0, 1}}]),
        granet.ParseError,
        r"groups\[0\].particles: a value of type set is not scene data",
    ),
    "mask_of_wrong_length": (
        arrays(groups=[{"name": "base", "particles": np.array([True, False])}]),
        granet.SceneError,
        r"a boolean mask needs one entry per particle \(4\)",
    ),
    "side_without_generator": (
        arrays(groups=[{"name": "base", "side": "bottom"}]),
        granet.SceneError,
        r"`side` selects particles of a generated packing",
    ),
    "hex_too_small": (
        lambda: granet.Scene.hex(1, 5),
        granet.SceneError,
        r"packing.generator: nx and ny must be at least 2",
    ),
    "hex_jitter_too_large": (
        lambda: granet.Scene.hex(4, 4, jitter=0.5),
        granet.SceneError,
        r"packing.generator.jitter: 0.5 is outside \[0, 0.5\)",
    ),
    "hex_groups_and_motion": (
        lambda: granet.Scene.hex(4, 4, lift=0.1, groups=[{"side": "top"}]),
        granet.SceneError,
        r"give either `groups` or the shear box's `shear` and `lift`",
    ),
    "shear_box_without_lift": (
        lambda: granet.Scene.hex(4, 4, shear=0.1).solve(),
        granet.InterpenetrationError,
        r"the wall motions make boundary particles interpenetrate on \d+ edge\(s\): \(\d+, \d+\)",
    ),
    "tolerance_out_of_range": (
        lambda: granet.Scene.default().solve(tolerance=2.0),
        granet.SceneError,
        r"solve.tolerance: 2 is outside \[1e-14, 0.1\]",
    ),
    "toml_syntax": (
        lambda: granet.Scene.from_toml("[packing\n"),
        granet.ParseError,
        r"cannot parse the scene as TOML",
    ),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_input_raises_value_error(case: str) -> None:
    make, kind, message = CASES[case]
    with pytest.raises(kind, match=message) as info:
        make()
    assert isinstance(info.value, ValueError)
    assert isinstance(info.value, granet.GranetError)
    # the core marks its errors (the command line's exit status 2); Python's own checks are too
    assert getattr(info.value, "bad_input", True) is True
    assert "\n" not in str(info.value)


def test_hierarchy() -> None:
    for kind in (granet.ParseError, granet.SceneError, granet.UnsupportedError,
                 granet.NumericalError):
        assert issubclass(kind, granet.GranetError)
    assert issubclass(granet.GeometryError, granet.SceneError)
    assert issubclass(granet.InterpenetrationError, granet.SceneError)
    assert issubclass(granet.GranetError, ValueError)
    assert granet.GranetError.__module__ == "granet"


def test_missing_file_is_an_os_error(tmp_path: Path) -> None:
    path = tmp_path / "missing.toml"
    with pytest.raises(OSError, match="missing.toml: No such file"):
        granet.Scene.from_file(path)


def test_bad_file_names_the_key(tmp_path: Path) -> None:
    path = tmp_path / "bad.json"
    path.write_text('{"packing": {"particles": [[0, 0, 1]]}, "outputs": {"plots": "x"}}')
    with pytest.raises(granet.ParseError, match="cannot parse the scene as JSON: unknown field `plots`"):
        granet.Scene.from_file(path)


def test_scene_cannot_be_made_directly() -> None:
    with pytest.raises(TypeError):
        granet.Scene("scene")  # type: ignore[arg-type]


@pytest.mark.parametrize("x", [1e-300, 1e61])
def test_coordinates_outside_the_delaunay_range(x: float) -> None:
    with pytest.raises(ValueError, match="particle 2 centre"):
        granet.Scene.from_arrays([[0, 0, 0.5], [1, 0, 0.5], [x, 1, 0.5]]).solve()


def test_the_default_solve_is_certified() -> None:
    scene = granet.Scene.hex(5, 5, jitter=0.05, lift=0.01)
    result = scene.solve()
    assert result.status == "optimal"
    certificate = result.solver.certificate
    assert certificate.verified is True
    assert certificate.epsilon <= certificate.tolerance == 1e-10
    assert "solve.exact" in [s.name for s in result.stages]
    assert result.counts is not None and result.counts.undecided == 0
    alone = scene.solve(exact=False).solver.certificate
    assert alone.verified is False and alone.reason is granet.Reason.NOT_ASKED


def test_solver_choice_and_agreement() -> None:
    """granet's interior point (solver="ipm") and clarabel agree on the displacements; an
    unknown solver name is a ValueError naming the field."""
    scene = granet.Scene.hex(6, 6, jitter=0.05, lift=0.02)
    a = scene.solve(tolerance=1e-10, solver="clarabel")
    b = scene.solve(tolerance=1e-10, solver="ipm")
    assert a.solver.name == "clarabel" and b.solver.name == "ipm"
    # The default is certified; with exact=False, "auto" is granet's interior point when it
    # converges, as here.
    assert scene.solve(tolerance=1e-10).solver.name == "exact"
    assert scene.solve(tolerance=1e-10, exact=False).solver.name == "ipm"
    assert "solve.ipm" in [s.name for s in b.stages]
    scale = float(np.abs(a.displacements).max())
    assert float(np.abs(a.displacements - b.displacements).max()) <= 1e-5 * scale
    with pytest.raises(ValueError, match="solve.solver"):
        scene.solve(solver="simplex")


@pytest.mark.parametrize("k", [-1, -(2**70), 1.0, 1.5, True, "1", None])
def test_a_bad_order_parameter_radius_is_a_plain_value_error(k: Any) -> None:
    result = granet.Scene.hex(5, 5, lift=0.01).solve()
    with pytest.raises(granet.SceneError, match=rf"order_parameter: k = {re.escape(repr(k))} "
                       r"is not a non-negative integer \(a hop radius\)"):
        result.order_parameter(k)


def test_order_parameter_takes_numpy_and_huge_radii() -> None:
    result = granet.Scene.hex(5, 5, lift=0.01).solve()
    whole = result.order_parameter(25)
    np.testing.assert_array_equal(result.order_parameter(np.int64(25)), whole)
    np.testing.assert_array_equal(result.order_parameter(2**70), whole)
    # Contacts within one wall group are outside the order parameter.
    assert np.allclose(whole, result.solid[result.states != "in_group"].mean())


NEGATIVE = "[packing]\nparticles = [[0, 0, 0.5], [1, 0, 0.5], [0.5, 0.9, 0.5]]\n"


@pytest.mark.parametrize(
    "make",
    [
        lambda: granet.Scene.from_toml(
            NEGATIVE + '[[groups]]\nname = "wall"\nparticles = [0, -1]\n'),
        lambda: granet.Scene.from_json(
            '{"packing": {"particles": [[0, 0, 0.5], [1, 0, 0.5]]},'
            ' "groups": [{"name": "wall", "particles": [0, -1]}]}'),
        lambda: granet.Scene.from_dict({
            "packing": {"particles": [[0, 0, 0.5], [1, 0, 0.5]]},
            "groups": [{"name": "wall", "particles": [0, -1]}],
        }),
        lambda: granet.Scene.from_arrays(RHOMBUS, [{"name": "wall", "particles": np.array([0, -1])}]),
        lambda: granet.Scene.hex(4, 4, groups=[{"name": "wall", "particles": [-1]}]),
    ],
    ids=["toml", "json", "dict", "arrays", "hex"],
)
def test_a_negative_group_id_names_the_group_and_the_id(make: Callable[[], Any]) -> None:
    with pytest.raises(granet.ParseError, match=r"groups\[0\]\.particles \(wall\): particle id "
                       r"-1 is negative") as caught:
        make()
    assert "usize" not in str(caught.value) and isinstance(caught.value, ValueError)

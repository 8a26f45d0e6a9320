"""Scenes whose minimizer is derived by hand, as in tests/hand_solvable.rs.

The six spokes of the hex ring have directions ``q_k`` at 60 (k - 1) degrees, so
``sum q_k = 0`` and ``sum q_k q_k^T = 3 I``; the three spokes of the triangle (90, 210, 330
degrees) have ``sum q_k = 0`` and ``sum q_k q_k^T = 3/2 I``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import (
    TIGHT,
    hex_ring_particles,
    hex_ring_scene,
    kkt_residual,
    radial,
    triangle_particles,
    triangle_scene,
)

import granet


def energy(d: float, theta: np.ndarray, delta: np.ndarray) -> float:
    return float(0.5 * ((theta - d * delta) ** 2).sum() / d**3)


def assert_states(result: granet.Result, expected: list[str]) -> None:
    """``active`` means solid or undecided (a degenerate active contact), never broken."""
    assert result.states is not None
    for e, (got, want) in enumerate(zip(result.states, expected)):
        ok = got != "broken" if want == "active" else got == want
        assert ok, f"contact {e} {tuple(result.edges[e])}: {got}, expected {want}"


def test_ring_fixed_walls_uniform_prestress() -> None:
    # The spokes need -q_k . u_0 >= 0 for six directions with q_{k+3} = -q_k: u_0 = 0 and
    # every theta = 0; Q = 1/2 d^-3 12 (3/4 d)^2 = 3.375 at d = 1.
    result = hex_ring_scene(1.0, 0.75, lambda x: [0.0, 0.0]).solve()
    assert result.status == "optimal"
    np.testing.assert_allclose(result.displacements, 0.0, atol=1e-9)
    np.testing.assert_allclose(result.elongation, 0.0, atol=1e-9)
    assert_states(result, ["active"] * 6 + ["solid"] * 6)
    assert result.energy == pytest.approx(3.375, rel=1e-8)
    assert kkt_residual(result, 1.0) < 1e-8


def test_ring_translated_as_one_group() -> None:
    # Feasibility leaves only u_0 = c: every contact keeps its length and every spoke is stuck.
    c = [0.03, -0.02]
    delta = [1.0] + [0.5] * 11
    scene = granet.Scene.from_arrays(
        hex_ring_particles(),
        [{"name": "ring", "particles": range(1, 7), "translate": c}],
        d=10.0,
        delta=delta,
        edges=[[0, k] for k in range(1, 7)] + [[1, 2], [2, 3], [3, 4], [4, 5], [5, 6], [1, 6]],
        solve=TIGHT,
    )
    result = scene.solve()
    np.testing.assert_allclose(result.displacements, np.tile(c, (7, 1)), atol=1e-10)
    assert_states(result, ["active"] * 6 + ["in_group"] * 6)
    assert result.motions is not None
    for e in range(6):
        if result.states[e] == "solid":
            assert result.motions[e] == "stuck"
    np.testing.assert_allclose(result.tangential[:6], 0.0, atol=1e-8 * 0.03)


def test_ring_rotated_as_one_group() -> None:
    # u_0 = c + alpha K (0 - x*) = (0.012, 0.023); the spokes slide with tangential -alpha.
    c, alpha, about = [0.01, 0.02], 0.01, [0.3, -0.2]
    p = np.array(hex_ring_particles())
    scene = granet.Scene.from_arrays(
        p,
        [{"name": "ring", "particles": range(1, 7), "translate": c, "rotate": alpha,
          "about": about}],
        d=1.0,
        delta=0.75,
        edges=[[0, k] for k in range(1, 7)] + [[1, 2], [2, 3], [3, 4], [4, 5], [5, 6], [1, 6]],
        solve=TIGHT,
    )
    result = scene.solve()
    rel = p[:, :2] - about
    u = np.column_stack([c[0] + alpha * rel[:, 1], c[1] - alpha * rel[:, 0]])
    u[0] = [0.012, 0.023]
    np.testing.assert_allclose(result.displacements, u, atol=1e-9)
    np.testing.assert_allclose(result.tangential[:6], -alpha, atol=1e-9)
    for e in range(6):
        if result.states[e] == "solid":
            assert result.motions[e] == "sheared"


def test_ring_expanded_uniform_prestress() -> None:
    # u_k = eps q_k: the unconstrained minimizer u_0 = 0 is feasible, theta = eps everywhere
    # (a regular hexagon's side equals its radius), lambda = 0: all broken.
    eps = 0.01
    result = hex_ring_scene(1.0, 0.75, radial(eps)).solve()
    np.testing.assert_allclose(result.displacements[0], 0.0, atol=1e-10)
    np.testing.assert_allclose(result.elongation, eps, atol=1e-10)
    assert_states(result, ["broken"] * 12)
    # mu = lambda~ / d^2 with lambda~ the O(1) multiplier of the scaled problem
    np.testing.assert_allclose(result.reaction, 0.0, atol=1e-6 / 1.0**2)


def test_ring_expanded_one_strong_spoke() -> None:
    # delta = 1 on spoke (0,1), 1/2 elsewhere, d = 1: the unconstrained u_0 = (-1/6, 0) shortens
    # spoke (0,4); the bound theta_4 = eps + x >= 0 binds: u_0 = (-eps, 0),
    # theta_k = eps (1 + cos phi_k), lambda_4 = d/2 - 3 eps (unique), mu = lambda / d^3.
    eps, d = 0.01, 1.0
    delta = [1.0] + [0.5] * 11
    result = hex_ring_scene(d, delta, radial(eps)).solve()
    np.testing.assert_allclose(result.displacements[0], [-eps, 0.0], atol=1e-9)
    theta = [2 * eps, 1.5 * eps, 0.5 * eps, 0.0, 0.5 * eps, 1.5 * eps] + [eps] * 6
    np.testing.assert_allclose(result.elongation, theta, atol=1e-9)
    states = ["broken"] * 12
    states[3] = "solid"
    assert_states(result, states)
    assert result.reaction[3] == pytest.approx((d / 2 - 3 * eps) / d**3, rel=1e-6)
    assert result.reaction[0] == pytest.approx(0.0, abs=1e-6 / d**2)
    assert result.energy == pytest.approx(energy(d, np.array(theta), np.array(delta)), rel=1e-7)
    assert result.theorem is not None
    assert result.theorem.holds is False
    assert result.theorem.violations == (0,)
    assert kkt_residual(result, d) < 1e-8


def test_ring_expanded_one_strong_spoke_unconstrained() -> None:
    # Without impenetrability: one least-squares solve, u_0 = (-d/6, 0),
    # theta_k = eps + (d/6) cos phi_k on the spokes.
    eps, d = 0.01, 1.0
    delta = [1.0] + [0.5] * 11
    scene = hex_ring_scene(d, delta, radial(eps), effects={"impenetrability": False})
    result = scene.solve()
    assert result.status == "optimal"
    assert result.solver.name is granet.Method.CHOLESKY
    np.testing.assert_allclose(result.displacements[0], [-d / 6, 0.0], atol=1e-12)
    theta = [eps + d / 6 * math.cos(math.radians(60 * k)) for k in range(6)] + [eps] * 6
    np.testing.assert_allclose(result.elongation, theta, atol=1e-12)
    assert kkt_residual(result, d) < 1e-10


@pytest.mark.parametrize("d", [1.0, 1e3, 0.03])
def test_triangle_expanded_one_strong_spoke(d: float) -> None:
    # By symmetry u_0 = (0, y); minimizing gives y = -d/3, feasible iff eps - d/6 >= 0.
    # d > 6 eps: y = -2 eps, theta = (3 eps, 0, 0), lambda_2 = lambda_3 = d/2 - 3 eps, and two
    # solid non-collinear contacts: the theorem holds. d < 6 eps: all broken.
    eps = 0.01
    delta = [1.0, 0.5, 0.5, 0.75, 0.75, 0.75]
    result = triangle_scene(d, delta, radial(eps)).solve()
    bound = d > 6 * eps
    s3 = math.sqrt(3.0)
    if bound:
        y, theta, states = -2 * eps, [3 * eps, 0.0, 0.0], ["broken", "solid", "solid"]
        mu = (d / 2 - 3 * eps) / d**3
        assert result.reaction[1] == pytest.approx(mu, rel=1e-6)
        assert result.reaction[2] == pytest.approx(mu, rel=1e-6)
    else:
        y = -d / 3
        theta, states = [eps + d / 3, eps - d / 6, eps - d / 6], ["broken"] * 3
    tol = 1e-8 * eps
    np.testing.assert_allclose(result.displacements[0], [0.0, y], atol=tol)
    walls = eps * np.array(triangle_particles())[1:, :2]
    np.testing.assert_allclose(result.displacements[1:], walls, atol=1e-15)
    np.testing.assert_allclose(result.elongation, theta + [eps * s3] * 3, atol=tol)
    assert_states(result, states + ["broken"] * 3)
    assert result.theorem is not None and result.theorem.holds is bound
    assert kkt_residual(result, d) < 1e-7


def test_triangle_moved_as_one_group() -> None:
    # Only the rigid motion itself is feasible: u_0 = c + alpha K (0 - x*) = (-0.015, 0.005).
    c, alpha, about = [-0.02, 0.01], -0.005, [1.0, 1.0]
    p = np.array(triangle_particles())
    scene = granet.Scene.from_arrays(
        p,
        [{"name": "corners", "particles": [1, 2, 3], "translate": c, "rotate": alpha,
          "about": about}],
        d=1e4,
        delta=0.6,
        edges=[[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]],
        solve=TIGHT,
    )
    result = scene.solve()
    np.testing.assert_allclose(result.displacements[0], [-0.015, 0.005], atol=1e-9)
    np.testing.assert_allclose(result.elongation, 0.0, atol=1e-9)
    assert_states(result, ["active"] * 3 + ["in_group"] * 3)


def test_fixed_boundary_hex_does_not_move() -> None:
    # Every wall fixed: u = 0 is the only feasible point of a full triangulation.
    result = granet.Scene.hex(6, 6, jitter=0.05, seed=2).solve()
    assert result.status == "optimal"
    np.testing.assert_allclose(result.displacements, 0.0, atol=1e-8)
    assert not (result.states == "broken").any()


def test_infeasible_scene_reports_status(infeasible_scene: granet.Scene) -> None:
    result = infeasible_scene.solve()
    assert result.status == "infeasible"
    assert result.message and "constraint set is empty" in result.message
    assert not result.solved
    for name in ("displacements", "elongation", "reaction", "states", "solid", "motions"):
        with pytest.raises(granet.GranetError, match=r"\w+: no solution, the solve ended 'infeasible'"):
            getattr(result, name)
    assert result.edges.shape == (4, 2)
    assert result.energy is None
    for name in ("theorem", "counts", "rigid_clusters"):
        with pytest.raises(granet.NotComputedError, match=f"{name}: no solution, the solve "
                           "ended 'infeasible'"):
            getattr(result, name)
    with pytest.raises(granet.GranetError, match="no contact states"):
        result.order_parameter(1)

"""Translating, rotating or rescaling a whole scene (centres, radii, wall motions, centres of
rotation, and d with the lengths) transforms the displacements the same way and keeps the
contact graph and the contact states."""

from __future__ import annotations

import math
from typing import Any, Callable

import numpy as np
import pytest
from conftest import kkt_residual

import granet

D = 1e3


def base_scene() -> tuple[np.ndarray, list[dict[str, Any]]]:
    """A jittered 7 x 6 shear box with a slightly rotated top wall, as arrays."""
    hexed = granet.Scene.hex(7, 6, jitter=0.1, seed=5).solve()
    particles = np.column_stack([hexed.centres, hexed.radii])
    members = {name: np.flatnonzero(hexed.group_of == k) for k, name in enumerate(hexed.group_names)}
    top = particles[members["top"], :2].mean(axis=0)
    groups = [
        {"name": "bottom", "particles": members["bottom"], "translate": [0.0, 0.0]},
        {"name": "top", "particles": members["top"], "translate": [0.02, 0.03],
         "rotate": 5e-4, "about": top},
        {"name": "left", "particles": members["left"], "translate": [0.01, 0.015]},
        {"name": "right", "particles": members["right"], "translate": [0.01, 0.015]},
    ]
    return particles, groups


def transformed(
    particles: np.ndarray,
    groups: list[dict[str, Any]],
    point: Callable[[np.ndarray], np.ndarray],
    vector: Callable[[np.ndarray], np.ndarray],
    scale: float,
) -> granet.Scene:
    p = particles.copy()
    p[:, :2] = point(p[:, :2])
    p[:, 2] *= scale
    moved = []
    for g in groups:
        g = dict(g)
        g["translate"] = vector(np.asarray(g["translate"], dtype=float))
        if "about" in g:
            g["about"] = point(np.asarray(g["about"], dtype=float))
        moved.append(g)
    return granet.Scene.from_arrays(p, moved, d=D * scale, delta={"uniform": [0.5, 1.0], "seed": 2},
                                    solve={"tolerance": 1e-10})


def rotation(phi: float) -> np.ndarray:
    return np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]])


CASES = {
    "translation": (lambda x: x + [123.25, -47.5], lambda v: v, lambda u: u, 1.0),
    "rotation": (
        lambda x: x @ rotation(0.7).T,
        lambda v: v @ rotation(0.7).T,
        lambda u: u @ rotation(0.7).T,
        1.0,
    ),
    "rescaling_up": (lambda x: 1e3 * x, lambda v: 1e3 * v, lambda u: 1e3 * u, 1e3),
    "rescaling_down": (lambda x: 1e-3 * x, lambda v: 1e-3 * v, lambda u: 1e-3 * u, 1e-3),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_invariance(case: str) -> None:
    point, vector, expect_u, scale = CASES[case]
    particles, groups = base_scene()
    identity = transformed(particles, groups, lambda x: x, lambda v: v, 1.0).solve()
    moved = transformed(particles, groups, point, vector, scale).solve()
    assert identity.status == moved.status == "optimal"
    np.testing.assert_array_equal(identity.edges, moved.edges)
    wall = 0.03 * scale
    np.testing.assert_allclose(moved.displacements, expect_u(identity.displacements), atol=1e-7 * wall)
    np.testing.assert_allclose(moved.elongation, scale * identity.elongation, atol=1e-7 * wall)
    # a state may become undecidable at the margin, but never flip between solid and broken
    flipped = ((identity.states == "solid") & (moved.states == "broken")) | (
        (identity.states == "broken") & (moved.states == "solid")
    )
    assert not flipped.any(), np.flatnonzero(flipped)
    assert (identity.states == moved.states).mean() > 0.99
    assert kkt_residual(moved, D * scale) < 1e-6
    # Q = 1/2 d^-3 sum (t - d delta)^2 scales as s^2 / s^3
    assert moved.energy == pytest.approx(identity.energy / scale, rel=1e-6)

"""Fixtures that return whole scenes, and an independent KKT check from the result's arrays.

Conventions (docs/model.md): ``t_e = (u_j - u_i) . q_e``, ``Q = 1/2 d^-3 sum_e (t_e - d delta_e)^2``,
reaction ``mu = d^-3 lambda``; at each interior vertex
``sum_{e at i} (d^-3 (t_e - d delta_e) - mu_e) dt_e/du_i = 0``.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Optional, Sequence

import matplotlib
import numpy as np
import pytest

import granet

matplotlib.use("Agg")

Motion = Callable[[Sequence[float]], Sequence[float]]


def direction(degrees: float) -> list[float]:
    a = math.radians(degrees)
    return [math.cos(a), math.sin(a)]


def hex_ring_particles() -> list[list[float]]:
    """Disk 0 at the origin, disks 1..6 at unit distance at 0, 60, ..., 300 degrees."""
    return [[0.0, 0.0, 0.5]] + [[*direction(60.0 * k), 0.5] for k in range(6)]


def hex_ring_edges() -> list[list[int]]:
    """Six spokes, then the ring; canonical order puts the spokes (0, k) first."""
    return [[0, k] for k in range(1, 7)] + [[1, 2], [2, 3], [3, 4], [4, 5], [5, 6], [1, 6]]


def triangle_particles() -> list[list[float]]:
    """Disk 0 at the origin inside disks 1, 2, 3 at 90, 210, 330 degrees, unit distance."""
    return [[0.0, 0.0, 0.5]] + [[*direction(a), 0.5] for a in (90.0, 210.0, 330.0)]


TRIANGLE_EDGES = [[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]]


def one_group_each(
    particles: Sequence[Sequence[float]], ids: Sequence[int], motion: Motion
) -> list[dict[str, Any]]:
    """One group per listed particle, translated by ``motion(x_i)``: any boundary field."""
    return [
        {"name": f"p{i}", "particles": [i], "translate": list(motion(particles[i][:2]))}
        for i in ids
    ]


# The tolerance of the Rust hand-solvable tests.
TIGHT = {"tolerance": 1e-10}


def hex_ring_scene(d: float, delta: Any, motion: Motion, **options: Any) -> granet.Scene:
    options.setdefault("solve", TIGHT)
    p = hex_ring_particles()
    groups = one_group_each(p, range(1, 7), motion)
    return granet.Scene.from_arrays(p, groups, d=d, delta=delta, edges=hex_ring_edges(), **options)


def triangle_scene(d: float, delta: Any, motion: Motion, **options: Any) -> granet.Scene:
    options.setdefault("solve", TIGHT)
    p = triangle_particles()
    groups = one_group_each(p, range(1, 4), motion)
    return granet.Scene.from_arrays(p, groups, d=d, delta=delta, edges=TRIANGLE_EDGES, **options)


def radial(eps: float) -> Motion:
    return lambda x: [eps * x[0], eps * x[1]]


@pytest.fixture
def default_result() -> granet.Result:
    return granet.Scene.default().solve()


@pytest.fixture
def infeasible_scene() -> granet.Scene:
    """Disk 0 between a left and a right wall that move towards each other by 0.1 each."""
    particles = [[0, 0, 0.5], [-1, 0, 0.5], [1, 0, 0.5], [0, 1, 0.5], [0, -1, 0.5]]
    groups = [
        {"name": "left", "particles": [1], "translate": [0.1, 0.0]},
        {"name": "right", "particles": [2], "translate": [-0.1, 0.0]},
        {"name": "top", "particles": [3]},
        {"name": "bottom", "particles": [4]},
    ]
    return granet.Scene.from_arrays(
        particles, groups, edges=[[0, 1], [0, 2], [0, 3], [0, 4]], d=1.0, delta=0.75
    )


def kkt_residual(result: granet.Result, d: float, prestress: bool = True) -> float:
    """The largest relative stationarity residual over interior vertices, recomputed in numpy
    from the result's arrays (independent of the Rust KKT report)."""
    assert result.elongation is not None and result.reaction is not None
    x, edges = result.centres, result.edges
    q = x[edges[:, 1]] - x[edges[:, 0]]
    q /= np.linalg.norm(q, axis=1)[:, None]
    target = d * result.delta if prestress else np.zeros(len(edges))
    spring = (result.elongation - target) / d**3
    g = spring - result.reaction
    force = np.zeros_like(x)
    size = np.zeros(len(x))
    # dt_e/du_i = -q_e at the first end, +q_e at the second
    np.add.at(force, edges[:, 0], -g[:, None] * q)
    np.add.at(force, edges[:, 1], g[:, None] * q)
    scale = np.abs(spring) + np.abs(result.reaction)
    np.add.at(size, edges[:, 0], scale)
    np.add.at(size, edges[:, 1], scale)
    interior = result.group_of < 0
    if not interior.any():
        return 0.0
    tiny = np.finfo(float).tiny
    rel = np.linalg.norm(force[interior], axis=1) / np.maximum(size[interior], tiny)
    return float(rel.max())


def theorem_violations(result: granet.Result, counting: Optional[str] = None) -> list[int]:
    """Interior ids without two solid, non-collinear contacts (``counting`` = also "undecided")."""
    assert result.states is not None
    x, edges = result.centres, result.edges
    q = x[edges[:, 1]] - x[edges[:, 0]]
    q /= np.linalg.norm(q, axis=1)[:, None]
    active = result.states == "solid"
    if counting is not None:
        active |= result.states == counting
    out = []
    for i in np.flatnonzero(result.group_of < 0):
        mine = active & ((edges[:, 0] == i) | (edges[:, 1] == i))
        dirs = q[mine]
        cross = np.abs(np.outer(dirs[:, 0], dirs[:, 1]) - np.outer(dirs[:, 1], dirs[:, 0]))
        if not (cross > 1e-12).any():
            out.append(int(i))
    return out

"""A property test to copy: every jittered shear box solves to a KKT point.

    pip install granet hypothesis pytest
    pytest examples/python_property_test.py        # or: python examples/python_property_test.py

granet.strategies draws valid scenes with feasible wall motions; the test checks what must hold
for every one of them, recomputing the stationarity condition from the result's numpy arrays:
``sum_{e at i} (d^-3 (t_e - d delta_e) - mu_e) dt_e/du_i = 0`` at every interior disk i.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings

import granet
from granet.strategies import hex_scenes


def stationarity(result: granet.Result, d: float) -> float:
    """The largest relative force imbalance over the interior disks."""
    x, edges = result.centres, result.edges
    q = x[edges[:, 1]] - x[edges[:, 0]]
    q /= np.linalg.norm(q, axis=1)[:, None]
    spring = (result.elongation - d * result.delta) / d**3
    g = spring - result.reaction
    force = np.zeros_like(x)
    size = np.zeros(len(x))
    np.add.at(force, edges[:, 0], -g[:, None] * q)
    np.add.at(force, edges[:, 1], g[:, None] * q)
    np.add.at(size, edges[:, 0], np.abs(spring) + result.reaction)
    np.add.at(size, edges[:, 1], np.abs(spring) + result.reaction)
    interior = result.group_of < 0
    return float((np.linalg.norm(force[interior], axis=1) / size[interior]).max())


@settings(max_examples=20, deadline=None)
@given(hex_scenes(max_side=8))
def test_every_shear_box_solves_to_a_kkt_point(scene: granet.Scene) -> None:
    result = scene.solve()
    assert result.status == "optimal", result.message
    assert max(result.kkt.primal, result.kkt.dual, result.kkt.complementarity) < 1e-6
    assert stationarity(result, scene.to_dict()["model"]["d"]) < 1e-5
    assert (result.reaction >= 0).all()
    # solid contacts keep their length, broken ones open
    assert (np.abs(result.elongation[result.solid]) < 1e-6 * result.radii.mean()).all()
    assert (result.elongation[result.states == "broken"] > 0).all()


if __name__ == "__main__":
    test_every_shear_box_solves_to_a_kkt_point()
    print("ok")

"""Hypothesis property tests over granet.strategies' scenes."""

from __future__ import annotations

import numpy as np
from conftest import kkt_residual, theorem_violations
from hypothesis import HealthCheck, given, settings

import granet
from granet.strategies import hex_scenes, prestress, wall_motions


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(hex_scenes(max_side=7))
def test_solves_are_optimal_and_satisfy_kkt(scene: granet.Scene) -> None:
    result = scene.solve()
    assert result.status == "optimal", result.message
    assert max(result.kkt.primal, result.kkt.dual, result.kkt.complementarity) < 1e-6
    d = scene.to_dict()["model"]["d"]
    assert kkt_residual(result, d) < 1e-5
    scale = float(np.abs(result.displacements).max()) or 1.0
    assert (result.elongation >= -1e-6 * scale).all()
    assert (result.reaction >= 0).all()
    # the reported theorem verdict agrees with the states
    assert result.theorem is not None
    assert list(result.theorem.violations) == theorem_violations(result, counting="undecided")
    assert len(result.states) == len(result.edges) == len(result.margin)


@settings(max_examples=50, deadline=None)
@given(wall_motions(), prestress())
def test_strategies_stay_in_bounds(motion: tuple[float, float], pre: tuple[float, object]) -> None:
    shear, lift = motion
    assert 0 < lift <= 0.05 and abs(shear) <= lift
    d, delta = pre
    assert 1e2 <= d <= 1e8
    if isinstance(delta, dict):
        lo, hi = delta["uniform"]
        assert 0.5 <= lo <= hi <= 1.0
    else:
        assert 0.5 <= delta <= 1.0

"""granet.plot_path draws the curves of an updated load path: the panels' data are the path's
arrays, the axes are labelled, and a result without a path says how to compute one;
granet.plot_steps draws the network at the steps kept by ``[outputs] path_frames``."""

from __future__ import annotations

import sys

import matplotlib.pyplot as plt
import numpy as np
import pytest

import granet


@pytest.fixture(scope="module")
def walked() -> granet.Result:
    return granet.Scene.hex(6, 6, jitter=0.0, shear=0.02, lift=0.03, rule="touching",
                            touch_tolerance=0.1, d=0.01,
                            effects={"geometry": "updated", "steps": 4}).solve()


def test_stress_and_dilatancy_are_the_path(walked: granet.Result) -> None:
    path = walked.path
    stress, dilatancy = granet.plot_path(walked)
    lines = {line.get_label(): line for line in stress.get_lines()}
    assert [k for k in lines if not k.startswith("_")] == ["sxx", "syy", "sxy"]
    np.testing.assert_array_equal(lines["sxx"].get_xdata(), path["fraction"])
    np.testing.assert_array_equal(lines["sxx"].get_ydata(), path["stress"][:, 0, 0])
    np.testing.assert_array_equal(lines["syy"].get_ydata(), path["stress"][:, 1, 1])
    np.testing.assert_array_equal(lines["sxy"].get_ydata(), path["stress"][:, 0, 1])
    (curve,) = [line for line in dilatancy.get_lines() if line.get_label() == "A / A0 - 1"]
    reference = sys.modules["granet.plot"]._hull_area(walked.centres)
    np.testing.assert_allclose(curve.get_ydata(),
                               np.concatenate([[0.0], path["area"] / reference - 1.0]))
    np.testing.assert_array_equal(curve.get_xdata(), np.concatenate([[0.0], path["fraction"]]))
    # The first step's area, before any wall motion reached it, is close to the reference's.
    assert abs(path["area"][0] / reference - 1.0) < 0.05
    for panel in (stress, dilatancy):
        assert panel.get_xlabel() == "fraction of the wall motion"
        assert panel.get_ylabel() and panel.get_legend() is not None
    plt.close("all")


def test_wall_force_against_strain(walked: granet.Result) -> None:
    fig, pair = plt.subplots(1, 2)
    stress, dilatancy = granet.plot_path(walked, pair, wall="top", strain=0.02)
    assert stress is pair[0] and dilatancy is pair[1]
    fx, fy = stress.get_lines()[:2]
    np.testing.assert_array_equal(fx.get_ydata(), walked.path["wall_forces"]["top"][:, 0])
    np.testing.assert_array_equal(fy.get_ydata(), walked.path["wall_forces"]["top"][:, 1])
    np.testing.assert_allclose(fx.get_xdata(), 0.02 * walked.path["fraction"])
    assert stress.get_xlabel() == "strain" and "top" in stress.get_ylabel()
    plt.close(fig)


def test_bad_requests(walked: granet.Result) -> None:
    with pytest.raises(ValueError, match="wall: 'roof'"):
        granet.plot_path(walked, wall="roof")
    fig, ax = plt.subplots()
    with pytest.raises(ValueError, match="ax: 1 axes"):
        granet.plot_path(walked, [ax])
    plt.close(fig)
    with pytest.raises(granet.NotComputedError, match="geometry = \"updated\""):
        granet.plot_path(granet.Scene.hex(4, 4, lift=0.01).solve())


@pytest.fixture(scope="module")
def framed() -> granet.Result:
    return granet.Scene.hex(6, 6, jitter=0.0, shear=0.02, lift=0.03, rule="touching",
                            touch_tolerance=0.1, d=0.01,
                            effects={"geometry": "updated", "steps": 4},
                            outputs={"path_frames": [2, 4]}).solve()


def test_the_kept_steps_are_drawn_at_their_positions(framed: granet.Result) -> None:
    frames = framed._core.path_frames()
    assert [f["step"] for f in frames] == [2, 4]
    last = frames[-1]
    np.testing.assert_allclose(last["centres"], framed.centres + framed.displacements,
                               atol=1e-10)
    assert list(last["states"]) == list(framed.states)
    panels = granet.plot_steps(framed)
    assert [ax.get_title() for ax in panels] == ["step 2 (fraction 0.5)", "step 4 (fraction 1)"]
    for ax, frame in zip(panels, frames):
        solid = np.asarray(frame["states"]) == "solid"
        drawn = [c for c in ax.collections
                 if hasattr(c, "get_segments") and len(c.get_segments()) == int(solid.sum())]
        assert drawn, "no line collection with one segment per solid contact"
        expected = frame["centres"][frame["edges"][solid]]
        np.testing.assert_allclose(np.asarray(drawn[0].get_segments()), expected)
    (one,) = granet.plot_steps(framed, steps=[4])
    assert one.get_title() == "step 4 (fraction 1)"
    plt.close("all")


def test_steps_not_kept_are_clear_errors(framed: granet.Result, walked: granet.Result) -> None:
    with pytest.raises(ValueError, match=r"steps: \[3\] not kept"):
        granet.plot_steps(framed, steps=[3])
    with pytest.raises(granet.NotComputedError, match="path_frames"):
        granet.plot_steps(walked)
    with pytest.raises(ValueError, match="outputs.path_frames"):
        granet.Scene.hex(4, 4, lift=0.01, effects={"geometry": "updated", "steps": 2},
                         outputs={"path_frames": [3]}).solve()

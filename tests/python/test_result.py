"""The Result's numpy arrays agree with the result JSON, and the rest of its surface."""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import kkt_residual, theorem_violations

import granet


def test_arrays_match_the_result_json(default_result: granet.Result) -> None:
    r = default_result
    report = json.loads(r.to_json())
    n, e = report["particles"], report["edges"]
    assert r.displacements.shape == (n, 2) and r.displacements.dtype == np.float64
    assert r.edges.shape == (e, 2) and r.edges.dtype == np.int64
    for name in ("elongation", "reaction", "margin", "tangential", "delta"):
        assert getattr(r, name).shape == (e,)
    assert r.solid.dtype == np.bool_ and r.solid.shape == (e,)
    assert r.states.shape == (e,)
    contacts = report["contacts"]
    np.testing.assert_array_equal(r.edges, [[c["i"], c["j"]] for c in contacts])
    np.testing.assert_array_equal(r.elongation, [c["elongation"] for c in contacts])
    np.testing.assert_array_equal(r.reaction, [c["reaction"] for c in contacts])
    np.testing.assert_array_equal(r.states, [c["state"] for c in contacts])
    np.testing.assert_array_equal(r.displacements, report["displacements"])
    assert r.energy == report["energy"]
    theorem = report["theorem"]
    assert r.theorem is not None and r.theorem.holds is theorem["holds"]
    assert list(r.theorem.violations) == theorem["violations"]
    assert list(r.theorem.undecided) == theorem["undecided"]
    assert r.theorem.collinearity_tolerance == theorem["collinearity_tolerance"]
    assert [(s.name, s.seconds) for s in r.stages] == [
        (s["name"], s["seconds"]) for s in report["stages"]
    ]
    assert r.counts is not None and dataclasses.asdict(r.counts) == report["states"]
    assert r.interior == report["interior"] == int((r.group_of < 0).sum())
    assert r.solver.kkt is r.kkt
    assert dataclasses.asdict(r.kkt) == report["solver"]["kkt"]


def test_canonical_edge_order(default_result: granet.Result) -> None:
    edges = default_result.edges
    assert (edges[:, 0] < edges[:, 1]).all()
    keys = edges[:, 0] * len(default_result.radii) + edges[:, 1]
    assert (np.diff(keys) > 0).all()


def test_arrays_are_read_only(default_result: granet.Result) -> None:
    with pytest.raises(ValueError):
        default_result.displacements[0, 0] = 1.0
    assert default_result.displacements is default_result.displacements


def test_boundary_displacements_are_prescribed(default_result: granet.Result) -> None:
    u, groups = default_result.displacements, default_result.group_of
    np.testing.assert_array_equal(u[groups == 0], 0.0)
    np.testing.assert_allclose(u[groups == 1], [[0.05, 0.05]] * int((groups == 1).sum()))
    np.testing.assert_allclose(u[groups >= 2], 0.025)


def test_kkt_and_theorem_from_the_arrays(default_result: granet.Result) -> None:
    r = default_result
    assert kkt_residual(r, 1e4) < 1e-6
    assert (r.reaction >= 0).all()
    assert (r.elongation[r.solid] <= 1e-6).all()
    # the theorem's verdict agrees with the states: violations even counting undecided ones
    assert r.theorem is not None
    assert list(r.theorem.violations) == theorem_violations(r, counting="undecided")
    certain = set(theorem_violations(r)) - set(r.theorem.violations)
    assert certain == set(r.theorem.undecided)


def test_order_parameter(default_result: granet.Result) -> None:
    r = default_result
    rho = r.order_parameter(1)
    assert rho.shape == (256,) and rho.dtype == np.float64
    report = json.loads(r.to_json())["order_parameter"]["1"]
    np.testing.assert_array_equal(rho, [np.nan if v is None else v for v in report])
    # k = 0: a ball of one vertex holds no edge
    assert np.isnan(r.order_parameter(0)).all()
    # k large: the whole graph, solid edges over all edges
    # Contacts within one wall group are outside the order parameter.
    np.testing.assert_allclose(r.order_parameter(1000), r.solid[r.states != "in_group"].mean())


def test_to_networkx(default_result: granet.Result) -> None:
    g = default_result.to_networkx()
    assert g.number_of_nodes() == 256
    assert g.number_of_edges() == len(default_result.edges)
    i, j = default_result.edges[0]
    assert g.edges[i, j]["state"] == default_result.states[0]
    assert g.edges[i, j]["reaction"] == default_result.reaction[0]
    assert g.nodes[0]["group"] == "bottom"
    assert g.nodes[int(np.flatnonzero(default_result.group_of < 0)[0])]["group"] is None


def test_summary_is_the_command_lines(default_result: granet.Result) -> None:
    text = default_result.summary()
    assert "status     optimal" in text and "theorem" in text


def test_repr() -> None:
    assert repr(granet.Scene.default()) == (
        "Scene(name='shear-box', particles=256 (hex 16 x 16), groups=['bottom', 'top', 'left', "
        "'right'], rule='delaunay', d=10000.0)"
    )
    scene = granet.Scene.from_arrays(
        [[0, 0, 0.5], [1, 0, 0.5], [0.5, 0.9, 0.5]], [{"particles": [0, 1]}], d=10,
        edges=[[0, 1], [0, 2], [1, 2]],
    )
    assert repr(scene) == "Scene(particles=3, groups=['groups[0]'], rule='explicit', d=10.0)"
    assert repr(granet.Scene.hex(3, 3).solve()).startswith("Result(status='optimal'")


def test_outputs_hypotheses_come_with_the_result() -> None:
    r = granet.Scene.hex(5, 5, jitter=0.05, lift=0.01, outputs={"hypotheses": True}).solve()
    assert r.hypotheses is not None and "a1_feasible" in r.hypotheses
    assert r.hypotheses.no_new_contacts is not None
    assert "checks" in [s.name for s in r.stages]


def test_check_returns_the_hypotheses() -> None:
    report = granet.Scene.hex(5, 5, jitter=0.05, lift=0.01).check()
    assert report.a1_feasible.holds is True
    assert report["a1_feasible"] is report.a1_feasible
    for entry in report.values():
        assert isinstance(entry, granet.Hypothesis) and isinstance(entry.detail, str)


def test_solve_tolerance_overrides_the_scene() -> None:
    r = granet.Scene.hex(5, 5, lift=0.01).solve(tolerance=1e-4)
    assert r.solver.tolerance == 1e-4


def test_solve_releases_the_gil() -> None:
    scene = granet.Scene.hex(60, 60, jitter=0.05, shear=0.05, lift=0.05)
    window: dict[str, float] = {}

    def work() -> None:
        window["start"] = time.perf_counter()
        scene.solve()
        window["end"] = time.perf_counter()

    ticks = []
    worker = threading.Thread(target=work)
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
    worker.join()
    start, end = window["start"], window["end"]
    assert end - start > 0.05, "the solve is too fast to tell"
    # With the GIL held for the solve, this thread could not tick inside the window (beyond the
    # interpreter's 5 ms switch interval at its ends).
    inside = [t for t in ticks if start + 0.02 < t < end - 0.02]
    assert len(inside) > 100


def test_warnings_name_the_edge_the_feasibility_tolerance_accepted() -> None:
    """The hex ring of the Rust stability suite with wall disk 2 moved so that ring edge (1, 2)
    shortens by 1e-15 of the wall-motion scale: accepted as unchanged, and the result says so
    (the same warning as the result JSON); without the shortening there is no warning."""
    particles = [[0.0, 0.0, 0.5]] + [
        [float(np.cos(np.pi * k / 3)), float(np.sin(np.pi * k / 3)), 0.5] for k in range(6)
    ]
    edges = [[0, k] for k in range(1, 7)] + [[1, 2], [2, 3], [3, 4], [4, 5], [5, 6], [1, 6]]
    q = np.subtract(particles[2][:2], particles[1][:2])
    q /= np.hypot(*q)

    def ring(shortening: float) -> granet.Scene:
        g2 = (q[1] - shortening * q[0], -q[0] - shortening * q[1])
        groups = [
            {"name": f"b{k}", "particles": [k], "translate": g2 if k == 2 else (0.0, 0.0)}
            for k in range(1, 7)
        ]
        return granet.Scene.from_arrays(
            particles, groups, d=1.0, delta=0.75, rule="explicit", edges=edges
        )

    shortened = ring(1e-15).solve()
    assert shortened.status == "optimal"
    assert len(shortened.warnings) == 1, shortened.warnings
    assert "(1, 2)" in shortened.warnings[0]
    assert shortened.warnings == json.loads(shortened.to_json())["warnings"]
    assert ring(0.0).solve().warnings == []


@pytest.mark.parametrize("route", ["python", "npz"])
def test_the_exported_problem_is_the_one_granet_solves(route: str, tmp_path: Path) -> None:
    """The QP of ``Scene.problem()`` (and of ``granet export``'s archive, read back by
    ``granet.load_problem``) solved by clarabel from Python (where installed) gives
    granet's certified elongations to clarabel's tolerance; without clarabel, granet's own answer
    satisfies the exported problem's KKT conditions."""
    scipy = pytest.importorskip("scipy")
    scene = granet.Scene.hex(8, 8, jitter=0.05, lift=0.02)
    p = scene.problem()
    if route == "npz":
        path = tmp_path / "scene.toml"
        scene.write(path)
        out = tmp_path / "problem.npz"
        done = subprocess.run([sys.executable, "-m", "granet", "export", str(path), "--out",
                               str(out)], capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        exported = granet.load_problem(out)
        assert (exported.R != p.R).nnz == 0 and exported.R.shape == p.R.shape
        for key in ("a", "delta", "edges", "interior"):
            assert np.array_equal(getattr(exported, key), getattr(p, key)), key
        assert (exported.kappa, exported.length_scale, exported.d) == (p.kappa, p.length_scale, p.d)
        p = exported
    result = scene.solve()
    assert result.solver.certificate.verified
    m, n2 = p.R.shape
    assert m == len(p.a) == len(p.delta) == len(p.edges) and n2 == 2 * len(p.interior)
    # granet's displacements of the interior particles, in the problem's units.
    z = (result.displacements[p.interior] / p.length_scale).reshape(-1)
    theta = p.R @ z + p.a
    assert theta.min() >= -1e-9
    try:
        import clarabel
    except ImportError:
        return
    # The lifted form: variables (z, theta), theta - R z = a, theta >= 0.
    sparse = scipy.sparse
    P = sparse.block_diag([sparse.csc_matrix((n2, n2)), p.kappa * sparse.eye(m)]).tocsc()
    q = np.concatenate([np.zeros(n2), -p.delta])
    A = sparse.vstack(
        [
            sparse.hstack([-p.R, sparse.eye(m)]),
            sparse.hstack([sparse.csc_matrix((m, n2)), -sparse.eye(m)]),
        ]
    ).tocsc()
    b = np.concatenate([p.a, np.zeros(m)])
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = 1e-10
    cones = [clarabel.ZeroConeT(m), clarabel.NonnegativeConeT(m)]
    solution = clarabel.DefaultSolver(P, q, A, b, cones, settings).solve()
    assert str(solution.status) == "Solved"
    theirs = np.asarray(solution.x)[n2:]
    assert np.abs(theirs - theta).max() <= 1e-6


def test_an_uncertified_answer_warns_and_says_why() -> None:
    """A scene no projection certifies: the solve returns the interior point's answer, warns
    with ``UncertifiedWarning``, and the certificate says why and by how much it missed."""
    path = os.path.join(os.path.dirname(__file__), "data", "uncertified.toml")
    scene = granet.Scene.from_file(path)
    with pytest.warns(granet.UncertifiedWarning, match="not certified"):
        result = scene.solve()
    certificate = result.solver.certificate
    assert result.status == "optimal" and not certificate.verified
    assert certificate.reason is granet.Reason.TOLERANCE_NOT_REACHED
    assert certificate.epsilon > certificate.tolerance
    assert any("not certified" in w for w in result.warnings)

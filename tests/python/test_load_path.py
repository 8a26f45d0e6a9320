"""The load path with the geometry updated (``[effects] geometry = "updated"``): its arrays and
table, and an independent route: each step's exact non-linear problem solved by scipy's SLSQP,
whose answer granet's must approach as the increment shrinks."""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import pytest

import granet

optimize = pytest.importorskip("scipy.optimize")

SHEAR, LIFT, D = 0.02, 0.03, 0.01


def path_scene(steps: int) -> granet.Scene:
    """A 6 x 6 hex box of touching disks (36 disks, 16 interior) sheared with lift; the touching
    rule's reach of a tenth of the contact distance keeps every contact in the graph."""
    return granet.Scene.hex(6, 6, jitter=0.0, shear=SHEAR, lift=LIFT, rule="touching",
                            touch_tolerance=0.1, d=D,
                            effects={"geometry": "updated", "steps": steps})


def slsqp_path(result: granet.Result, scene: granet.Scene, steps: int) -> tuple[Any, Any]:
    """The walls moved in `steps` increments, each step's interior found by SLSQP with the
    exact energy ``1/2 d^-3 sum (|x_j - x_i| - l_e - d delta_e)^2`` and the exact constraint
    ``|x_j - x_i| >= l_e`` (``l_e`` the reference distance, the sum of radii), from the previous
    step's positions. Returns the final centres and exact elongations."""
    x0 = np.array(result.centres, dtype=float)
    edges, delta = np.array(result.edges), np.array(result.delta)
    group_of = np.array(result.group_of)
    groups = json.loads(scene.to_json())["groups"]
    interior = np.flatnonzero(group_of < 0)
    column = -np.ones(len(x0), dtype=int)
    column[interior] = np.arange(len(interior))
    rest = np.linalg.norm(x0[edges[:, 1]] - x0[edges[:, 0]], axis=1)
    rows = [e for e, (i, j) in enumerate(edges) if column[i] >= 0 or column[j] >= 0]
    s = max(np.hypot(*g.get("translate", [0.0, 0.0])) for g in groups)
    x = x0.copy()
    for k in range(1, steps + 1):
        for g, spec in enumerate(groups):
            x[group_of == g] = x0[group_of == g] + k / steps * np.array(spec.get("translate", [0.0, 0.0]))

        def moved(v: Any) -> Any:
            y = x.copy()
            y[interior] += s * v.reshape(-1, 2)
            branch = y[edges[:, 1]] - y[edges[:, 0]]
            return y, branch, np.linalg.norm(branch, axis=1)

        def jacobian(branch: Any, length: Any) -> Any:
            jac = np.zeros((len(edges), 2 * len(interior)))
            q = branch / length[:, None]
            for e, (i, j) in enumerate(edges):
                if column[j] >= 0:
                    jac[e, 2 * column[j]:2 * column[j] + 2] += s * q[e]
                if column[i] >= 0:
                    jac[e, 2 * column[i]:2 * column[i] + 2] -= s * q[e]
            return jac

        def energy(v: Any) -> Any:
            _, branch, length = moved(v)
            residual = length - rest - D * delta
            return 0.5 * residual @ residual / s**2, jacobian(branch, length).T @ residual / s**2

        constraint = {
            "type": "ineq",
            "fun": lambda v: (moved(v)[2] - rest)[rows] / s,
            "jac": lambda v: jacobian(*moved(v)[1:])[rows] / s,
        }
        out = optimize.minimize(energy, np.zeros(2 * len(interior)), jac=True,
                                constraints=[constraint], method="SLSQP",
                                options={"ftol": 1e-12, "maxiter": 1000})
        # 8: the line search cannot improve further, at the optimum to its tolerance
        assert out.success or out.status == 8, out.message
        x = moved(out.x)[0]
    elongation = np.linalg.norm(x[edges[:, 1]] - x[edges[:, 0]], axis=1) - rest
    return x, elongation


def test_granet_approaches_the_exact_non_linear_path_at_the_increments_order() -> None:
    scale = np.hypot(SHEAR, LIFT)
    errors = []
    for steps in (2, 4, 8):
        scene = path_scene(steps)
        result = scene.solve()
        path = result.path
        assert path["certified"].all()
        assert path["made"].sum() == 0 and path["lost"].sum() == 0
        final = np.asarray(result.centres) + np.asarray(result.displacements)
        exact, elongation = slsqp_path(result, scene, steps)
        error = float(np.abs(final - exact).max())
        errors.append(error)
        # positions within a hundredth of the increment
        assert error <= 0.01 * scale / steps, (steps, error)
        # the same contacts solid: closed to a millionth of the wall motion in the exact route
        states = np.asarray(result.states)
        constrained = states != "in_group"
        exact_solid = elongation <= 1e-6 * scale
        assert ((states == "solid") == exact_solid)[constrained].all(), steps
    # halving the increment at least nearly halves the difference
    assert errors[1] < 0.6 * errors[0] and errors[2] < 0.6 * errors[1], errors


def test_the_path_arrays_and_table() -> None:
    result = path_scene(3).solve()
    path = result.path
    assert path["step"].tolist() == [1, 2, 3]
    assert path["stress"].shape == (3, 2, 2)
    assert sorted(path["wall_forces"]) == ["bottom", "left", "right", "top"]
    total = sum(path["wall_forces"].values())
    size = max(np.abs(f).max() for f in path["wall_forces"].values())
    assert np.abs(total).max() <= 1e-8 * size
    assert (path["max_overlap"] <= 1e-10).all()
    assert path["solid"][-1] == result.counts.solid
    pd = pytest.importorskip("pandas")
    table = result.to_pandas("path")
    assert isinstance(table, pd.DataFrame) and len(table) == 3
    assert {"sxx", "sxy", "syy", "fx_top", "fy_top", "bands", "largest_band"} <= set(table.columns)
    np.testing.assert_array_equal(table.energy.to_numpy(), path["energy"])


def test_a_fixed_geometry_has_no_path() -> None:
    result = granet.Scene.hex(6, 6, shear=0.01, lift=0.02).solve()
    with pytest.raises(granet.NotComputedError, match="geometry"):
        result.path


def test_bad_load_path_keys_raise_value_errors_naming_them() -> None:
    with pytest.raises(ValueError, match="effects.new_contact_prestress"):
        granet.Scene.hex(4, 4, lift=0.01, effects={"geometry": "updated",
                                                    "new_contact_prestress": 3.0}).solve()
    with pytest.raises(ValueError, match="geometry"):
        granet.Scene.hex(4, 4, lift=0.01, effects={"geometry": "sideways"}).solve()
    with pytest.raises(ValueError, match="effects.steps"):
        granet.Scene.hex(4, 4, lift=0.01, effects={"geometry": "updated", "steps": 0}).solve()


def test_each_step_says_which_geometric_hypotheses_fail_and_whether_it_percolates() -> None:
    scene = granet.Scene.hex(6, 6, lift=0.02, effects={"geometry": "updated", "steps": 3},
                             outputs={"hypotheses": True, "percolates": ["bottom", "top"]})
    result = scene.solve()
    path = result.path
    geometric = {"triangulation", "delaunay", "a3_gaps", "generic_prestress"}
    assert len(path["failed_hypotheses"]) == 3
    assert all(f is not None and set(f) <= geometric for f in path["failed_hypotheses"])
    assert not np.isnan(path["percolates"]).any()
    assert bool(path["percolates"][-1]) == result.rigid_clusters.percolates.holds
    table = result.to_pandas("path")
    assert table.percolates.tolist() == [bool(v) for v in path["percolates"]]
    plain = granet.Scene.hex(6, 6, lift=0.02, effects={"geometry": "updated", "steps": 2}).solve()
    assert plain.path["failed_hypotheses"] == [None, None]
    assert np.isnan(plain.path["percolates"]).all()


def test_each_exported_step_holds_its_problem_and_granet_s_certified_answer(tmp_path: Any) -> None:
    """``granet export --steps`` writes one archive a step; each reads back with
    ``granet.load_problem``, and the answer beside it satisfies that step's KKT conditions
    recomputed from the arrays: shut rows at zero, open rows positive, multipliers only on
    shut rows, stationarity to rounding."""
    import subprocess
    import sys

    steps = 3
    path = tmp_path / "path.toml"
    path_scene(steps).write(path)
    out = tmp_path / "steps"
    done = subprocess.run([sys.executable, "-m", "granet", "export", str(path), "--steps",
                           "--out", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    archives = sorted(out.glob("step*.npz"))
    assert [a.name for a in archives] == [f"step{k:03d}.npz" for k in range(1, steps + 1)]
    for archive in archives:
        p = granet.load_problem(archive)
        with np.load(archive) as f:
            z, lam, solid = f["z"], f["lambda"], f["solid"]
        assert set(np.unique(solid)) <= {0, 1}, "every step certified"
        theta = p.R @ z + p.a
        shut = solid == 1
        scale = max(1.0, np.abs(theta).max())
        assert np.abs(theta[shut]).max() <= 1e-9 * scale
        assert theta[~shut].min() > 0 and lam.min() >= 0 and not lam[~shut].any()
        stationarity = p.R.T @ (p.kappa * theta - p.delta - lam)
        assert np.abs(stationarity).max() <= 1e-9 * max(1.0, np.abs(lam).max())
    done = subprocess.run([sys.executable, "-m", "granet", "export", "--steps", "--out",
                           str(tmp_path / "none")], capture_output=True, text=True)
    assert done.returncode == 2 and "effects.geometry" in done.stderr

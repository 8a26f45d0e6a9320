"""The result as pandas tables (``Result.to_pandas``), scenes from DataFrames and any array_like
(``Scene.from_arrays``), and the notebook views: reprs, ``_repr_html_``, the typed records."""

from __future__ import annotations

import importlib.metadata
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import granet

pd = pytest.importorskip("pandas")

RHOMBUS = [[0.0, 0.0, 0.5], [1.0, 0.0, 0.5], [0.5, 0.9, 0.5], [0.5, -0.9, 0.5]]


@pytest.fixture(scope="module")
def clustered() -> granet.Result:
    scene = granet.Scene.hex(7, 6, jitter=0.05, seed=2, shear=0.01, lift=0.02,
                             outputs={"rigid_clusters": True})
    return scene.solve()


def test_the_contacts_table_is_the_result_row_by_row(clustered: granet.Result) -> None:
    r = clustered
    table = r.to_pandas()
    assert len(table) == len(r.edges)
    np.testing.assert_array_equal(table[["i", "j"]].to_numpy(), r.edges)
    assert list(table.state.astype(str)) == list(r.states)
    for column in ("elongation", "reaction", "tangential", "margin", "delta"):
        np.testing.assert_array_equal(table[column].to_numpy(), getattr(r, column))
    motions = [None if m is None else m.value for m in r.motions]
    assert [None if pd.isna(m) else m for m in table.motion] == motions
    cluster = table.cluster.to_numpy(dtype=float, na_value=-1.0).astype(int)
    np.testing.assert_array_equal(cluster, r.rigid_clusters.contact_cluster)
    x, a = r.centres, r.radii
    for row in table.sample(10, random_state=0).itertuples():
        assert row.gap == pytest.approx(np.linalg.norm(x[row.j] - x[row.i]) - a[row.i] - a[row.j])
        for end, k in (("i", row.i), ("j", row.j)):
            g = r.group_of[k]
            assert getattr(row, f"boundary_{end}") == (g >= 0)
            name = getattr(row, f"group_{end}")
            assert (pd.isna(name) and g < 0) or name == r.group_names[g]
    assert int((table.state == "solid").sum()) == r.counts.solid


def test_the_particles_table(clustered: granet.Result) -> None:
    r = clustered
    table = r.to_pandas(kind="particles")
    assert list(table.id) == list(range(len(r.radii)))
    np.testing.assert_array_equal(table[["x", "y"]].to_numpy(), r.centres)
    np.testing.assert_array_equal(table[["ux", "uy"]].to_numpy(), r.displacements)
    np.testing.assert_array_equal(table.radius.to_numpy(), r.radii)
    np.testing.assert_array_equal(table.interior.to_numpy(), r.group_of < 0)
    rc = r.rigid_clusters
    assert set(np.flatnonzero(table.rattler.to_numpy(dtype=bool))) == set(rc.rattlers.tolist())
    for i, clusters in enumerate(rc.particle_clusters):
        value = table.cluster[i]
        assert (pd.isna(value) and not clusters) or value == min(clusters)
        # a particle's cluster holds it
        if clusters:
            assert i in rc.clusters[int(value)].particles
    names = table.group.astype(object).where(table.group.notna(), None)
    assert list(names) == [r.group_names[g] if g >= 0 else None for g in r.group_of]


def test_without_clusters_or_a_solution_the_columns_are_missing(
    infeasible_scene: granet.Scene,
) -> None:
    plain = granet.Scene.hex(5, 5, lift=0.01).solve()
    contacts, particles = plain.to_pandas(), plain.to_pandas("particles")
    assert contacts.cluster.isna().all() and str(contacts.cluster.dtype) == "Int64"
    assert particles.rattler.isna().all() and particles.cluster.isna().all()
    assert contacts.state.notna().all()
    failed = infeasible_scene.solve()
    contacts, particles = failed.to_pandas(), failed.to_pandas("particles")
    assert len(contacts) == 4 and contacts.state.isna().all() and contacts.reaction.isna().all()
    assert contacts.gap.notna().all() and particles.x.notna().all()
    assert particles.ux.isna().all()
    with pytest.raises(ValueError, match="kind = 'edges' is neither"):
        plain.to_pandas("edges")


def test_without_pandas_the_error_says_how_to_install(monkeypatch: pytest.MonkeyPatch) -> None:
    result = granet.Scene.hex(4, 4, lift=0.01).solve()
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match=r"pip install granet\[pandas\]"):
        result.to_pandas()


def test_the_pandas_extra_is_declared() -> None:
    # The installed package's metadata: the tests also run on an installed wheel, without the
    # source tree.
    metadata = importlib.metadata.metadata("granet")
    assert "pandas" in (metadata.get_all("Provides-Extra") or [])
    requires = metadata.get_all("Requires-Dist") or []
    extra = [r for r in requires if r.startswith("pandas") and "extra" in r]
    assert any(r.replace('"', "'").endswith("extra == 'pandas'") for r in extra), requires


# -- scenes from any array_like -------------------------------------------------------------


@pytest.mark.parametrize(
    "convert",
    [
        lambda p: p,
        lambda p: tuple(tuple(row) for row in p),
        lambda p: np.array(p),
        lambda p: np.asfortranarray(p),
        lambda p: pd.DataFrame(p, columns=["x", "y", "radius"]),
        lambda p: pd.DataFrame(p, columns=["x", "y", "radius"]).assign(kind="grain")[
            ["kind", "radius", "y", "x"]
        ],
        lambda p: [np.array(row) for row in p],
    ],
    ids=["list", "tuple", "numpy", "fortran", "dataframe", "dataframe_reordered", "rows"],
)
def test_from_arrays_takes_any_array_like(convert: Any) -> None:
    groups = [{"name": "base", "particles": pd.Series([0, 1])}]
    reference = granet.Scene.from_arrays(RHOMBUS, [{"name": "base", "particles": [0, 1]}])
    assert granet.Scene.from_arrays(convert(RHOMBUS), groups) == reference


def test_from_arrays_takes_edges_as_a_dataframe() -> None:
    edges = [[0, 1], [0, 2], [1, 2], [0, 3], [1, 3]]
    reference = granet.Scene.from_arrays(RHOMBUS, edges=edges)
    frame = pd.DataFrame(edges, columns=["i", "j"])
    assert granet.Scene.from_arrays(RHOMBUS, edges=frame) == reference
    assert granet.Scene.from_arrays(RHOMBUS, edges=np.array(edges, dtype=float)) == reference


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"particles": pd.DataFrame({"x": [0.0], "y": [0.0]})},
         r"particles: a DataFrame needs the columns x, y, radius; it has x, y"),
        ({"particles": [[0, 0, 0.5], [1, 0]]}, r"particles: expected an array_like of shape"),
        ({"particles": [[0, 0, "big"]]}, r"particles: expected an array_like of shape"),
        ({"particles": "0 0 0.5"}, r"particles: .*got a str"),
        ({"particles": {"x": [0]}}, r"particles: .*got a dict"),
        ({"particles": np.zeros((2, 2, 3))}, r"particles: .*got shape \(2, 2, 3\)"),
        ({"edges": [[0, 1, 2]]}, r"edges: expected an array_like of shape \(N, 2\)"),
        ({"edges": [[0, 1.5]]}, r"edges\[0\]: \[0.0, 1.5\] are not particle ids"),
        ({"edges": [[0, 1], [-1, 2]]}, r"edges\[1\]: particle id -1 is negative"),
        ({"edges": pd.DataFrame({"a": [0], "b": [1]})}, r"edges: a DataFrame needs the columns i, j"),
        ({"edges": [[True, False]]}, r"edges: particle ids are integers"),
    ],
)
def test_from_arrays_names_the_bad_argument(kwargs: dict[str, Any], message: str) -> None:
    particles = kwargs.pop("particles", RHOMBUS)
    with pytest.raises(granet.SceneError, match=message):
        granet.Scene.from_arrays(particles, **kwargs)


# -- notebooks ------------------------------------------------------------------------------


def test_reprs_are_short_and_informative(clustered: granet.Result) -> None:
    scene = granet.Scene.hex(7, 6, jitter=0.05, seed=2, shear=0.01, lift=0.02, d=500.0)
    assert repr(scene) == (
        "Scene(particles=42 (hex 7 x 6), groups=['bottom', 'top', 'left', 'right'], "
        "rule='delaunay', d=500.0)"
    )
    text = repr(clustered)
    c, eps = clustered.counts, clustered.solver.certificate.epsilon
    assert text == (
        f"Result(status='optimal', particles=42, interior={clustered.interior}, "
        f"contacts={len(clustered.edges)}, solid={c.solid}, broken={c.broken}, undecided=0, "
        f"in_group={c.in_group}, certificate=verified (epsilon {eps:.1e}))"
    )
    rc = clustered.rigid_clusters
    assert repr(rc) == (
        f"RigidClusters(clusters={len(rc.clusters)}, largest={len(rc.clusters[0].particles)} "
        f"particles, rattlers={len(rc.rattlers)}, floppy_modes={rc.floppy_modes.generic}, "
        "percolates=None)"
    )
    assert repr(rc.clusters[0]).startswith(f"Cluster(particles={len(rc.clusters[0].particles)},")
    big = granet.Scene.hex(40, 40, lift=0.02, outputs={"rigid_clusters": True}).solve()
    assert len(repr(big)) < 200 and len(repr(big.rigid_clusters)) < 200


def test_an_unsolved_result_says_why(infeasible_scene: granet.Scene) -> None:
    result = infeasible_scene.solve()
    assert repr(result).startswith(
        "Result(status='infeasible', particles=5, interior=1, contacts=4, message="
    )
    assert "constraint set is empty" in result._repr_html_()
    assert "<svg" in result._repr_html_()  # the network alone


def test_repr_html_has_the_summary_and_the_picture(clustered: granet.Result) -> None:
    page = clustered._repr_html_()
    c = clustered.counts
    assert f"{c.solid} / {c.broken} / {c.undecided}" in page
    assert "verified" in page and "Theorem 5.1" in page and "rigid clusters" in page
    assert page.count("<svg") == 1 and 'width="100%"' in page
    assert page.count("<circle") >= len(clustered.radii)
    big = granet.Scene.hex(72, 72, lift=0.02).solve()
    assert "<svg" not in big._repr_html_() and "no picture above" in big._repr_html_()


def test_records_that_were_not_computed_say_which_key_to_set() -> None:
    result = granet.Scene.hex(5, 5, lift=0.01, outputs={"theorem": False}).solve()
    with pytest.raises(granet.NotComputedError, match=r"theorem: not computed; set "
                       r"`\[outputs\] theorem = true`"):
        result.theorem
    with pytest.raises(ValueError, match=r"hypotheses: not computed; set `\[outputs\] "
                       r"hypotheses = true`"):
        result.hypotheses
    assert getattr(result, "rigid_clusters", None) is None
    free = granet.Scene.hex(5, 5, lift=0.01, effects={"impenetrability": False}).solve()
    with pytest.raises(granet.NotComputedError, match="only with `\\[effects\\] impenetrability"):
        free.theorem
    assert free.counts.overlap > 0


def test_the_records_type_check_without_optional(tmp_path: Path) -> None:
    pytest.importorskip("mypy")
    script = tmp_path / "uses.py"
    script.write_text(textwrap.dedent("""
        import granet

        result = granet.Scene.default().solve()
        solid: int = result.counts.solid
        holds: bool | None = result.theorem.holds
        largest: int = len(result.rigid_clusters.clusters[0].particles)
        a1: bool | None = result.hypotheses.a1_feasible.holds
        epsilon: float = result.solver.certificate.epsilon
        table = result.to_pandas()
    """))
    done = subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "--no-incremental", "--follow-imports=silent",
         "--ignore-missing-imports", str(script)],
        capture_output=True, text=True,
    )
    assert done.returncode == 0, done.stdout + done.stderr

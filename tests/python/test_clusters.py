"""Rigid clusters from Python: the numpy view of ``result.rigid_clusters``, the networkx
attributes, and PyRigi's rigid components of the same graph as an independent route."""

from __future__ import annotations

import numpy as np
import pytest

import granet


def solved(nx: int, ny: int, seed: int, **outputs: object) -> granet.Result:
    scene = granet.Scene.hex(nx, ny, jitter=0.05, seed=seed, shear=0.02, lift=0.03,
                             outputs={"rigid_clusters": True, **outputs})
    return scene.solve()


def test_clusters_partition_the_solid_contacts() -> None:
    result = solved(10, 10, 3)
    rc = result.rigid_clusters
    assert rc is not None
    assert result.solver.certificate.verified
    cluster = rc.contact_cluster
    assert cluster.shape == result.solid.shape
    assert np.array_equal(cluster >= 0, result.solid), "no rattler here: every solid contact"
    for k, c in enumerate(rc.clusters):
        members = set(c.particles.tolist())
        held = np.flatnonzero(cluster == k)
        assert len(held) == c.contacts
        assert all(int(i) in members and int(j) in members for i, j in result.edges[held])
        for p in members:
            assert k in rc.particle_clusters[p]
    assert [len(c.particles) for c in rc.clusters] == sorted(
        (len(c.particles) for c in rc.clusters), reverse=True)
    with pytest.raises(ValueError):
        cluster[0] = 5  # read-only, like every array of a result


def test_networkx_carries_the_clusters() -> None:
    pytest.importorskip("networkx")
    result = solved(6, 6, 1)
    rc = result.rigid_clusters
    assert rc is not None
    g = result.to_networkx()
    for e, (i, j) in enumerate(result.edges.tolist()):
        c = int(rc.contact_cluster[e])
        assert g.edges[i, j]["cluster"] == (None if c < 0 else c)
    assert not any(g.nodes[i]["rattler"] for i in g.nodes)


def test_percolation_between_named_groups() -> None:
    result = solved(8, 8, 2, percolates=["bottom", "top"])
    rc = result.rigid_clusters
    assert rc is not None and rc.percolates is not None
    joined = [k for k, c in enumerate(rc.clusters) if {"bottom", "top"} <= set(c.groups)]
    assert rc.percolates.groups == ("bottom", "top")
    assert list(rc.percolates.clusters) == joined
    assert rc.percolates.holds == bool(joined)
    with pytest.raises(ValueError, match=r"outputs\.percolates\[1\]"):
        granet.Scene.hex(4, 4, lift=0.01, outputs={"percolates": ["bottom", "roof"]})


def test_no_clusters_unless_asked() -> None:
    result = granet.Scene.hex(4, 4, lift=0.01).solve()
    with pytest.raises(granet.NotComputedError, match=r"rigid_clusters: not computed; set "
                       r"`\[outputs\] rigid_clusters = true`"):
        result.rigid_clusters
    assert not hasattr(result, "rigid_clusters")


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_pyrigi_finds_the_same_rigid_components(seed: int) -> None:
    """PyRigi's generic rigid components of the solid graph (rattlers' contacts left out, each
    boundary group braced into one body) are granet's clusters."""
    pyrigi = pytest.importorskip("pyrigi")
    result = solved(7, 7, seed)
    rc = result.rigid_clusters
    assert rc is not None
    rattlers = set(rc.rattlers.tolist())
    kept = [(int(i), int(j)) for (i, j), s in zip(result.edges.tolist(), result.solid)
            if s and i not in rattlers and j not in rattlers]
    bars = list(kept)
    for g in range(len(result.group_names)):
        members = np.flatnonzero(result.group_of == g).tolist()
        if len(members) >= 2:
            b0, b1 = members[:2]
            bars.append((b0, b1))
            bars += [(bk, b0) for bk in members[2:]] + [(bk, b1) for bk in members[2:]]
    graph = pyrigi.Graph(bars)
    components = [frozenset(c) for c in graph.rigid_components(dim=2)]
    # Components that hold a solid contact: a braced group alone is not a cluster of contacts.
    theirs = {c for c in components if any(i in c and j in c for i, j in kept)}
    ours = {frozenset(c.particles.tolist()) for c in rc.clusters}
    assert ours == theirs

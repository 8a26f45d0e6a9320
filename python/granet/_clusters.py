"""The rigid clusters of the solid network (:class:`granet.RigidClusters`)."""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING, Any, Mapping, Optional

import numpy as np

from granet._arrays import _frozen
from granet.records import FloppyModes, Percolation

if TYPE_CHECKING:  # pragma: no cover
    from numpy.typing import NDArray


@dataclasses.dataclass(frozen=True, repr=False)
class Cluster:
    """One rigid cluster of the solid network."""

    particles: NDArray[np.int64]
    """Its particles, ascending."""
    contacts: int
    """The solid contacts it holds."""
    groups: list[str]
    """The boundary groups it touches, in scene order."""

    def __repr__(self) -> str:
        return (f"Cluster(particles={len(self.particles)}, contacts={self.contacts}, "
                f"groups={self.groups})")


@dataclasses.dataclass(frozen=True, repr=False)
class RigidClusters:
    """The rigid clusters of a solution's solid network (``[outputs] rigid_clusters``): each
    boundary group one rigid body, the clusters by the (2,3) pebble game, largest first.

    Examples
    --------
    >>> scene = Scene.hex(8, 8, lift=0.02, outputs={"rigid_clusters": True})
    >>> rc = scene.solve().rigid_clusters
    >>> len(rc.rattlers), rc.floppy_modes.generic == rc.floppy_modes.numerical
    (0, True)
    >>> int((rc.contact_cluster >= 0).sum()) == sum(c.contacts for c in rc.clusters)
    True
    """

    clusters: list[Cluster]
    """The clusters; a cluster's id is its index here."""
    contact_cluster: NDArray[np.int64]
    """The cluster of each contact, shape (E,); -1 where none (not solid, or a rattler's)."""
    particle_clusters: list[list[int]]
    """The clusters of each particle (several at a hinge, none for a rattler)."""
    rattlers: NDArray[np.int64]
    """Interior disks without two non-collinear solid contacts to disks that are not rattlers."""
    floppy_modes: FloppyModes
    """``2n - rank`` of the solid rows: ``generic`` (pebble game), ``numerical`` (dense SVD,
    None on large scenes), ``unknowns`` and ``detail``."""
    percolates: Optional[Percolation]
    """For ``[outputs] percolates = [a, b]``: whether one cluster joins the two groups."""
    undecided_contacts: int
    """Undecided contacts (an uncertified answer), counted as not solid."""

    def __repr__(self) -> str:
        """A line of counts: the arrays are left out.

        Examples
        --------
        >>> Scene.hex(8, 8, lift=0.02, outputs={"rigid_clusters": True}).solve().rigid_clusters
        RigidClusters(clusters=..., largest=... particles, rattlers=0, floppy_modes=..., percolates=None)
        """
        largest = len(self.clusters[0].particles) if self.clusters else 0
        percolates = None if self.percolates is None else self.percolates.holds
        return (f"RigidClusters(clusters={len(self.clusters)}, largest={largest} particles, "
                f"rattlers={len(self.rattlers)}, floppy_modes={self.floppy_modes.generic}, "
                f"percolates={percolates})")

    @classmethod
    def _from(cls, raw: Mapping[str, Any]) -> RigidClusters:
        percolates = raw.get("percolates")
        return cls(
            clusters=[
                Cluster(
                    particles=_frozen(np.array(c["particles"], dtype=np.int64)),
                    contacts=int(c["contacts"]),
                    groups=list(c["groups"]),
                )
                for c in raw["clusters"]
            ],
            contact_cluster=_frozen(
                np.array([-1 if c is None else c for c in raw["contact_cluster"]], dtype=np.int64)
            ),
            particle_clusters=[list(p) for p in raw["particle_clusters"]],
            rattlers=_frozen(np.array(raw["rattlers"], dtype=np.int64)),
            floppy_modes=FloppyModes._from(raw["floppy_modes"]),
            percolates=None if percolates is None else Percolation._from(percolates),
            undecided_contacts=int(raw["undecided_contacts"]),
        )

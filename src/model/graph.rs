//! The contact graph Γ: undirected edges `(i, j)`, `i < j`, in lexicographic order — the one
//! canonical edge order of every per-edge input and output.

use nalgebra::{Point2, Vector2};
use spade::{ConstrainedDelaunayTriangulation, DelaunayTriangulation, Triangulation};

use crate::error::{Error, Result};
use crate::model::packing::Packing;
use crate::model::scene::{ContactRule, ContactsSpec};

/// An edge no longer than this times the distance of its ends from the origin has a direction
/// that rounding of the centres decides (relative error above 1e-6): bad input.
pub const DEGENERATE_EDGE_TOLERANCE: f64 = 1e-10;

/// A contact graph in canonical edge order, with adjacency lists.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactGraph {
    edges: Vec<[usize; 2]>,
    offsets: Vec<usize>,
    incident: Vec<(usize, usize)>,
}

impl ContactGraph {
    /// Builds the graph from edges in any order and orientation; repeated edges are merged.
    ///
    /// # Panics
    /// If an id is not below `particles` or an edge is a self-loop (validated inputs never are).
    pub fn from_edges(particles: usize, edges: impl IntoIterator<Item = [usize; 2]>) -> Self {
        let mut edges: Vec<[usize; 2]> = edges
            .into_iter()
            .map(|[a, b]| {
                assert!(
                    a != b && a < particles && b < particles,
                    "bad edge ({a}, {b})"
                );
                [a.min(b), a.max(b)]
            })
            .collect();
        edges.sort_unstable();
        edges.dedup();
        let mut degree = vec![0usize; particles + 1];
        for &[i, j] in &edges {
            degree[i + 1] += 1;
            degree[j + 1] += 1;
        }
        for k in 0..particles {
            degree[k + 1] += degree[k];
        }
        let offsets = degree;
        let mut fill = offsets.clone();
        let mut incident = vec![(0, 0); 2 * edges.len()];
        for (e, &[i, j]) in edges.iter().enumerate() {
            incident[fill[i]] = (j, e);
            fill[i] += 1;
            incident[fill[j]] = (i, e);
            fill[j] += 1;
        }
        ContactGraph {
            edges,
            offsets,
            incident,
        }
    }

    /// Builds the contact graph of a scene's `[contacts]` section, and rejects edges too short
    /// for their direction to be known ([`ContactGraph::check_directions`]).
    pub fn from_spec(packing: &Packing, spec: &ContactsSpec) -> Result<Self> {
        let graph = match spec.rule {
            ContactRule::Delaunay => delaunay(&packing.centres),
            ContactRule::Touching => touching(packing, spec.tolerance),
            ContactRule::Explicit => {
                explicit(&packing.centres, spec.edges.as_deref().unwrap_or_default())?
            }
        };
        graph.check_directions(&packing.centres)?;
        Ok(graph)
    }

    /// Fails with [`Error::DegenerateEdge`] when an edge is at most
    /// [`DEGENERATE_EDGE_TOLERANCE`] times the distance of its farther end from the origin:
    /// `q_e` is then known only to `eps · |x| / L_e > 1e-6` (centres that are equal as numbers
    /// are rejected earlier, by [`Packing::sanity_check`]).
    ///
    /// # Runtime
    /// `O(E)`.
    pub fn check_directions(&self, centres: &[Point2<f64>]) -> Result<()> {
        for &[i, j] in &self.edges {
            let length = (centres[j] - centres[i]).norm();
            let far = centres[i].coords.norm().max(centres[j].coords.norm());
            if length <= DEGENERATE_EDGE_TOLERANCE * far {
                return Err(Error::DegenerateEdge {
                    i,
                    j,
                    length,
                    position: far,
                });
            }
        }
        Ok(())
    }

    /// The edges `[i, j]`, `i < j`, in canonical order.
    pub fn edges(&self) -> &[[usize; 2]] {
        &self.edges
    }

    /// Number of edges.
    pub fn edge_count(&self) -> usize {
        self.edges.len()
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.offsets.len() - 1
    }

    /// `(neighbour, edge id)` pairs of vertex `i`.
    pub fn incident(&self, i: usize) -> &[(usize, usize)] {
        &self.incident[self.offsets[i]..self.offsets[i + 1]]
    }

    /// The id of edge `(i, j)` (either orientation), if present.
    pub fn edge_id(&self, i: usize, j: usize) -> Option<usize> {
        let key = [i.min(j), i.max(j)];
        self.edges.binary_search(&key).ok()
    }

    /// Unit vectors `q_e = (x_j - x_i) / |x_j - x_i|` in edge order.
    pub fn directions(&self, centres: &[Point2<f64>]) -> Vec<Vector2<f64>> {
        self.edges
            .iter()
            .map(|&[i, j]| (centres[j] - centres[i]).normalize())
            .collect()
    }

    /// Checks the invariants: canonical order, no repeats, adjacency consistent with the edges.
    pub fn sanity_check(&self) -> Result<()> {
        let n = self.vertex_count();
        for w in self.edges.windows(2) {
            if w[0] >= w[1] {
                return Err(Error::field("contacts", "edges are not in canonical order"));
            }
        }
        for &[i, j] in &self.edges {
            if i >= j || j >= n {
                return Err(Error::field("contacts", format!("bad edge ({i}, {j})")));
            }
        }
        if self.incident.len() != 2 * self.edges.len() {
            return Err(Error::field(
                "contacts",
                "adjacency does not match the edges",
            ));
        }
        Ok(())
    }
}

fn spade_point(p: &Point2<f64>) -> spade::Point2<f64> {
    spade::Point2::new(p.x, p.y)
}

/// The Delaunay graph of the centres, with spade's exact predicates.
///
/// Cocircular ties are broken by spade's insertion, which is fixed by the input order: the same
/// input always gives the same graph.
///
/// # Runtime
/// `O(N log N)`.
pub fn delaunay(centres: &[Point2<f64>]) -> ContactGraph {
    let n = centres.len();
    if n < 2 {
        return ContactGraph::from_edges(n, []);
    }
    let points: Vec<_> = centres.iter().map(spade_point).collect();
    // Validated centres are finite, distinct and far inside spade's allowed range.
    let dt = DelaunayTriangulation::<spade::Point2<f64>>::bulk_load_stable(points)
        .expect("validated centres are insertable");
    let edges = dt.undirected_edges().map(|e| {
        let [a, b] = e.vertices();
        [a.fix().index(), b.fix().index()]
    });
    ContactGraph::from_edges(n, edges)
}

/// Pairs of disks within `(a_i + a_j)(1 + tolerance)` of each other, found with a uniform grid.
///
/// # Runtime
/// `O(N)` expected for radii of similar size (grid cells of the largest contact distance).
pub fn touching(packing: &Packing, tolerance: f64) -> ContactGraph {
    let n = packing.len();
    let max_r = packing.radii.iter().copied().fold(0.0, f64::max);
    let cell = 2.0 * max_r * (1.0 + tolerance);
    let (mut lo_x, mut lo_y) = (f64::INFINITY, f64::INFINITY);
    for c in &packing.centres {
        lo_x = lo_x.min(c.x);
        lo_y = lo_y.min(c.y);
    }
    let key = |p: &Point2<f64>| {
        (
            ((p.x - lo_x) / cell).floor() as i64,
            ((p.y - lo_y) / cell).floor() as i64,
        )
    };
    let mut order: Vec<(i64, i64, usize)> = packing
        .centres
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let (a, b) = key(p);
            (a, b, i)
        })
        .collect();
    order.sort_unstable();
    let find = |cx: i64, cy: i64| -> &[(i64, i64, usize)] {
        let start = order.partition_point(|&(a, b, _)| (a, b) < (cx, cy));
        let end = order.partition_point(|&(a, b, _)| (a, b) <= (cx, cy));
        &order[start..end]
    };
    let mut edges = Vec::new();
    for (i, p) in packing.centres.iter().enumerate() {
        let (cx, cy) = key(p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                // Keys saturate beyond 2⁶³ cells; the distance test below stays exact, and
                // a pair seen twice through a saturated key is merged by `from_edges`.
                for &(_, _, j) in find(cx.saturating_add(dx), cy.saturating_add(dy)) {
                    if j <= i {
                        continue;
                    }
                    let reach = (packing.radii[i] + packing.radii[j]) * (1.0 + tolerance);
                    if (packing.centres[j] - p).norm() <= reach {
                        edges.push([i, j]);
                    }
                }
            }
        }
    }
    ContactGraph::from_edges(n, edges)
}

/// Validates an explicit edge list: ids in range, no self-loops, no repeats, no two edges
/// crossing or overlapping, no edge through a third centre (decided with exact predicates by
/// inserting the edges as constraints of a constrained Delaunay triangulation).
///
/// # Runtime
/// `O((N + E) log N)` plus the length of the constraint insertions, near-linear for contact
/// graphs.
pub fn explicit(centres: &[Point2<f64>], edges: &[[usize; 2]]) -> Result<ContactGraph> {
    let n = centres.len();
    let mut seen: Vec<([usize; 2], usize)> = Vec::with_capacity(edges.len());
    for (k, &[a, b]) in edges.iter().enumerate() {
        for id in [a, b] {
            if id >= n {
                return Err(Error::ParticleOutOfRange {
                    field: format!("contacts.edges[{k}]"),
                    id,
                    count: n,
                });
            }
        }
        if a == b {
            return Err(Error::SelfLoop {
                index: k,
                particle: a,
            });
        }
        seen.push(([a.min(b), a.max(b)], k));
    }
    seen.sort_unstable();
    for w in seen.windows(2) {
        if w[0].0 == w[1].0 {
            return Err(Error::RepeatedEdge {
                i: w[0].0[0],
                j: w[0].0[1],
                first: w[0].1.min(w[1].1),
                second: w[0].1.max(w[1].1),
            });
        }
    }
    let points: Vec<_> = centres.iter().map(spade_point).collect();
    let mut conflicts = Vec::new();
    let cdt = ConstrainedDelaunayTriangulation::<spade::Point2<f64>>::try_bulk_load_cdt(
        points,
        edges.to_vec(),
        |e| conflicts.push(e),
    )
    .map_err(|e| Error::field("packing", format!("cannot triangulate the centres: {e:?}")))?;
    let handle = |i: usize| spade::handles::FixedVertexHandle::from_index(i);
    if let Some(&[a, b]) = conflicts.first() {
        let other = cdt
            .get_conflicting_edges_between_vertices(handle(a), handle(b))
            .next()
            .map(|e| {
                let [p, q] = e.vertices();
                let (p, q) = (p.fix().index(), q.fix().index());
                [p.min(q), p.max(q)]
            });
        return Err(match other.and_then(|o| seen.iter().find(|s| s.0 == o)) {
            Some(o) => Error::CrossingEdges {
                first: [a.min(b), a.max(b)],
                second: o.0,
            },
            // The constraint it meets is a piece of an edge split at a centre.
            None => Error::field(
                "contacts.edges",
                format!("edge ({}, {}) crosses another edge", a.min(b), a.max(b)),
            ),
        });
    }
    if cdt.num_constraints() != edges.len() {
        // spade splits a constraint that runs through a third centre.
        for &([a, b], k) in &seen {
            if !cdt.exists_constraint(handle(a), handle(b)) {
                return Err(Error::field(
                    format!("contacts.edges[{k}]"),
                    format!("edge ({a}, {b}) passes through the centre of another particle"),
                ));
            }
        }
    }
    Ok(ContactGraph::from_edges(n, seen.into_iter().map(|s| s.0)))
}

//! The evidence a check carries, one type per hypothesis: a certificate when it holds, the
//! vertices and edges that break it when it fails.
//!
//! [`Witness`] gathers them for [`super::Check`]; in the result JSON each is the object under
//! `witness`, its keys the fields below. Lists of offenders are cut at [`super::LIST_LIMIT`]
//! entries with the full count alongside; list certificates are given in full up to
//! [`super::CERTIFICATE_LIMIT`] entries.

use serde::{Deserialize, Deserializer, Serialize};

/// An edge or a pair of particles, `[i, j]` with `i < j`.
pub type Pair = [usize; 2];

/// The enum [`Witness`] with one variant per hypothesis, and the conversion of each evidence
/// type into it.
macro_rules! witnesses {
    ($($(#[$doc:meta])* $variant:ident($ty:ty),)*) => {
        /// The evidence of one check (`null` in the JSON when there is none: most undecided
        /// checks, and A1's feasibility, whose point is not kept).
        #[derive(Debug, Clone, Default, PartialEq, Serialize, schemars::JsonSchema)]
        #[serde(untagged)]
        pub enum Witness {
            /// No evidence.
            #[default]
            None,
            $($(#[$doc])* $variant($ty),)*
        }

        $(impl From<$ty> for Witness {
            fn from(w: $ty) -> Witness {
                Witness::$variant(w)
            }
        })*
    };
}

witnesses!(
    /// Of `triangulation`.
    Triangulation(Triangulation),
    /// Of `delaunay`.
    Delaunay(Delaunay),
    /// Of `sequential_triangles`.
    SequentialTriangles(SequentialTriangles),
    /// Of `boundary_adjacency`.
    BoundaryAdjacency(BoundaryAdjacency),
    /// Of `cell_connected`.
    CellConnected(CellConnected),
    /// Of `anchored`.
    Anchored(Anchored),
    /// Of `full_rank`.
    FullRank(FullRank),
    /// Of `a1_unconstrained_infeasible`.
    A1Unconstrained(A1Unconstrained),
    /// Of `a1_feasible`.
    A1Feasible(A1Feasible),
    /// Of `a3_gaps`.
    A3Gaps(A3Gaps),
    /// Of `generic_prestress`.
    GenericPrestress(GenericPrestress),
    /// Of `no_new_contacts`.
    NoNewContacts(NoNewContacts),
);

impl Witness {
    /// Whether there is no evidence (the JSON leaves the key out).
    pub fn is_none(&self) -> bool {
        matches!(self, Witness::None)
    }

    /// The evidence as JSON data, as the result JSON holds it.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(self).unwrap_or(serde_json::Value::Null)
    }
}

/// A number that the JSON writes as `null` when it is not finite, read back as NaN.
fn real<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// [`real`] in an option.
fn real_opt<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    Ok(Some(real(d)?))
}

// ---------------------------------------------------------------- triangulation

/// Evidence of `triangulation`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum Triangulation {
    /// Why Γ is not a triangulation of a convex polygon with the boundary on its outer face.
    Defect(super::planar::Defect),
    /// It is one.
    Convex(ConvexCertificate),
}

/// Γ triangulates a convex polygon: its triangles and outer cycle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ConvexCertificate {
    /// Free particles on the outer cycle (the first ones).
    pub free_on_hull: Vec<usize>,
    /// How many free particles are on it.
    pub free_on_hull_count: usize,
    /// The outer cycle, counter-clockwise (when it has at most `CERTIFICATE_LIMIT` vertices).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hull: Option<Vec<u32>>,
    /// Vertices on the outer cycle.
    pub hull_length: usize,
    /// Bounded triangular faces.
    pub triangles: usize,
}

// ---------------------------------------------------------------- delaunay

/// Evidence of `delaunay`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum Delaunay {
    /// From the in-circle tests of a triangulation, or a comparison with spade's triangulation.
    Compared(DelaunayComparison),
    /// Every interior edge of the triangulation Γ is locally Delaunay.
    LocallyDelaunay(LocallyDelaunay),
    /// Fewer than two particles: nothing to compare.
    Empty(Empty),
}

/// An empty object: nothing to show.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Empty {}

/// How Γ compares with the Delaunay graph, by kind.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum DelaunayComparison {
    /// Edges of the triangulation Γ whose opposite vertex lies strictly inside the circumcircle.
    NotLocallyDelaunay {
        /// How many edges.
        count: usize,
        /// The first ones.
        edges: Vec<NotLocallyDelaunayEdge>,
    },
    /// Γ against spade's Delaunay triangulation (both verdicts).
    DiffersFromDelaunay(Differences),
}

/// An edge of Γ that is not locally Delaunay.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct NotLocallyDelaunayEdge {
    /// The edge.
    pub edge: Pair,
    /// The vertices opposite it in its two triangles.
    pub opposite: [usize; 2],
}

/// Γ's edges against the Delaunay graph's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Differences {
    /// Touching pairs that are not Delaunay edges (the first ones).
    pub contacts_not_delaunay: Vec<Pair>,
    /// How many.
    pub contacts_not_delaunay_count: usize,
    /// Edges of the Delaunay triangulation.
    pub delaunay_edges: usize,
    /// Edges of Γ.
    pub edges: usize,
    /// Edges of Γ that are not Delaunay (the first ones).
    pub extra: Vec<Pair>,
    /// Of those, the pairs of touching disks (the first ones).
    pub extra_contacts: Vec<Pair>,
    /// How many edges of Γ are not Delaunay.
    pub extra_count: usize,
    /// Delaunay edges missing from Γ (the first ones).
    pub missing: Vec<Pair>,
    /// How many.
    pub missing_count: usize,
    /// Cocircular ties, where either diagonal is Delaunay.
    pub tie_count: usize,
}

/// Every interior edge of the triangulation Γ is locally Delaunay.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct LocallyDelaunay {
    /// Touching pairs that are not edges of Γ (the first ones).
    pub contacts_not_delaunay: Vec<Pair>,
    /// How many.
    pub contacts_not_delaunay_count: usize,
    /// How many edges have their four vertices cocircular.
    pub tie_count: usize,
    /// The first of them.
    pub ties: Vec<Pair>,
}

// ---------------------------------------------------------------- sequential_triangles

/// Evidence of `sequential_triangles`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum SequentialTriangles {
    /// Why no order builds Γ.
    Failure(SequentialFailure),
    /// An order that builds it.
    Order(TriangleOrder),
}

/// Why no order of Γ's triangles builds it, by kind.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SequentialFailure {
    /// Edges and vertices of a graph that lie in no 3-cycle.
    NotCovered {
        /// How many edges.
        count: usize,
        /// The first of them.
        edges: Vec<Pair>,
        /// How many vertices have no edge.
        isolated_count: usize,
        /// The first of them.
        isolated_vertices: Vec<usize>,
    },
    /// The triangles fall into pieces that no order joins.
    Components(Components),
}

/// The pieces the triangles fall into: the faces a triangulation's search does not reach, or
/// the closures of a graph's 3-cycles from every seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Components {
    /// The largest closures (of a graph that is not a triangulation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub components: Option<Vec<SeedClosure>>,
    /// How many triangles are unreached, or how many maximal closures there are.
    pub count: usize,
    /// Faces no path over shared edges reaches from face 0 (of a triangulation; the first ones).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unreached_triangles: Option<Vec<usize>>,
    /// The vertices a closure must place (of a graph that is not a triangulation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vertices: Option<usize>,
}

/// The closure of one seed triangle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SeedClosure {
    /// The seed.
    pub first: [u32; 3],
    /// Triangles added.
    pub triangles: usize,
    /// Vertices placed.
    pub vertices: usize,
}

/// An order of the triangles, each sharing two vertices with the ones before.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct TriangleOrder {
    /// The triangles in order (when there are at most `CERTIFICATE_LIMIT`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub order: Option<Vec<[u32; 3]>>,
    /// How the order was found.
    pub rule: OrderRule,
    /// The first triangle (for a graph that is not a triangulation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<[u32; 3]>,
    /// How many triangles.
    pub triangles: usize,
}

/// How [`TriangleOrder`] was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum OrderRule {
    /// A triangulation's faces, breadth first from face 0.
    #[serde(rename = "breadth-first over shared edges, from face 0")]
    BreadthFirst,
    /// A graph's 3-cycles, each added once two of its vertices are placed.
    #[serde(rename = "3-cycles of Γ, closure from the seed")]
    Closure,
}

// ---------------------------------------------------------------- boundary_adjacency

/// Evidence of `boundary_adjacency`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum BoundaryAdjacency {
    /// The interior vertices that touch the boundary by one edge or collinear edges only.
    Failure {
        /// How many.
        count: usize,
        /// The first ones.
        vertices: Vec<LoneBoundaryContact>,
    },
    /// Each interior vertex next to the boundary with its two non-collinear boundary edges.
    Pairs {
        /// How many interior vertices touch the boundary.
        adjacent_to_boundary: usize,
        /// Their edges (when there are at most `CERTIFICATE_LIMIT`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pairs: Option<Vec<VertexEdges>>,
    },
}

/// An interior vertex and two of its edges.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct VertexEdges {
    /// The edges.
    pub edges: [Pair; 2],
    /// The vertex.
    pub vertex: usize,
}

/// An interior vertex whose boundary contacts do not hold it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct LoneBoundaryContact {
    /// Its boundary neighbours.
    pub boundary_neighbours: Vec<usize>,
    /// Why they do not hold it.
    pub reason: LoneReason,
    /// The vertex.
    pub vertex: usize,
}

/// Why [`LoneBoundaryContact`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum LoneReason {
    /// One boundary neighbour.
    #[serde(rename = "single boundary neighbour")]
    Single,
    /// Several, all along one line.
    #[serde(rename = "boundary edges collinear")]
    Collinear,
}

// ---------------------------------------------------------------- cell_connected

/// Evidence of `cell_connected`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum CellConnected {
    /// A connected set of interior vertices that no cell connects to the rest.
    Violation {
        /// The set, sorted (the first `CERTIFICATE_LIMIT`).
        #[serde(rename = "X")]
        x: Vec<usize>,
        /// Its size.
        size: usize,
    },
    /// The exact search found none.
    Searched {
        /// Interior vertices.
        interior: usize,
        /// Interior edges with their two triangles (absent when the search was not needed).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        quads: Option<usize>,
        /// Search nodes visited.
        search_nodes: u64,
    },
}

// ---------------------------------------------------------------- anchored

/// Evidence of `anchored`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum Anchored {
    /// Γ_max stops short.
    Stopped {
        /// How many interior vertices remain.
        count: usize,
        /// How many it placed.
        placed: usize,
        /// The remaining ones (the first `CERTIFICATE_LIMIT`).
        unplaced: Vec<usize>,
    },
    /// Γ_max places every interior vertex.
    Placed {
        /// Each vertex with the two edges that place it, in order (when there are at most
        /// `CERTIFICATE_LIMIT`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        order: Option<Vec<VertexEdges>>,
        /// How many it placed.
        placed: usize,
    },
}

// ---------------------------------------------------------------- full_rank

/// Evidence of `full_rank`: the pebble game's generic answer, and the numerical rank when it
/// was decided.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct FullRank {
    /// Whether the numerical and the generic answer agree.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub agree: Option<bool>,
    /// The numerical rank.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub numeric: Option<Numeric>,
    /// The pebble game.
    pub pebble: Pebble,
}

/// The generic rank by the pebble game.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Pebble {
    /// Interior vertices floppy relative to the walls (the first ones).
    pub floppy: Vec<usize>,
    /// How many.
    pub floppy_count: usize,
    /// Independent rows.
    pub generic_rank: usize,
    /// Whether the generic rank is `2n`.
    pub generically_full: bool,
    /// The largest rigid components' vertex counts (`null` past the budget).
    pub largest_components: Option<Vec<usize>>,
    /// Redundant rows.
    pub redundant: usize,
    /// Rigid components (`null` past the budget).
    pub rigid_components: Option<usize>,
    /// Columns, `2n`.
    pub unknowns: usize,
    /// Search steps.
    pub work: u64,
}

/// The numerical rank of `R`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Numeric {
    /// Whether `σ_min/σ_max` is above the tolerance.
    pub full: bool,
    /// Inverse iterations.
    pub iterations: usize,
    /// The vertices that move most in the near-mechanism (when not full).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mechanism: Option<Vec<MechanismMotion>>,
    /// `σ_min/σ_max`.
    #[serde(deserialize_with = "real")]
    pub ratio: f64,
    /// Rows of `R`.
    pub rows: usize,
    /// Largest singular value estimate.
    #[serde(deserialize_with = "real")]
    pub sigma_max: f64,
    /// Smallest singular value estimate.
    #[serde(deserialize_with = "real")]
    pub sigma_min: f64,
    /// The rank tolerance.
    #[serde(deserialize_with = "real")]
    pub tolerance: f64,
    /// Columns.
    pub unknowns: usize,
}

/// How far one vertex moves in a near-mechanism of unit norm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct MechanismMotion {
    /// The length of its motion.
    #[serde(deserialize_with = "real")]
    pub motion: f64,
    /// The vertex.
    pub vertex: usize,
}

// ---------------------------------------------------------------- A1

/// Evidence of `a1_unconstrained_infeasible`: the unconstrained minimizer's most shortened edge.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct A1Unconstrained {
    /// The edge.
    pub edge: usize,
    /// Its elongation.
    #[serde(deserialize_with = "real")]
    pub elongation: f64,
}

/// Evidence of a failed `a1_feasible`: the edges of the certificate of infeasibility.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct A1Feasible {
    /// The edges whose Farkas multiplier is largest, largest first.
    pub farkas_edges: Vec<usize>,
}

// ---------------------------------------------------------------- A3

/// Evidence of `a3_gaps` (certificate and witness alike).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct A3Gaps {
    /// How many pairs open too wide a gap (when it fails).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub count: Option<usize>,
    /// The first of them (when it fails).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub edges: Option<Vec<Gap>>,
    /// The smallest radius (absent when no boundary disks touch).
    #[serde(
        default,
        deserialize_with = "real_opt",
        skip_serializing_if = "Option::is_none"
    )]
    pub min_radius: Option<f64>,
    /// Pairs of boundary disks in contact.
    pub pairs: usize,
    /// The widest gap (absent when no boundary disks touch).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub widest: Option<Gap>,
}

/// The gap between two disks in contact after the wall motion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Gap {
    /// The edge.
    pub edge: Pair,
    /// The gap.
    #[serde(deserialize_with = "real")]
    pub gap: f64,
}

// ---------------------------------------------------------------- generic_prestress

/// Evidence of `generic_prestress`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum GenericPrestress {
    /// The vertices where `v_i` vanishes or is parallel to an edge.
    Failure {
        /// How many.
        count: usize,
        /// The relative tolerance.
        #[serde(deserialize_with = "real")]
        tolerance: f64,
        /// The first ones.
        vertices: Vec<NonGeneric>,
    },
    /// The vertex closest to failing.
    Closest {
        /// It.
        closest: NonGeneric,
        /// Its margin, `min(|v_i| / Σ δ, sine)`.
        #[serde(deserialize_with = "real")]
        margin: f64,
        /// The relative tolerance.
        #[serde(deserialize_with = "real")]
        tolerance: f64,
    },
    /// No interior vertex has an edge.
    Vacuous {
        /// Interior vertices with an edge (0).
        interior: usize,
    },
}

/// How close `v_i` comes to vanishing or to an edge's direction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct NonGeneric {
    /// The incident edge `v_i` is most nearly parallel to (`null` when `v_i` vanishes).
    pub edge: Option<Pair>,
    /// `|v_i| / Σ_j δ_ij`.
    #[serde(deserialize_with = "real")]
    pub norm: f64,
    /// The sine of the angle to that edge (absent when `v_i` vanishes).
    #[serde(
        default,
        deserialize_with = "real_opt",
        skip_serializing_if = "Option::is_none"
    )]
    pub sine: Option<f64>,
    /// The vertex.
    pub vertex: usize,
}

// ---------------------------------------------------------------- no_new_contacts

/// Evidence of `no_new_contacts`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum NoNewContacts {
    /// Pairs outside Γ that overlap after the deformation.
    Overlaps {
        /// Whether the deepest pair overlapped already before it.
        already_in_reference: bool,
        /// How many pairs.
        count: usize,
        /// The deepest overlap.
        #[serde(deserialize_with = "real")]
        overlap: f64,
        /// The deepest pair.
        pair: Pair,
        /// The first pairs, deepest first.
        pairs: Vec<Pair>,
    },
    /// None does.
    Clear {
        /// The closest pair outside Γ (`null` when none comes within a largest diameter).
        closest: Option<Clearance>,
    },
}

/// The clearance of the closest pair outside Γ.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Clearance {
    /// `|y_i - y_j| - (a_i + a_j)`.
    #[serde(deserialize_with = "real")]
    pub clearance: f64,
    /// The pair.
    pub pair: Pair,
}

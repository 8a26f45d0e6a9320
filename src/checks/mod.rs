//! The hypotheses of the paper, each decided with evidence (stage `checks`).
//!
//! Every entry is a [`Check`] in a field of [`Hypotheses`]: `holds` true with a certificate where one exists, false with a
//! witness naming vertices or edges, or null with the reason it is undecided. docs/model.md says
//! what each hypothesis means and which reading of the paper is used.
//!
//! | name | module | decides | cost |
//! | --- | --- | --- | --- |
//! | `triangulation` | [`planar`] | Γ triangulates a convex polygon, boundary on its outer face | `O(E log Δ)` |
//! | `delaunay` | [`planar`] | Γ is the Delaunay graph (exact in-circle tests) | `O(E)` |
//! | `sequential_triangles` | [`regular`] | Def. 4.2(i) | `O(E)` |
//! | `boundary_adjacency` | [`regular`] | Def. 4.2(ii) | `O(E)` |
//! | `cell_connected` | [`regular`] | Def. 4.1, exact search, size-limited | exponential worst case, `O(E)` on packings |
//! | `anchored` | [`regular`] | the greedy Γ_max of Prop. 4.3 | `O(E)` |
//! | `full_rank` | [`rigidity`] | rank R = 2n, numerically and by the pebble game | sparse Cholesky; `O(E)` typical |
//! | `a1_unconstrained_infeasible`, `a1_feasible` | [`a1`] | A1 | one least-squares solve; a point of the constraint set by a few interior-point iterations (clarabel's QP when none is found) |
//! | `a3_gaps` | [`geometry`] | A3 | `O(E)` |
//! | `generic_prestress` | [`geometry`] | eq. (5.16) | `O(E)` |
//!
//! After a solve, [`no_new_contacts`] checks the paper's standing assumption that no two disks
//! that are not in contact come to overlap. [`construct::regular_scene`] builds scenes that
//! satisfy every hypothesis by construction, and its documentation says which hypotheses the
//! default scene and the hex generator satisfy.
//!
//! The evidence of each hypothesis has its own type in [`witness`]. Witness lists are cut at
//! [`LIST_LIMIT`] entries (with the full count alongside); certificates that are lists (orders
//! of triangles or vertices) are given in full up to [`CERTIFICATE_LIMIT`] entries, and
//! otherwise as counts (the algorithms are deterministic, so the order can be recomputed).

use crate::model::build::Built;
use crate::model::problem::Problem;
use crate::model::scene::{Effects, Scene};

pub mod a1;
pub mod construct;
pub mod geometry;
pub mod pebble;
pub mod planar;
pub mod predicates;
pub mod regular;
pub mod rigidity;
mod verdicts;
pub mod witness;

pub use geometry::no_new_contacts;
pub use verdicts::{Check, Hypotheses, Hypothesis};
pub use witness::Witness;

/// How many entries a witness list carries at most.
pub const LIST_LIMIT: usize = 20;

/// How many entries a list certificate carries at most.
pub const CERTIFICATE_LIMIT: usize = 10_000;

/// Runs every check of the paper's hypotheses.
///
/// # Examples
/// ```
/// let scene = granet::unstable::checks::construct::regular_scene(6, 5, 0.5, 0.05, 3, 1e4)?;
/// let built = granet::Built::new(&scene)?;
/// let report = granet::unstable::checks::hypotheses(&built, &scene);
/// assert!(report.values().all(|c| c.holds == Some(true)), "{report:#?}");
/// # Ok::<(), granet::Error>(())
/// ```
///
/// # Runtime
/// Linear in `E` for every check but `cell_connected` (exponential in the worst case,
/// size- and budget-limited, linear on packings), `full_rank` (a sparse Cholesky factorization)
/// and A1 (a sparse Cholesky factorization, then the few interior-point iterations that find a
/// point of the constraint set; clarabel's QP when they find none).
pub fn hypotheses(built: &Built, scene: &Scene) -> Hypotheses {
    let emb = planar::Embedding::new(&built.packing.centres, &built.graph);
    let triangulation = timed(Hypothesis::Triangulation, || {
        planar::triangulation(built, &emb)
    });
    let delaunay = timed(Hypothesis::Delaunay, || {
        planar::delaunay(built, &emb, scene.contacts.tolerance)
    });
    let sequential_triangles = timed(Hypothesis::SequentialTriangles, || {
        regular::sequential_triangles(built, &emb)
    });
    let boundary_adjacency = timed(Hypothesis::BoundaryAdjacency, || {
        regular::boundary_adjacency(built)
    });
    let cell_connected = timed(Hypothesis::CellConnected, || {
        regular::cell_connected(built, &emb, regular::CELL_EXACT_LIMIT)
    });
    let anchored = timed(Hypothesis::Anchored, || regular::anchored(built));
    // A1 and the rank are about the pre-stressed problem, whatever [effects] says for the run.
    let problem = Problem::assemble(
        &built.packing,
        &built.graph,
        &built.boundary,
        &built.delta,
        &scene.model,
        &Effects::default(),
    );
    // One ordering and symbolic analysis for the three checks that factor matrices with the
    // pattern of `RᵀR` (`granet bench ordering` measures what each costs).
    let mut factorizer = crate::solver::normal::Factorizer::new(&problem);
    let full_rank = timed(Hypothesis::FullRank, || {
        rigidity::full_rank_with(built, &problem, &mut factorizer)
    });
    let a1_unconstrained_infeasible = timed(Hypothesis::A1UnconstrainedInfeasible, || {
        a1::a1_unconstrained_with(&problem, &mut factorizer)
    });
    let a1_feasible = timed(Hypothesis::A1Feasible, || {
        a1::a1_feasible_with(&problem, scene, &mut factorizer)
    });
    drop(factorizer);
    Hypotheses {
        a1_feasible,
        a1_unconstrained_infeasible,
        a3_gaps: timed(Hypothesis::A3Gaps, || geometry::a3_gaps(built)),
        anchored,
        boundary_adjacency,
        cell_connected,
        delaunay,
        full_rank,
        generic_prestress: timed(Hypothesis::GenericPrestress, || {
            geometry::generic_prestress(built)
        }),
        no_new_contacts: None,
        sequential_triangles,
        triangulation,
    }
}

/// The hypotheses decided from the geometry and graph alone (`triangulation`, `delaunay`,
/// `a3_gaps`, `generic_prestress`, each linear in `E`) that fail on `built`: what an updated
/// load path checks at every step, where the full report would cost factorizations a step.
pub fn geometric_failures(built: &Built, scene: &Scene) -> Vec<Hypothesis> {
    let emb = planar::Embedding::new(&built.packing.centres, &built.graph);
    [
        (
            Hypothesis::Triangulation,
            planar::triangulation(built, &emb),
        ),
        (
            Hypothesis::Delaunay,
            planar::delaunay(built, &emb, scene.contacts.tolerance),
        ),
        (Hypothesis::A3Gaps, geometry::a3_gaps(built)),
        (
            Hypothesis::GenericPrestress,
            geometry::generic_prestress(built),
        ),
    ]
    .into_iter()
    .filter(|(_, check)| check.holds == Some(false))
    .map(|(name, _)| name)
    .collect()
}

/// Runs one check, telling its verdict and seconds for `-v` (at N = 10⁶ A1's feasibility takes
/// minutes).
fn timed(name: Hypothesis, check: impl FnOnce() -> Check) -> Check {
    let started = std::time::Instant::now();
    let c = check();
    log::info!(
        "checks: {name} {} in {:.2} s",
        match c.holds {
            Some(true) => "holds",
            Some(false) => "fails",
            None => "undecided",
        },
        started.elapsed().as_secs_f64()
    );
    c
}

/// `holds: true` with a certificate.
pub(crate) fn holds(certificate: impl Into<Witness>, detail: String) -> Check {
    Check {
        holds: Some(true),
        witness: certificate.into(),
        detail,
    }
}

/// `holds: false` with a witness.
pub(crate) fn fails(witness: impl Into<Witness>, detail: String) -> Check {
    Check {
        holds: Some(false),
        witness: witness.into(),
        detail,
    }
}

/// `holds: null` with the reason.
pub(crate) fn undecided(detail: String) -> Check {
    Check {
        holds: None,
        witness: Witness::None,
        detail,
    }
}

/// The first `limit` items.
pub(crate) fn list<T: Clone>(items: &[T], limit: usize) -> Vec<T> {
    items[..items.len().min(limit)].to_vec()
}

//! `full_rank`: rank R = 2n, decided twice and independently — numerically at the actual
//! positions (a sparse Cholesky factorization and inverse iteration) and generically by the
//! (2,3) pebble game of Jacobs and Hendrickson, with its rigid components.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::witness::{self, MechanismMotion, Numeric, Pebble};
use super::{fails, holds, list, LIST_LIMIT};
use crate::checks::pebble::{play, Played};
use crate::checks::Check;
use crate::model::build::Built;
use crate::model::graph::ContactGraph;
use crate::model::problem::Problem;
use crate::solver::normal::Factorizer;

pub use crate::checks::pebble::RANK_TOLERANCE;

/// The shift `μ = RANK_SHIFT · σ_max²` of the inverse iteration on `RᵀR + μI`: it keeps the
/// Cholesky factorization of a singular `RᵀR` positive definite, and does not bias the result,
/// which is `|R x|` measured on the iterate (compared with `RANK_TOLERANCE · σ_max`).
const RANK_SHIFT: f64 = 1e-10;

/// Iterations of inverse iteration at most.
const MAX_INVERSE_ITERATIONS: usize = 60;

pub use crate::checks::pebble::COMPONENT_BUDGET;

/// The numerical rank decision for `R` at the actual positions.
#[derive(Debug, Clone, PartialEq)]
pub struct NumericRank {
    /// Columns `2n`.
    pub unknowns: usize,
    /// Rows (edges with an interior end).
    pub rows: usize,
    /// The estimate of the smallest singular value: `|R x|` for the unit vector `x` that inverse
    /// iteration converged to (an upper bound on `σ_min`).
    pub sigma_min: f64,
    /// The largest singular value, by power iteration.
    pub sigma_max: f64,
    /// Inverse iterations used.
    pub iterations: usize,
    /// Whether `σ_min > RANK_TOLERANCE · σ_max`.
    pub full: bool,
    /// The unit vector `x` (a near-mechanism when `full` is false), `2n` entries.
    pub vector: Vec<f64>,
}

/// Decides numerically whether `R` (the interior columns of the rigidity matrix) has full
/// column rank.
///
/// `σ_max` comes from 40 steps of power iteration on `RᵀR`. Then `M = RᵀR + μI` with
/// `μ = 1e-10 σ_max²` (same eigenvectors, safely positive definite) is factored once by faer's
/// sparse Cholesky, and inverse iteration `x ← M⁻¹x / |M⁻¹x|` from a fixed random start
/// converges to the smallest right singular vector of `R`. `|R x|` is measured from `R` itself,
/// not from the normal equations, so a tiny value is a reliable witness of a (near-)mechanism;
/// it stops when `|R x|` falls below the tolerance or, after at least four steps, changes by less
/// than 1% (two digits suffice to compare with a tolerance many decades away).
///
/// # Errors
/// When the factorization fails (which a shift of `μ` should prevent).
///
/// # Examples
/// ```
/// let scene = granet::unstable::checks::construct::regular_scene(5, 4, 0.5, 0.0, 0, 1e4)?;
/// let built = granet::Built::new(&scene)?;
/// let problem = built.assemble(&scene);
/// let rank = granet::unstable::checks::rigidity::numerical_rank(&problem).expect("factorizes");
/// assert!(rank.full && rank.sigma_min > 1e-3 * rank.sigma_max);
/// # Ok::<(), granet::Error>(())
/// ```
///
/// # Runtime
/// One sparse Cholesky factorization of a `2n × 2n` matrix with `O(E)` entries (nested
/// dissection fill, `O(n^1.5)` flops for planar graphs) and up to 60 triangular solves.
pub fn numerical_rank(problem: &Problem) -> Result<NumericRank, String> {
    numerical_rank_with(problem, &mut Factorizer::new(problem))
}

/// [`numerical_rank`] with a factorizer of `problem`'s pattern (its symbolic analysis shared
/// with the other checks that factor `RᵀR`, [`crate::checks::hypotheses`]).
pub(crate) fn numerical_rank_with(
    problem: &Problem,
    factorizer: &mut Factorizer,
) -> Result<NumericRank, String> {
    let nz = problem.unknowns();
    let rows = problem.rows.len();
    if nz == 0 {
        return Ok(NumericRank {
            unknowns: 0,
            rows,
            sigma_min: 0.0,
            sigma_max: 0.0,
            iterations: 0,
            full: true,
            vector: Vec::new(),
        });
    }
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed);
    let mut x: Vec<f64> = (0..nz).map(|_| rng.random::<f64>() - 0.5).collect();
    normalize(&mut x);
    let mut lambda_max = 0.0;
    for _ in 0..40 {
        let y = problem.rt_mul(&problem.r_mul(&x));
        lambda_max = dot(&x, &y);
        x = y;
        if normalize(&mut x) == 0.0 {
            break;
        }
    }
    let sigma_max = lambda_max.max(0.0).sqrt();
    if sigma_max == 0.0 {
        return Ok(NumericRank {
            unknowns: nz,
            rows,
            sigma_min: 0.0,
            sigma_max,
            iterations: 0,
            full: false,
            vector: x,
        });
    }
    let shift = RANK_SHIFT * lambda_max;
    let llt = factorizer
        .factor_shifted(&vec![1.0; problem.rows.len()], shift)
        .map_err(|e| format!("the Cholesky factorization of RᵀR + μI failed: {e}"))?;
    let mut x: Vec<f64> = (0..nz).map(|_| rng.random::<f64>() - 0.5).collect();
    normalize(&mut x);
    let mut sigma = f64::INFINITY;
    let mut iterations = 0;
    for k in 1..=MAX_INVERSE_ITERATIONS {
        iterations = k;
        let mut next = llt.solve(&x);
        if !next.iter().all(|v| v.is_finite()) || normalize(&mut next) == 0.0 {
            return Err("inverse iteration produced non-finite values".into());
        }
        x = next;
        let s = norm(&problem.r_mul(&x));
        // Two digits are plenty to compare with a tolerance many decades below.
        let settled = k >= 4 && (sigma - s).abs() <= 1e-2 * s;
        sigma = s;
        if s <= RANK_TOLERANCE * sigma_max || settled {
            break;
        }
    }
    factorizer.recycle(llt);
    Ok(NumericRank {
        unknowns: nz,
        rows,
        sigma_min: sigma,
        sigma_max,
        iterations,
        full: sigma > RANK_TOLERANCE * sigma_max,
        vector: x,
    })
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

fn normalize(a: &mut [f64]) -> f64 {
    let n = norm(a);
    if n > 0.0 && n.is_finite() {
        a.iter_mut().for_each(|v| *v /= n);
    }
    n
}

/// What the (2,3) pebble game says about generic rigidity relative to the walls.
#[derive(Debug, Clone, PartialEq)]
pub struct PebbleReport {
    /// Columns `2n`.
    pub unknowns: usize,
    /// The generic rank of `R`: the edges the game accepted as independent (boundary-boundary
    /// edges excluded; they are not rows of `R`).
    pub generic_rank: usize,
    /// The edges with an interior end that were redundant.
    pub redundant: usize,
    /// Interior vertices not in the rigid component of the walls (all of them when there are
    /// fewer than two boundary vertices), ascending.
    pub floppy: Vec<usize>,
    /// The rigid components (maximal rigid subgraphs, walls included as one rigid body) as
    /// vertex counts, largest first; `None` when the decomposition exceeded [`COMPONENT_BUDGET`].
    pub components: Option<Vec<usize>>,
    /// Search steps spent by the game and the component detection.
    pub work: u64,
}

impl PebbleReport {
    /// Whether `R` has full column rank for generic positions of the same graph.
    pub fn generically_full(&self) -> bool {
        self.generic_rank == self.unknowns
    }
}

/// The (2,3) pebble game of Jacobs and Hendrickson on Γ with the walls made one rigid body.
///
/// `rank R` with the boundary vertices pinned equals `rank(Γ ∪ S) - (2b - 3)` for any minimally
/// rigid scaffold `S` on the `b >= 2` boundary vertices (`rank(Γ)` for `b <= 1`), so the game
/// runs on Γ plus the scaffold `b_0 b_1`, `b_k b_0`, `b_k b_1`, placed directly in its final
/// pebble state. Every vertex holds two pebbles; an edge is independent when four pebbles can
/// be gathered on its ends (depth-first searches along the pebble directions, reversing the
/// path to a free pebble), and then takes one of them. Two shortcuts keep it linear on
/// packings, both exact: an edge with an end that has at most one edge so far is independent
/// (that end covers it with its own pebble, no search), and an edge inside a marked rigid region
/// is redundant (no search). A failed search marks the set it explored as a rigid region, and
/// so does attaching a vertex by two independent edges to a region (Henneberg). The edges are
/// played in breadth-first order from the walls, so most vertices arrive by two edges into the
/// walls' region and every further edge is decided by a shortcut.
/// The rigid components are then found by Jacobs and Hendrickson's detection: with three
/// pebbles held on an edge, the vertices from which no free pebble can be reached are rigid
/// with it.
///
/// # Examples
/// ```
/// let scene = granet::unstable::checks::construct::regular_scene(5, 4, 0.5, 0.0, 0, 1e4)?;
/// let built = granet::Built::new(&scene)?;
/// let game = granet::unstable::checks::rigidity::pebble_game(&built);
/// assert!(game.generically_full() && game.floppy.is_empty());
/// # Ok::<(), granet::Error>(())
/// ```
///
/// # Runtime
/// `O(N · E)` in the worst case; `O(E)` in practice for packings (`benches/checks.rs`: a
/// jittered hex packing of 10⁶ disks in about 0.4 s).
pub fn pebble_game(built: &Built) -> PebbleReport {
    let graph = &built.graph;
    let b = &built.boundary;
    let n = graph.vertex_count();
    let ground: Vec<usize> = (0..n).filter(|&i| b.is_boundary(i)).collect();
    let bodies = if ground.len() >= 2 {
        vec![ground.clone()]
    } else {
        Vec::new()
    };
    let Played {
        mut game,
        accepted,
        redundant,
    } = play(graph, &bodies, |u, v| b.is_boundary(u) && b.is_boundary(v));
    let unknowns = 2 * b.interior.len();
    let (floppy, components) = if ground.len() >= 2 {
        let c = game.component(ground[0] as u32, ground[1] as u32);
        let floppy: Vec<usize> = b.interior.iter().copied().filter(|&i| !c[i]).collect();
        let components = if floppy.is_empty() {
            Some(vec![n - isolated(graph)])
        } else {
            game.all_components()
        };
        (floppy, components)
    } else {
        (b.interior.clone(), game.all_components())
    };
    PebbleReport {
        unknowns,
        generic_rank: accepted,
        redundant,
        floppy,
        components,
        work: game.work,
    }
}

fn isolated(graph: &ContactGraph) -> usize {
    (0..graph.vertex_count())
        .filter(|&v| graph.incident(v).is_empty())
        .count()
}

/// `full_rank`: `rank R = 2n`, so that `z` is unique (Prop. 4.4).
///
/// Decided by [`numerical_rank`] at the actual positions (the verdict) and, independently, by
/// the [`pebble_game`] for generic positions of the same graph; both are reported, and the
/// detail says when they disagree. Numerically deficient but generically full means special
/// positions (collinear edges, as in the paper's Fig. 3c); the converse would be an error of
/// one of the methods and is flagged.
///
/// Certificate: `σ_min`, `σ_max`, their ratio and the tolerance, with the game's generic rank
/// and rigid components. Witness: the vertices that move most in the near-mechanism, and the
/// interior vertices the game finds floppy relative to the walls.
///
/// # Examples
/// ```
/// let scene = granet::unstable::checks::construct::regular_scene(5, 4, 0.5, 0.0, 0, 1e4)?;
/// let built = granet::Built::new(&scene)?;
/// let check = granet::unstable::checks::rigidity::full_rank(&built, &built.assemble(&scene));
/// assert_eq!(check.holds, Some(true));
/// # Ok::<(), granet::Error>(())
/// ```
///
/// # Runtime
/// That of [`numerical_rank`] (a sparse Cholesky factorization) plus that of [`pebble_game`].
pub fn full_rank(built: &Built, problem: &Problem) -> Check {
    full_rank_with(built, problem, &mut Factorizer::new(problem))
}

/// [`full_rank`] with a factorizer of `problem`'s pattern.
pub(crate) fn full_rank_with(
    built: &Built,
    problem: &Problem,
    factorizer: &mut Factorizer,
) -> Check {
    let game = pebble_game(built);
    let pebble = Pebble {
        floppy: list(&game.floppy, LIST_LIMIT),
        floppy_count: game.floppy.len(),
        generic_rank: game.generic_rank,
        generically_full: game.generically_full(),
        largest_components: game.components.as_ref().map(|c| list(c, LIST_LIMIT)),
        redundant: game.redundant,
        rigid_components: game.components.as_ref().map(|c| c.len()),
        unknowns: game.unknowns,
        work: game.work,
    };
    let generic = if game.generically_full() {
        format!(
            "the pebble game finds Γ generically rigid relative to the walls (generic rank {})",
            game.generic_rank
        )
    } else {
        format!(
            "the pebble game finds generic rank {} < 2n = {}, with {} interior vertices floppy relative to the walls",
            game.generic_rank,
            game.unknowns,
            game.floppy.len()
        )
    };
    let numeric = match numerical_rank_with(problem, factorizer) {
        Ok(r) => r,
        Err(e) => {
            return Check {
                holds: None,
                witness: witness::FullRank {
                    agree: None,
                    numeric: None,
                    pebble,
                }
                .into(),
                detail: format!("the numerical rank is undecided ({e}); {generic}"),
            };
        }
    };
    let ratio = if numeric.sigma_max > 0.0 {
        numeric.sigma_min / numeric.sigma_max
    } else {
        0.0
    };
    let num = Numeric {
        full: numeric.full,
        iterations: numeric.iterations,
        mechanism: (!numeric.full).then(|| mechanism(built, &numeric.vector)),
        ratio,
        rows: numeric.rows,
        sigma_max: numeric.sigma_max,
        sigma_min: numeric.sigma_min,
        tolerance: RANK_TOLERANCE,
        unknowns: numeric.unknowns,
    };
    let agree = numeric.full == game.generically_full();
    let disagreement = match (numeric.full, game.generically_full()) {
        (false, true) => {
            "; they disagree: the graph is generically rigid but these positions are special (e.g. collinear edges), \
             so R loses rank only here"
        }
        (true, false) => {
            "; they disagree, which cannot happen in exact arithmetic (a specific rank never exceeds the generic \
             one): the numerical estimate or the tolerance is suspect"
        }
        _ => "",
    };
    let witness = witness::FullRank {
        agree: Some(agree),
        numeric: Some(num),
        pebble,
    };
    let n_detail = if numeric.unknowns == 0 {
        "no interior vertex: R has no columns".to_string()
    } else {
        format!(
            "σ_min/σ_max = {ratio:.3e} ({} tolerance {RANK_TOLERANCE:e}; sparse Cholesky of RᵀR + μI, {} inverse iterations)",
            if numeric.full { "above" } else { "at or below" },
            numeric.iterations
        )
    };
    let detail = format!(
        "rank R {} 2n numerically: {n_detail}; {generic}{disagreement}",
        if numeric.full { "=" } else { "<" }
    );
    if numeric.full {
        holds(witness, detail)
    } else {
        fails(witness, detail)
    }
}

/// The vertices that move most in the near-mechanism `x`.
fn mechanism(built: &Built, x: &[f64]) -> Vec<MechanismMotion> {
    let b = &built.boundary;
    let mut moves: Vec<(usize, f64)> = b
        .interior
        .iter()
        .enumerate()
        .map(|(k, &i)| (i, (x[2 * k].powi(2) + x[2 * k + 1].powi(2)).sqrt()))
        .collect();
    moves.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    moves.truncate(LIST_LIMIT);
    moves
        .into_iter()
        .map(|(vertex, motion)| MechanismMotion { motion, vertex })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn helpers() {
        let mut v = vec![3.0, 4.0];
        assert_eq!(normalize(&mut v), 5.0);
        assert!((norm(&v) - 1.0).abs() < 1e-15);
    }
}

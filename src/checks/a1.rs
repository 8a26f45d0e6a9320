//! A1: the unconstrained minimizer shortens some edge, and the constraint set is not empty.

use crate::checks::witness::{self, Witness};
use crate::checks::Check;
use crate::model::problem::Problem;
use crate::model::scene::Scene;
use crate::solver::normal::Factorizer;
use crate::solver::types::{kkt_residuals, Status};
use crate::solver::{clarabel, direct, ipm};

/// `a1_unconstrained_infeasible`, the first half of A1: the minimizer without the constraints
/// shortens some edge. Witness (either way): the most shortened edge and its elongation.
///
/// # Runtime
/// One sparse Cholesky factorization of `RᵀR` (faer), `O(E)` otherwise.
pub fn a1_unconstrained(problem: &Problem) -> Check {
    a1_unconstrained_with(problem, &mut Factorizer::new(problem))
}

/// [`a1_unconstrained`] with a factorizer of `problem`'s pattern (its symbolic analysis shared
/// with the other checks that factor `RᵀR`, [`crate::checks::hypotheses`]).
pub(crate) fn a1_unconstrained_with(problem: &Problem, factorizer: &mut Factorizer) -> Check {
    let solution = direct::solve_with(problem, factorizer);
    if solution.status != Status::Optimal {
        return Check {
            holds: None,
            witness: Witness::None,
            detail: format!(
                "the unconstrained minimizer is not unique: {}",
                solution.detail
            ),
        };
    }
    let (row, min) =
        solution
            .theta
            .iter()
            .enumerate()
            .fold((usize::MAX, f64::INFINITY), |(r, m), (k, &t)| {
                if t < m {
                    (k, t)
                } else {
                    (r, m)
                }
            });
    if row == usize::MAX {
        return Check {
            holds: Some(false),
            witness: Witness::None,
            detail: "no edge has an interior end".into(),
        };
    }
    let e = problem.rows[row].edge;
    let theta = min * problem.scale;
    Check {
        holds: Some(min < 0.0),
        witness: witness::A1Unconstrained {
            edge: e,
            elongation: theta,
        }
        .into(),
        detail: format!(
            "the unconstrained minimizer's most shortened edge is {e} with elongation {theta:.3e}{}",
            if min < 0.0 { " < 0" } else { " >= 0: the constraints are inactive" }
        ),
    }
}

/// Interior-point iterations [`a1_feasible`] gives granet's interior point to find a point of
/// the constraint set before it asks clarabel.
pub const FEASIBLE_ITERATIONS: u32 = 30;

/// `a1_feasible`, the second half of A1: the constraint set `R z + a >= 0` is not empty.
/// Witnessed by a point `z` of the set to the scene's tolerance, which granet's interior point
/// on the zero-objective problem finds in its first iterations ([`crate::solver::ipm::feasible_point`]);
/// when it does not within [`FEASIBLE_ITERATIONS`], clarabel decides on the same problem, and a
/// `false` carries the edges of clarabel's certificate of infeasibility.
///
/// # Runtime
/// A few numeric Cholesky factorizations of a matrix with the pattern of `RᵀR` (faer, one
/// symbolic analysis); else those and one clarabel solve.
pub fn a1_feasible(problem: &Problem, scene: &Scene) -> Check {
    a1_feasible_with(problem, scene, &mut Factorizer::new(problem))
}

/// [`a1_feasible`] with a factorizer of `problem`'s pattern (the feasibility problem has the
/// same rows, so the same pattern).
pub(crate) fn a1_feasible_with(
    problem: &Problem,
    scene: &Scene,
    factorizer: &mut Factorizer,
) -> Check {
    let mut settings = scene.solve.clone();
    settings.exact = false;
    let feasibility = problem.without_objective();
    let found = ipm::feasible_point(
        &feasibility,
        settings.tolerance,
        FEASIBLE_ITERATIONS.min(settings.max_iter),
        factorizer,
    );
    let interior = match found {
        Some((z, iterations)) => {
            let theta = feasibility.theta(&z);
            let violation = kkt_residuals(&feasibility, &theta, &vec![0.0; theta.len()]);
            return Check {
                holds: Some(true),
                witness: Witness::None,
                detail: format!(
                    "a feasible point exists (granet's interior point, {iterations} iterations; most negative elongation {:.1e} of the wall-motion scale)",
                    violation.primal
                ),
            };
        }
        None => format!(
            "no point of the constraint set in {} iterations",
            FEASIBLE_ITERATIONS.min(settings.max_iter)
        ),
    };
    // Clarabel's factorization needs the memory.
    factorizer.release_numeric();
    let solution = clarabel::solve(
        &feasibility,
        &crate::solver::Settings::from_scene(&settings),
    );
    match solution.status {
        Status::Optimal => Check {
            holds: Some(true),
            witness: Witness::None,
            detail: format!(
                "a feasible point exists (clarabel {}, most negative elongation {:.1e} of the wall-motion scale; granet's interior point: {interior})",
                solution.detail, solution.kkt.primal
            ),
        },
        Status::Infeasible => Check {
            holds: Some(false),
            witness: witness::A1Feasible {
                farkas_edges: farkas_support(problem, &solution.lambda),
            }
            .into(),
            detail: "clarabel found a certificate of infeasibility: y >= 0 with Rᵀy = 0, aᵀy < 0; \
                     the witness lists the edges where y is largest"
                .into(),
        },
        _ => Check {
            holds: None,
            witness: Witness::None,
            detail: format!(
                "the feasibility solve did not finish: {} (granet's interior point: {interior})",
                solution.detail
            ),
        },
    }
}

/// The witness of an infeasible A1 lists the edges whose Farkas multiplier `y_e` exceeds this
/// fraction of the largest (the rest is interior-point residue).
pub const FARKAS_SUPPORT: f64 = 1e-6;

/// The edges of the rows that carry a Farkas certificate `y`, largest multiplier first (20 at
/// most): the contacts that prove the constraint set empty.
pub fn farkas_support(problem: &Problem, y: &[f64]) -> Vec<usize> {
    let max = y.iter().copied().fold(0.0, f64::max);
    let mut rows: Vec<usize> = (0..y.len())
        .filter(|&r| y[r] > FARKAS_SUPPORT * max)
        .collect();
    rows.sort_by(|&a, &b| y[b].total_cmp(&y[a]));
    rows.truncate(20);
    rows.into_iter().map(|r| problem.rows[r].edge).collect()
}

/// A Farkas certificate `y` (on the rows) checked: `y >= 0`, `Rᵀy = 0`, `ãᵀy < 0` prove that
/// no `z` has `R z + ã >= 0`, since `yᵀ(R z + ã) = ãᵀy < 0` for every `z`. Returns the relative
/// residual `|Rᵀy⁺|_∞ / |ãᵀy⁺|` (`y⁺` the positive part, normalized to `|y⁺|_∞ = 1`) when
/// `ãᵀy⁺ < 0`, and `None` when `y` is no certificate at all.
///
/// The certificate is accepted (by [`farkas_holds`]) when that residual is at most
/// [`FARKAS_TOLERANCE`]: then `yᵀ(Rz + ã) < 0` for every `z` with
/// `|z|_∞ < 1 / (n_z · FARKAS_TOLERANCE)` (in wall-motion scales), far beyond any motion
/// that the wall scale can produce.
///
/// # Runtime
/// `O(E)`.
pub fn farkas_residual(problem: &Problem, y: &[f64]) -> Option<f64> {
    let max = y.iter().copied().fold(0.0f64, f64::max);
    // `max` is NaN-free here (fold with f64::max drops NaN); `<= 0` catches an all-zero y.
    if max <= 0.0 || y.len() != problem.rows.len() {
        return None;
    }
    let yp: Vec<f64> = y.iter().map(|&v| v.max(0.0) / max).collect();
    let gap: f64 = yp.iter().zip(&problem.a_scaled).map(|(y, a)| y * a).sum();
    if gap.is_nan() || gap >= 0.0 {
        return None;
    }
    let rt = problem.rt_mul(&yp);
    let residual = rt.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    Some(residual / -gap)
}

/// [`farkas_residual`] at most this: the certificate proves infeasibility.
pub const FARKAS_TOLERANCE: f64 = 1e-6;

/// Whether `y` is a Farkas certificate of an empty constraint set ([`farkas_residual`]).
pub fn farkas_holds(problem: &Problem, y: &[f64]) -> bool {
    farkas_residual(problem, y).is_some_and(|r| r <= FARKAS_TOLERANCE)
}

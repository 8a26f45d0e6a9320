//! A1: the unconstrained minimizer shortens some edge, and the constraint set is not empty.

use serde_json::json;

use crate::output::Check;
use crate::problem::Problem;
use crate::scene::Scene;
use crate::solve::{self, Status};

/// `a1_unconstrained_infeasible`, the first half of A1: the minimizer without the constraints
/// shortens some edge. Witness (either way): the most shortened edge and its elongation.
///
/// # Runtime
/// One sparse Cholesky factorization of `RᵀR` (faer), `O(E)` otherwise.
pub fn a1_unconstrained(problem: &Problem) -> Check {
    let solution = solve::solve_unconstrained(problem);
    if solution.status != Status::Optimal {
        return Check {
            holds: None,
            witness: serde_json::Value::Null,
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
            witness: serde_json::Value::Null,
            detail: "no edge has an interior end".into(),
        };
    }
    let e = problem.rows[row].edge;
    let theta = min * problem.scale;
    Check {
        holds: Some(min < 0.0),
        witness: json!({"edge": e, "elongation": theta}),
        detail: format!(
            "the unconstrained minimizer's most shortened edge is {e} with elongation {theta:.3e}{}",
            if min < 0.0 { " < 0" } else { " >= 0: the constraints are inactive" }
        ),
    }
}

/// `a1_feasible`, the second half of A1: the constraint set `R z + a >= 0` is not empty,
/// decided by clarabel on the zero-objective problem; a `false` carries the edges of clarabel's
/// certificate of infeasibility.
///
/// # Runtime
/// One interior-point solve (clarabel, sparse).
pub fn a1_feasible(problem: &Problem, scene: &Scene) -> Check {
    let mut settings = scene.solve.clone();
    settings.exact = false;
    // Zero objective: a pure feasibility problem.
    let feasibility = Problem {
        kappa: 0.0,
        delta_scaled: vec![0.0; problem.rows.len()],
        ..problem.clone()
    };
    let solution = solve::solve_qp(&feasibility, &settings);
    match solution.status {
        Status::Optimal => Check {
            holds: Some(true),
            witness: serde_json::Value::Null,
            detail: format!(
                "a feasible point exists (clarabel {}, most negative elongation {:.1e} of the wall-motion scale)",
                solution.detail, solution.kkt.primal
            ),
        },
        Status::Infeasible => Check {
            holds: Some(false),
            witness: json!({"farkas_edges": farkas_support(problem, &solution.lambda)}),
            detail: "clarabel found a certificate of infeasibility: y >= 0 with Rᵀy = 0, aᵀy < 0; \
                     the witness lists the edges where y is largest"
                .into(),
        },
        _ => Check {
            holds: None,
            witness: serde_json::Value::Null,
            detail: format!("the feasibility solve did not finish: {}", solution.detail),
        },
    }
}

/// The witness of an infeasible A1 lists the edges whose Farkas multiplier `y_e` exceeds this
/// fraction of the largest (the rest is interior-point residue).
pub const FARKAS_SUPPORT: f64 = 1e-6;

fn farkas_support(problem: &Problem, y: &[f64]) -> Vec<usize> {
    let max = y.iter().copied().fold(0.0, f64::max);
    let mut rows: Vec<usize> = (0..y.len())
        .filter(|&r| y[r] > FARKAS_SUPPORT * max)
        .collect();
    rows.sort_by(|&a, &b| y[b].total_cmp(&y[a]));
    rows.truncate(20);
    rows.into_iter().map(|r| problem.rows[r].edge).collect()
}

//! The hypotheses of the paper, each decided with evidence (stage `checks`).
//!
//! Every entry is a [`Check`]: `holds` true with a certificate where one exists, false with a
//! witness, or null with the reason it is undecided.

use std::collections::BTreeMap;

use serde_json::json;

use crate::output::Check;
use crate::pipeline::Built;
use crate::problem::Problem;
use crate::scene::{Effects, Scene};
use crate::solve::{self, Status};

/// Runs every check the scene's geometry allows and returns them by name.
pub fn hypotheses(built: &Built, scene: &Scene) -> BTreeMap<String, Check> {
    let mut out = BTreeMap::new();
    // A1 is about the pre-stressed problem, whatever [effects] says for the run.
    let effects = Effects {
        impenetrability: true,
        prestress: true,
    };
    let problem = Problem::assemble(
        &built.packing,
        &built.graph,
        &built.boundary,
        &built.delta,
        &scene.model,
        &effects,
    );
    out.insert("a1_unconstrained_infeasible".into(), a1_unconstrained(&problem));
    out.insert("a1_feasible".into(), a1_feasible(&problem, scene));
    out
}

/// A1, first half: the unconstrained minimizer shortens some edge.
fn a1_unconstrained(problem: &Problem) -> Check {
    let solution = solve::solve_unconstrained(problem);
    if solution.status != Status::Optimal {
        return Check {
            holds: None,
            witness: serde_json::Value::Null,
            detail: format!("the unconstrained minimizer is not unique: {}", solution.detail),
        };
    }
    let (row, min) = solution
        .theta
        .iter()
        .enumerate()
        .fold((usize::MAX, f64::INFINITY), |(r, m), (k, &t)| if t < m { (k, t) } else { (r, m) });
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

/// A1, second half: the constraint set `R z + a >= 0` is not empty.
fn a1_feasible(problem: &Problem, scene: &Scene) -> Check {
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

fn farkas_support(problem: &Problem, y: &[f64]) -> Vec<usize> {
    let max = y.iter().copied().fold(0.0, f64::max);
    let mut rows: Vec<usize> = (0..y.len()).filter(|&r| y[r] > 1e-6 * max).collect();
    rows.sort_by(|&a, &b| y[b].total_cmp(&y[a]));
    rows.truncate(20);
    rows.into_iter().map(|r| problem.rows[r].edge).collect()
}

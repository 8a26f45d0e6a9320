//! The unconstrained spring network (`[effects] impenetrability = false`): one sparse Cholesky
//! solve of `RᵀR z̃ = Rᵀ(δ̃/κ - ã)`.

use super::normal::Factorizer;
use super::types::{kkt_residuals, Kkt, Method, Phase, PhaseEnd, PhaseKind, Solution, Status};
use crate::model::problem::Problem;

/// Solves the unconstrained spring network `RᵀR z̃ = Rᵀ(δ̃/κ - ã)` with one sparse Cholesky
/// factorization (faer).
///
/// Fails (status `solver_failed`) when `RᵀR` is not positive definite, i.e. when the network is
/// not rigid (rank `R < 2n`).
///
/// # Runtime
/// One sparse Cholesky factorization of a `2n × 2n` matrix with `O(E)` entries.
pub fn solve(problem: &Problem) -> Solution {
    solve_with(problem, &mut Factorizer::new(problem))
}

/// [`solve`] with a factorizer of `problem`'s pattern (its symbolic analysis
/// shared with other solves).
pub fn solve_with(problem: &Problem, factorizer: &mut Factorizer) -> Solution {
    if problem.rows.is_empty() {
        return nothing_to_solve(problem, Method::Cholesky);
    }
    let nz = problem.unknowns();
    let m = problem.rows.len();
    let rhs_rows: Vec<f64> = problem
        .delta_scaled
        .iter()
        .zip(&problem.a_scaled)
        .map(|(d, a)| d / problem.kappa - a)
        .collect();
    let rhs = problem.rt_mul(&rhs_rows);
    let started = std::time::Instant::now();
    let result = normal_solve_with(problem, &rhs, factorizer);
    let (status, end, detail, z) = match result {
        Ok(z) => (Status::Optimal, PhaseEnd::Done, "Cholesky".to_string(), z),
        Err(message) => (
            Status::SolverFailed,
            PhaseEnd::Failed,
            message,
            vec![0.0; nz],
        ),
    };
    let theta = problem.theta(&z);
    let lambda = vec![0.0; m];
    // Without constraints only stationarity is a residual.
    let mut kkt = kkt_residuals(problem, &theta, &lambda);
    kkt.primal = 0.0;
    kkt.complementarity = 0.0;
    Solution {
        status,
        method: Method::Cholesky,
        form: None,
        detail,
        iterations: 1,
        z,
        theta,
        lambda,
        kkt,
        certificate: None,
        solid: None,
        tolerance: 0.0,
        phases: vec![Phase {
            kind: PhaseKind::Cholesky,
            end,
            iterations: 1,
            factorizations: 1,
            seconds: started.elapsed().as_secs_f64(),
            gap: None,
            epsilon: None,
        }],
    }
}

/// The answer when no edge has an interior end: every displacement is prescribed or, for
/// particles without contacts, zero (not unique; the pipeline says so).
pub(crate) fn nothing_to_solve(problem: &Problem, method: Method) -> Solution {
    Solution {
        status: Status::Optimal,
        method,
        form: None,
        detail: "nothing to solve: no contact has an interior end".into(),
        iterations: 0,
        z: vec![0.0; problem.unknowns()],
        theta: Vec::new(),
        lambda: Vec::new(),
        kkt: Kkt::default(),
        certificate: None,
        solid: Some(Vec::new()),
        tolerance: 0.0,
        phases: Vec::new(),
    }
}

/// Solves `RᵀR x = rhs` with a sparse Cholesky factorization.
pub fn normal_solve(problem: &Problem, rhs: &[f64]) -> Result<Vec<f64>, String> {
    normal_solve_with(problem, rhs, &mut Factorizer::new(problem))
}

/// [`normal_solve`] with a factorizer of `problem`'s pattern.
fn normal_solve_with(
    problem: &Problem,
    rhs: &[f64],
    factorizer: &mut Factorizer,
) -> Result<Vec<f64>, String> {
    let nz = problem.unknowns();
    if nz == 0 {
        return Ok(Vec::new());
    }
    let factor = factorizer
        .factor_shifted(&vec![1.0; problem.rows.len()], 0.0)
        .map_err(|_| {
            "RᵀR is not positive definite: the network is not rigid (rank R < 2n), \
             so the unconstrained minimizer is not unique"
                .to_string()
        })?;
    let x = factor.solve(rhs);
    factorizer.recycle(factor);
    if x.iter().any(|v| !v.is_finite()) {
        return Err("the Cholesky solve of RᵀR produced non-finite values".into());
    }
    Ok(x)
}

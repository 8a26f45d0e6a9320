//! The exact mode: identify the active set, solve on it to rounding, and verify a KKT
//! certificate (`[solve] exact = true`).
//!
//! Starting from an interior-point solution `(θ̂, λ̂)`, a guess `A` of the active set is refined
//! by a primal-dual active-set iteration. For a given `A` the equality-constrained problem
//!
//! ```text
//! min 1/2 κ |θ̃|² - δ̃·θ̃   s.t.   θ̃ = R z̃ + ã,  θ̃_A = 0
//! ```
//!
//! is solved by the method of multipliers: `(κRᵀR + ρR_AᵀR_A) z = Rᵀδ̃ - κRᵀã - R_Aᵀ(y + ρã_A)`,
//! `y ← y + ρ(R_A z + ã_A)`, started at `y = -λ̂_A`. The active rows are usually dependent
//! (rigid clusters give more active contacts than unknowns), so the multiplier is not unique;
//! the method of multipliers converges to the one nearest `λ̂` (its updates lie in the range of
//! `R_A`), which is non-negative whenever `λ̂` is close to a non-negative multiplier. The matrix
//! has the pattern of `RᵀR` for every `A`, so the symbolic Cholesky factorization (faer) is
//! done once per contact network and only the numeric one per active set.
//!
//! The answer is *verified* when `|θ̃_A| <= ε`, `θ̃_I >= -ε`, `λ_A >= -ε` and the
//! stationarity residual `|Rᵀ(κθ̃ - δ̃ - λ)|_∞ <= ε` (relative, `ε = 1e-12`), complementarity
//! holding by construction. Otherwise `A` gains the violated inactive rows and loses the rows with
//! negative multipliers; a repeated set (a cycle) or the iteration cap ends the attempt, and the
//! caller falls back to a tighter interior-point solve.

use std::collections::HashSet;

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{SparseColMat, Triplet};
use faer::Side;
use serde::{Deserialize, Serialize};

use crate::problem::Problem;
use crate::solve::{kkt_residuals, Solution};

/// Relative tolerance of the verification.
pub const VERIFY_TOLERANCE: f64 = 1e-12;

/// Active-set iterations before giving up.
pub const MAX_ACTIVE_SET_ITERATIONS: usize = 12;

/// Multiplier updates per active set.
const MAX_MULTIPLIER_UPDATES: usize = 30;

/// The checked KKT certificate of an exact solve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Certificate {
    /// Whether every condition below holds within [`VERIFY_TOLERANCE`].
    pub verified: bool,
    /// Number of active rows `|A|`.
    pub active: usize,
    /// Number of unknowns `2n` (so `active / unknowns` shows the degeneracy).
    pub unknowns: usize,
    /// Active-set iterations.
    pub iterations: usize,
    /// Numeric Cholesky factorizations (the symbolic one is done once).
    pub factorizations: usize,
    /// `max(|θ̃_A|_∞, max(-θ̃_I))`, relative to the wall-motion scale.
    pub primal: f64,
    /// `max(|Rᵀ(κθ̃ - δ̃ - λ)|_∞, max(-λ_A))`, relative to the largest term.
    pub dual: f64,
    /// `max_e |θ̃_e λ_e|`, relative.
    pub complementarity: f64,
    /// How the attempt ended.
    pub detail: String,
}

/// A factorization of `κRᵀR + ρR_AᵀR_A` whose symbolic part is shared across active sets.
struct Factorizer {
    symbolic: Option<SymbolicLlt<usize>>,
    count: usize,
}

impl Factorizer {
    fn factor(&mut self, problem: &Problem, weights: &[f64]) -> Result<Llt<usize, f64>, String> {
        let nz = problem.unknowns();
        let triplets: Vec<Triplet<usize, usize, f64>> = problem
            .weighted_normal_triplets(weights, false)
            .into_iter()
            .map(|(i, j, v)| Triplet::new(i, j, v))
            .collect();
        let m = SparseColMat::<usize, f64>::try_new_from_triplets(nz, nz, &triplets)
            .map_err(|e| format!("cannot assemble the normal matrix: {e:?}"))?;
        let symbolic = match &self.symbolic {
            Some(s) => s.clone(),
            None => {
                let s = SymbolicLlt::try_new(m.symbolic(), Side::Lower)
                    .map_err(|e| format!("symbolic Cholesky failed: {e:?}"))?;
                self.symbolic = Some(s.clone());
                s
            }
        };
        self.count += 1;
        Llt::try_new_with_symbolic(symbolic, m.as_ref(), Side::Lower)
            .map_err(|_| "the normal matrix is not positive definite: rank R < 2n".to_string())
    }
}

fn solve_with(llt: &Llt<usize, f64>, rhs: &[f64]) -> Vec<f64> {
    let b = faer::Col::<f64>::from_fn(rhs.len(), |i| rhs[i]);
    let x = llt.solve(&b);
    (0..rhs.len()).map(|i| x[i]).collect()
}

fn inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// What one active set gives.
struct Attempt {
    z: Vec<f64>,
    theta: Vec<f64>,
    lambda: Vec<f64>,
    primal: f64,
    dual: f64,
    negative: Vec<usize>,
    violated: Vec<usize>,
}

/// Solves the problem on active set `active` (a mask over the rows), multipliers seeded by
/// `seed`.
fn solve_on(
    problem: &Problem,
    factorizer: &mut Factorizer,
    active: &[bool],
    seed: &[f64],
) -> Result<Attempt, String> {
    let m = problem.rows.len();
    let kappa = problem.kappa;
    let rho = kappa.max(1.0);
    let weights: Vec<f64> = active
        .iter()
        .map(|&a| if a { kappa + rho } else { kappa })
        .collect();
    let llt = factorizer.factor(problem, &weights)?;
    // y = -λ on the active rows.
    let mut y: Vec<f64> = (0..m)
        .map(|r| if active[r] { -seed[r].max(0.0) } else { 0.0 })
        .collect();
    let base: Vec<f64> = (0..m)
        .map(|r| problem.delta_scaled[r] - kappa * problem.a_scaled[r])
        .collect();
    let mut z = vec![0.0; problem.unknowns()];
    let mut theta = problem.a_scaled.clone();
    let mut last = f64::INFINITY;
    for _ in 0..MAX_MULTIPLIER_UPDATES {
        let rows: Vec<f64> = (0..m)
            .map(|r| {
                if active[r] {
                    base[r] - y[r] - rho * problem.a_scaled[r]
                } else {
                    base[r]
                }
            })
            .collect();
        z = solve_with(&llt, &problem.rt_mul(&rows));
        theta = problem.theta(&z);
        let mut violation = 0.0f64;
        for r in 0..m {
            if active[r] {
                y[r] += rho * theta[r];
                violation = violation.max(theta[r].abs());
            }
        }
        // Converged, or no longer improving (an inconsistent active set).
        if violation <= 0.1 * VERIFY_TOLERANCE || violation > 0.9 * last {
            break;
        }
        last = violation;
    }
    let lambda: Vec<f64> = (0..m)
        .map(|r| if active[r] { -y[r] } else { 0.0 })
        .collect();
    // Residuals of the candidate.
    let mut primal = 0.0f64;
    let mut violated = Vec::new();
    for r in 0..m {
        if active[r] {
            primal = primal.max(theta[r].abs());
        } else if theta[r] < 0.0 {
            primal = primal.max(-theta[r]);
            if theta[r] < -VERIFY_TOLERANCE {
                violated.push(r);
            }
        }
    }
    // Stationarity and the sign of λ, relative to the largest term (as for any solution).
    let dual = kkt_residuals(problem, &theta, &lambda).dual;
    let term = 1.0f64
        .max(kappa * inf(&theta))
        .max(inf(&problem.delta_scaled))
        .max(inf(&lambda));
    let negative: Vec<usize> = (0..m)
        .filter(|&r| active[r] && lambda[r] < -VERIFY_TOLERANCE * term)
        .collect();
    Ok(Attempt {
        z,
        theta,
        lambda,
        primal,
        dual,
        negative,
        violated,
    })
}

/// Refines an interior-point solution to a verified active-set solution. Returns the refined
/// solution and its certificate; when verification fails the input solution is returned with
/// an unverified certificate that says why.
///
/// # Runtime
/// One symbolic and, per active-set iteration, one numeric sparse Cholesky factorization of a
/// `2n × 2n` matrix with the pattern of `RᵀR`, and a few triangular solves.
pub fn refine(problem: &Problem, seed: &Solution) -> (Solution, Certificate) {
    let m = problem.rows.len();
    let unknowns = problem.unknowns();
    let degenerate = seed.kkt.complementarity.max(1e-16).sqrt();
    // The seed's active set, generous: every row not clearly open (θ̂ within ten times its
    // multiplier or the degenerate level). Rows that should open show negative multipliers
    // and leave.
    let mut active: Vec<bool> = (0..m)
        .map(|r| seed.theta[r] <= 10.0 * seed.lambda[r].max(0.0).max(degenerate))
        .collect();
    let mut seen: HashSet<Vec<bool>> = HashSet::new();
    let mut factorizer = Factorizer {
        symbolic: None,
        count: 0,
    };
    let mut multipliers = seed.lambda.clone();
    let mut detail = String::from("iteration cap reached");
    let mut best: Option<Attempt> = None;
    let mut iterations = 0;
    for _ in 0..MAX_ACTIVE_SET_ITERATIONS {
        iterations += 1;
        if !seen.insert(active.clone()) {
            detail = "the active-set iteration cycled".into();
            break;
        }
        let attempt = match solve_on(problem, &mut factorizer, &active, &multipliers) {
            Ok(a) => a,
            Err(e) => {
                detail = e;
                break;
            }
        };
        if attempt.primal <= VERIFY_TOLERANCE && attempt.dual <= VERIFY_TOLERANCE {
            best = Some(attempt);
            detail = "verified".into();
            break;
        }
        for &r in &attempt.violated {
            active[r] = true;
        }
        for &r in &attempt.negative {
            active[r] = false;
        }
        multipliers = attempt.lambda.clone();
        for &r in &attempt.violated {
            multipliers[r] = seed.lambda[r].max(0.0);
        }
        if attempt.violated.is_empty() && attempt.negative.is_empty() {
            // The multiplier updates stalled: no point satisfies θ_A = 0, so some active row
            // must open. Continued, the updates would drive λ_r down at rate ρθ_r on the rows
            // with θ_r > 0; open those that would reach zero first (smallest λ_r/θ_r).
            let ratio = |r: usize| attempt.lambda[r].max(0.0) / attempt.theta[r];
            let open: Vec<usize> = (0..m)
                .filter(|&r| active[r] && attempt.theta[r] > VERIFY_TOLERANCE)
                .collect();
            let min = open.iter().map(|&r| ratio(r)).fold(f64::INFINITY, f64::min);
            if open.is_empty() {
                detail = format!(
                    "stalled with nothing to change, residuals primal {:.1e}, dual {:.1e}",
                    attempt.primal, attempt.dual
                );
                best = Some(attempt);
                break;
            }
            for &r in &open {
                if ratio(r) <= 4.0 * min {
                    active[r] = false;
                    multipliers[r] = 0.0;
                }
            }
        }
        best = Some(attempt);
    }
    let verified = detail == "verified";
    match best {
        Some(a) if verified => {
            let kkt = kkt_residuals(problem, &a.theta, &a.lambda);
            let certificate = Certificate {
                verified: true,
                active: active.iter().filter(|&&x| x).count(),
                unknowns,
                iterations,
                factorizations: factorizer.count,
                primal: a.primal,
                dual: a.dual,
                complementarity: kkt.complementarity,
                detail,
            };
            let solution = Solution {
                status: seed.status,
                solver: seed.solver,
                form: seed.form,
                detail: format!("{}, refined", seed.detail),
                iterations: seed.iterations,
                z: a.z,
                theta: a.theta,
                lambda: a.lambda,
                kkt,
                certificate: None,
            };
            (solution, certificate)
        }
        other => {
            let (primal, dual) = other.map_or((f64::NAN, f64::NAN), |a| (a.primal, a.dual));
            let certificate = Certificate {
                verified: false,
                active: active.iter().filter(|&&x| x).count(),
                unknowns,
                iterations,
                factorizations: factorizer.count,
                primal,
                dual,
                complementarity: f64::NAN,
                detail,
            };
            (seed.clone(), certificate)
        }
    }
}

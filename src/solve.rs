//! Solving the assembled problem: clarabel for the QP, one faer Cholesky for the unconstrained
//! spring network, and KKT residuals that granet computes itself from the returned point.
//!
//! # Reduced or lifted form
//! Both forms are built. The reduced form hands clarabel `P = κ RᵀR` (2n unknowns, `E` rows);
//! the lifted form adds `θ̃` as unknowns with `θ̃ - R z̃ = ã`, `θ̃ >= 0` and a diagonal `P`, so
//! that clarabel factors a KKT matrix as sparse as `R` itself. Measured on hex shear boxes at
//! tolerance 1e-8 on this 2-core machine (`/usr/bin/time granet run` with `form = ...`, and
//! `cargo bench --bench pipeline -- form`):
//!
//! | N | lifted | reduced |
//! |---|---|---|
//! | 256 | 0.021 s, 26 iterations | 0.032 s, 27 iterations |
//! | 10⁴ (qdldl, refinement off) | 5.7–7.7 s, 61 iterations | 11.8 s, 68 iterations |
//! | 10⁵ (faer, first 4 iterations) | 9.4 s | 39.1 s |
//!
//! The lifted form is the default; the reduced form is the fallback when the lifted one ends
//! with reduced accuracy.

use serde::Serialize;

use crate::normal::Factorizer;
use crate::problem::{csc_from_triplets, Problem};
use crate::scene::{QpForm, SolveSettings};

/// How a solve ended, as in the result JSON.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// A solution within tolerance.
    Optimal,
    /// The constraint set is empty (the walls cannot move this way without interpenetration).
    Infeasible,
    /// The solver stopped without a solution (iteration cap, numerical trouble).
    SolverFailed,
    /// Nothing was solved.
    NotSolved,
}

/// KKT residuals of a returned point, in the scaled units (relative to the data's scale).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Kkt {
    /// The most negative elongation, relative to the larger of the wall-motion scale and
    /// `|θ|_∞` (0 when all are >= 0).
    pub primal: f64,
    /// `|Rᵀ(κθ̃ - δ̃ - λ̃)|_∞` and the most negative multiplier, relative to the largest term.
    pub dual: f64,
    /// `max_e |θ̃_e λ̃_e|`, relative to `max(1, |θ̃|_∞) max(1, |λ̃|_∞)`.
    pub complementarity: f64,
}

/// A solution of the scaled problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// How it ended.
    pub status: Status,
    /// The solver: `"clarabel"` or `"cholesky"`.
    pub solver: &'static str,
    /// The form handed to clarabel (`None` for the unconstrained solve).
    pub form: Option<QpForm>,
    /// The solver's own status word.
    pub detail: String,
    /// Iterations (1 for the direct solve).
    pub iterations: u32,
    /// `z̃`, the scaled interior displacements.
    pub z: Vec<f64>,
    /// `θ̃ = R z̃ + ã` on the rows.
    pub theta: Vec<f64>,
    /// `λ̃ >= 0` on the rows (zero for the unconstrained solve).
    pub lambda: Vec<f64>,
    /// Residuals computed from `z̃` and `λ̃`.
    pub kkt: Kkt,
    /// The exact mode's certificate (absent for a plain interior-point or direct solve).
    pub certificate: Option<crate::exact::Certificate>,
}

/// `|v|_∞` (0 for an empty vector; NaN entries are dropped, so callers check finiteness).
pub(crate) fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// The scale of the stationarity residual `Rᵀ(κθ̃ − δ̃ − λ̃)`: the largest of its three terms
/// taken one by one, `max(1, |Rᵀκθ̃|_∞, |Rᵀδ̃|_∞, |Rᵀλ̃|_∞)`, as clarabel measures its dual
/// residual. Not `|λ̃|_∞`: when the active rows carry a self-stress with positive entries the
/// optimal multipliers are unbounded along it, an interior point's λ̃ drifts there, and a
/// residual relative to `|λ̃|_∞` then hides stationarity errors that move the displacements
/// (seen: a perfect lattice with uniform δ, rotated, off by 8e-4 of the wall scale at every
/// tolerance); `Rᵀλ̃` does not grow along a self-stress.
pub(crate) fn stationarity_scale(problem: &Problem, kt: &[f64], lambda: &[f64]) -> f64 {
    data_scale(problem, kt).max(inf_norm(&problem.rt_mul(lambda)))
}

/// [`stationarity_scale`] without its multiplier term, `max(1, |Rᵀκθ̃|_∞, |Rᵀδ̃|_∞)`: a lower
/// bound of it for any λ̃ (the exact mode's multiplier refines against it before λ̃ is known).
pub(crate) fn data_scale(problem: &Problem, kt: &[f64]) -> f64 {
    1.0f64
        .max(inf_norm(&problem.rt_mul(kt)))
        .max(inf_norm(&problem.rt_mul(&problem.delta_scaled)))
}

/// Computes the KKT residuals of `(θ̃, λ̃)`.
pub fn kkt_residuals(problem: &Problem, theta: &[f64], lambda: &[f64]) -> Kkt {
    // `f64::max` drops NaN: a point with a non-finite entry must not read as a solution.
    if !theta.iter().chain(lambda).all(|v| v.is_finite()) {
        return Kkt {
            primal: f64::INFINITY,
            dual: f64::INFINITY,
            complementarity: f64::INFINITY,
        };
    }
    let inf = inf_norm;
    let primal = theta.iter().fold(0.0f64, |m, &t| m.max(-t));
    let kt: Vec<f64> = theta.iter().map(|t| problem.kappa * t).collect();
    let w: Vec<f64> = (0..theta.len())
        .map(|r| kt[r] - problem.delta_scaled[r] - lambda[r])
        .collect();
    let stationarity = inf(&problem.rt_mul(&w));
    let term = stationarity_scale(problem, &kt, lambda);
    let negative = lambda.iter().fold(0.0f64, |m, &l| m.max(-l));
    let comp = theta
        .iter()
        .zip(lambda)
        .fold(0.0f64, |m, (t, l)| m.max((t * l).abs()));
    Kkt {
        // Relative to the size of the elongations themselves (θ = Rz + a is computed from z of
        // that size; a near-mechanism can make |θ̃|_∞ ≫ 1), like complementarity.
        primal: primal / 1.0f64.max(inf(theta)),
        dual: (stationarity / term).max(negative / term),
        complementarity: comp / (1.0f64.max(inf(theta)) * 1.0f64.max(inf(lambda))),
    }
}

/// Solves the QP with granet's interior point on the normal equations ([`crate::ipm`]) to the
/// tolerance of `settings` (primal, dual and gap, relative), iteration cap `max_iter`. When the
/// default start jams (a stall with no progress far above the rounding, on nearly linear
/// programs), it runs once more from the start at [`crate::ipm::RESCALED_START`], as the exact
/// mode does; the iterations of both runs count against `max_iter`.
///
/// # Runtime
/// One numeric Cholesky factorization of a `2n × 2n` matrix with the pattern of `RᵀR` per
/// iteration, the symbolic one once.
pub fn solve_ipm(problem: &Problem, settings: &SolveSettings) -> Solution {
    solve_ipm_beyond_the_cap(problem, settings, 0)
}

/// [`solve_ipm`], and when the run stops at the cap still making progress
/// ([`crate::ipm::IpmOutcome::capped`]), resumed from its last iterate for up to `extra` more
/// iterations: `solver = "auto"` gives its interior point the iterations clarabel would
/// otherwise get. At N = 10⁶ the interior point converges in 214 iterations on the hex box of
/// `examples/scenes/shear-box-1000.toml` (`solver = "ipm"`, `max_iter = 400`: 49 min, 4.8 GB,
/// a CI run beside it), and `auto` used to stop it at 200 and start clarabel from scratch, at
/// about three times the cost of an iteration.
pub(crate) fn solve_ipm_beyond_the_cap(
    problem: &Problem,
    settings: &SolveSettings,
    extra: u32,
) -> Solution {
    let mut factorizer = crate::normal::Factorizer::new(problem);
    let mut point = crate::ipm::Iterate::start(problem);
    let run = |point: &mut crate::ipm::Iterate, cap, factorizer: &mut _| {
        crate::ipm::solve(problem, point, settings.tolerance, cap, factorizer)
    };
    let mut out = run(&mut point, settings.max_iter, &mut factorizer);
    if out.jammed && out.iterations < settings.max_iter {
        let mut again = crate::ipm::Iterate::start_scaled(problem, crate::ipm::RESCALED_START);
        let second = run(
            &mut again,
            settings.max_iter - out.iterations,
            &mut factorizer,
        );
        let first_detail = std::mem::take(&mut out.detail);
        out = crate::ipm::IpmOutcome {
            iterations: out.iterations + second.iterations,
            detail: format!(
                "from the rescaled start: {} (the default start: {first_detail})",
                second.detail
            ),
            ..second
        };
        point = again;
    }
    if out.capped && extra > 0 {
        // Resume from the last iterate (`point` holds the nearest one when they differ).
        if let Some(last) = out.last.take() {
            point = last;
        }
        let more = run(&mut point, extra, &mut factorizer);
        let first_detail = std::mem::take(&mut out.detail);
        out = crate::ipm::IpmOutcome {
            iterations: out.iterations + more.iterations,
            detail: format!(
                "{} (resumed after {}: {first_detail})",
                more.detail, out.iterations
            ),
            ..more
        };
    }
    let theta = problem.theta(&point.z);
    let kkt = kkt_residuals(problem, &theta, &point.lambda);
    // Diverging iterates suggest an empty constraint set but certify nothing: clarabel's
    // infeasibility certificate is the one that says `infeasible`.
    let status = if out.converged {
        Status::Optimal
    } else {
        Status::SolverFailed
    };
    Solution {
        status,
        solver: "ipm",
        form: None,
        detail: out.detail,
        iterations: out.iterations,
        z: point.z,
        theta,
        lambda: point.lambda,
        kkt,
        certificate: None,
    }
}

/// Solves the QP with clarabel in the form of `settings`; when clarabel ends with reduced
/// accuracy (`AlmostSolved`) or fails, the other form is tried and the better answer kept (seen:
/// the lifted form at tolerance 1e-12 stopping `AlmostSolved` with an elongation off by 5e-2
/// of the wall scale on a scene the reduced form solves).
///
/// # Runtime
/// One sparse LDLᵀ factorization per interior-point iteration (typically 20–90 here).
pub fn solve_qp(problem: &Problem, settings: &SolveSettings) -> Solution {
    if problem.rows.is_empty() {
        return nothing_to_solve(problem, "clarabel");
    }
    let first = solve_form(problem, settings, settings.form);
    if first.detail == "Solved" || first.status == Status::Infeasible {
        return first;
    }
    let other = match settings.form {
        QpForm::Lifted => QpForm::Reduced,
        QpForm::Reduced => QpForm::Lifted,
    };
    let second = solve_form(problem, settings, other);
    let worst = |s: &Solution| s.kkt.primal.max(s.kkt.dual).max(s.kkt.complementarity);
    let rank = |s: &Solution| match (s.detail.as_str(), s.status) {
        ("Solved", _) => 0,
        (_, Status::Optimal) => 1,
        _ => 2,
    };
    let iterations = first.iterations + second.iterations;
    let (mut best, other_detail) =
        if (rank(&second), worst(&second)) < (rank(&first), worst(&first)) {
            (second, first.detail.clone())
        } else {
            let d = second.detail.clone();
            (first, d)
        };
    best.iterations = iterations;
    best.detail = format!("{} (the other form ended {other_detail})", best.detail);
    best
}

/// A writer that hands each complete line written to it to the log at debug level, prefixed
/// `clarabel: ` (blank lines dropped), and what is left unterminated when it is dropped.
#[derive(Default)]
struct LogLines {
    pending: Vec<u8>,
}

impl LogLines {
    fn emit(line: &[u8]) {
        let line = String::from_utf8_lossy(line);
        let line = line.trim_end();
        if !line.is_empty() {
            log::debug!("clarabel: {line}");
        }
    }
}

impl std::io::Write for LogLines {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.pending.extend_from_slice(buf);
        while let Some(end) = self.pending.iter().position(|&b| b == b'\n') {
            Self::emit(&self.pending[..end]);
            self.pending.drain(..=end);
        }
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl Drop for LogLines {
    fn drop(&mut self) {
        Self::emit(&self.pending);
    }
}

fn solve_form(problem: &Problem, settings: &SolveSettings, form: QpForm) -> Solution {
    use clarabel::solver::{
        DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT,
    };
    let nz = problem.unknowns();
    let m = problem.rows.len();
    let tol = settings.tolerance;
    // clarabel prints its iterations to stdout, where the summary or the JSON goes: with `-vv`
    // (the log at debug level) they go to the log instead, a line at a time ([`LogLines`]).
    let verbose = log::log_enabled!(log::Level::Debug);
    let clarabel_settings = DefaultSettingsBuilder::default()
        .verbose(verbose)
        .max_iter(settings.max_iter)
        .tol_gap_abs(tol)
        .tol_gap_rel(tol)
        .tol_feas(tol)
        .tol_infeas_abs(tol)
        .tol_infeas_rel(tol)
        .tol_ktratio(tol.sqrt().min(1e-6))
        // Measured on hex shear boxes at tolerance 1e-8 (2-core machine): iterative refinement
        // costs up to 40% of the time for ~3 iterations saved and moves no output beyond the
        // interior-point error itself; faer's supernodal LDLᵀ is ~3.5x faster per iteration than
        // qdldl at N = 1e5 (2.1 s against 7.3 s), equal at N = 1e4, slower on small problems.
        .iterative_refinement_enable(false)
        .direct_solve_method(if nz + m > 100_000 { "faer" } else { "qdldl" }.to_string())
        .build()
        .expect("these clarabel settings are valid");
    let r = problem.r_triplets();
    let (p, q, a, b, cones) = match form {
        QpForm::Reduced => {
            let p = csc_from_triplets(
                nz,
                nz,
                problem
                    .normal_triplets(true)
                    .into_iter()
                    .map(|(i, j, v)| (i, j, problem.kappa * v))
                    .collect(),
            );
            let ka: Vec<f64> = problem
                .a_scaled
                .iter()
                .zip(&problem.delta_scaled)
                .map(|(a, d)| problem.kappa * a - d)
                .collect();
            let q = problem.rt_mul(&ka);
            let a = csc_from_triplets(m, nz, r.into_iter().map(|(i, j, v)| (i, j, -v)).collect());
            (p, q, a, problem.a_scaled.clone(), vec![NonnegativeConeT(m)])
        }
        QpForm::Lifted => {
            let n = nz + m;
            let p = csc_from_triplets(
                n,
                n,
                (0..m).map(|k| (nz + k, nz + k, problem.kappa)).collect(),
            );
            let mut q = vec![0.0; n];
            for k in 0..m {
                q[nz + k] = -problem.delta_scaled[k];
            }
            let mut t: Vec<(usize, usize, f64)> =
                r.into_iter().map(|(i, j, v)| (i, j, -v)).collect();
            for k in 0..m {
                t.push((k, nz + k, 1.0));
                t.push((m + k, nz + k, -1.0));
            }
            let a = csc_from_triplets(2 * m, n, t);
            let mut b = problem.a_scaled.clone();
            b.resize(2 * m, 0.0);
            (p, q, a, b, vec![ZeroConeT(m), NonnegativeConeT(m)])
        }
    };
    let failed = |detail: String| Solution {
        status: Status::SolverFailed,
        solver: "clarabel",
        form: Some(form),
        detail,
        iterations: 0,
        z: vec![0.0; nz],
        theta: problem.theta(&vec![0.0; nz]),
        lambda: vec![0.0; m],
        kkt: Kkt::default(),
        certificate: None,
    };
    let mut solver = match DefaultSolver::new(&p, &q, &a, &b, &cones, clarabel_settings) {
        Ok(s) => s,
        Err(e) => return failed(format!("clarabel rejected the problem: {e}")),
    };
    if verbose {
        use clarabel::io::ConfigurablePrintTarget;
        solver.print_to_stream(Box::new(LogLines::default()));
    }
    solver.solve();
    let sol = &solver.solution;
    let status = match sol.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Status::Optimal,
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => Status::Infeasible,
        _ => Status::SolverFailed,
    };
    let z = sol.x[..nz].to_vec();
    let lambda = match form {
        QpForm::Reduced => sol.z.clone(),
        QpForm::Lifted => sol.z[m..].to_vec(),
    };
    let theta = problem.theta(&z);
    let kkt = kkt_residuals(problem, &theta, &lambda);
    Solution {
        status,
        solver: "clarabel",
        form: Some(form),
        detail: format!("{:?}", sol.status),
        iterations: sol.iterations,
        z,
        theta,
        lambda,
        kkt,
        certificate: None,
    }
}

/// Solves the unconstrained spring network `RᵀR z̃ = Rᵀ(δ̃/κ - ã)` with one sparse Cholesky
/// factorization (faer).
///
/// Fails (status `solver_failed`) when `RᵀR` is not positive definite, i.e. when the network is
/// not rigid (rank `R < 2n`).
///
/// # Runtime
/// One sparse Cholesky factorization of a `2n × 2n` matrix with `O(E)` entries.
pub fn solve_unconstrained(problem: &Problem) -> Solution {
    solve_unconstrained_with(problem, &mut Factorizer::new(problem))
}

/// [`solve_unconstrained`] with a factorizer of `problem`'s pattern (its symbolic analysis
/// shared with other solves).
pub(crate) fn solve_unconstrained_with(problem: &Problem, factorizer: &mut Factorizer) -> Solution {
    if problem.rows.is_empty() {
        return nothing_to_solve(problem, "cholesky");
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
    let result = normal_solve_with(problem, &rhs, factorizer);
    let (status, detail, z) = match result {
        Ok(z) => (Status::Optimal, "Cholesky".to_string(), z),
        Err(message) => (Status::SolverFailed, message, vec![0.0; nz]),
    };
    let theta = problem.theta(&z);
    let lambda = vec![0.0; m];
    // Without constraints only stationarity is a residual.
    let mut kkt = kkt_residuals(problem, &theta, &lambda);
    kkt.primal = 0.0;
    kkt.complementarity = 0.0;
    Solution {
        status,
        solver: "cholesky",
        form: None,
        detail,
        iterations: 1,
        z,
        theta,
        lambda,
        kkt,
        certificate: None,
    }
}

/// The answer when no edge has an interior end: every displacement is prescribed or, for
/// particles without contacts, zero (not unique; the pipeline says so).
fn nothing_to_solve(problem: &Problem, solver: &'static str) -> Solution {
    Solution {
        status: Status::Optimal,
        solver,
        form: None,
        detail: "nothing to solve: no contact has an interior end".into(),
        iterations: 0,
        z: vec![0.0; problem.unknowns()],
        theta: Vec::new(),
        lambda: Vec::new(),
        kkt: Kkt::default(),
        certificate: None,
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

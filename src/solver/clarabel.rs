//! The clarabel adapter: the same scaled problem handed to clarabel, in one of two forms.
//!
//! The reduced form hands clarabel `P = κ RᵀR` (2n unknowns, `E` rows); the lifted form adds
//! `θ̃` as unknowns with `θ̃ - R z̃ = ã`, `θ̃ >= 0` and a diagonal `P`, so that clarabel factors a
//! KKT matrix as sparse as `R` itself. The lifted form is the default; the reduced one is tried
//! when the lifted one ends with reduced accuracy. `docs/performance.md` has their times.

use super::settings::Settings;
use super::types::{kkt_residuals, Kkt, Method, Phase, PhaseEnd, PhaseKind, Solution, Status};
use crate::model::problem::{csc_from_triplets, Csc, Problem};
use crate::model::scene::QpForm;

/// Solves the QP with clarabel in the form of `settings`; when clarabel ends with reduced
/// accuracy (`AlmostSolved`) or fails, the other form is tried and the better answer kept (seen:
/// the lifted form at tolerance 1e-12 stopping `AlmostSolved` with an elongation off by 5e-2
/// of the wall scale on a scene the reduced form solves).
///
/// # Runtime
/// One sparse LDLᵀ factorization per interior-point iteration (typically 20–90 here).
pub fn solve(problem: &Problem, settings: &Settings) -> Solution {
    if problem.rows.is_empty() {
        return super::direct::nothing_to_solve(problem, Method::Clarabel);
    }
    let first = solve_form(problem, settings, settings.form);
    if first.phases[0].end == PhaseEnd::Done || first.status == Status::Infeasible {
        return first;
    }
    let other = match settings.form {
        QpForm::Lifted => QpForm::Reduced,
        QpForm::Reduced => QpForm::Lifted,
    };
    let second = solve_form(problem, settings, other);
    let worst = |s: &Solution| s.kkt.primal.max(s.kkt.dual).max(s.kkt.complementarity);
    let rank = |s: &Solution| match (s.phases[0].end, s.status) {
        (PhaseEnd::Done, _) => 0,
        (_, Status::Optimal) => 1,
        _ => 2,
    };
    let iterations = first.iterations + second.iterations;
    let phases = [first.phases.clone(), second.phases.clone()].concat();
    let (mut best, other_detail) =
        if (rank(&second), worst(&second)) < (rank(&first), worst(&first)) {
            (second, first.detail.clone())
        } else {
            let d = second.detail.clone();
            (first, d)
        };
    best.iterations = iterations;
    best.phases = phases;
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

/// clarabel's settings for `settings`: its tolerances, iteration limit and linear solver on a
/// problem of `size` unknowns and constraints.
fn clarabel_settings(
    settings: &Settings,
    size: usize,
    verbose: bool,
) -> clarabel::solver::DefaultSettings<f64> {
    let tol = settings.tolerance;
    clarabel::solver::DefaultSettingsBuilder::default()
        .verbose(verbose)
        .max_iter(settings.ipm.max_iter)
        .tol_gap_abs(tol)
        .tol_gap_rel(tol)
        .tol_feas(tol)
        .tol_infeas_abs(tol)
        .tol_infeas_rel(tol)
        .tol_ktratio(tol.sqrt().min(1e-6))
        // Iterative refinement off and faer's supernodal LDLᵀ on large problems: both measured
        // in `docs/performance.md`.
        .iterative_refinement_enable(false)
        .direct_solve_method(if size > 100_000 { "faer" } else { "qdldl" }.to_string())
        .build()
        .expect("these clarabel settings are valid")
}

/// The problem in clarabel's form: `min ½xᵀPx + qᵀx` subject to `Ax + s = b`, `s` in the
/// cones.
struct ClarabelData {
    p: Csc,
    q: Vec<f64>,
    a: Csc,
    b: Vec<f64>,
    cones: Vec<clarabel::solver::SupportedConeT<f64>>,
}

/// `problem` in clarabel's form `form`.
fn form_data(problem: &Problem, form: QpForm) -> ClarabelData {
    use clarabel::solver::{NonnegativeConeT, ZeroConeT};
    let nz = problem.unknowns();
    let m = problem.rows.len();
    let r = problem.r_triplets();
    match form {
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
            ClarabelData {
                p,
                q,
                a,
                b: problem.a_scaled.clone(),
                cones: vec![NonnegativeConeT(m)],
            }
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
            ClarabelData {
                p,
                q,
                a,
                b,
                cones: vec![ZeroConeT(m), NonnegativeConeT(m)],
            }
        }
    }
}

/// One clarabel solve of `problem` in `form`, its answer and status as granet's.
fn solve_form(problem: &Problem, settings: &Settings, form: QpForm) -> Solution {
    use clarabel::solver::{DefaultSolver, IPSolver, SolverStatus};
    let nz = problem.unknowns();
    let m = problem.rows.len();
    // clarabel prints its iterations to stdout, where the summary or the JSON goes: with `-vv`
    // (the log at debug level) they go to the log instead, a line at a time ([`LogLines`]).
    let verbose = log::log_enabled!(log::Level::Debug);
    let clarabel_settings = clarabel_settings(settings, nz + m, verbose);
    let ClarabelData { p, q, a, b, cones } = form_data(problem, form);
    let started = std::time::Instant::now();
    let phase = |end: PhaseEnd, iterations: u32| Phase {
        kind: PhaseKind::Clarabel,
        end,
        iterations,
        factorizations: 0,
        seconds: started.elapsed().as_secs_f64(),
        gap: None,
        epsilon: None,
    };
    let failed = |detail: String| Solution {
        status: Status::SolverFailed,
        method: Method::Clarabel,
        form: Some(form),
        detail,
        iterations: 0,
        z: vec![0.0; nz],
        theta: problem.theta(&vec![0.0; nz]),
        lambda: vec![0.0; m],
        kkt: Kkt::default(),
        certificate: None,
        solid: None,
        tolerance: settings.tolerance,
        phases: vec![phase(PhaseEnd::Failed, 0)],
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
    let (status, end) = match sol.status {
        SolverStatus::Solved => (Status::Optimal, PhaseEnd::Done),
        SolverStatus::AlmostSolved => (Status::Optimal, PhaseEnd::Inaccurate),
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            (Status::Infeasible, PhaseEnd::Infeasible)
        }
        _ => (Status::SolverFailed, PhaseEnd::Failed),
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
        method: Method::Clarabel,
        form: Some(form),
        detail: format!("{:?}", sol.status),
        iterations: sol.iterations,
        z,
        theta,
        lambda,
        kkt,
        certificate: None,
        solid: None,
        tolerance: settings.tolerance,
        phases: vec![phase(end, sol.iterations)],
    }
}

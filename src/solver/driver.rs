//! The driver: which phases run, in which order, and what they hand each other.
//!
//! - **Exact** (`[solve] exact = true`, the default): from the previous load step's answer,
//!   when there is one, a projection onto the optimal face and its certificate
//!   ([`super::certify`]); then granet's interior point ([`super::ipm`]) to the gap of the
//!   first projection, a projection, and the interior point on by a decade before each next one,
//!   until one verifies or the interior point stops. An interior point that jams (stalls far
//!   from the solution) starts again from the rescaled start; one that diverges or breaks down
//!   hands over to clarabel ([`super::clarabel`]), whose certificate of infeasibility is the
//!   answer to an empty constraint set and whose point is otherwise projected in turn.
//! - **Interior point alone** (`exact = false`): `solver = "ipm"` runs granet's interior point to
//!   the tolerance; `"auto"` resumes it once when it reaches the cap still progressing and
//!   hands over to clarabel when it does not converge; `"clarabel"` runs clarabel alone.
//!
//! Every phase is recorded ([`Phase`]) with its end, iterations, factorizations and seconds.

use std::time::Instant;

use super::certify;
use super::ipm::{self, IpmEnd, IpmRun, Iterate, Targets};
use super::normal::Factorizer;
use super::settings::Settings;
use super::types::{
    kkt_residuals, Certificate, Method, Phase, PhaseEnd, PhaseKind, Route, Solution, Status,
    Unverified,
};
use crate::problem::Problem;
use crate::scene::Solver;

/// A start from a previous answer (the previous load step, scaled units).
#[derive(Debug, Clone, Copy)]
pub struct Warm<'a> {
    /// `z̃`.
    pub z: &'a [f64],
    /// `λ̃`.
    pub lambda: &'a [f64],
}

/// Solves the problem as `settings` ask, from `warm` when given (certified route only), with the
/// symbolic analysis held by `factorizer` (shared across load steps).
pub fn solve(
    problem: &Problem,
    settings: &Settings,
    warm: Option<Warm<'_>>,
    factorizer: &mut Factorizer,
) -> Solution {
    factorizer.pin_free_directions();
    if problem.rows.is_empty() {
        let method = if settings.solve.exact {
            Method::Exact
        } else {
            Method::Ipm
        };
        let mut nothing = super::direct::nothing_to_solve(problem, method);
        if settings.solve.exact {
            nothing.certificate = Some(certificate(
                problem,
                settings,
                0.0,
                0.0,
                Route::Projection,
                0,
                0,
                0,
            ));
        }
        return nothing;
    }
    let mut solution = if settings.solve.exact {
        exact(problem, settings, warm, factorizer)
    } else {
        match settings.solve.solver {
            Solver::Clarabel => super::clarabel::solve(problem, &settings.solve),
            Solver::Ipm => interior_point(problem, settings, 0, factorizer),
            Solver::Auto => {
                let first = interior_point(problem, settings, settings.solve.max_iter, factorizer);
                if first.status == Status::Optimal {
                    return first;
                }
                log::info!("granet's interior point: {}; clarabel next", first.detail);
                factorizer.release_numeric();
                let mut second = super::clarabel::solve(problem, &settings.solve);
                second.phases = [first.phases, second.phases].concat();
                second.detail = format!(
                    "{} (after granet's interior point: {})",
                    second.detail, first.detail
                );
                second
            }
        }
    };
    // The displacements along free directions are the minimum-norm ones: zero.
    let free = problem.free_directions();
    if !free.is_empty() && solution.z.len() == problem.unknowns() {
        problem.without_free(&mut solution.z, &free);
        if solution.solid.is_none() {
            solution.theta = problem.theta(&solution.z);
        }
    }
    solution
}

/// The phase record of an interior-point run.
fn ipm_phase(kind: PhaseKind, run: &IpmRun, gap: f64, seconds: f64) -> Phase {
    Phase {
        kind,
        end: match run.end {
            IpmEnd::Converged => PhaseEnd::Done,
            IpmEnd::Capped => PhaseEnd::Capped,
            IpmEnd::Stalled { jammed: false } => PhaseEnd::Stalled,
            IpmEnd::Stalled { jammed: true } => PhaseEnd::Jammed,
            IpmEnd::Diverged => PhaseEnd::Diverged,
            IpmEnd::Breakdown => PhaseEnd::Breakdown,
        },
        iterations: run.iterations,
        factorizations: run.iterations as usize,
        seconds,
        gap: Some(gap),
        epsilon: None,
    }
}

/// granet's interior point to the tolerance, once more from the rescaled start when the cold
/// one jams, and resumed for up to `extra` iterations when it reaches the cap still
/// progressing.
fn interior_point(
    problem: &Problem,
    settings: &Settings,
    extra: u32,
    factorizer: &mut Factorizer,
) -> Solution {
    let tolerance = settings.solve.tolerance;
    let mut phases = Vec::new();
    let mut run_from = |point: &mut Iterate, kind: PhaseKind, cap: u32, phases: &mut Vec<Phase>| {
        let started = Instant::now();
        let ipm_settings = super::settings::IpmSettings {
            max_iter: cap,
            ..settings.ipm
        };
        let run = ipm::run(
            problem,
            point,
            None,
            &ipm_settings,
            Targets::to(tolerance),
            factorizer,
        );
        phases.push(ipm_phase(
            kind,
            &run,
            tolerance,
            started.elapsed().as_secs_f64(),
        ));
        run
    };
    let mut point = Iterate::start(problem, 1.0);
    let mut run = run_from(
        &mut point,
        PhaseKind::InteriorPoint,
        settings.ipm.max_iter,
        &mut phases,
    );
    let mut iterations = run.iterations;
    if run.end == (IpmEnd::Stalled { jammed: true }) && iterations < settings.ipm.max_iter {
        point = Iterate::start(problem, settings.certify.rescaled_start);
        run = run_from(
            &mut point,
            PhaseKind::RescaledInteriorPoint,
            settings.ipm.max_iter - iterations,
            &mut phases,
        );
        iterations += run.iterations;
    }
    if run.end == IpmEnd::Capped && extra > 0 {
        if let Some(last) = run.last.take() {
            point = last;
        }
        run = run_from(&mut point, PhaseKind::InteriorPoint, extra, &mut phases);
        iterations += run.iterations;
    }
    let theta = problem.theta(&point.z);
    let kkt = kkt_residuals(problem, &theta, &point.lambda);
    Solution {
        status: if run.converged() {
            Status::Optimal
        } else {
            Status::SolverFailed
        },
        method: Method::Ipm,
        form: None,
        detail: format!("interior point: {}", run.end),
        iterations,
        z: point.z,
        theta,
        lambda: point.lambda,
        kkt,
        certificate: None,
        solid: None,
        phases,
    }
}

/// A certificate record.
#[allow(clippy::too_many_arguments)]
fn certificate(
    problem: &Problem,
    settings: &Settings,
    imposed: f64,
    prestress: f64,
    method: Route,
    interior_point_iterations: u32,
    factorizations: usize,
    active: usize,
) -> Certificate {
    let epsilon = imposed.max(prestress);
    let verified = epsilon <= settings.certify.tolerance;
    Certificate {
        verified,
        epsilon,
        imposed,
        prestress,
        tolerance: settings.certify.tolerance,
        method: Some(method),
        interior_point_iterations,
        factorizations,
        active,
        unknowns: problem.unknowns(),
        reason: (!verified).then_some(Unverified::ToleranceNotReached),
    }
}

/// An answer of a projection and its backward error.
struct Attempt {
    z: Vec<f64>,
    lambda: Vec<f64>,
    solid: Vec<bool>,
    imposed: f64,
    prestress: f64,
    factorizations: usize,
}

impl Attempt {
    fn epsilon(&self) -> f64 {
        self.imposed.max(self.prestress)
    }
}

/// Projects `point` and measures its backward error: the projection's factorizations and,
/// when the imposed elongations are within the tolerance, one of `RᵀR` for `Δδ`. `None` when
/// a matrix does not factor.
fn attempt(
    problem: &Problem,
    point: &Iterate,
    settings: &Settings,
    factorizer: &mut Factorizer,
    phases: &mut Vec<Phase>,
) -> Option<Attempt> {
    let started = Instant::now();
    let tolerance = settings.certify.tolerance;
    let sure = certify::sure_rows(problem, point, settings.certify.ratio);
    let projection = certify::project(problem, point, sure, &settings.certify, factorizer);
    let Some(mut projection) = projection else {
        phases.push(Phase {
            kind: PhaseKind::Projection,
            end: PhaseEnd::Breakdown,
            iterations: 0,
            factorizations: 0,
            seconds: started.elapsed().as_secs_f64(),
            gap: None,
            epsilon: None,
        });
        return None;
    };
    let mut factorizations = projection.factorizations;
    let free = problem.free_directions();
    problem.without_free(&mut projection.z, &free);
    let theta = problem.theta(&projection.z);
    let (imposed, solid) =
        certify::imposed_error(problem, &projection.z, &theta, &projection.solid);
    let mut measured = None;
    if imposed <= tolerance {
        // `Δδ` first from the dual side's own factor; only when that bound misses, from `RᵀR`,
        // whose `Δδ` has the least norm.
        if let Some((factor, weights)) = &projection.dual {
            measured = Some(certify::backward_error(
                problem,
                &projection.z,
                &projection.lambda,
                &solid,
                factor,
                weights,
            ));
        }
        if measured.as_ref().is_none_or(|m| m.prestress > tolerance) {
            let ones = vec![1.0; problem.rows.len()];
            if let Some((factor, _)) = projection.dual {
                factorizer.recycle(factor);
            }
            if let Ok((factor, _)) = factorizer.factor(&ones) {
                factorizations += 1;
                measured = Some(certify::backward_error(
                    problem,
                    &projection.z,
                    &projection.lambda,
                    &solid,
                    &factor,
                    &ones,
                ));
                factorizer.recycle(factor);
            }
        } else if let Some((factor, _)) = projection.dual {
            factorizer.recycle(factor);
        }
    } else if let Some((factor, _)) = projection.dual {
        factorizer.recycle(factor);
    }
    let (mut prestress, mut lambda, mut solid) = match measured {
        Some(m) => (m.prestress, m.lambda, m.solid),
        None => (f64::INFINITY, projection.lambda, solid),
    };
    let mut imposed = imposed;
    let mut z = projection.z;
    // Where the solid rows do not hold every particle, the displacements along the face must
    // minimize the energy too: the face solve moves `z` and `λ` together.
    if imposed.max(prestress) > tolerance {
        if let Some(mut face) =
            certify::face_solve(problem, &z, &lambda, &solid, &settings.certify, factorizer)
        {
            problem.without_free(&mut face.z, &free);
            factorizations += face.factorizations;
            let (factor, weights) = face.factor;
            let m = certify::backward_error(
                problem,
                &face.z,
                &face.lambda,
                &face.solid,
                &factor,
                &weights,
            );
            factorizer.recycle(factor);
            log::debug!(
                "face solve: ε {:.1e} (imposed {:.1e}, pre-stress {:.1e}) in {} solves",
                m.epsilon(),
                m.imposed,
                m.prestress,
                face.solves
            );
            if m.epsilon() < imposed.max(prestress) {
                (imposed, prestress, lambda, solid, z) =
                    (m.imposed, m.prestress, m.lambda, m.solid, face.z);
            }
        }
    }
    let epsilon = imposed.max(prestress);
    log::info!(
        "projection: {} sure rows, {} solid, ε {:.1e} (imposed {imposed:.1e}, pre-stress \
         {prestress:.1e}), {factorizations} factorizations, {} solves",
        projection.sure,
        solid.iter().filter(|&&s| s).count(),
        epsilon,
        projection.solves
    );
    phases.push(Phase {
        kind: PhaseKind::Projection,
        end: if epsilon <= tolerance {
            PhaseEnd::Done
        } else {
            PhaseEnd::NotVerified
        },
        iterations: 0,
        factorizations,
        seconds: started.elapsed().as_secs_f64(),
        gap: None,
        epsilon: Some(epsilon),
    });
    Some(Attempt {
        z,
        lambda,
        solid,
        imposed,
        prestress,
        factorizations,
    })
}

/// Keeps the attempt with the smaller `ε`.
fn keep(a: Attempt, best: &mut Option<Attempt>) {
    if best.as_ref().is_none_or(|b| a.epsilon() < b.epsilon()) {
        *best = Some(a);
    }
}

/// Projects `point` (counting its factorizations): the attempt when it verifies; otherwise it
/// is kept when it is the best so far.
fn project_or_keep(
    problem: &Problem,
    point: &Iterate,
    settings: &Settings,
    factorizer: &mut Factorizer,
    phases: &mut Vec<Phase>,
    projections: &mut usize,
    best: &mut Option<Attempt>,
) -> Option<Attempt> {
    let a = attempt(problem, point, settings, factorizer, phases)?;
    *projections += a.factorizations;
    if a.epsilon() <= settings.certify.tolerance {
        return Some(a);
    }
    keep(a, best);
    None
}

/// The exact route (module doc).
fn exact(
    problem: &Problem,
    settings: &Settings,
    warm: Option<Warm<'_>>,
    factorizer: &mut Factorizer,
) -> Solution {
    let mut phases = Vec::new();
    let mut projections = 0usize;
    let mut best: Option<Attempt> = None;
    let fits =
        |w: &Warm<'_>| w.z.len() == problem.unknowns() && w.lambda.len() == problem.rows.len();
    if let Some(warm) = warm.filter(fits) {
        let theta = problem.theta(warm.z);
        let point = Iterate {
            z: warm.z.to_vec(),
            s: theta.iter().map(|t| t.max(0.0)).collect(),
            lambda: warm.lambda.to_vec(),
        };
        if let Some(a) = project_or_keep(
            problem,
            &point,
            settings,
            factorizer,
            &mut phases,
            &mut projections,
            &mut best,
        ) {
            return answer(
                problem,
                settings,
                a,
                Route::WarmProjection,
                0,
                projections,
                phases,
                "warm start",
            );
        }
    }
    // The interior point, a projection after each decade of the gap.
    let mut point = Iterate::start(problem, 1.0);
    let mut kind = PhaseKind::InteriorPoint;
    let mut iterations = 0u32;
    let mut rescaled = false;
    let mut gap = settings.certify.first_gap.min(settings.solve.tolerance);
    let mut failed = None;
    let mut converged = false;
    // The interior point's iterations: twice the cap, as `solver = "auto"` resumes one that
    // reaches the cap still progressing.
    let budget = settings.ipm.max_iter.saturating_mul(2);
    loop {
        let started = Instant::now();
        let ipm_settings = super::settings::IpmSettings {
            max_iter: budget.saturating_sub(iterations),
            ..settings.ipm
        };
        let targets = Targets {
            gap,
            residual: settings
                .certify
                .residual
                .min(settings.solve.tolerance.max(1e-12)),
            feasible: None,
        };
        let mut run = ipm::run(
            problem,
            &mut point,
            None,
            &ipm_settings,
            targets,
            factorizer,
        );
        iterations += run.iterations;
        converged |= matches!(
            run.end,
            IpmEnd::Converged | IpmEnd::Stalled { jammed: false }
        );
        phases.push(ipm_phase(kind, &run, gap, started.elapsed().as_secs_f64()));
        // A run that stopped short left its nearest iterate in `point`; its last one, further
        // along the gap, is projected first (unless the iterates ran off: multipliers without
        // bound along a self-stress of the solid rows, or an empty constraint set).
        let mut candidates = Vec::new();
        if let Some(last) = run.last.take().filter(|_| run.end != IpmEnd::Diverged) {
            candidates.push(last);
        }
        if run.end != (IpmEnd::Stalled { jammed: true }) {
            candidates.push(point.clone());
        }
        for candidate in &candidates {
            if let Some(a) = project_or_keep(
                problem,
                candidate,
                settings,
                factorizer,
                &mut phases,
                &mut projections,
                &mut best,
            ) {
                return answer(
                    problem,
                    settings,
                    a,
                    Route::Projection,
                    iterations,
                    projections,
                    phases,
                    "",
                );
            }
        }
        match run.end {
            IpmEnd::Converged if gap > settings.certify.last_gap => gap *= 0.1,
            IpmEnd::Stalled { jammed: true } if !rescaled && iterations < budget => {
                rescaled = true;
                kind = PhaseKind::RescaledInteriorPoint;
                point = Iterate::start(problem, settings.certify.rescaled_start);
            }
            IpmEnd::Converged | IpmEnd::Stalled { .. } | IpmEnd::Capped => break,
            IpmEnd::Diverged | IpmEnd::Breakdown => {
                failed = Some(run.end);
                break;
            }
        }
    }
    // The interior point did not lead to a certificate. When it did not converge, or its answer
    // misses the tolerance, clarabel: its certificate of infeasibility is the answer to an empty
    // constraint set, and its point is projected in turn.
    let theta = problem.theta(&point.z);
    let own = kkt_residuals(problem, &theta, &point.lambda);
    let worst = |k: &super::types::Kkt| k.primal.max(k.dual).max(k.complementarity);
    let mut other = None;
    if !converged || worst(&own) > settings.solve.tolerance {
        factorizer.release_numeric();
        let mut fallback = super::clarabel::solve(problem, &settings.solve);
        phases.append(&mut fallback.phases);
        if fallback.status == Status::Infeasible {
            fallback.phases = phases;
            fallback.certificate = None;
            return fallback;
        }
        if fallback.status == Status::Optimal {
            let theta = problem.theta(&fallback.z);
            let from = Iterate {
                s: theta.iter().map(|t| t.max(f64::MIN_POSITIVE)).collect(),
                z: fallback.z.clone(),
                lambda: fallback
                    .lambda
                    .iter()
                    .map(|l| l.max(f64::MIN_POSITIVE))
                    .collect(),
            };
            if let Some(a) = project_or_keep(
                problem,
                &from,
                settings,
                factorizer,
                &mut phases,
                &mut projections,
                &mut best,
            ) {
                return answer(
                    problem,
                    settings,
                    a,
                    Route::Projection,
                    iterations,
                    projections,
                    phases,
                    "from clarabel's point",
                );
            }
            other = Some(fallback);
        }
    }
    // No certificate: the interior point's answer or clarabel's, whichever has the smaller KKT
    // residuals, unverified, with the best projection's ε.
    let reason = if failed.is_some() && !converged {
        Unverified::InteriorPointFailed
    } else if best.is_none() {
        Unverified::FactorizationFailed
    } else {
        Unverified::ToleranceNotReached
    };
    let (method, z, theta, lambda, kkt) = match other {
        Some(o) if !converged || worst(&o.kkt) < worst(&own) => {
            (Method::Clarabel, o.z, o.theta, o.lambda, o.kkt)
        }
        _ => (Method::Exact, point.z, theta, point.lambda, own),
    };
    let (imposed, prestress) = best
        .as_ref()
        .map_or((f64::INFINITY, f64::INFINITY), |b| (b.imposed, b.prestress));
    let mut record = certificate(
        problem,
        settings,
        imposed,
        prestress,
        Route::Projection,
        iterations,
        projections,
        0,
    );
    record.verified = false;
    record.reason = Some(reason);
    let solved = converged || method == Method::Clarabel;
    Solution {
        status: if solved {
            Status::Optimal
        } else {
            Status::SolverFailed
        },
        method,
        form: None,
        detail: format!(
            "not verified ({}), best ε {:.1e}",
            reason.describe(),
            imposed.max(prestress)
        ),
        iterations,
        z,
        theta,
        lambda,
        kkt,
        certificate: Some(record),
        solid: None,
        phases,
    }
}

/// The verified answer of a projection.
#[allow(clippy::too_many_arguments)]
fn answer(
    problem: &Problem,
    settings: &Settings,
    a: Attempt,
    route: Route,
    iterations: u32,
    factorizations: usize,
    phases: Vec<Phase>,
    note: &str,
) -> Solution {
    // The certified point: θ' = 0 on the solid rows, θ(z) elsewhere.
    let mut theta = problem.theta(&a.z);
    for (t, &s) in theta.iter_mut().zip(&a.solid) {
        if s {
            *t = 0.0;
        }
    }
    let kkt = kkt_residuals(problem, &theta, &a.lambda);
    let active = a.solid.iter().filter(|&&s| s).count();
    let record = certificate(
        problem,
        settings,
        a.imposed,
        a.prestress,
        route,
        iterations,
        factorizations,
        active,
    );
    Solution {
        status: Status::Optimal,
        method: Method::Exact,
        form: None,
        detail: if note.is_empty() {
            format!("verified, ε {:.1e}", record.epsilon)
        } else {
            format!("verified ({note}), ε {:.1e}", record.epsilon)
        },
        iterations,
        z: a.z,
        theta,
        lambda: a.lambda,
        kkt,
        certificate: Some(record),
        solid: Some(a.solid),
        phases,
    }
}

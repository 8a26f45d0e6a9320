//! The driver: which phases run, in which order, and what they hand each other.
//!
//! - **Certified** ([`SolveMethod::Certified`], the default): from the previous load step's
//!   answer, when there is one, a projection onto the optimal face and its certificate
//!   ([`super::certify`]); then granet's interior point ([`super::ipm`]) to the gap of the
//!   first projection, a projection, and the interior point on by a decade before each next one,
//!   until one verifies or the interior point stops. An interior point that jams (stalls far
//!   from the solution) starts again from the rescaled start; one that diverges or breaks down
//!   hands over to clarabel ([`super::clarabel`]), whose certificate of infeasibility is the
//!   answer to an empty constraint set and whose point is otherwise projected in turn. The
//!   route is [`Certified`], one method per phase.
//! - **Interior point alone**: [`SolveMethod::InteriorPoint`] runs granet's interior point to
//!   the tolerance; [`SolveMethod::Auto`] resumes it once when it reaches the cap still
//!   progressing and hands over to clarabel when it does not converge;
//!   [`SolveMethod::Clarabel`] runs clarabel alone.
//!
//! Every phase is recorded ([`Phase`]) with its end, iterations, factorizations and seconds. A
//! [`super::settings::Stop`] (time limit, interrupt) ends any of them between iterations with
//! the best point so far, uncertified.

use std::time::Instant;

use super::certify;
use super::ipm::{self, IpmEnd, IpmRun, Iterate, Targets};
use super::normal::Factorizer;
use super::settings::{Settings, SolveMethod, StopReason};
use super::types::{
    kkt_residuals, Certificate, Kkt, Method, Phase, PhaseEnd, PhaseKind, Route, Solution, Status,
    Unverified,
};
use crate::model::problem::{FreeDirection, Problem};

/// A start from a previous answer (the previous load step, scaled units).
#[derive(Debug, Clone, Copy)]
pub struct Warm<'a> {
    /// `z̃`.
    pub z: &'a [f64],
    /// `λ̃`.
    pub lambda: &'a [f64],
}

/// Solves the problem as `settings` ask, from `warm` when given (certified route only), with the
/// symbolic analysis held by `factorizer` (shared across load steps). The displacements along
/// free directions ([`crate::unstable::problem::FreeDirection`]) are zero: the minimum-norm
/// answer.
pub fn solve(
    problem: &Problem,
    settings: &Settings,
    warm: Option<Warm<'_>>,
    factorizer: &mut Factorizer,
) -> Solution {
    factorizer.pin_free_directions();
    let free = problem.free_directions();
    let mut solution = if problem.rows.is_empty() {
        nothing_to_solve(problem, settings)
    } else {
        match settings.method {
            SolveMethod::Certified => {
                Certified::new(problem, settings, &free, factorizer).solve(warm)
            }
            SolveMethod::Clarabel => super::clarabel::solve(problem, settings),
            SolveMethod::InteriorPoint => interior_point(problem, settings, 0, factorizer),
            SolveMethod::Auto => auto(problem, settings, factorizer),
        }
    };
    solution.tolerance = settings.tolerance;
    if !free.is_empty() && solution.z.len() == problem.unknowns() {
        problem.without_free(&mut solution.z, &free);
        if solution.solid.is_none() {
            solution.theta = problem.theta(&solution.z);
        }
    }
    solution
}

/// No row: nothing to solve, and (certified) nothing to certify.
fn nothing_to_solve(problem: &Problem, settings: &Settings) -> Solution {
    let method = if settings.certified() {
        Method::Exact
    } else {
        Method::Ipm
    };
    let mut nothing = super::direct::nothing_to_solve(problem, method);
    if settings.certified() {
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
    nothing
}

/// The interior point, then clarabel when it does not converge (not when it was stopped).
fn auto(problem: &Problem, settings: &Settings, factorizer: &mut Factorizer) -> Solution {
    let first = interior_point(problem, settings, settings.ipm.max_iter, factorizer);
    if matches!(
        first.status,
        Status::Optimal | Status::TimeLimit | Status::Interrupted
    ) {
        return first;
    }
    log::info!("granet's interior point: {}; clarabel next", first.detail);
    factorizer.release_numeric();
    let mut second = super::clarabel::solve(problem, settings);
    second.phases = [first.phases, second.phases].concat();
    second.detail = format!(
        "{} (after granet's interior point: {})",
        second.detail, first.detail
    );
    second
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
            IpmEnd::Stopped(_) => PhaseEnd::Stopped,
        },
        iterations: run.iterations,
        factorizations: run.iterations as usize,
        seconds,
        gap: Some(gap),
        epsilon: None,
    }
}

/// The status of a solve stopped from outside.
fn stopped_status(reason: StopReason) -> Status {
    match reason {
        StopReason::TimeLimit => Status::TimeLimit,
        StopReason::Interrupted => Status::Interrupted,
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
    let tolerance = settings.tolerance;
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
            &settings.stop,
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
        status: match run.end {
            IpmEnd::Converged => Status::Optimal,
            IpmEnd::Stopped(reason) => stopped_status(reason),
            _ => Status::SolverFailed,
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
        tolerance,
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

/// Projects `point` and measures its backward error: the projection's factorizations, when
/// the imposed elongations are within the tolerance one of `RᵀR` for `Δδ`, and when that does
/// not verify, the face solve ([`certify::face_solve`]). `None` when a matrix does not factor.
fn attempt(
    problem: &Problem,
    point: &Iterate,
    settings: &Settings,
    free: &[FreeDirection],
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
    let (sure, solves) = (projection.sure, projection.solves);
    problem.without_free(&mut projection.z, free);
    let mut a = measured(problem, projection, tolerance, factorizer);
    // Where the solid rows do not hold every particle, the displacements along the face must
    // minimize the energy too: the face solve moves `z` and `λ` together.
    if a.epsilon() > tolerance {
        on_the_face(problem, &mut a, settings, free, factorizer);
    }
    let epsilon = a.epsilon();
    log::info!(
        "projection: {sure} sure rows, {} solid, ε {epsilon:.1e} (imposed {:.1e}, pre-stress \
         {:.1e}), {} factorizations, {solves} solves",
        a.solid.iter().filter(|&&s| s).count(),
        a.imposed,
        a.prestress,
        a.factorizations,
    );
    phases.push(Phase {
        kind: PhaseKind::Projection,
        end: if epsilon <= tolerance {
            PhaseEnd::Done
        } else {
            PhaseEnd::NotVerified
        },
        iterations: 0,
        factorizations: a.factorizations,
        seconds: started.elapsed().as_secs_f64(),
        gap: None,
        epsilon: Some(epsilon),
    });
    Some(a)
}

/// The backward error of a projection: `Δδ` first from the dual side's own factor, and only
/// when that bound misses, from `RᵀR`, whose `Δδ` has the least norm. The pre-stress part is
/// infinite when the imposed elongations already miss the tolerance.
fn measured(
    problem: &Problem,
    projection: certify::Projection,
    tolerance: f64,
    factorizer: &mut Factorizer,
) -> Attempt {
    let mut factorizations = projection.factorizations;
    let theta = problem.theta(&projection.z);
    let (imposed, solid) =
        certify::imposed_error(problem, &projection.z, &theta, &projection.solid);
    let mut measured = None;
    if imposed <= tolerance {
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
    let (prestress, lambda, solid) = match measured {
        Some(m) => (m.prestress, m.lambda, m.solid),
        None => (f64::INFINITY, projection.lambda, solid),
    };
    Attempt {
        z: projection.z,
        lambda,
        solid,
        imposed,
        prestress,
        factorizations,
    }
}

/// Moves `a` along its face by the face solve ([`certify::face_solve`]), keeping the result
/// when its backward error is smaller; its factorizations count either way.
fn on_the_face(
    problem: &Problem,
    a: &mut Attempt,
    settings: &Settings,
    free: &[FreeDirection],
    factorizer: &mut Factorizer,
) {
    let Some(mut face) = certify::face_solve(
        problem,
        &a.z,
        &a.lambda,
        &a.solid,
        &settings.certify,
        factorizer,
    ) else {
        return;
    };
    problem.without_free(&mut face.z, free);
    a.factorizations += face.factorizations;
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
    if m.epsilon() < a.epsilon() {
        (a.imposed, a.prestress, a.lambda, a.solid, a.z) =
            (m.imposed, m.prestress, m.lambda, m.solid, face.z);
    }
}

/// How the interior point and its projections ended without a certificate.
struct Exhausted {
    /// The interior point's iterate (its nearest one to the targets).
    point: Iterate,
    /// Whether the interior point converged (or stalled by rounding) at least once.
    converged: bool,
    /// How it failed, when it diverged or broke down.
    failed: Option<IpmEnd>,
}

/// What a phase of the certified route hands on.
enum Next {
    /// A verified answer.
    Verified(Attempt),
    /// Stopped from outside, with the point so far.
    Stopped(StopReason, Iterate),
    /// Nothing verified; the fallback decides.
    Exhausted(Exhausted),
}

/// The certified route (module doc): its state across the phases, one method per phase.
struct Certified<'a> {
    problem: &'a Problem,
    settings: &'a Settings,
    /// The problem's free directions (the projections' answers have no component along them).
    free: &'a [FreeDirection],
    factorizer: &'a mut Factorizer,
    /// What ran, in order.
    phases: Vec<Phase>,
    /// Factorizations of the projections.
    projections: usize,
    /// Interior-point iterations.
    iterations: u32,
    /// The attempt with the smallest `ε` so far.
    best: Option<Attempt>,
}

impl<'a> Certified<'a> {
    fn new(
        problem: &'a Problem,
        settings: &'a Settings,
        free: &'a [FreeDirection],
        factorizer: &'a mut Factorizer,
    ) -> Self {
        Certified {
            problem,
            settings,
            free,
            factorizer,
            phases: Vec::new(),
            projections: 0,
            iterations: 0,
            best: None,
        }
    }

    /// The phases in order: the warm projection, the interior point with its projections, the
    /// fallback.
    fn solve(mut self, warm: Option<Warm<'_>>) -> Solution {
        if let Some(a) = self.warm_projection(warm) {
            return self.answer(a, Route::WarmProjection, "warm start");
        }
        match self.interior_point() {
            Next::Verified(a) => self.answer(a, Route::Projection, ""),
            Next::Stopped(reason, point) => self.stopped(reason, point),
            Next::Exhausted(end) => self.fallback(end),
        }
    }

    /// Projects `point` (counting its factorizations): the attempt when it verifies; otherwise
    /// it is kept when it is the best so far.
    fn project(&mut self, point: &Iterate) -> Option<Attempt> {
        let a = attempt(
            self.problem,
            point,
            self.settings,
            self.free,
            self.factorizer,
            &mut self.phases,
        )?;
        self.projections += a.factorizations;
        if a.epsilon() <= self.settings.certify.tolerance {
            return Some(a);
        }
        if self.best.as_ref().is_none_or(|b| a.epsilon() < b.epsilon()) {
            self.best = Some(a);
        }
        None
    }

    /// The projection of the previous load step's answer, when it fits this problem.
    fn warm_projection(&mut self, warm: Option<Warm<'_>>) -> Option<Attempt> {
        let problem = self.problem;
        let warm = warm
            .filter(|w| w.z.len() == problem.unknowns() && w.lambda.len() == problem.rows.len())?;
        let theta = problem.theta(warm.z);
        let point = Iterate {
            z: warm.z.to_vec(),
            s: theta.iter().map(|t| t.max(0.0)).collect(),
            lambda: warm.lambda.to_vec(),
        };
        self.project(&point)
    }

    /// The interior point, a projection after each decade of the gap.
    fn interior_point(&mut self) -> Next {
        let (problem, settings) = (self.problem, self.settings);
        let mut point = Iterate::start(problem, 1.0);
        let mut kind = PhaseKind::InteriorPoint;
        let mut rescaled = false;
        let mut gap = settings.certify.first_gap.min(settings.tolerance);
        let mut converged = false;
        // Twice the cap, as `Auto` resumes one that reaches the cap still progressing.
        let budget = settings.ipm.max_iter.saturating_mul(2);
        loop {
            let started = Instant::now();
            let ipm_settings = super::settings::IpmSettings {
                max_iter: budget.saturating_sub(self.iterations),
                ..settings.ipm
            };
            let targets = Targets {
                gap,
                residual: settings.certify.residual.min(settings.tolerance.max(1e-12)),
                feasible: None,
            };
            let mut run = ipm::run(
                problem,
                &mut point,
                None,
                &ipm_settings,
                targets,
                &settings.stop,
                self.factorizer,
            );
            self.iterations += run.iterations;
            converged |= matches!(
                run.end,
                IpmEnd::Converged | IpmEnd::Stalled { jammed: false }
            );
            self.phases
                .push(ipm_phase(kind, &run, gap, started.elapsed().as_secs_f64()));
            if let IpmEnd::Stopped(reason) = run.end {
                return Next::Stopped(reason, point);
            }
            for candidate in candidates(&mut run, &point) {
                if let Some(a) = self.project(&candidate) {
                    return Next::Verified(a);
                }
                if let Some(reason) = settings.stop.reached() {
                    return Next::Stopped(reason, point);
                }
            }
            match run.end {
                IpmEnd::Converged if gap > settings.certify.last_gap => gap *= 0.1,
                IpmEnd::Stalled { jammed: true } if !rescaled && self.iterations < budget => {
                    rescaled = true;
                    kind = PhaseKind::RescaledInteriorPoint;
                    point = Iterate::start(problem, settings.certify.rescaled_start);
                }
                IpmEnd::Diverged | IpmEnd::Breakdown => {
                    return Next::Exhausted(Exhausted {
                        point,
                        converged,
                        failed: Some(run.end),
                    })
                }
                _ => {
                    return Next::Exhausted(Exhausted {
                        point,
                        converged,
                        failed: None,
                    })
                }
            }
        }
    }

    /// The interior point did not lead to a certificate. When it did not converge, or its
    /// answer misses the tolerance, clarabel: its certificate of infeasibility is the answer to
    /// an empty constraint set, and its point is projected in turn. Otherwise the interior
    /// point's answer or clarabel's, whichever has the smaller KKT residuals, unverified.
    fn fallback(mut self, end: Exhausted) -> Solution {
        let problem = self.problem;
        let theta = problem.theta(&end.point.z);
        let own = kkt_residuals(problem, &theta, &end.point.lambda);
        let mut other = None;
        if !end.converged || worst(&own) > self.settings.tolerance {
            self.factorizer.release_numeric();
            let mut fallback = super::clarabel::solve(problem, self.settings);
            self.phases.append(&mut fallback.phases);
            if fallback.status == Status::Infeasible {
                fallback.phases = self.phases;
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
                if let Some(a) = self.project(&from) {
                    return self.answer(a, Route::Projection, "from clarabel's point");
                }
                other = Some(fallback);
            }
        }
        let reason = if end.failed.is_some() && !end.converged {
            Unverified::InteriorPointFailed
        } else if self.best.is_none() {
            Unverified::FactorizationFailed
        } else {
            Unverified::ToleranceNotReached
        };
        let solved = end.converged || other.is_some();
        let (method, z, theta, lambda, kkt) = match other {
            Some(o) if !end.converged || worst(&o.kkt) < worst(&own) => {
                (Method::Clarabel, o.z, o.theta, o.lambda, o.kkt)
            }
            _ => (Method::Exact, end.point.z, theta, end.point.lambda, own),
        };
        let status = if solved {
            Status::Optimal
        } else {
            Status::SolverFailed
        };
        self.unverified(status, reason, method, z, theta, lambda, kkt)
    }

    /// A solve stopped from outside: the interior point's point so far, unverified.
    fn stopped(self, reason: StopReason, point: Iterate) -> Solution {
        let theta = self.problem.theta(&point.z);
        let kkt = kkt_residuals(self.problem, &theta, &point.lambda);
        self.unverified(
            stopped_status(reason),
            Unverified::Stopped,
            Method::Exact,
            point.z,
            theta,
            point.lambda,
            kkt,
        )
    }

    /// An unverified answer with the best projection's `ε`.
    #[allow(clippy::too_many_arguments)]
    fn unverified(
        self,
        status: Status,
        reason: Unverified,
        method: Method,
        z: Vec<f64>,
        theta: Vec<f64>,
        lambda: Vec<f64>,
        kkt: Kkt,
    ) -> Solution {
        let (imposed, prestress) = self
            .best
            .as_ref()
            .map_or((f64::INFINITY, f64::INFINITY), |b| (b.imposed, b.prestress));
        let mut record = certificate(
            self.problem,
            self.settings,
            imposed,
            prestress,
            Route::Projection,
            self.iterations,
            self.projections,
            0,
        );
        record.verified = false;
        record.reason = Some(reason);
        Solution {
            status,
            method,
            form: None,
            detail: format!(
                "not verified ({}), best ε {:.1e}",
                reason.describe(),
                imposed.max(prestress)
            ),
            iterations: self.iterations,
            z,
            theta,
            lambda,
            kkt,
            certificate: Some(record),
            solid: None,
            tolerance: self.settings.tolerance,
            phases: self.phases,
        }
    }

    /// The verified answer of a projection.
    fn answer(self, a: Attempt, route: Route, note: &str) -> Solution {
        let problem = self.problem;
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
            self.settings,
            a.imposed,
            a.prestress,
            route,
            self.iterations,
            self.projections,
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
            iterations: self.iterations,
            z: a.z,
            theta,
            lambda: a.lambda,
            kkt,
            certificate: Some(record),
            solid: Some(a.solid),
            tolerance: self.settings.tolerance,
            phases: self.phases,
        }
    }
}

/// The largest KKT residual.
fn worst(k: &Kkt) -> f64 {
    k.primal.max(k.dual).max(k.complementarity)
}

/// The points of an interior-point run to project, in order: a run that stopped short left its
/// nearest iterate in `point`; its last one, further along the gap, comes first (unless the
/// iterates ran off: multipliers without bound along a self-stress of the solid rows, or an
/// empty constraint set), and a jammed run's nearest iterate is not projected.
fn candidates(run: &mut IpmRun, point: &Iterate) -> Vec<Iterate> {
    let mut out = Vec::new();
    if let Some(last) = run.last.take().filter(|_| run.end != IpmEnd::Diverged) {
        out.push(last);
    }
    if run.end != (IpmEnd::Stalled { jammed: true }) {
        out.push(point.clone());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::problem::Row;
    use nalgebra::Vector2;

    /// One interior disk between a wall below and a wall above, each contact a row with
    /// imposed elongation `a` and pre-stress `δ`.
    fn one_disk(a: [f64; 2], delta: [f64; 2]) -> Problem {
        let rows = vec![
            Row {
                edge: 0,
                from: None,
                to: Some(0),
                q: Vector2::new(0.0, 1.0),
            },
            Row {
                edge: 1,
                from: Some(0),
                to: None,
                q: Vector2::new(0.0, 1.0),
            },
        ];
        Problem {
            particles: 3,
            interior: 1,
            positions: vec![Vector2::new(0.0, 1.0)],
            directions: vec![Vector2::new(0.0, 1.0); 2],
            rows,
            row_of_edge: vec![Some(0), Some(1)],
            a: a.to_vec(),
            a_tolerance: vec![0.0; 2],
            target: delta.to_vec(),
            a_scaled: a.to_vec(),
            delta_scaled: delta.to_vec(),
            kappa: 1e-3,
            scale: 1.0,
            d: 1e3,
            prestress: true,
        }
    }

    fn kinds(solution: &Solution) -> Vec<(PhaseKind, PhaseEnd)> {
        solution.phases.iter().map(|p| (p.kind, p.end)).collect()
    }

    /// A cold certified solve: the interior point, then one projection that verifies.
    #[test]
    fn a_cold_certified_solve_is_an_interior_point_then_a_verified_projection() {
        let problem = one_disk([0.5, 0.5], [1.0, 0.5]);
        let solution = solve(
            &problem,
            &Settings::default(),
            None,
            &mut Factorizer::new(&problem),
        );
        assert_eq!(solution.status, Status::Optimal);
        assert!(solution.certificate.as_ref().unwrap().verified);
        let phases = kinds(&solution);
        assert_eq!(phases[0], (PhaseKind::InteriorPoint, PhaseEnd::Done));
        assert_eq!(
            *phases.last().unwrap(),
            (PhaseKind::Projection, PhaseEnd::Done)
        );
        assert!(phases[1..phases.len() - 1]
            .iter()
            .all(|&(k, _)| k != PhaseKind::Clarabel));
    }

    /// From the answer itself, a warm solve is one projection and no interior point.
    #[test]
    fn a_warm_solve_from_the_answer_is_one_projection() {
        let problem = one_disk([0.5, 0.5], [1.0, 0.5]);
        let settings = Settings::default();
        let cold = solve(&problem, &settings, None, &mut Factorizer::new(&problem));
        let warm = Warm {
            z: &cold.z,
            lambda: &cold.lambda,
        };
        let again = solve(
            &problem,
            &settings,
            Some(warm),
            &mut Factorizer::new(&problem),
        );
        assert_eq!(kinds(&again), vec![(PhaseKind::Projection, PhaseEnd::Done)]);
        assert_eq!(
            again.certificate.unwrap().method,
            Some(Route::WarmProjection)
        );
    }

    /// Walls that close in on the disk from both sides leave no point: clarabel's certificate
    /// of infeasibility ends the route.
    #[test]
    fn an_empty_constraint_set_ends_in_clarabel_infeasible() {
        let problem = one_disk([-0.5, -0.5], [1.0, 0.5]);
        let solution = solve(
            &problem,
            &Settings::default(),
            None,
            &mut Factorizer::new(&problem),
        );
        assert_eq!(solution.status, Status::Infeasible);
        let phases = kinds(&solution);
        assert_eq!(phases.last().unwrap().0, PhaseKind::Clarabel);
        assert_eq!(phases.last().unwrap().1, PhaseEnd::Infeasible);
    }

    /// A stop that has already passed ends the solve before its first iteration, with the
    /// status of its reason and an unverified certificate.
    #[test]
    fn a_stop_ends_the_route_with_its_status() {
        let problem = one_disk([0.5, 0.5], [1.0, 0.5]);
        let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
        let settings = Settings {
            stop: super::super::settings::Stop {
                deadline: None,
                interrupt: Some(flag),
            },
            ..Settings::default()
        };
        let solution = solve(&problem, &settings, None, &mut Factorizer::new(&problem));
        assert_eq!(solution.status, Status::Interrupted);
        let certificate = solution.certificate.clone().unwrap();
        assert!(!certificate.verified);
        assert_eq!(certificate.reason, Some(Unverified::Stopped));
        assert_eq!(
            kinds(&solution),
            vec![(PhaseKind::InteriorPoint, PhaseEnd::Stopped)]
        );
        let timed = Settings {
            method: SolveMethod::InteriorPoint,
            stop: super::super::settings::Stop {
                deadline: Some(Instant::now()),
                interrupt: None,
            },
            ..Settings::default()
        };
        let alone = solve(&problem, &timed, None, &mut Factorizer::new(&problem));
        assert_eq!(alone.status, Status::TimeLimit);
    }
}

//! A primal-dual interior-point method on the normal equations, with an optional proximal
//! regularization of the multipliers.
//!
//! For `min f(θ) = 1/2 κ|θ|² - δ·θ`, `θ = R z + a`, the method follows Mehrotra's
//! predictor-corrector with Gondzio's centrality correctors on the system
//!
//! ```text
//! Rᵀ(κθ - δ - λ) = 0,    s = θ + ρ(λ - λ̄) >= 0,    λ >= 0,    s∘λ = 0,
//! ```
//!
//! the KKT conditions of the problem whose multipliers are regularized towards `λ̄` with weight
//! `ρ` (a step of the proximal method of multipliers; `ρ = 0` is the problem itself). Its solution
//! is the exact KKT point of the problem with the imposed elongations `a` moved by `ρ(λ - λ̄)`,
//! which is what [`super::certify`] measures. Eliminating `s` and `λ` leaves one system per
//! solve,
//!
//! ```text
//! Rᵀ diag(κ + W) R dz = -r_d + Rᵀ((r_c - λ∘r_p) / (s + ρλ)),    W = λ / (s + ρλ),
//! ```
//!
//! with the pattern of `RᵀR` at every iteration, so the symbolic analysis is done once
//! ([`super::normal`]). With `ρ > 0` the weights stay below `1/ρ` and the multiplier is unique:
//! the central path no longer heads for the analytic centre of the many valid multipliers of
//! these degenerate problems, which is what makes the unregularized iterations grow with the
//! size of the packing.
//!
//! The primal `(z, s)` and the dual `λ` move by step lengths of their own (each to 0.99 of the
//! way to its boundary); the longer one is cut so that the residual it couples into stays
//! within what a common step would leave plus the current gap. The centring target is kept at
//! or above a tenth of the `μ` of the gap asked for, so that the last steps do not overshoot
//! the gap while the rounding of each solve, which grows with the weights, raises the
//! residuals.

use super::normal::Factorizer;
use super::settings::{IpmSettings, Stop, StopReason};
use super::types::{inf_norm as inf, stationarity_scale};
use crate::model::problem::Problem;

/// The iterate of the interior-point method; [`run`] continues from it.
#[derive(Debug, Clone, PartialEq)]
pub struct Iterate {
    /// `z̃`.
    pub z: Vec<f64>,
    /// Slacks `s > 0` (`= θ̃ + ρ(λ̃ - λ̄)` at convergence).
    pub s: Vec<f64>,
    /// `λ̃ > 0`.
    pub lambda: Vec<f64>,
}

impl Iterate {
    /// The cold start at the scale of the data: `z = 0`, `s = max(θ(0), 0) + scale`,
    /// `λ = scale` (θ ~ 1 in wall units, λ ~ δ ~ 1).
    pub fn start(problem: &Problem, scale: f64) -> Self {
        let z = vec![0.0; problem.unknowns()];
        let s = problem
            .theta(&z)
            .iter()
            .map(|&t| t.max(0.0) + scale)
            .collect();
        Iterate {
            z,
            s,
            lambda: vec![scale; problem.rows.len()],
        }
    }

    /// A start on the central path's level `mu` near a given `(z, λ)` (the previous load
    /// step): `z` as given and, on each row, the larger of `max(θ_r, 0)` and `max(λ_r, 0)`
    /// kept (at least `√mu`) and the other set to `mu` over it.
    pub fn near(problem: &Problem, z: &[f64], lambda: &[f64], mu: f64) -> Self {
        let floor = mu.sqrt();
        let (s, lambda) = problem
            .theta(z)
            .iter()
            .zip(lambda)
            .map(|(&t, &l)| {
                let (t, l) = (t.max(0.0), l.max(0.0));
                if t >= l {
                    let s = t.max(floor);
                    (s, mu / s)
                } else {
                    let l = l.max(floor);
                    (mu / l, l)
                }
            })
            .unzip();
        Iterate {
            z: z.to_vec(),
            s,
            lambda,
        }
    }
}

/// How a run of the interior point ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IpmEnd {
    /// The residuals and the gap reached their targets.
    Converged,
    /// No progress for [`IpmSettings::stall_iterations`]; `jammed` when the gap was still far
    /// above rounding (the iterates stuck against the boundary off the central path).
    Stalled {
        /// The gap was above [`IpmSettings::rounding_gap`].
        jammed: bool,
    },
    /// The iteration cap, still making progress.
    Capped,
    /// The iterates grew without bound (the constraint set may be empty).
    Diverged,
    /// A factorization failed or the step length fell to zero.
    Breakdown,
    /// Stopped from outside (time limit, interrupt).
    Stopped(StopReason),
}

impl std::fmt::Display for IpmEnd {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            IpmEnd::Converged => "converged",
            IpmEnd::Stalled { jammed: false } => "stalled by rounding",
            IpmEnd::Stalled { jammed: true } => "jammed (no progress)",
            IpmEnd::Capped => "stopped at the iteration cap",
            IpmEnd::Diverged => "diverged",
            IpmEnd::Breakdown => "broke down",
            IpmEnd::Stopped(StopReason::TimeLimit) => "stopped at the time limit",
            IpmEnd::Stopped(StopReason::Interrupted) => "interrupted",
        })
    }
}

/// What a run did.
#[derive(Debug, Clone, PartialEq)]
pub struct IpmRun {
    /// How it ended.
    pub end: IpmEnd,
    /// Iterations (one numeric factorization each).
    pub iterations: u32,
    /// The duality gap `sᵀλ` relative to the objective, at the iterate left in the point.
    pub gap: f64,
    /// `|r_p|_∞ / max(1, |θ|_∞)` there.
    pub primal: f64,
    /// `|Rᵀ(κθ - δ - λ)|_∞` relative to its largest term there.
    pub dual: f64,
    /// The last iterate, when a run that did not converge leaves the one nearest the targets
    /// in the caller's point instead.
    pub last: Option<Iterate>,
}

impl IpmRun {
    /// Whether it converged.
    pub fn converged(&self) -> bool {
        self.end == IpmEnd::Converged
    }
}

/// The targets of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Targets {
    /// The relative duality gap.
    pub gap: f64,
    /// The relative primal and dual residuals (not asked below
    /// [`IpmSettings::residual_floor`]).
    pub residual: f64,
    /// Stop at the first iterate whose `z` satisfies the constraints to this (relative, as
    /// [`violation`] measures it): the search for a feasible point.
    pub feasible: Option<f64>,
}

impl Targets {
    /// The gap and the residuals to `tolerance`.
    pub fn to(tolerance: f64) -> Self {
        Targets {
            gap: tolerance,
            residual: tolerance,
            feasible: None,
        }
    }
}

/// `max(0, -min θ) / max(1, |θ|_∞)`, the primal residual of
/// [`super::types::kkt_residuals`]; NaN reads as infinite.
pub fn violation(theta: &[f64]) -> f64 {
    if !theta.iter().all(|t| t.is_finite()) {
        return f64::INFINITY;
    }
    theta.iter().fold(0.0f64, |m, &t| m.max(-t)) / 1.0f64.max(inf(theta))
}

/// The largest `α <= 1` keeping `v + α dv >= 0`, times `fraction`.
fn step_to_boundary(v: &[f64], dv: &[f64], fraction: f64) -> f64 {
    let mut alpha = 1.0f64;
    for (&x, &d) in v.iter().zip(dv) {
        if d < 0.0 {
            alpha = alpha.min(-fraction * x / d);
        }
    }
    alpha.clamp(0.0, 1.0)
}

/// Runs the interior point from `point` on the problem regularized towards `reference` (`λ̄`,
/// zero when `None`) with the weight [`IpmSettings::regularization`]. A run that does not
/// converge leaves in `point` the iterate nearest the targets and hands the last one back in
/// [`IpmRun::last`].
///
/// # Runtime
/// One numeric sparse Cholesky factorization of a matrix with the pattern of `RᵀR` and three to
/// five triangular solves per iteration.
pub fn run(
    problem: &Problem,
    point: &mut Iterate,
    reference: Option<&[f64]>,
    settings: &IpmSettings,
    targets: Targets,
    stop: &Stop,
    factorizer: &mut Factorizer,
) -> IpmRun {
    let m = problem.rows.len();
    let zero = vec![0.0; if reference.is_none() { m } else { 0 }];
    let reference = reference.unwrap_or(&zero);
    let floor = targets.residual.max(settings.residual_floor);
    let mut watch = Watch::new();
    let mut iterations = 0;
    let mut taken = (0.0, 0.0);
    let (end, mut measured) = loop {
        watch.pass += 1;
        let measured = Measured::at(problem, point, reference, settings.regularization);
        if targets
            .feasible
            .is_some_and(|tolerance| violation(&measured.theta) <= tolerance)
        {
            log::info!(
                "interior point: a point of the constraint set after {iterations} iterations"
            );
            return IpmRun {
                end: IpmEnd::Converged,
                iterations,
                gap: f64::INFINITY,
                primal: 0.0,
                dual: f64::INFINITY,
                last: None,
            };
        }
        log::debug!(
            "interior point {iterations}: gap {:.1e}, primal {:.1e}, dual {:.1e}, last steps \
             {:.3} (primal) {:.3} (dual)",
            measured.gap,
            measured.primal,
            measured.dual,
            taken.0,
            taken.1
        );
        let verdict = watch.verdict(
            &measured,
            point,
            Budget {
                iterations,
                settings,
                targets,
                floor,
                stop,
            },
        );
        if let Some(end) = verdict {
            break (end, measured.measures());
        }
        iterations += 1;
        let Some(step) = newton_step(
            problem, point, &measured, settings, targets, floor, factorizer,
        ) else {
            break (IpmEnd::Breakdown, measured.measures());
        };
        taken = (step.alpha_p, step.alpha_d);
        step.apply(point);
    };
    let last = watch.hand_back(end, point, &mut measured);
    log::info!(
        "interior point: {end} after {iterations} iterations (gap {:.1e}, primal {:.1e}, \
         dual {:.1e})",
        measured[0],
        measured[1],
        measured[2]
    );
    IpmRun {
        end,
        iterations,
        gap: measured[0],
        primal: measured[1],
        dual: measured[2],
        last,
    }
}

/// The residuals and the gap of an iterate, as the stopping tests and the Newton system use
/// them.
struct Measured {
    /// `θ(z)`.
    theta: Vec<f64>,
    /// The dual residual `Rᵀ(κθ - δ - λ)`.
    rd: Vec<f64>,
    /// The primal residual `θ + ρ(λ - λ̄) - s`, per row.
    rp: Vec<f64>,
    /// `μ = s·λ / m`.
    mu: f64,
    /// The size of the terms of the dual residual.
    term: f64,
    /// The objective `f(θ)`.
    objective: f64,
    /// The relative gap and residuals.
    gap: f64,
    primal: f64,
    dual: f64,
}

impl Measured {
    fn at(problem: &Problem, point: &Iterate, reference: &[f64], rho: f64) -> Measured {
        let m = problem.rows.len();
        let kappa = problem.kappa;
        let delta = &problem.delta_scaled;
        let Iterate { z, s, lambda } = point;
        let theta = problem.theta(z);
        let rd_rows: Vec<f64> = (0..m)
            .map(|r| kappa * theta[r] - delta[r] - lambda[r])
            .collect();
        let rd = problem.rt_mul(&rd_rows);
        let rp: Vec<f64> = (0..m)
            .map(|r| theta[r] + rho * (lambda[r] - reference[r]) - s[r])
            .collect();
        let mu = s.iter().zip(lambda.iter()).map(|(a, b)| a * b).sum::<f64>() / m.max(1) as f64;
        let kt: Vec<f64> = theta.iter().map(|t| kappa * t).collect();
        let term = stationarity_scale(problem, &kt, lambda);
        let primal = inf(&rp) / 1.0f64.max(inf(&theta));
        let dual = inf(&rd) / term;
        let objective: f64 = (0..m)
            .map(|r| 0.5 * kappa * theta[r] * theta[r] - delta[r] * theta[r])
            .sum();
        let gap = mu * m as f64 / 1.0f64.max(objective.abs());
        Measured {
            theta,
            rd,
            rp,
            mu,
            term,
            objective,
            gap,
            primal,
            dual,
        }
    }

    /// `[gap, primal, dual]`.
    fn measures(&self) -> [f64; 3] {
        [self.gap, self.primal, self.dual]
    }
}

/// What the stopping tests of a run are measured against.
struct Budget<'a> {
    iterations: u32,
    settings: &'a IpmSettings,
    targets: Targets,
    floor: f64,
    stop: &'a Stop,
}

/// The progress of a run: the best merit so far and how long ago, and the iterate nearest the
/// targets.
struct Watch {
    best_merit: f64,
    since_best: u32,
    /// The iterate nearest the targets so far (merit, iterate, measures, pass).
    kept: Option<(f64, Iterate, [f64; 3], u32)>,
    /// Iterates measured so far.
    pass: u32,
}

impl Watch {
    fn new() -> Watch {
        Watch {
            best_merit: f64::INFINITY,
            since_best: 0,
            kept: None,
            pass: 0,
        }
    }

    /// How the run ends at this iterate, if it does: converged, stalled, capped, diverged or
    /// stopped; keeps the iterate when it is the nearest to the targets so far.
    fn verdict(&mut self, at: &Measured, point: &Iterate, budget: Budget<'_>) -> Option<IpmEnd> {
        let Budget {
            iterations,
            settings,
            targets,
            floor,
            stop,
        } = budget;
        let (gap, primal, dual) = (at.gap, at.primal, at.dual);
        if primal <= floor && dual <= floor && gap <= targets.gap {
            return Some(IpmEnd::Converged);
        }
        let merit = (primal / floor).max(dual / floor).max(gap / targets.gap);
        if self.kept.as_ref().is_none_or(|(q, ..)| merit < *q) {
            self.kept = Some((merit, point.clone(), at.measures(), self.pass));
        }
        // Progress: the merit halves within the stall window once the gap is small enough for
        // rounding to stop it; above that, 10 % is progress.
        let needed = if gap < settings.rounding_gap {
            0.5
        } else {
            0.9
        };
        if merit < needed * self.best_merit {
            self.best_merit = merit;
            self.since_best = 0;
        } else {
            self.since_best += 1;
            if self.since_best >= settings.stall_iterations {
                return Some(IpmEnd::Stalled {
                    jammed: gap >= settings.rounding_gap,
                });
            }
        }
        if iterations >= settings.max_iter {
            return Some(IpmEnd::Capped);
        }
        if !(inf(&point.lambda) < settings.diverged && inf(&point.s) < settings.diverged) {
            return Some(IpmEnd::Diverged);
        }
        stop.reached().map(IpmEnd::Stopped)
    }

    /// A run that did not converge leaves in `point` the iterate nearest the targets (and its
    /// measures in `measures`) and hands back the last one.
    fn hand_back(
        self,
        end: IpmEnd,
        point: &mut Iterate,
        measures: &mut [f64; 3],
    ) -> Option<Iterate> {
        if end == IpmEnd::Converged {
            return None;
        }
        let pass = self.pass;
        let (_, best, best_measures, _) = self.kept.filter(|&(_, _, _, at)| at != pass)?;
        *measures = best_measures;
        Some(std::mem::replace(point, best))
    }
}

/// One step of the method: its direction and the primal and dual step lengths.
struct Step {
    dz: Vec<f64>,
    ds: Vec<f64>,
    dl: Vec<f64>,
    alpha_p: f64,
    alpha_d: f64,
}

impl Step {
    /// Moves `point` by the step, keeping `s` and `λ` positive.
    fn apply(&self, point: &mut Iterate) {
        let Iterate { z, s, lambda } = point;
        for (zi, dzi) in z.iter_mut().zip(&self.dz) {
            *zi += self.alpha_p * dzi;
        }
        for r in 0..s.len() {
            s[r] = (s[r] + self.alpha_p * self.ds[r]).max(f64::MIN_POSITIVE);
            lambda[r] = (lambda[r] + self.alpha_d * self.dl[r]).max(f64::MIN_POSITIVE);
        }
    }
}

/// The Newton system of an iterate, factored: `Rᵀ diag(κ + W) R` with `W = λ/(s + ρλ)`.
struct Newton<'a> {
    problem: &'a Problem,
    factor: &'a super::normal::Factor,
    denominators: Vec<f64>,
    w: Vec<f64>,
    at: &'a Measured,
    lambda: &'a [f64],
    rho: f64,
}

impl Newton<'_> {
    /// One Newton direction for the complementarity right-hand side `r_c`
    /// (`λ∘ds + s∘dλ = r_c`); `residuals: false` leaves out r_d and r_p (a corrector).
    fn solve(&self, rc: &[f64], residuals: bool) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let (problem, lambda, rho) = (self.problem, self.lambda, self.rho);
        let (rp, rd) = (&self.at.rp, &self.at.rd);
        let m = problem.rows.len();
        let nz = problem.unknowns();
        let k = if residuals { 1.0 } else { 0.0 };
        let rows: Vec<f64> = (0..m)
            .map(|r| (rc[r] - k * lambda[r] * rp[r]) / self.denominators[r])
            .collect();
        let rt = problem.rt_mul(&rows);
        let rhs: Vec<f64> = (0..nz).map(|i| rt[i] - k * rd[i]).collect();
        let dz = self.factor.solve(&rhs);
        let rdz = problem.r_mul(&dz);
        let dl: Vec<f64> = (0..m).map(|r| rows[r] - self.w[r] * rdz[r]).collect();
        let ds: Vec<f64> = (0..m).map(|r| rdz[r] + rho * dl[r] + k * rp[r]).collect();
        (dz, ds, dl)
    }
}

/// The step from `point`: Mehrotra's predictor and corrector, Gondzio's centrality correctors,
/// and the step lengths, the longer one cut to what its coupling allows. `None` when the matrix
/// does not factor or the step is not finite.
fn newton_step(
    problem: &Problem,
    point: &Iterate,
    at: &Measured,
    settings: &IpmSettings,
    targets: Targets,
    floor: f64,
    factorizer: &mut Factorizer,
) -> Option<Step> {
    let m = problem.rows.len();
    let rho = settings.regularization;
    let Iterate { s, lambda, .. } = point;
    let denominators: Vec<f64> = (0..m).map(|r| s[r] + rho * lambda[r]).collect();
    let w: Vec<f64> = (0..m).map(|r| lambda[r] / denominators[r]).collect();
    let weights: Vec<f64> = w.iter().map(|w| problem.kappa + w).collect();
    let (factor, _) = factorizer.factor(&weights).ok()?;
    let newton = Newton {
        problem,
        factor: &factor,
        denominators,
        w,
        at,
        lambda,
        rho,
    };
    let step = directed(&newton, point, settings, targets, floor);
    factorizer.recycle(factor);
    step
}

/// [`newton_step`] with the system factored.
fn directed(
    newton: &Newton<'_>,
    point: &Iterate,
    settings: &IpmSettings,
    targets: Targets,
    floor: f64,
) -> Option<Step> {
    let (problem, at) = (newton.problem, newton.at);
    let m = problem.rows.len();
    let Iterate { s, lambda, .. } = point;
    let rc_aff: Vec<f64> = (0..m).map(|r| -s[r] * lambda[r]).collect();
    let (_, ds_a, dl_a) = newton.solve(&rc_aff, true);
    let steps = |ds: &[f64], dl: &[f64], fraction: f64| {
        (
            step_to_boundary(s, ds, fraction),
            step_to_boundary(lambda, dl, fraction),
        )
    };
    let (aff_p, aff_d) = steps(&ds_a, &dl_a, 1.0);
    let mu_aff = (0..m)
        .map(|r| (s[r] + aff_p * ds_a[r]) * (lambda[r] + aff_d * dl_a[r]))
        .sum::<f64>()
        / m.max(1) as f64;
    let centring = (mu_aff / at.mu).clamp(0.0, 1.0).powi(3);
    let target = (centring * at.mu)
        .max(settings.gap_floor * targets.gap * 1.0f64.max(at.objective.abs()) / m.max(1) as f64);
    let rc: Vec<f64> = (0..m)
        .map(|r| target - s[r] * lambda[r] - ds_a[r] * dl_a[r])
        .collect();
    let (dz, ds, dl) = newton.solve(&rc, true);
    let step = |ds: &[f64], dl: &[f64]| steps(ds, dl, settings.step_fraction);
    let (alpha_p, alpha_d) = step(&ds, &dl);
    let mut next = Step {
        dz,
        ds,
        dl,
        alpha_p,
        alpha_d,
    };
    corrected(newton, point, &mut next, target, settings, step);
    coupled(newton, &mut next, floor);
    let alpha = next.alpha_p.min(next.alpha_d);
    if alpha.is_nan() || alpha <= 0.0 || !next.dz.iter().all(|v| v.is_finite()) {
        return None;
    }
    Some(next)
}

/// Gondzio's centrality correctors: push the products of a longer trial step back into
/// [0.1, 10] times the target; kept when the step grows.
fn corrected(
    newton: &Newton<'_>,
    point: &Iterate,
    next: &mut Step,
    target: f64,
    settings: &IpmSettings,
    step: impl Fn(&[f64], &[f64]) -> (f64, f64),
) {
    let m = newton.problem.rows.len();
    let Iterate { s, lambda, .. } = point;
    for _ in 0..settings.correctors {
        let alpha = next.alpha_p.min(next.alpha_d);
        if alpha >= 0.999 {
            break;
        }
        let (trial_p, trial_d) = ((2.0 * next.alpha_p).min(1.0), (2.0 * next.alpha_d).min(1.0));
        let t: Vec<f64> = (0..m)
            .map(|r| {
                let v = (s[r] + trial_p * next.ds[r]) * (lambda[r] + trial_d * next.dl[r]);
                if v < 0.1 * target {
                    0.1 * target - v
                } else if v > 10.0 * target {
                    (10.0 * target - v).max(-10.0 * target)
                } else {
                    0.0
                }
            })
            .collect();
        let (cz, cs, cl) = newton.solve(&t, false);
        let nds: Vec<f64> = next.ds.iter().zip(&cs).map(|(a, b)| a + b).collect();
        let ndl: Vec<f64> = next.dl.iter().zip(&cl).map(|(a, b)| a + b).collect();
        let (next_p, next_d) = step(&nds, &ndl);
        if next_p.min(next_d) < 1.01 * alpha {
            break;
        }
        (next.alpha_p, next.alpha_d) = (next_p, next_d);
        for (dz, c) in next.dz.iter_mut().zip(&cz) {
            *dz += c;
        }
        next.ds = nds;
        next.dl = ndl;
    }
}

/// Unequal lengths leave `(α_p - α_d) κRᵀR dz` in the dual residual and `(α_d - α_p) ρ dλ` in
/// the primal one: the longer step is cut so that each stays within the residual a common step
/// would leave plus the current gap.
fn coupled(newton: &Newton<'_>, next: &mut Step, floor: f64) {
    let (problem, at, rho) = (newton.problem, newton.at, newton.rho);
    let m = problem.rows.len();
    let kappa = problem.kappa;
    if next.alpha_p == next.alpha_d {
        return;
    }
    let rdz: Vec<f64> = (0..m)
        .map(|r| next.ds[r] - rho * next.dl[r] - at.rp[r])
        .collect();
    let kappa_rdz: Vec<f64> = rdz.iter().map(|v| kappa * v).collect();
    let common = 1.0 - next.alpha_p.min(next.alpha_d);
    let slack = at.gap.max(0.1 * floor);
    let mut cut = f64::INFINITY;
    let dual_coupling = inf(&problem.rt_mul(&kappa_rdz));
    if dual_coupling > 0.0 {
        cut = cut.min((common * inf(&at.rd) + slack * at.term) / dual_coupling);
    }
    let primal_coupling = rho * inf(&next.dl);
    if primal_coupling > 0.0 {
        let scale = 1.0f64.max(inf(&at.theta));
        cut = cut.min((common * inf(&at.rp) + slack * scale) / primal_coupling);
    }
    if (next.alpha_p - next.alpha_d).abs() > cut {
        if next.alpha_p > next.alpha_d {
            next.alpha_p = next.alpha_d + cut;
        } else {
            next.alpha_d = next.alpha_p + cut;
        }
    }
}

/// A point of the constraint set `R z + a >= 0` to `tolerance` (as [`violation`] measures it),
/// looked for by the interior point on `problem` from the cold start: it stops at the first
/// iterate whose `z` satisfies the constraints so. Every iterate keeps `s > 0` and the primal
/// residual falls by `1 - α_p` at each step, so when the set has an interior a few steps find a
/// point. Returns `z` and the iterations, or `None` when the iterations run out first or the run
/// ends otherwise (an empty set makes the iterates diverge; that proves nothing, and clarabel's
/// certificate of infeasibility is what to ask next).
///
/// # Examples
/// ```
/// use granet::unstable::solver::{ipm, normal::Factorizer};
/// use granet::{Built, Scene};
///
/// let scene = Scene::default_scene();
/// let built = Built::new(&scene)?;
/// // A pure feasibility problem: no objective.
/// let feasibility = built.assemble(&scene).without_objective();
/// let mut factorizer = Factorizer::new(&feasibility);
/// let (z, _) = ipm::feasible_point(&feasibility, 1e-8, 50, &mut factorizer)
///     .expect("a feasible box");
/// assert!(feasibility.theta(&z).iter().all(|&t| t >= -1e-8));
/// # Ok::<(), granet::Error>(())
/// ```
///
/// # Runtime
/// That of [`run`] for the iterations it takes.
pub fn feasible_point(
    problem: &Problem,
    tolerance: f64,
    max_iter: u32,
    factorizer: &mut Factorizer,
) -> Option<(Vec<f64>, u32)> {
    let mut point = Iterate::start(problem, 1.0);
    let settings = IpmSettings {
        max_iter,
        ..IpmSettings::default()
    };
    let targets = Targets {
        feasible: Some(tolerance),
        ..Targets::to(tolerance)
    };
    let out = run(
        problem,
        &mut point,
        None,
        &settings,
        targets,
        &Stop::default(),
        factorizer,
    );
    (violation(&problem.theta(&point.z)) <= tolerance).then_some((point.z, out.iterations))
}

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
use crate::problem::Problem;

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
    let nz = problem.unknowns();
    let kappa = problem.kappa;
    let rho = settings.regularization;
    let delta = &problem.delta_scaled;
    let zero = vec![0.0; if reference.is_none() { m } else { 0 }];
    let reference = reference.unwrap_or(&zero);
    let Iterate { z, s, lambda } = point;
    let floor = targets.residual.max(settings.residual_floor);
    let end;
    let mut best_merit = f64::INFINITY;
    let mut since_best = 0;
    let mut iterations = 0;
    // The iterate nearest the targets so far (merit, iterate, measures, pass).
    let mut kept: Option<(f64, Iterate, [f64; 3], u32)> = None;
    let mut pass = 0u32;
    let mut measures;
    let mut taken = (0.0, 0.0);
    loop {
        pass += 1;
        let theta = problem.theta(z);
        if targets
            .feasible
            .is_some_and(|tolerance| violation(&theta) <= tolerance)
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
        measures = [gap, primal, dual];
        log::debug!(
            "interior point {iterations}: gap {gap:.1e}, primal {primal:.1e}, dual {dual:.1e}, \
             last steps {:.3} (primal) {:.3} (dual)",
            taken.0,
            taken.1
        );
        if primal <= floor && dual <= floor && gap <= targets.gap {
            end = IpmEnd::Converged;
            break;
        }
        let merit = (primal / floor).max(dual / floor).max(gap / targets.gap);
        if kept.as_ref().is_none_or(|(q, ..)| merit < *q) {
            let copy = Iterate {
                z: z.clone(),
                s: s.clone(),
                lambda: lambda.clone(),
            };
            kept = Some((merit, copy, measures, pass));
        }
        // Progress: the merit halves within the stall window once the gap is small enough for
        // rounding to stop it; above that, 10 % is progress.
        let needed = if gap < settings.rounding_gap {
            0.5
        } else {
            0.9
        };
        if merit < needed * best_merit {
            best_merit = merit;
            since_best = 0;
        } else {
            since_best += 1;
            if since_best >= settings.stall_iterations {
                end = IpmEnd::Stalled {
                    jammed: gap >= settings.rounding_gap,
                };
                break;
            }
        }
        if iterations >= settings.max_iter {
            end = IpmEnd::Capped;
            break;
        }
        if !(inf(lambda) < settings.diverged && inf(s) < settings.diverged) {
            end = IpmEnd::Diverged;
            break;
        }
        if let Some(reason) = stop.reached() {
            end = IpmEnd::Stopped(reason);
            break;
        }
        iterations += 1;
        // W = λ/(s + ρλ); the matrix weights κ + W.
        let denominators: Vec<f64> = (0..m).map(|r| s[r] + rho * lambda[r]).collect();
        let w: Vec<f64> = (0..m).map(|r| lambda[r] / denominators[r]).collect();
        let weights: Vec<f64> = w.iter().map(|w| kappa + w).collect();
        let llt = match factorizer.factor(&weights) {
            Ok((llt, _)) => llt,
            Err(_) => {
                end = IpmEnd::Breakdown;
                break;
            }
        };
        // One Newton direction for the complementarity right-hand side `r_c`
        // (`λ∘ds + s∘dλ = r_c`); `residuals: false` leaves out r_d and r_p (a corrector).
        let solve_for = |rc: &[f64], residuals: bool| -> (Vec<f64>, Vec<f64>, Vec<f64>) {
            let k = if residuals { 1.0 } else { 0.0 };
            let rows: Vec<f64> = (0..m)
                .map(|r| (rc[r] - k * lambda[r] * rp[r]) / denominators[r])
                .collect();
            let rt = problem.rt_mul(&rows);
            let rhs: Vec<f64> = (0..nz).map(|i| rt[i] - k * rd[i]).collect();
            let dz = llt.solve(&rhs);
            let rdz = problem.r_mul(&dz);
            let dl: Vec<f64> = (0..m).map(|r| rows[r] - w[r] * rdz[r]).collect();
            let ds: Vec<f64> = (0..m).map(|r| rdz[r] + rho * dl[r] + k * rp[r]).collect();
            (dz, ds, dl)
        };
        let rc_aff: Vec<f64> = (0..m).map(|r| -s[r] * lambda[r]).collect();
        let (_, ds_a, dl_a) = solve_for(&rc_aff, true);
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
        let centring = (mu_aff / mu).clamp(0.0, 1.0).powi(3);
        let target = (centring * mu)
            .max(settings.gap_floor * targets.gap * 1.0f64.max(objective.abs()) / m.max(1) as f64);
        let rc: Vec<f64> = (0..m)
            .map(|r| target - s[r] * lambda[r] - ds_a[r] * dl_a[r])
            .collect();
        let (mut dz, mut ds, mut dl) = solve_for(&rc, true);
        let step = |ds: &[f64], dl: &[f64]| steps(ds, dl, settings.step_fraction);
        let (mut alpha_p, mut alpha_d) = step(&ds, &dl);
        // Gondzio's centrality correctors: push the products of a longer trial step back into
        // [0.1, 10] times the target; kept when the step grows.
        for _ in 0..settings.correctors {
            let alpha = alpha_p.min(alpha_d);
            if alpha >= 0.999 {
                break;
            }
            let (trial_p, trial_d) = ((2.0 * alpha_p).min(1.0), (2.0 * alpha_d).min(1.0));
            let t: Vec<f64> = (0..m)
                .map(|r| {
                    let v = (s[r] + trial_p * ds[r]) * (lambda[r] + trial_d * dl[r]);
                    if v < 0.1 * target {
                        0.1 * target - v
                    } else if v > 10.0 * target {
                        (10.0 * target - v).max(-10.0 * target)
                    } else {
                        0.0
                    }
                })
                .collect();
            let (cz, cs, cl) = solve_for(&t, false);
            let nds: Vec<f64> = ds.iter().zip(&cs).map(|(a, b)| a + b).collect();
            let ndl: Vec<f64> = dl.iter().zip(&cl).map(|(a, b)| a + b).collect();
            let (next_p, next_d) = step(&nds, &ndl);
            if next_p.min(next_d) < 1.01 * alpha {
                break;
            }
            (alpha_p, alpha_d) = (next_p, next_d);
            for i in 0..nz {
                dz[i] += cz[i];
            }
            ds = nds;
            dl = ndl;
        }
        // Unequal lengths leave `(α_p - α_d) κRᵀR dz` in the dual residual and
        // `(α_d - α_p) ρ dλ` in the primal one: the longer step is cut so that each stays
        // within the residual a common step would leave plus the current gap.
        if alpha_p != alpha_d {
            let rdz: Vec<f64> = (0..m).map(|r| ds[r] - rho * dl[r] - rp[r]).collect();
            let kappa_rdz: Vec<f64> = rdz.iter().map(|v| kappa * v).collect();
            let common = 1.0 - alpha_p.min(alpha_d);
            let slack = gap.max(0.1 * floor);
            let mut cut = f64::INFINITY;
            let dual_coupling = inf(&problem.rt_mul(&kappa_rdz));
            if dual_coupling > 0.0 {
                cut = cut.min((common * inf(&rd) + slack * term) / dual_coupling);
            }
            let primal_coupling = rho * inf(&dl);
            if primal_coupling > 0.0 {
                let scale = 1.0f64.max(inf(&theta));
                cut = cut.min((common * inf(&rp) + slack * scale) / primal_coupling);
            }
            if (alpha_p - alpha_d).abs() > cut {
                if alpha_p > alpha_d {
                    alpha_p = alpha_d + cut;
                } else {
                    alpha_d = alpha_p + cut;
                }
            }
        }
        let alpha = alpha_p.min(alpha_d);
        if alpha.is_nan() || alpha <= 0.0 || !dz.iter().all(|v| v.is_finite()) {
            factorizer.recycle(llt);
            end = IpmEnd::Breakdown;
            break;
        }
        factorizer.recycle(llt);
        taken = (alpha_p, alpha_d);
        for i in 0..nz {
            z[i] += alpha_p * dz[i];
        }
        for r in 0..m {
            s[r] = (s[r] + alpha_p * ds[r]).max(f64::MIN_POSITIVE);
            lambda[r] = (lambda[r] + alpha_d * dl[r]).max(f64::MIN_POSITIVE);
        }
    }
    // A run that did not converge hands back the iterate nearest the targets.
    let mut last = None;
    if end != IpmEnd::Converged {
        if let Some((_, best, best_measures, _)) = kept.filter(|&(_, _, _, at)| at != pass) {
            last = Some(Iterate {
                z: std::mem::replace(z, best.z),
                s: std::mem::replace(s, best.s),
                lambda: std::mem::replace(lambda, best.lambda),
            });
            measures = best_measures;
        }
    }
    log::info!(
        "interior point: {end} after {iterations} iterations (gap {:.1e}, primal {:.1e}, \
         dual {:.1e})",
        measures[0],
        measures[1],
        measures[2]
    );
    IpmRun {
        end,
        iterations,
        gap: measures[0],
        primal: measures[1],
        dual: measures[2],
        last,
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

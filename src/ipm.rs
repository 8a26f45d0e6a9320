//! A primal-dual interior-point method on the normal equations of the reduced problem: the
//! starting point of the exact mode.
//!
//! For `min 1/2 κ|θ|² - δ·θ`, `θ = R z + a`, the slacks `s = θ > 0` and multipliers `λ > 0`
//! follow Mehrotra's predictor-corrector. Eliminating `s` and `λ` leaves one system per solve,
//!
//! ```text
//! Rᵀ diag(κ + λ/s) R · dz = -r_d - Rᵀ((r_c + λ r_p) / s),
//! ```
//!
//! with `r_d = Rᵀ(κθ - δ - λ)`, `r_p = R z + a - s`, `r_c` the complementarity target. The matrix
//! has the pattern of `RᵀR` at every iteration, so faer's symbolic analysis is done once and each
//! iteration costs one numeric Cholesky factorization of a `2n × 2n` matrix — against clarabel's
//! quasi-definite `LDLᵀ` of the `(2n + 2E)`-row KKT matrix of the lifted form. Near the end the
//! weights `λ/s` span many decades; a factorization that fails is retried with a small diagonal
//! shift (see [`crate::normal::Factorizer::factor`]), which only changes the step, not the
//! residuals that decide convergence.
//!
//! # Step lengths
//! The primal `(z, s)` and the dual `λ` each move by the largest length (times 0.99) that keeps
//! their own vector positive, as in linear programming: the rows that must open (`λ → 0`) no
//! longer hold back the primal step, nor the rows that must shut the dual one. The primal
//! residual still falls by `1 - α_p`; the dual one by `1 - α_d` up to `(α_p - α_d) κ RᵀR dz`,
//! which vanishes as `κ = s/d → 0` (the problem's LP limit) and is kept within the residual a
//! common step would leave plus the current gap by cutting the longer step. Measured with the
//! floor below against the code before both (one common length, no floor): `python
//! benches/exact_sweep.py --interior --sizes 16,24,32` 1,519 iterations against 1,666 (every
//! box converged either way); `python benches/exact_sweep.py` (exact mode, 89 boxes, all
//! verified either way) 2,836 factorizations against 3,210 (2,898 with separate lengths and
//! no floor, a temporary build).
//!
//! # The target's floor
//! The centring target `σμ` is kept at or above a tenth of the `μ` of the gap asked for. Without
//! the floor the last steps overshot that gap by decades while the rounding of each Newton
//! solve, which grows with the weights `λ/s ~ 1/μ`, drove the dual residual up: on the default
//! scene with `d = 1`, asked for 1e-10, the gap fell from 1.4e-10 to 1.5e-12 in one step and
//! on to 1e-16 while the dual residual rose from 2e-11 to 2e-5, and the run stalled (`auto`
//! then went on in clarabel). `python benches/exact_sweep.py --interior` at `--d 1e4`, `1`
//! and `0.01`: the interior point converges on all 89 feasible boxes at each, against 87, 76
//! and 65 before both changes.
//!
//! # Iterations and size
//! The iterations grow with the box (49 on `examples/scenes/shear-box-100.toml`, 93 on
//! `-316`, more than 200 on `-1000`): one to ten nearly shut rows at a time cut each step, and
//! they lie on a front that moves in from the walls. It comes from the degenerate multipliers
//! (the central path goes to the analytic centre of the many valid ones), not from the start:
//! with the dual regularized (`½ρ|λ|²`, another problem) the iterations fell threefold.
//! docs/exact-history.md, eleventh session, has the trace and what was tried.

use crate::normal::Factorizer;
use crate::problem::Problem;
use crate::solve::inf_norm as inf;

/// The iterate of the interior-point method; [`solve`] continues from it, so a run to a loose
/// tolerance can be resumed to a tighter one.
#[derive(Debug, Clone, PartialEq)]
pub struct Iterate {
    /// `z̃`.
    pub z: Vec<f64>,
    /// Slacks `s > 0` (`= θ̃` at convergence).
    pub s: Vec<f64>,
    /// `λ̃ > 0`.
    pub lambda: Vec<f64>,
}

impl Iterate {
    /// The default start, in the interior at the scale of the data: `z = 0`,
    /// `s = max(θ(0), 0) + 1` (θ ~ 1 in wall units), `λ = 1` (λ ~ δ ~ 1).
    pub fn start(problem: &Problem) -> Self {
        Self::start_scaled(problem, 1.0)
    }

    /// The default start with `scale` in place of 1: `s = max(θ(0), 0) + scale`, `λ = scale`.
    pub fn start_scaled(problem: &Problem, scale: f64) -> Self {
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

    /// A start on the central path's level `mu` near a given `(z, λ)` (a load step's start
    /// whose crossover failed): `z` as given and, on each row, the larger of `max(θ_r, 0)` and
    /// `max(λ_r, 0)` kept (at least `√mu`) and the other set to `mu` over it, so that every
    /// `s_r λ_r = mu`. The residuals `s - θ` and of stationarity are then of the order of
    /// `√mu`.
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

/// The scale of the interior point's second cold start ([`Iterate::start_scaled`]:
/// slacks and multipliers `100` in place of 1), when the default start jammed (stalled with
/// no progress above the rounding gap): in the exact mode and in `solver = "ipm"`
/// (`crate::solve::solve_ipm`). Measured on the two uncertified exact runs of
/// `granet stress --cases 1000 --seed 8` (cases 47 and 678, `κ` 1.8e-7 and 9.5e-12: nearly
/// linear programs whose multipliers reach 2,004 and 1,499 along force chains, against the
/// default start's 1): from the default start the steps shrank to 1e-2 from the sixth
/// iteration while the largest weight `λ/s` grew to 7.5e11, and the run stalled at a gap of
/// 3e-3; with slacks and multipliers both 10, 30, 100 or 1,000 each verifies, with
/// multipliers of 3 and slacks of 1 case 678 still jams (`granet stress --seed 8 --scene 47 >
/// case.toml && granet run case.toml`, the start's scales set by a temporary switch).
pub const RESCALED_START: f64 = 100.0;

/// How the interior-point method ended.
#[derive(Debug, Clone, PartialEq)]
pub struct IpmOutcome {
    /// Residuals below the tolerance.
    pub converged: bool,
    /// Iterations of this call (one numeric factorization each).
    pub iterations: u32,
    /// Why it stopped.
    pub detail: String,
    /// The last iterate, when it is not the one left in the caller's point (a run that did not
    /// converge leaves the iterate nearest the targets there).
    pub last: Option<Iterate>,
    /// It stalled with the gap above `ROUNDING_GAP` (1e-6; "no progress"): the steps shrank long
    /// before rounding could stop them, the iterates jammed against the boundary off the
    /// central path. A start at another scale may converge ([`Iterate::start_scaled`]).
    pub jammed: bool,
    /// It stopped at the iteration cap, still making progress (no stall, no divergence): a run
    /// resumed from the last iterate goes on where it stopped.
    pub capped: bool,
}

/// The fraction of the step to the boundary of the positive orthant that is taken (0.9–0.999
/// measured alike on the 10⁴ shear box: 42–44 iterations to 1e-8).
const STEP_FRACTION: f64 = 0.99;

/// Centrality correctors per iteration at most (Gondzio).
const CORRECTORS: usize = 2;

/// Primal and dual residuals are not asked below this (their rounding floor on these
/// problems is 1e-13 to 1e-12 relative).
const RESIDUAL_FLOOR: f64 = 1e-12;

/// Iterations without halving the complementarity gap (10 % above [`ROUNDING_GAP`]) before the
/// method gives up (the gap, not the residuals at their floor, separates active from open rows
/// for the crossover).
const STALL_ITERATIONS: u32 = 15;

/// The relative gap below which rounding can stop its decrease (well above double precision:
/// the weights `λ/s` already span many decades there).
const ROUNDING_GAP: f64 = 1e-6;

/// The centring target `σμ` is kept at or above this fraction of the `μ` of the gap asked for
/// (module doc, "The target's floor").
const GAP_FLOOR: f64 = 0.1;

/// Iterates beyond this (scaled units, where the data are O(1)) count as diverging.
const DIVERGED: f64 = 1e12;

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

/// Runs the interior-point method to relative residuals `tolerance` (primal against the wall
/// scale, stationarity against its largest term, the duality gap `sᵀλ` against the objective,
/// as clarabel measures them). A run that does not converge (a stall, the cap) leaves in
/// `point` the iterate nearest those targets, not the last one.
///
/// # Examples
/// ```
/// use granet::{ipm, normal::Factorizer, Built, Scene};
///
/// let scene = Scene::default_scene();
/// let built = Built::new(&scene)?;
/// let problem = built.assemble(&scene);
/// let mut point = ipm::Iterate::start(&problem);
/// let out = ipm::solve(&problem, &mut point, 1e-10, 200, &mut Factorizer::new(&problem));
/// assert!(out.converged, "{}", out.detail);
/// # Ok::<(), granet::Error>(())
/// ```
///
/// # Runtime
/// One numeric sparse Cholesky factorization of a matrix with the pattern of `RᵀR` and a few
/// triangular solves per iteration; typically 20–40 iterations on these degenerate problems.
pub fn solve(
    problem: &Problem,
    point: &mut Iterate,
    tolerance: f64,
    max_iterations: u32,
    factorizer: &mut Factorizer,
) -> IpmOutcome {
    solve_to(
        problem,
        point,
        tolerance,
        tolerance,
        max_iterations,
        factorizer,
    )
}

/// As [`solve`], with the duality gap asked to `gap_target` and the primal and dual residuals to
/// `residual` (not below their rounding floor of 1e-12): the exact mode resumes an iterate
/// whose residuals are at 1e-10 to smaller gaps, which is what separates the active rows from
/// the open ones.
pub fn solve_to(
    problem: &Problem,
    point: &mut Iterate,
    gap_target: f64,
    residual: f64,
    max_iterations: u32,
    factorizer: &mut Factorizer,
) -> IpmOutcome {
    run(
        problem,
        point,
        gap_target,
        residual,
        max_iterations,
        factorizer,
        None,
    )
}

/// A point of the constraint set `R z + a >= 0` to `tolerance` (the violation
/// `max(0, -min θ) / max(1, |θ|_∞)`, as [`crate::solve::kkt_residuals`] measures the primal
/// residual), looked for by the interior point on `problem` from the default start: it stops
/// at the first iterate whose `z` itself satisfies the constraints so. Every iterate keeps its
/// slacks `s > 0` and the primal residual `θ - s` falls by `1 - α_p` at each step, so when the
/// set has an interior a few steps find a point. Returns `z` and the iterations, or the reason
/// when the iterations run out first or the run ends otherwise (an empty set makes the iterates
/// diverge; that proves nothing, and clarabel's certificate of infeasibility is what the caller
/// asks next).
///
/// # Examples
/// ```
/// use granet::{ipm, normal::Factorizer, Built, Scene};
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
/// That of [`solve`] for the iterations it takes (one numeric Cholesky factorization each).
pub fn feasible_point(
    problem: &Problem,
    tolerance: f64,
    max_iterations: u32,
    factorizer: &mut Factorizer,
) -> Result<(Vec<f64>, u32), String> {
    let mut point = Iterate::start(problem);
    let out = run(
        problem,
        &mut point,
        tolerance,
        tolerance,
        max_iterations,
        factorizer,
        Some(tolerance),
    );
    if violation(&problem.theta(&point.z)) <= tolerance {
        Ok((point.z, out.iterations))
    } else {
        Err(format!(
            "no point of the constraint set in {} interior-point iterations ({})",
            out.iterations, out.detail
        ))
    }
}

/// `max(0, -min θ) / max(1, |θ|_∞)`, the primal residual of [`crate::solve::kkt_residuals`];
/// NaN reads as infinite.
fn violation(theta: &[f64]) -> f64 {
    if !theta.iter().all(|t| t.is_finite()) {
        return f64::INFINITY;
    }
    theta.iter().fold(0.0f64, |m, &t| m.max(-t)) / 1.0f64.max(inf(theta))
}

/// The interior-point iterations of [`solve_to`]; with `feasible = Some(tolerance)` they stop
/// at the first iterate whose `z` satisfies the constraints to that tolerance
/// ([`feasible_point`]).
fn run(
    problem: &Problem,
    point: &mut Iterate,
    gap_target: f64,
    residual: f64,
    max_iterations: u32,
    factorizer: &mut Factorizer,
    feasible: Option<f64>,
) -> IpmOutcome {
    let m = problem.rows.len();
    let nz = problem.unknowns();
    let kappa = problem.kappa;
    let delta = &problem.delta_scaled;
    let Iterate { z, s, lambda } = point;
    let mut detail = String::from("iteration cap reached");
    let mut jammed = false;
    let mut capped = false;
    let mut best_merit = f64::INFINITY;
    let mut since_best = 0;
    let mut converged = false;
    let mut iterations = 0;
    // The iterate nearest the targets so far, its merit and the pass of the loop it was
    // evaluated in: where a run that does not converge ends (see `merit` below). The last
    // iterate is the one evaluated in the last pass (every update ends a pass).
    let mut kept: Option<(f64, Iterate, u32)> = None;
    let mut pass = 0u32;
    // The last step's primal and dual lengths, for `-vv`.
    let mut taken = (0.0, 0.0);
    loop {
        pass += 1;
        let theta = problem.theta(z);
        if feasible.is_some_and(|tolerance| violation(&theta) <= tolerance) {
            converged = true;
            detail = "a point of the constraint set".into();
            break;
        }
        let rd_rows: Vec<f64> = (0..m)
            .map(|r| kappa * theta[r] - delta[r] - lambda[r])
            .collect();
        let rd = problem.rt_mul(&rd_rows);
        let rp: Vec<f64> = (0..m).map(|r| theta[r] - s[r]).collect();
        let mu = s.iter().zip(lambda.iter()).map(|(a, b)| a * b).sum::<f64>() / m.max(1) as f64;
        let kt: Vec<f64> = theta.iter().map(|t| kappa * t).collect();
        let term = crate::solve::stationarity_scale(problem, &kt, lambda);
        let primal = inf(&rp) / 1.0f64.max(inf(&theta));
        let dual = inf(&rd) / term;
        // The duality gap sᵀλ relative to the objective, as clarabel measures it, so that one
        // tolerance means the same for both solvers.
        let objective: f64 = (0..m)
            .map(|r| 0.5 * kappa * theta[r] * theta[r] - delta[r] * theta[r])
            .sum();
        let gap = mu * m as f64 / 1.0f64.max(objective.abs());
        log::debug!(
            "interior point {iterations}: gap {gap:.1e}, primal {primal:.1e}, dual {dual:.1e}, \
             last steps {:.3} (primal) {:.3} (dual)",
            taken.0,
            taken.1
        );
        // The gap goes to its target; the residuals stop at their rounding floor.
        let floor = residual.max(RESIDUAL_FLOOR);
        if primal <= floor && dual <= floor && gap <= gap_target {
            converged = true;
            detail = "converged".into();
            break;
        }
        // How far from the targets, each measure against its own: the gap until the residuals
        // grow past theirs. On hard large boxes they do: the disordered 316 × 316 box of
        // `granet bench warm --sizes 100000` (`granet run` on it with `exact = true`, traced
        // with a temporary probe) had its dual residual at 4e-12 at a gap of 3e-3, 1.5e-9 at
        // 1e-9 and 2.9e-6 at 3e-15 (each Newton solve's rounding grows with the weights λ/s,
        // and nothing in the step brings it back down).
        let merit = (primal / floor).max(dual / floor).max(gap / gap_target);
        if kept.as_ref().is_none_or(|(q, _, _)| merit < *q) {
            kept = Some((
                merit,
                Iterate {
                    z: z.clone(),
                    s: s.clone(),
                    lambda: lambda.clone(),
                },
                pass,
            ));
        }
        // Progress: the merit halves within STALL_ITERATIONS once the gap is small enough for
        // rounding to stop it; above that, 10 % is progress. Large boxes take slow steps well
        // before rounding matters: at N = 10⁶ the gap fell from 1 to 0.17 in 47 iterations, and
        // demanding a halving called that a rounding stall (`auto` then handed a million
        // particles to clarabel; `granet run examples/scenes/shear-box-1000.toml` with
        // `solver = "ipm"`, tolerance 1e-6, before this rule).
        let needed = if gap < ROUNDING_GAP { 0.5 } else { 0.9 };
        if merit < needed * best_merit {
            best_merit = merit;
            since_best = 0;
        } else {
            since_best += 1;
            if since_best >= STALL_ITERATIONS {
                jammed = gap >= ROUNDING_GAP;
                let why = if jammed { "no progress" } else { "rounding" };
                detail = format!(
                    "stalled at primal {primal:.1e}, dual {dual:.1e}, gap {gap:.1e} ({why})"
                );
                break;
            }
        }
        if iterations >= max_iterations {
            capped = true;
            break;
        }
        // λ or s without bound: no interior point converges (an empty or unbounded feasible
        // set); the caller's fallback decides which.
        if !(inf(lambda) < DIVERGED && inf(s) < DIVERGED) {
            detail = "the iterates diverge (the constraint set may be empty)".into();
            break;
        }
        iterations += 1;
        let weights: Vec<f64> = (0..m).map(|r| kappa + lambda[r] / s[r]).collect();
        let llt = match factorizer.factor(&weights) {
            Ok((llt, _)) => llt,
            Err(e) => {
                detail = e;
                break;
            }
        };
        // One Newton direction for the complementarity target r_c; `residuals: false` leaves
        // out r_d and r_p (a centrality corrector).
        let solve_for = |rc: &[f64], residuals: bool| -> (Vec<f64>, Vec<f64>, Vec<f64>) {
            let w = if residuals { 1.0 } else { 0.0 };
            let rows: Vec<f64> = (0..m)
                .map(|r| (rc[r] + w * lambda[r] * rp[r]) / s[r])
                .collect();
            let rt = problem.rt_mul(&rows);
            let rhs: Vec<f64> = (0..nz).map(|k| -w * rd[k] - rt[k]).collect();
            let dz = llt.solve(&rhs);
            let rdz = problem.r_mul(&dz);
            let ds: Vec<f64> = (0..m).map(|r| rdz[r] + w * rp[r]).collect();
            let dl: Vec<f64> = (0..m)
                .map(|r| -(rc[r] + lambda[r] * ds[r]) / s[r])
                .collect();
            (dz, ds, dl)
        };
        let rc_aff: Vec<f64> = (0..m).map(|r| s[r] * lambda[r]).collect();
        let direction = |rc: &[f64]| solve_for(rc, true);
        let (_, ds_a, dl_a) = direction(&rc_aff);
        // The primal (z, s) and the dual (λ) take steps of their own lengths, each to its own
        // boundary (module doc, "Step lengths").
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
        // The centring target, not below a tenth of the gap asked for (module doc, "The
        // target's floor").
        let target = (centring * mu)
            .max(GAP_FLOOR * gap_target * 1.0f64.max(objective.abs()) / m.max(1) as f64);
        let rc: Vec<f64> = (0..m)
            .map(|r| s[r] * lambda[r] + ds_a[r] * dl_a[r] - target)
            .collect();
        let (mut dz, mut ds, mut dl) = direction(&rc);
        let step = |ds: &[f64], dl: &[f64]| steps(ds, dl, STEP_FRACTION);
        let (mut alpha_p, mut alpha_d) = step(&ds, &dl);
        // Gondzio's centrality correctors: push the products (s + α̃ ds)(λ + α̃ dλ) of a longer
        // trial step back into [0.1, 10] σμ; each costs two triangular solves, kept when the
        // step grows.
        for _ in 0..CORRECTORS {
            let alpha = alpha_p.min(alpha_d);
            if alpha >= 0.999 {
                break;
            }
            // The trial step doubles the current one (Gondzio's aspiration). Measured against
            // 1.5 α: 101 iterations against 117 at N = 10⁵ (58.8 s against 61.7 s whole run,
            // more correctors kept), 51 against 55 on the hex 10⁴ box, 59 against 60 on the
            // disordered one; `α + 0.2` gave 54 and 59.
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
            let minus_t: Vec<f64> = t.iter().map(|v| -v).collect();
            let (cz, cs, cl) = solve_for(&minus_t, false);
            let nds: Vec<f64> = ds.iter().zip(&cs).map(|(a, b)| a + b).collect();
            let ndl: Vec<f64> = dl.iter().zip(&cl).map(|(a, b)| a + b).collect();
            let (next_p, next_d) = step(&nds, &ndl);
            if next_p.min(next_d) < 1.01 * alpha {
                break;
            }
            (alpha_p, alpha_d) = (next_p, next_d);
            for k in 0..nz {
                dz[k] += cz[k];
            }
            ds = nds;
            dl = ndl;
        }
        // With κ > 0 unequal lengths leave `(α_p - α_d) κ RᵀR dz` in the dual residual: the
        // longer step is cut so that this term stays within the residual a common step would
        // leave plus the current gap (the dual residual need not fall faster than the gap; at
        // least a tenth of the residual asked for), each against the stationarity scale.
        // `ds - r_p = R dz` (the correctors' `ds` carry no `r_p`). Equal lengths leave nothing.
        if alpha_p != alpha_d {
            let kappa_rdz: Vec<f64> = (0..m).map(|r| kappa * (ds[r] - rp[r])).collect();
            let coupling = inf(&problem.rt_mul(&kappa_rdz));
            let allowed = (1.0 - alpha_p.min(alpha_d)) * inf(&rd) + gap.max(0.1 * floor) * term;
            if coupling * (alpha_p - alpha_d).abs() > allowed {
                let cut = allowed / coupling;
                if alpha_p > alpha_d {
                    alpha_p = alpha_d + cut;
                } else {
                    alpha_d = alpha_p + cut;
                }
            }
        }
        let alpha = alpha_p.min(alpha_d);
        if alpha.is_nan() || alpha <= 0.0 || !dz.iter().all(|v| v.is_finite()) {
            detail = "the step length fell to zero".into();
            break;
        }
        factorizer.recycle(llt);
        taken = (alpha_p, alpha_d);
        for k in 0..nz {
            z[k] += alpha_p * dz[k];
        }
        for r in 0..m {
            s[r] = (s[r] + alpha_p * ds[r]).max(f64::MIN_POSITIVE);
            lambda[r] = (lambda[r] + alpha_d * dl[r]).max(f64::MIN_POSITIVE);
        }
    }
    // A run that did not converge hands back the iterate nearest the targets, not the last
    // (when the last is the nearest, there is nothing else to hand back).
    let mut last = None;
    if !converged {
        if let Some((q, best, _)) = kept.filter(|&(_, _, at)| at != pass) {
            detail.push_str(&format!(
                "; the iterate nearest the targets is handed back (merit {q:.1e})"
            ));
            last = Some(Iterate {
                z: std::mem::replace(z, best.z),
                s: std::mem::replace(s, best.s),
                lambda: std::mem::replace(lambda, best.lambda),
            });
        }
    }
    log::info!("interior point: {detail} ({iterations} iterations)");
    IpmOutcome {
        converged,
        iterations,
        detail,
        last,
        jammed,
        capped,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The merit of `solve_to` (each measure against its target), recomputed here from the
    /// iterate alone.
    fn merit(problem: &Problem, point: &Iterate, gap_target: f64, residual: f64) -> f64 {
        let m = problem.rows.len();
        let theta = problem.theta(&point.z);
        let kt: Vec<f64> = theta.iter().map(|t| problem.kappa * t).collect();
        let rows: Vec<f64> = (0..m)
            .map(|r| kt[r] - problem.delta_scaled[r] - point.lambda[r])
            .collect();
        let scale = crate::solve::stationarity_scale(problem, &kt, &point.lambda);
        let dual = inf(&problem.rt_mul(&rows)) / scale;
        let rp: Vec<f64> = (0..m).map(|r| theta[r] - point.s[r]).collect();
        let primal = inf(&rp) / 1.0f64.max(inf(&theta));
        let objective: f64 = (0..m)
            .map(|r| 0.5 * problem.kappa * theta[r] * theta[r] - problem.delta_scaled[r] * theta[r])
            .sum();
        let sl: f64 = point.s.iter().zip(&point.lambda).map(|(a, b)| a * b).sum();
        let gap = sl / 1.0f64.max(objective.abs());
        let floor = residual.max(RESIDUAL_FLOOR);
        (primal / floor).max(dual / floor).max(gap / gap_target)
    }

    /// The interior point to 1e-10 on `problem` from the default start: the converged iterate
    /// and its iterations.
    fn converge(problem: &Problem) -> (Iterate, u32) {
        let mut point = Iterate::start(problem);
        let out = solve(
            problem,
            &mut point,
            1e-10,
            200,
            &mut Factorizer::new(problem),
        );
        assert!(out.converged, "{}", out.detail);
        (point, out.iterations)
    }

    /// Iterations of the interior point to 1e-10 on `scene`.
    fn iterations_to_converge(scene: &crate::Scene) -> u32 {
        let built = crate::Built::new(scene).expect("a valid box");
        converge(&built.assemble(scene)).1
    }

    /// A start near a given point lies on the central path's level `mu` (every `s_r λ_r = mu`,
    /// both positive) and keeps, on each row, the larger of the point's `θ_r` and `λ_r` (at
    /// least `√mu`): from the converged interior point of the default scene, the slacks and
    /// multipliers above `√mu` come back as they were; from the same `z` with every `λ = 0`
    /// (no row held) every slack is `max(θ, √mu)`.
    #[test]
    fn a_start_near_a_point_is_centred_and_keeps_the_larger_of_each_pair() {
        let scene = crate::Scene::default_scene();
        let built = crate::Built::new(&scene).expect("the default scene");
        let problem = built.assemble(&scene);
        let (point, _) = converge(&problem);
        let mu = 1e-8;
        let theta = problem.theta(&point.z);
        let near = Iterate::near(&problem, &point.z, &point.lambda, mu);
        assert_eq!(near.z, point.z);
        let mut kept = 0;
        for (r, &t) in theta.iter().enumerate() {
            let (s, l) = (near.s[r], near.lambda[r]);
            assert!(s > 0.0 && l > 0.0, "row {r}: s {s:e}, λ {l:e}");
            assert!(
                (s * l - mu).abs() <= 1e-12 * mu,
                "row {r}: s λ = {:e}",
                s * l
            );
            let larger = t.max(point.lambda[r]).max(mu.sqrt());
            assert_eq!(s.max(l), larger, "row {r}");
            kept += usize::from(larger > mu.sqrt());
        }
        assert!(kept > theta.len() / 2, "{kept} of {} rows", theta.len());
        let open = Iterate::near(&problem, &point.z, &vec![0.0; theta.len()], mu);
        for (r, &t) in theta.iter().enumerate() {
            assert_eq!(open.s[r], t.max(mu.sqrt()), "row {r}");
        }
    }

    /// The zero-objective problem of `scene` (A1's feasibility problem).
    fn feasibility(scene: &crate::Scene) -> Problem {
        let built = crate::Built::new(scene).expect("a valid scene");
        built.assemble(scene).without_objective()
    }

    /// A point of the constraint set is one: on shear boxes of 16² to 32² particles (hex and
    /// disordered) the point handed back satisfies `R z + a >= 0` to the tolerance, recomputed
    /// here from `z`, and is found in a few iterations (11 on the 10⁴ box of
    /// `examples/scenes/shear-box-100.toml`).
    #[test]
    fn a_feasible_point_satisfies_the_constraints() {
        for (side, jitter, poly) in [(16, 0.05, 0.0), (24, 0.2, 0.2), (32, 0.1, 0.0)] {
            let scene = crate::Scene::shear_box(side, 3, jitter, poly);
            let problem = feasibility(&scene);
            let mut factorizer = Factorizer::new(&problem);
            let (z, iterations) = feasible_point(&problem, 1e-8, 30, &mut factorizer)
                .unwrap_or_else(|e| panic!("{side}²: {e}"));
            let theta = problem.theta(&z);
            let worst = theta.iter().fold(0.0f64, |m, &t| m.max(-t)) / 1.0f64.max(inf(&theta));
            assert!(worst <= 1e-8, "{side}²: violation {worst:e}");
            assert!(iterations <= 20, "{side}²: {iterations} iterations");
        }
    }

    /// The centring target's floor. On the default scene with `d = 1` the gap fell from
    /// 1.4e-10 to 1.5e-12 in one step with the target unbounded, and on to 1e-16, while the
    /// dual residual rose from 2e-11 to 2e-5 (each solve's rounding grows with the weights
    /// `λ/s`): the run stalled after 29 iterations and `auto` went on in clarabel. With the
    /// floor it converges in 16 (checked with `GAP_FLOOR = 0`: it stalls again).
    #[test]
    fn the_gap_does_not_overshoot_while_the_dual_residual_grows() {
        let mut scene = crate::Scene::default_scene();
        scene.model.d = 1.0;
        assert!(iterations_to_converge(&scene) <= 20);
    }

    /// Primal and dual step lengths of their own: the hex 32² box of the sweep (seed 0,
    /// jitter 0.02) converges in 32 iterations, against 36 with one common length (checked).
    /// Over the 96 boxes of `python benches/exact_sweep.py --interior --sizes 16,24,32` the
    /// iterations fell from 1,666 to 1,519 (module doc, "Step lengths").
    #[test]
    fn separate_step_lengths_save_iterations() {
        let scene = crate::Scene::shear_box(32, 0, 0.02, 0.0);
        let iterations = iterations_to_converge(&scene);
        assert!(iterations <= 33, "{iterations} iterations");
    }

    /// A run that stops short hands back the iterate nearest the targets. With the gap asked
    /// to 1e-6 and the residuals to their rounding floor (1e-12), the last iterate of a longer
    /// run on this 20 × 20 box (the sweep's scene, seed 0, jitter 0.1, no polydispersity) is
    /// often worse than that of a shorter one: merit 6.4 after 22 iterations, 230 after 24, 7.5
    /// after 28 and 177 after 30, before the run stalls at 6 (the dual residual at its floor
    /// moves up and down). The merit of the returned iterate must not grow with the iteration
    /// cap. Handing back the last iterate instead fails this (checked; the box was chosen for
    /// it among boxes of 16² to 32², seeds 0–2, many of which show it). The last iterate,
    /// handed back apart, is another one and no nearer.
    #[test]
    fn a_run_that_stops_short_hands_back_its_nearest_iterate() {
        let scene = crate::Scene::shear_box(20, 0, 0.1, 0.0);
        let built = crate::Built::new(&scene).expect("a valid box");
        let problem = built.assemble(&scene);
        let mut factorizer = Factorizer::new(&problem);
        let (gap, residual) = (1e-6, 0.0);
        let mut last = f64::INFINITY;
        for cap in (16..=30).step_by(2) {
            let mut point = Iterate::start(&problem);
            let out = solve_to(&problem, &mut point, gap, residual, cap, &mut factorizer);
            let q = merit(&problem, &point, gap, residual);
            assert!(
                q <= last,
                "cap {cap}: merit {q:e} after {last:e} ({})",
                out.detail
            );
            last = q;
            // The last iterate comes back apart only when it is not the nearest one.
            if let Some(other) = &out.last {
                assert!(
                    other != &point,
                    "cap {cap}: the nearest iterate handed back twice"
                );
                assert!(merit(&problem, other, gap, residual) >= q, "cap {cap}");
            }
            if out.converged {
                assert!(q <= 1.0, "{q:e}");
                break;
            }
        }
    }
}

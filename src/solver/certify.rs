//! The certificate: the answer is the exact KKT point of the scene with its imposed elongations
//! `a` and pre-stress `δ` perturbed by at most `ε`, and the projection that finds such an answer
//! from an interior point.
//!
//! # The backward error
//! An answer is a displacement `z`, multipliers `λ >= 0` and a set `B` of solid rows. It is the
//! exact KKT point of the problem with data `a' = a + Δa`, `δ' = δ + Δδ` when
//!
//! ```text
//! θ'_B = 0,   θ'_N >= 0,   λ_N = 0,   Rᵀ(κθ' - δ' - λ) = 0,      θ' = R z + a',
//! ```
//!
//! which fixes `Δa_B = -θ_B(z)` (and `Δa_r = -θ_r` on an open row whose elongation is negative,
//! which then counts as solid with a zero reaction) and asks for a `Δδ` with
//! `RᵀΔδ = Rᵀ(κθ' - δ - λ)`. granet takes `Δδ = W R y` with `RᵀWR y` equal to that residual,
//! for the positive weights `W` of the projection's factor. The residual is formed in
//! double-double arithmetic, so that its rounding (the terms reach `|λ|_∞`, the residual is
//! far smaller) does not hide in it; what the solve leaves of it is carried into `ε` with the
//! solve's own gain. Then
//!
//! ```text
//! ε = max( |Δa|_∞ / max(s, |θ|_∞),  |Δδ|_∞ / max(|δ|_∞, κ|θ|_∞) ),
//! ```
//!
//! `s` the largest wall displacement (the length scale of the scaled problem), and the answer is
//! verified when `ε <= 1e-10` ([`super::settings::CertifySettings::tolerance`]). Each part is
//! relative to the size of the terms of the equation it perturbs: in a confined packing no
//! contact opens by more than `s`, and in one that the pre-stress pushes apart (elongations many
//! times the wall motion) the rounding of the displacements alone exceeds `1e-10 s`.
//!
//! # The projection
//! From an interior point `(z⁰, s, λ⁰)`, the rows with `λ⁰_r > c θ⁰_r` are *sure*: held shut
//! with a multiplier far above their elongation. One factorization of
//! `M = Σ_sure (λ⁰_r)² R_rᵀR_r + ω Σ_rest R_rᵀR_r` serves both sides of the projection of
//! Mehrotra and Ye onto the optimal face, in the interior point's own scaling (its weights
//! `λ/s` are `λ²/μ` on the central path):
//! - primal: `z¹` minimizes `Σ_sure (λ⁰_r θ_r)² + ω Σ_rest (R_r(z - z⁰))²`; where the sure rows
//!   hold every particle this is the `z` they determine, and every other row's elongation
//!   `θ_r(z¹)` is then known to rounding: rows within a tenth of the tolerance of zero join the
//!   solid set `B`, the others are broken;
//! - dual: `λ¹ = λ⁰ + (λ⁰)² R y` on the sure rows with `M y` the stationarity residual, which
//!   moves each multiplier in proportion to its square and so keeps the small ones positive.
//!
//! The weights of the rows that are not sure are tiny, so the same factor gives `Δδ`.

use super::ipm::Iterate;
use super::normal::{Factor, Factorizer};
use super::settings::CertifySettings;
use super::types::inf_norm as inf;
use crate::model::problem::Problem;

/// `a + b` as an unevaluated sum `(s, e)`, `s = fl(a + b)` (Knuth's two-sum).
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// `a b` as `(p, e)`, `p = fl(a b)`, exact with a fused multiply-add.
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

/// A double-double accumulator.
#[derive(Clone, Copy, Default)]
struct Dd(f64, f64);

impl Dd {
    fn add(&mut self, x: f64) {
        let (s, e) = two_sum(self.0, x);
        let (hi, lo) = two_sum(s, e + self.1);
        *self = Dd(hi, lo);
    }
    fn add_prod(&mut self, a: f64, b: f64) {
        let (p, e) = two_prod(a, b);
        self.add(p);
        self.add(e);
    }
    fn value(self) -> f64 {
        self.0 + self.1
    }
}

/// `Rᵀ v` for `v_r = Σ_k c_k x_k` given per row as terms `(c, x)`, in double-double.
fn rt_mul_dd(problem: &Problem, terms: impl Fn(usize, &mut Dd)) -> Vec<f64> {
    let mut out = vec![Dd::default(); problem.unknowns()];
    for (r, row) in problem.rows.iter().enumerate() {
        let mut v = Dd::default();
        terms(r, &mut v);
        let (hi, lo) = (v.0, v.1);
        for (end, sign) in [(row.to, 1.0), (row.from, -1.0)] {
            if let Some(k) = end {
                for (c, q) in [(2 * k, row.q.x), (2 * k + 1, row.q.y)] {
                    out[c].add_prod(sign * q, hi);
                    out[c].add_prod(sign * q, lo);
                }
            }
        }
    }
    out.into_iter().map(Dd::value).collect()
}

/// The backward error of an answer (module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct BackwardError {
    /// `|Δa|_∞ / max(s, |θ|_∞)`.
    pub imposed: f64,
    /// `|Δδ|_∞` relative to `max(|δ|_∞, κ|θ|_∞)`.
    pub prestress: f64,
    /// The solid rows: the given ones, and open rows whose elongation is not positive.
    pub solid: Vec<bool>,
    /// The multipliers of the certified answer (zero on open rows, negative ones set to zero).
    pub lambda: Vec<f64>,
    /// `Δã` per row (scaled units): `-θ̃_r` on the solid rows, zero on the others.
    pub delta_a: Vec<f64>,
    /// `Δδ̃` per row (scaled units).
    pub delta_delta: Vec<f64>,
}

impl BackwardError {
    /// `ε`, the larger of the two.
    pub fn epsilon(&self) -> f64 {
        self.imposed.max(self.prestress)
    }
}

/// A bound on the rounding of `θ_r(z)` as [`crate::model::problem::Row::dot`] forms it, plus `a_r`:
/// a few units in the last place of its terms.
fn rounding(problem: &Problem, z: &[f64], r: usize) -> f64 {
    let row = &problem.rows[r];
    let at = |k: Option<usize>, c: usize| k.map_or(0.0, |k| z[2 * k + c]);
    let dx = at(row.to, 0) - at(row.from, 0);
    let dy = at(row.to, 1) - at(row.from, 1);
    5.0 * f64::EPSILON * ((row.q.x * dx).abs() + (row.q.y * dy).abs() + problem.a_scaled[r].abs())
}

/// The length the imposed part of the backward error is relative to: the larger of the wall
/// motion (1 in scaled units) and the largest elongation `|θ|_∞` (module doc).
pub fn reach(theta: &[f64]) -> f64 {
    let largest = inf(theta);
    if largest.is_finite() {
        largest.max(1.0)
    } else {
        1.0
    }
}

/// `|Δa|_∞ / max(s, |θ|_∞)` of `z` (with `theta = θ(z)`) and the solid rows: the given ones and
/// the open rows whose elongation is not positive (module doc). The rounding of `θ(z)` counts
/// on the solid rows and on open rows whose elongation it could take below zero.
pub fn imposed_error(
    problem: &Problem,
    z: &[f64],
    theta: &[f64],
    solid: &[bool],
) -> (f64, Vec<bool>) {
    let mut solid = solid.to_vec();
    let mut imposed = 0.0f64;
    for r in 0..problem.rows.len() {
        if !solid[r] && theta[r] <= 0.0 {
            solid[r] = true;
        }
        let bound = rounding(problem, z, r);
        if solid[r] {
            imposed = imposed.max(theta[r].abs() + bound);
        } else if theta[r] <= bound {
            imposed = imposed.max(bound);
        }
    }
    let finite = theta.iter().all(|t| t.is_finite());
    (
        if finite {
            imposed / reach(theta)
        } else {
            f64::INFINITY
        },
        solid,
    )
}

/// Measures the backward error of `(z, λ)` with the solid rows `solid`; `Δδ` comes from
/// `factor`, a factor of `Rᵀ diag(weights) R` with positive weights.
///
/// # Runtime
/// `O(E)` and two to four solves with `factor`.
pub fn backward_error(
    problem: &Problem,
    z: &[f64],
    lambda: &[f64],
    solid: &[bool],
    factor: &Factor,
    weights: &[f64],
) -> BackwardError {
    let m = problem.rows.len();
    let theta = problem.theta(z);
    let (imposed, solid) = imposed_error(problem, z, &theta, solid);
    let mut lambda: Vec<f64> = lambda.to_vec();
    let mut shifted = vec![0.0; m];
    for r in 0..m {
        if solid[r] {
            lambda[r] = lambda[r].max(0.0);
        } else {
            shifted[r] = theta[r];
            lambda[r] = 0.0;
        }
    }
    let kappa = problem.kappa;
    let delta = &problem.delta_scaled;
    let residual = rt_mul_dd(problem, |r, v| {
        v.add_prod(kappa, shifted[r]);
        v.add(-delta[r]);
        v.add(-lambda[r]);
    });
    let scale = inf(delta).max(kappa * inf(&theta)).max(f64::MIN_POSITIVE);
    // Δδ = W R y, refined against the residual in double-double.
    let mut change = vec![0.0; m];
    let mut left = residual.clone();
    for _ in 0..3 {
        if inf(&left) == 0.0 {
            break;
        }
        let y = factor.solve(&left);
        let ry = problem.r_mul(&y);
        for r in 0..m {
            change[r] += weights[r] * ry[r];
        }
        left = rt_mul_dd(problem, |r, v| {
            v.add(-change[r]);
        })
        .iter()
        .zip(&residual)
        .map(|(a, b)| a + b)
        .collect();
        if inf(&left) <= 1e-6 * inf(&residual) {
            break;
        }
    }
    let gain = if inf(&residual) > 0.0 {
        inf(&change) / inf(&residual)
    } else {
        1.0
    };
    // The open rows' elongations enter the residual rounded; `κ` times that rounding is a
    // `Δδ` of its own.
    let rounded = (0..m)
        .filter(|&r| !solid[r])
        .map(|r| kappa * rounding(problem, z, r))
        .fold(0.0, f64::max);
    let prestress = (inf(&change) + gain.max(1.0) * inf(&left) + rounded) / scale;
    let finite = z.iter().chain(&lambda).all(|v| v.is_finite());
    let delta_a = (0..m)
        .map(|r| if solid[r] { -theta[r] } else { 0.0 })
        .collect();
    BackwardError {
        imposed: if finite { imposed } else { f64::INFINITY },
        prestress: if finite && prestress.is_finite() {
            prestress
        } else {
            f64::INFINITY
        },
        solid,
        lambda,
        delta_a,
        delta_delta: change,
    }
}

/// Recomputes the certificate of a returned answer from scratch: its backward error with the
/// solid rows of `solution` (those it certified, or, for an answer without them, the rows
/// whose multiplier exceeds their elongation), `Δδ` from one factorization of `RᵀR`. `None`
/// when `RᵀR` does not factor.
///
/// # Examples
/// ```
/// use granet::solver::{self, Settings};
/// use granet::unstable::solver::{certify, normal::Factorizer};
/// use granet::{Built, Scene};
///
/// let scene = Scene::default_scene();
/// let built = Built::new(&scene)?;
/// let problem = built.assemble(&scene);
/// let solution = solver::solve(&problem, &Settings::default(), None, &mut Factorizer::new(&problem));
/// let again = certify::recheck(&problem, &solution).expect("RᵀR factors");
/// assert!(again.epsilon() <= 1e-10);
/// # Ok::<(), granet::Error>(())
/// ```
///
/// # Runtime
/// One numeric Cholesky factorization of `RᵀR` (its symbolic analysis too) and a few solves.
pub fn recheck(problem: &Problem, solution: &super::types::Solution) -> Option<BackwardError> {
    let m = problem.rows.len();
    let solid = solution.solid.clone().unwrap_or_else(|| {
        (0..m)
            .map(|r| solution.lambda[r] > solution.theta[r])
            .collect()
    });
    let ones = vec![1.0; m];
    let mut factorizer = Factorizer::new(problem);
    factorizer.pin_free_directions();
    let (factor, _) = factorizer.factor(&ones).ok()?;
    Some(backward_error(
        problem,
        &solution.z,
        &solution.lambda,
        &solid,
        &factor,
        &ones,
    ))
}

/// The answer of a [`face_solve`]: the minimizer on the face of the rows held shut and its
/// multipliers.
pub struct Face {
    /// `z` on the face.
    pub z: Vec<f64>,
    /// `λ` (zero off the face, negative ones set to zero).
    pub lambda: Vec<f64>,
    /// The rows held shut (the given ones, those that came out closed, less those whose
    /// multiplier came out negative).
    pub solid: Vec<bool>,
    /// Numeric factorizations.
    pub factorizations: usize,
    /// Solves with those factors.
    pub solves: usize,
    /// The last factor and its weights (positive on every row), for [`backward_error`].
    pub factor: (Factor, Vec<f64>),
}

/// Minimizes the objective on the face `θ_B = 0` of the rows `solid` by the method of
/// multipliers from `(z, λ)`: each solve minimizes `f(θ) - μ·θ_B + ρ/2 |θ_B|²` with one
/// factor of `Rᵀ diag(κ + ρ 1_B) R`, then `μ_B -= ρ θ_B`. Where the rows held shut do not
/// determine every particle (a packing the walls do not confine, a rattler, a free direction),
/// the displacements along the face must minimize the energy, which the projection's primal
/// side does not ask; the face solve does. Open rows that come out closed join the face, rows
/// whose multiplier comes out negative leave it, and the face is solved again, up to
/// `settings.face_rounds` factorizations. `None` when a matrix does not factor.
///
/// # Runtime
/// One numeric factorization a round and a few refined solves with it.
pub fn face_solve(
    problem: &Problem,
    z: &[f64],
    lambda: &[f64],
    solid: &[bool],
    settings: &CertifySettings,
    factorizer: &mut Factorizer,
) -> Option<Face> {
    let m = problem.rows.len();
    let kappa = problem.kappa;
    let rho = settings.face_penalty * kappa;
    let mut solid = solid.to_vec();
    let mut z = z.to_vec();
    let mut mu: Vec<f64> = (0..m)
        .map(|r| if solid[r] { lambda[r].max(0.0) } else { 0.0 })
        .collect();
    let size = inf(&problem.rt_mul(&problem.delta_scaled)).max(f64::MIN_POSITIVE);
    let mut factorizations = 0;
    let mut solves = 0;
    loop {
        let weights: Vec<f64> = (0..m)
            .map(|r| if solid[r] { kappa + rho } else { kappa })
            .collect();
        let (factor, _) = factorizer.factor(&weights).ok()?;
        factorizations += 1;
        let mut theta = problem.theta(&z);
        let cut = settings.solid_share * settings.tolerance * reach(&theta);
        let round = FaceRound {
            problem,
            factor: &factor,
            weights: &weights,
            settings,
            rho,
            size,
        };
        let (round_solves, trail) = round.descend(&solid, &mut z, &mut theta, &mut mu);
        solves += round_solves;
        let closed: Vec<usize> = (0..m).filter(|&r| !solid[r] && theta[r] < -cut).collect();
        let pulling: Vec<usize> = (0..m).filter(|&r| solid[r] && mu[r] < 0.0).collect();
        log::debug!(
            "face solve, round {factorizations}: {} rows held, {} open rows closed, {} held rows \
             pulling, |θ_B| {:.1e}, stationarity {:?}",
            solid.iter().filter(|&&s| s).count(),
            closed.len(),
            pulling.len(),
            (0..m)
                .filter(|&r| solid[r])
                .fold(0.0f64, |a, r| a.max(theta[r].abs())),
            trail.iter().map(|t| format!("{t:.1e}")).collect::<Vec<_>>()
        );
        let done = closed.is_empty() && pulling.is_empty();
        if done || factorizations >= settings.face_rounds {
            let (lambda, held_solves) = round.multipliers(&mut solid, &theta, &mu, cut);
            solves += held_solves;
            return Some(Face {
                z,
                lambda,
                solid,
                factorizations,
                solves,
                factor: (factor, weights),
            });
        }
        factorizer.recycle(factor);
        for r in closed {
            solid[r] = true;
        }
        for r in pulling {
            solid[r] = false;
            mu[r] = 0.0;
        }
    }
}

/// One round of the face solve: its factor and weights.
struct FaceRound<'a> {
    problem: &'a Problem,
    factor: &'a Factor,
    weights: &'a [f64],
    settings: &'a CertifySettings,
    rho: f64,
    /// The size of the terms of the stationarity residual.
    size: f64,
}

impl FaceRound<'_> {
    /// The method of multipliers with this factor: Newton steps on `f(θ) - μ·θ_B + ρ/2 |θ_B|²`
    /// and `μ_B -= ρ θ_B`, until stationarity reaches a small share of the tolerance or stops
    /// improving. Returns the solves and the stationarity of each step (relative).
    fn descend(
        &self,
        solid: &[bool],
        z: &mut [f64],
        theta: &mut Vec<f64>,
        mu: &mut [f64],
    ) -> (usize, Vec<f64>) {
        let (problem, factor, weights) = (self.problem, self.factor, self.weights);
        let (settings, rho, size) = (self.settings, self.rho, self.size);
        let m = problem.rows.len();
        let kappa = problem.kappa;
        let mut solves = 0;
        let mut last = f64::INFINITY;
        let mut trail = Vec::new();
        for _ in 0..settings.face_solves {
            let gradient: Vec<f64> = (0..m)
                .map(|r| {
                    let g = kappa * theta[r] - problem.delta_scaled[r];
                    if solid[r] {
                        g - mu[r] + rho * theta[r]
                    } else {
                        g
                    }
                })
                .collect();
            let rhs: Vec<f64> = problem.rt_mul(&gradient).iter().map(|g| -g).collect();
            // Stationarity to a small share of the tolerance, or no more progress.
            let now = inf(&rhs);
            trail.push(now / size);
            if now <= 1e-3 * settings.tolerance * size || now > 0.5 * last {
                break;
            }
            last = now;
            let dz = weighted_solve(problem, factor, weights, &rhs, settings.refinements);
            solves += 1;
            z.iter_mut().zip(&dz).for_each(|(a, b)| *a += b);
            *theta = problem.theta(z);
            for r in 0..m {
                if solid[r] {
                    mu[r] -= rho * theta[r];
                }
            }
        }
        (solves, trail)
    }

    /// The multipliers of the rows held shut when the face is done: `μ_B`, then what
    /// stationarity still misses taken up by them in proportion to their weights; every row
    /// within `cut` of zero joins `solid`. Returns `λ` and the solves.
    fn multipliers(
        &self,
        solid: &mut [bool],
        theta: &[f64],
        mu: &[f64],
        cut: f64,
    ) -> (Vec<f64>, usize) {
        let (problem, factor, weights, settings) =
            (self.problem, self.factor, self.weights, self.settings);
        let m = problem.rows.len();
        let kappa = problem.kappa;
        let mut solves = 0;
        // The multiplier updates carry the rounding of `θ_B` times `ρ`; what stationarity
        // still misses with the face shut is taken up by the held rows' multipliers, in
        // proportion to their weights (the dual side of the projection, with this factor).
        let mut lambda: Vec<f64> = (0..m)
            .map(|r| if solid[r] { mu[r].max(0.0) } else { 0.0 })
            .collect();
        // As in the projection, every row within a share of the tolerance of zero is solid.
        for r in 0..m {
            if !solid[r] && theta[r] <= cut {
                solid[r] = true;
            }
        }
        for _ in 0..2 {
            let residual = rt_mul_dd(problem, |r, v| {
                if !solid[r] {
                    v.add_prod(kappa, theta[r]);
                }
                v.add(-problem.delta_scaled[r]);
                v.add(-lambda[r]);
            });
            let y = weighted_solve(problem, factor, weights, &residual, settings.refinements);
            solves += 1;
            let ry = problem.r_mul(&y);
            for r in 0..m {
                if solid[r] {
                    lambda[r] = (lambda[r] + weights[r] * ry[r]).max(0.0);
                }
            }
        }
        (lambda, solves)
    }
}

/// The projection of an interior point onto the optimal face (module doc).
pub struct Projection {
    /// `z¹`.
    pub z: Vec<f64>,
    /// `λ¹` (zero on broken rows).
    pub lambda: Vec<f64>,
    /// The solid rows.
    pub solid: Vec<bool>,
    /// The sure rows.
    pub sure: usize,
    /// Numeric factorizations.
    pub factorizations: usize,
    /// Solves with those factors.
    pub solves: usize,
    /// The last dual factor and its weights (positive on every row): a first `Δδ` for
    /// [`backward_error`] at no further factorization.
    pub dual: Option<(Factor, Vec<f64>)>,
}

/// `Σ_r w_r R_rᵀ(R_r x)` minimized by Newton steps with `factor`: the solve of
/// `M x = rhs` refined against the rows' weights.
fn weighted_solve(
    problem: &Problem,
    factor: &Factor,
    weights: &[f64],
    rhs: &[f64],
    rounds: usize,
) -> Vec<f64> {
    super::normal::refined_solve(problem, factor, weights, rhs, rounds)
}

/// The sure rows of an interior point: a multiplier above `ratio` times the elongation.
pub fn sure_rows(problem: &Problem, point: &Iterate, ratio: f64) -> Vec<bool> {
    problem
        .theta(&point.z)
        .iter()
        .zip(&point.lambda)
        .map(|(&t, &l)| l > ratio * t.max(0.0))
        .collect()
}

/// Projects `point` onto the optimal face from its `sure` rows (module doc): one
/// factorization for the primal side (and one more for each round in which sure rows come out
/// open), one for the dual side on the rows that carry a multiplier, and one more for each
/// round in which some of those multipliers turn negative (they leave). The dual side is
/// skipped when the primal side leaves the solid rows further open than the tolerance: such an
/// answer cannot verify. `None` when a matrix does not factor.
pub fn project(
    problem: &Problem,
    point: &Iterate,
    sure: Vec<bool>,
    settings: &CertifySettings,
    factorizer: &mut Factorizer,
) -> Option<Projection> {
    let metric = Metric {
        lambda: &point.lambda,
        omega: settings.free_weight,
    };
    let primal = primal_side(problem, &point.z, sure, settings, factorizer, &metric)?;
    let (imposed, _) = imposed_error(problem, &primal.z, &primal.theta, &primal.solid);
    let sure = primal.sure.iter().filter(|&&s| s).count();
    let mut lambda: Vec<f64> = (0..problem.rows.len())
        .map(|r| {
            if primal.solid[r] {
                point.lambda[r].max(0.0)
            } else {
                0.0
            }
        })
        .collect();
    let (mut factorizations, mut solves, mut dual) = (primal.factorizations, primal.solves, None);
    if imposed <= settings.tolerance {
        let side = dual_side(problem, &primal, &mut lambda, settings, factorizer, &metric)?;
        factorizations += side.factorizations;
        solves += side.solves;
        dual = side.factor;
    }
    Some(Projection {
        z: primal.z,
        lambda,
        solid: primal.solid,
        sure,
        factorizations,
        solves,
        dual,
    })
}

/// The weights of the projection's least squares: `(λ⁰_r)²` on the rows of a support (at
/// least `ω`), `ω` on the others.
struct Metric<'a> {
    /// The interior point's multipliers `λ⁰`.
    lambda: &'a [f64],
    /// `ω`, the weight of the rows outside the support.
    omega: f64,
}

impl Metric<'_> {
    fn weights(&self, support: &[bool]) -> Vec<f64> {
        support
            .iter()
            .zip(self.lambda)
            .map(|(&s, &l)| {
                if s {
                    (l * l).max(self.omega)
                } else {
                    self.omega
                }
            })
            .collect()
    }
}

/// What the primal side of a projection gives: `z¹`, its elongations, the rows decided solid,
/// and the sure rows that stayed sure.
struct PrimalSide {
    z: Vec<f64>,
    theta: Vec<f64>,
    solid: Vec<bool>,
    sure: Vec<bool>,
    factorizations: usize,
    solves: usize,
}

/// The primal side: `z` minimizing `Σ_sure (λ⁰θ)² + ω Σ_rest (R(z - z⁰))²`, one Newton step
/// refined. A sure row that comes out open (its elongation was not zero in truth, and the
/// least squares spread it over its neighbours) leaves, and the rest is solved again.
fn primal_side(
    problem: &Problem,
    z0: &[f64],
    mut sure: Vec<bool>,
    settings: &CertifySettings,
    factorizer: &mut Factorizer,
    metric: &Metric<'_>,
) -> Option<PrimalSide> {
    let m = problem.rows.len();
    let theta0 = problem.theta(z0);
    let mut factorizations = 0;
    let mut solves = 0;
    loop {
        let weights = metric.weights(&sure);
        let (factor, _) = factorizer.factor(&weights).ok()?;
        factorizations += 1;
        let rows: Vec<f64> = (0..m)
            .map(|r| if sure[r] { weights[r] * theta0[r] } else { 0.0 })
            .collect();
        let rhs = problem.rt_mul(&rows);
        let dz = weighted_solve(problem, &factor, &weights, &rhs, settings.refinements);
        solves += settings.refinements + 1;
        factorizer.recycle(factor);
        let z: Vec<f64> = z0.iter().zip(&dz).map(|(a, b)| a - b).collect();
        let theta = problem.theta(&z);
        // Every row is decided by its elongation at z¹: solid within a share of the tolerance
        // (the certificate moves `a` by that much there), broken above.
        let cut = settings.solid_share * settings.tolerance * reach(&theta0);
        let solid: Vec<bool> = theta.iter().map(|&t| t <= cut).collect();
        let opened: Vec<usize> = (0..m).filter(|&r| sure[r] && !solid[r]).collect();
        log::debug!(
            "projection, primal round {factorizations}: {} sure rows, {} solid, {} sure rows open",
            sure.iter().filter(|&&s| s).count(),
            solid.iter().filter(|&&s| s).count(),
            opened.len()
        );
        if opened.is_empty() || factorizations >= settings.primal_rounds {
            return Some(PrimalSide {
                z,
                theta,
                solid,
                sure,
                factorizations,
                solves,
            });
        }
        for r in opened {
            sure[r] = false;
        }
    }
}

/// What the dual side of a projection spent, and its last factor with the weights.
struct DualSide {
    factorizations: usize,
    solves: usize,
    factor: Option<(Factor, Vec<f64>)>,
}

/// The dual side: `λ = λ⁰ + w R y` on the sure solid rows, `Σ w R_rᵀR_r y` the stationarity
/// residual, a row leaving the support when its multiplier turns negative; when no row leaves
/// and a residual is left, every solid row joins once (`widened`).
fn dual_side(
    problem: &Problem,
    primal: &PrimalSide,
    lambda: &mut [f64],
    settings: &CertifySettings,
    factorizer: &mut Factorizer,
    metric: &Metric<'_>,
) -> Option<DualSide> {
    let m = problem.rows.len();
    let (theta, solid) = (&primal.theta, &primal.solid);
    let mut support: Vec<bool> = (0..m).map(|r| primal.sure[r] && solid[r]).collect();
    let residual = |lambda: &[f64]| -> Vec<f64> {
        let rows: Vec<f64> = (0..m)
            .map(|r| {
                let t = if solid[r] { 0.0 } else { theta[r] };
                problem.kappa * t - problem.delta_scaled[r] - lambda[r]
            })
            .collect();
        problem.rt_mul(&rows)
    };
    // The residual the dual side may leave, against the size of its terms.
    let size = inf(&problem.rt_mul(&problem.delta_scaled)).max(f64::MIN_POSITIVE);
    let small = 1e-3 * settings.tolerance * size;
    let mut side = DualSide {
        factorizations: 0,
        solves: 0,
        factor: None,
    };
    let mut widened_once = false;
    let mut weights_of = metric.weights(&support);
    for round in 0..settings.dual_rounds {
        if let Some((old, _)) = side.factor.take() {
            factorizer.recycle(old);
        }
        let weights = weights_of.clone();
        let (factor, _) = factorizer.factor(&weights).ok()?;
        side.factorizations += 1;
        // Each solve leaves the share of the residual that the rows outside the support took
        // (their small weights); the next solve, from the residual recomputed, takes most of what
        // is left. The solves stop once one fails to take a tenth of it.
        let mut left = 0;
        let mut last = f64::INFINITY;
        for _ in 0..settings.dual_solves {
            let rhs = residual(lambda);
            let now = inf(&rhs);
            if now <= small || now > 0.9 * last {
                break;
            }
            last = now;
            side.solves += 1;
            let ry = problem.r_mul(&factor.solve(&rhs));
            for r in 0..m {
                if support[r] {
                    lambda[r] += weights[r] * ry[r];
                    if lambda[r] < 0.0 {
                        lambda[r] = 0.0;
                        support[r] = false;
                        left += 1;
                    }
                }
            }
            if left > 0 {
                break;
            }
        }
        log::debug!(
            "projection, dual round {round}: {left} rows left the support, residual {:.1e} of \
             its terms{}",
            inf(&residual(lambda)) / size,
            if widened_once {
                " (every solid row)"
            } else {
                ""
            }
        );
        side.factor = Some((factor, weights));
        if left == 0 && (inf(&residual(lambda)) <= small || widened_once) {
            break;
        }
        if left == 0 {
            widened_once = true;
            (support, weights_of) = widened(solid, &support, lambda, settings, metric.omega);
        } else {
            weights_of = metric.weights(&support);
        }
    }
    Some(side)
}

/// What is left needs rows the interior point held with a small multiplier: every solid row
/// joins the support, weighted by its multiplier so far, at least a small share of the typical
/// multiplier of the `support` so far.
fn widened(
    solid: &[bool],
    support: &[bool],
    lambda: &[f64],
    settings: &CertifySettings,
    omega: f64,
) -> (Vec<bool>, Vec<f64>) {
    let mut held: Vec<f64> = (0..lambda.len())
        .filter(|&r| support[r])
        .map(|r| lambda[r])
        .collect();
    held.sort_by(f64::total_cmp);
    let floor = settings.widened_floor * held.get(held.len() / 2).copied().unwrap_or(1.0);
    let weights = solid
        .iter()
        .zip(lambda)
        .map(|(&s, &l)| if s { l.max(floor).powi(2) } else { omega })
        .collect();
    (solid.to_vec(), weights)
}

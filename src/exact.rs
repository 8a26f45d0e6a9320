//! The exact mode: find the active set, solve on it to rounding, and verify a KKT certificate
//! (`[solve] exact = true`).
//!
//! # Route
//! For the scaled problem `min f(z) = 1/2 κ |θ|² - δ·θ`, `θ = R z + a >= 0`, multipliers
//! `λ >= 0` ([`solve`]):
//! 1. granet's interior point on the normal equations ([`crate::ipm`]) to a duality gap of
//!    1e-14 with the residuals at 1e-10 (or, when it stalls, the iterate nearest those
//!    targets), then the *crossover*: the rows with `λ_r >= ρ θ_r` form the support guess `B`;
//!    when `R_B` has full column rank, `θ_B = 0` alone fixes `z` (a least-squares correction of
//!    the interior point with `R_BᵀR_B`), and the multiplier nearest the interior point that
//!    satisfies stationarity comes from the same factor (otherwise `min f` subject to
//!    `θ_B = 0` by multiplier iterations with one factor of `κRᵀR + σR_BᵀR_B`). Violated rows
//!    join `B`, rows with negative multipliers leave, for a few rounds (from a given start,
//!    such as the previous load step, when `z` violates no row, a non-negative multiplier is
//!    first looked for with `z` fixed: any `λ >= 0` on a subset of `B` certifies that `z`,
//!    `multiplier_rounds`); then the same from the next ratio `ρ = 10, 10⁴, 10⁶, 10⁸`
//!    ([`SUPPORT_RATIOS`]). From the interior point, when no ratio verifies, the multiplier
//!    search with `z` fixed runs from the rounds that violated no row and had the multipliers
//!    nearest valid (up to three, nearest first), and last single-row exchanges from a
//!    weighted least-squares support (`exchanges`: the dual simplex method's exchange with a
//!    ratio test on the multipliers). If that does not verify, the interior point
//!    is resumed to a gap of 1e-16 (the gap separates active from open rows) and the
//!    crossover retried (`INTERIOR_GAPS`).
//! 2. Failing that, an augmented Lagrangian method from the interior point, whose subproblems
//!
//!    ```text
//!    L_σ(z; λ) = f(z) + 1/(2σ) |max(0, λ - σθ(z))|²
//!    ```
//!
//!    are solved by semismooth Newton steps (the globalized primal-dual active-set method) with
//!    the generalized Hessian `κRᵀR + σ R_SᵀR_S` on `S = {λ - σθ > 0}` and an exact line search,
//!    then `λ ← max(0, λ - σθ)`. At a fixed point `λ > 0 ⇒ θ = 0` and `λ = 0 ⇒ θ >= 0`: the KKT
//!    conditions. Nothing here needs the active rows to be independent (rigid clusters give far
//!    more active contacts than unknowns).
//!
//! Every matrix factored has the pattern of `RᵀR`: faer's symbolic analysis is done once per
//! contact network ([`crate::normal`]); in the crossover a support that differs from the last
//! one factored in at most 16 rows (`UPDATED_ROWS`: the rounds that drop rows with negative
//! multipliers or add violated ones) is solved with that factor updated for those rows
//! ([`crate::normal::Updated`]); in the augmented Lagrangian method an active-set guess
//! that changed in at most 4 rows (`CG_ROWS`) reuses the previous numeric factor as a
//! conjugate-gradient preconditioner. The pipeline adds a last
//! fallback: clarabel at a hundredth of the tolerance, then [`polish`] from its point.
//!
//! # Verification
//! The answer is *verified* when, relative (`ε = 1e-12`), `|θ_r| <= ε` where `λ_r > 0`,
//! `θ >= -ε`, `λ >= 0`, stationarity `|Rᵀ(κθ - δ - λ)|_∞ <= ε` (relative to its largest term) and
//! complementarity `|θλ|_∞ <= ε`; a NaN anywhere fails. The certificate carries the residuals,
//! the method, the counts, and the rank of the active rows; an unverified answer says why.
//!
//! # Warm starts
//! [`solve`] and [`polish`] start from any `(z, λ)`: the previous load step's answer (the
//! pipeline extrapolates `z` to the new fraction of the motion) or an interior-point solution.
//! When [`solve`]'s crossover from the start fails, its interior point starts near that start,
//! on the central path's level 1e-7 ([`crate::ipm::Iterate::near`]), before the default
//! start.

use serde::{Deserialize, Serialize};

use crate::normal::{
    preconditioned_cg, refine, refined_solve, refinement_rounds, Factor, Factorizer, Refinement,
    Solve,
};
use crate::problem::Problem;
use crate::solve::inf_norm as inf;
use crate::solve::{kkt_residuals, Kkt, Solution, Status};

/// Relative tolerance of the verification.
pub const VERIFY_TOLERANCE: f64 = 1e-12;

/// The crossover's solves on a support stop refining at this, a hundredth of
/// [`VERIFY_TOLERANCE`]: the support solve once a correction moves `θ` by at most this, the
/// multiplier once its stationarity residual is this against a lower bound of the
/// certificate's scale; what follows (`θ` recomputed from `z`) rounds well inside the
/// tolerance.
const REFINED: f64 = 1e-2 * VERIFY_TOLERANCE;

/// Refinement rounds of [`multiplier`] (one solve each) after its first solve.
const MULTIPLIER_REFINEMENTS: usize = 5;

/// Newton steps (numeric factorizations at most) before the attempt gives up.
pub const MAX_NEWTON_STEPS: usize = 60;

/// Outer (multiplier) iterations before the attempt gives up.
pub const MAX_OUTER_ITERATIONS: usize = 60;

/// The augmented Lagrangian method's Newton matrix reuses the previous factor as a
/// conjugate-gradient preconditioner only when at most this many rows changed weight; the
/// iterations are capped at twice that plus one (exact arithmetic needs `k + 1` for `k` rows).
/// A solve with the factor costs a fifth to a seventh of a factorization (N = 10⁴ to 10⁵), so
/// more iterations than that cost more than factoring afresh. With a flat cap of 25 iterations
/// a warm load step of the hex 316 × 316 box of `granet bench warm --sizes 100000` spent
/// 100 s of its 140 s of augmented Lagrangian steps in 1,599 solves (counted with a temporary
/// probe), most of them in conjugate gradients that did not converge before the factorization.
/// With this rule the fourth load step of the 100 × 100 sweep box with seed 1 and jitter 0.05
/// (`python benches/exact_sweep.py`'s scene, `[effects] steps = 4`; its warm attempt fails in
/// the augmented Lagrangian method and the step is solved cold) took 7.5 and 8.3 s against
/// 10.0 and 12.0 s, alternating runs on a machine busy with two other runs (219 factorizations
/// against 209).
const CG_ROWS: usize = 4;

/// A support that differs from the last one factored (kept by the factorizer) in at most this
/// many rows is solved with that factor updated ([`crate::normal::Updated`]) instead of a new
/// factorization: the crossover's rounds and the multiplier search drop or add a few rows at a
/// time (a warm load step of the hex 10⁴ box of `granet bench warm`: 6, then 2 rows). Each
/// updated solve costs a solve with the factor and `O(k n)` for `k` rows; building the update,
/// one pass over `L` with a column per new row, the probe and the first right-hand side (a
/// solve is a fifth to a seventh of a factorization at N = 10⁴ to 10⁵, `CG_ROWS`). Measured
/// when it came, against new factorizations only (`granet bench warm`, alternately, the same
/// unit of 0.021 s): warm steps at N = 10⁴ 1 factorization each, hex 4.2, 2.9, 4.4× against
/// 4.6, 4.1, 5.3× (3 each), disordered 1.9, 2.6, 3.5× against 2.0, 3.0, 4.5× (1, 2, 3).
const UPDATED_ROWS: usize = 16;

/// Rounds of the crossover from one support guess.
const CROSSOVER_ROUNDS: usize = 4;

/// Rounds of the crossover from one support guess of a given start, whose rounds drop at most
/// [`DROPPED_PER_ROUND`] rows each and so move in smaller steps. Measured together with those
/// two rules (`python benches/exact_sweep.py --sizes 64,100 --steps 4`, docs/exact-history.md,
/// twenty-seventh session): 8 rounds alone 625 warm factorizations against 644, with both
/// rules 555; both rules with 4 rounds 653.
const GIVEN_ROUNDS: usize = 8;

/// From a given start, a crossover round drops at most this many of the rows with negative
/// multipliers, the most negative first: in a warm load step of the hex 10⁵ box the rows
/// dropped at once (97 to 450) freed a mechanism and `z` ran off, while 16 at a time kept
/// `θ_B = 0` to the tolerance (the support's least-squares multiplier then has about as many
/// negative entries after each drop: they come from the dependent rows, not from rows that
/// open). A drop of at most 16 rows and a few violated ones is mostly an updated factor
/// ([`UPDATED_ROWS`]).
const DROPPED_PER_ROUND: usize = 16;

/// When the projected multiplier search stalls (no non-negative multiplier with `z` fixed),
/// the rows that open along the direction its iterates ran off in: those whose `R_B c` fell
/// below this share of the largest `|R_B c|` ([`projected_multiplier`]).
const RECESSION: f64 = 1e-2;

/// The violated rows [`blocking_rows`] takes: those reached within this factor of the first.
const BLOCKING: f64 = 2.0;

/// From a given start, a crossover round whose `z` violates a row by more than this (relative,
/// `Check::primal`) ends its support guess when no round before it came near `θ_B = 0`
/// ([`blocking_rows`] otherwise): dropping many rows at once freed mechanisms and
/// the support solve ran off, and the rounds after it trade thousands of rows. Traced on the
/// hex box of `granet bench warm --sizes 100000` in four load steps: rounds of the failing
/// third and fourth steps at 3.6e-2 to 6.0 with 1,443 to 5,802 rows violated, each followed by
/// one or two more such rounds, while the rounds of the traced warm steps that verify stayed
/// below 1e-11 (those of the failing step of `crossover_from`'s 64 × 64 box below 1e-7).
/// Measured with `python benches/exact_sweep.py --sizes 64,100 --steps 4`: warm steps 882
/// factorizations against 899, every step verified; `--steps 4` unchanged (294).
const RUN_OFF: f64 = 1e-4;

/// The duality gaps the interior point is run to before each crossover attempt (the second
/// resumes the first when no support verifies; the gap, not the residuals, separates the
/// active rows from the open ones). Measured with `python benches/exact_sweep.py --each`
/// (89 boxes) and `--sizes 64,100` (46 boxes), summing the numeric factorizations of the
/// verified boxes (each variant verified every box):
/// - before, gaps `[1e-10, 1e-16]` with the residuals asked to the gap (down to 1e-12):
///   4,899 and 5,205 (median 126 on the larger boxes);
/// - with the residuals at [`INTERIOR_RESIDUAL`]: `[1e-10, 1e-16]` 4,490 and 5,194;
///   `[1e-12, 1e-14, 1e-16]` 3,362 and 3,849; `[1e-13, 1e-15, 1e-16]` 3,271 and 3,844;
///   these two 3,256 and 3,453 (median 71);
/// - every decade `[1e-10, 1e-11, …, 1e-16]`: 4,381 on the 89 boxes (an attempt that fails
///   costs 5 to 15 factorizations);
/// - these two, with the interior point handing back its iterate nearest the targets when it
///   does not converge ([`crate::ipm::solve_to`]): 3,210 and 3,393 (median 71, largest 141
///   against 160 before).
const INTERIOR_GAPS: [f64; 2] = [1e-14, 1e-16];

/// The primal and dual residuals the interior point is asked to at each of
/// [`INTERIOR_GAPS`]: below it they stop at their rounding floor (1e-12 to 1e-11 at
/// N = 10³ to 10⁴) while the gap still falls.
const INTERIOR_RESIDUAL: f64 = 1e-10;

/// When the crossover from a given start fails, the interior point starts near that start on
/// the central path's level `μ` = this ([`crate::ipm::Iterate::near`]) before it starts from
/// its default point. Measured on the warm load steps whose crossover fails (eight or nine of
/// the 138 steps of `python benches/exact_sweep.py --sizes 64,100 --steps 4`, two of the three
/// of the hex box of `granet bench warm --sizes 100000` with `steps = 4`), their
/// factorizations summed:
/// - from the default point alone: 1,321 on the sweep, 194 and 244 on the hex 10⁵ box;
/// - from near the start, the projected multiplier search run at most once a crossover
///   (`crossover_from`): `μ` = 1e-6 987 and 146, 139; 1e-7 899 and 103, 131; 1e-8 919 (and,
///   with that search run in every round, 107, 367: the interior point from near the start
///   stalled at its rounding and its crossover failed, so the default point followed);
/// - without that rule, `μ` = 1e-6, 1e-8, 1e-10 974 to 1,041 on the sweep, every step
///   verified; 1e-12 left six steps unverified (the interior point, with no default point
///   after it then, stalled at gaps of 3e-14 to 5e-10: too near the boundary).
///
/// At 10⁵ every interior point stops at its rounding (dual residual 7e-10 to 5e-9) with the
/// gap near 1e-14; from near the start at 1e-7 it took 80 and 78 iterations against 156 from
/// the default point in the cold first step.
const WARM_INTERIOR_MU: f64 = 1e-7;

/// `σ/κ` of the multiplier iterations on a rank-deficient support
/// (`constrained_on_support`). Along a direction in which `R_B` has the singular value `s`,
/// each iteration leaves `h / (h + σ s²)` of the error in `z` (`h` the curvature of `f` there),
/// and each refinement round of the multiplier the same of its stationarity residual. At
/// `σ = 100κ` a support of case 16 of `granet stress --seed 2` (197 rows of rank 176 for 196
/// unknowns, singular values down to 1.07e-3) left `θ_B = 0` at 3.7e-12 and no exact solve
/// verified; at `1e6κ` the multiplier still stopped at 3.3e-12 (dense prototype of the same
/// iteration); `1e8κ` verifies it in the first round. Over `granet stress --cases 1000 --seed
/// 0..9` the uncertified exact runs fell from 5 to 2 (`1e10κ` also 2); the sweeps of
/// `benches/exact_sweep.py` (default, `--steps 4`, `--sizes 64,100`) count the same
/// factorizations, and `examples/scenes/hard-exact-200.toml` the same rounds.
const EQUALITY_PENALTY: f64 = 1e8;

/// Multiplier iterations on a rank-deficient support at most (each a refined solve, one
/// factorization in all); they stop once `|θ_B|` fails to halve. On the stress case of
/// `constrained_on_support`, `|θ_B|` fell from 1e-9 to 8e-13 in five and then stalled at its
/// rounding.
const EQUALITY_ITERATIONS: usize = 12;

/// Rounds of [`dropped_multiplier`]. Measured on the second load step of the hex 10⁴ box of
/// `granet bench warm`: dropping the rows with negative multipliers from `B` instead (`z`
/// re-solved each round), the step took 11 factorizations (the ratio 10 dropped 35, 15, 10
/// and 3 rows in its four rounds and the ratio 10⁴ started over, counted with a temporary
/// trace); with `z` fixed (this, then [`projected_multiplier`]), 7.
const DROPPED_ROUNDS: usize = 8;

/// Semismooth Newton steps of [`projected_multiplier`]. From a multiplier 0.5 too large on
/// every shut row of the 24 × 24 box of
/// `tests/exact.rs::a_wrong_multiplier_is_repaired_with_the_displacements_fixed`, where
/// dropping rows for good fails, the whole crossover takes 13 rounds and 15 factorizations
/// (its certificate's `iterations` and `factorizations`).
const MULTIPLIER_ROUNDS: usize = 30;

/// Rounds of the crossover from the interior point that the multiplier search starts from,
/// in turn, when no support verifies (those that violate no row, smallest dual residual
/// first).
///
/// On the hex 316 × 316 box of `granet bench warm --sizes 100000` at half its motion the
/// first start fails from each of the interior point's iterates 162, 174 and 205 (dumped by a
/// temporary probe, the crossover run from each); the second start verifies from 174, the
/// third from 205 (5 to 7 factorizations a start). The sweeps of `python
/// benches/exact_sweep.py --each` are unchanged (3,210 factorizations) but for two boxes of
/// `--sizes 64,100`: 135 → 101 (the first crossover verifies, no resume) and 141 → 146. On the
/// 64 × 64 box of `tests/exact.rs::a_box_whose_nearest_multiplier_search_fails_verifies` one
/// start left the exact route unverified; the third start of the resume verifies it.
const MULTIPLIER_STARTS: usize = 3;

/// Steps without halving the stationarity residual before the multiplier search gives up.
const MULTIPLIER_STALL: usize = 6;

/// The multiplier rounds start when `θ_B = 0` holds to this many times the verification
/// tolerance (their last step solves `θ_D = 0` again, on the smaller support).
const NEAR_PRIMAL: f64 = 100.0;

/// A row joins the crossover's support guess when `λ_r >= ratio · θ_r` at the interior point,
/// for each ratio in turn until one verifies. Rows whose θ and λ are both at the `√μ` level
/// (degenerate, or open by less than that) are the ones the ratio decides: a low ratio takes
/// them in and can make `θ_B = 0` inconsistent (rows open by as little as 1e-10 of the wall
/// scale held shut), a high one leaves out rows that carry force. Measured with
/// `python benches/exact_sweep.py`: with the ratio 10 alone 69 of its 89 feasible boxes
/// verify, with these four all 89; likewise the hex 10⁴ box of `granet bench accuracy`.
pub const SUPPORT_RATIOS: [f64; 4] = [10.0, 1e4, 1e6, 1e8];

/// The augmented Lagrangian penalty grows at most this much over its start: beyond it the
/// gradient's rounding (`σ` times that of `θ`) exceeds the verification tolerance.
const SIGMA_GROWTH: f64 = 1e3;

/// A multiplier on an open row that would drain within this many outer iterations is dropped
/// at once.
const DRAIN_OUTER_ITERATIONS: f64 = 10.0;

/// Where the crossover's start comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Origin {
    /// granet's interior point. Its support guesses fail mostly by holding shut a row that
    /// opens, which re-solving `z` without the rows of negative multiplier finds out. The
    /// multiplier search with `z` fixed ([`multiplier_rounds`]) runs after every support guess
    /// failed, from the rounds whose multipliers were nearest valid ([`MULTIPLIER_STARTS`]).
    /// In every round it did not help: on `python benches/exact_sweep.py` the largest count
    /// of factorizations rose from 123 to 135, with the same median (35) and time. Once at
    /// the end (from the nearest round only, before `MULTIPLIER_STARTS`) it leaves that
    /// sweep as it was (89 of 89, median 35, largest 123), costs 7 and 11 factorizations on 2
    /// of the 46 feasible boxes of the same sweep with `--sizes 64,100` (the interior point is
    /// resumed then anyway), and verifies the hex 316 × 316 box of `granet bench warm` at half
    /// its motion, whose ratios all ended with a few negative multipliers: before, the crossover
    /// and the augmented Lagrangian method failed there after 306 s.
    InteriorPoint,
    /// A given start (the previous load step, clarabel's point, a caller's): `z` is near the
    /// answer and its multiplier may be far from a valid one; [`multiplier_rounds`] first,
    /// from a round whose `θ_B = 0` holds to the tolerance. A round short of it (within
    /// [`NEAR_PRIMAL`] times) waits, as from the interior point, until every ratio failed: its
    /// search can then verify only by solving `θ_D = 0` again on a smaller support, which the
    /// next ratio's smaller support usually does at once. Measured with `python
    /// benches/exact_sweep.py --steps 4`: the warm steps took 394 factorizations against 406
    /// (267 steps, every one verified, none dearer), with `--sizes 64,100` 1,345 against 1,536
    /// (138 steps; 14 cheaper, none dearer); the fourth load step of the hex 10⁴ box of
    /// `granet bench warm` 3 against 8 (its ratio 10 ended at `θ_B = 0` to 1.2e-12, and the
    /// search from there spent 5 factorizations before the ratio 10⁴ verified).
    Given,
}

/// The checked KKT certificate of an exact solve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Certificate {
    /// Whether every condition of the module doc holds within [`VERIFY_TOLERANCE`].
    pub verified: bool,
    /// What produced the answer: `crossover` or `augmented Lagrangian`.
    pub method: String,
    /// Number of active rows `|A|` (`λ > 0` or `θ = 0` within the tolerance).
    pub active: usize,
    /// Number of unknowns `2n` (so `active / unknowns` shows the degeneracy).
    pub unknowns: usize,
    /// Numerical rank of the active rows `R_A`: `2n` when a support solved without a shift
    /// lies in the active set, else counted from shifted Cholesky factorizations of
    /// `R_AᵀR_A` ([`Factorizer::numerical_rank`]); `None` when not computed.
    pub rank: Option<usize>,
    /// Interior-point iterations before the crossover (0 from a warm start).
    pub interior_point_iterations: usize,
    /// Crossover rounds or Newton steps of the augmented Lagrangian method.
    pub iterations: usize,
    /// Outer (multiplier) iterations.
    pub outer: usize,
    /// Numeric Cholesky factorizations (the symbolic one is done once).
    pub factorizations: usize,
    /// `max(|θ_A|_∞, max(-θ))`, relative to the wall-motion scale.
    pub primal: f64,
    /// `max(|Rᵀ(κθ - δ - λ)|_∞, max(-λ))`, relative to the largest of `|Rᵀκθ|_∞`, `|Rᵀδ|_∞`,
    /// `|Rᵀλ|_∞` and 1 (`solve::stationarity_scale`).
    pub dual: f64,
    /// `max_e |θ_e λ_e|`, relative.
    pub complementarity: f64,
    /// How the attempt ended.
    pub detail: String,
}

/// A starting point `(z, λ)` in scaled units.
#[derive(Debug, Clone, Copy)]
pub struct Start<'a> {
    /// Interior displacements `z̃`.
    pub z: &'a [f64],
    /// Multipliers `λ̃` on the rows.
    pub lambda: &'a [f64],
}

impl Start<'_> {
    /// Whether the start has the problem's sizes (one displacement per unknown, one multiplier
    /// per row).
    fn fits(&self, problem: &Problem) -> bool {
        self.z.len() == problem.unknowns() && self.lambda.len() == problem.rows.len()
    }
}

/// The state of one augmented Lagrangian subproblem.
struct Subproblem<'a> {
    problem: &'a Problem,
    lambda: &'a [f64],
    sigma: f64,
}

impl Subproblem<'_> {
    /// `max(0, λ - σθ)`: the multiplier estimate at `θ`.
    fn multiplier(&self, theta: &[f64]) -> Vec<f64> {
        theta
            .iter()
            .zip(self.lambda)
            .map(|(&t, &l)| (l - self.sigma * t).max(0.0))
            .collect()
    }

    /// `κθ - δ - max(0, λ - σθ)` on the rows; `Rᵀ` of it is the gradient.
    fn row_gradient(&self, theta: &[f64], p: &[f64]) -> Vec<f64> {
        (0..theta.len())
            .map(|r| self.problem.kappa * theta[r] - self.problem.delta_scaled[r] - p[r])
            .collect()
    }

    /// `d/dt L_σ(z + t dz)`.
    fn slope(&self, theta: &[f64], dtheta: &[f64], t: f64) -> f64 {
        let mut s = 0.0;
        for r in 0..theta.len() {
            let th = theta[r] + t * dtheta[r];
            let p = (self.lambda[r] - self.sigma * th).max(0.0);
            s += dtheta[r] * (self.problem.kappa * th - self.problem.delta_scaled[r] - p);
        }
        s
    }

    /// The exact minimizer of `t ↦ L_σ(z + t dz)` on `[0, 1]`.
    fn line_search(&self, theta: &[f64], dtheta: &[f64]) -> f64 {
        minimize_on_unit_interval(|t| self.slope(theta, dtheta, t))
    }
}

/// The minimizer on `[0, 1]` of a convex function whose slope (`slope`, piecewise linear and
/// increasing) is given, by regula falsi with the Illinois modification; `1` when the slope is
/// negative throughout or positive at `0` (not a descent direction: the full step is taken and
/// judged by the caller).
fn minimize_on_unit_interval(slope: impl Fn(f64) -> f64) -> f64 {
    let s0 = slope(0.0);
    let s1 = slope(1.0);
    if s1 <= 0.0 || s0 >= 0.0 {
        return 1.0;
    }
    let (mut lo, mut hi, mut flo, mut fhi) = (0.0, 1.0, s0, s1);
    let mut side = 0i8;
    for _ in 0..100 {
        let t = (lo * fhi - hi * flo) / (fhi - flo);
        let ft = slope(t);
        if ft.abs() <= 1e-15 * s0.abs() || hi - lo <= 1e-15 {
            return t;
        }
        if ft < 0.0 {
            lo = t;
            flo = ft;
            if side == -1 {
                fhi *= 0.5;
            }
            side = -1;
        } else {
            hi = t;
            fhi = ft;
            if side == 1 {
                flo *= 0.5;
            }
            side = 1;
        }
    }
    0.5 * (lo + hi)
}

/// The answer of an exact solve, in scaled units.
pub struct Exact {
    /// `z̃`.
    pub z: Vec<f64>,
    /// `θ̃`.
    pub theta: Vec<f64>,
    /// `λ̃ >= 0`.
    pub lambda: Vec<f64>,
    /// Residuals computed from `(θ̃, λ̃)`.
    pub kkt: Kkt,
    /// The certificate.
    pub certificate: Certificate,
}

impl Exact {
    /// The answer as a [`Solution`] (status optimal when verified).
    pub fn into_solution(self) -> Solution {
        let verified = self.certificate.verified;
        Solution {
            status: if verified {
                Status::Optimal
            } else {
                Status::SolverFailed
            },
            solver: "exact",
            form: None,
            detail: self.certificate.detail.clone(),
            iterations: u32::try_from(self.certificate.iterations).unwrap_or(u32::MAX),
            z: self.z,
            theta: self.theta,
            lambda: self.lambda,
            kkt: self.kkt,
            certificate: Some(self.certificate),
        }
    }
}

/// Relative residuals of `(θ, λ)` as the certificate defines them: `(primal, dual,
/// complementarity, active count)`.
fn residuals(problem: &Problem, theta: &[f64], lambda: &[f64]) -> (Kkt, f64, usize) {
    let kkt = kkt_residuals(problem, theta, lambda);
    let mut primal = kkt.primal;
    for (&t, &l) in theta.iter().zip(lambda) {
        if l > 0.0 {
            primal = primal.max(t.abs());
        }
    }
    let active = active_rows(theta, lambda).iter().filter(|&&a| a).count();
    (kkt, primal, active)
}

/// Solves the problem exactly and verifies the answer: from `start` when given (the previous
/// load step, an interior-point solution), else cold.
///
/// Cold, the interior-point method on the normal equations ([`crate::ipm`]) runs to a gap of
/// 1e-14 (residuals 1e-10) and the crossover tries its support; if that does not verify, the
/// interior point is resumed to 1e-16 and the crossover tried again; an interior point that
/// jams (stalls far above the rounding gap) is run once more from a start a hundred times
/// larger ([`crate::ipm::RESCALED_START`]); last the augmented Lagrangian method starts from
/// the last point. Warm, the crossover starts from `start`; if it does not verify, the same
/// interior route runs from near `start` (`WARM_INTERIOR_MU`), then from the default point
/// (`polish` adds the augmented Lagrangian method from the start, for clarabel's point).
///
/// # Examples
/// ```
/// use granet::{exact, Built, Scene};
///
/// let scene = Scene::default_scene();
/// let built = Built::new(&scene)?;
/// let problem = built.assemble(&scene);
/// let answer = exact::solve(&problem, None);
/// assert!(answer.certificate.verified, "{}", answer.certificate.detail);
/// assert!(answer.kkt.dual <= exact::VERIFY_TOLERANCE);
/// # Ok::<(), granet::Error>(())
/// ```
///
/// # Runtime
/// One symbolic factorization, then numeric sparse Cholesky factorizations of `2n × 2n`
/// matrices with the pattern of `RᵀR`: one per interior-point iteration (20–120 on these
/// degenerate problems), one per crossover round (at most 4 per support ratio) and per step
/// of the multiplier search with the displacements fixed or of the exchanges (at most 101 a
/// crossover) whose support is more than 16 rows from the last one factored (nearer ones
/// update that factor), and one per augmented Lagrangian
/// step with a new active-set guess (a guess that changed in at most 4 rows reuses the
/// previous factor as a conjugate-gradient preconditioner). `O(E)` per line-search
/// evaluation.
pub fn solve(problem: &Problem, start: Option<Start<'_>>) -> Exact {
    let mut factorizer = Factorizer::new(problem);
    solve_with_factorizer(problem, start, &mut factorizer)
}

/// As [`solve`], reusing the symbolic analysis held by `factorizer` (the same contact network
/// across load steps).
pub fn solve_with_factorizer(
    problem: &Problem,
    start: Option<Start<'_>>,
    factorizer: &mut Factorizer,
) -> Exact {
    let before = factorizer.count;
    let mut notes = Vec::new();
    // From a given start, the crossover only, then the interior route. The augmented Lagrangian
    // method from the start, which ran between the two before, never verified: over the boxes
    // of `python benches/exact_sweep.py --sizes 16,24,32,48` and `64,100`, each in four load
    // steps (`[effects] steps = 4`), it ran 8 times, each time 60 Newton steps (41–52
    // factorizations) without verifying (traced with a temporary probe); on the hex box of
    // `granet bench warm --sizes 100000` it failed in every warm step, which spent 31–75 s
    // before the cold route (the step's seconds less the cold solve's). The interior point's
    // starts: near the given one when its crossover failed, then the default, then, when the
    // default jammed, the default at [`crate::ipm::RESCALED_START`].
    let mut starts = std::collections::VecDeque::new();
    if let Some(start) = start {
        if !start.fits(problem) {
            notes.push(format!(
                "the start was ignored: {} displacements and {} multipliers for {} unknowns \
                 and {} rows",
                start.z.len(),
                start.lambda.len(),
                problem.unknowns(),
                problem.rows.len()
            ));
        } else if let Some(answer) = crossover_from_start(problem, start, factorizer) {
            return answer;
        } else {
            notes.push("from the start: the crossover did not verify".into());
            let near = crate::ipm::Iterate::near(problem, start.z, start.lambda, WARM_INTERIOR_MU);
            starts.push_back((near, "from near the start: "));
        }
    }
    starts.push_back((crate::ipm::Iterate::start(problem), ""));
    let mut interior = 0;
    let mut last = None;
    while let Some((mut point, label)) = starts.pop_front() {
        match interior_route(problem, &mut point, factorizer, &mut interior) {
            Ok(answer) => return finish(answer, interior, factorizer.count - before, &notes),
            // The default route's failure is told with the augmented Lagrangian method's.
            Err(None) if label.is_empty() => {}
            Err(None) => notes.push(format!("{label}the crossover did not verify")),
            Err(Some(stall)) => {
                notes.push(format!("{label}interior point: {}", stall.detail));
                // A jammed default start (it runs once): again from the start at
                // `ipm::RESCALED_START`.
                if stall.jammed && label.is_empty() {
                    let point =
                        crate::ipm::Iterate::start_scaled(problem, crate::ipm::RESCALED_START);
                    starts.push_back((point, "from the rescaled start: "));
                }
            }
        }
        last = Some(point);
    }
    let point = last.expect("the default start is always tried");
    let from = Start {
        z: &point.z,
        lambda: &point.lambda,
    };
    let answer = augmented_lagrangian(problem, Some(from), factorizer);
    if !answer.certificate.verified {
        notes.push(format!(
            "crossover failed; augmented Lagrangian: {}",
            answer.certificate.detail
        ));
    }
    finish(answer, interior, factorizer.count - before, &notes)
}

/// The interior point from `point` to each of [`INTERIOR_GAPS`] in turn (counting its
/// iterations in `interior`), and the crossover after each from its iterate (when the run
/// did not converge, from its last one first, then from the one nearest the targets): the
/// first verified answer, else why the interior point stopped when it did not converge (a
/// stalled run ends the route). `point` is left at the iterate nearest the targets.
fn interior_route(
    problem: &Problem,
    point: &mut crate::ipm::Iterate,
    factorizer: &mut Factorizer,
    interior: &mut usize,
) -> Result<Exact, Option<crate::ipm::IpmOutcome>> {
    for gap in INTERIOR_GAPS {
        log::info!("exact mode: the interior point to a gap of {gap:.0e}");
        let run = crate::ipm::solve_to(problem, point, gap, INTERIOR_RESIDUAL, 300, factorizer);
        *interior += run.iterations as usize;
        // A stalled run left its iterate nearest the targets in `point`; its last one, with the
        // smaller gap, separates the rows better and is tried first. On the hex box of
        // `granet bench warm --sizes 100000` at half its motion the 1e-14 stage stalls at
        // iteration 174 with its nearest iterate at 162; from 162 no support and no start of
        // the multiplier search verifies, from 174 the second start does (each iterate dumped
        // by a temporary probe and the crossover run from it; docs/exact-history.md). With
        // that box's `steps = 4` (`granet run -vv`), where every interior point stalls, the
        // nearest iterate first took 169, 159, 139 and 126 factorizations, the last first
        // 168, 113, 130 and 113: every crossover from a last iterate verified at once (14 to
        // 19 factorizations), where in step 2 the nearest one's had failed after 53. From the
        // same iterates, the disordered box's fourth step verified from neither before.
        // No stall at N <= 10⁴: the same counts over `python benches/exact_sweep.py` (2,754)
        // and its `--sizes 64,100 --steps 4 --each` (3,532, warm 555).
        let nearest = (&point.z, &point.lambda);
        let last = run.last.as_ref().map(|l| (&l.z, &l.lambda));
        for (z, lambda) in last.into_iter().chain(std::iter::once(nearest)) {
            let from = Start { z, lambda };
            if let Some(answer) = crossover_answer(problem, from, Origin::InteriorPoint, factorizer)
            {
                return Ok(answer);
            }
        }
        if !run.converged {
            return Err(Some(run));
        }
    }
    Err(None)
}

/// From a point near the solution (an interior-point solution, the previous load step): the
/// crossover, then the augmented Lagrangian method.
pub fn polish(problem: &Problem, start: Start<'_>, factorizer: &mut Factorizer) -> Exact {
    let before = factorizer.count;
    if start.fits(problem) {
        if let Some(answer) = crossover_from_start(problem, start, factorizer) {
            return answer;
        }
    }
    let answer = augmented_lagrangian(problem, Some(start), factorizer);
    finish(answer, 0, factorizer.count - before, &[])
}

/// The crossover from a given start, when it verifies; the callers check that the start
/// [`Start::fits`] the problem.
fn crossover_from_start(
    problem: &Problem,
    start: Start<'_>,
    factorizer: &mut Factorizer,
) -> Option<Exact> {
    let before = factorizer.count;
    let answer = crossover_answer(problem, start, Origin::Given, factorizer)?;
    Some(finish(answer, 0, factorizer.count - before, &[]))
}

/// Stamps the counts of the whole route on an answer, and the notes of what failed before it
/// on its detail (after `verified; ` when it is verified: a warm start that did not verify or
/// was ignored, an interior point that stalled).
fn finish(mut answer: Exact, interior: usize, factorizations: usize, notes: &[String]) -> Exact {
    answer.certificate.interior_point_iterations = interior;
    answer.certificate.factorizations = factorizations;
    if !notes.is_empty() {
        let verdict = if answer.certificate.verified {
            "verified; "
        } else {
            "not verified: "
        };
        answer.certificate.detail = format!("{verdict}{}", notes.join("; "));
    }
    answer
}

/// The crossover from an interior point: for each ratio `ρ` of [`SUPPORT_RATIOS`] in turn,
/// the rows with `λ_r >= ρ θ_r` form the support guess `B`; when `R_B` has full column rank the
/// constraints `θ_B = 0` alone fix `z` (a least-squares correction of the start with
/// `R_BᵀR_B`), and the multiplier nearest the start that satisfies stationarity is
/// `λ_B + R_B (R_BᵀR_B)⁻¹ (Rᵀ(κθ - δ) - R_Bᵀλ_B)`, with the same factor (otherwise
/// [`constrained_on_support`]). Rows that come out violated join `B`, rows with negative
/// multipliers leave it, for a few rounds; from the interior point, when no ratio verifies,
/// [`multiplier_rounds`] runs from the rounds nearest valid, then [`exchanges`]. Returns
/// `(z, λ, rounds)` of
/// the first verified round (`rounds` counts those of every ratio tried).
fn crossover(
    problem: &Problem,
    start: Start<'_>,
    origin: Origin,
    factorizer: &mut Factorizer,
) -> Option<(Vec<f64>, Vec<f64>, usize)> {
    let m = problem.rows.len();
    let theta0 = problem.theta(start.z);
    let mut last: Option<Vec<bool>> = None;
    let mut rounds = 0;
    let mut nearest: Vec<WrongMultiplier> = Vec::new();
    let mut projected = true;
    for ratio in SUPPORT_RATIOS {
        let support: Vec<bool> = (0..m)
            .map(|r| start.lambda[r] > 0.0 && start.lambda[r] >= ratio * theta0[r])
            .collect();
        // The ratios grow, so each support is a subset of the last; one that lost no row
        // would repeat the last attempt.
        if last.as_ref() == Some(&support) {
            continue;
        }
        last = Some(support.clone());
        if let Some((z, lambda)) = crossover_from(
            problem,
            start,
            origin,
            &theta0,
            support,
            factorizer,
            &mut rounds,
            &mut nearest,
            &mut projected,
        ) {
            return Some((z, lambda, rounds));
        }
    }
    // No support verified from the interior point: the multiplier search with `z` fixed from
    // the rounds whose multipliers were nearest valid, nearest first, then the exchanges,
    // before the caller resumes the interior point or gives up.
    for w in nearest {
        let fixed = (&w.z[..], &w.theta[..]);
        if let Search::Verified(z, lambda) = multiplier_rounds(
            problem,
            start,
            fixed,
            &w.support,
            w.negative,
            factorizer,
            &mut rounds,
            true,
        ) {
            return Some((z, lambda, rounds));
        }
    }
    if origin == Origin::InteriorPoint {
        if let Some((z, lambda)) = exchanges(problem, start, &theta0, factorizer, &mut rounds) {
            return Some((z, lambda, rounds));
        }
    }
    None
}

/// The rows of the exchanges' first support come from a weighted least-squares correction of
/// the interior point, each row weighted by `min(λ̃/θ̃, WEIGHT_CAP) / WEIGHT_CAP` (1 where
/// `θ̃ <= 0`): the rows the interior point holds shut keep their elongation, the open ones
/// move freely, and the many in between (the ratio supports' ambiguous rows) in proportion.
const WEIGHT_CAP: f64 = 1e8;

/// The exchanges' first support: the rows whose elongation at the weighted point is at most
/// this (relative to `max(1, |θ|_∞)`). Fifteenth session, on the disordered box of
/// `granet bench warm --sizes 100000` (which the exchanges do not verify either way): with
/// 1e-12 or 1e-13 the support (272,779 and 263,232 rows against 274,235) ran off at once,
/// `θ_B = 0` to 6e2 and 1e3 (rows left out that hold a mechanism shut).
const WEIGHTED_SUPPORT: f64 = 1e-11;

/// Exchanges at most. Forty until the twenty-fourth session; the 64 × 64 box of
/// [`admissible_drop`] verified after 76 (each a solve on the support, most with the kept
/// factor updated, 36 factorizations in all), and at N = 10⁶ the dual residual alone took 77
/// (docs/exact-history.md, twenty-third session).
const EXCHANGES: usize = 100;

/// Exchanges in a row that do not lower the best merit (the larger of the primal and the
/// dual residual) before the stage gives up. Six until the twenty-fourth session: the drops of
/// [`admissible_drop`] lower the primal residual in plateaus, 12 exchanges the longest on the
/// 64 × 64 box (as logged, two digits).
const EXCHANGE_STALL: usize = 16;

/// The last stage of the crossover from the interior point, when no support guess and no
/// multiplier search verified: single-row exchanges on a support `B` in the manner of the
/// dual simplex method, from the weighted support ([`WEIGHT_CAP`], [`WEIGHTED_SUPPORT`]).
/// Each exchange solves on `B` as a crossover round does ([`solve_on_support`]: `z` from
/// `θ_B = 0`, the multiplier nearest the carried one `μ`), then changes one row:
/// - a negative multiplier: the most negative row leaves `B`;
/// - else a violated row `v` (the most violated) enters with the multiplier `t` of the ratio
///   test: along `dλ_B = −R_B(R_BᵀR_B)⁻¹R_vᵀ` (stationarity kept, `R_Bᵀ dλ_B = −R_vᵀ`) the
///   first row whose multiplier reaches 0 leaves, and `μ = λ + t dλ` with `μ_v = t`;
/// - else `θ_B = 0` fell short (the support holds shut a row that opens by about the
///   tolerance): the row of largest `θ_r/λ_r` leaves.
///
/// Where `θ_B = 0` falls short by more than any row outside is violated, a row leaves first
/// by [`admissible_drop`] (when one can): such a support is inconsistent, `θ_B` is the
/// residual of its least squares (twenty-fourth session: on the 64 × 64 sweep box at 14/32
/// of its motion, a dense QR of a support of 9,663 rows with the residual refined in long
/// double gave the same 5.9e-12), and no solve of it verifies while those rows stay in.
///
/// Returns `(z, λ)` of the first verified exchange, `None` after [`EXCHANGES`], after
/// [`EXCHANGE_STALL`] exchanges without progress, or when a support is rank-deficient.
fn exchanges(
    problem: &Problem,
    start: Start<'_>,
    theta0: &[f64],
    factorizer: &mut Factorizer,
    rounds: &mut usize,
) -> Option<(Vec<f64>, Vec<f64>)> {
    let m = problem.rows.len();
    let weights: Vec<f64> = (0..m)
        .map(|r| {
            let (l, t) = (start.lambda[r], theta0[r]);
            if t <= 0.0 {
                1.0
            } else {
                (l / t).min(WEIGHT_CAP) / WEIGHT_CAP
            }
        })
        .collect();
    let weighted: Vec<f64> = (0..m).map(|r| -weights[r] * theta0[r]).collect();
    let rhs = problem.rt_mul(&weighted);
    *rounds += 1;
    let (llt, _) = factorizer.factor(&weights).ok()?;
    let dz = refined_solve(problem, &llt, &weights, &rhs, 5, Refinement::ToFloor);
    factorizer.recycle(llt);
    let z: Vec<f64> = start.z.iter().zip(&dz).map(|(a, b)| a + b).collect();
    let theta = problem.theta(&z);
    let scale = 1.0f64.max(inf(&theta));
    let mut support: Vec<bool> = theta
        .iter()
        .map(|&t| t <= WEIGHTED_SUPPORT * scale)
        .collect();
    let mut carried: Vec<f64> = start.lambda.to_vec();
    let mut progress = Progress::new(1.0, EXCHANGE_STALL);
    for _ in 0..EXCHANGES {
        *rounds += 1;
        let from = Start {
            z: start.z,
            lambda: &carried,
        };
        let (z, theta, lambda) = solve_on_support(problem, from, theta0, &support, factorizer)?;
        let verdict = check(problem, &theta, &lambda);
        log::debug!(
            "exchange {rounds}: support {} rows, primal {:.1e}, dual {:.1e}",
            support.iter().filter(|&&b| b).count(),
            verdict.primal,
            verdict.dual
        );
        if verdict.verified {
            return Some((z, lambda));
        }
        if progress.stalled(verdict.primal.max(verdict.dual)) {
            return None;
        }
        let most_negative = (0..m)
            .filter(|&r| lambda[r] < 0.0)
            .min_by(|&a, &b| lambda[a].total_cmp(&lambda[b]));
        if let Some(r) = most_negative {
            support[r] = false;
            carried = lambda;
            carried[r] = 0.0;
            continue;
        }
        let scale = 1.0f64.max(inf(&theta));
        let most_violated = (0..m)
            .filter(|&r| !support[r] && theta[r] < -VERIFY_TOLERANCE * scale)
            .min_by(|&a, &b| theta[a].total_cmp(&theta[b]));
        let shortfall = (0..m)
            .filter(|&r| support[r] && lambda[r] > 0.0)
            .fold(0.0f64, |worst, r| worst.max(theta[r].abs()));
        let violation = most_violated.map_or(0.0, |v| -theta[v]);
        if shortfall > violation.max(VERIFY_TOLERANCE * scale) {
            if let Some((k, mu)) = admissible_drop(problem, factorizer, &support, &theta, &lambda)?
            {
                log::debug!(
                    "exchange {rounds}: row {k} leaves (θ {:.1e}, multiplier {:.1e}; θ_B short \
                     by {shortfall:.1e})",
                    theta[k],
                    lambda[k]
                );
                support[k] = false;
                carried = mu;
                continue;
            }
        }
        if let Some(v) = most_violated {
            // `dλ_B = −R_B c`.
            let rc = row_through_support(problem, factorizer, &support, v)?;
            let leaving = (0..m)
                .filter(|&r| support[r] && rc[r] > 0.0)
                .map(|r| (r, lambda[r] / rc[r]))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            let t = leaving.map_or(0.0, |(_, t)| t);
            carried = (0..m)
                .map(|r| {
                    if support[r] {
                        (lambda[r] - t * rc[r]).max(0.0)
                    } else {
                        0.0
                    }
                })
                .collect();
            support[v] = true;
            carried[v] = t;
            if let Some((l, _)) = leaving {
                support[l] = false;
                carried[l] = 0.0;
            }
            continue;
        }
        let ratio = |r: usize| theta[r] / lambda[r].max(f64::MIN_POSITIVE);
        let widest = (0..m)
            .filter(|&r| support[r] && theta[r] > 0.0)
            .max_by(|&a, &b| ratio(a).total_cmp(&ratio(b)))?;
        support[widest] = false;
        carried = lambda;
        carried[widest] = 0.0;
    }
    None
}

/// The rows [`admissible_drop`] weighs: the support's rows of largest positive `θ_r`, one
/// solve each. On the 64 × 64 box of [`exchanges`] (with `R z` formed as `q·(z_j − z_i)`,
/// which makes that box reach this stage; a probe of this rule without the stall rule) 16 and
/// 60 both verified by the 82nd crossover round, 30 by the 83rd; the row taken was anywhere
/// among the 60 by `θ_r`.
const DROP_CANDIDATES: usize = 16;

/// A multiplier this far below zero (relative to `max(1, |λ|_∞)`) counts as zero in
/// [`admissible_drop`]'s test: the rounding of the multiplier update.
const DROP_FLOOR: f64 = 1e-13;

/// The exchange for a support `B` whose `θ_B = 0` falls short: of the [`DROP_CANDIDATES`]
/// rows `k` of `B` with the largest `θ_k > 0`, the one whose removal lowers the support's
/// least-squares residual most, `θ_k²/(1 − h_k)` with the leverage
/// `h_k = R_k(R_BᵀR_B)⁻¹R_kᵀ`, among those whose removal keeps every multiplier
/// non-negative: stationarity without `k` moves the rest to `λ + λ_k R_B c/(1 − h_k)`,
/// `c = (R_BᵀR_B)⁻¹R_kᵀ` (Sherman–Morrison). `Some(Some((k, that multiplier)))`, `Some(None)`
/// when no candidate qualifies, `None` when a solve on `B` fails.
///
/// Weighing the residual alone takes rows that carry the stress (on the 64 × 64 box a row of
/// multiplier 0.31: the dual residual jumped to 0.34), and the ratio `θ_r/λ_r` alone rows of
/// multiplier 1e-6 that lower nothing (the primal residual from 7.7e-12 to 5.2e-12 in 40
/// exchanges, not verified); together they verified that box in 76 exchanges.
fn admissible_drop(
    problem: &Problem,
    factorizer: &mut Factorizer,
    support: &[bool],
    theta: &[f64],
    lambda: &[f64],
) -> Option<Option<(usize, Vec<f64>)>> {
    let m = problem.rows.len();
    let by_theta = |a: &usize, b: &usize| theta[*b].total_cmp(&theta[*a]);
    let mut candidates: Vec<usize> = (0..m).filter(|&r| support[r] && theta[r] > 0.0).collect();
    if candidates.len() > DROP_CANDIDATES {
        candidates.select_nth_unstable_by(DROP_CANDIDATES, by_theta);
        candidates.truncate(DROP_CANDIDATES);
    }
    candidates.sort_by(by_theta);
    let floor = -DROP_FLOOR * 1.0f64.max(inf(lambda));
    // The multiplier of the support without `k`, from `R_B c` and the leverage `h = R_k c`.
    let without =
        |k: usize, rc: &[f64], h: f64, r: usize| lambda[r] + lambda[k] * rc[r] / (1.0 - h);
    // (score, k, R_B c, h) of the best admissible candidate so far.
    let mut best: Option<(f64, usize, Vec<f64>, f64)> = None;
    for k in candidates {
        let rc = row_through_support(problem, factorizer, support, k)?;
        let h = rc[k];
        // A leverage of 1: `k` alone fixes a direction, whose mechanism its removal frees.
        if h >= 1.0 - 1e-10 {
            continue;
        }
        let score = theta[k] * theta[k] / (1.0 - h);
        let admissible = (0..m).all(|r| !support[r] || r == k || without(k, &rc, h, r) >= floor);
        if admissible && best.as_ref().is_none_or(|b| score > b.0) {
            best = Some((score, k, rc, h));
        }
    }
    Some(best.map(|(_, k, rc, h)| {
        let mu = (0..m)
            .map(|r| {
                if r != k && support[r] {
                    without(k, &rc, h, r).max(0.0)
                } else {
                    0.0
                }
            })
            .collect();
        (k, mu)
    }))
}

/// `R c` for `c = (R_BᵀR_B)⁻¹R_kᵀ`, the row `k` of `R` through the support `rows`
/// ([`on_support`]): the change of every multiplier that keeps stationarity when row `k`'s
/// multiplier moves (the exchanges' ratio test; its entry `k` is `k`'s leverage).
fn row_through_support(
    problem: &Problem,
    factorizer: &mut Factorizer,
    rows: &[bool],
    k: usize,
) -> Option<Vec<f64>> {
    let mut row = vec![0.0; problem.unknowns()];
    problem.rows[k].add_to(1.0, &mut row);
    on_support(problem, factorizer, rows, &row, |_, _, first| {
        problem.r_mul(&first)
    })
}

/// A crossover round from the interior point whose `z` violates no row and satisfies
/// `θ_B = 0` to [`NEAR_PRIMAL`] times the tolerance, while its multiplier has negative entries:
/// where [`multiplier_rounds`] can start when no support verifies.
struct WrongMultiplier {
    z: Vec<f64>,
    theta: Vec<f64>,
    support: Vec<bool>,
    negative: Vec<usize>,
    /// The round's dual residual, negative entries included (the smallest is kept).
    dual: f64,
}

/// The rounds of [`crossover`] from one support guess: `(z, λ)` when a round verifies; each
/// round (one numeric factorization) is counted in `rounds`. From the interior point, a round
/// that only lacks a non-negative multiplier joins `nearest` (the [`MULTIPLIER_STARTS`] of
/// smallest dual residual, in that order). From a given start the multiplier search runs in
/// the round; `projected` says whether its projected search may still run (see below), and a
/// round that runs off after one near `θ_B = 0` takes only the [`blocking_rows`]; a round
/// drops at most [`DROPPED_PER_ROUND`] rows, or, when the projected search found rows that
/// open, those instead, for up to [`GIVEN_ROUNDS`] rounds.
#[allow(clippy::too_many_arguments)]
fn crossover_from(
    problem: &Problem,
    start: Start<'_>,
    origin: Origin,
    theta0: &[f64],
    mut support: Vec<bool>,
    factorizer: &mut Factorizer,
    rounds: &mut usize,
    nearest: &mut Vec<WrongMultiplier>,
    projected: &mut bool,
) -> Option<(Vec<f64>, Vec<f64>)> {
    let m = problem.rows.len();
    // From a given start, the `θ` of the last round near `θ_B = 0` (see below).
    let mut anchor: Option<Vec<f64>> = None;
    let limit = match origin {
        Origin::Given => GIVEN_ROUNDS,
        Origin::InteriorPoint => CROSSOVER_ROUNDS,
    };
    for _ in 0..limit {
        *rounds += 1;
        let (z, theta, lambda) = solve_on_support(problem, start, theta0, &support, factorizer)?;
        let Check {
            verified,
            primal,
            dual,
        } = check(problem, &theta, &lambda);
        if verified {
            return Some((z, lambda));
        }
        let mut negative: Vec<usize> = (0..m).filter(|&r| lambda[r] < 0.0).collect();
        let violated: Vec<usize> = (0..m)
            .filter(|&r| !support[r] && theta[r] < -VERIFY_TOLERANCE)
            .collect();
        log::debug!(
            "crossover round {rounds}: support {} rows, primal {primal:.1e}, dual {dual:.1e}, \
             {} negative multipliers, {} violated rows",
            support.iter().filter(|&&b| b).count(),
            negative.len(),
            violated.len()
        );
        if negative.is_empty() && violated.is_empty() {
            return None;
        }
        // From a given start, a round within `NEAR_PRIMAL` of the tolerance is the anchor. A
        // later round that violates rows by more (dropping rows freed a mechanism and `z` ran
        // off) takes only the rows that block first on the way from the anchor's `θ` to its
        // own, as a primal active-set step would, and keeps the dropped rows out.
        if origin == Origin::Given {
            if primal <= NEAR_PRIMAL * VERIFY_TOLERANCE {
                anchor = Some(theta.clone());
            } else if let Some(anchor) = anchor.as_ref().filter(|_| !violated.is_empty()) {
                let entering = blocking_rows(anchor, &theta, &violated);
                log::debug!(
                    "crossover round {rounds}: {} blocking rows enter",
                    entering.len()
                );
                for r in entering {
                    support[r] = true;
                }
                continue;
            } else if primal > RUN_OFF {
                return None;
            }
        }
        // This z satisfies θ_B = 0 and violates no row: only the multiplier is wrong, and any
        // λ >= 0 on a subset of B that satisfies stationarity certifies z. From a given start
        // whose θ_B = 0 holds to the tolerance, look for one with z fixed first; dropping the
        // rows from B instead can make them come out violated and re-enter (a cycle). Else
        // keep the round for a search once no support verifies ([`Origin`]). From a given
        // start the projected search runs once a crossover: where it failed in the traced
        // warm steps, no multiplier existed on a subset of B and `z` had to move
        // (docs/exact-history.md, twelfth session), and the later rounds' supports differ from it
        // in a few rows. Each search costs up to 30 factorizations (`MULTIPLIER_ROUNDS`): the
        // failed crossover of one warm step spent 41, four searches failing in turn, before
        // the interior point (traced: the 64 × 64 sweep box, seed 2, jitter 0.02, at 15/32 of
        // its motion). Measured with `python benches/exact_sweep.py --sizes 64,100 --steps 4`
        // and the interior point from near the start at 1e-8: warm steps 919 factorizations
        // against 974, every step verified (868 with the rule also in the interior point's
        // crossovers, whose rounds have each a `z` of their own: not kept).
        if violated.is_empty() && primal <= NEAR_PRIMAL * VERIFY_TOLERANCE {
            if origin == Origin::Given && primal <= VERIFY_TOLERANCE {
                let fixed = (&z[..], &theta[..]);
                let found = multiplier_rounds(
                    problem,
                    start,
                    fixed,
                    &support,
                    negative.clone(),
                    factorizer,
                    rounds,
                    *projected,
                );
                *projected = false;
                match found {
                    Search::Verified(z, lambda) => return Some((z, lambda)),
                    // `z` has to move: the rows that open along the search's recession
                    // direction leave `B`, not the rows of negative least-squares multiplier.
                    Search::Opening(opening) => {
                        log::debug!(
                            "crossover round {rounds}: {} rows open along the recession \
                             direction ({} negative multipliers)",
                            opening.len(),
                            negative.len()
                        );
                        for r in opening {
                            support[r] = false;
                        }
                        continue;
                    }
                    Search::NotFound => {}
                }
            } else {
                let at = nearest.partition_point(|w| w.dual <= dual);
                if at < MULTIPLIER_STARTS {
                    nearest.insert(
                        at,
                        WrongMultiplier {
                            z: z.clone(),
                            theta: theta.clone(),
                            support: support.clone(),
                            negative: negative.clone(),
                            dual,
                        },
                    );
                    nearest.truncate(MULTIPLIER_STARTS);
                }
            }
        }
        if origin == Origin::Given && negative.len() > DROPPED_PER_ROUND {
            negative.select_nth_unstable_by(DROPPED_PER_ROUND, |&a, &b| {
                lambda[a].total_cmp(&lambda[b])
            });
            negative.truncate(DROPPED_PER_ROUND);
        }
        for r in negative {
            support[r] = false;
        }
        for r in violated {
            support[r] = true;
        }
    }
    None
}

/// The rows of `violated` that block first on the segment from `anchor` (a `θ` within
/// [`NEAR_PRIMAL`] of the tolerance) to `theta`: row `r` reaches zero at
/// `t_r = a_r/(a_r − θ_r)`, `a_r = max(anchor_r, 0)`; those with `t_r` within [`BLOCKING`]
/// times the least (with a least of 0, the rows already shut or violated at the anchor).
fn blocking_rows(anchor: &[f64], theta: &[f64], violated: &[usize]) -> Vec<usize> {
    let at = |r: usize| {
        let a = anchor[r].max(0.0);
        a / (a - theta[r])
    };
    let first = violated
        .iter()
        .map(|&r| at(r))
        .fold(f64::INFINITY, f64::min);
    violated
        .iter()
        .copied()
        .filter(|&r| at(r) <= BLOCKING * first)
        .collect()
}

/// `1` on the rows of `rows`, `0` elsewhere: the weights of `R_BᵀR_B`.
fn indicator(rows: &[bool]) -> Vec<f64> {
    rows.iter().map(|&b| if b { 1.0 } else { 0.0 }).collect()
}

/// `Rᵀ(κθ - δ - λ_D)` for `λ_D`, `lambda` on `rows` (0 elsewhere): the right-hand side of
/// [`multiplier`]'s solve from that multiplier, and its stationarity residual.
fn multiplier_rhs(problem: &Problem, lambda: &[f64], theta: &[f64], rows: &[bool]) -> Vec<f64> {
    let w: Vec<f64> = (0..problem.rows.len())
        .map(|r| {
            let lb = if rows[r] { lambda[r] } else { 0.0 };
            problem.kappa * theta[r] - problem.delta_scaled[r] - lb
        })
        .collect();
    problem.rt_mul(&w)
}

/// The multiplier supported on `rows` nearest the start that satisfies stationarity at
/// `theta`: `λ_D + R_D c`, `c = (R_DᵀR_D)⁻¹ (Rᵀ(κθ - δ) - R_Dᵀλ_D)`, with `llt` the factor of
/// `R_DᵀR_D` and `first` its solve of [`multiplier_rhs`] at the start.
///
/// Refined on the multiplier itself, not on `c`: each round solves for the stationarity
/// residual of the multiplier so far and adds `R_D c` of the correction. When `D` nearly
/// leaves a mechanism free, `c` is large along it (`|c|` 3e4 against `|λ|` 40 in a warm load
/// step at N = 10⁵, traced) while `R_D c` stays small, and a residual formed from `c`
/// (`rhs - R_DᵀR_D c`) rounds at `ε |R|² |c|`: there it stalled at 1.2e-11 of the
/// certificate's scale, which refused the step's one valid multiplier. Formed from `λ`, it
/// rounds at `ε |R| |λ|`.
fn multiplier(
    problem: &Problem,
    start: &[f64],
    theta: &[f64],
    rows: &[bool],
    llt: &dyn Solve,
    first: Vec<f64>,
) -> Vec<f64> {
    // The certificate measures the stationarity residual against at least this.
    let kt: Vec<f64> = theta.iter().map(|t| problem.kappa * t).collect();
    let target = REFINED * crate::solve::data_scale(problem, &kt);
    let m = problem.rows.len();
    let lambda: Vec<f64> = (0..m)
        .map(|r| if rows[r] { start[r] } else { 0.0 })
        .collect();
    let residual = |lambda: &[f64]| {
        let r = multiplier_rhs(problem, lambda, theta, rows);
        let done = inf(&r) <= target;
        (r, done)
    };
    let mut first = Some(first);
    let correct = |lambda: &[f64], residual: &[f64]| {
        let c = first.take().unwrap_or_else(|| llt.solve(residual));
        let rc = problem.r_mul(&c);
        (0..m)
            .map(|r| if rows[r] { lambda[r] + rc[r] } else { 0.0 })
            .collect()
    };
    refinement_rounds(lambda, MULTIPLIER_REFINEMENTS, residual, correct)
}

/// How a multiplier search with `z` fixed ended.
#[derive(Debug, PartialEq)]
enum Search {
    /// A verified `(z, λ)`.
    Verified(Vec<f64>, Vec<f64>),
    /// No non-negative multiplier: the projected search stalled, and these rows (never empty)
    /// are those its iterates ran off from, the rows that open when `z` moves.
    Opening(Vec<usize>),
    /// No verified answer, and no rows to open: the search did not run, did not stall within
    /// its rounds, opened no row, found a multiplier that did not verify, or a factorization
    /// failed.
    NotFound,
}

/// With `theta` fixed (it satisfies `θ_B = 0` to [`NEAR_PRIMAL`] times the tolerance and
/// violates no row), a non-negative multiplier on a subset of `B` that satisfies
/// stationarity: [`dropped_multiplier`], then, when `projected`, [`projected_multiplier`];
/// [`Search::Opening`] only from the latter.
#[allow(clippy::too_many_arguments)]
fn multiplier_rounds(
    problem: &Problem,
    start: Start<'_>,
    fixed: (&[f64], &[f64]),
    support: &[bool],
    negative: Vec<usize>,
    factorizer: &mut Factorizer,
    rounds: &mut usize,
    projected: bool,
) -> Search {
    if let Some((z, lambda)) =
        dropped_multiplier(problem, start, fixed, support, negative, factorizer, rounds)
    {
        return Search::Verified(z, lambda);
    }
    if !projected {
        return Search::NotFound;
    }
    projected_multiplier(problem, start, fixed, support, factorizer, rounds)
}

/// The rows with negative multipliers leave the multiplier's support `D ⊆ B` for good, and the
/// multiplier nearest the start on the new `D` is computed afresh (one factorization of
/// `R_DᵀR_D`), while their count falls. Fast from a near start (a warm load step: 35, 15, 10,
/// 3, then 0 rows), but a row dropped on the sign of one least-squares multiplier never comes
/// back.
fn dropped_multiplier(
    problem: &Problem,
    start: Start<'_>,
    (z, theta): (&[f64], &[f64]),
    support: &[bool],
    mut negative: Vec<usize>,
    factorizer: &mut Factorizer,
    rounds: &mut usize,
) -> Option<(Vec<f64>, Vec<f64>)> {
    let m = problem.rows.len();
    let mut dual = support.to_vec();
    let mut last = usize::MAX;
    for _ in 0..DROPPED_ROUNDS {
        if negative.len() >= last {
            return None;
        }
        last = negative.len();
        for &r in &negative {
            dual[r] = false;
        }
        *rounds += 1;
        let rhs = multiplier_rhs(problem, start.lambda, theta, &dual);
        let lambda = on_support(problem, factorizer, &dual, &rhs, |llt, _, first| {
            multiplier(problem, start.lambda, theta, &dual, llt, first)
        })?;
        negative = (0..m).filter(|&r| lambda[r] < 0.0).collect();
        if negative.is_empty() {
            return settle(problem, start, (z, theta), lambda, factorizer, rounds);
        }
    }
    None
}

/// With `theta` fixed as in [`multiplier_rounds`], a non-negative multiplier on `B` that
/// satisfies stationarity: the projection of the start onto
/// `{λ >= 0 on B, 0 elsewhere, R_Bᵀλ = g}`, `g = Rᵀ(κθ - δ)`. Its dual is the convex, once
/// differentiable
///
/// ```text
/// φ(c) = 1/2 |max(0, λ⁰_B + R_B c)|² - gᵀc,   ∇φ(c) = R_Bᵀ max(0, λ⁰_B + R_B c) - g,
/// ```
///
/// minimized by semismooth Newton steps with the generalized Hessian `R_DᵀR_D`,
/// `D = {λ⁰_B + R_B c > 0}` (one factorization each, the pattern of `RᵀR`; a shift when `R_D`
/// lost rank) and an exact line search; `λ = max(0, λ⁰_B + R_B c)` is non-negative by
/// construction and `∇φ` is its stationarity residual. Rows leave and re-enter `D` freely, so
/// no row is dropped for good on the sign of one least-squares multiplier. Returns `(z, λ)`
/// once verified ([`Search::Verified`]).
///
/// When no such multiplier exists (`z` has to move), `φ` is unbounded below along some `d`
/// with `R_B d <= 0` and `gᵀd > 0` (Farkas): `-d` is a descent direction that opens the rows
/// with `(R_B d)_r < 0` and keeps the others shut. Once the residual stalls, the rows whose
/// `R_B c` fell below [`RECESSION`] of the largest `|R_B c|` (and whose multiplier is clipped
/// to 0) are returned ([`Search::Opening`]): those the iterates ran off from. An estimate, not
/// a certificate: the caller re-solves `z` without them and checks. Traced on the hex 10⁵ box of
/// `granet bench warm` in four load steps: 1 or 2 rows, where 81 to 433 multipliers of the
/// support's least-squares multiplier were negative. Else [`Search::NotFound`].
fn projected_multiplier(
    problem: &Problem,
    start: Start<'_>,
    (z, theta): (&[f64], &[f64]),
    support: &[bool],
    factorizer: &mut Factorizer,
    rounds: &mut usize,
) -> Search {
    let settled = |lambda, factorizer: &mut Factorizer, rounds: &mut usize| {
        settle(problem, start, (z, theta), lambda, factorizer, rounds)
            .map_or(Search::NotFound, |(z, lambda)| Search::Verified(z, lambda))
    };
    let m = problem.rows.len();
    let g = problem.rt_mul(
        &(0..m)
            .map(|r| problem.kappa * theta[r] - problem.delta_scaled[r])
            .collect::<Vec<_>>(),
    );
    // `λ⁰_B + R_B c`, kept as rows (`c = 0` first).
    let mut shifted: Vec<f64> = (0..m)
        .map(|r| if support[r] { start.lambda[r] } else { 0.0 })
        .collect();
    let clip = |shifted: &[f64]| -> Vec<f64> {
        (0..m)
            .map(|r| if support[r] { shifted[r].max(0.0) } else { 0.0 })
            .collect()
    };
    let mut progress = Progress::new(0.5, MULTIPLIER_STALL);
    for _ in 0..MULTIPLIER_ROUNDS {
        let lambda = clip(&shifted);
        let dual = check(problem, theta, &lambda).dual;
        if dual <= VERIFY_TOLERANCE {
            // Stationary and non-negative: verified, or only θ_B = 0 fell short.
            return settled(lambda, factorizer, rounds);
        }
        // No non-negative multiplier exists when z is wrong (φ is then unbounded below): give up
        // once the stationarity residual stops falling, with the rows that ran off.
        if progress.stalled(dual) {
            let moved: Vec<f64> = (0..m)
                .map(|r| {
                    if support[r] {
                        shifted[r] - start.lambda[r]
                    } else {
                        0.0
                    }
                })
                .collect();
            let floor = -RECESSION * inf(&moved);
            let opening: Vec<usize> = (0..m)
                .filter(|&r| support[r] && shifted[r] < 0.0 && moved[r] < floor)
                .collect();
            return if opening.is_empty() {
                Search::NotFound
            } else {
                Search::Opening(opening)
            };
        }
        let active: Vec<bool> = (0..m).map(|r| support[r] && shifted[r] > 0.0).collect();
        let gradient: Vec<f64> = problem
            .rt_mul(&lambda)
            .iter()
            .zip(&g)
            .map(|(a, b)| b - a)
            .collect();
        *rounds += 1;
        let weights = indicator(&active);
        let Ok((llt, _)) = factorizer.factor(&weights) else {
            return Search::NotFound;
        };
        let dc = refined_solve(problem, &llt, &weights, &gradient, 5, Refinement::ToFloor);
        factorizer.recycle(llt);
        let rdc: Vec<f64> = problem.r_mul(&dc);
        let gdc: f64 = g.iter().zip(&dc).map(|(a, b)| a * b).sum();
        let t = minimize_on_unit_interval(|t| {
            let mut s = -gdc;
            for r in 0..m {
                if support[r] {
                    s += rdc[r] * (shifted[r] + t * rdc[r]).max(0.0);
                }
            }
            s
        });
        for r in 0..m {
            if support[r] {
                shifted[r] += t * rdc[r];
            }
        }
    }
    settled(clip(&shifted), factorizer, rounds)
}

/// A non-negative multiplier `lambda` for the fixed `(z, θ)`: `(z, λ)` when verified; else,
/// when it is stationary but `θ_B = 0` held only to a few times the tolerance (`R_B`
/// ill-conditioned), `z` from `θ_D = 0` on the multiplier's support `D` and the multiplier
/// there (one factorization); else `None`.
fn settle(
    problem: &Problem,
    start: Start<'_>,
    (z, theta): (&[f64], &[f64]),
    lambda: Vec<f64>,
    factorizer: &mut Factorizer,
    rounds: &mut usize,
) -> Option<(Vec<f64>, Vec<f64>)> {
    let verdict = check(problem, theta, &lambda);
    if verdict.verified {
        return Some((z.to_vec(), lambda));
    }
    if verdict.dual > VERIFY_TOLERANCE {
        return None;
    }
    let dual: Vec<bool> = lambda.iter().map(|&l| l > 0.0).collect();
    *rounds += 1;
    let from = Start {
        z,
        lambda: start.lambda,
    };
    let (z, theta, lambda) = solve_on_support(problem, from, theta, &dual, factorizer)?;
    check(problem, &theta, &lambda)
        .verified
        .then_some((z, lambda))
}

/// One factorization of `R_BᵀR_B` for the support `rows`: `z` from `θ_B = 0` as a
/// least-squares correction of `start.z` (whose elongations are `theta0`), so that the solve's
/// relative error stays on the small correction (`R_BᵀR_B` is often ill-conditioned:
/// near-collinear contacts), and the multiplier nearest `start.lambda` there ([`multiplier`]).
/// `(z, θ, λ)`; when `R_B` is rank-deficient (`θ_B = 0` does not fix `z`), from
/// [`constrained_on_support`]; `None` when that factorization fails too.
fn solve_on_support(
    problem: &Problem,
    start: Start<'_>,
    theta0: &[f64],
    rows: &[bool],
    factorizer: &mut Factorizer,
) -> Option<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let residual: Vec<f64> = (0..theta0.len())
        .map(|r| if rows[r] { -theta0[r] } else { 0.0 })
        .collect();
    let rhs = problem.rt_mul(&residual);
    let solved = on_support(problem, factorizer, rows, &rhs, |llt, weights, first| {
        let enough = Refinement::WhileMoving(REFINED);
        let dz = refine(problem, llt, weights, &rhs, first, 5, enough);
        let z: Vec<f64> = start.z.iter().zip(&dz).map(|(a, b)| a + b).collect();
        let theta = problem.theta(&z);
        let rhs = multiplier_rhs(problem, start.lambda, &theta, rows);
        let first = llt.solve(&rhs);
        let lambda = multiplier(problem, start.lambda, &theta, rows, llt, first);
        (z, theta, lambda)
    });
    match solved {
        Some(answer) => Some(answer),
        None => constrained_on_support(problem, start, rows, factorizer),
    }
}

/// Runs `f` with a solver of `R_BᵀR_B` for the support `rows`, its weights and its solve of
/// `rhs`: the factor kept from the last support updated in the rows that changed, when at most
/// [`UPDATED_ROWS`] did and the update holds ([`crate::normal::Updated::new`], which solves
/// for `rhs` in the pass that builds it); else a new factorization, which is kept for the next
/// support. `None` when that factorization fails or needs a shift (`R_B` rank-deficient).
fn on_support<T>(
    problem: &Problem,
    factorizer: &mut Factorizer,
    rows: &[bool],
    rhs: &[f64],
    f: impl FnOnce(&dyn Solve, &[f64], Vec<f64>) -> T,
) -> Option<T> {
    let weights = indicator(rows);
    if let Some((updated, first)) = factorizer.updated(problem, &weights, UPDATED_ROWS, rhs) {
        return Some(f(&updated, &weights, first));
    }
    let llt = factor_unshifted(factorizer, &weights)?;
    let first = llt.solve(rhs);
    let out = f(&llt, &weights, first);
    factorizer.keep(llt, weights);
    Some(out)
}

/// When `R_B` is rank-deficient (`θ_B = 0` does not fix `z`: with a small d the minimizer lies
/// inside a face), the same from `min f` subject to `θ_B = 0`: multiplier iterations
/// `z ← argmin f + μᵀθ_B + σ/2 |θ_B|²`, `μ ← μ + σθ_B`, from `μ = -λ_B` of the start, with one
/// factor of `κRᵀR + σR_BᵀR_B` (positive definite when `R` has full column rank), `σ` =
/// [`EQUALITY_PENALTY`] `κ`; then the multiplier nearest the start at that `z` ([`multiplier`]
/// with the same factor, [`Scaled`]). Before the multiplier was computed afresh it was `-μ`, and
/// `σ = 100κ` was the largest that verified case 281 of `granet stress --cases 1000 --seed 0`
/// (every support of 209 rows for 160 unknowns rank-deficient; `10⁴κ` left the stationarity
/// residual at 1.6e-12, `10⁶κ` and `10⁸κ` at 1e-10 and 1e-8); it verifies in one round at
/// `1e8κ` now.
fn constrained_on_support(
    problem: &Problem,
    start: Start<'_>,
    rows: &[bool],
    factorizer: &mut Factorizer,
) -> Option<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let m = problem.rows.len();
    let kappa = problem.kappa;
    let sigma = EQUALITY_PENALTY * kappa;
    let weights: Vec<f64> = rows
        .iter()
        .map(|&b| if b { kappa + sigma } else { kappa })
        .collect();
    let llt = factor_unshifted(factorizer, &weights)?;
    let mut z = start.z.to_vec();
    let mut mu: Vec<f64> = (0..m)
        .map(|r| if rows[r] { -start.lambda[r] } else { 0.0 })
        .collect();
    let mut theta = problem.theta(&z);
    let mut last = f64::INFINITY;
    for _ in 0..EQUALITY_ITERATIONS {
        // The gradient of the augmented Lagrangian; it is quadratic in z, so one Newton step
        // with the factor minimizes it.
        let w: Vec<f64> = (0..m)
            .map(|r| {
                let base = kappa * theta[r] - problem.delta_scaled[r];
                if rows[r] {
                    base + mu[r] + sigma * theta[r]
                } else {
                    base
                }
            })
            .collect();
        let minus_g: Vec<f64> = problem.rt_mul(&w).iter().map(|v| -v).collect();
        let dz = refined_solve(problem, &llt, &weights, &minus_g, 3, Refinement::ToFloor);
        for (zk, dk) in z.iter_mut().zip(&dz) {
            *zk += dk;
        }
        theta = problem.theta(&z);
        let mut worst = 0.0f64;
        for r in 0..m {
            if rows[r] {
                mu[r] += sigma * theta[r];
                worst = worst.max(theta[r].abs());
            }
        }
        // Done at a thousandth of the tolerance, or once |θ_B| stops halving (its rounding).
        if worst <= 1e-3 * VERIFY_TOLERANCE * 1.0f64.max(inf(&theta)) || worst > 0.5 * last {
            break;
        }
        last = worst;
    }
    // `-μ` itself carries `σ` times the rounding of `θ_B` (1e-8 of the stationarity at 1e8κ):
    // the multiplier is computed afresh at `z`.
    let tikhonov = Scaled {
        llt: &llt,
        by: sigma,
    };
    let rhs = multiplier_rhs(problem, start.lambda, &theta, rows);
    let first = tikhonov.solve(&rhs);
    let lambda = multiplier(problem, start.lambda, &theta, rows, &tikhonov, first);
    factorizer.recycle(llt);
    Some((z, theta, lambda))
}

/// `σ (κRᵀR + σR_BᵀR_B)⁻¹ = (R_BᵀR_B + κRᵀR/σ)⁻¹`, a solver of the singular `R_BᵀR_B` on its
/// range regularized by `κRᵀR/σ`: [`multiplier`]'s rounds with it are iterated Tikhonov
/// regularization, which converges on a consistent system (the stationarity residual lies in
/// the range of `R_Bᵀ` once `z` minimizes `f` on `θ_B = 0`).
struct Scaled<'a> {
    llt: &'a Factor,
    by: f64,
}

impl Solve for Scaled<'_> {
    fn solve(&self, rhs: &[f64]) -> Vec<f64> {
        let mut x = self.llt.solve(rhs);
        x.iter_mut().for_each(|v| *v *= self.by);
        x
    }
}

/// The factor of `Σ_r w_r R_rᵀR_r`; `None` when the factorization fails or needs a diagonal
/// shift (the matrix is singular: a shifted factor would solve a different system).
fn factor_unshifted(factorizer: &mut Factorizer, weights: &[f64]) -> Option<Factor> {
    let (llt, shift) = factorizer.factor(weights).ok()?;
    if shift > 0.0 {
        factorizer.recycle(llt);
        return None;
    }
    Some(llt)
}

/// Whether an iteration still makes progress: [`Progress::stalled`] once `limit` values in a
/// row failed to fall below `factor` times the best so far.
struct Progress {
    best: f64,
    since_best: usize,
    factor: f64,
    limit: usize,
}

impl Progress {
    fn new(factor: f64, limit: usize) -> Self {
        Progress {
            best: f64::INFINITY,
            since_best: 0,
            factor,
            limit,
        }
    }

    /// Records `value`; `true` once `limit` values in a row did not improve on the best.
    fn stalled(&mut self, value: f64) -> bool {
        if value < self.factor * self.best {
            self.best = value;
            self.since_best = 0;
            false
        } else {
            self.since_best += 1;
            self.since_best >= self.limit
        }
    }
}

/// The certificate's checks on `(θ, λ)` (module doc, "Verification").
struct Check {
    /// Every check passes.
    verified: bool,
    /// `max(|θ_A|_∞, max(-θ))`, relative (as [`residuals`]).
    primal: f64,
    /// The stationarity residual, relative.
    dual: f64,
}

/// Runs the certificate's checks on `(θ, λ)`.
fn check(problem: &Problem, theta: &[f64], lambda: &[f64]) -> Check {
    let (kkt, primal, _) = residuals(problem, theta, lambda);
    let verified = lambda.iter().all(|&l| l >= 0.0)
        && primal <= VERIFY_TOLERANCE
        && kkt.dual <= VERIFY_TOLERANCE
        && kkt.complementarity <= VERIFY_TOLERANCE;
    Check {
        verified,
        primal,
        dual: kkt.dual,
    }
}

/// The crossover's verified answer, if any.
fn crossover_answer(
    problem: &Problem,
    start: Start<'_>,
    origin: Origin,
    factorizer: &mut Factorizer,
) -> Option<Exact> {
    let before = factorizer.count;
    let found = crossover(problem, start, origin, factorizer);
    let spent = factorizer.count - before;
    let Some((z, lambda, rounds)) = found else {
        log::info!("crossover: not verified ({spent} factorizations)");
        factorizer.release_kept();
        return None;
    };
    log::info!("crossover: verified in {rounds} rounds ({spent} factorizations)");
    let theta = problem.theta(&z);
    let (kkt, primal, active) = residuals(problem, &theta, &lambda);
    // The last support solved with the kept factor (or an update of it) has full column rank;
    // when it lies in the active set, so has the active set. Else (the answer came from a
    // rank-deficient support, or that support is not all active) the rank is counted.
    let rows = active_rows(&theta, &lambda);
    let kept_inside = factorizer
        .last_solved_weights()
        .is_some_and(|weights| (0..weights.len()).all(|r| weights[r] == 0.0 || rows[r]));
    factorizer.release_kept();
    let rank = if kept_inside {
        Some(problem.unknowns())
    } else {
        active_rank(&rows, factorizer)
    };
    let certificate = Certificate {
        verified: true,
        method: "crossover".into(),
        active,
        unknowns: problem.unknowns(),
        rank,
        interior_point_iterations: 0,
        iterations: rounds,
        outer: 0,
        factorizations: rounds,
        primal,
        dual: kkt.dual,
        complementarity: kkt.complementarity,
        detail: "verified".into(),
    };
    Some(Exact {
        z,
        theta,
        lambda,
        kkt,
        certificate,
    })
}

/// The augmented Lagrangian method with semismooth Newton subproblems (the module doc), from
/// `start` or from `z = 0, λ = 0`.
fn augmented_lagrangian(
    problem: &Problem,
    start: Option<Start<'_>>,
    factorizer: &mut Factorizer,
) -> Exact {
    let m = problem.rows.len();
    let nz = problem.unknowns();
    let kappa = problem.kappa;
    let before = factorizer.count;
    let (mut z, mut lambda) = match start {
        Some(s) if s.fits(problem) => (s.z.to_vec(), s.lambda.iter().map(|l| l.max(0.0)).collect()),
        _ => (vec![0.0; nz], vec![0.0; m]),
    };
    let mut theta = problem.theta(&z);
    // The penalty: large against the curvature κ of f (the dual's curvature is 1/κ, so the
    // proximal-point ratio is 1/(1 + σ/κ)), O(1) against R's unit rows.
    let sigma_start = (10.0 * kappa).max(1.0);
    let mut sigma = sigma_start;
    let mut steps = 0usize;
    let mut outer = 0usize;
    let mut cached: Option<(Vec<bool>, f64, Factor)> = None;
    let mut detail = String::from("iteration cap reached");
    let mut verified = false;
    let mut last_primal = f64::INFINITY;
    let mut shifted = false;
    'outer: while outer < MAX_OUTER_ITERATIONS {
        outer += 1;
        log::debug!("augmented Lagrangian {outer}: σ {sigma:.1e}, {steps} Newton steps so far");
        let sub = Subproblem {
            problem,
            lambda: &lambda,
            sigma,
        };
        // Semismooth Newton on the subproblem.
        let mut last_norm = f64::INFINITY;
        let mut stagnant = 0;
        loop {
            let p = sub.multiplier(&theta);
            let w = sub.row_gradient(&theta, &p);
            let g = problem.rt_mul(&w);
            let kt: Vec<f64> = theta.iter().map(|t| kappa * t).collect();
            let term = crate::solve::stationarity_scale(problem, &kt, &p);
            let norm = inf(&g);
            // Converged, or at the rounding floor (the gradient no longer halves with a
            // reused factor: every further step is noise).
            if norm <= 0.05 * VERIFY_TOLERANCE * term
                || (stagnant >= 2 && norm <= 10.0 * VERIFY_TOLERANCE * term)
            {
                break;
            }
            if norm > 0.5 * last_norm {
                stagnant += 1;
            } else {
                stagnant = 0;
            }
            last_norm = norm;
            if steps >= MAX_NEWTON_STEPS {
                detail = format!("{MAX_NEWTON_STEPS} Newton steps without convergence");
                break 'outer;
            }
            steps += 1;
            let set: Vec<bool> = (0..m).map(|r| lambda[r] - sigma * theta[r] > 0.0).collect();
            let weights: Vec<f64> = set
                .iter()
                .map(|&a| if a { kappa + sigma } else { kappa })
                .collect();
            let minus_g: Vec<f64> = g.iter().map(|v| -v).collect();
            // The previous factor serves as long as the guess changed in few rows: exact when
            // unchanged, else as the preconditioner of a short conjugate-gradient solve.
            let mut dz = None;
            if let Some((s, sg, llt)) = &cached {
                let changed = s.iter().zip(&set).filter(|(a, b)| a != b).count();
                if *sg == sigma && changed == 0 {
                    dz = Some(refined_solve(
                        problem,
                        llt,
                        &weights,
                        &minus_g,
                        3,
                        Refinement::ToFloor,
                    ));
                } else if *sg == sigma && changed <= CG_ROWS {
                    let cap = 2 * changed + 1;
                    dz = preconditioned_cg(problem, llt, &weights, &minus_g, cap, 1e-13);
                }
            }
            let dz = match dz {
                Some(dz) => dz,
                None => match factorizer.factor(&weights) {
                    Ok((llt, shift)) => {
                        shifted |= shift > 0.0;
                        let dz = refined_solve(
                            problem,
                            &llt,
                            &weights,
                            &minus_g,
                            3,
                            Refinement::ToFloor,
                        );
                        cached = Some((set.clone(), sigma, llt));
                        dz
                    }
                    Err(e) => {
                        detail = e;
                        break 'outer;
                    }
                },
            };
            let dtheta = problem.r_mul(&dz);
            let t = sub.line_search(&theta, &dtheta);
            if t == 0.0 || !dz.iter().all(|v| v.is_finite()) {
                detail = "the Newton direction does not descend (rounding)".into();
                break 'outer;
            }
            for k in 0..nz {
                z[k] += t * dz[k];
            }
            // Recomputed from z rather than updated, so that rounding does not accumulate.
            theta = problem.theta(&z);
        }
        let mut next = sub.multiplier(&theta);
        let (kkt, primal, _) = residuals(problem, &theta, &next);
        // A multiplier on an open row drains by σθ per outer iteration; one that would be gone
        // within a few is dropped now (a wrong drop comes back: the row is violated next time).
        for r in 0..m {
            if next[r] > 0.0
                && theta[r] > VERIFY_TOLERANCE
                && next[r] < DRAIN_OUTER_ITERATIONS * sigma * theta[r]
            {
                next[r] = 0.0;
            }
        }
        lambda = next;
        if primal <= VERIFY_TOLERANCE
            && kkt.dual <= VERIFY_TOLERANCE
            && kkt.complementarity <= VERIFY_TOLERANCE
        {
            verified = true;
            detail = "verified".into();
            break;
        }
        // Slow multiplier progress: a larger penalty (the proximal ratio shrinks with it).
        if primal > 0.1 * last_primal && sigma < SIGMA_GROWTH * sigma_start {
            sigma *= 10.0;
        }
        last_primal = primal;
    }
    let (kkt, primal, active) = residuals(problem, &theta, &lambda);
    if shifted && verified {
        detail = "verified (a diagonal shift regularized a singular Newton matrix)".into();
    }
    let rank = if verified {
        active_rank(&active_rows(&theta, &lambda), factorizer)
    } else {
        None
    };
    log::info!(
        "augmented Lagrangian: {} after {outer} outer iterations, {steps} Newton steps",
        if verified { "verified" } else { "not verified" }
    );
    let certificate = Certificate {
        verified,
        method: "augmented Lagrangian".into(),
        interior_point_iterations: 0,
        active,
        unknowns: nz,
        rank,
        iterations: steps,
        outer,
        factorizations: factorizer.count - before,
        primal,
        dual: kkt.dual,
        complementarity: kkt.complementarity,
        detail,
    };
    Exact {
        z,
        theta,
        lambda,
        kkt,
        certificate,
    }
}

/// The active rows: `λ_r > 0`, or `θ_r = 0` within the tolerance.
fn active_rows(theta: &[f64], lambda: &[f64]) -> Vec<bool> {
    theta
        .iter()
        .zip(lambda)
        .map(|(&t, &l)| l > 0.0 || t.abs() <= VERIFY_TOLERANCE)
        .collect()
}

/// The numerical rank of the active rows `rows` ([`Factorizer::numerical_rank`] of
/// `R_AᵀR_A`), or `None` when those factorizations fail. Not counted among the solve's
/// factorizations.
fn active_rank(rows: &[bool], factorizer: &mut Factorizer) -> Option<usize> {
    let saved = factorizer.count;
    let rank = factorizer.numerical_rank(&indicator(rows)).ok();
    factorizer.count = saved;
    rank
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rows that block first on the way from the anchor: a row shut at the anchor (or
    /// violated there) blocks at once, so only such rows enter while any is violated; without
    /// one, the rows reached within [`BLOCKING`] times the first, and none later.
    #[test]
    fn blocking_rows_are_those_reached_first_from_the_anchor() {
        // Row 0 is shut at the anchor, row 1 violated there, rows 2-4 open.
        let anchor = [0.0, -1e-13, 1.0, 1.0, 1.0];
        let theta = [-1.0, -1.0, -1.0, -0.4, -0.2];
        assert_eq!(blocking_rows(&anchor, &theta, &[0, 1, 2, 3, 4]), vec![0, 1]);
        // t = 0.5, 1/1.4 ≈ 0.714 and 1/1.2 ≈ 0.833: the first and those within twice it.
        assert_eq!(blocking_rows(&anchor, &theta, &[2, 3, 4]), vec![2, 3, 4]);
        let theta = [-1.0, -1.0, -1.0, -0.4, -0.9 / 1.1];
        let anchor = [0.0, 0.0, 0.1, 1.0, 0.9];
        // t = 0.1/1.1 ≈ 0.091, 1/1.4 ≈ 0.714 and 0.9/(0.9 + 0.818) ≈ 0.524: only the first.
        assert_eq!(blocking_rows(&anchor, &theta, &[2, 3, 4]), vec![2]);
    }

    /// One interior particle at the origin against walls with these `q` (`θ_r = q_r · z`) and
    /// pre-stress `delta`.
    fn one_particle(walls: &[(f64, f64)], delta: Vec<f64>) -> Problem {
        let base = crate::ordering::tests::problem(3);
        let wall = |&(x, y): &(f64, f64)| crate::problem::Row {
            edge: 0,
            from: None,
            to: Some(0),
            q: nalgebra::Vector2::new(x, y),
        };
        Problem {
            interior: 1,
            positions: vec![base.positions[0]],
            rows: walls.iter().map(wall).collect(),
            a_scaled: vec![0.0; walls.len()],
            delta_scaled: delta,
            ..base
        }
    }

    /// [`projected_multiplier`], stalled, names the row that opens. One particle at a vertex of
    /// three walls, `x >= 0`, `-x >= 0`, `y >= 0`: the pre-stress of the third row pulls the
    /// particle up (`g = -Rᵀδ = (0, -1)`), which no `λ >= 0` on the walls balances (`λ_3 =
    /// -1`). Farkas' `d = (0, -1)` has `R_B d = (0, 0, -1)`: moving along `-d` opens the third
    /// row alone and keeps the other two shut.
    #[test]
    fn a_stalled_projected_search_names_the_row_that_opens() {
        let problem = one_particle(&[(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0)], vec![0.0, 0.0, 1.0]);
        let mut factorizer = Factorizer::new(&problem);
        let start = Start {
            z: &[0.0, 0.0],
            lambda: &[1.0, 1.0, 1.0],
        };
        let fixed = (&[0.0, 0.0][..], &[0.0; 3][..]);
        let mut rounds = 0;
        let found = projected_multiplier(
            &problem,
            start,
            fixed,
            &[true; 3],
            &mut factorizer,
            &mut rounds,
        );
        assert_eq!(found, Search::Opening(vec![2]), "after {rounds} rounds");
        // The crossover from that start opens the third row and verifies: the particle rises
        // to `y = δ_3/κ`, held sideways by the first two walls.
        let (z, lambda, _) = crossover(&problem, start, Origin::Given, &mut factorizer)
            .expect("a verified crossover");
        assert!(check(&problem, &problem.theta(&z), &lambda).verified);
        let rise = 1.0 / problem.kappa;
        assert!(
            z[0].abs() <= 1e-12 && (z[1] - rise).abs() <= 1e-12 * rise,
            "{z:?}"
        );
    }

    /// [`admissible_drop`] passes over the row whose removal lowers the residual most when the
    /// multipliers left could not stay non-negative, and the multiplier it returns keeps
    /// stationarity. One particle, three wall rows `q` = (1, 0), (0, 1), (1, −1)/√2 in the
    /// support, `θ` = (1, −1, 3)·1e-12, `λ` = (1, 0.1, 1): removing the third row (score
    /// 1.8e-23 against 4e-24) would take the second multiplier to 0.1 − 1/√2 < 0; removing
    /// the first leaves (0, 1.1, 1 + √2).
    #[test]
    fn a_drop_keeps_the_multipliers_non_negative() {
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let problem = one_particle(&[(1.0, 0.0), (0.0, 1.0), (h, -h)], vec![0.0; 3]);
        let mut factorizer = Factorizer::new(&problem);
        let support = [true; 3];
        let theta = [1e-12, -1e-12, 3e-12];
        let lambda = [1.0, 0.1, 1.0];
        let (k, mu) = admissible_drop(&problem, &mut factorizer, &support, &theta, &lambda)
            .expect("the support has full column rank")
            .expect("the first row can leave");
        assert_eq!(k, 0);
        let expected = [0.0, 1.1, 1.0 + std::f64::consts::SQRT_2];
        for (r, (got, want)) in mu.iter().zip(expected).enumerate() {
            assert!((got - want).abs() <= 1e-12, "row {r}: {got} against {want}");
        }
        // Stationarity kept: the rest carry what the support carried.
        let before = problem.rt_mul(&lambda);
        let after = problem.rt_mul(&mu);
        let moved = before
            .iter()
            .zip(&after)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(moved <= 1e-12, "{before:?} against {after:?}");
    }

    /// A start of the wrong size (a caller's mistake; the pipeline never passes one) is
    /// ignored, the cold route verifies, and the certificate says the start was ignored rather
    /// than that its crossover failed.
    #[test]
    fn a_start_of_the_wrong_size_is_ignored_and_said_so() {
        let scene = crate::Scene::shear_box(8, 0, 0.05, 0.0);
        let built = crate::Built::new(&scene).expect("a valid box");
        let problem = built.assemble(&scene);
        let cold = solve(&problem, None);
        assert!(cold.certificate.verified, "{:?}", cold.certificate);
        assert_eq!(cold.certificate.detail, "verified");
        let short = Start {
            z: &cold.z[1..],
            lambda: &cold.lambda,
        };
        let answer = solve(&problem, Some(short));
        let certificate = &answer.certificate;
        assert!(certificate.verified, "{certificate:?}");
        assert!(certificate.interior_point_iterations > 0, "{certificate:?}");
        assert!(
            certificate
                .detail
                .starts_with("verified; the start was ignored")
                && !certificate.detail.contains("crossover did not verify"),
            "{}",
            certificate.detail
        );
        assert_eq!(answer.z, cold.z);
    }

    /// A crossover from the interior point whose support rounds all end on a multiplier with
    /// negative entries (the start: the verified answer with λ raised on every shut row) is
    /// rescued by the search with `z` fixed once no ratio verifies. Without it these three
    /// return `None` (checked); the answer must keep the displacements and satisfy the KKT
    /// conditions recomputed by `solve::kkt_residuals`.
    #[test]
    fn an_interior_point_crossover_ending_on_a_wrong_multiplier_searches_with_z_fixed() {
        for (side, bump) in [(16, 1.0), (24, 0.5), (32, 0.5)] {
            let scene = crate::Scene::shear_box(side, 0, 0.05, 0.0);
            let built = crate::Built::new(&scene).expect("a valid box");
            let problem = built.assemble(&scene);
            let cold = solve(&problem, None);
            assert!(cold.certificate.verified, "{side}: {:?}", cold.certificate);
            let lambda: Vec<f64> = cold
                .theta
                .iter()
                .zip(&cold.lambda)
                .map(|(&t, &l)| if t.abs() <= 1e-12 { l + bump } else { l })
                .collect();
            let start = Start {
                z: &cold.z,
                lambda: &lambda,
            };
            let mut factorizer = Factorizer::new(&problem);
            let (z, lambda, _) = crossover(&problem, start, Origin::InteriorPoint, &mut factorizer)
                .unwrap_or_else(|| panic!("{side}: no verified crossover"));
            assert_kkt_near(&problem, (&z, &lambda), &cold.z, 1e-11, side);
        }
    }

    /// `z` within `tolerance` of `near` (∞-norm), `λ >= 0`, and the KKT residuals of
    /// `(z, λ)`, recomputed by `solve::kkt_residuals`, within the verification tolerance.
    fn assert_kkt_near(
        problem: &Problem,
        (z, lambda): (&[f64], &[f64]),
        near: &[f64],
        tolerance: f64,
        side: usize,
    ) {
        let dz = z
            .iter()
            .zip(near)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(dz <= tolerance, "{side}: dz = {dz:e}");
        assert!(lambda.iter().all(|&l| l >= 0.0), "{side}");
        let theta = problem.theta(z);
        let kkt = crate::solve::kkt_residuals(problem, &theta, lambda);
        assert!(
            kkt.primal <= VERIFY_TOLERANCE
                && kkt.dual <= VERIFY_TOLERANCE
                && kkt.complementarity <= VERIFY_TOLERANCE,
            "{side}: {kkt:?}"
        );
    }

    /// The exchanges alone, from the interior point's iterate (no ratio support and no
    /// multiplier search before them), verify boxes on which the weighted support alone does
    /// not (more than its one factorization and one support solve), and their answer is the
    /// cold route's: the same displacements, a non-negative multiplier and the KKT residuals,
    /// recomputed by `solve::kkt_residuals`, within the tolerance. The boxes and the gap: the
    /// exchanges took 14 and 4 rounds there when the stage came (the weighted support's
    /// factorization, then one per support; counted by a temporary test over boxes of 16² to
    /// 32² at gaps of 1e-12 to 1e-14, sixteenth session).
    #[test]
    fn the_exchanges_from_the_interior_point_verify_on_their_own() {
        for (side, seed, jitter, poly, gap) in
            [(24, 1, 0.02, 0.0, 1e-12), (20, 0, 0.02, 0.2, 1e-12)]
        {
            let scene = crate::Scene::shear_box(side, seed, jitter, poly);
            let built = crate::Built::new(&scene).expect("a valid box");
            let problem = built.assemble(&scene);
            let cold = solve(&problem, None);
            assert!(cold.certificate.verified, "{side}: {:?}", cold.certificate);
            let mut factorizer = Factorizer::new(&problem);
            let mut point = crate::ipm::Iterate::start(&problem);
            let residual = INTERIOR_RESIDUAL;
            crate::ipm::solve_to(&problem, &mut point, gap, residual, 300, &mut factorizer);
            let start = Start {
                z: &point.z,
                lambda: &point.lambda,
            };
            let theta0 = problem.theta(&point.z);
            let mut rounds = 0;
            let (z, lambda) = exchanges(&problem, start, &theta0, &mut factorizer, &mut rounds)
                .unwrap_or_else(|| panic!("{side}: the exchanges did not verify"));
            assert!(rounds > 2, "{side}: the weighted support verified alone");
            let scale = cold.z.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            assert_kkt_near(&problem, (&z, &lambda), &cold.z, 1e-9 * scale, side);
        }
    }
}

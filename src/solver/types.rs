//! The solver's shared types: how a solve ended, its residuals, its answer, its certificate and
//! the record of what ran. Every other solver module imports these; this one imports none of
//! them.

use serde::{Deserialize, Serialize};

use crate::model::problem::Problem;
use crate::model::scene::QpForm;

/// How a solve ended, as in the result JSON.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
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
    /// `[solve] time_limit` passed first: the best answer so far, uncertified.
    TimeLimit,
    /// The run was interrupted (Ctrl-C): the best answer so far, uncertified.
    Interrupted,
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.word())
    }
}

impl Status {
    /// The result JSON's word.
    pub fn word(self) -> &'static str {
        match self {
            Status::Optimal => "optimal",
            Status::Infeasible => "infeasible",
            Status::SolverFailed => "solver_failed",
            Status::NotSolved => "not_solved",
            Status::TimeLimit => "time_limit",
            Status::Interrupted => "interrupted",
        }
    }

    /// Whether the solve returned an answer (displacements, elongations and multipliers): a
    /// solution, or the best point so far of one stopped early.
    pub fn has_answer(self) -> bool {
        matches!(
            self,
            Status::Optimal | Status::TimeLimit | Status::Interrupted
        )
    }
}

/// The algorithm whose answer is returned (the result JSON's `solver.name`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// granet's interior point with the certificate ([`crate::unstable::solver::certify`]).
    Exact,
    /// granet's interior point alone.
    Ipm,
    /// clarabel.
    Clarabel,
    /// One sparse Cholesky solve (no impenetrability).
    Cholesky,
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.word())
    }
}

impl Method {
    /// The result JSON's word.
    pub fn word(self) -> &'static str {
        match self {
            Method::Exact => "exact",
            Method::Ipm => "ipm",
            Method::Clarabel => "clarabel",
            Method::Cholesky => "cholesky",
        }
    }
}

/// KKT residuals of a returned point, in the scaled units (relative to the data's scale).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Kkt {
    /// The most negative elongation, relative to the larger of the wall-motion scale and
    /// `|θ|_∞` (0 when all are >= 0).
    pub primal: f64,
    /// `|Rᵀ(κθ̃ - δ̃ - λ̃)|_∞` and the most negative multiplier, relative to the largest term.
    pub dual: f64,
    /// `max_e |θ̃_e λ̃_e|`, relative to `max(1, |θ̃|_∞) max(1, |λ̃|_∞)`.
    pub complementarity: f64,
}

/// How the certified answer was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Route {
    /// The projection of an interior point onto the optimal face.
    Projection,
    /// The projection of the previous load step's answer (no interior point).
    WarmProjection,
}

/// Why an answer is not verified.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Unverified {
    /// No certificate was asked for (`[solve] exact = false`, or no impenetrability).
    NotAsked,
    /// No projection reached the tolerance before the interior point stopped.
    ToleranceNotReached,
    /// The interior point did not converge (stalled, diverged or broke down).
    InteriorPointFailed,
    /// A matrix of the projection did not factor.
    FactorizationFailed,
    /// The solve was stopped (time limit, interrupt) before a projection verified.
    Stopped,
}

impl Unverified {
    /// Why, in words.
    pub fn describe(self) -> &'static str {
        match self {
            Unverified::NotAsked => "no certificate was asked for",
            Unverified::ToleranceNotReached => "no projection reached the tolerance",
            Unverified::InteriorPointFailed => "the interior point did not converge",
            Unverified::FactorizationFailed => "a matrix of the projection did not factor",
            Unverified::Stopped => "the solve was stopped before a projection verified",
        }
    }
}

/// The backward-error certificate of an answer ([`crate::unstable::solver::certify`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Certificate {
    /// `ε <= tolerance`: the answer is the exact KKT point of the scene with `a` and `δ`
    /// perturbed by at most `ε`.
    pub verified: bool,
    /// `ε`, the larger of `imposed` and `prestress` (infinite, `null` in JSON, when nothing
    /// was measured).
    #[serde(with = "finite_or_null")]
    #[schemars(with = "Option<f64>")]
    pub epsilon: f64,
    /// The perturbation of the imposed elongations `a`, relative to the largest wall
    /// displacement.
    #[serde(with = "finite_or_null")]
    #[schemars(with = "Option<f64>")]
    pub imposed: f64,
    /// The perturbation of the pre-stress `δ`, relative to the larger of `|δ|_∞` and
    /// `κ|θ|_∞`.
    #[serde(with = "finite_or_null")]
    #[schemars(with = "Option<f64>")]
    pub prestress: f64,
    /// The largest `ε` of a verified answer.
    pub tolerance: f64,
    /// How the answer was found (absent when no certificate was asked for).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub method: Option<Route>,
    /// Interior-point iterations before it.
    pub interior_point_iterations: u32,
    /// Numeric factorizations of the projections and of the certificate.
    pub factorizations: usize,
    /// Solid rows (the certified active set).
    pub active: usize,
    /// Unknowns `2n`.
    pub unknowns: usize,
    /// Why it is not verified (absent when it is).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<Unverified>,
}

/// A number that JSON writes as `null` when it is not finite, and reads back as infinite.
mod finite_or_null {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_finite() {
            s.serialize_f64(*v)
        } else {
            s.serialize_none()
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
    }
}

impl Certificate {
    /// The warning of an answer that was asked to be certified and is not: `None` when it is
    /// verified or no certificate was asked for.
    pub fn warning(&self) -> Option<String> {
        if self.verified || self.reason == Some(Unverified::NotAsked) {
            return None;
        }
        let why = self.reason.unwrap_or(Unverified::ToleranceNotReached);
        Some(format!(
            "the answer is not certified ({}; the best backward error was {:.1e}, above {:.0e}); \
             contacts the interior point cannot decide are reported undecided",
            why.describe(),
            self.epsilon,
            self.tolerance
        ))
    }

    /// The record of a solve that asked for no certificate.
    pub fn not_asked(unknowns: usize, tolerance: f64) -> Self {
        Certificate {
            verified: false,
            epsilon: f64::INFINITY,
            imposed: f64::INFINITY,
            prestress: f64::INFINITY,
            tolerance,
            method: None,
            interior_point_iterations: 0,
            factorizations: 0,
            active: 0,
            unknowns,
            reason: Some(Unverified::NotAsked),
        }
    }
}

/// The kind of a phase of a solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum PhaseKind {
    /// granet's interior point.
    InteriorPoint,
    /// granet's interior point from the rescaled start, after the default one jammed.
    RescaledInteriorPoint,
    /// A projection onto the optimal face and its certificate.
    Projection,
    /// clarabel.
    Clarabel,
    /// One sparse Cholesky solve.
    Cholesky,
}

/// How a phase ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum PhaseEnd {
    /// Converged (an interior point), verified (a projection), solved (clarabel, Cholesky).
    Done,
    /// Reached its iteration cap still making progress.
    Capped,
    /// Stalled by rounding.
    Stalled,
    /// Stalled far from the solution (the iterates jammed against the boundary).
    Jammed,
    /// The iterates diverged (the constraint set may be empty).
    Diverged,
    /// A factorization or a step failed.
    Breakdown,
    /// A projection whose certificate did not reach the tolerance.
    NotVerified,
    /// clarabel's certificate of primal infeasibility.
    Infeasible,
    /// clarabel ended with reduced accuracy.
    Inaccurate,
    /// clarabel (or the Cholesky solve) failed.
    Failed,
    /// Stopped by the time limit or an interrupt.
    Stopped,
}

/// One phase of a solve, as it ran.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Phase {
    /// What ran.
    pub kind: PhaseKind,
    /// How it ended.
    pub end: PhaseEnd,
    /// Iterations (interior points, clarabel).
    pub iterations: u32,
    /// Numeric factorizations.
    pub factorizations: usize,
    /// Seconds.
    pub seconds: f64,
    /// The duality gap asked for (interior points) or reached (clarabel), relative.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gap: Option<f64>,
    /// The certificate's `ε` (projections).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub epsilon: Option<f64>,
}

/// A solution of the scaled problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// How it ended.
    pub status: Status,
    /// The algorithm whose answer this is.
    pub method: Method,
    /// The form handed to clarabel.
    pub form: Option<QpForm>,
    /// The last phase's own words, for people (clarabel's status, the interior point's end).
    pub detail: String,
    /// Iterations: interior-point ones for granet's solvers, clarabel's for clarabel.
    pub iterations: u32,
    /// `z̃`, the scaled interior displacements.
    pub z: Vec<f64>,
    /// `θ̃ = R z̃ + ã` on the rows.
    pub theta: Vec<f64>,
    /// `λ̃ >= 0` on the rows (zero for the unconstrained solve).
    pub lambda: Vec<f64>,
    /// Residuals computed from `z̃` and `λ̃`.
    pub kkt: Kkt,
    /// The certificate (the exact route only).
    pub certificate: Option<Certificate>,
    /// The certified active set, when the certificate is verified.
    pub solid: Option<Vec<bool>>,
    /// The interior point's gap and feasibility tolerance that this answer was solved to.
    pub tolerance: f64,
    /// What ran, in order.
    pub phases: Vec<Phase>,
}

/// `|v|_∞` (0 for an empty vector; NaN entries are dropped, so callers check finiteness).
pub fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// The scale of the stationarity residual `Rᵀ(κθ - δ - λ)`: the largest of its three terms taken
/// one by one, `max(1, |Rᵀκθ|_∞, |Rᵀδ|_∞, |Rᵀλ|_∞)`, as clarabel measures its dual residual.
/// Not `|λ|_∞`: along a self-stress of the solid rows the multipliers are unbounded, and a
/// residual relative to them would hide stationarity errors; `Rᵀλ` does not grow along one.
pub fn stationarity_scale(problem: &Problem, kt: &[f64], lambda: &[f64]) -> f64 {
    1.0f64
        .max(inf_norm(&problem.rt_mul(kt)))
        .max(inf_norm(&problem.rt_mul(&problem.delta_scaled)))
        .max(inf_norm(&problem.rt_mul(lambda)))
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
        primal: primal / 1.0f64.max(inf(theta)),
        dual: (stationarity / term).max(negative / term),
        complementarity: comp / (1.0f64.max(inf(theta)) * 1.0f64.max(inf(lambda))),
    }
}

//! From a solution to what it means: contact states, the Theorem 5.1 check, the order parameter.
//!
//! # Deciding solid or broken
//! An interior-point solution never has `θ_e = 0` exactly, and in these problems most contacts
//! are degenerate (`θ_e = λ_e = 0`), so a bare threshold on `θ` is wrong both ways. The decision
//! uses the primal-dual pair `(θ̃_e, λ̃_e)` of the scaled problem. Near the end of the central
//! path `θ̃_e λ̃_e ≈ μ` for every contact, with `μ` at the solver tolerance `τ`, so
//! - a strictly active contact has `λ̃_e = O(1)` and `θ̃_e ≈ μ/λ̃_e`: `θ̃ ≪ λ̃`;
//! - a degenerate active contact has `θ̃_e ≈ λ̃_e ≈ √μ`;
//! - a broken contact has `θ̃_e = O(gap)` and `λ̃_e ≈ μ/θ̃_e`: `θ̃ ≫ λ̃`.
//!
//! The margin `m_e = log10(θ̃_e / max(λ̃_e, √τ))` puts all three on one axis: solid when
//! `m_e <= -1` and `λ̃_e >= 10 √τ` (the multiplier clearly above the degenerate level and the
//! elongation at least ten times below it), broken when `m_e >= 1` and `θ̃_e >= 10 √τ`, and
//! *undecided* otherwise: the output at this tolerance cannot tell — a degenerate active contact
//! and one open by less than `√τ` look the same (a tighter tolerance or the certificate can).
//! `|m_e|` is the per-contact decision margin in decades.

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use crate::model::boundary::Boundary;
use crate::model::graph::ContactGraph;
use crate::model::problem::Problem;
use crate::solver::Solution;

/// Solid-like (active) or broken (inactive), or undecidable from this solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum State {
    /// `θ_e = 0`: the constraint is active.
    Solid,
    /// `θ_e > 0`: the contact opened.
    Broken,
    /// The solution at this tolerance cannot tell.
    Undecided,
    /// `θ_e < 0`: the disks interpenetrate (only without impenetrability).
    Overlap,
    /// Both disks belong to one boundary group: they move as one rigid body, so the contact
    /// is no constraint of the problem (no elongation, no reaction), neither solid nor broken.
    InGroup,
}

impl std::fmt::Display for State {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.word())
    }
}

impl State {
    /// The result JSON's word.
    pub fn word(self) -> &'static str {
        match self {
            State::Solid => "solid",
            State::Broken => "broken",
            State::Undecided => "undecided",
            State::Overlap => "overlap",
            State::InGroup => "in_group",
        }
    }
}

/// The split of solid-like contacts (docs/model.md, "Contact states").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Motion {
    /// `u_j - u_i = 0`: the pair moves as one translation.
    Stuck,
    /// `u_j - u_i ⊥ q_e`, not zero: the pair slides (an infinitesimal relative rotation).
    Sheared,
}

impl std::fmt::Display for Motion {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.word())
    }
}

impl Motion {
    /// The result JSON's word.
    pub fn word(self) -> &'static str {
        match self {
            Motion::Stuck => "stuck",
            Motion::Sheared => "sheared",
        }
    }
}

/// The decision for one contact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ContactState {
    /// The state.
    pub state: State,
    /// For solid contacts, stuck or sheared.
    pub motion: Option<Motion>,
    /// The margin `m_e` in decades (negative: solid side; positive: broken side).
    pub margin: f64,
    /// Tangential relative displacement `s_e = (u_j - u_i) · q_e^⊥`, physical units.
    pub tangential: f64,
}

/// Tolerances of the classification, all relative to the scaled problem.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Thresholds {
    /// Whether `θ̃` is exact to rounding (a direct solve without impenetrability, or an active
    /// set with a verified KKT certificate): then a contact is solid when `|θ̃_e| <=`
    /// [`ROUNDING`], broken when larger, overlapping when negative.
    pub exact: bool,
    /// The solver tolerance `τ`.
    pub tolerance: f64,
    /// `√τ`: the level of degenerate pairs.
    pub degenerate: f64,
    /// Decades of margin needed for a decision.
    pub decades: f64,
    /// `|u_j - u_i|` below this (relative to the wall-motion scale) is stuck.
    pub stuck: f64,
}

/// Decades of margin an interior-point state needs: solid when `m_e <= -DECISION_DECADES`,
/// broken when `m_e >= DECISION_DECADES` and `θ̃_e >= 10^DECISION_DECADES √τ`.
pub const DECISION_DECADES: f64 = 1.0;

impl Thresholds {
    /// The thresholds for an interior-point solve at tolerance `tolerance`.
    pub fn for_tolerance(tolerance: f64) -> Self {
        Thresholds {
            exact: false,
            tolerance,
            degenerate: tolerance.sqrt(),
            decades: DECISION_DECADES,
            stuck: tolerance.sqrt(),
        }
    }

    /// The thresholds for an exact solution (see [`Thresholds::exact`]).
    pub fn exact() -> Self {
        Thresholds {
            exact: true,
            ..Self::for_tolerance(ROUNDING * ROUNDING)
        }
    }
}

/// `|q × q'|` (the sine of the angle between two unit contact directions) at or below this
/// counts as collinear in the Theorem 5.1 check: angles down to about 1e-12 rad are resolved.
pub const COLLINEARITY_TOLERANCE: f64 = 1e-12;

/// `|θ̃|` below this (relative to the wall-motion scale) is zero when `θ̃` is exact data or the
/// result of one direct solve.
pub const ROUNDING: f64 = 1e-12;

/// Classifies every edge. Edges joining two boundary particles have exact data: solid when
/// `|a_e|` is within the boundary-feasibility tolerance ([`Problem::a_tolerance`]), broken
/// otherwise.
pub fn contact_states(
    problem: &Problem,
    graph: &ContactGraph,
    group_of: &[Option<usize>],
    solution: &Solution,
    displacements: &[Vector2<f64>],
    thresholds: &Thresholds,
) -> Vec<ContactState> {
    graph
        .edges()
        .iter()
        .enumerate()
        .map(|(e, &[i, j])| {
            let (state, margin) = match (problem.row_of_edge[e], &solution.solid) {
                // A certified answer: solid means in the certified active set.
                (Some(r), Some(solid)) => {
                    certified(solid[r], solution.theta[r], solution.lambda[r])
                }
                (Some(r), None) => decide(
                    solution.theta[r],
                    solution.lambda[r].max(0.0),
                    false,
                    thresholds,
                ),
                (None, _) if group_of[i].is_some() && group_of[i] == group_of[j] => {
                    (State::InGroup, 0.0)
                }
                // Data fixed by the walls: zero within the boundary-feasibility tolerance, the
                // same one that accepted the input.
                (None, _) => decide_data(problem.a[e], problem.a_tolerance[e]),
            };
            let rel = displacements[j] - displacements[i];
            let q = problem.directions[e];
            let tangential = rel.dot(&Vector2::new(-q.y, q.x));
            let motion = (state == State::Solid).then(|| {
                if rel.norm() <= thresholds.stuck * problem.scale {
                    Motion::Stuck
                } else {
                    Motion::Sheared
                }
            });
            ContactState {
                state,
                motion,
                margin,
                tangential,
            }
        })
        .collect()
}

/// The state of a row of a certified answer and its margin, `log10(max(θ̃, ε₀) / max(λ̃, ε₀))`
/// with `ε₀` the certificate's tolerance: how many decades the elongation or the reaction stands
/// above the level the certificate resolves.
fn certified(solid: bool, theta: f64, lambda: f64) -> (State, f64) {
    let floor = crate::solver::settings::CertifySettings::default().tolerance;
    let margin = (theta.max(floor) / lambda.max(floor)).log10();
    (if solid { State::Solid } else { State::Broken }, margin)
}

/// The decision on an elongation that is exact data up to `tolerance` (same units): solid when
/// `|θ| <= tolerance`, broken above, overlap below; the margin is `log10(|θ| / tolerance)`.
pub fn decide_data(theta: f64, tolerance: f64) -> (State, f64) {
    let margin = (theta.abs().max(f64::MIN_POSITIVE) / tolerance).log10();
    if theta.abs() <= tolerance {
        (State::Solid, margin)
    } else if theta > 0.0 {
        (State::Broken, margin)
    } else {
        (State::Overlap, margin)
    }
}

/// The decision rule of the module docs, on the scaled pair `(θ̃, λ̃)`. `exact`: `θ̃` is data
/// (a boundary-boundary edge), decided up to rounding.
pub fn decide(theta: f64, lambda: f64, exact: bool, t: &Thresholds) -> (State, f64) {
    if exact || t.exact {
        return decide_data(theta, ROUNDING);
    }
    let theta_pos = theta.max(f64::MIN_POSITIVE);
    let reference = lambda.max(t.degenerate);
    let margin = (theta_pos / reference).log10();
    let clear = 10f64.powf(t.decades) * t.degenerate;
    // Solid needs a multiplier clearly above the degenerate level: a small θ̃ alone cannot
    // tell an active contact from one open by less than the output resolves (seen: contacts
    // open by 1e-8 of the wall scale read solid at τ = 1e-12 under the rule without it).
    let state = if margin <= -t.decades && lambda >= clear {
        State::Solid
    } else if margin >= t.decades && theta >= 10f64.powf(t.decades) * t.degenerate {
        State::Broken
    } else {
        State::Undecided
    };
    (state, margin)
}

/// The Theorem 5.1 verdict.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Theorem {
    /// `true`: every interior vertex has two solid, non-collinear contacts; `false`: some has
    /// not; `null`: no certain violation, but undecided contacts leave some vertex open.
    pub holds: Option<bool>,
    /// Interior ids with fewer than two solid, non-collinear contacts, even counting every
    /// undecided contact as solid.
    pub violations: Vec<usize>,
    /// Interior ids whose verdict depends on undecided contacts.
    pub undecided: Vec<usize>,
    /// `|q × q'|` below this counts as collinear.
    pub collinearity_tolerance: f64,
    /// Whether the paper's hypotheses were checked in the same run (`[outputs] hypotheses`):
    /// without them the verdict says nothing about whether the theorem applies.
    #[serde(default)]
    pub hypotheses_checked: bool,
    /// The hypotheses that fail (checked ones only), by name.
    #[serde(default)]
    pub failed_hypotheses: Vec<crate::checks::Hypothesis>,
}

/// Whether two contacts among `dirs` are non-collinear.
pub(crate) fn spans_plane(dirs: &[Vector2<f64>], tolerance: f64) -> bool {
    for a in 0..dirs.len() {
        for b in a + 1..dirs.len() {
            if (dirs[a].x * dirs[b].y - dirs[a].y * dirs[b].x).abs() > tolerance {
                return true;
            }
        }
    }
    false
}

/// Checks the conclusion of Theorem 5.1 at every interior vertex.
///
/// # Runtime
/// `O(Σ deg²)`, linear for bounded degree.
pub fn theorem(
    problem: &Problem,
    graph: &ContactGraph,
    boundary: &Boundary,
    states: &[ContactState],
) -> Theorem {
    let tolerance = COLLINEARITY_TOLERANCE;
    let mut violations = Vec::new();
    let mut undecided = Vec::new();
    for &i in &boundary.interior {
        let mut sure = Vec::new();
        let mut maybe = Vec::new();
        for &(_, e) in graph.incident(i) {
            match states[e].state {
                State::Solid => sure.push(problem.directions[e]),
                State::Undecided => maybe.push(problem.directions[e]),
                State::Broken | State::Overlap | State::InGroup => {}
            }
        }
        if spans_plane(&sure, tolerance) {
            continue;
        }
        sure.extend(maybe);
        if spans_plane(&sure, tolerance) {
            undecided.push(i);
        } else {
            violations.push(i);
        }
    }
    let holds = if !violations.is_empty() {
        Some(false)
    } else if !undecided.is_empty() {
        None
    } else {
        Some(true)
    };
    Theorem {
        holds,
        violations,
        undecided,
        collinearity_tolerance: tolerance,
        hypotheses_checked: false,
        failed_hypotheses: Vec::new(),
    }
}

/// The order parameter `ρ(i, k)` (Def. 6.2): solid edges over all edges among the vertices
/// within `k` hops of `i` (an edge counts when both ends are in the ball); `None` when the ball
/// holds no edge (always for `k = 0`). Undecided edges count in the denominator and not in the
/// numerator, so with undecided contacts `ρ` is a lower bound (a certified answer decides them all).
///
/// # Runtime
/// `O(N · |ball| · degree)`: a breadth-first search per vertex.
pub fn order_parameter(
    graph: &ContactGraph,
    states: &[ContactState],
    k: usize,
) -> Vec<Option<f64>> {
    let n = graph.vertex_count();
    let mut stamp = vec![usize::MAX; n];
    let mut ball = Vec::new();
    (0..n)
        .map(|i| {
            ball.clear();
            ball.push(i);
            stamp[i] = i;
            let mut frontier = 0;
            for _ in 0..k {
                let end = ball.len();
                if frontier == end {
                    break;
                }
                for b in frontier..end {
                    let v = ball[b];
                    for &(w, _) in graph.incident(v) {
                        if stamp[w] != i {
                            stamp[w] = i;
                            ball.push(w);
                        }
                    }
                }
                frontier = end;
            }
            let (mut all, mut solid) = (0usize, 0usize);
            for &v in &ball {
                for &(w, e) in graph.incident(v) {
                    if w > v && stamp[w] == i && states[e].state != State::InGroup {
                        all += 1;
                        if states[e].state == State::Solid {
                            solid += 1;
                        }
                    }
                }
            }
            (all > 0).then(|| solid as f64 / all as f64)
        })
        .collect()
}

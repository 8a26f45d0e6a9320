//! The result: what a run reports, in the shape of the result JSON of `docs/reference.md`.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

pub use crate::analysis::bands::Band;
use crate::analysis::{Motion, State};
pub use crate::checks::{Check, Hypotheses, Hypothesis, Witness};
use crate::model::scene::QpForm;
use crate::solver::types::{Certificate, Kkt, Method, Phase, Status};

/// One stage that ran, with its wall-clock time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Stage {
    /// `build`, `checks`, `assemble`, `solve`, `solve.clarabel`, `analysis`, `output`.
    pub name: String,
    /// Seconds.
    pub seconds: f64,
}

/// One contact in canonical edge order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Contact {
    /// Smaller end.
    pub i: usize,
    /// Larger end.
    pub j: usize,
    /// `θ_e = (u_j - u_i) · q_e`, physical length.
    pub elongation: f64,
    /// `μ_e = d⁻³ λ_e`, energy units.
    pub reaction: f64,
    /// `solid`, `broken`, `undecided`, or `overlap` (negative elongation, only without
    /// impenetrability).
    pub state: State,
    /// For solid contacts: `stuck` or `sheared`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motion: Option<Motion>,
    /// Tangential relative displacement `(u_j - u_i) · q_e^⊥`.
    pub tangential: f64,
    /// Decision margin in decades (negative: solid side).
    pub margin: f64,
}

/// What the solver did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SolverReport {
    /// `exact`, `ipm`, `clarabel` or `cholesky`.
    pub name: Method,
    /// `lifted` or `reduced` for clarabel.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub form: Option<QpForm>,
    /// The last phase's own words (clarabel's status, the interior point's end, the
    /// certificate's verdict).
    pub status: String,
    /// Interior-point iterations (clarabel's for clarabel).
    pub iterations: u32,
    /// The tolerance asked for.
    pub tolerance: f64,
    /// Residuals computed by granet from the returned point.
    pub kkt: Kkt,
    /// The length scale `s` of the nondimensionalization (the largest wall displacement).
    pub length_scale: f64,
    /// The certificate; `verified` is false for the interior point alone.
    pub certificate: Certificate,
    /// What ran, in order.
    pub phases: Vec<Phase>,
}

/// The peak resident memory of this process so far, in bytes (`VmHWM` of `/proc/self/status`;
/// `None` where that does not exist).
pub fn peak_memory_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// One load step (`[effects] steps`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct LoadStep {
    /// 1-based step number.
    pub step: usize,
    /// Fraction of the wall motion applied.
    pub fraction: f64,
    /// Seconds of this step's solve.
    pub seconds: f64,
    /// The solver that answered the step.
    pub solver: Method,
    /// Its interior-point iterations.
    pub iterations: u32,
    /// Numeric factorizations of the certification (certified solves).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub factorizations: Option<usize>,
    /// Whether the step's answer was verified (certified solves).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub verified: Option<bool>,
    /// The certificate's `ε` (certified solves).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub epsilon: Option<f64>,
    /// Solid rows of the certified answer (certified solves).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub active: Option<usize>,
    /// How the step's solve ended.
    pub status: Status,
}

/// Counts of contact states.
#[derive(
    Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
pub struct StateCounts {
    /// Solid-like contacts.
    pub solid: usize,
    /// Of them, stuck.
    pub stuck: usize,
    /// Of them, sheared.
    pub sheared: usize,
    /// Broken contacts.
    pub broken: usize,
    /// Contacts the output cannot decide.
    pub undecided: usize,
    /// Interpenetrating contacts (only without impenetrability).
    #[serde(default)]
    pub overlap: usize,
    /// Contacts between two disks of one boundary group (no constraint: neither solid nor
    /// broken, outside the solid fraction and the order parameter).
    #[serde(default)]
    pub in_group: usize,
}

/// The answer of one load step, for files with one frame a step (not in the result JSON).
#[derive(Debug, Clone, PartialEq)]
pub struct StepAnswer {
    /// The load step (from 1).
    pub step: usize,
    /// The fraction of the wall motion applied.
    pub fraction: f64,
    /// Displacement of every particle.
    pub displacements: Vec<[f64; 2]>,
    /// Every contact in canonical edge order.
    pub contacts: Vec<Contact>,
}

/// A particle's free direction in the report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct FreeDirection {
    /// The particle id.
    pub particle: usize,
    /// The unit direction.
    pub direction: [f64; 2],
}

/// Everything a run computed, for library users who want more than the report.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The geometry.
    pub built: crate::model::build::Built,
    /// The assembled problem (absent for `check`).
    pub problem: Option<crate::model::problem::Problem>,
    /// The solution (absent for `check`).
    pub solution: Option<crate::solver::Solution>,
    /// Contact states (absent when no output needs them).
    pub states: Option<Vec<crate::analysis::ContactState>>,
    /// Displacements of every particle (absent for `check`).
    pub displacements: Option<Vec<nalgebra::Vector2<f64>>>,
    /// With load steps and contact rows asked for: every step's answer, the last included.
    pub step_answers: Vec<StepAnswer>,
    /// The steps of `[outputs] path_frames` along an updated load path, in step order.
    pub path_frames: Vec<PathFrame>,
    /// The report.
    pub report: Report,
}

/// The centres, contacts and contact states after one step of an updated load path: what a
/// picture of the step needs, kept for the steps of `[outputs] path_frames`.
#[derive(Debug, Clone, PartialEq)]
pub struct PathFrame {
    /// 1-based step number.
    pub step: usize,
    /// Fraction of the wall motion the walls are at.
    pub fraction: f64,
    /// Every particle's centre after the step.
    pub centres: Vec<nalgebra::Point2<f64>>,
    /// The contacts the step was solved on, in canonical edge order.
    pub edges: Vec<[usize; 2]>,
    /// Each contact's state at the step's answer.
    pub states: Vec<State>,
}

/// The result of a run or a check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Report {
    /// The scene's name.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// `optimal`, `infeasible`, `solver_failed` or `not_solved`.
    pub status: Status,
    /// Why the status is not `optimal`, when it is not.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
    /// Number of particles.
    pub particles: usize,
    /// Number of interior particles.
    pub interior: usize,
    /// Number of contacts (edges of Γ).
    pub edges: usize,
    /// The stages that ran, in order.
    pub stages: Vec<Stage>,
    /// Displacement of every particle (absent when nothing was solved).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub displacements: Option<Vec<[f64; 2]>>,
    /// Per contact, in canonical edge order.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contacts: Option<Vec<Contact>>,
    /// Counts of the contact states.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub states: Option<StateCounts>,
    /// The energy `Q`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy: Option<f64>,
    /// What the solver did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub solver: Option<SolverReport>,
    /// The Theorem 5.1 check.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub theorem: Option<crate::analysis::Theorem>,
    /// One entry per hypothesis.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hypotheses: Option<Hypotheses>,
    /// Per `k`, per particle (`null` where the ball holds no edge).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub order_parameter: Option<BTreeMap<String, Vec<Option<f64>>>>,
    /// The rigid clusters of the solid network, when `[outputs] rigid_clusters` asks.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rigid_clusters: Option<crate::analysis::clusters::RigidClusters>,
    /// Whether the displacements are unique (rank R = 2n, Prop. 4.4); absent when nothing
    /// was solved.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unique: Option<bool>,
    /// The free directions of single particles: each particle that moves without changing any
    /// contact, with the direction; its displacement along it is zero (the minimum-norm
    /// answer).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub free_directions: Vec<FreeDirection>,
    /// The process's peak resident memory at the end of the run, in bytes (Linux: `VmHWM`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak_memory_bytes: Option<u64>,
    /// The load steps, when `[effects] steps > 1`; the answer above is the last step's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steps: Option<Vec<LoadStep>>,
    /// The load path, with `[effects] geometry = "updated"`: one record a step.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path: Option<Vec<PathStep>>,
    /// Notes on tolerances that decided something about the input (for example the boundary
    /// feasibility tolerance accepting a wall motion that shortens a boundary edge by rounding).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

impl Report {
    /// The result JSON, pretty-printed.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("reports serialize")
    }

    /// The seconds of a stage, if it ran.
    pub fn stage_seconds(&self, name: &str) -> Option<f64> {
        self.stages
            .iter()
            .find(|s| s.name == name)
            .map(|s| s.seconds)
    }

    /// The names of the stages that ran, in order.
    pub fn stage_names(&self) -> Vec<&str> {
        self.stages.iter().map(|s| s.name.as_str()).collect()
    }

    /// The scene's name and the status, as plots title them.
    pub fn title(&self) -> String {
        match &self.name {
            Some(name) => format!("{name}: {}", self.status.word()),
            None => self.status.word().to_string(),
        }
    }

    /// A short human summary.
    pub fn summary(&self) -> String {
        let mut out = String::new();
        if let Some(name) = &self.name {
            out += &format!("scene      {name}\n");
        }
        out += &format!(
            "particles  {} ({} interior), contacts {}\n",
            self.particles, self.interior, self.edges
        );
        out += &format!("status     {}", self.status.word());
        if let Some(m) = &self.message {
            out += &format!(": {m}");
        }
        out += "\n";
        if let Some(s) = &self.states {
            out += &format!(
                "contacts   {} solid ({} stuck, {} sheared), {} broken, {} undecided",
                s.solid, s.stuck, s.sheared, s.broken, s.undecided
            );
            if s.overlap > 0 {
                out += &format!(", {} overlapping", s.overlap);
            }
            if s.in_group > 0 {
                out += &format!("; {} within one wall group (not counted)", s.in_group);
            }
            if self
                .solver
                .as_ref()
                .is_some_and(|v| v.certificate.method.is_some() && !v.certificate.verified)
            {
                out += "; not certified: decided from the uncertified answer";
            }
            out += "\n";
        }
        if let Some(solver) = &self.solver {
            out += &format!(
                "solver     {}{} {} in {} iterations; KKT primal {:.1e}, dual {:.1e}, complementarity {:.1e}\n",
                solver.name.word(),
                solver.form.map(|f| format!(" ({})", f.word())).unwrap_or_default(),
                solver.status,
                solver.iterations,
                solver.kkt.primal,
                solver.kkt.dual,
                solver.kkt.complementarity
            );
        }
        if let Some(e) = self.energy {
            out += &format!("energy     {e:.6e}\n");
        }
        if let Some(t) = &self.theorem {
            let verdict = match t.holds {
                Some(true) => "holds".to_string(),
                Some(false) => format!(
                    "fails at {} interior particle(s): {:?}",
                    t.violations.len(),
                    &t.violations[..t.violations.len().min(10)]
                ),
                None => format!("undecided at {} interior particle(s)", t.undecided.len()),
            };
            let premise = if !t.hypotheses_checked {
                " (the paper's hypotheses were not checked: [outputs] hypotheses = true)"
                    .to_string()
            } else if t.failed_hypotheses.is_empty() {
                " (every hypothesis of the paper holds)".to_string()
            } else {
                format!(
                    " (hypotheses that fail, so the theorem does not apply: {})",
                    t.failed_hypotheses
                        .iter()
                        .map(|h| h.word())
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            };
            out += &format!("theorem    {verdict}{premise}\n");
        }
        if let Some(h) = &self.hypotheses {
            let fmt = |v: Option<bool>| match v {
                Some(true) => "yes",
                Some(false) => "NO",
                None => "?",
            };
            let list: Vec<String> = h
                .iter()
                .map(|(k, c)| format!("{k} {}", fmt(c.holds)))
                .collect();
            out += &format!("hypotheses {}\n", list.join(", "));
        }
        for w in &self.warnings {
            out += &format!("warning    {w}\n");
        }
        let stages: Vec<String> = self
            .stages
            .iter()
            .map(|s| format!("{} {:.3}s", s.name, s.seconds))
            .collect();
        out += &format!("stages     {}\n", stages.join(", "));
        out += &self.path_table();
        out
    }
}

/// One step of a load path with the geometry updated (`[effects] geometry = "updated"`): the
/// contact network, the forces and the measured interpenetration after the step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PathStep {
    /// 1-based step number.
    pub step: usize,
    /// Fraction of the wall motion the walls are at.
    pub fraction: f64,
    /// How the step's solve ended.
    pub status: Status,
    /// Contacts of the graph the step was solved on.
    pub contacts: usize,
    /// Solid contacts.
    pub solid: usize,
    /// Broken contacts.
    pub broken: usize,
    /// Undecided contacts (an uncertified step).
    pub undecided: usize,
    /// Contacts made before this step: pairs the contact rule found at the previous step's end.
    pub made: usize,
    /// Broken contacts that left the graph before this step, beyond the rule's reach.
    pub lost: usize,
    /// The energy `Q` at the step's answer (absent without one).
    pub energy: Option<f64>,
    /// The force the contacts exert on each boundary group, `[fx, fy]`, by group name.
    pub wall_forces: BTreeMap<String, [f64; 2]>,
    /// The mean contact stress `σ = (1/A) Σ_e f_e L_e q_e q_eᵀ` (tension positive) over the
    /// contacts not within one group, at the configuration after the step.
    pub stress: [[f64; 2]; 2],
    /// `A`: the area of the convex hull of the centres after the step.
    pub area: f64,
    /// Theorem 5.1's verdict at the step (`null` when undecided contacts leave it open).
    pub theorem_holds: Option<bool>,
    /// Whether the step's answer is certified.
    pub certified: bool,
    /// The certificate's `ε` (certified solves).
    pub epsilon: Option<f64>,
    /// The largest interpenetration after the step: how far below its contact distance a
    /// contact of the step came once the particles moved by the step's displacements (the
    /// constraint is linearized, so this is of the second order of the increment).
    pub max_overlap: f64,
    /// The largest difference between a contact's exact elongation after the step and the
    /// linearized one the step solved for: the second-order error of the increment.
    pub linearization_error: f64,
    /// Interior particles with no contact in the step's graph (they move along free directions).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub rattlers: Vec<usize>,
    /// Whether the normal matrix kept the previous step's symbolic analysis.
    pub symbolic_reused: bool,
    /// Numeric factorizations of the step's solve.
    pub factorizations: Option<usize>,
    /// Seconds of the step (solve and update).
    pub seconds: f64,
    /// The broken contacts grouped into connected bands (`docs/load-path.md`).
    #[serde(default)]
    pub bands: Vec<Band>,
    /// The geometric hypotheses (triangulation, delaunay, a3_gaps, generic_prestress) that
    /// fail on the geometry and graph the step was solved at; absent unless
    /// `[outputs] hypotheses`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failed_hypotheses: Option<Vec<Hypothesis>>,
    /// Whether one rigid cluster of the step's solid contacts joins the two groups of
    /// `[outputs] percolates` (absent unless asked, or without an answer).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub percolates: Option<bool>,
}

impl Report {
    /// The load path as a table, one line a step (empty without a path).
    pub fn path_table(&self) -> String {
        let Some(path) = &self.path else {
            return String::new();
        };
        let mut out = String::from(
            "path       step fraction  solid broken  made  lost             energy  max_overlap  \
             lin_error  bands  certified\n",
        );
        for p in path {
            out += &format!(
                "           {:>4} {:>8.4} {:>6} {:>6} {:>5} {:>5} {:>18} {:>12.3e} {:>10.3e} {:>6}  {}\n",
                p.step,
                p.fraction,
                p.solid,
                p.broken,
                p.made,
                p.lost,
                p.energy.map_or("-".to_string(), |e| format!("{e:.11e}")),
                p.max_overlap,
                p.linearization_error,
                p.bands.len(),
                if p.certified {
                    format!("yes ({:.1e})", p.epsilon.unwrap_or(0.0))
                } else {
                    format!("no ({})", p.status.word())
                }
            );
        }
        out
    }
}

/// The JSON Schema of the result JSON ([`Report`]), generated from the types that write it:
/// the one description of its keys and words that the Python records are tested against.
pub fn result_schema() -> String {
    let schema = schemars::schema_for!(Report);
    serde_json::to_string_pretty(&schema).expect("schemas serialize")
}

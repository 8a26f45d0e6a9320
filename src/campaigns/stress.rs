//! A randomized stress campaign: many random scenes across length scales, `d`, jitter,
//! polydispersity, wall motions and solver modes, each run through the whole pipeline, with
//! honest counts of what went wrong (`granet stress`).
//!
//! Every case is generated from `(seed, index)` alone ([`random_scene`]), so a reported case is
//! replayed by generating it again (or from the scene file `granet stress` can print), and the
//! counts do not depend on the number of threads.
//!
//! What is counted, per case: a *crash* is a panic (caught; always a bug); an *error* is an
//! [`Error`] by kind (for example the walls of a strongly jittered box shortening a corner
//! contact: the right answer for that scene); otherwise the status, whether granet's own KKT
//! residuals exceed [`StressSettings::kkt_limit`], whether a certified run failed to verify
//! its certificate, and the number of undecided contacts.

use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::model::scene::{
    ContactsSpec, Delta, Effects, Generator, GroupSpec, ModelSpec, Outputs, PackingSpec, Side,
    SolveSettings,
};
use crate::Scene;

/// Settings of a stress campaign, with [`Default`] and [`StressSettings::validate`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StressSettings {
    /// Number of random scenes.
    pub cases: usize,
    /// The campaign's seed; case `k` is generated from `(seed, k)`.
    pub seed: u64,
    /// Worker threads (0: as many as the machine has).
    pub threads: usize,
    /// The largest number of disks per row and of rows (`N <= max_side²`), at least 3.
    pub max_side: usize,
    /// Fraction of the cases certified (`[solve] exact = true`, the default), in `[0, 1]`; the
    /// others are solved by the interior point alone.
    pub exact_fraction: f64,
    /// A solved case whose largest KKT residual (granet's own, relative) exceeds this counts as
    /// a KKT failure.
    pub kkt_limit: f64,
    /// How many failing cases to list in the result (crashes first).
    pub list_limit: usize,
}

impl Default for StressSettings {
    fn default() -> Self {
        StressSettings {
            cases: 1000,
            seed: 0,
            threads: 2,
            max_side: 20,
            exact_fraction: 1.0,
            kkt_limit: 1e-6,
            list_limit: 50,
        }
    }
}

impl StressSettings {
    /// Checks ranges.
    pub fn validate(&self) -> Result<()> {
        if self.cases == 0 {
            return Err(Error::field("stress.cases", "must be at least 1"));
        }
        if self.max_side < 3 {
            return Err(Error::field(
                "stress.max_side",
                format!(
                    "{} is below 3 (the side walls need three rows)",
                    self.max_side
                ),
            ));
        }
        if !(0.0..=1.0).contains(&self.exact_fraction) {
            return Err(Error::field(
                "stress.exact_fraction",
                format!("{} is outside [0, 1]", self.exact_fraction),
            ));
        }
        if !(self.kkt_limit.is_finite() && self.kkt_limit > 0.0) {
            return Err(Error::field(
                "stress.kkt_limit",
                format!("{} is not a positive number", self.kkt_limit),
            ));
        }
        Ok(())
    }
}

/// The random parameters of one case (enough to regenerate and to read the scene at a glance).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseParameters {
    /// Disks per row.
    pub nx: usize,
    /// Rows.
    pub ny: usize,
    /// The length unit: the spacing of the lattice (twice the mean radius).
    pub spacing: f64,
    /// `d` in units of the spacing.
    pub d_over_spacing: f64,
    /// The largest wall displacement in units of the spacing.
    pub motion_over_spacing: f64,
    /// Jitter as a fraction of the spacing.
    pub jitter: f64,
    /// Polydispersity.
    pub polydispersity: f64,
    /// Whether the top wall also rotates.
    pub rotating: bool,
    /// Solver tolerance.
    pub tolerance: f64,
    /// Whether a certificate is asked for.
    pub exact: bool,
}

/// What one case gave.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseResult {
    /// The case's index (with the campaign's seed it regenerates the scene).
    pub index: usize,
    /// Its parameters.
    pub parameters: CaseParameters,
    /// `optimal`, `infeasible`, `solver_failed`, `not_solved`, `error` or `crash`.
    pub outcome: String,
    /// The error kind (`interpenetration`, `field`, ...) or the panic message.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub detail: Option<String>,
    /// The largest of granet's KKT residuals (solved cases).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kkt: Option<f64>,
    /// Whether the certificate verified (certified cases that were solved).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub verified: Option<bool>,
    /// For `infeasible` cases: whether the solver's Farkas certificate checks
    /// ([`crate::checks::a1::farkas_holds`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub certified_infeasible: Option<bool>,
    /// Undecided contacts.
    pub undecided: usize,
    /// Contacts.
    pub contacts: usize,
    /// Seconds of the run.
    pub seconds: f64,
}

impl CaseResult {
    /// Whether the case counts against granet: a crash, a KKT failure, an unverified certified
    /// result or an infeasible verdict whose certificate does not check.
    fn failed(&self, limit: f64) -> bool {
        self.outcome == "crash"
            || self.kkt.is_some_and(|k| k.is_nan() || k > limit)
            || self.verified == Some(false)
            || self.certified_infeasible == Some(false)
    }
}

/// The counts of a campaign.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StressReport {
    /// The settings it ran with.
    pub settings: StressSettings,
    /// Wall-clock seconds of the whole campaign.
    pub seconds: f64,
    /// Panics caught (each a bug).
    pub crashes: usize,
    /// Errors by kind.
    pub errors: BTreeMap<String, usize>,
    /// Statuses of the runs that returned a report.
    pub statuses: BTreeMap<String, usize>,
    /// Of the `infeasible` runs, those whose Farkas certificate checks.
    pub infeasible_certified: usize,
    /// Solved runs whose largest KKT residual exceeds the limit.
    pub kkt_failures: usize,
    /// The largest KKT residual over the solved runs.
    pub worst_kkt: f64,
    /// Certified runs that were solved.
    pub exact_runs: usize,
    /// Of them, runs whose certificate did not verify.
    pub uncertified: usize,
    /// Undecided contacts over all runs.
    pub undecided_total: usize,
    /// Runs with at least one undecided contact.
    pub cases_with_undecided: usize,
    /// The most undecided contacts in one run, and that run's index.
    pub undecided_max: (usize, usize),
    /// Contacts over all runs that returned states.
    pub contacts_total: usize,
    /// The slowest run: seconds and index.
    pub slowest: (f64, usize),
    /// The failing cases (crashes, KKT failures, unverified certified runs), at most
    /// `settings.list_limit`, crashes first.
    pub failures: Vec<CaseResult>,
    /// The cases that ended without a solution (errors, `infeasible`, `solver_failed`), at
    /// most `settings.list_limit`.
    pub unsolved: Vec<CaseResult>,
}

impl StressReport {
    /// Whether the campaign passed: no case crashed, failed the KKT check or stayed uncertified
    /// (`granet stress` exits 0 then).
    pub fn passed(&self) -> bool {
        self.crashes == 0 && self.kkt_failures == 0 && self.uncertified == 0
    }

    /// The counts as a table for the terminal.
    pub fn table(&self) -> String {
        let s = &self.settings;
        let mut out = format!(
            "granet stress: {} cases, seed {}, {} thread(s), {:.1} s\n",
            s.cases,
            s.seed,
            effective_threads(s.threads),
            self.seconds
        );
        let mut row = |name: &str, value: String| out += &format!("  {name:<34} {value}\n");
        row("crashes (panics)", self.crashes.to_string());
        let errors: usize = self.errors.values().sum();
        let kinds: Vec<String> = self
            .errors
            .iter()
            .map(|(k, n)| format!("{k} {n}"))
            .collect();
        row(
            "errors",
            if kinds.is_empty() {
                "0".into()
            } else {
                format!("{errors} ({})", kinds.join(", "))
            },
        );
        for (status, n) in &self.statuses {
            let note = if status == "infeasible" {
                format!(
                    " ({} with a checked Farkas certificate)",
                    self.infeasible_certified
                )
            } else {
                String::new()
            };
            row(&format!("status {status}"), format!("{n}{note}"));
        }
        row(
            &format!("KKT residual above {:.0e}", s.kkt_limit),
            format!("{} (worst {:.1e})", self.kkt_failures, self.worst_kkt),
        );
        row(
            "certified: solved / not verified",
            format!("{} / {}", self.exact_runs, self.uncertified),
        );
        row(
            "undecided contacts",
            format!(
                "{} of {} ({} cases; at most {} in case {})",
                self.undecided_total,
                self.contacts_total,
                self.cases_with_undecided,
                self.undecided_max.0,
                self.undecided_max.1
            ),
        );
        row(
            "slowest case",
            format!("{:.2} s (case {})", self.slowest.0, self.slowest.1),
        );
        let listed = self
            .failures
            .iter()
            .map(|f| ("failed", f))
            .chain(self.unsolved.iter().map(|f| ("unsolved", f)));
        for (what, f) in listed {
            out += &format!(
                "  {what}: case {} ({}x{}, spacing {:.1e}, d/spacing {:.1e}, exact {}): {}{}{}\n",
                f.index,
                f.parameters.nx,
                f.parameters.ny,
                f.parameters.spacing,
                f.parameters.d_over_spacing,
                f.parameters.exact,
                f.outcome,
                f.kkt.map(|k| format!(", kkt {k:.1e}")).unwrap_or_default(),
                f.detail
                    .as_ref()
                    .map(|d| format!(", {d}"))
                    .unwrap_or_default(),
            );
        }
        out
    }
}

fn effective_threads(threads: usize) -> usize {
    if threads == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        threads
    }
}

/// The random scene of case `index` of the campaign `seed`: a hex box of up to `max_side²`
/// disks with spacing `10^U(-9, 9)`, `d = spacing · 10^U(-3, 12)`, jitter `U(0, 0.2)`,
/// polydispersity `U(0, 0.5)` (none in a quarter of the cases), the bottom wall fixed, the top
/// one moved by `(γ, lift)` with `lift >= |γ|` (as the default scene; in a tenth of the cases
/// also rotated about its centroid) and the side walls by half of that, the wall motion
/// `10^U(-10, -1)` spacings, tolerance 1e-8 or 1e-10, certified with probability
/// `exact_fraction`.
///
/// # Examples
/// ```
/// let (scene, p) = granet::stress::random_scene(0, 7, 20, 0.25);
/// assert!(p.nx * p.ny <= 400);
/// assert_eq!(scene, granet::stress::random_scene(0, 7, 20, 0.25).0);
/// ```
pub fn random_scene(
    seed: u64,
    index: usize,
    max_side: usize,
    exact_fraction: f64,
) -> (Scene, CaseParameters) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index as u64);
    let max_side = max_side.max(3);
    let nx = rng.random_range(3..=max_side);
    let ny = rng.random_range(3..=max_side);
    let spacing = 10f64.powf(rng.random_range(-9.0..=9.0));
    let d_over_spacing = 10f64.powf(rng.random_range(-3.0..=12.0));
    let jitter = rng.random_range(0.0..=0.2);
    let polydispersity = if rng.random_bool(0.25) {
        0.0
    } else {
        rng.random_range(0.0..0.5)
    };
    let motion_over_spacing = 10f64.powf(rng.random_range(-10.0..=-1.0));
    let m = motion_over_spacing * spacing;
    let gamma = m * rng.random_range(-1.0..=1.0);
    let lift = gamma.abs() + (m - gamma.abs()) * rng.random::<f64>();
    let rotating = rng.random_bool(0.1);
    let width = nx as f64 * spacing;
    // At most a quarter of the lift at the ends of the top wall.
    let alpha = if rotating {
        0.5 * lift / width * rng.random_range(-1.0..=1.0)
    } else {
        0.0
    };
    let tolerance = if rng.random_bool(0.5) { 1e-8 } else { 1e-10 };
    // One draw whatever the fraction, so that the scenes of a seed do not depend on it.
    let draw: u64 = rng.random();
    let exact = (draw as f64) < exact_fraction.clamp(0.0, 1.0) * 2f64.powi(64);
    let delta_seed = rng.random::<u64>();
    let packing_seed = rng.random::<u64>();
    let group = |name: &str, side: Side, translate: [f64; 2], rotate: f64| GroupSpec {
        name: Some(name.to_string()),
        particles: None,
        side: Some(side),
        translate,
        rotate,
        about: None,
    };
    let scene = Scene {
        name: Some(format!("stress-{seed}-{index}")),
        packing: PackingSpec {
            particles: None,
            generator: Some(Generator::Hex {
                nx,
                ny,
                radius: 0.5 * spacing,
                jitter,
                seed: packing_seed,
                polydispersity,
            }),
        },
        contacts: ContactsSpec::default(),
        groups: vec![
            group("bottom", Side::Bottom, [0.0, 0.0], 0.0),
            group("top", Side::Top, [gamma, lift], alpha),
            group("left", Side::Left, [0.5 * gamma, 0.5 * lift], 0.0),
            group("right", Side::Right, [0.5 * gamma, 0.5 * lift], 0.0),
        ],
        model: ModelSpec {
            d: d_over_spacing * spacing,
            delta: Delta::Uniform {
                uniform: [0.5, 1.0],
                seed: delta_seed,
            },
        },
        effects: Effects::default(),
        solve: SolveSettings {
            tolerance,
            exact,
            ..SolveSettings::default()
        },
        outputs: Outputs {
            contacts: false,
            theorem: true,
            ..Outputs::default()
        },
    };
    let parameters = CaseParameters {
        nx,
        ny,
        spacing,
        d_over_spacing,
        motion_over_spacing,
        jitter,
        polydispersity,
        rotating,
        tolerance,
        exact,
    };
    (scene, parameters)
}

/// The kind of an error, for the counts.
fn error_kind(e: &Error) -> &'static str {
    match e {
        Error::Parse { .. } => "parse",
        Error::Io { .. } => "io",
        Error::Field { .. } => "field",
        Error::NotFinite { .. } => "not_finite",
        Error::NonPositiveRadius { .. } => "non_positive_radius",
        Error::DuplicateCentre { .. } => "duplicate_centre",
        Error::DegenerateEdge { .. } => "degenerate_edge",
        Error::ParticleOutOfRange { .. } => "particle_out_of_range",
        Error::ParticleInTwoGroups { .. } => "particle_in_two_groups",
        Error::SelfLoop { .. } => "self_loop",
        Error::RepeatedEdge { .. } => "repeated_edge",
        Error::CrossingEdges { .. } => "crossing_edges",
        Error::Interpenetration { .. } => "interpenetration",
        Error::Unsupported { .. } => "unsupported",
        Error::Numerical { .. } => "numerical",
    }
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic without a message".into()
    }
}

/// Runs case `index` of the campaign.
pub fn run_case(settings: &StressSettings, index: usize) -> CaseResult {
    let (scene, parameters) = random_scene(
        settings.seed,
        index,
        settings.max_side,
        settings.exact_fraction,
    );
    let started = Instant::now();
    let ran = catch_unwind(AssertUnwindSafe(|| {
        crate::pipeline::run_detailed(&scene).map(|outcome| {
            // An infeasible verdict is only as good as its certificate: check it here.
            let certified =
                (outcome.report.status == crate::solver::Status::Infeasible).then(|| {
                    match (&outcome.problem, &outcome.solution) {
                        (Some(p), Some(s)) => crate::checks::a1::farkas_holds(p, &s.lambda),
                        _ => false,
                    }
                });
            (outcome.report, certified)
        })
    }));
    let seconds = started.elapsed().as_secs_f64();
    let mut result = CaseResult {
        index,
        parameters,
        outcome: String::new(),
        detail: None,
        kkt: None,
        verified: None,
        certified_infeasible: None,
        undecided: 0,
        contacts: 0,
        seconds,
    };
    match ran {
        Err(payload) => {
            result.outcome = "crash".into();
            result.detail = Some(panic_message(payload.as_ref()));
        }
        Ok(Err(e)) => {
            result.outcome = "error".into();
            result.detail = Some(format!("{}: {e}", error_kind(&e)));
        }
        Ok(Ok((report, certified))) => {
            result.outcome = report.status.word().to_string();
            result.certified_infeasible = certified;
            if let Some(states) = report.states {
                result.undecided = states.undecided;
                result.contacts = report.edges;
            }
            if report.status == crate::solver::Status::Optimal {
                if let Some(solver) = &report.solver {
                    let k = solver.kkt;
                    result.kkt = Some(k.primal.max(k.dual).max(k.complementarity));
                    if scene.solve.exact {
                        result.verified = Some(solver.certificate.verified);
                        if !solver.certificate.verified {
                            let c = &solver.certificate;
                            result.detail = Some(format!("{:?}: ε {:.1e}", c.reason, c.epsilon));
                        }
                    }
                }
            } else {
                result.detail = report.message.clone();
            }
        }
    }
    result
}

/// Runs the campaign on `settings.threads` threads and counts.
///
/// # Runtime
/// `settings.cases` pipeline runs of up to `max_side²` disks; about 0.1 s each on average in
/// release at the defaults.
pub fn stress(settings: &StressSettings) -> Result<StressReport> {
    let threads = effective_threads(settings.threads);
    let on_threads = |cases: &[usize]| -> Result<Vec<CaseResult>> {
        let next = AtomicUsize::new(0);
        let results: Mutex<Vec<CaseResult>> = Mutex::new(Vec::with_capacity(cases.len()));
        std::thread::scope(|scope| {
            for _ in 0..threads.min(cases.len()) {
                scope.spawn(|| loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    if k >= cases.len() {
                        break;
                    }
                    let r = run_case(settings, cases[k]);
                    results.lock().unwrap_or_else(|e| e.into_inner()).push(r);
                });
            }
        });
        Ok(results.into_inner().unwrap_or_else(|e| e.into_inner()))
    };
    stress_with(settings, &on_threads)
}

/// Runs the campaign's cases with `map` (which runs [`run_case`] for each index it is given,
/// here or on other machines: `granet.campaigns` in Python runs them on Dask) and counts: the
/// same counts as [`stress`] for the same settings.
pub fn stress_with(
    settings: &StressSettings,
    map: &dyn Fn(&[usize]) -> Result<Vec<CaseResult>>,
) -> Result<StressReport> {
    settings.validate()?;
    let started = Instant::now();
    let cases: Vec<usize> = (0..settings.cases).collect();
    let mut results = map(&cases)?;
    results.sort_by_key(|r| r.index);
    if results.iter().map(|r| r.index).ne(cases.iter().copied()) {
        return Err(Error::field(
            "stress",
            format!(
                "{} results for {} cases, not one per case",
                results.len(),
                cases.len()
            ),
        ));
    }

    let mut report = StressReport {
        settings: settings.clone(),
        seconds: started.elapsed().as_secs_f64(),
        crashes: 0,
        errors: BTreeMap::new(),
        statuses: BTreeMap::new(),
        infeasible_certified: 0,
        kkt_failures: 0,
        worst_kkt: 0.0,
        exact_runs: 0,
        uncertified: 0,
        undecided_total: 0,
        cases_with_undecided: 0,
        undecided_max: (0, 0),
        contacts_total: 0,
        slowest: (0.0, 0),
        failures: Vec::new(),
        unsolved: Vec::new(),
    };
    for r in &results {
        match r.outcome.as_str() {
            "crash" => report.crashes += 1,
            "error" => {
                let kind = r
                    .detail
                    .as_deref()
                    .and_then(|d| d.split(':').next())
                    .unwrap_or("unknown");
                *report.errors.entry(kind.to_string()).or_default() += 1;
            }
            status => *report.statuses.entry(status.to_string()).or_default() += 1,
        }
        if r.certified_infeasible == Some(true) {
            report.infeasible_certified += 1;
        }
        if let Some(k) = r.kkt {
            if k.is_nan() || k > settings.kkt_limit {
                report.kkt_failures += 1;
            }
            report.worst_kkt = if k.is_nan() {
                k
            } else {
                report.worst_kkt.max(k)
            };
        }
        if let Some(v) = r.verified {
            report.exact_runs += 1;
            if !v {
                report.uncertified += 1;
            }
        }
        report.undecided_total += r.undecided;
        report.contacts_total += r.contacts;
        if r.undecided > 0 {
            report.cases_with_undecided += 1;
        }
        if r.undecided > report.undecided_max.0 {
            report.undecided_max = (r.undecided, r.index);
        }
        if r.seconds > report.slowest.0 {
            report.slowest = (r.seconds, r.index);
        }
    }
    let mut failures: Vec<&CaseResult> = results
        .iter()
        .filter(|r| r.failed(settings.kkt_limit))
        .collect();
    failures.sort_by_key(|r| (r.outcome != "crash", r.index));
    report.failures = failures
        .into_iter()
        .take(settings.list_limit)
        .cloned()
        .collect();
    report.unsolved = results
        .iter()
        .filter(|r| r.outcome != "optimal" && r.outcome != "crash")
        .take(settings.list_limit)
        .cloned()
        .collect();
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scenes_are_deterministic_and_within_range() {
        for index in 0..50 {
            let (a, p) = random_scene(3, index, 20, 0.25);
            let (b, _) = random_scene(3, index, 20, 0.25);
            assert_eq!(a, b);
            assert!((3..=20).contains(&p.nx) && (3..=20).contains(&p.ny));
            assert!((1e-9..=1e9).contains(&p.spacing));
            assert!((0.0..=0.2).contains(&p.jitter));
            a.validate().expect("valid scene");
            let top = &a.groups[1];
            assert!(top.translate[1] >= top.translate[0].abs());
        }
    }

    #[test]
    fn a_small_campaign_counts_every_case_once() {
        let settings = StressSettings {
            cases: 6,
            max_side: 5,
            ..StressSettings::default()
        };
        let report = stress(&settings).expect("valid settings");
        let counted = report.crashes
            + report.errors.values().sum::<usize>()
            + report.statuses.values().sum::<usize>();
        assert_eq!(counted, 6);
        assert_eq!(report.crashes, 0, "{}", report.table());
        let one = stress(&StressSettings {
            threads: 1,
            ..settings
        })
        .unwrap();
        assert_eq!(one.statuses, report.statuses);
        assert_eq!(one.undecided_total, report.undecided_total);
    }

    #[test]
    fn bad_settings_name_the_field() {
        let e = StressSettings {
            cases: 0,
            ..StressSettings::default()
        }
        .validate()
        .unwrap_err();
        assert!(e.to_string().starts_with("stress.cases"));
    }
}

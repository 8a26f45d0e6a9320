//! Property campaigns over random scenes (`granet fuzz`, feature `proptest`): does the
//! conclusion of the paper hold when its hypotheses do, and what happens when one is dropped?
//!
//! A campaign draws `cases` scenes from [`crate::campaigns::strategies`] — the regular family, or with
//! `drop` the strategy that breaks that hypothesis — solves each certified (see
//! [`crate::unstable::solver::certify`]) and records
//! - every hypothesis check (held / failed / undecided);
//! - the **conclusion**: Theorem 5.1 at every interior vertex (the analysis' verdict; a vertex
//!   that only undecided contacts could save counts as `undecided`, not as a failure) and the
//!   corrected order-parameter bound `ρ(i, ∞) >= (N - N_b)/E` (docs/model.md); the printed bound
//!   `ρ >= N/E` is tallied separately and is not part of the conclusion;
//! - solver trouble as its own category: a status other than `optimal` or `infeasible`, a KKT
//!   certificate that could not be verified, or an `infeasible` status while `a1_feasible` holds;
//!   `infeasible` with `a1_feasible` false is expected and only counted.
//!
//! Every failing case (up to [`FuzzSettings::max_counterexamples`]) is shrunk with proptest's
//! `ValueTree::simplify` / `complicate` to a small scene that still fails the same way, and
//! written as a scene file that `granet run` replays. Finally the conclusion's threshold in `d`
//! is measured on some passing cases by bisection ([`critical_d`]), which is what makes the `d`
//! of the campaign "sufficiently large" (see [`D_REASON`]).
//!
//! Case `i` is generated from its own random stream derived from `(seed, i)`, so a campaign is
//! the same for a seed whatever the number of threads, and cases run in parallel.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use proptest::strategy::{BoxedStrategy, Strategy, ValueTree};
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use serde::{Deserialize, Serialize};

use crate::analysis;
use crate::campaigns::strategies;
use crate::error::{Error, Result};
use crate::model::scene::Scene;

/// The default `d` of a campaign, in units of the spacing `2a`.
pub const DEFAULT_D: f64 = 1e6;

/// The largest `max_side` a campaign accepts (a 64 × 64 lattice has 4096 disks).
pub const MAX_SIDE: usize = 64;

/// Why [`DEFAULT_D`] counts as sufficiently large (printed in every summary).
pub const D_REASON: &str = "the problem depends on d only through κ = s/d (s the wall-motion \
scale, docs/model.md 'Scaling'), and as κ → 0 it tends to the LP whose vertex solutions have >= 2n \
active constraints; the campaign measures, by bisection on passing cases, the smallest d at which \
the conclusion holds and reports how many decades the d used lies above it";

/// Settings of a campaign, with [`Default`] and [`FuzzSettings::validate`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FuzzSettings {
    /// Number of scenes.
    pub cases: usize,
    /// The seed: the same seed gives the same campaign.
    pub seed: u64,
    /// The hypothesis to drop (a name of [`strategies::HYPOTHESES`]); `None`: every hypothesis
    /// holds by construction.
    pub drop: Option<String>,
    /// Where to write the shrunk counterexamples (`None`: nowhere).
    pub out: Option<PathBuf>,
    /// Largest lattice side.
    pub max_side: usize,
    /// `d` in units of the spacing `2a`.
    pub d: f64,
    /// Worker threads (0: every core).
    pub threads: usize,
    /// Candidate scenes tried per shrink.
    pub shrink_iterations: usize,
    /// Failing cases that are shrunk and written (the first ones by case number).
    pub max_counterexamples: usize,
    /// Passing cases whose threshold in `d` is measured.
    pub d_probes: usize,
}

impl Default for FuzzSettings {
    fn default() -> Self {
        FuzzSettings {
            cases: 100,
            seed: 0,
            drop: None,
            out: None,
            max_side: 8,
            d: DEFAULT_D,
            threads: 0,
            shrink_iterations: 200,
            max_counterexamples: 10,
            d_probes: 32,
        }
    }
}

impl FuzzSettings {
    /// Checks the settings: a known `drop` name, `max_side` in `[5, MAX_SIDE]`, a finite `d` in
    /// `[1e-3, 1e12]`.
    pub fn validate(&self) -> Result<()> {
        if let Some(name) = &self.drop {
            if strategies::dropping(name, 5, 1.0..=1.0).is_none() {
                return Err(Error::field(
                    "fuzz.drop",
                    format!(
                        "unknown hypothesis {name:?}; valid names: {}",
                        strategies::HYPOTHESES.join(", ")
                    ),
                ));
            }
        }
        if !(5..=MAX_SIDE).contains(&self.max_side) {
            return Err(Error::field(
                "fuzz.max_side",
                format!("{} is outside [5, {MAX_SIDE}]", self.max_side),
            ));
        }
        if !(self.d.is_finite() && (1e-3..=1e12).contains(&self.d)) {
            return Err(Error::field(
                "fuzz.d",
                format!("{} is outside [1e-3, 1e12]", self.d),
            ));
        }
        Ok(())
    }

    fn strategy(&self) -> BoxedStrategy<Scene> {
        match &self.drop {
            None => strategies::regular_scenes(self.max_side, self.d..=self.d).boxed(),
            Some(name) => strategies::dropping(name, self.max_side, self.d..=self.d)
                .expect("validated drop name"),
        }
    }
}

/// What one scene gave.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Verdict {
    /// Particles.
    pub particles: usize,
    /// Interior particles.
    pub interior: usize,
    /// Edges.
    pub edges: usize,
    /// Per hypothesis: `true`, `false` or `null` (undecided).
    pub hypotheses: BTreeMap<String, Option<bool>>,
    /// The run's status word (`optimal`, `infeasible`, ...), or `error`.
    pub status: String,
    /// Whether the answer is certified.
    pub certificate: bool,
    /// The Theorem 5.1 verdict (`None`: undecided, or not solved).
    pub theorem: Option<bool>,
    /// The smallest `ρ(i, ∞)` over the particles (`None`: not solved).
    pub rho: Option<f64>,
    /// `(N - N_b) / E`.
    pub rho_bound: f64,
    /// `N / E`, the printed bound.
    pub printed_bound: f64,
    /// Def. 4.1 read literally (`x̂1, x̂2` interior vertices outside `X`): `false` when the
    /// interior vertices induce one connected graph with at least two vertices, since `X` = all
    /// of them leaves no interior vertex outside; `None` otherwise (not decided here).
    pub literal_cell_connected: Option<bool>,
    /// Failed conclusions and trouble, from `theorem_5_1`, `rho_bound`, `solver`, `error`.
    pub failed: Vec<String>,
    /// The error message when the scene did not run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

impl Verdict {
    /// The verdict of a scene that did not run, with the error.
    fn error(particles: usize, error: String) -> Self {
        Verdict {
            particles,
            interior: 0,
            edges: 0,
            hypotheses: BTreeMap::new(),
            status: "error".into(),
            certificate: false,
            theorem: None,
            rho: None,
            rho_bound: 0.0,
            printed_bound: 0.0,
            literal_cell_connected: None,
            failed: vec!["error".into()],
            error: Some(error),
        }
    }

    fn is_conclusion_failure(&self) -> bool {
        self.failed
            .iter()
            .any(|f| f == "theorem_5_1" || f == "rho_bound")
    }
}

/// The scene as a campaign runs it: certified, the hypotheses and the theorem reported, no
/// per-contact list or plot. Counterexample files hold this scene.
pub fn prepared(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    s.solve.exact = true;
    s.outputs.hypotheses = true;
    s.outputs.theorem = true;
    s.outputs.contacts = false;
    s.outputs.order_parameter = Vec::new();
    s.outputs.plot = String::new();
    s
}

/// Runs one scene (as [`prepared`]) and judges it.
///
/// # Examples
/// ```
/// let scene = granet::unstable::checks::construct::regular_scene(5, 5, 0.5, 0.05, 1, 1e6)?;
/// let v = granet::fuzz::evaluate(&scene);
/// assert!(v.failed.is_empty(), "{v:?}");
/// assert_eq!(v.theorem, Some(true));
/// # Ok::<(), granet::Error>(())
/// ```
pub fn evaluate(scene: &Scene) -> Verdict {
    judge(&prepared(scene), true)
}

fn judge(scene: &Scene, hypotheses: bool) -> Verdict {
    let mut scene = scene.clone();
    scene.outputs.hypotheses = hypotheses;
    let outcome = match crate::run_detailed(&scene) {
        Ok(o) => o,
        Err(e) => {
            return Verdict::error(
                scene.packing.particles.as_ref().map_or(0, Vec::len),
                e.to_string(),
            )
        }
    };
    let report = &outcome.report;
    let n = report.particles;
    let e = report.edges.max(1) as f64;
    let hyps: BTreeMap<String, Option<bool>> = report
        .hypotheses
        .iter()
        .flat_map(|h| h.iter())
        .map(|(k, c)| (k.word().to_string(), c.holds))
        .collect();
    let certificate = report
        .solver
        .as_ref()
        .is_some_and(|s| s.certificate.verified);
    let mut failed = Vec::new();
    let theorem = report.theorem.as_ref().and_then(|t| t.holds);
    if theorem == Some(false) {
        failed.push("theorem_5_1".to_string());
    }
    let rho_bound = report.interior as f64 / e;
    let rho = outcome.states.as_ref().map(|states| {
        analysis::order_parameter(&outcome.built.graph, states, n)
            .into_iter()
            .flatten()
            .fold(f64::INFINITY, f64::min)
    });
    if rho.is_some_and(|r| r + 1e-12 < rho_bound) {
        failed.push("rho_bound".to_string());
    }
    let solver_trouble = match report.status {
        crate::solver::Status::Optimal => !certificate,
        crate::solver::Status::Infeasible => hyps.get("a1_feasible") == Some(&Some(true)),
        _ => true,
    };
    if solver_trouble {
        failed.push("solver".to_string());
    }
    Verdict {
        particles: n,
        interior: report.interior,
        edges: report.edges,
        hypotheses: hyps,
        status: report.status.word().to_string(),
        certificate,
        theorem,
        rho,
        rho_bound,
        printed_bound: n as f64 / e,
        literal_cell_connected: literal_def_4_1(&outcome.built),
        failed,
        error: None,
    }
}

/// Def. 4.1 as printed, for `X` = every interior vertex: see
/// [`Verdict::literal_cell_connected`].
fn literal_def_4_1(built: &crate::Built) -> Option<bool> {
    let interior = &built.boundary.interior;
    if interior.len() < 2 {
        return None;
    }
    let mut seen = vec![false; built.packing.len()];
    let mut stack = vec![interior[0]];
    seen[interior[0]] = true;
    let mut reached = 1;
    while let Some(v) = stack.pop() {
        for &(w, _) in built.graph.incident(v) {
            if !seen[w] && !built.boundary.is_boundary(w) {
                seen[w] = true;
                reached += 1;
                stack.push(w);
            }
        }
    }
    (reached == interior.len()).then_some(false)
}

/// Whether the conclusion (Theorem 5.1 and the ρ bound) holds for `scene` with `d` replaced by
/// `d` (absolute units), without the hypotheses report.
fn conclusion_holds(scene: &Scene, d: f64) -> bool {
    let mut s = prepared(scene);
    s.model.d = d;
    let v = judge(&s, false);
    v.theorem == Some(true) && v.failed.is_empty()
}

/// The smallest `d` (in units of the scene's spacing `2 × mean radius`) at which the
/// conclusion holds, by bisection on `log10 d` over `[lo, hi]` to `1/20` decade: `Some(lo)`
/// when it holds at `lo`, `None` when it fails at `hi`. The conclusion need not be monotone in
/// `d`; the bisection returns a point where it changes.
///
/// # Examples
/// ```
/// let scene = granet::unstable::checks::construct::regular_scene(5, 5, 0.5, 0.05, 1, 1e6)?;
/// let d = granet::fuzz::critical_d(&scene, 1e-3, 1e6).expect("holds at 1e6");
/// assert!(d > 1e-3 && d < 1e6);
/// # Ok::<(), granet::Error>(())
/// ```
///
/// # Runtime
/// About `log2(20 log10(hi/lo))` solves.
pub fn critical_d(scene: &Scene, lo: f64, hi: f64) -> Option<f64> {
    let spacing = 2.0 * mean_radius(scene);
    if !conclusion_holds(scene, hi * spacing) {
        return None;
    }
    if conclusion_holds(scene, lo * spacing) {
        return Some(lo);
    }
    let (mut a, mut b) = (lo.log10(), hi.log10());
    while b - a > 0.05 {
        let m = 0.5 * (a + b);
        if conclusion_holds(scene, 10f64.powf(m) * spacing) {
            b = m;
        } else {
            a = m;
        }
    }
    Some(10f64.powf(b))
}

fn mean_radius(scene: &Scene) -> f64 {
    match &scene.packing.particles {
        Some(p) if !p.is_empty() => p.iter().map(|x| x[2]).sum::<f64>() / p.len() as f64,
        _ => 0.5,
    }
}

/// Held / failed / undecided counts of one hypothesis.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Tally {
    /// Cases where it holds.
    pub held: usize,
    /// Cases where it fails.
    pub failed: usize,
    /// Cases where the check is undecided.
    pub undecided: usize,
}

/// One shrunk counterexample.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Counterexample {
    /// The scene file (`None` when the campaign has no output directory).
    pub scene: Option<String>,
    /// Particles of the shrunk scene.
    pub particles: usize,
    /// What fails in the shrunk scene.
    pub failed: Vec<String>,
    /// The case number.
    pub case: usize,
    /// Particles of the scene before shrinking.
    pub original_particles: usize,
    /// Accepted shrink steps.
    pub shrink_steps: usize,
    /// The hypotheses that fail in the shrunk scene.
    pub hypotheses_failed: Vec<String>,
}

/// The threshold in `d` measured on passing cases.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DProbe {
    /// Cases probed.
    pub probed: usize,
    /// The largest threshold found (spacings), `None` when nothing was probed.
    pub max: Option<f64>,
    /// The median threshold.
    pub median: Option<f64>,
    /// Decades between the `d` used and the largest threshold.
    pub margin_decades: Option<f64>,
    /// Probed cases whose conclusion failed at the `d` used (bisection impossible).
    pub no_threshold: usize,
}

/// The result of a campaign: the `granet fuzz --json` document (docs/reference.md) with extra fields.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Campaign {
    /// Number of scenes.
    pub cases: usize,
    /// The seed.
    pub seed: u64,
    /// The dropped hypothesis, if any.
    pub dropped: Option<String>,
    /// Per hypothesis, on the generated (unshrunk) scenes.
    pub hypotheses: BTreeMap<String, Tally>,
    /// Cases where Theorem 5.1 or the ρ bound failed.
    pub conclusion_failures: usize,
    /// The shrunk counterexamples.
    pub counterexamples: Vec<Counterexample>,
    /// Cases where Theorem 5.1 failed at some interior vertex.
    pub theorem_failures: usize,
    /// Cases where `ρ(i, ∞) < (N - N_b)/E`.
    pub rho_failures: usize,
    /// Cases where `ρ(i, ∞) < N/E`, the bound as printed.
    pub printed_rho_failures: usize,
    /// Cases that Def. 4.1 read literally rejects (see [`Verdict::literal_cell_connected`]).
    pub literal_def_4_1_failures: usize,
    /// Cases where the Theorem 5.1 verdict is undecided.
    pub undecided: usize,
    /// Cases with no feasible point while `a1_feasible` fails (expected, not a failure).
    pub infeasible: usize,
    /// Cases with solver trouble (see the module docs).
    pub solver_failures: usize,
    /// Cases that did not run at all (a strategy or pipeline bug).
    pub errors: usize,
    /// Failing cases beyond `max_counterexamples`, not shrunk.
    pub not_shrunk: usize,
    /// `d` in units of the spacing.
    pub d: f64,
    /// Why that `d` counts as sufficiently large.
    pub d_reason: String,
    /// The measured threshold in `d`.
    pub d_probe: DProbe,
    /// Largest lattice side.
    pub max_side: usize,
    /// Particles per scene: smallest, largest.
    pub particles: [usize; 2],
    /// Worker threads.
    pub threads: usize,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// Per case, the verdict (in case order).
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    pub verdicts: Vec<Verdict>,
}

/// What the progress callback is told: the phase (`cases`, `shrink`, `d`), done and total.
pub type Progress<'a> = &'a (dyn Fn(&str, usize, usize) + Sync);

/// The random stream of case `case` of campaign `seed`.
pub fn case_rng(seed: u64, case: usize) -> TestRng {
    fn splitmix(state: &mut u64) -> u64 {
        *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    let mut state = seed ^ 0x6772_616e_6574_2d66; // "granet-f"
    state = splitmix(&mut state) ^ (case as u64).wrapping_mul(0xd6e8_feb8_6659_fd93);
    let mut bytes = [0u8; 32];
    for chunk in bytes.chunks_mut(8) {
        chunk.copy_from_slice(&splitmix(&mut state).to_le_bytes());
    }
    TestRng::from_seed(RngAlgorithm::ChaCha, &bytes)
}

fn runner(seed: u64, case: usize) -> TestRunner {
    TestRunner::new_with_rng(Config::default(), case_rng(seed, case))
}

/// The scene of case `case` (before shrinking), or the reason the strategy gave none.
pub fn case_scene(settings: &FuzzSettings, case: usize) -> std::result::Result<Scene, String> {
    let strategy = settings.strategy();
    let mut r = runner(settings.seed, case);
    strategy
        .new_tree(&mut r)
        .map(|t| t.current())
        .map_err(|e| e.to_string())
}

/// Shrinks case `case`, keeping candidates that fail with `category`; returns the smallest
/// failing scene, its verdict and the accepted steps.
fn shrink(settings: &FuzzSettings, case: usize, category: &str) -> Option<(Scene, Verdict, usize)> {
    let strategy = settings.strategy();
    let mut r = runner(settings.seed, case);
    let mut tree = strategy.new_tree(&mut r).ok()?;
    let mut best = tree.current();
    let mut verdict = evaluate(&best);
    if !verdict.failed.iter().any(|f| f == category) {
        return None;
    }
    let mut steps = 0;
    let mut tries = 0;
    if tree.simplify() {
        while tries < settings.shrink_iterations {
            tries += 1;
            let candidate = tree.current();
            let v = evaluate(&candidate);
            if v.failed.iter().any(|f| f == category) {
                best = candidate;
                verdict = v;
                steps += 1;
                if !tree.simplify() {
                    break;
                }
            } else if !tree.complicate() {
                break;
            }
        }
    }
    Some((best, verdict, steps))
}

/// Maps `f` over `0..n` on `threads` workers, results in index order.
fn parallel_map<T: Send>(
    n: usize,
    threads: usize,
    f: impl Fn(usize) -> T + Sync,
    tick: impl Fn() + Sync,
) -> Vec<T> {
    let next = AtomicUsize::new(0);
    let out: Mutex<Vec<Option<T>>> = Mutex::new((0..n).map(|_| None).collect());
    std::thread::scope(|s| {
        for _ in 0..threads.clamp(1, n.max(1)) {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                if i >= n {
                    break;
                }
                let value = f(i);
                out.lock().unwrap_or_else(|e| e.into_inner())[i] = Some(value);
                tick();
            });
        }
    });
    out.into_inner()
        .unwrap_or_else(|e| e.into_inner())
        .into_iter()
        .map(|v| v.expect("every index ran"))
        .collect()
}

/// Runs a campaign.
///
/// # Errors
/// [`Error::Field`] for invalid settings, [`Error::Io`] when a counterexample cannot be written.
///
/// # Examples
/// ```
/// let settings = granet::fuzz::FuzzSettings { cases: 4, seed: 1, max_side: 5, d_probes: 1, ..Default::default() };
/// let campaign = granet::fuzz::campaign(&settings, None)?;
/// assert_eq!(campaign.cases, 4);
/// assert_eq!(campaign.hypotheses["triangulation"].held, 4);
/// assert_eq!(campaign.solver_failures, 0);
/// # Ok::<(), granet::Error>(())
/// ```
///
/// # Runtime
/// One exact solve and the hypothesis checks per case, plus the shrinks and the `d` probes.
pub fn campaign(settings: &FuzzSettings, progress: Option<Progress>) -> Result<Campaign> {
    settings.validate()?;
    let threads = if settings.threads == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        settings.threads
    }
    .clamp(1, settings.cases.max(1));
    let on_threads = |phase: &str, tasks: &[Task]| -> Result<Vec<TaskOutput>> {
        let done = AtomicUsize::new(0);
        Ok(parallel_map(
            tasks.len(),
            threads,
            |k| run_task(settings, &tasks[k]),
            || {
                let k = done.fetch_add(1, Ordering::Relaxed) + 1;
                if let Some(p) = progress {
                    p(phase, k, tasks.len());
                }
            },
        ))
    };
    campaign_with(settings, threads, &on_threads)
}

/// One independent piece of a campaign: what a worker runs, on this machine's threads or
/// anywhere else (`granet.campaigns` in Python runs them on Dask).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "task", rename_all = "snake_case")]
pub enum Task {
    /// Generate and evaluate case `case`.
    Case {
        /// The case.
        case: usize,
    },
    /// Shrink failing case `case`, keeping its failure `category`.
    Shrink {
        /// The case.
        case: usize,
        /// The failure kept while shrinking.
        category: String,
    },
    /// Find the threshold in `d` of passing case `case`.
    Probe {
        /// The case.
        case: usize,
    },
}

/// What a [`Task`] gave.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "task", rename_all = "snake_case")]
pub enum TaskOutput {
    /// The case's verdict.
    Case {
        /// The verdict.
        verdict: Verdict,
    },
    /// The smallest failing scene, its verdict and the accepted steps (`None`: the case no
    /// longer fails that way).
    Shrink {
        /// The shrunk case.
        shrunk: Option<Box<(Scene, Verdict, usize)>>,
    },
    /// The threshold in `d` (`None`: none in the range).
    Probe {
        /// The threshold.
        d: Option<f64>,
    },
}

/// Runs one task of the campaign `settings`.
pub fn run_task(settings: &FuzzSettings, task: &Task) -> TaskOutput {
    match task {
        Task::Case { case } => TaskOutput::Case {
            verdict: match case_scene(settings, *case) {
                Ok(scene) => evaluate(&scene),
                Err(e) => Verdict::error(0, format!("the strategy gave no scene: {e}")),
            },
        },
        Task::Shrink { case, category } => TaskOutput::Shrink {
            shrunk: shrink(settings, *case, category).map(Box::new),
        },
        Task::Probe { case } => TaskOutput::Probe {
            d: case_scene(settings, *case)
                .ok()
                .and_then(|scene| critical_d(&scene, 1e-3, settings.d)),
        },
    }
}

/// Runs the tasks of one phase (`"cases"`, `"shrink"`, `"d"`) and returns their outputs in
/// task order.
pub type Map<'a> = &'a dyn Fn(&str, &[Task]) -> Result<Vec<TaskOutput>>;

/// The outputs of one phase, checked against its tasks.
fn phase<T>(
    map: Map<'_>,
    name: &str,
    tasks: &[Task],
    take: impl Fn(TaskOutput) -> Option<T>,
) -> Result<Vec<T>> {
    let outputs = map(name, tasks)?;
    if outputs.len() != tasks.len() {
        return Err(Error::field(
            "fuzz",
            format!(
                "{} outputs for the {} tasks of phase {name}",
                outputs.len(),
                tasks.len()
            ),
        ));
    }
    outputs
        .into_iter()
        .map(|o| {
            take(o).ok_or_else(|| Error::field("fuzz", format!("a wrong output in phase {name}")))
        })
        .collect()
}

/// Runs a campaign whose tasks `map` runs (on `workers` workers, as the summary reports):
/// the same cases, shrinks, probes and summary as [`campaign`] for the same settings.
pub fn campaign_with(settings: &FuzzSettings, workers: usize, map: Map<'_>) -> Result<Campaign> {
    settings.validate()?;
    let started = Instant::now();
    let verdicts = run_cases(settings, map)?;
    let failing: Vec<usize> = (0..verdicts.len())
        .filter(|&i| !verdicts[i].failed.is_empty())
        .collect();
    let chosen: Vec<usize> = failing
        .iter()
        .copied()
        .take(settings.max_counterexamples)
        .collect();
    let counterexamples = shrink_cases(settings, map, &verdicts, &chosen)?;
    let d_probe = probe_d(settings, map, &verdicts)?;
    Ok(campaign_of(
        settings,
        Phases {
            verdicts,
            counterexamples,
            not_shrunk: failing.len() - chosen.len(),
            d_probe,
        },
        workers,
        started,
    ))
}

/// Phase 1: every case's verdict, in case order.
fn run_cases(settings: &FuzzSettings, map: Map<'_>) -> Result<Vec<Verdict>> {
    let tasks: Vec<Task> = (0..settings.cases)
        .map(|case| Task::Case { case })
        .collect();
    phase(map, "cases", &tasks, |o| match o {
        TaskOutput::Case { verdict } => Some(verdict),
        _ => None,
    })
}

/// Phase 2: shrinks the `chosen` failing cases, each keeping its first failure, and writes
/// each shrunk scene into the settings' `out` directory when there is one.
fn shrink_cases(
    settings: &FuzzSettings,
    map: Map<'_>,
    verdicts: &[Verdict],
    chosen: &[usize],
) -> Result<Vec<Counterexample>> {
    let tasks: Vec<Task> = chosen
        .iter()
        .map(|&case| Task::Shrink {
            case,
            category: verdicts[case].failed[0].clone(),
        })
        .collect();
    let shrunk = phase(map, "shrink", &tasks, |o| match o {
        TaskOutput::Shrink { shrunk } => Some(shrunk),
        _ => None,
    })?;
    if let Some(dir) = &settings.out {
        std::fs::create_dir_all(dir).map_err(|e| Error::Io {
            path: dir.display().to_string(),
            message: e.to_string(),
        })?;
    }
    let mut counterexamples = Vec::new();
    for (k, result) in shrunk.into_iter().enumerate() {
        let i = chosen[k];
        let Some(shrunk) = result else {
            continue;
        };
        let (scene, verdict, steps) = *shrunk;
        let path = write_counterexample(settings, i, &prepared(&scene), &verdict, steps)?;
        counterexamples.push(Counterexample {
            scene: path,
            particles: verdict.particles,
            failed: verdict.failed.clone(),
            case: i,
            original_particles: verdicts[i].particles,
            shrink_steps: steps,
            hypotheses_failed: verdict
                .hypotheses
                .iter()
                .filter(|(_, h)| **h == Some(false))
                .map(|(k, _)| k.clone())
                .collect(),
        });
    }
    Ok(counterexamples)
}

/// Writes the shrunk `scene` of case `i` into the settings' `out` directory, headed by how it
/// was found and how to replay it; its path, or `None` without a directory.
fn write_counterexample(
    settings: &FuzzSettings,
    i: usize,
    scene: &Scene,
    verdict: &Verdict,
    steps: usize,
) -> Result<Option<String>> {
    let Some(dir) = &settings.out else {
        return Ok(None);
    };
    let label = settings.drop.as_deref().unwrap_or("all");
    let path = dir.join(format!("{label}-seed{}-case{i}.toml", settings.seed));
    let text = format!(
        "# granet fuzz --seed {} --cases {}{}: case {i}, shrunk in {steps} steps\n\
         # fails: {}\n# replay: granet run {}\n{}",
        settings.seed,
        settings.cases,
        settings
            .drop
            .as_ref()
            .map_or(String::new(), |d| format!(" --drop {d}")),
        verdict.failed.join(", "),
        path_display(&path),
        scene.to_toml_string()
    );
    std::fs::write(&path, text).map_err(|e| Error::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    Ok(Some(path_display(&path)))
}

/// Phase 3: the threshold in `d` on the first passing cases (only meaningful when the theorem
/// applies).
fn probe_d(settings: &FuzzSettings, map: Map<'_>, verdicts: &[Verdict]) -> Result<DProbe> {
    let passing: Vec<usize> = (0..verdicts.len())
        .filter(|&i| verdicts[i].failed.is_empty() && verdicts[i].theorem == Some(true))
        .take(settings.d_probes)
        .collect();
    let tasks: Vec<Task> = passing.iter().map(|&case| Task::Probe { case }).collect();
    let probes = phase(map, "d", &tasks, |o| match o {
        TaskOutput::Probe { d } => Some(d),
        _ => None,
    })?;
    let mut found: Vec<f64> = probes.iter().flatten().copied().collect();
    found.sort_by(f64::total_cmp);
    let max = found.last().copied();
    Ok(DProbe {
        probed: passing.len(),
        max,
        median: (!found.is_empty()).then(|| found[found.len() / 2]),
        margin_decades: max.map(|m| (settings.d / m).log10()),
        no_threshold: probes.iter().filter(|p| p.is_none()).count(),
    })
}

/// What the three phases gave, for the campaign.
struct Phases {
    /// Every case's verdict.
    verdicts: Vec<Verdict>,
    /// The shrunk counterexamples.
    counterexamples: Vec<Counterexample>,
    /// Failing cases beyond the counterexamples' cap.
    not_shrunk: usize,
    /// The threshold in `d`.
    d_probe: DProbe,
}

/// Each hypothesis's tally over `verdicts`: held, failed, undecided.
fn tally_hypotheses(verdicts: &[Verdict]) -> BTreeMap<String, Tally> {
    let mut hypotheses: BTreeMap<String, Tally> = strategies::HYPOTHESES
        .iter()
        .map(|h| (h.to_string(), Tally::default()))
        .collect();
    for v in verdicts {
        for (name, holds) in &v.hypotheses {
            let t = hypotheses.entry(name.clone()).or_default();
            match holds {
                Some(true) => t.held += 1,
                Some(false) => t.failed += 1,
                None => t.undecided += 1,
            }
        }
    }
    hypotheses
}

/// The campaign: the tallies and counts of failures over the verdicts, with what the phases
/// gave and the time since `started`.
fn campaign_of(
    settings: &FuzzSettings,
    phases: Phases,
    threads: usize,
    started: Instant,
) -> Campaign {
    let Phases {
        verdicts,
        counterexamples,
        not_shrunk,
        d_probe,
    } = phases;
    let count = |f: &dyn Fn(&Verdict) -> bool| verdicts.iter().filter(|v| f(v)).count();
    let has = |v: &Verdict, c: &str| v.failed.iter().any(|f| f == c);
    let sizes = verdicts.iter().map(|v| v.particles).filter(|&p| p > 0);
    Campaign {
        cases: settings.cases,
        seed: settings.seed,
        dropped: settings.drop.clone(),
        hypotheses: tally_hypotheses(&verdicts),
        conclusion_failures: count(&|v| v.is_conclusion_failure()),
        counterexamples,
        theorem_failures: count(&|v| has(v, "theorem_5_1")),
        rho_failures: count(&|v| has(v, "rho_bound")),
        printed_rho_failures: count(&|v| v.rho.is_some_and(|r| r + 1e-12 < v.printed_bound)),
        literal_def_4_1_failures: count(&|v| v.literal_cell_connected == Some(false)),
        undecided: count(&|v| v.status == "optimal" && v.theorem.is_none()),
        infeasible: count(&|v| v.status == "infeasible" && !has(v, "solver")),
        solver_failures: count(&|v| has(v, "solver")),
        errors: count(&|v| has(v, "error")),
        not_shrunk,
        d: settings.d,
        d_reason: D_REASON.to_string(),
        d_probe,
        max_side: settings.max_side,
        particles: [sizes.clone().min().unwrap_or(0), sizes.max().unwrap_or(0)],
        threads,
        seconds: started.elapsed().as_secs_f64(),
        verdicts,
    }
}

fn path_display(p: &std::path::Path) -> String {
    p.display().to_string()
}

impl Campaign {
    /// The campaign JSON (docs/reference.md), without the per-case verdicts unless `verbose`.
    pub fn to_json(&self, verbose: bool) -> String {
        let mut c = self.clone();
        if !verbose {
            c.verdicts.clear();
        }
        serde_json::to_string_pretty(&c).expect("campaigns serialize")
    }

    /// The human summary: a table of the hypotheses, the conclusion, the counterexamples and
    /// the `d` used with why it counts as sufficiently large.
    pub fn summary(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "granet fuzz: {} cases, seed {}, {}; {}..{} particles, {} threads, {:.1} s",
            self.cases,
            self.seed,
            match &self.dropped {
                Some(d) => format!("dropping {d}"),
                None => "every hypothesis by construction".into(),
            },
            self.particles[0],
            self.particles[1],
            self.threads,
            self.seconds
        );
        let _ = writeln!(
            s,
            "\n{:<30} {:>7} {:>7} {:>9}",
            "hypothesis", "held", "failed", "undecided"
        );
        for (name, t) in &self.hypotheses {
            let _ = writeln!(
                s,
                "{:<30} {:>7} {:>7} {:>9}",
                name, t.held, t.failed, t.undecided
            );
        }
        let _ = writeln!(s, "\n{:<30} {:>7}", "conclusion", "cases");
        for (label, n) in [
            ("Theorem 5.1 fails", self.theorem_failures),
            ("rho(i,inf) < (N-N_b)/E", self.rho_failures),
            ("conclusion failures", self.conclusion_failures),
            ("Theorem 5.1 undecided", self.undecided),
            ("infeasible (A1 fails)", self.infeasible),
            ("solver / KKT failures", self.solver_failures),
            ("errors", self.errors),
            ("rho < N/E (printed bound)", self.printed_rho_failures),
            ("Def. 4.1 literally fails", self.literal_def_4_1_failures),
        ] {
            let _ = writeln!(s, "{label:<30} {n:>7}");
        }
        if self.dropped.is_none() && self.conclusion_failures > 0 {
            let _ = writeln!(
                s,
                "\nFINDING: the conclusion failed on {} scene(s) that satisfy every hypothesis.",
                self.conclusion_failures
            );
        }
        if !self.counterexamples.is_empty() {
            let _ = writeln!(
                s,
                "\ncounterexamples (shrunk; replay with `granet run FILE`):"
            );
            for c in &self.counterexamples {
                let _ = writeln!(
                    s,
                    "  case {:>4}: {} -> {} particles, fails {}{}",
                    c.case,
                    c.original_particles,
                    c.particles,
                    c.failed.join(", "),
                    c.scene.as_ref().map_or(String::new(), |p| format!(": {p}"))
                );
            }
            if self.not_shrunk > 0 {
                let _ = writeln!(
                    s,
                    "  ({} more failing cases not shrunk; --max-counterexamples raises the cap)",
                    self.not_shrunk
                );
            }
        }
        let p = &self.d_probe;
        let _ = writeln!(
            s,
            "\nd = {:.1e} spacings. Sufficiently large because {}.",
            self.d, self.d_reason
        );
        match (p.max, p.median, p.margin_decades) {
            (Some(max), Some(median), Some(margin)) => {
                let _ = writeln!(
                    s,
                    "Measured on {} passing case(s): the conclusion holds from d = {:.2e} \
                     (median {:.2e}) spacings on; the d used is {:.1} decades above the largest.",
                    p.probed, max, median, margin
                );
            }
            _ => {
                let _ = writeln!(
                    s,
                    "No passing case to measure the threshold on ({} probed).",
                    p.probed
                );
            }
        }
        s
    }
}

/// Scenes larger than this are parsed and validated but not built by [`scene_bytes`]: a
/// generator line can ask for 5e7 disks, which is valid input but not a fuzzing speed.
pub const FUZZ_BUILD_LIMIT: usize = 2_000;

/// Scenes up to this size are also checked and solved by [`scene_bytes`].
pub const FUZZ_RUN_LIMIT: usize = 60;

/// The property of the `scene_parser` fuzz target (`fuzz/`): untrusted bytes, read as TOML and
/// as JSON, never make granet panic. What parses is validated; what validates and is at most
/// [`FUZZ_BUILD_LIMIT`] particles is built and its invariants checked (`sanity_check` of the
/// packing, graph and boundary must pass on anything `Built::new` accepts); up to
/// [`FUZZ_RUN_LIMIT`] particles the hypotheses are checked and the scene is run. Returns how
/// far the input got: 0 nothing parsed, 1 parsed, 2 built, 3 ran.
///
/// # Panics
/// When a built scene breaks an invariant (that is the bug the fuzzer looks for).
///
/// # Examples
/// ```
/// assert_eq!(granet::fuzz::scene_bytes(b"not a scene"), 0);
/// assert_eq!(granet::fuzz::scene_bytes(granet::scene::DEFAULT_SCENE.as_bytes()), 2);
/// ```
pub fn scene_bytes(data: &[u8]) -> u8 {
    let Ok(text) = std::str::from_utf8(data) else {
        return 0;
    };
    let mut reached = 0;
    for parsed in [Scene::from_toml_str(text), Scene::from_json_str(text)] {
        let Ok(scene) = parsed else { continue };
        reached = reached.max(1);
        assert!(
            scene.validate().is_ok(),
            "from_*_str returned an invalid scene"
        );
        if particle_count(&scene) > FUZZ_BUILD_LIMIT {
            continue;
        }
        let Ok(built) = crate::Built::new(&scene) else {
            continue;
        };
        reached = reached.max(2);
        for (what, check) in [
            ("packing", built.packing.sanity_check()),
            ("graph", built.graph.sanity_check()),
            ("boundary", built.boundary.sanity_check()),
        ] {
            if let Err(e) = check {
                panic!("Built::new accepted a scene whose {what} is broken: {e}");
            }
        }
        if built.packing.len() <= FUZZ_RUN_LIMIT {
            let mut s = scene.clone();
            s.outputs.plot = String::new();
            s.outputs.hypotheses = true;
            let _ = crate::check(&s);
            if crate::run(&s).is_ok() {
                reached = 3;
            }
        }
    }
    reached
}

fn particle_count(scene: &Scene) -> usize {
    match (&scene.packing.particles, &scene.packing.generator) {
        (Some(p), _) => p.len(),
        (None, Some(crate::model::scene::Generator::Hex { nx, ny, .. })) => nx.saturating_mul(*ny),
        (None, None) => 0,
    }
}

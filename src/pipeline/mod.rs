//! The one-way pipeline: scene → build (packing, contact graph, boundary) → checks → assemble →
//! solve → analysis → output. Each stage runs only when the scene calls for it, and the report
//! lists what ran with its seconds.
//!
//! [`run_detailed_until`] reads as that arrow list: one function per stage, each taking the
//! typed output of the ones before. The solve stage is in [`solve`], the analysis in
//! [`analyse`], the report's fields in [`compose`]; [`load_path`] walks an updated load path
//! as the solve stage.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Instant;

use crate::checks::{self, Hypotheses};
use crate::error::Result;
use crate::model::problem::Problem;
use crate::model::scene::Scene;
use crate::report::output::{Report, Stage};
use crate::solver::{Settings, Status};

mod analyse;
mod compose;
pub mod load_path;
mod solve;

/// The boundary-feasibility tolerance under its former name; the check is now per edge
/// ([`crate::unstable::boundary::Boundary::feasibility_tolerance`]).
pub use crate::model::boundary::FEASIBILITY_TOLERANCE as INTERPENETRATION_TOLERANCE;

pub use crate::model::build::Built;
pub use crate::report::output::Outcome;
pub use analyse::Analysed;
pub use solve::Solved;

/// The stages that ran, with their seconds.
struct Timer {
    stages: Vec<Stage>,
    start: Instant,
}

impl Timer {
    fn new() -> Self {
        Timer {
            stages: Vec::new(),
            start: Instant::now(),
        }
    }

    /// Ends the stage `name`, which began at the last lap.
    fn lap(&mut self, name: &str) {
        let now = Instant::now();
        let seconds = (now - self.start).as_secs_f64();
        log::info!("{name}: done in {seconds:.2} s");
        self.stages.push(Stage {
            name: name.to_string(),
            seconds,
        });
        self.start = Instant::now();
    }

    /// Records the sub-stages timed inside the last stage.
    fn record(&mut self, parts: Vec<(&'static str, f64)>) {
        for (name, seconds) in parts {
            self.stages.push(Stage {
                name: name.to_string(),
                seconds,
            });
        }
    }
}

/// Runs `f`, recording its seconds under `name`.
fn timed<T>(parts: &mut Vec<(&'static str, f64)>, name: &'static str, f: impl FnOnce() -> T) -> T {
    log::info!("{name}: started");
    let started = Instant::now();
    let out = f();
    let seconds = started.elapsed().as_secs_f64();
    log::info!("{name}: done in {seconds:.2} s");
    parts.push((name, seconds));
    out
}

/// Runs the stages `build` and `checks` only: the hypotheses report; the scene's QP is not
/// solved (A1 solves its own feasibility problem).
///
/// # Examples
/// ```
/// let scene = granet::Scene::default_scene();
/// let report = granet::check(&scene)?;
/// assert_eq!(report.stage_names(), ["build", "checks"]);
/// assert!(report.displacements.is_none());
/// # Ok::<(), granet::Error>(())
/// ```
pub fn check(scene: &Scene) -> Result<Report> {
    scene.validate()?;
    let mut timer = Timer::new();
    let built = build(scene, &mut timer)?;
    let hypotheses = check_hypotheses(scene, &built, &mut timer);
    let mut report = compose::base(scene, &built, Status::NotSolved);
    report.hypotheses = Some(hypotheses);
    report.stages = timer.stages;
    Ok(report)
}

/// Runs a scene through every stage it calls for and returns the report.
///
/// # Examples
/// ```
/// let scene = granet::Scene::default_scene();
/// let report = granet::run(&scene)?;
/// assert_eq!(report.status, granet::solver::Status::Optimal);
/// // Certified: every contact solid or broken.
/// assert!(report.solver.unwrap().certificate.verified);
/// assert_eq!(report.states.unwrap().undecided, 0);
/// # Ok::<(), granet::Error>(())
/// ```
pub fn run(scene: &Scene) -> Result<Report> {
    run_detailed(scene).map(|o| o.report)
}

/// Like [`run`], keeping every intermediate result.
pub fn run_detailed(scene: &Scene) -> Result<Outcome> {
    run_detailed_until(scene, None)
}

/// Like [`run_detailed`], the solve stopping early (status `interrupted`, the best answer so
/// far) once `interrupt` is set: what Ctrl-C sets on the command line and in Python.
pub fn run_detailed_until(scene: &Scene, interrupt: Option<Arc<AtomicBool>>) -> Result<Outcome> {
    scene.validate()?;
    let mut timer = Timer::new();
    let built = build(scene, &mut timer)?;
    let hypotheses = scene
        .outputs
        .hypotheses
        .then(|| check_hypotheses(scene, &built, &mut timer));
    let problem = assemble(scene, &built, &mut timer);
    let settings = Settings::for_run(&scene.solve, interrupt);
    let mut solved = solve::solve(scene, &built, &problem, &settings, &mut timer)?;
    // Along an updated load path the answer is the last step's, on its graph.
    let (built, problem) = match solved.walked.take() {
        Some(last) => (last.built, last.problem),
        None => (built, problem),
    };
    let analysed = analyse::analyse(scene, &built, &problem, &solved.solution, &mut timer);
    let mut report = compose::report(scene, &built, &problem, &settings, &solved, &analysed);
    report.hypotheses = hypotheses.map(|h| compose::after_solve(h, &built, &analysed));
    compose::theorem_premise(&mut report);
    let step_answers = compose::step_answers(scene, &built, &problem, &solved, &report);
    compose::write_files(scene, &built, &problem, &solved, &analysed, &report)?;
    timer.lap("output");
    report.stages = timer.stages;
    report.peak_memory_bytes = crate::report::output::peak_memory_bytes();
    Ok(Outcome {
        built,
        problem: Some(problem),
        solution: Some(solved.solution),
        states: analysed.states,
        displacements: Some(analysed.displacements),
        step_answers,
        path_frames: solved.path_frames,
        report,
    })
}

/// The stage `build`, telling its counts for `-v`.
fn build(scene: &Scene, timer: &mut Timer) -> Result<Built> {
    let built = Built::new(scene)?;
    log::info!(
        "build: {} particles, {} contacts",
        built.packing.centres.len(),
        built.graph.edges().len()
    );
    timer.lap("build");
    Ok(built)
}

/// The stage `checks`: every hypothesis of the paper.
fn check_hypotheses(scene: &Scene, built: &Built, timer: &mut Timer) -> Hypotheses {
    let hypotheses = checks::hypotheses(built, scene);
    timer.lap("checks");
    hypotheses
}

/// The stage `assemble`: the scene's QP.
fn assemble(scene: &Scene, built: &Built, timer: &mut Timer) -> Problem {
    let problem = built.assemble(scene);
    log::info!(
        "assemble: {} unknowns, {} constraint rows",
        problem.unknowns(),
        problem.rows.len()
    );
    timer.lap("assemble");
    problem
}

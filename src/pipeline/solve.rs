//! The stage `solve`: the QP once, in load steps, or without impenetrability by one linear
//! solve.

use std::time::Instant;

use super::{load_path, timed, Timer};
use crate::error::Result;
use crate::model::build::Built;
use crate::model::problem::Problem;
use crate::model::scene::{Geometry, Scene};
use crate::report::output::{LoadStep, PathFrame, PathStep};
use crate::solver::normal::Factorizer;
use crate::solver::settings::SolveMethod;
use crate::solver::{self, Settings, Solution, Status};

/// What the stage `solve` gives.
#[derive(Debug, Clone)]
pub struct Solved {
    /// The answer at the full wall motion (the last step's).
    pub solution: Solution,
    /// One record per load step, when `[effects] steps > 1`.
    pub steps: Option<Vec<LoadStep>>,
    /// The earlier steps' solutions with their fractions of the motion, kept when the contact
    /// rows are asked for (for files with one frame a step).
    pub earlier: Vec<(f64, Solution)>,
    /// The load path's record of each step (`[effects] geometry = "updated"`).
    pub path: Option<Vec<PathStep>>,
    /// Along an updated load path: the last step's geometry and problem, which the answer is
    /// analysed on (taken by the pipeline).
    pub walked: Option<LastStep>,
    /// The steps of `[outputs] path_frames`.
    pub path_frames: Vec<PathFrame>,
}

/// The geometry and problem of an updated load path's last step.
#[derive(Debug, Clone)]
pub struct LastStep {
    /// The reference packing with the last step's graph and the walls' total motion.
    pub built: Built,
    /// The last step's problem.
    pub problem: Problem,
}

/// Solves the scene's problem as `[effects]` asks, recording the stage and its sub-stages.
pub fn solve(
    scene: &Scene,
    built: &Built,
    problem: &Problem,
    settings: &Settings,
    timer: &mut Timer,
) -> Result<Solved> {
    let mut parts = Vec::new();
    let solved = if scene.effects.geometry == Geometry::Updated {
        let fractions = load_path::even_fractions(scene.effects.steps);
        let walk = load_path::walk(scene, built, settings, &fractions)?;
        parts = walk.parts;
        Solved {
            solution: walk.solution,
            steps: Some(walk.steps),
            earlier: Vec::new(),
            path: Some(walk.path),
            walked: Some(LastStep {
                built: walk.built,
                problem: walk.problem,
            }),
            path_frames: walk.frames,
        }
    } else if scene.effects.impenetrability && scene.effects.steps > 1 {
        in_steps(
            problem,
            settings,
            scene.effects.steps,
            scene.outputs.contacts,
            &mut parts,
        )
    } else {
        let solution = if scene.effects.impenetrability {
            timed(&mut parts, stage_name(settings), || {
                solver::solve(problem, settings, None, &mut Factorizer::new(problem))
            })
        } else {
            timed(&mut parts, "solve.cholesky", || {
                solver::direct::solve(problem)
            })
        };
        Solved {
            solution,
            steps: None,
            earlier: Vec::new(),
            path: None,
            walked: None,
            path_frames: Vec::new(),
        }
    };
    timer.lap("solve");
    timer.record(parts);
    Ok(solved)
}

/// The sub-stage a solve is timed under: `solve.exact`, `solve.ipm` or `solve.clarabel`.
pub(super) fn stage_name(settings: &Settings) -> &'static str {
    match settings.method {
        SolveMethod::Certified => "solve.exact",
        SolveMethod::Clarabel => "solve.clarabel",
        SolveMethod::Auto | SolveMethod::InteriorPoint => "solve.ipm",
    }
}

/// The wall motion in `steps` equal increments with one symbolic analysis for all. In exact
/// mode each step after the first starts from the previous answer, its displacements
/// extrapolated to the new fraction of the motion ([`solver::Warm`]); the interior point alone
/// and clarabel solve each step cold. Adds the sub-stage seconds summed over the steps to
/// `totals`; keeps the earlier steps' solutions when `keep`.
fn in_steps(
    problem: &Problem,
    settings: &Settings,
    steps: usize,
    keep: bool,
    totals: &mut Vec<(&'static str, f64)>,
) -> Solved {
    let mut earlier = Vec::new();
    let mut records = Vec::with_capacity(steps);
    let mut factorizer = Factorizer::new(problem);
    let mut last: Option<Solution> = None;
    let name = stage_name(settings);
    for k in 1..=steps {
        let fraction = k as f64 / steps as f64;
        let step = problem.with_motion_fraction(fraction);
        log::info!("load step {k} of {steps}");
        let started = Instant::now();
        let mut parts = Vec::new();
        // θ = R z + f a: with the active set unchanged z grows in proportion to the motion, so
        // the previous z is extrapolated (λ ≈ δ does not scale).
        let extrapolated = last
            .as_ref()
            .filter(|s| s.status == Status::Optimal && settings.certified())
            .map(|previous| {
                let ratio = k as f64 / (k - 1) as f64;
                let z: Vec<f64> = previous.z.iter().map(|v| v * ratio).collect();
                (z, previous.lambda.clone())
            });
        let warm = extrapolated
            .as_ref()
            .map(|(z, lambda)| solver::Warm { z, lambda });
        let solution = timed(&mut parts, name, || {
            solver::solve(&step, settings, warm, &mut factorizer)
        });
        for (name, seconds) in parts {
            match totals.iter_mut().find(|(n, _)| *n == name) {
                Some(entry) => entry.1 += seconds,
                None => totals.push((name, seconds)),
            }
        }
        records.push(record(k, fraction, started, &solution));
        if let Some(previous) = last.replace(solution) {
            if keep {
                earlier.push(((k - 1) as f64 / steps as f64, previous));
            }
        }
    }
    Solved {
        solution: last.expect("steps >= 1"),
        steps: Some(records),
        earlier,
        path: None,
        walked: None,
        path_frames: Vec::new(),
    }
}

/// The report's record of load step `k`, solved since `started`.
pub(super) fn record(k: usize, fraction: f64, started: Instant, solution: &Solution) -> LoadStep {
    let certificate = solution.certificate.as_ref();
    LoadStep {
        step: k,
        fraction,
        seconds: started.elapsed().as_secs_f64(),
        solver: solution.method,
        iterations: solution.iterations,
        factorizations: certificate.map(|c| c.factorizations),
        verified: certificate.map(|c| c.verified),
        epsilon: certificate.map(|c| c.epsilon),
        active: certificate.map(|c| c.active),
        status: solution.status,
    }
}

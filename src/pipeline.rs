//! The one-way pipeline: scene → build (packing, contact graph, boundary) → checks → assemble →
//! solve → analysis → output. Each stage runs only when the scene calls for it, and the report
//! lists what ran with its seconds.

use std::collections::BTreeMap;
use std::time::Instant;

use nalgebra::Vector2;

use crate::analysis::{self, ContactState, Motion, State, Thresholds};
use crate::checks;
use crate::error::Result;
use crate::output::{Contact, Report, SolverReport, Stage, StateCounts};
use crate::problem::Problem;
use crate::scene::Scene;
use crate::solver::normal::Factorizer;
use crate::solver::settings::SolveMethod;
use crate::solver::types::Certificate;
use crate::solver::{self, Settings, Solution, Status};

/// The boundary-feasibility tolerance under its former name; the check is now per edge
/// ([`crate::unstable::boundary::Boundary::feasibility_tolerance`]).
pub use crate::boundary::FEASIBILITY_TOLERANCE as INTERPENETRATION_TOLERANCE;

pub use crate::build::Built;

/// Everything a run computed, for library users who want more than the report.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The geometry.
    pub built: Built,
    /// The assembled problem (absent for `check`).
    pub problem: Option<Problem>,
    /// The solution (absent for `check`).
    pub solution: Option<Solution>,
    /// Contact states (absent when no output needs them).
    pub states: Option<Vec<ContactState>>,
    /// Displacements of every particle (absent for `check`).
    pub displacements: Option<Vec<Vector2<f64>>>,
    /// With load steps and contact rows asked for: every step's answer, the last included.
    pub step_answers: Vec<crate::output::StepAnswer>,
    /// The report.
    pub report: Report,
}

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
    fn record(&mut self, name: &str, seconds: f64) {
        self.stages.push(Stage {
            name: name.to_string(),
            seconds,
        });
    }
}

/// The stage `build`, telling its counts for `-v`.
fn built(scene: &Scene) -> Result<Built> {
    let built = Built::new(scene)?;
    log::info!(
        "build: {} particles, {} contacts",
        built.packing.centres.len(),
        built.graph.edges().len()
    );
    Ok(built)
}

fn base_report(scene: &Scene, built: &Built, status: Status) -> Report {
    Report {
        name: scene.name.clone(),
        status,
        message: None,
        particles: built.packing.len(),
        interior: built.boundary.interior.len(),
        edges: built.graph.edge_count(),
        stages: Vec::new(),
        displacements: None,
        contacts: None,
        states: None,
        energy: None,
        solver: None,
        theorem: None,
        hypotheses: None,
        order_parameter: None,
        rigid_clusters: None,
        unique: None,
        free_directions: Vec::new(),
        peak_memory_bytes: None,
        steps: None,
        path: None,
        warnings: built
            .boundary
            .feasibility_warnings(&built.packing, &built.graph),
    }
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
    let built = built(scene)?;
    timer.lap("build");
    let hypotheses = checks::hypotheses(&built, scene);
    timer.lap("checks");
    let mut report = base_report(scene, &built, Status::NotSolved);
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
pub fn run_detailed_until(
    scene: &Scene,
    interrupt: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
) -> Result<Outcome> {
    scene.validate()?;
    let mut timer = Timer::new();
    let built = built(scene)?;
    timer.lap("build");
    let hypotheses = if scene.outputs.hypotheses {
        let h = checks::hypotheses(&built, scene);
        timer.lap("checks");
        Some(h)
    } else {
        None
    };
    let problem = built.assemble(scene);
    log::info!(
        "assemble: {} unknowns, {} constraint rows",
        problem.unknowns(),
        problem.rows.len()
    );
    timer.lap("assemble");
    let mut load_steps = None;
    let settings = Settings {
        stop: solver::settings::Stop::after(scene.solve.time_limit, interrupt),
        ..Settings::from_scene(&scene.solve)
    };
    let mut stepped = Vec::new();
    let mut walk = None;
    let (solution, parts) = if scene.effects.geometry == crate::scene::Geometry::Updated {
        let fractions: Vec<f64> = (1..=scene.effects.steps)
            .map(|k| k as f64 / scene.effects.steps as f64)
            .collect();
        let w = crate::load_path::walk(scene, &built, &settings, &fractions)?;
        let answer = (w.solution.clone(), w.parts.clone());
        walk = Some(w);
        answer
    } else if scene.effects.impenetrability && scene.effects.steps > 1 {
        let keep = scene.outputs.contacts;
        let (solution, parts, steps, earlier) =
            solve_in_steps(&problem, &settings, scene.effects.steps, keep);
        load_steps = Some(steps);
        stepped = earlier;
        (solution, parts)
    } else if scene.effects.impenetrability {
        let mut parts = Vec::new();
        let name = stage_name(&settings);
        let s = timed(&mut parts, name, || {
            solver::solve(&problem, &settings, None, &mut Factorizer::new(&problem))
        });
        (s, parts)
    } else {
        let mut parts = Vec::new();
        let s = timed(&mut parts, "solve.cholesky", || {
            solver::direct::solve(&problem)
        });
        (s, parts)
    };
    timer.lap("solve");
    for (name, seconds) in parts {
        timer.record(name, seconds);
    }
    // Along an updated load path the answer is the last step's, on its graph.
    let (built, problem) = match &mut walk {
        Some(w) => {
            load_steps = Some(std::mem::take(&mut w.steps));
            (w.built.clone(), w.problem.clone())
        }
        None => (built, problem),
    };
    let displacements = problem.displacements(&built.boundary, &solution.z);
    let outputs = &scene.outputs;
    // A solution, or the best point of a solve stopped early (reported as such).
    let solved = solution.status.has_answer();
    let wants_clusters = outputs.rigid_clusters || outputs.percolates.is_some();
    let wants_states = outputs.contacts
        || outputs.theorem
        || !outputs.order_parameter.is_empty()
        || wants_clusters;
    let mut theorem = None;
    let mut order = None;
    let mut clusters = None;
    let mut parts = Vec::new();
    let states = if solved && wants_states {
        let verified = solution.solid.is_some();
        let thresholds = if scene.effects.impenetrability && !verified {
            Thresholds::for_tolerance(solution.tolerance)
        } else {
            Thresholds::exact()
        };
        let states = analysis::contact_states(
            &problem,
            &built.graph,
            &built.boundary.group_of,
            &solution,
            &displacements,
            &thresholds,
        );
        // Theorem 5.1 is about the constrained problem.
        if outputs.theorem && scene.effects.impenetrability {
            theorem = Some(analysis::theorem(
                &problem,
                &built.graph,
                &built.boundary,
                &states,
            ));
        }
        if !outputs.order_parameter.is_empty() {
            let mut map = BTreeMap::new();
            for &k in &outputs.order_parameter {
                map.insert(
                    k.to_string(),
                    analysis::order_parameter(&built.graph, &states, k),
                );
            }
            order = Some(map);
        }
        if wants_clusters {
            clusters = Some(timed(&mut parts, "analysis.clusters", || {
                crate::clusters::rigid_clusters(
                    &problem,
                    &built.graph,
                    &built.boundary,
                    &states,
                    outputs.percolates.as_ref(),
                )
            }));
        }
        timer.lap("analysis");
        for (name, seconds) in parts.drain(..) {
            timer.record(name, seconds);
        }
        Some(states)
    } else {
        None
    };
    let mut report = base_report(scene, &built, solution.status);
    report.steps = load_steps;
    report.path = walk.map(|w| w.path);
    report.hypotheses = hypotheses.map(|mut h| {
        if solved {
            h.insert(
                "no_new_contacts".into(),
                checks::no_new_contacts(&built, &displacements),
            );
        }
        h
    });
    if let Some(stopped) = match solution.status {
        Status::TimeLimit => Some("stopped at [solve] time_limit"),
        Status::Interrupted => Some("interrupted"),
        _ => None,
    } {
        report.message = Some(format!(
            "{stopped}: the answer is the best point so far, not certified"
        ));
    }
    if !solved {
        report.message = Some(match solution.status {
            Status::Infeasible => format!(
                "no interior motion keeps every contact from shortening: the constraint set is \
                 empty{}",
                infeasible_cause(&built, &problem, &solution.lambda)
            ),
            _ => format!("the solver stopped without a solution: {}", solution.detail),
        });
    }
    if let Some(warning) = solution
        .certificate
        .as_ref()
        .filter(|_| solved)
        .and_then(Certificate::warning)
    {
        log::warn!("{warning}");
        report.warnings.push(warning);
    }
    report.free_directions = problem
        .free_directions()
        .iter()
        .map(|f| crate::output::FreeDirection {
            particle: built.boundary.interior[f.unknown],
            direction: [f.direction.x, f.direction.y],
        })
        .collect();
    if solved {
        for warning in model_warnings(
            scene,
            &built,
            &problem,
            &displacements,
            &report.free_directions,
        ) {
            log::warn!("{warning}");
            report.warnings.push(warning);
        }
    }
    let elongations = problem.elongations(&solution.theta);
    if solved {
        // Prop. 4.4: unique when rank R = 2n. Γ_max proves it in linear time; otherwise a
        // Cholesky factorization of RᵀR decides.
        let unique = checks::regular::anchored(&built).holds == Some(true)
            || solver::direct::normal_solve(&problem, &vec![0.0; problem.unknowns()]).is_ok();
        report.unique = Some(unique);
        if !unique {
            report.message = Some(
                "the displacements are not unique: rank R < 2n (some interior particles can \
                 move without changing any contact), so this is one minimizer of many"
                    .into(),
            );
        }
        report.displacements = Some(displacements.iter().map(|u| [u.x, u.y]).collect());
        report.energy = Some(problem.energy(&elongations));
    }
    report.solver = Some(SolverReport {
        name: solution.method,
        form: solution.form,
        status: solution.detail.clone(),
        iterations: solution.iterations,
        tolerance: solution.tolerance,
        kkt: solution.kkt,
        length_scale: problem.scale,
        certificate: solution.certificate.clone().unwrap_or_else(|| {
            Certificate::not_asked(problem.unknowns(), settings.certify.tolerance)
        }),
        phases: solution.phases.clone(),
    });
    // Per contact, for the contact rows and the plot only.
    let reactions: Vec<f64> = if outputs.contacts || !outputs.plot.is_empty() {
        reactions_of(&problem, &solution.lambda)
    } else {
        Vec::new()
    };
    if let Some(states) = &states {
        report.states = Some(count_states(states));
        if outputs.contacts {
            report.contacts = Some(contact_rows(&built, &elongations, &reactions, states));
        }
    }
    // Every load step's answer, for the viewer files' frames: the earlier steps analysed as the
    // last one is, the last one as reported.
    let mut step_answers = Vec::new();
    if let (Some(last), true) = (&report.contacts, outputs.contacts) {
        for (k, (fraction, s)) in stepped.iter().enumerate() {
            // Each step decided as its own answer allows: certified, or by the thresholds.
            let thresholds = if s.solid.is_some() {
                Thresholds::exact()
            } else {
                Thresholds::for_tolerance(s.tolerance)
            };
            let step_problem = problem.with_motion_fraction(*fraction);
            // The walls have moved by this fraction of their motion.
            let mut u = step_problem.displacements(&built.boundary, &s.z);
            for (i, v) in u.iter_mut().enumerate() {
                if built.boundary.column[i].is_none() {
                    *v *= *fraction;
                }
            }
            let states = analysis::contact_states(
                &step_problem,
                &built.graph,
                &built.boundary.group_of,
                s,
                &u,
                &thresholds,
            );
            let reactions = reactions_of(&step_problem, &s.lambda);
            let elongations = step_problem.elongations(&s.theta);
            step_answers.push(crate::output::StepAnswer {
                step: k + 1,
                fraction: *fraction,
                displacements: u.iter().map(|v| [v.x, v.y]).collect(),
                contacts: contact_rows(&built, &elongations, &reactions, &states),
            });
        }
        if !stepped.is_empty() {
            step_answers.push(crate::output::StepAnswer {
                step: stepped.len() + 1,
                fraction: 1.0,
                displacements: displacements.iter().map(|v| [v.x, v.y]).collect(),
                contacts: last.clone(),
            });
        }
    }
    report.theorem = theorem.map(|mut t| {
        if let Some(h) = &report.hypotheses {
            t.hypotheses_checked = true;
            t.failed_hypotheses = h
                .iter()
                .filter(|(_, c)| c.holds == Some(false))
                .map(|(k, _)| k.clone())
                .collect();
        }
        t
    });
    report.order_parameter = order;
    report.rigid_clusters = clusters;
    if !outputs.plot.is_empty() {
        let kinds: Option<Vec<State>> = states
            .as_ref()
            .map(|states| states.iter().map(|s| s.state).collect());
        let answer = match (&report.displacements, &kinds) {
            (Some(u), Some(kinds)) => Some(crate::plot::Answer {
                displacements: u,
                states: kinds,
                reaction: &reactions,
                clusters: report.rigid_clusters.as_ref(),
            }),
            _ => None,
        };
        let drawing = crate::plot::drawing(
            &built,
            answer.as_ref(),
            &report.title(),
            &crate::plot::PlotOptions::default(),
        );
        crate::plot::write_svg(&outputs.plot, &drawing)?;
    }
    timer.lap("output");
    report.stages = timer.stages;
    report.peak_memory_bytes = crate::output::peak_memory_bytes();
    Ok(Outcome {
        built,
        problem: Some(problem),
        solution: Some(solution),
        states,
        displacements: Some(displacements),
        step_answers,
        report,
    })
}

/// The sub-stage a solve is timed under: `solve.exact`, `solve.ipm` or `solve.clarabel`.
pub(crate) fn stage_name(settings: &Settings) -> &'static str {
    match settings.method {
        SolveMethod::Certified => "solve.exact",
        SolveMethod::Clarabel => "solve.clarabel",
        SolveMethod::Auto | SolveMethod::InteriorPoint => "solve.ipm",
    }
}

/// The wall motion in `steps` equal increments with one symbolic analysis for all. In exact
/// mode each step after the first starts from the previous answer, its displacements
/// extrapolated to the new fraction of the motion ([`solver::Warm`]); the interior point alone
/// and clarabel solve each step cold. Returns the last step's solution, the sub-stage seconds
/// summed over the steps, and one record per step.
#[allow(clippy::type_complexity)]
fn solve_in_steps(
    problem: &Problem,
    settings: &Settings,
    steps: usize,
    keep: bool,
) -> (
    Solution,
    Vec<(&'static str, f64)>,
    Vec<crate::output::LoadStep>,
    Vec<(f64, Solution)>,
) {
    let mut earlier = Vec::new();
    let mut totals: Vec<(&'static str, f64)> = Vec::new();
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
        let certificate = solution.certificate.as_ref();
        records.push(crate::output::LoadStep {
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
        });
        if let Some(previous) = last.replace(solution) {
            if keep {
                earlier.push(((k - 1) as f64 / steps as f64, previous));
            }
        }
    }
    (last.expect("steps >= 1"), totals, records, earlier)
}

/// The reaction `μ` of every edge from the multipliers `λ̃` of the rows: a zero multiplier is
/// a zero reaction even where the factor overflows (`d` near the smallest double).
pub(crate) fn reactions_of(problem: &Problem, lambda: &[f64]) -> Vec<f64> {
    let factor = problem.reaction_factor();
    problem
        .row_of_edge
        .iter()
        .map(|row| {
            row.map(|r| lambda[r])
                .filter(|&l| l > 0.0)
                .map_or(0.0, |l| l * factor)
        })
        .collect()
}

/// The contact rows of the report: one per edge, canonical order.
fn contact_rows(
    built: &Built,
    elongations: &[f64],
    reactions: &[f64],
    states: &[ContactState],
) -> Vec<Contact> {
    built
        .graph
        .edges()
        .iter()
        .enumerate()
        .map(|(e, &[i, j])| Contact {
            i,
            j,
            elongation: elongations[e],
            reaction: reactions[e],
            state: states[e].state,
            motion: states[e].motion,
            tangential: states[e].tangential,
            margin: states[e].margin,
        })
        .collect()
}

/// The contacts and walls that make the constraint set empty: the support of the Farkas
/// certificate `y` (largest first), with the boundary groups they touch.
fn infeasible_cause(built: &Built, problem: &Problem, y: &[f64]) -> String {
    if !checks::a1::farkas_holds(problem, y) {
        return String::new();
    }
    let edges = checks::a1::farkas_support(problem, y);
    let graph = built.graph.edges();
    let mut groups: Vec<&str> = Vec::new();
    for &e in &edges {
        for end in graph[e] {
            if let Some(g) = built.boundary.group_of[end] {
                let name = built.boundary.groups[g].name.as_str();
                if !groups.contains(&name) {
                    groups.push(name);
                }
            }
        }
    }
    let listed: Vec<String> = edges
        .iter()
        .take(8)
        .map(|&e| format!("({}, {})", graph[e][0], graph[e][1]))
        .collect();
    format!(
        " (the walls {} close in on the contacts {}{}: no interior motion keeps them all from \
         shortening, as the Farkas certificate proves)",
        if groups.is_empty() {
            "-".to_string()
        } else {
            groups.join(", ")
        },
        listed.join(", "),
        if edges.len() > 8 { ", ..." } else { "" }
    )
}

/// Interior displacements beyond this many times the largest wall displacement mean that the
/// walls do not confine the packing.
const UNCONFINED: f64 = 100.0;

/// Outside the `touching` rule, disks that overlap by more than this share of the sum of their
/// radii are reported (the generators' jitter alone overlaps neighbours by up to twice the
/// jitter).
const OVERLAP: f64 = 0.25;

/// Warnings about a scene outside what the model assumes, each naming its cause: a packing the
/// walls do not confine (the pre-stress pushes it apart), disks that overlap in the reference
/// configuration beyond the touching tolerance, and particles with free directions.
fn model_warnings(
    scene: &Scene,
    built: &Built,
    problem: &Problem,
    displacements: &[Vector2<f64>],
    free: &[crate::output::FreeDirection],
) -> Vec<String> {
    let mut warnings = Vec::new();
    let packing = &built.packing;
    let furthest = built
        .boundary
        .interior
        .iter()
        .map(|&i| (i, displacements[i].norm()))
        .max_by(|a, b| a.1.total_cmp(&b.1));
    if let Some((i, u)) = furthest.filter(|&(_, u)| u > UNCONFINED * problem.scale) {
        warnings.push(format!(
            "unconfined packing: interior particle {i} moves by {:.1e}, {:.1e} times the largest \
             wall displacement; the walls do not hold the packing and the pre-stress pushes it \
             apart (the model assumes walls that confine it: add walls or lower d)",
            u,
            u / problem.scale
        ));
    }
    let tolerance = match scene.contacts.rule {
        crate::scene::ContactRule::Touching => scene.contacts.tolerance,
        _ => OVERLAP,
    };
    let overlaps: Vec<(usize, usize, f64)> = built
        .graph
        .edges()
        .iter()
        .filter_map(|&[i, j]| {
            let reach = packing.radii[i] + packing.radii[j];
            let distance = (packing.centres[j] - packing.centres[i]).norm();
            (distance < reach * (1.0 - tolerance)).then_some((i, j, 1.0 - distance / reach))
        })
        .collect();
    if !overlaps.is_empty() {
        let worst = overlaps.iter().fold(0.0f64, |m, o| m.max(o.2));
        let listed: Vec<String> = overlaps
            .iter()
            .take(5)
            .map(|(i, j, o)| format!("({i}, {j}) by {:.1} %", 100.0 * o))
            .collect();
        warnings.push(format!(
            "overlapping disks: {} contact(s) overlap in the reference configuration beyond {:.1e} of \
             the sum of radii, up to {:.1} % of the sum of radii: {}{}; the model \
             assumes disks that touch without overlap",
            overlaps.len(),
            tolerance,
            100.0 * worst,
            listed.join(", "),
            if overlaps.len() > 5 { ", ..." } else { "" }
        ));
    }
    if !free.is_empty() {
        let mut particles: Vec<usize> = free.iter().map(|f| f.particle).collect();
        particles.dedup();
        let listed: Vec<String> = particles.iter().take(10).map(|p| p.to_string()).collect();
        warnings.push(format!(
            "free directions: {} direction(s) in which {} interior particle(s) move without \
             changing any contact (no contact, one, or only collinear ones): {}{}; their \
             displacements along them are set to zero, the minimum-norm answer",
            free.len(),
            particles.len(),
            listed.join(", "),
            if particles.len() > 10 { ", ..." } else { "" }
        ));
    }
    warnings
}

/// Runs `f`, recording its seconds under `name`.
pub(crate) fn timed<T>(
    parts: &mut Vec<(&'static str, f64)>,
    name: &'static str,
    f: impl FnOnce() -> T,
) -> T {
    log::info!("{name}: started");
    let started = Instant::now();
    let out = f();
    let seconds = started.elapsed().as_secs_f64();
    log::info!("{name}: done in {seconds:.2} s");
    parts.push((name, seconds));
    out
}

fn count_states(states: &[ContactState]) -> StateCounts {
    let mut c = StateCounts::default();
    for s in states {
        match s.state {
            State::Solid => {
                c.solid += 1;
                match s.motion {
                    Some(Motion::Stuck) => c.stuck += 1,
                    _ => c.sheared += 1,
                }
            }
            State::Broken => c.broken += 1,
            State::Undecided => c.undecided += 1,
            State::Overlap => c.overlap += 1,
            State::InGroup => c.in_group += 1,
        }
    }
    c
}

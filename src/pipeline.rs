//! The one-way pipeline: scene → build (packing, contact graph, boundary) → checks → assemble →
//! solve → analysis → output. Each stage runs only when the scene calls for it, and the report
//! lists what ran with its seconds.

use std::collections::BTreeMap;
use std::time::Instant;

use nalgebra::Vector2;

use crate::analysis::{self, ContactState, Motion, State, Thresholds};
use crate::boundary::Boundary;
use crate::checks;
use crate::error::Result;
use crate::graph::ContactGraph;
use crate::output::{Certificate, Contact, KktReport, Report, SolverReport, Stage, StateCounts};
use crate::packing::Packing;
use crate::problem::{resolve_delta, Problem};
use crate::scene::{QpForm, Scene};
use crate::solve::{self, Solution, Status};

/// The boundary-feasibility tolerance under its former name; the check is now per edge
/// ([`Boundary::feasibility_tolerance`]).
pub use crate::boundary::FEASIBILITY_TOLERANCE as INTERPENETRATION_TOLERANCE;

/// The geometry of a scene: validated particles, contact graph, boundary, per-edge `δ`.
#[derive(Debug, Clone, PartialEq)]
pub struct Built {
    /// The particles.
    pub packing: Packing,
    /// The contact graph.
    pub graph: ContactGraph,
    /// Boundary groups and prescribed motions.
    pub boundary: Boundary,
    /// `δ_e` in canonical edge order.
    pub delta: Vec<f64>,
}

impl Built {
    /// Builds the packing, the contact graph and the boundary, and rejects wall motions that
    /// make boundary particles interpenetrate.
    pub fn new(scene: &Scene) -> Result<Self> {
        let packing = Packing::from_spec(&scene.packing)?;
        let boundary = Boundary::from_spec(&packing, &scene.groups)?;
        let graph = ContactGraph::from_spec(&packing, &scene.contacts)?;
        let delta = resolve_delta(&scene.model.delta, graph.edge_count())?;
        let directions = graph.directions(&packing.centres);
        boundary.check_feasibility(&packing, &graph, &directions)?;
        Ok(Built {
            packing,
            graph,
            boundary,
            delta,
        })
    }

    /// Assembles the problem of the scene's `[model]` and `[effects]`.
    pub fn assemble(&self, scene: &Scene) -> Problem {
        Problem::assemble(
            &self.packing,
            &self.graph,
            &self.boundary,
            &self.delta,
            &scene.model,
            &scene.effects,
        )
    }
}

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

fn base_report(scene: &Scene, built: &Built, status: &str) -> Report {
    Report {
        name: scene.name.clone(),
        status: status.to_string(),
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
        unique: None,
        peak_memory_bytes: None,
        steps: None,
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
    let mut report = base_report(scene, &built, "not_solved");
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
/// assert_eq!(report.status, "optimal");
/// # Ok::<(), granet::Error>(())
/// ```
pub fn run(scene: &Scene) -> Result<Report> {
    run_detailed(scene).map(|o| o.report)
}

/// Like [`run`], keeping every intermediate result.
pub fn run_detailed(scene: &Scene) -> Result<Outcome> {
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
    let (solution, parts) = if scene.effects.impenetrability && scene.effects.steps > 1 {
        let (solution, parts, steps) = solve_in_steps(&problem, &scene.solve, scene.effects.steps);
        load_steps = Some(steps);
        (solution, parts)
    } else if scene.effects.impenetrability {
        solve_constrained(&problem, &scene.solve)
    } else {
        let mut parts = Vec::new();
        let s = timed(&mut parts, "solve.cholesky", || {
            solve::solve_unconstrained(&problem)
        });
        (s, parts)
    };
    timer.lap("solve");
    for (name, seconds) in parts {
        timer.record(name, seconds);
    }
    let displacements = problem.displacements(&built.boundary, &solution.z);
    let outputs = &scene.outputs;
    let solved = solution.status == Status::Optimal;
    let wants_states = outputs.contacts || outputs.theorem || !outputs.order_parameter.is_empty();
    let mut theorem = None;
    let mut order = None;
    let states = if solved && wants_states {
        let verified = solution.certificate.as_ref().is_some_and(|c| c.verified);
        let thresholds = if scene.effects.impenetrability && !verified {
            Thresholds::for_tolerance(scene.solve.tolerance)
        } else {
            Thresholds::exact()
        };
        let states = analysis::contact_states(
            &problem,
            &built.graph,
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
        timer.lap("analysis");
        Some(states)
    } else {
        None
    };
    let mut report = base_report(scene, &built, status_word(solution.status));
    report.steps = load_steps;
    report.hypotheses = hypotheses.map(|mut h| {
        if solved {
            h.insert(
                "no_new_contacts".into(),
                checks::no_new_contacts(&built, &displacements),
            );
        }
        h
    });
    if !solved {
        report.message = Some(match solution.status {
            Status::Infeasible => "no interior motion keeps every contact from shortening: the constraint set is empty".to_string(),
            _ => format!("the solver stopped without a solution: {}", solution.detail),
        });
    }
    let elongations = problem.elongations(&solution.theta);
    if solved {
        // Prop. 4.4: unique when rank R = 2n. Γ_max proves it in linear time; otherwise a
        // Cholesky factorization of RᵀR decides.
        let unique = checks::regular::anchored(&built).holds == Some(true)
            || solve::normal_solve(&problem, &vec![0.0; problem.unknowns()]).is_ok();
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
        name: solution.solver.to_string(),
        form: solution.form.map(|f| match f {
            QpForm::Lifted => "lifted".to_string(),
            QpForm::Reduced => "reduced".to_string(),
        }),
        status: solution.detail.clone(),
        iterations: solution.iterations,
        tolerance: scene.solve.tolerance,
        kkt: KktReport {
            primal: solution.kkt.primal,
            dual: solution.kkt.dual,
            complementarity: solution.kkt.complementarity,
        },
        length_scale: problem.scale,
        certificate: match &solution.certificate {
            Some(c) => Certificate::from(c),
            None => Certificate {
                verified: false,
                detail: Some(if scene.effects.impenetrability {
                    "interior-point output: no active set was verified".into()
                } else {
                    "direct solve without constraints: no active set to verify".into()
                }),
                ..Certificate::default()
            },
        },
    });
    if let Some(states) = &states {
        report.states = Some(count_states(states));
        if outputs.contacts {
            let factor = problem.reaction_factor();
            report.contacts = Some(
                built
                    .graph
                    .edges()
                    .iter()
                    .enumerate()
                    .map(|(e, &[i, j])| Contact {
                        i,
                        j,
                        elongation: elongations[e],
                        reaction: problem.row_of_edge[e]
                            .map_or(0.0, |r| solution.lambda[r].max(0.0) * factor),
                        state: state_word(states[e].state).to_string(),
                        motion: states[e].motion.map(|m| match m {
                            Motion::Stuck => "stuck".to_string(),
                            Motion::Sheared => "sheared".to_string(),
                        }),
                        tangential: states[e].tangential,
                        margin: states[e].margin,
                    })
                    .collect(),
            );
        }
    }
    report.theorem = theorem;
    report.order_parameter = order;
    if !outputs.plot.is_empty() {
        crate::plot::write_svg(
            &outputs.plot,
            &built,
            report
                .displacements
                .is_some()
                .then_some(displacements.as_slice()),
            states.as_deref(),
        )?;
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
        report,
    })
}

/// The solver of `[solve] solver` (by default granet's interior point, resumed once when it
/// reaches the cap still progressing, then clarabel if that does not converge); in exact mode
/// the exact solver ([`crate::exact::solve`]), and when that cannot verify its answer, clarabel
/// at a hundredth of the tolerance and the exact polish from clarabel's point.
/// Returns the solution and the seconds of each sub-stage.
fn solve_constrained(
    problem: &Problem,
    settings: &crate::scene::SolveSettings,
) -> (Solution, Vec<(&'static str, f64)>) {
    let mut parts = Vec::new();
    if !settings.exact {
        let solution = match settings.solver {
            crate::scene::Solver::Clarabel => timed(&mut parts, "solve.clarabel", || {
                solve::solve_qp(problem, settings)
            }),
            crate::scene::Solver::Ipm => timed(&mut parts, "solve.ipm", || {
                solve::solve_ipm(problem, settings)
            }),
            crate::scene::Solver::Auto => {
                // An interior point stopped by the cap while still progressing goes on for up
                // to `max_iter` more iterations before clarabel starts from scratch.
                let first = timed(&mut parts, "solve.ipm", || {
                    solve::solve_ipm_beyond_the_cap(problem, settings, settings.max_iter)
                });
                if first.status == Status::Optimal {
                    first
                } else {
                    log::info!("granet's interior point: {}; clarabel next", first.detail);
                    let mut second = timed(&mut parts, "solve.clarabel", || {
                        solve::solve_qp(problem, settings)
                    });
                    second.detail = format!(
                        "{} (after granet's interior point: {})",
                        second.detail, first.detail
                    );
                    second
                }
            }
        };
        return (solution, parts);
    }
    let cold = timed(&mut parts, "solve.exact", || {
        crate::exact::solve(problem, None)
    });
    if cold.certificate.verified {
        return (cold.into_solution(), parts);
    }
    let (solution, more) = exact_fallback(problem, settings, cold.certificate);
    parts.extend(more);
    (solution, parts)
}

/// After an exact solve that did not verify (`failed`, its certificate; the cold route was part
/// of it): clarabel at a hundredth of the tolerance and the exact polish from clarabel's point.
/// Returns the solution, verified or clarabel's with the reasons, and the sub-stage seconds.
fn exact_fallback(
    problem: &Problem,
    settings: &crate::scene::SolveSettings,
    failed: crate::exact::Certificate,
) -> (Solution, Vec<(&'static str, f64)>) {
    let mut parts = Vec::new();
    let tighter = crate::scene::SolveSettings {
        tolerance: (settings.tolerance * 1e-2).max(1e-14),
        ..settings.clone()
    };
    log::info!(
        "exact mode: {}; clarabel at tolerance {:.0e} next, then the polish from its point",
        failed.detail,
        tighter.tolerance
    );
    let mut seed = timed(&mut parts, "solve.clarabel", || {
        solve::solve_qp(problem, &tighter)
    });
    if seed.status != Status::Optimal {
        seed.certificate = Some(failed);
        return (seed, parts);
    }
    let warm = timed(&mut parts, "solve.exact", || {
        crate::exact::polish(
            problem,
            crate::exact::Start {
                z: &seed.z,
                lambda: &seed.lambda,
            },
            &mut crate::normal::Factorizer::new(problem),
        )
    });
    if warm.certificate.verified {
        return (warm.into_solution(), parts);
    }
    let mut certificate = warm.certificate;
    // Each attempt's detail says "not verified: " first; the whole says it once.
    let prefix = "not verified: ";
    certificate.detail = format!(
        "not verified: exact mode: {}; from clarabel at tolerance {:.0e}: {}",
        failed.detail.trim_start_matches(prefix),
        tighter.tolerance,
        certificate.detail.trim_start_matches(prefix)
    );
    seed.certificate = Some(certificate);
    (seed, parts)
}

/// The wall motion in `steps` equal increments, each solve started from the previous answer
/// (exact mode: the crossover from its extrapolation, the symbolic factorization shared by
/// every step, then the interior route within the same call, from near that start and then
/// cold, and only then clarabel's fallback;
/// clarabel and the interior point have no warm start and solve each step cold). Returns the
/// last step's solution, the sub-stage seconds summed over the steps, and one record per step.
fn solve_in_steps(
    problem: &Problem,
    settings: &crate::scene::SolveSettings,
    steps: usize,
) -> (
    Solution,
    Vec<(&'static str, f64)>,
    Vec<crate::output::LoadStep>,
) {
    let mut totals: Vec<(&'static str, f64)> = Vec::new();
    let mut records = Vec::with_capacity(steps);
    let mut factorizer = crate::normal::Factorizer::new(problem);
    let mut last: Option<Solution> = None;
    for k in 1..=steps {
        let fraction = k as f64 / steps as f64;
        let step = problem.with_motion_fraction(fraction);
        log::info!("load step {k} of {steps}");
        let started = Instant::now();
        let mut parts = Vec::new();
        let warm = last.as_ref().filter(|s| s.status == Status::Optimal);
        let solution = match (settings.exact, warm) {
            (true, Some(previous)) => {
                // θ = R z + f a: with the active set unchanged z grows in proportion to the
                // motion, so the previous z is extrapolated (λ ≈ δ does not scale).
                let ratio = k as f64 / (k - 1) as f64;
                let z: Vec<f64> = previous.z.iter().map(|v| v * ratio).collect();
                let answer = timed(&mut parts, "solve.exact", || {
                    crate::exact::solve_with_factorizer(
                        &step,
                        Some(crate::exact::Start {
                            z: &z,
                            lambda: &previous.lambda,
                        }),
                        &mut factorizer,
                    )
                });
                if answer.certificate.verified {
                    answer.into_solution()
                } else {
                    // The warm attempt ended in the cold route already: not again.
                    let (s, p) = exact_fallback(&step, settings, answer.certificate);
                    parts.extend(p);
                    s
                }
            }
            _ => {
                let (s, p) = solve_constrained(&step, settings);
                parts.extend(p);
                s
            }
        };
        for (name, seconds) in parts {
            match totals.iter_mut().find(|(n, _)| *n == name) {
                Some(entry) => entry.1 += seconds,
                None => totals.push((name, seconds)),
            }
        }
        records.push(crate::output::LoadStep {
            step: k,
            fraction,
            seconds: started.elapsed().as_secs_f64(),
            solver: solution.solver.to_string(),
            iterations: solution.iterations,
            factorizations: solution.certificate.as_ref().map(|c| c.factorizations),
            verified: solution.certificate.as_ref().map(|c| c.verified),
            active: solution.certificate.as_ref().map(|c| c.active),
            status: status_word(solution.status).to_string(),
        });
        last = Some(solution);
    }
    (last.expect("steps >= 1"), totals, records)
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

fn status_word(status: Status) -> &'static str {
    match status {
        Status::Optimal => "optimal",
        Status::Infeasible => "infeasible",
        Status::SolverFailed => "solver_failed",
        Status::NotSolved => "not_solved",
    }
}

fn state_word(state: State) -> &'static str {
    match state {
        State::Solid => "solid",
        State::Broken => "broken",
        State::Undecided => "undecided",
        State::Overlap => "overlap",
    }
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
        }
    }
    c
}

//! The stage `output`: the report's fields from what the earlier stages gave, the messages and
//! warnings that say what an answer means, and the files the scene asks for.

use nalgebra::Vector2;

use super::{Analysed, Solved};
use crate::analysis::{self, ContactState, Motion, State, Thresholds};
use crate::checks::{self, Hypotheses};
use crate::error::Result;
use crate::model::build::Built;
use crate::model::problem::Problem;
use crate::model::scene::{ContactRule, Scene};
use crate::report::output::{
    Contact, FreeDirection, Report, SolverReport, StateCounts, StepAnswer,
};
use crate::report::plot;
use crate::solver::types::Certificate;
use crate::solver::{self, Settings, Solution, Status};

/// Interior displacements beyond this many times the largest wall displacement mean that the
/// walls do not confine the packing.
const UNCONFINED: f64 = 100.0;

/// Outside the `touching` rule, disks that overlap by more than this share of the sum of their
/// radii are reported (the generators' jitter alone overlaps neighbours by up to twice the
/// jitter).
const OVERLAP: f64 = 0.25;

/// The report of what `build` found, before anything is solved.
pub(super) fn base(scene: &Scene, built: &Built, status: Status) -> Report {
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

/// The report of a solve: status and message, warnings, the answer, the solver's record and
/// the analysis (the hypotheses and the stages are added by the caller).
pub(super) fn report(
    scene: &Scene,
    built: &Built,
    problem: &Problem,
    settings: &Settings,
    solved: &Solved,
    analysed: &Analysed,
) -> Report {
    let solution = &solved.solution;
    let mut report = base(scene, built, solution.status);
    report.steps = solved.steps.clone();
    report.path = solved.path.clone();
    report.message = status_message(built, problem, solution);
    if let Some(warning) = solution
        .certificate
        .as_ref()
        .filter(|_| analysed.solved)
        .and_then(Certificate::warning)
    {
        log::warn!("{warning}");
        report.warnings.push(warning);
    }
    report.free_directions = free_directions(built, problem);
    let elongations = problem.elongations(&solution.theta);
    if analysed.solved {
        for warning in model_warnings(
            scene,
            built,
            problem,
            &analysed.displacements,
            &report.free_directions,
        ) {
            log::warn!("{warning}");
            report.warnings.push(warning);
        }
        let unique = unique(built, problem);
        report.unique = Some(unique);
        if !unique {
            report.message = Some(
                "the displacements are not unique: rank R < 2n (some interior particles can \
                 move without changing any contact), so this is one minimizer of many"
                    .into(),
            );
        }
        report.displacements = Some(rows(&analysed.displacements));
        report.energy = Some(problem.energy(&elongations));
    }
    report.solver = Some(solver_report(problem, settings, solution));
    if let Some(states) = &analysed.states {
        report.states = Some(count_states(states));
        if scene.outputs.contacts {
            let reactions = reactions_of(problem, &solution.lambda);
            report.contacts = Some(contact_rows(built, &elongations, &reactions, states));
        }
    }
    report.theorem = analysed.theorem.clone();
    report.order_parameter = analysed.order_parameter.clone();
    report.rigid_clusters = analysed.clusters.clone();
    report
}

/// The hypotheses with the standing assumption checked on the answer, when there is one.
pub(super) fn after_solve(
    mut hypotheses: Hypotheses,
    built: &Built,
    analysed: &Analysed,
) -> Hypotheses {
    if analysed.solved {
        hypotheses.no_new_contacts = Some(checks::no_new_contacts(built, &analysed.displacements));
    }
    hypotheses
}

/// The theorem's premise: whether the hypotheses were checked in the same run, and which fail.
pub(super) fn theorem_premise(report: &mut Report) {
    if let (Some(t), Some(h)) = (&mut report.theorem, &report.hypotheses) {
        t.hypotheses_checked = true;
        t.failed_hypotheses = h.failed();
    }
}

/// Why the status is not `optimal`: a stopped solve, an empty constraint set with its cause,
/// or a solver that failed.
fn status_message(built: &Built, problem: &Problem, solution: &Solution) -> Option<String> {
    match solution.status {
        Status::TimeLimit | Status::Interrupted => {
            let stopped = if solution.status == Status::TimeLimit {
                "stopped at [solve] time_limit"
            } else {
                "interrupted"
            };
            Some(format!(
                "{stopped}: the answer is the best point so far, not certified"
            ))
        }
        Status::Infeasible => Some(format!(
            "no interior motion keeps every contact from shortening: the constraint set is \
             empty{}",
            infeasible_cause(built, problem, &solution.lambda)
        )),
        status if !status.has_answer() => Some(format!(
            "the solver stopped without a solution: {}",
            solution.detail
        )),
        _ => None,
    }
}

/// Prop. 4.4: unique when rank R = 2n. Γ_max proves it in linear time; otherwise a Cholesky
/// factorization of RᵀR decides.
fn unique(built: &Built, problem: &Problem) -> bool {
    checks::regular::anchored(built).holds == Some(true)
        || solver::direct::normal_solve(problem, &vec![0.0; problem.unknowns()]).is_ok()
}

/// The free directions of single particles, by particle id.
fn free_directions(built: &Built, problem: &Problem) -> Vec<FreeDirection> {
    problem
        .free_directions()
        .iter()
        .map(|f| FreeDirection {
            particle: built.boundary.interior[f.unknown],
            direction: [f.direction.x, f.direction.y],
        })
        .collect()
}

/// What the solver did, with the certificate (or what was not asked of it).
fn solver_report(problem: &Problem, settings: &Settings, solution: &Solution) -> SolverReport {
    SolverReport {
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
    }
}

/// Every load step's answer, for the viewer files' frames: the earlier steps analysed as the
/// last one is, the last one as reported. Empty unless the contact rows are asked for and the
/// motion ran in steps.
pub(super) fn step_answers(
    scene: &Scene,
    built: &Built,
    problem: &Problem,
    solved: &Solved,
    report: &Report,
) -> Vec<StepAnswer> {
    let (Some(last), Some(u)) = (&report.contacts, &report.displacements) else {
        return Vec::new();
    };
    if !scene.outputs.contacts || solved.earlier.is_empty() {
        return Vec::new();
    }
    let mut answers: Vec<StepAnswer> = solved
        .earlier
        .iter()
        .enumerate()
        .map(|(k, (fraction, s))| step_answer(built, problem, k + 1, *fraction, s))
        .collect();
    answers.push(StepAnswer {
        step: solved.earlier.len() + 1,
        fraction: 1.0,
        displacements: u.clone(),
        contacts: last.clone(),
    });
    answers
}

/// One earlier step's answer, decided as its own answer allows: certified, or by the
/// thresholds of its tolerance.
fn step_answer(
    built: &Built,
    problem: &Problem,
    step: usize,
    fraction: f64,
    s: &Solution,
) -> StepAnswer {
    let thresholds = if s.solid.is_some() {
        Thresholds::exact()
    } else {
        Thresholds::for_tolerance(s.tolerance)
    };
    let step_problem = problem.with_motion_fraction(fraction);
    // The walls have moved by this fraction of their motion.
    let mut u = step_problem.displacements(&built.boundary, &s.z);
    for (i, v) in u.iter_mut().enumerate() {
        if built.boundary.column[i].is_none() {
            *v *= fraction;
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
    StepAnswer {
        step,
        fraction,
        displacements: rows(&u),
        contacts: contact_rows(built, &elongations, &reactions, &states),
    }
}

/// The picture `[outputs] plot` asks for.
pub(super) fn write_files(
    scene: &Scene,
    built: &Built,
    problem: &Problem,
    solved: &Solved,
    analysed: &Analysed,
    report: &Report,
) -> Result<()> {
    let outputs = &scene.outputs;
    if outputs.plot.is_empty() {
        return Ok(());
    }
    let reactions = reactions_of(problem, &solved.solution.lambda);
    let kinds: Option<Vec<State>> = analysed
        .states
        .as_ref()
        .map(|states| states.iter().map(|s| s.state).collect());
    let answer = match (&report.displacements, &kinds) {
        (Some(u), Some(kinds)) => Some(plot::Answer {
            displacements: u,
            states: kinds,
            reaction: &reactions,
            clusters: report.rigid_clusters.as_ref(),
        }),
        _ => None,
    };
    let drawing = plot::drawing(
        built,
        answer.as_ref(),
        &report.title(),
        &plot::PlotOptions::default(),
    );
    plot::write_svg(&outputs.plot, &drawing)
}

/// Displacements as the report's rows.
fn rows(u: &[Vector2<f64>]) -> Vec<[f64; 2]> {
    u.iter().map(|v| [v.x, v.y]).collect()
}

/// The reaction `μ` of every edge from the multipliers `λ̃` of the rows: a zero multiplier is
/// a zero reaction even where the factor overflows (`d` near the smallest double).
pub(super) fn reactions_of(problem: &Problem, lambda: &[f64]) -> Vec<f64> {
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

/// Warnings about a scene outside what the model assumes, each naming its cause: a packing the
/// walls do not confine (the pre-stress pushes it apart), disks that overlap in the reference
/// configuration beyond the touching tolerance, and particles with free directions.
fn model_warnings(
    scene: &Scene,
    built: &Built,
    problem: &Problem,
    displacements: &[Vector2<f64>],
    free: &[FreeDirection],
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
        ContactRule::Touching => scene.contacts.tolerance,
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

/// How many contacts are in each state.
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

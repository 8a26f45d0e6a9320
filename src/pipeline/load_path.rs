//! The quasi-static load path with the geometry updated (`[effects] geometry = "updated"`).
//!
//! The walls move in finite rigid increments (each group's rotation a true rotation about its
//! centre): a step is solved for the tangent of its increment at the walls' current place, and
//! the walls are then put where the finite motion takes them, so that they follow it exactly
//! and never drift. Every step solves the equilibrium at the configuration the previous steps left,
//! with impenetrability linearized there: `θ_e = t_e + Δt_e >= 0`, `t_e = |x_j - x_i| - ℓ_e`
//! the elongation accumulated from the reference (`ℓ_e` the contact distance: the reference
//! distance for a reference contact, the sum of radii for a contact made on the way). The
//! spring keeps its reference, so the energy keeps its meaning along the path; a contact made
//! with a gap `g₀` has its spring at rest there (target `d δ + g₀`), so that it neither pulls
//! the pair together nor pushes it harder than the pre-stress. After the step
//! the particles move by its displacements and the scene's contact rule finds the contacts
//! again: a pair it finds is made, a broken contact it no longer finds is lost.

use std::collections::BTreeMap;
use std::time::Instant;

use nalgebra::{Point2, Vector2};

use crate::analysis::{self, ContactState, State, Thresholds};
use crate::checks::Hypothesis;
use crate::error::{Error, Result};
use crate::model::boundary::Boundary;
use crate::model::build::Built;
use crate::model::graph::{self, ContactGraph};
use crate::model::packing::Packing;
use crate::model::problem::Problem;
use crate::model::scene::{ContactRule, Scene};
use crate::report::output::{LoadStep, PathFrame, PathStep};
use crate::solver::normal::Factorizer;
use crate::solver::{self, Settings, Solution};

/// A load path walked: the per-step records and the last step's answer, shaped as the answer
/// of one linear problem so that the report is made as for any other run.
#[derive(Debug, Clone)]
pub struct Walk {
    /// The reference packing with the graph of the last step solved and the walls' total
    /// displacements as prescribed ones.
    pub built: Built,
    /// The last step's problem (its directions those of the geometry it was solved at).
    pub problem: Problem,
    /// The last step's solution, with `z` the total interior displacement (scaled).
    pub solution: Solution,
    /// Sub-stage seconds summed over the steps.
    pub parts: Vec<(&'static str, f64)>,
    /// The solver's record of each step.
    pub steps: Vec<LoadStep>,
    /// The path's record of each step.
    pub path: Vec<PathStep>,
    /// The centres after the last step.
    pub positions: Vec<Point2<f64>>,
    /// The steps of `[outputs] path_frames`.
    pub frames: Vec<PathFrame>,
}

/// Where the walls are at `fraction` of their motion: `x* + f c + Rot(f α)(x⁰ - x*)`, a true
/// rotation (clockwise for `α > 0`, whose linearization is the scene's `α K (x - x*)`).
pub fn wall_positions(
    boundary: &Boundary,
    reference: &[Point2<f64>],
    fraction: f64,
) -> Vec<Option<Point2<f64>>> {
    let mut out = vec![None; reference.len()];
    for group in &boundary.groups {
        let (s, c) = (fraction * group.rotate).sin_cos();
        for &i in &group.members {
            let v = reference[i] - group.about;
            let turned = Vector2::new(c * v.x + s * v.y, -s * v.x + c * v.y);
            out[i] = Some(group.about + fraction * group.translate + turned);
        }
    }
    out
}

/// The contact-state thresholds of an answer: exact when certified.
fn thresholds_of(solution: &Solution) -> Thresholds {
    if solution.solid.is_some() {
        Thresholds::exact()
    } else {
        Thresholds::for_tolerance(solution.tolerance)
    }
}

/// How a load path is walked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PathSettings {
    /// Start each step from the previous one's answer while the graph is unchanged (the
    /// default); `false` solves every step cold, keeping the symbolic analysis all the same.
    pub warm_start: bool,
}

impl Default for PathSettings {
    fn default() -> Self {
        PathSettings { warm_start: true }
    }
}

/// The fractions `k/K` of the wall motion at which the `K` steps of `[effects] steps = K` end.
pub fn even_fractions(steps: usize) -> Vec<f64> {
    (1..=steps).map(|k| k as f64 / steps as f64).collect()
}

/// Walks the load path through the wall positions at `fractions` of the scene's motion (in
/// order; `k/K` for `[effects] steps = K`, any sequence for other paths, a reversed one
/// included). Fails, naming the step and particles, when the walls pass through each other.
pub fn walk(scene: &Scene, built: &Built, settings: &Settings, fractions: &[f64]) -> Result<Walk> {
    walk_with(scene, built, settings, fractions, &PathSettings::default())
}

/// [`walk`] with the path's own settings.
pub fn walk_with(
    scene: &Scene,
    built: &Built,
    settings: &Settings,
    fractions: &[f64],
    path_settings: &PathSettings,
) -> Result<Walk> {
    walk_observed(
        scene,
        built,
        settings,
        fractions,
        path_settings,
        &mut |_| Ok(()),
    )
}

/// One step's linearized problem and its answer, as [`walk_observed`] hands them out.
pub struct StepSolved<'a> {
    /// The step, from 1.
    pub step: usize,
    /// The problem solved at the step's geometry.
    pub problem: &'a Problem,
    /// The contact graph the problem's rows come from.
    pub graph: &'a ContactGraph,
    /// The step's boundary (its prescribed displacements those of the increment).
    pub boundary: &'a Boundary,
    /// The step's answer (`z` the increment).
    pub solution: &'a Solution,
}

/// [`walk_with`], handing each step's problem and answer to `observe` as it is solved (what
/// `granet export --steps` writes); an error from `observe` ends the walk with that error.
pub fn walk_observed(
    scene: &Scene,
    built: &Built,
    settings: &Settings,
    fractions: &[f64],
    path_settings: &PathSettings,
    observe: &mut dyn FnMut(StepSolved<'_>) -> Result<()>,
) -> Result<Walk> {
    if fractions.is_empty() {
        return Err(Error::field(
            "effects.steps",
            "a load path needs at least one step",
        ));
    }
    let mut state = PathState::start(scene, built);
    let mut walked = Walked::default();
    let name = super::solve::stage_name(settings);
    let mut previous_fraction = 0.0;
    for (k, &fraction) in fractions.iter().enumerate() {
        let step = k + 1;
        log::info!("load path: step {step} of {}", fractions.len());
        let started = Instant::now();
        let walls = wall_positions(&built.boundary, &built.packing.centres, fraction);
        let boundary = state.tangent_boundary(built, previous_fraction, fraction);
        let problem = state.step_problem(scene, &boundary, &walls, step, fraction)?;
        let failed_hypotheses = scene
            .outputs
            .hypotheses
            .then(|| state.failed_hypotheses(scene, &boundary));
        let reused = state.refresh_factorizer(&problem);
        let factorizer = state.factorizer.as_mut().expect("refreshed above");
        let warm = state
            .warm_start
            .as_ref()
            .filter(|_| settings.certified() && path_settings.warm_start)
            .map(|(z, lambda)| solver::Warm { z, lambda });
        let solution = super::timed(&mut walked.parts, name, || {
            solver::solve(&problem, settings, warm, factorizer)
        });
        observe(StepSolved {
            step,
            problem: &problem,
            graph: &state.graph,
            boundary: &boundary,
            solution: &solution,
        })?;
        walked
            .steps
            .push(super::solve::record(step, fraction, started, &solution));
        let mut record = state.record(step, fraction, &boundary, &solution, reused);
        record.failed_hypotheses = failed_hypotheses;
        let answered = solution.status.has_answer() && solution.z.len() == state.z_total.len();
        if !answered || step == fractions.len() {
            if answered {
                let states = state.advance(&problem, &boundary, &walls, &solution, &mut record);
                record.percolates = state.percolates(scene, &problem, &boundary, &states);
                walked.keep_frame(scene, &state, &record, &states);
            }
            record.seconds = started.elapsed().as_secs_f64();
            walked.path.push(record);
            walked.last = Some((problem, solution, state.graph.clone(), state.delta.clone()));
            walked.walls = walls;
            break;
        }
        let states = state.advance(&problem, &boundary, &walls, &solution, &mut record);
        record.percolates = state.percolates(scene, &problem, &boundary, &states);
        walked.keep_frame(scene, &state, &record, &states);
        state.find_contacts_again(scene, &states, &boundary, &solution);
        record.seconds = started.elapsed().as_secs_f64();
        walked.path.push(record);
        walked.walls = walls;
        previous_fraction = fraction;
    }
    Ok(walked.into_walk(built, state))
}

/// What a load path carries from step to step: the configuration, the contact graph with each
/// contact's spring, the accumulated answer, and what the next solve starts from.
struct PathState {
    /// The length scale of the full wall motion (every step is scaled by it).
    scale: f64,
    /// The pre-stress scale `d`.
    d: f64,
    radii: Vec<f64>,
    /// The `δ` of a contact made on the way.
    new_delta: f64,
    /// The current centres.
    x: Vec<Point2<f64>>,
    graph: ContactGraph,
    /// Each contact's distance `ℓ_e`.
    rest: Vec<f64>,
    delta: Vec<f64>,
    /// The gap a contact had when it was made: its spring is at rest there (zero for the
    /// reference contacts), while its impenetrability counts from the contact distance.
    slack: Vec<f64>,
    /// The interior displacement summed over the steps (scaled).
    z_total: Vec<f64>,
    factorizer: Option<Factorizer>,
    /// The previous step's increment and multipliers, while the graph stays the same.
    warm_start: Option<(Vec<f64>, Vec<f64>)>,
    /// Contacts made and lost when the contacts were last found again.
    made: usize,
    lost: usize,
}

/// What the walk has recorded so far.
#[derive(Default)]
struct Walked {
    parts: Vec<(&'static str, f64)>,
    steps: Vec<LoadStep>,
    path: Vec<PathStep>,
    /// The last step's problem, solution, graph and pre-stress.
    last: Option<(Problem, Solution, ContactGraph, Vec<f64>)>,
    /// Where the walls are after the last step.
    walls: Vec<Option<Point2<f64>>>,
    /// The steps of `[outputs] path_frames` walked so far.
    frames: Vec<PathFrame>,
}

impl PathState {
    /// The reference configuration and graph, every spring at its reference.
    fn start(scene: &Scene, built: &Built) -> Self {
        let reference = built.assemble(scene);
        let x = built.packing.centres.clone();
        let graph = built.graph.clone();
        let rest = graph
            .edges()
            .iter()
            .map(|&[i, j]| (x[j] - x[i]).norm())
            .collect();
        PathState {
            scale: reference.scale,
            d: scene.model.d,
            radii: built.packing.radii.clone(),
            new_delta: scene.effects.new_contact_prestress.delta(&built.delta),
            slack: vec![0.0; graph.edge_count()],
            z_total: vec![0.0; reference.unknowns()],
            x,
            graph,
            rest,
            delta: built.delta.clone(),
            factorizer: None,
            warm_start: None,
            made: 0,
            lost: 0,
        }
    }

    /// The boundary with each wall's prescribed motion the tangent of its finite increment
    /// from `previous` to `fraction` at the walls' current place: the step is solved for it,
    /// and the walls are then put where the finite motion takes them.
    fn tangent_boundary(&self, built: &Built, previous: f64, fraction: f64) -> Boundary {
        let mut boundary = built.boundary.clone();
        let increment = fraction - previous;
        for group in &boundary.groups {
            let centre = group.about + previous * group.translate;
            for &i in &group.members {
                boundary.prescribed[i] = increment
                    * (group.translate
                        + group.rotate * crate::model::boundary::quarter_turn(self.x[i] - centre));
            }
        }
        boundary
    }

    /// The step's problem at the current configuration, impenetrability linearized there; an
    /// error when the walls at their new place make two of their particles interpenetrate.
    fn step_problem(
        &self,
        scene: &Scene,
        boundary: &Boundary,
        walls: &[Option<Point2<f64>>],
        step: usize,
        fraction: f64,
    ) -> Result<Problem> {
        let packing = Packing {
            centres: self.x.clone(),
            radii: self.radii.clone(),
            lattice: None,
        };
        let mut problem = Problem::assemble(
            &packing,
            &self.graph,
            boundary,
            &self.delta,
            &scene.model,
            &scene.effects,
        );
        at_scale(&mut problem, self.scale, &self.delta, &self.slack);
        let x = &self.x;
        for (e, &[i, j]) in self.graph.edges().iter().enumerate() {
            let current = (x[j] - x[i]).norm() - self.rest[e];
            match problem.row_of_edge[e] {
                Some(_) => problem.a[e] += current,
                None if boundary.group_of[i] == boundary.group_of[j] => problem.a[e] = 0.0,
                None => {
                    let (yi, yj) = (walls[i].unwrap_or(x[i]), walls[j].unwrap_or(x[j]));
                    let moved = (yj - yi).norm() - self.rest[e];
                    let tolerance = problem.a_tolerance[e].max(1e-12 * self.rest[e]);
                    if moved < -tolerance {
                        return Err(walls_meet(boundary, step, fraction, [i, j], -moved));
                    }
                    // The step's linearized elongation, as on the rows; a finite rotation
                    // can leave it below zero by the second order while the distance holds.
                    let linear = current + problem.a[e];
                    problem.a[e] = linear.max(moved.min(0.0));
                }
            }
        }
        problem.a_scaled = problem
            .rows
            .iter()
            .map(|r| problem.a[r.edge] / self.scale)
            .collect();
        Ok(problem)
    }

    /// The geometric hypotheses that fail on the current configuration and graph, the walls'
    /// prescribed motion the step's (`checks::geometric_failures`).
    fn failed_hypotheses(&self, scene: &Scene, boundary: &Boundary) -> Vec<Hypothesis> {
        let built = Built {
            packing: Packing {
                centres: self.x.clone(),
                radii: self.radii.clone(),
                lattice: None,
            },
            graph: self.graph.clone(),
            boundary: boundary.clone(),
            delta: self.delta.clone(),
        };
        crate::checks::geometric_failures(&built, scene)
    }

    /// Whether one rigid cluster of the step's solid contacts joins the two groups of
    /// `[outputs] percolates` (`None` when not asked).
    fn percolates(
        &self,
        scene: &Scene,
        problem: &Problem,
        boundary: &Boundary,
        states: &[ContactState],
    ) -> Option<bool> {
        let pair = scene.outputs.percolates.as_ref()?;
        let clusters =
            analysis::clusters::rigid_clusters(problem, &self.graph, boundary, states, Some(pair));
        clusters.percolates.map(|p| p.holds)
    }

    /// The factorizer for `problem`: its symbolic analysis kept when the pattern holds
    /// (`true`), redone otherwise.
    fn refresh_factorizer(&mut self, problem: &Problem) -> bool {
        match self.factorizer.as_mut() {
            Some(f) => f.refresh(problem),
            None => {
                self.factorizer = Some(Factorizer::new(problem));
                false
            }
        }
    }

    /// The step's record before its answer is measured.
    fn record(
        &self,
        step: usize,
        fraction: f64,
        boundary: &Boundary,
        solution: &Solution,
        reused: bool,
    ) -> PathStep {
        let certificate = solution.certificate.as_ref();
        let rattlers = boundary
            .interior
            .iter()
            .copied()
            .filter(|&i| self.graph.incident(i).is_empty())
            .collect();
        PathStep {
            step,
            fraction,
            status: solution.status,
            contacts: self.graph.edge_count(),
            solid: 0,
            broken: 0,
            undecided: 0,
            made: self.made,
            lost: self.lost,
            energy: None,
            wall_forces: BTreeMap::new(),
            stress: [[0.0; 2]; 2],
            area: hull_area(&self.x),
            theorem_holds: None,
            certified: solution.solid.is_some(),
            epsilon: certificate.map(|c| c.epsilon),
            max_overlap: 0.0,
            linearization_error: 0.0,
            rattlers,
            symbolic_reused: reused,
            factorizations: certificate.map(|c| c.factorizations),
            seconds: 0.0,
            bands: Vec::new(),
            failed_hypotheses: None,
            percolates: None,
        }
    }

    /// Applies the step's answer (the interior by the solution, the walls to their place) and
    /// measures it into `record`; returns the contact states.
    fn advance(
        &mut self,
        problem: &Problem,
        boundary: &Boundary,
        walls: &[Option<Point2<f64>>],
        solution: &Solution,
        record: &mut PathStep,
    ) -> Vec<ContactState> {
        let u = problem.displacements(boundary, &solution.z);
        let states = analysis::contact_states(
            problem,
            &self.graph,
            &boundary.group_of,
            solution,
            &u,
            &thresholds_of(solution),
        );
        let elongations = problem.elongations(&solution.theta);
        record.energy = Some(problem.energy(&elongations));
        record.theorem_holds = analysis::theorem(problem, &self.graph, boundary, &states).holds;
        for (i, xi) in self.x.iter_mut().enumerate() {
            match (boundary.column[i], walls[i]) {
                (Some(c), _) => {
                    *xi += Vector2::new(solution.z[2 * c], solution.z[2 * c + 1]) * self.scale
                }
                (None, Some(y)) => *xi = y,
                (None, None) => {}
            }
        }
        for (t, z) in self.z_total.iter_mut().zip(&solution.z) {
            *t += z;
        }
        self.measure(problem, boundary, solution, &states, &elongations, record);
        states
    }

    /// The step's counts, forces, stress, overlap, linearization error and bands, measured at
    /// the moved configuration.
    fn measure(
        &self,
        problem: &Problem,
        boundary: &Boundary,
        solution: &Solution,
        states: &[ContactState],
        elongations: &[f64],
        record: &mut PathStep,
    ) {
        let (x, d) = (&self.x, self.d);
        let reactions = super::compose::reactions_of(problem, &solution.lambda);
        let mut broken_edges = Vec::new();
        let mut sigma = [[0.0; 2]; 2];
        for (e, &[i, j]) in self.graph.edges().iter().enumerate() {
            match states[e].state {
                State::Solid => record.solid += 1,
                State::Broken => {
                    record.broken += 1;
                    broken_edges.push([i, j]);
                }
                State::Undecided => record.undecided += 1,
                State::Overlap | State::InGroup => {}
            }
            if states[e].state == State::InGroup {
                continue;
            }
            let branch = x[j] - x[i];
            let length = branch.norm();
            record.max_overlap = record.max_overlap.max(self.rest[e] - length);
            if problem.row_of_edge[e].is_some() {
                let exact = length - self.rest[e];
                record.linearization_error = record
                    .linearization_error
                    .max((exact - elongations[e]).abs());
            }
            // f_e = ∂L/∂θ_e: the spring's d⁻³(θ_e - d_e) less the reaction μ_e.
            let force = ((elongations[e] - problem.target[e]) / d) / (d * d) - reactions[e];
            let q = branch / length;
            for (a, row) in sigma.iter_mut().enumerate() {
                for (b, entry) in row.iter_mut().enumerate() {
                    *entry += force * length * q[a] * q[b];
                }
            }
            add_wall_force(record, boundary, [i, j], problem.directions[e] * force);
        }
        for g in &boundary.groups {
            record.wall_forces.entry(g.name.clone()).or_insert([0.0; 2]);
        }
        record.max_overlap =
            record
                .max_overlap
                .max(unconstrained_overlap(x, &self.radii, &self.graph));
        record.area = hull_area(x);
        if record.area > 0.0 {
            for row in sigma.iter_mut() {
                for v in row.iter_mut() {
                    *v /= record.area;
                }
            }
        }
        record.stress = sigma;
        record.bands = crate::analysis::bands::bands(x, &broken_edges);
    }

    /// The contacts found again at the new configuration: a contact kept keeps its spring, a
    /// contact made gets the sum of radii as its distance and its spring at rest at its gap.
    /// The next step starts warm only when the graph is unchanged.
    fn find_contacts_again(
        &mut self,
        scene: &Scene,
        states: &[ContactState],
        boundary: &Boundary,
        solution: &Solution,
    ) {
        let (next, (made, lost)) =
            regraph(scene, &self.graph, states, &self.x, &self.radii, boundary);
        self.made = made;
        self.lost = lost;
        if made + lost == 0 {
            self.warm_start = Some((solution.z.clone(), solution.lambda.clone()));
            return;
        }
        let mut rest = Vec::with_capacity(next.edge_count());
        let mut delta = Vec::with_capacity(next.edge_count());
        let mut slack = Vec::with_capacity(next.edge_count());
        for &[i, j] in next.edges() {
            match self.graph.edge_id(i, j) {
                Some(e) => {
                    rest.push(self.rest[e]);
                    delta.push(self.delta[e]);
                    slack.push(self.slack[e]);
                }
                None => {
                    let distance = (self.x[j] - self.x[i]).norm();
                    let contact = (self.radii[i] + self.radii[j]).min(distance);
                    rest.push(contact);
                    delta.push(self.new_delta);
                    slack.push(distance - contact);
                }
            }
        }
        self.graph = next;
        self.rest = rest;
        self.delta = delta;
        self.slack = slack;
        self.warm_start = None;
    }
}

impl Walked {
    /// Keeps the step of `record` when `[outputs] path_frames` asks for it: the centres after
    /// it, the graph it was solved on and the contacts' states.
    fn keep_frame(
        &mut self,
        scene: &Scene,
        state: &PathState,
        record: &PathStep,
        states: &[ContactState],
    ) {
        if scene.outputs.path_frames.contains(&record.step) {
            self.frames.push(PathFrame {
                step: record.step,
                fraction: record.fraction,
                centres: state.x.clone(),
                edges: state.graph.edges().to_vec(),
                states: states.iter().map(|s| s.state).collect(),
            });
        }
    }

    /// The walk as the answer of one problem: the last step's problem and graph, the total
    /// interior displacement, the walls' total motion as prescribed, the sub-stage seconds
    /// summed over the steps.
    fn into_walk(self, built: &Built, state: PathState) -> Walk {
        let (problem, mut solution, graph, delta) = self.last.expect("at least one step");
        let mut parts: Vec<(&'static str, f64)> = Vec::new();
        for (name, seconds) in self.parts {
            match parts.iter_mut().find(|(n, _)| *n == name) {
                Some(entry) => entry.1 += seconds,
                None => parts.push((name, seconds)),
            }
        }
        solution.z = state.z_total;
        let mut boundary = built.boundary.clone();
        for (i, w) in self.walls.iter().enumerate() {
            if let Some(y) = w {
                boundary.prescribed[i] = y - built.packing.centres[i];
            }
        }
        Walk {
            built: Built {
                packing: built.packing.clone(),
                graph,
                boundary,
                delta,
            },
            problem,
            solution,
            parts,
            steps: self.steps,
            path: self.path,
            positions: state.x,
            frames: self.frames,
        }
    }
}

/// The force `f q` of a contact on the walls it touches: `+f q` on the `i` end, `-f q` on the
/// `j` end (`q` from `i` to `j`), none between two particles of one group.
fn add_wall_force(
    record: &mut PathStep,
    boundary: &Boundary,
    [i, j]: [usize; 2],
    pq: Vector2<f64>,
) {
    for (end, sign) in [(i, 1.0), (j, -1.0)] {
        let other = if end == i { j } else { i };
        if let Some(g) = boundary.group_of[end] {
            if boundary.group_of[other] != Some(g) {
                let entry = record
                    .wall_forces
                    .entry(boundary.groups[g].name.clone())
                    .or_insert([0.0; 2]);
                entry[0] += sign * pq.x;
                entry[1] += sign * pq.y;
            }
        }
    }
}

/// The error of walls that, at their place of load step `step`, make particles `i` and `j`
/// interpenetrate by `depth`.
fn walls_meet(
    boundary: &Boundary,
    step: usize,
    fraction: f64,
    [i, j]: [usize; 2],
    depth: f64,
) -> Error {
    let group = |p: usize| boundary.group_of[p].map_or("-", |g| boundary.groups[g].name.as_str());
    Error::field(
        "groups",
        format!(
            "at load step {step} (fraction {fraction}) the walls {} and {} make particles {i} \
             and {j} interpenetrate by {depth:.3e}: the wall motion passes the walls through \
             each other",
            group(i),
            group(j),
        ),
    )
}

/// The problem's scaled data at the length scale `scale` (the full wall motion's, so that the
/// steps' answers are comparable and warm-start one another), as `Problem::assemble` forms it,
/// with each spring's target moved by its `slack` (the gap at which a contact was made).
fn at_scale(problem: &mut Problem, scale: f64, delta: &[f64], slack: &[f64]) {
    problem.scale = scale;
    for (t, g) in problem.target.iter_mut().zip(slack) {
        *t += g;
    }
    if problem.prestress {
        let (kappa, factor) = if scale <= problem.d {
            (scale / problem.d, 1.0)
        } else {
            (1.0, problem.d / scale)
        };
        problem.kappa = kappa;
        let d = problem.d;
        problem.delta_scaled = problem
            .rows
            .iter()
            .map(|r| (delta[r.edge] + slack[r.edge] / d) * factor)
            .collect();
    } else {
        problem.delta_scaled = problem.rows.iter().map(|r| slack[r.edge] / scale).collect();
    }
}

/// The graph of the next step: the contacts the scene's rule finds at `x`, and every current
/// contact that is not broken (solid and undecided ones, and those within one group). Returns
/// it with the counts of contacts made and lost.
fn regraph(
    scene: &Scene,
    graph: &ContactGraph,
    states: &[ContactState],
    x: &[Point2<f64>],
    radii: &[f64],
    boundary: &Boundary,
) -> (ContactGraph, (usize, usize)) {
    let found = match scene.contacts.rule {
        ContactRule::Delaunay => graph::delaunay(x),
        ContactRule::Touching => graph::touching(
            &Packing {
                centres: x.to_vec(),
                radii: radii.to_vec(),
                lattice: None,
            },
            scene.contacts.tolerance,
        ),
        ContactRule::Explicit => return (graph.clone(), (0, 0)),
    };
    let mut edges = Vec::with_capacity(found.edge_count() + 8);
    let mut lost = 0;
    for (e, &[i, j]) in graph.edges().iter().enumerate() {
        if states[e].state != State::Broken || found.edge_id(i, j).is_some() {
            edges.push([i, j]);
        } else {
            lost += 1;
        }
    }
    let mut made = 0;
    for &[i, j] in found.edges() {
        let rigid = boundary.group_of[i].is_some() && boundary.group_of[i] == boundary.group_of[j];
        if graph.edge_id(i, j).is_none() && !rigid {
            edges.push([i, j]);
            made += 1;
        }
    }
    if made + lost == 0 {
        return (graph.clone(), (0, 0));
    }
    (ContactGraph::from_edges(x.len(), edges), (made, lost))
}

/// The largest overlap `a_i + a_j - |x_j - x_i|` of two disks that are not a contact of
/// `graph` (zero when none overlap): what the step's constraints did not see.
fn unconstrained_overlap(x: &[Point2<f64>], radii: &[f64], graph: &ContactGraph) -> f64 {
    let packing = Packing {
        centres: x.to_vec(),
        radii: radii.to_vec(),
        lattice: None,
    };
    let near = graph::touching(&packing, 0.0);
    near.edges()
        .iter()
        .filter(|&&[i, j]| graph.edge_id(i, j).is_none())
        .map(|&[i, j]| radii[i] + radii[j] - (x[j] - x[i]).norm())
        .fold(0.0, f64::max)
}

/// The area of the convex hull of `points` (Andrew's monotone chain).
fn hull_area(points: &[Point2<f64>]) -> f64 {
    let mut p: Vec<Point2<f64>> = points.to_vec();
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    if p.len() < 3 {
        return 0.0;
    }
    let cross = |o: &Point2<f64>, a: &Point2<f64>, b: &Point2<f64>| {
        (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
    };
    let mut hull: Vec<Point2<f64>> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Point2<f64>>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for q in iter {
            while hull.len() >= start + 2
                && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], q) <= 0.0
            {
                hull.pop();
            }
            hull.push(*q);
        }
        hull.pop();
    }
    let n = hull.len();
    (0..n)
        .map(|k| {
            let (a, b) = (hull[k], hull[(k + 1) % n]);
            a.x * b.y - b.x * a.y
        })
        .sum::<f64>()
        .abs()
        * 0.5
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hull_of_a_square_with_an_inner_point_has_its_area() {
        let pts = [
            Point2::new(0.0, 0.0),
            Point2::new(2.0, 0.0),
            Point2::new(2.0, 3.0),
            Point2::new(0.0, 3.0),
            Point2::new(1.0, 1.0),
        ];
        assert!((hull_area(&pts) - 6.0).abs() < 1e-12);
    }

    #[test]
    fn a_full_turn_in_steps_is_a_true_rotation() {
        use crate::model::boundary::Group;
        let boundary = Boundary {
            groups: vec![Group {
                name: "g".into(),
                members: vec![0],
                translate: Vector2::new(0.0, 0.0),
                rotate: std::f64::consts::FRAC_PI_2,
                about: Point2::new(0.0, 0.0),
            }],
            group_of: vec![Some(0)],
            prescribed: vec![Vector2::zeros()],
            interior: vec![],
            column: vec![None],
        };
        // A clockwise quarter turn takes (1, 0) to (0, -1), at the same distance.
        let y = wall_positions(&boundary, &[Point2::new(1.0, 0.0)], 1.0)[0].unwrap();
        assert!((y - Point2::new(0.0, -1.0)).norm() < 1e-15);
    }
}

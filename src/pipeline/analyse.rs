//! The stage `analysis`: what the solution means, computed only for the outputs that need it.

use std::collections::BTreeMap;

use nalgebra::Vector2;

use super::{timed, Timer};
use crate::analysis::clusters::{rigid_clusters, RigidClusters};
use crate::analysis::{self, ContactState, Theorem, Thresholds};
use crate::model::build::Built;
use crate::model::problem::Problem;
use crate::model::scene::Scene;
use crate::solver::Solution;

/// What the stage `analysis` gives.
#[derive(Debug, Clone)]
pub struct Analysed {
    /// Displacements of every particle.
    pub displacements: Vec<Vector2<f64>>,
    /// Whether the solution is an answer (a solution, or the best point of a solve stopped
    /// early).
    pub solved: bool,
    /// Contact states, when an output needs them.
    pub states: Option<Vec<ContactState>>,
    /// The Theorem 5.1 verdict, when asked (its premise is filled in by the report).
    pub theorem: Option<Theorem>,
    /// The order parameter per `k`, when asked.
    pub order_parameter: Option<BTreeMap<String, Vec<Option<f64>>>>,
    /// The rigid clusters, when asked.
    pub clusters: Option<RigidClusters>,
}

/// Decides the contact states and, from them, what `[outputs]` asks for.
pub fn analyse(
    scene: &Scene,
    built: &Built,
    problem: &Problem,
    solution: &Solution,
    timer: &mut Timer,
) -> Analysed {
    let displacements = problem.displacements(&built.boundary, &solution.z);
    let outputs = &scene.outputs;
    let solved = solution.status.has_answer();
    let wants_clusters = outputs.rigid_clusters || outputs.percolates.is_some();
    let wants_states = outputs.contacts
        || outputs.theorem
        || !outputs.order_parameter.is_empty()
        || wants_clusters;
    let mut analysed = Analysed {
        displacements,
        solved,
        states: None,
        theorem: None,
        order_parameter: None,
        clusters: None,
    };
    if !(solved && wants_states) {
        return analysed;
    }
    let thresholds = if scene.effects.impenetrability && solution.solid.is_none() {
        Thresholds::for_tolerance(solution.tolerance)
    } else {
        Thresholds::exact()
    };
    let states = analysis::contact_states(
        problem,
        &built.graph,
        &built.boundary.group_of,
        solution,
        &analysed.displacements,
        &thresholds,
    );
    // Theorem 5.1 is about the constrained problem.
    if outputs.theorem && scene.effects.impenetrability {
        analysed.theorem = Some(analysis::theorem(
            problem,
            &built.graph,
            &built.boundary,
            &states,
        ));
    }
    if !outputs.order_parameter.is_empty() {
        let order = outputs
            .order_parameter
            .iter()
            .map(|&k| {
                let values = analysis::order_parameter(&built.graph, &states, k);
                (k.to_string(), values)
            })
            .collect();
        analysed.order_parameter = Some(order);
    }
    let mut parts = Vec::new();
    if wants_clusters {
        analysed.clusters = Some(timed(&mut parts, "analysis.clusters", || {
            rigid_clusters(
                problem,
                &built.graph,
                &built.boundary,
                &states,
                outputs.percolates.as_ref(),
            )
        }));
    }
    timer.lap("analysis");
    timer.record(parts);
    analysed.states = Some(states);
    analysed
}

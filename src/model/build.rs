//! The build step: a scene's packing, contact graph and boundary groups, validated, with the
//! per-contact pre-stress `δ`; what every later step (checks, assembly, plot) reads.

use crate::error::Result;
use crate::model::boundary::Boundary;
use crate::model::graph::ContactGraph;
use crate::model::packing::Packing;
use crate::model::problem::{resolve_delta, Problem};
use crate::model::scene::Scene;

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

//! The model, from the scene file to the QP (the first steps: scene → packing, graph, boundary →
//! problem).
//!
//! Takes a [`scene::Scene`] (the parsed and validated scene file) and gives a [`build::Built`]
//! (the packing, the contact graph Γ, the boundary groups with their motions, the pre-stress
//! directions) and from it the nondimensionalized [`problem::Problem`] that the checks and the
//! solver read. Nothing here imports a later step.

pub mod boundary;
pub mod build;
pub mod graph;
pub mod packing;
pub mod problem;
pub mod scene;

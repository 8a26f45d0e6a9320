//! # granet
//!
//! How a dense, pre-stressed 2D granular packing deforms when its walls move, and which contacts
//! stay solid and which break: the network model of Ariyawansa, Berlyand and Panchenko, "A
//! network model for granular statics with impenetrability constraints" (Networks and
//! Heterogeneous Media 3 (2008) 125).
//!
//! ## The model in five lines
//! - Disks `x_i, a_i` form a contact graph Γ (the Delaunay graph, touching pairs, or given edges).
//! - Boundary groups move rigidly: `u_i = c + α K (x_i - x*)`, `K = [[0, 1], [-1, 0]]`.
//! - Elongations `t_e = (u_j - u_i) · q_e`, `q_e = (x_j - x_i)/|x_j - x_i|`, pre-stress `d_e = d δ_e`.
//! - Interior displacements minimize `Q = 1/2 d⁻³ Σ_e (t_e - d_e)²` subject to `t_e >= 0`.
//! - Active constraints (`t_e = 0`) are solid-like contacts, inactive ones broken; Theorem 5.1:
//!   under its hypotheses every interior disk keeps two solid, non-collinear contacts.
//!
//! ## Example
//! ```
//! use granet::Scene;
//!
//! let scene = Scene::from_toml_str(r#"
//!     [packing]
//!     generator = { kind = "hex", nx = 8, ny = 8, radius = 0.5, jitter = 0.05, seed = 3 }
//!     [[groups]]
//!     side = "bottom"
//!     [[groups]]
//!     side = "top"
//!     translate = [0.02, 0.02]
//!     [[groups]]
//!     side = "left"
//!     translate = [0.01, 0.01]
//!     [[groups]]
//!     side = "right"
//!     translate = [0.01, 0.01]
//!     [model]
//!     d = 1e4
//! "#)?;
//! let report = granet::run(&scene)?;
//! assert_eq!(report.status, granet::solver::Status::Optimal);
//! // The answer is certified: the exact KKT point of the scene with its data moved by at most
//! // ε (relative), and every contact solid or broken (or, between two disks of one wall,
//! // no constraint at all).
//! let certificate = &report.solver.as_ref().unwrap().certificate;
//! assert!(certificate.verified && certificate.epsilon <= 1e-10);
//! let states = report.states.unwrap();
//! assert_eq!(states.solid + states.broken + states.in_group, report.edges);
//! # Ok::<(), granet::Error>(())
//! ```
//!
//! The public surface is what a user of the results needs: [`run`], [`check`] and
//! [`run_detailed`] on a [`Scene`] (its schema in [`scene`], the [`ShearBox`] builder), the
//! [`Report`] they return (its types in [`output`], [`solver`] for the status, settings and
//! certificate, [`clusters`] for rigid clusters), [`plot`] for pictures, [`viewers`] for ParaView and OVITO files, [`stress`] for
//! campaigns over random scenes, and with the `proptest` feature [`strategies`] and [`fuzz`].
//! The pipeline's stages, in the order data flows (scene → packing, graph, boundary → checks →
//! problem → solver → analysis → output), are under [`unstable`] for benchmarks, tests and
//! experiments, without a promise of stability between versions.
//!
//! Progress goes to the [`log`](https://docs.rs/log) facade, which writes nothing until the
//! application installs a logger: `info` for each stage, each hypothesis check, each
//! interior-point run's end and each projection, `debug` for every interior-point iteration and
//! projection round (targets `granet::unstable::pipeline`, `granet::unstable::solver::ipm`, ...). `granet -v`
//! and `-vv` print them on stderr; the Python module forwards them to `logging`.
//!
//! ## Cargo features
//! - `cli`: the `granet` command line (`cargo build --release --features cli`), with clap; it
//!   enables `proptest` for `granet fuzz` (progress bar: indicatif).
//! - `python`: the Python module `granet._core` (pyo3); not pulled by `cargo add granet`.
//! - `proptest`: property-testing strategies for scenes (`granet::strategies`) and property
//!   campaigns over them (`granet::fuzz`, `granet fuzz`).
#![warn(missing_docs)]
#![deny(rustdoc::broken_intra_doc_links)]
#![forbid(unsafe_code)]

mod analysis;
mod campaigns;
mod checks;
#[cfg(feature = "cli")]
pub mod cli;
pub mod error;
mod model;
mod pipeline;
#[cfg(feature = "python")]
mod python;
mod report;
pub mod solver;

pub use analysis::clusters;
pub use campaigns::stress;
#[cfg(feature = "proptest")]
pub use campaigns::{fuzz, strategies};
pub use model::scene;
pub use report::{output, plot, viewers};

pub use analysis::{Motion, State};
pub use error::{Error, Result};
pub use model::build::Built;
pub use model::scene::{Scene, ShearBox};
pub use pipeline::{check, run, run_detailed, run_detailed_until, Outcome};
pub use report::output::Report;
pub use solver::{Certificate, Settings, Status};

/// The pipeline's stages and the solver's internals, one module each, public for benchmarks,
/// tests and experiments. Nothing here is promised to stay between versions.
pub mod unstable {
    /// Contact states, the order parameter and the theorem's check.
    pub mod analysis {
        pub use crate::analysis::*;
    }
    /// Boundary groups and their prescribed motions.
    pub mod boundary {
        pub use crate::model::boundary::*;
    }
    /// A scene's packing, contact graph and boundary, built once.
    pub mod build {
        pub use crate::model::build::*;
    }
    /// The paper's hypotheses, each with a certificate or a witness.
    pub mod checks {
        pub use crate::checks::*;
    }
    /// Contact graphs: Delaunay, touching pairs, given edges.
    pub mod graph {
        pub use crate::model::graph::*;
    }
    /// The load path with the geometry updated.
    pub mod load_path {
        pub use crate::pipeline::load_path::*;
    }
    /// Micro-bands of broken contacts.
    pub mod bands {
        pub use crate::analysis::bands::*;
    }
    /// Disk packings and their generators.
    pub mod packing {
        pub use crate::model::packing::*;
    }
    /// The stages run in order.
    pub mod pipeline {
        pub use crate::pipeline::*;
    }
    /// The nondimensionalized QP.
    pub mod problem {
        pub use crate::model::problem::*;
    }
    /// The solver's internals: normal equations and their ordering, the interior point, the
    /// certification, the clarabel adapter and the dense direct route.
    pub mod solver {
        pub use crate::solver::*;
        /// The certification step.
        pub mod certify {
            pub use crate::solver::certify::*;
        }
        /// The clarabel adapter.
        pub mod clarabel {
            pub use crate::solver::clarabel::*;
        }
        /// The dense direct route.
        pub mod direct {
            pub use crate::solver::direct::*;
        }
        /// The driver that runs the typed stages.
        pub mod driver {
            pub use crate::solver::driver::*;
        }
        /// The interior point.
        pub mod ipm {
            pub use crate::solver::ipm::*;
        }
        /// The normal-equations factorization.
        pub mod normal {
            pub use crate::solver::normal::*;
        }
        /// Fill-reducing orderings.
        pub mod ordering {
            pub use crate::solver::ordering::*;
        }
    }
}

//! One error type for bad input and failed runs.
//!
//! Every variant names the field, particle or edge it is about, so that the one-line message is
//! enough to fix the scene. Bad input maps to exit status 2 on the command line and to
//! `ValueError` in Python.

use thiserror::Error;

/// Everything that can go wrong between a scene file and a result.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// The scene text could not be parsed (syntax, a wrong type, an unknown key).
    #[error("cannot parse the scene as {format}: {message}")]
    Parse {
        /// "TOML" or "JSON".
        format: &'static str,
        /// The parser's message, which names the key and the position.
        message: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The path.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// A value is out of its allowed range, or a combination of fields is inconsistent.
    #[error("{field}: {message}")]
    Field {
        /// The offending field, as a path into the scene (`model.d`, `groups[1].rotate`).
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// A number is NaN or infinite.
    #[error("{field}: {value} is not a finite number")]
    NotFinite {
        /// The offending field.
        field: String,
        /// The value as given.
        value: f64,
    },
    /// A particle has a radius that is zero or negative.
    #[error("particle {particle}: radius {radius} is not positive")]
    NonPositiveRadius {
        /// The particle id.
        particle: usize,
        /// The radius given.
        radius: f64,
    },
    /// Two particles share a centre.
    #[error("particles {first} and {second} have the same centre ({x}, {y})")]
    DuplicateCentre {
        /// The smaller id.
        first: usize,
        /// The larger id.
        second: usize,
        /// The shared centre.
        x: f64,
        /// The shared centre.
        y: f64,
    },
    /// A contact joins two centres so close, relative to their distance from the origin, that
    /// the direction `q_e` is rounding noise (see `graph::DEGENERATE_EDGE_TOLERANCE`).
    #[error("contact ({i}, {j}): the centres are {length:e} apart at distance {position:e} from the origin, too close for the contact direction to be known (relative 1e-10)")]
    DegenerateEdge {
        /// Smaller end.
        i: usize,
        /// Larger end.
        j: usize,
        /// `|x_j - x_i|`.
        length: f64,
        /// `max(|x_i|, |x_j|)`.
        position: f64,
    },
    /// A particle id is not in `0..particles`.
    #[error("{field}: particle id {id} is out of range (the packing has {count} particles)")]
    ParticleOutOfRange {
        /// Where the id appears.
        field: String,
        /// The id.
        id: usize,
        /// The number of particles.
        count: usize,
    },
    /// A particle belongs to two boundary groups.
    #[error("particle {particle} is in two groups: {first} and {second}")]
    ParticleInTwoGroups {
        /// The particle id.
        particle: usize,
        /// The first group (name or index).
        first: String,
        /// The second group (name or index).
        second: String,
    },
    /// An explicit edge joins a particle to itself.
    #[error("contacts.edges[{index}]: edge ({particle}, {particle}) joins a particle to itself")]
    SelfLoop {
        /// Position in the edge list.
        index: usize,
        /// The particle.
        particle: usize,
    },
    /// An explicit edge is given twice.
    #[error("contacts.edges: edge ({i}, {j}) is given twice (positions {first} and {second})")]
    RepeatedEdge {
        /// Smaller end.
        i: usize,
        /// Larger end.
        j: usize,
        /// First position.
        first: usize,
        /// Second position.
        second: usize,
    },
    /// Two explicit edges cross (or overlap) in the plane.
    #[error("contacts.edges: edges ({}, {}) and ({}, {}) cross", .first[0], .first[1], .second[0], .second[1])]
    CrossingEdges {
        /// One edge.
        first: [usize; 2],
        /// The other edge.
        second: [usize; 2],
    },
    /// The prescribed wall motions shorten edges between two boundary particles: no interior
    /// motion can repair that.
    #[error("the wall motions make boundary particles interpenetrate on {} edge(s): {} (where {})", .edges.len(), format_edges(.edges), .walls.join(", "))]
    Interpenetration {
        /// The edges `(i, j, a_e)` with `a_e < 0` (most shortened first, at most 20 listed).
        edges: Vec<(usize, usize, f64)>,
        /// The walls that close in, in words: `"top meets left"` for two groups, `"top
        /// deforms"` for one.
        walls: Vec<String>,
    },
    /// A feature was asked for that this build does not have.
    #[error("{field}: {message}")]
    Unsupported {
        /// The field that asks for it.
        field: String,
        /// What is missing.
        message: String,
    },
    /// A linear solve failed (for example a singular matrix when the network is not rigid).
    #[error("{stage}: {message}")]
    Numerical {
        /// The stage.
        stage: String,
        /// What failed.
        message: String,
    },
}

fn format_edges(edges: &[(usize, usize, f64)]) -> String {
    edges
        .iter()
        .take(5)
        .map(|(i, j, a)| format!("({i}, {j}) shortened by {:.3e}", -a))
        .collect::<Vec<_>>()
        .join(", ")
        + if edges.len() > 5 { ", ..." } else { "" }
}

impl Error {
    /// Whether the error is the user's input or usage (exit status 2: an unreadable scene, an
    /// unwritable output path, a bad value) rather than a failed computation.
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, Error::Numerical { .. })
    }

    pub(crate) fn field(field: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Field {
            field: field.into(),
            message: message.into(),
        }
    }
}

/// Fails with [`Error::NotFinite`] unless `value` is finite.
pub(crate) fn finite(field: impl FnOnce() -> String, value: f64) -> Result<f64, Error> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::NotFinite {
            field: field(),
            value,
        })
    }
}

/// Shorthand for results in this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

//! The solver's settings: one plain struct per algorithm, each with its defaults.

use serde::{Deserialize, Serialize};

use crate::scene::SolveSettings;

/// Everything a solve needs: the scene's `[solve]` and each algorithm's own settings.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Settings {
    /// The scene's `[solve]`.
    pub solve: SolveSettings,
    /// The interior point.
    pub ipm: IpmSettings,
    /// The certification.
    pub certify: CertifySettings,
}

impl Settings {
    /// The defaults with the scene's `[solve]` (whose `max_iter` caps the interior point).
    pub fn from_scene(solve: &SolveSettings) -> Self {
        Settings {
            solve: solve.clone(),
            ipm: IpmSettings {
                max_iter: solve.max_iter,
                ..IpmSettings::default()
            },
            certify: CertifySettings::default(),
        }
    }
}

/// The interior point ([`crate::unstable::solver::ipm`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct IpmSettings {
    /// Iterations at most.
    pub max_iter: u32,
    /// The fraction of the step to the boundary of the positive orthant that is taken.
    pub step_fraction: f64,
    /// Gondzio centrality correctors per iteration at most.
    pub correctors: usize,
    /// Primal and dual residuals are not asked below this (their rounding floor).
    pub residual_floor: f64,
    /// Iterations without progress before the run stops as stalled.
    pub stall_iterations: u32,
    /// The relative gap below which rounding can stop its decrease.
    pub rounding_gap: f64,
    /// The centring target stays at or above this fraction of the `μ` of the gap asked for.
    pub gap_floor: f64,
    /// Iterates beyond this (scaled units) count as diverging.
    pub diverged: f64,
    /// The weight `ρ` of the proximal term on the multipliers (0: none).
    pub regularization: f64,
}

impl Default for IpmSettings {
    fn default() -> Self {
        IpmSettings {
            max_iter: 200,
            step_fraction: 0.99,
            correctors: 2,
            residual_floor: 1e-12,
            stall_iterations: 15,
            rounding_gap: 1e-6,
            gap_floor: 0.1,
            diverged: 1e12,
            regularization: 0.0,
        }
    }
}

/// The certification ([`crate::unstable::solver::certify`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CertifySettings {
    /// The largest backward error `ε` of a verified answer (relative).
    pub tolerance: f64,
    /// A row is sure when its multiplier exceeds its elongation this many times.
    pub ratio: f64,
    /// The duality gap of the first projection; each later one comes after the interior point
    /// has gained another decade, down to `last_gap`.
    pub first_gap: f64,
    /// The duality gap of the last projection.
    pub last_gap: f64,
    /// The primal and dual residuals the interior point is asked to on the way (the projection
    /// needs the gap, and these stop at their rounding floor first on large packings).
    pub residual: f64,
    /// The cold start's scale when the default one jams (stalls far above rounding).
    pub rescaled_start: f64,
    /// A row whose elongation after the projection is at most this share of the tolerance is
    /// solid.
    pub solid_share: f64,
    /// The weight of the rows that are not sure in the projection (relative to the largest
    /// sure row's).
    pub free_weight: f64,
    /// Solves of each side of the projection (the first and its refinements).
    pub refinements: usize,
    /// Factorizations of the dual side at most (rows whose multiplier turns negative leave the
    /// support and the rest is solved again).
    pub dual_rounds: usize,
    /// Factorizations of the primal side at most (sure rows that come out open leave).
    pub primal_rounds: usize,
    /// Solves with each dual factor at most.
    pub dual_solves: usize,
    /// When the sure rows cannot balance the forces, every solid row joins the dual side with at
    /// least this share of the median multiplier as its weight.
    pub widened_floor: f64,
    /// The weight `ρ` of the face solve's penalty on the rows held shut, in units of `κ`.
    pub face_penalty: f64,
    /// Factorizations of the face solve at most (rows that close or pull change the face).
    pub face_rounds: usize,
    /// Solves (multiplier updates) with each factor of the face solve at most.
    pub face_solves: usize,
}

impl Default for CertifySettings {
    fn default() -> Self {
        CertifySettings {
            tolerance: 1e-10,
            ratio: 1e4,
            first_gap: 1e-11,
            last_gap: 1e-16,
            residual: 1e-8,
            rescaled_start: 100.0,
            solid_share: 0.5,
            free_weight: 1e-12,
            refinements: 4,
            dual_rounds: 3,
            primal_rounds: 3,
            dual_solves: 30,
            widened_floor: 1e-3,
            face_penalty: 1e6,
            face_rounds: 3,
            face_solves: 8,
        }
    }
}

//! The solver's settings: which method runs, the tolerances, when to stop early, and one plain
//! struct per algorithm, each with its defaults.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use crate::model::scene::{QpForm, SolveSettings, Solver};

/// Which algorithm answers a solve: the one place where the scene's `exact` and `solver` are
/// read.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolveMethod {
    /// granet's interior point, then projections onto the optimal face until one is certified
    /// (`exact = true`, the default).
    #[default]
    Certified,
    /// granet's interior point alone, resumed once when it reaches the cap still progressing,
    /// clarabel when it does not converge (`exact = false`, `solver = "auto"`).
    Auto,
    /// granet's interior point alone (`solver = "ipm"`).
    InteriorPoint,
    /// clarabel alone (`solver = "clarabel"`).
    Clarabel,
}

impl SolveMethod {
    /// The method the scene's `[solve]` asks for.
    pub fn of(solve: &SolveSettings) -> Self {
        match (solve.exact, solve.solver) {
            (true, _) => SolveMethod::Certified,
            (false, Solver::Auto) => SolveMethod::Auto,
            (false, Solver::Ipm) => SolveMethod::InteriorPoint,
            (false, Solver::Clarabel) => SolveMethod::Clarabel,
        }
    }
}

/// Why a solve stopped before its end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// `[solve] time_limit` passed.
    TimeLimit,
    /// The run was interrupted (Ctrl-C).
    Interrupted,
}

/// When a solve stops early: a deadline and a flag that another thread or a signal handler
/// sets. The solver looks at it between iterations and phases.
#[derive(Debug, Clone, Default)]
pub struct Stop {
    /// The solve stops once this instant has passed.
    pub deadline: Option<Instant>,
    /// The solve stops once this is set.
    pub interrupt: Option<Arc<AtomicBool>>,
}

impl PartialEq for Stop {
    fn eq(&self, other: &Self) -> bool {
        self.deadline == other.deadline
            && match (&self.interrupt, &other.interrupt) {
                (Some(a), Some(b)) => Arc::ptr_eq(a, b),
                (None, None) => true,
                _ => false,
            }
    }
}

impl Stop {
    /// A stop after `seconds` from now (none for 0) and on `interrupt`.
    pub fn after(seconds: f64, interrupt: Option<Arc<AtomicBool>>) -> Self {
        Stop {
            deadline: (seconds > 0.0 && seconds.is_finite())
                .then(|| Instant::now() + Duration::from_secs_f64(seconds)),
            interrupt,
        }
    }

    /// Whether the solve must stop now, and why (an interrupt before the deadline).
    pub fn reached(&self) -> Option<StopReason> {
        if self
            .interrupt
            .as_ref()
            .is_some_and(|flag| flag.load(Ordering::Relaxed))
        {
            Some(StopReason::Interrupted)
        } else if self.deadline.is_some_and(|d| Instant::now() >= d) {
            Some(StopReason::TimeLimit)
        } else {
            None
        }
    }
}

/// Everything a solve needs: the method, its tolerances, when to stop, and each algorithm's
/// own settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Which algorithm runs.
    pub method: SolveMethod,
    /// The gap and feasibility tolerances (relative) of the interior point; the certified
    /// route runs its interior point at least this far.
    pub tolerance: f64,
    /// The form of the QP handed to clarabel.
    pub form: QpForm,
    /// When to stop early.
    pub stop: Stop,
    /// The interior point (its `max_iter` is the iteration cap of every method).
    pub ipm: IpmSettings,
    /// The certification.
    pub certify: CertifySettings,
}

impl Default for Settings {
    fn default() -> Self {
        Settings::from_scene(&SolveSettings::default())
    }
}

impl Settings {
    /// The defaults with the scene's `[solve]`: its method, tolerance, form and iteration cap;
    /// `stop` as given.
    pub fn from_scene(solve: &SolveSettings) -> Self {
        Settings {
            method: SolveMethod::of(solve),
            tolerance: solve.tolerance,
            form: solve.form,
            stop: Stop::default(),
            ipm: IpmSettings {
                max_iter: solve.max_iter,
                ..IpmSettings::default()
            },
            certify: CertifySettings::default(),
        }
    }

    /// The settings of one run of a scene: [`Settings::from_scene`], stopping after the
    /// scene's `time_limit` (counted from now) or on `interrupt`.
    pub fn for_run(solve: &SolveSettings, interrupt: Option<Arc<AtomicBool>>) -> Self {
        Settings {
            stop: Stop::after(solve.time_limit, interrupt),
            ..Self::from_scene(solve)
        }
    }

    /// Whether the answer is certified.
    pub fn certified(&self) -> bool {
        self.method == SolveMethod::Certified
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

//! Solving the assembled problem and certifying the answer: one subsystem, one driver.
//!
//! The modules, from the leaves up: [`types`] (status, residuals, solution, certificate, the
//! record of phases) and [`settings`] import nothing of the solver; [`ordering`](crate::unstable::solver::ordering) and [`normal`](crate::unstable::solver::normal)
//! factor the normal matrix `Rᵀ W R` with one symbolic analysis per contact network; [`ipm`](crate::unstable::solver::ipm) is
//! granet's interior point, [`certify`](crate::unstable::solver::certify) the projection onto the optimal face and the
//! backward-error certificate, [`clarabel`](crate::unstable::solver::clarabel) the adapter to clarabel, [`direct`](crate::unstable::solver::direct) the one solve
//! of the unconstrained network; [`driver`](crate::unstable::solver::driver) runs them.

pub(crate) mod certify;
pub(crate) mod clarabel;
pub(crate) mod direct;
pub(crate) mod driver;
pub(crate) mod ipm;
pub(crate) mod normal;
pub(crate) mod ordering;
pub mod settings;
pub mod types;

pub use driver::{solve, Warm};

pub use settings::{Settings, SolveMethod, Stop, StopReason};
pub use types::{Certificate, Kkt, Method, Phase, PhaseEnd, PhaseKind, Solution, Status};

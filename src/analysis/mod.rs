//! From a solution to what it means (the step after the solver).
//!
//! Takes the [`crate::solver::Solution`] with the problem and graph it solved, and gives the
//! contact states (solid, broken, undecided, in one group), the Theorem 5.1 verdict and the
//! order parameter ([`states`]), the rigid clusters of the solid network ([`clusters`]), and the
//! micro-bands of the broken contacts ([`bands`]).
//! It reads the model and the pebble game of [`crate::checks`]; the report reads it.

pub mod bands;
pub mod clusters;
pub mod states;

pub use states::*;

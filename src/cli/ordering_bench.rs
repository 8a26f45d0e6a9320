//! `granet bench ordering`: the Cholesky factor of `RᵀR` under nested dissection against AMD.
//!
//! For hex and disordered shear boxes of the requested sizes, in this process: the factor's
//! stored entries, the first factorization (symbolic analysis included), a second numeric
//! factorization alone, one solve, and the relative residual `|RᵀR x − b|∞ / |b|∞` of that
//! solve, so that the two orderings are compared in one run.

use std::time::Instant;

use crate::solver::normal::Factorizer;
use crate::solver::ordering::Ordering;
use crate::{Built, Error};
use serde::Serialize;

use super::table::{fixed, left, right, sci, Column, TextTable};

/// One ordering on one scene.
#[derive(Debug, Clone, Serialize)]
pub struct OrderingRow {
    /// `hex` or `disordered`.
    pub scene: String,
    /// Particles.
    pub particles: usize,
    /// Unknowns `2n`.
    pub unknowns: usize,
    /// `nested-dissection` or `amd`.
    pub ordering: String,
    /// Stored entries of the Cholesky factor.
    pub factor_entries: usize,
    /// Seconds of the ordering, symbolic analysis and first numeric factorization.
    pub first_seconds: f64,
    /// Seconds of one more numeric factorization (what every interior-point step pays).
    pub numeric_seconds: f64,
    /// Seconds of one solve with the factor.
    pub solve_seconds: f64,
    /// `|RᵀR x − b|∞ / |b|∞`.
    pub residual: f64,
}

/// Runs the comparison.
pub fn ordering(sizes: &[usize]) -> Result<Vec<OrderingRow>, Error> {
    let mut rows = Vec::new();
    for &n in sizes {
        for kind in ["hex", "disordered"] {
            let scene = super::bench::shear_box(kind, n);
            let built = Built::new(&scene)?;
            let problem = built.assemble(&scene);
            let weights = vec![1.0; problem.rows.len()];
            let b: Vec<f64> = (0..problem.unknowns())
                .map(|k| ((k * 7919) % 101) as f64 / 50.0 - 1.0)
                .collect();
            for (name, ordering) in [
                ("nested-dissection", Ordering::NestedDissection),
                ("amd", Ordering::Amd),
            ] {
                let started = Instant::now();
                let mut factorizer = Factorizer::with_ordering(&problem, ordering);
                let failed = |e: String| Error::Numerical {
                    stage: format!("bench ordering, {kind} N = {n}, {name}"),
                    message: e,
                };
                factorizer.factor_shifted(&weights, 0.0).map_err(failed)?;
                let first_seconds = started.elapsed().as_secs_f64();
                let started = Instant::now();
                let factor = factorizer.factor_shifted(&weights, 0.0).map_err(failed)?;
                let numeric_seconds = started.elapsed().as_secs_f64();
                let started = Instant::now();
                let x = factor.solve(&b);
                let solve_seconds = started.elapsed().as_secs_f64();
                let hx = problem.rt_mul(&problem.r_mul(&x));
                let residual = hx
                    .iter()
                    .zip(&b)
                    .fold(0.0f64, |m, (h, v)| m.max((h - v).abs()))
                    / b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                rows.push(OrderingRow {
                    scene: kind.into(),
                    particles: problem.particles,
                    unknowns: problem.unknowns(),
                    ordering: name.into(),
                    factor_entries: factor.factor_entries(),
                    first_seconds,
                    numeric_seconds,
                    solve_seconds,
                    residual,
                });
            }
        }
    }
    Ok(rows)
}

/// The rows as text.
pub fn format_rows(rows: &[OrderingRow]) -> String {
    let mut table = TextTable::new(
        "scene       N        ordering           L entries    first s  numeric s  solve s  residual",
        &COLUMNS,
    );
    for r in rows {
        table.row([
            r.scene.clone(),
            r.particles.to_string(),
            r.ordering.clone(),
            r.factor_entries.to_string(),
            fixed(r.first_seconds, 3),
            fixed(r.numeric_seconds, 3),
            fixed(r.solve_seconds, 3),
            sci(r.residual, 1),
        ]);
    }
    table.finish()
}

/// The table's columns: scene, N, ordering, L entries, first s, numeric s, solve s, residual.
const COLUMNS: [Column; 8] = [
    left(10),
    left(7),
    left(17),
    right(11),
    right(8),
    right(9),
    right(7),
    right(8),
];

//! `granet bench clusters`: the rigid-cluster decomposition of the solid network against the
//! solve it follows, in one run, on hex and disordered shear boxes (seed 7): the seconds of
//! the stage `solve` and of `analysis.clusters`, and what the decomposition found.

use crate::Error;
use serde::Serialize;

use super::table::{fixed, left, right, Column, TextTable};

/// One scene.
#[derive(Debug, Clone, Serialize)]
pub struct ClustersRow {
    /// `hex` or `disordered`.
    pub scene: String,
    /// Particles.
    pub particles: usize,
    /// Whether the solve was certified (else the interior point alone).
    pub certified: bool,
    /// Seconds of the solve.
    pub solve_seconds: f64,
    /// Seconds of the decomposition (pebble games, and the dense SVD on small scenes).
    pub clusters_seconds: f64,
    /// `clusters_seconds / solve_seconds`.
    pub ratio: f64,
    /// Rigid clusters.
    pub clusters: usize,
    /// Particles of the largest.
    pub largest: usize,
    /// Rattlers.
    pub rattlers: usize,
    /// Generic floppy modes with the boundary prescribed.
    pub floppy: usize,
}

/// Runs the bench; `certified` false solves with the interior point alone (`exact = false`).
pub fn clusters(sizes: &[usize], certified: bool) -> Result<Vec<ClustersRow>, Error> {
    let mut rows = Vec::new();
    for &n in sizes {
        for kind in super::bench::KINDS {
            let mut scene = super::bench::shear_box(kind, n);
            scene.solve.tolerance = crate::model::scene::SolveSettings::default().tolerance;
            scene.solve.exact = certified;
            scene.outputs.rigid_clusters = true;
            scene.outputs.contacts = false;
            let report = crate::run(&scene)?;
            let Some(rc) = &report.rigid_clusters else {
                eprintln!(
                    "{kind} N = {n}: {} (no solution to decompose)",
                    report.status
                );
                continue;
            };
            let solve = report.stage_seconds("solve").unwrap_or(f64::NAN);
            let decomposition = report
                .stage_seconds("analysis.clusters")
                .unwrap_or(f64::NAN);
            eprintln!(
                "{kind} N = {}: solve {solve:.2} s, clusters {decomposition:.3} s",
                report.particles
            );
            rows.push(ClustersRow {
                scene: kind.into(),
                particles: report.particles,
                certified: report
                    .solver
                    .as_ref()
                    .is_some_and(|s| s.certificate.verified),
                solve_seconds: solve,
                clusters_seconds: decomposition,
                ratio: decomposition / solve,
                clusters: rc.clusters.len(),
                largest: rc.clusters.first().map_or(0, |c| c.particles.len()),
                rattlers: rc.rattlers.len(),
                floppy: rc.floppy_modes.generic,
            });
        }
    }
    Ok(rows)
}

/// The rows as text.
pub fn format_rows(rows: &[ClustersRow]) -> String {
    let mut table = TextTable::new(
        "scene       N        certified  solve s  clusters s  × solve   clusters  largest  rattlers  floppy",
        &COLUMNS,
    );
    for r in rows {
        table.row([
            r.scene.clone(),
            r.particles.to_string(),
            r.certified.to_string(),
            fixed(r.solve_seconds, 2),
            fixed(r.clusters_seconds, 3),
            fixed(r.ratio, 4),
            r.clusters.to_string(),
            r.largest.to_string(),
            r.rattlers.to_string(),
            r.floppy.to_string(),
        ]);
    }
    table.finish()
}

/// The table's columns: scene, N, certified, solve s, clusters s, × solve, clusters, largest,
/// rattlers, floppy.
const COLUMNS: [Column; 10] = [
    left(10),
    left(7),
    left(9),
    right(7),
    right(10),
    right(7),
    right(8),
    right(7),
    right(8),
    right(6),
];

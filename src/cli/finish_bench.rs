//! `granet bench finish`: how far the certificate's finish (the projection onto the optimal face
//! and the face solve) gets from the interior point stopped at a given gap, and how many more
//! interior-point iterations a verified finish needs, on hex and disordered shear boxes.

use serde::Serialize;

use super::table::{fixed, left, right, sci, Column, TextTable};

use crate::solver::settings::Settings;
use crate::solver::{self, PhaseEnd, PhaseKind};
use crate::unstable::solver::normal::Factorizer;
use crate::{Built, Error};

/// One scene.
#[derive(Debug, Clone, Serialize)]
pub struct FinishRow {
    /// `hex` or `disordered`.
    pub scene: String,
    /// Particles.
    pub particles: usize,
    /// The gap the interior point stopped at for the first finish.
    pub gap: f64,
    /// Interior-point iterations before the first finish.
    pub iterations_first: u32,
    /// Factorizations of the first finish.
    pub factorizations_first: usize,
    /// Its `ε` (`None` when nothing was measured).
    pub epsilon_first: Option<f64>,
    /// Interior-point iterations before the first verified finish (`None`: none verified).
    pub iterations_verified: Option<u32>,
    /// Factorizations of every finish up to the verified one.
    pub factorizations_finishing: usize,
    /// Whether the solve ended verified.
    pub verified: bool,
    /// Seconds of the whole solve.
    pub seconds: f64,
}

/// Runs the bench: each box solved certified with the first finish at `gap`.
pub fn finish(sizes: &[usize], gap: f64) -> Result<Vec<FinishRow>, Error> {
    let mut rows = Vec::new();
    for &n in sizes {
        for kind in super::bench::KINDS {
            let mut scene = super::bench::shear_box(kind, n);
            scene.solve.tolerance = crate::model::scene::SolveSettings::default().tolerance;
            scene.solve.exact = true;
            let built = Built::new(&scene)?;
            let problem = built.assemble(&scene);
            let mut settings = Settings::from_scene(&scene.solve);
            settings.certify.first_gap = gap;
            let started = std::time::Instant::now();
            let solution = solver::solve(&problem, &settings, None, &mut Factorizer::new(&problem));
            let seconds = started.elapsed().as_secs_f64();
            let mut iterations = 0u32;
            let mut first = None;
            let mut verified_at = None;
            let mut finishing = 0usize;
            for phase in &solution.phases {
                match phase.kind {
                    PhaseKind::InteriorPoint | PhaseKind::RescaledInteriorPoint => {
                        iterations += phase.iterations;
                    }
                    PhaseKind::Projection if verified_at.is_none() => {
                        finishing += phase.factorizations;
                        if first.is_none() {
                            first = Some((iterations, phase.factorizations, phase.epsilon));
                        }
                        if phase.end == PhaseEnd::Done {
                            verified_at = Some(iterations);
                        }
                    }
                    _ => {}
                }
            }
            let (iterations_first, factorizations_first, epsilon_first) =
                first.unwrap_or((iterations, 0, None));
            let verified = solution.certificate.as_ref().is_some_and(|c| c.verified);
            eprintln!(
                "{kind} N = {}: first finish after {iterations_first} iterations, ε {}",
                problem.particles,
                epsilon_first.map_or("-".into(), |e| format!("{e:.1e}"))
            );
            rows.push(FinishRow {
                scene: kind.into(),
                particles: problem.particles,
                gap,
                iterations_first,
                factorizations_first,
                epsilon_first,
                iterations_verified: verified_at,
                factorizations_finishing: finishing,
                verified,
                seconds,
            });
        }
    }
    Ok(rows)
}

/// The rows as text.
pub fn format_rows(rows: &[FinishRow]) -> String {
    let mut table = TextTable::new(
        "scene       N        gap      IPM it  1st finish: fact.  ε        IPM it to verified  finishing fact.  verified  seconds",
        &COLUMNS,
    );
    for r in rows {
        table.row([
            r.scene.clone(),
            r.particles.to_string(),
            sci(r.gap, 0),
            r.iterations_first.to_string(),
            r.factorizations_first.to_string(),
            r.epsilon_first.map_or("-".to_string(), |e| sci(e, 1)),
            r.iterations_verified
                .map_or("-".to_string(), |i| i.to_string()),
            r.factorizations_finishing.to_string(),
            r.verified.to_string(),
            fixed(r.seconds, 2),
        ]);
    }
    table.finish()
}

/// The table's columns: scene, N, gap, IPM it, 1st finish: fact., ε, IPM it to verified,
/// finishing fact., verified, seconds.
const COLUMNS: [Column; 10] = [
    left(10),
    left(7),
    left(7),
    right(6),
    right(17),
    left(7),
    right(18),
    right(15),
    left(8),
    right(7),
];
